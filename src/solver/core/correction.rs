//! Kernel gradient correction (Randles & Libersky 1996; Bonet & Lok 1999): L_i =
//! (Σ_j V_j ∇W_ij ⊗ x_ji)⁻¹, so that ∇̃W_ij = L_i ∇W_ij gives exact gradients of linear
//! fields, also where the support is truncated (free surfaces). Where the support is so thin
//! that the moment matrix's smallest eigenvalue falls below [`THIN`] (a full support gives 1,
//! a flat free surface 1/2 across it, a corner 1/4 each way; a splash particle with three
//! neighbours 0.09), the matrix is regularised as M + (THIN - λ_min) I: the correction then
//! amplifies a gradient at most 1/THIN times, instead of blowing a few neighbours' noise up
//! into a stress that throws the particle out.

use super::kernel::Kernel;
use super::lanes::{Isa, LaneFn, Lanes, run, splat_vec};
use super::material::SolidModel;
use super::neighbour_list::NeighbourList;
use super::particles::{Kind, Particles};
use super::tensor::{Flat3, invert, smallest_eigenvalue};
use super::vector::Vector;
use rayon::prelude::*;

/// Computes the gradient correction L_i of every solid particle from its solid and wall
/// neighbours (not of the total-Lagrangian ones, which keep their own).
pub fn gradient_correction<V: Vector>(
    p: &Particles<V>,
    list: &NeighbourList,
    kernel: &Kernel,
    models: &[SolidModel],
    out: &mut [Flat3],
    isa: Isa,
) {
    let (kind, group) = (&p.kind, &p.group);
    // V_j for the particles the correction sums over (solids and walls), 0 for water
    let vol: Vec<f64> = (0..p.len())
        .into_par_iter()
        .with_min_len(4096)
        .map(|j| if kind[j] == Kind::Fluid { 0.0 } else { p.mass[j] / p.rho[j] })
        .collect();
    let row = CorrectionRow { pos: &p.pos, vol: &vol, kernel, list };
    out.par_iter_mut().enumerate().with_min_len(256).for_each(|(i, l)| {
        if kind[i] != Kind::Solid || models[group[i] as usize].total_lagrangian {
            return;
        }
        let mut n = run(isa, CorrectionMoment(&row, i));
        if V::DIM == 2 {
            n[8] = 1.0;
        }
        regularise(&mut n, V::DIM);
        *l = invert(&n, V::DIM);
    });
}

/// The smallest eigenvalue the moment matrix keeps (see the module documentation).
pub const THIN: f64 = 0.2;

/// Lifts the moment matrix's (symmetric: ∇W_ij ∥ x_ij) smallest eigenvalue to [`THIN`].
fn regularise(n: &mut Flat3, dim: usize) {
    let low = smallest_eigenvalue(&[n[0], n[4], n[8], n[1], n[5], n[2]], dim);
    if low < THIN {
        for d in 0..dim {
            n[d * 3 + d] += THIN - low;
        }
    }
}

/// What a gradient moment -Σ_j V_j ∇W_ij ⊗ x_ij of one particle reads (V_j = 0 for the
/// neighbours it skips); also the water's density gradient (`solver/density_gradient.rs`).
pub(crate) struct CorrectionRow<'a, V: Vector> {
    pub(crate) pos: &'a [V],
    pub(crate) vol: &'a [f64],
    pub(crate) kernel: &'a Kernel,
    pub(crate) list: &'a NeighbourList,
}

/// -Σ_j V_j ∇W_ij ⊗ x_ij of one particle (row-major 3x3), as a lane computation.
struct CorrectionMoment<'a, V: Vector>(&'a CorrectionRow<'a, V>, usize);

impl<V: Vector> LaneFn for CorrectionMoment<'_, V> {
    type Output = Flat3;
    #[inline(always)]
    fn call<L: Lanes>(self) -> Flat3 {
        let (c, i) = (self.0, self.1);
        let zero = L::zero();
        let xi = splat_vec::<L, V>(c.pos[i]);
        let mut n = [zero; 9];
        for g in c.list.groups::<L, V>(i) {
            let (idx, idx_v) = (L::index(&g.js, 1), L::index(&g.js, V::DIM as u32));
            // SAFETY: the list holds particle indices, the padding is i
            let vol = unsafe { L::gather(c.vol.as_ptr(), idx) };
            let (xij, r2) = g.separation::<V>(&xi, c.pos, idx_v);
            let f = L::select(g.valid, c.kernel.grad_factor_lanes(r2.sqrt()), zero).mul(vol);
            for d in 0..V::DIM {
                let vg = f.mul(xij[d]);
                for e in 0..V::DIM {
                    n[d * 3 + e] = n[d * 3 + e].sub(vg.mul(xij[e]));
                }
            }
        }
        let mut out = [0.0; 9];
        for (o, l) in out.iter_mut().zip(&n) {
            *o = l.sum();
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_thin_support_amplifies_at_most_one_over_thin() {
        // a full support (M = I) is untouched; a nearly singular one is lifted
        let mut full = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];
        regularise(&mut full, 2);
        assert_eq!(full, [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]);
        let mut thin = [0.9, 0.0, 0.0, 0.0, 0.05, 0.0, 0.0, 0.0, 1.0];
        regularise(&mut thin, 2);
        let l = invert(&thin, 2);
        assert!((l[4] - 1.0 / THIN).abs() < 1e-12 && l[0] < 1.0 / 0.9, "{l:?}");
    }
}
