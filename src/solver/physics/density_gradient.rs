//! The renormalised gradient of the water's intrinsic density, for the corrected density
//! diffusion of δ-SPH (Antuono, Colagrossi, Marrone, Molteni 2010, CPC 181:532; Antuono,
//! Colagrossi, Marrone 2012, CPC 183:2570):
//!
//! ⟨∇ρ⟩_i = L_i Σ_j (ρ_j - ρ_i) ∇W_ij V_j,  L_i = [Σ_j (x_j - x_i) ⊗ ∇W_ij V_j]⁻¹,
//!
//! over the water neighbours j (the renormalisation L makes it exact for a linear field, also
//! where the support is truncated: free surface, walls). The fluid pass then diffuses
//! ψ_ij = (ρ_j - ρ_i) - ½ (⟨∇ρ⟩_i + ⟨∇ρ⟩_j)·(x_j - x_i) instead of ρ_j - ρ_i, which vanishes for
//! any quadratic field: the term still damps the particle-scale (odd-even) pressure mode, but
//! no longer diffuses a smooth density profile. Seepage scenes need this: the plain term's
//! smooth part, δ h c0 n ∇²ρ_w, is a flow of pore water down the pressure gradient with the
//! mobility δ h n/(ρ_w c0) on top of Darcy's k/μ (37 % of it in `terzaghi`, docs/seepage.md).

use crate::solver::core::correction::CorrectionRow;
use crate::solver::core::kernel::Kernel;
use crate::solver::core::lanes::{Isa, LaneFn, Lanes, run, splat_vec};
use crate::solver::core::neighbour_list::NeighbourList;
use crate::solver::core::particles::{Kind, Particles};
use crate::solver::core::tensor::invert;
use crate::solver::core::vector::Vector;
use rayon::prelude::*;

/// Writes ⟨∇ρ_w⟩ of every water particle into `out` (zero elsewhere), ρ_w = ρ/n the intrinsic
/// density (`porosity` n per particle; empty: ρ itself).
pub fn density_gradient<V: Vector>(
    p: &Particles<V>,
    list: &NeighbourList,
    kernel: &Kernel,
    porosity: &[f64],
    out: &mut Vec<V>,
    isa: Isa,
) {
    let n = p.len();
    assert!(porosity.is_empty() || porosity.len() >= n);
    let kind = &p.kind;
    // V_j and ρ_w,j of the water particles; V = 0 for the rest, which the sums then skip
    let (vol, rho_w): (Vec<f64>, Vec<f64>) = (0..n)
        .into_par_iter()
        .with_min_len(4096)
        .map(|j| {
            if kind[j] != Kind::Fluid {
                return (0.0, 0.0);
            }
            let nj = if porosity.is_empty() { 1.0 } else { porosity[j] };
            (p.mass[j] / p.rho[j], p.rho[j] / nj)
        })
        .unzip();
    let row = GradientRow { moment: CorrectionRow { pos: &p.pos, vol: &vol, kernel, list }, rho_w: &rho_w };
    out.resize(n, V::ZERO);
    out.par_iter_mut().enumerate().with_min_len(256).for_each(|(i, g)| {
        *g = if kind[i] == Kind::Fluid { run(isa, GradientSums(&row, i)) } else { V::ZERO };
    });
}

/// What the gradient of one particle reads: the moment's inputs and the intrinsic densities.
struct GradientRow<'a, V: Vector> {
    moment: CorrectionRow<'a, V>,
    rho_w: &'a [f64],
}

/// The moment -Σ V_j ∇W_ij ⊗ x_ij and the sum Σ V_j (ρ_j - ρ_i) ∇W_ij of one particle, then
/// the renormalised gradient, as a lane computation.
struct GradientSums<'a, V: Vector>(&'a GradientRow<'a, V>, usize);

impl<V: Vector> LaneFn for GradientSums<'_, V> {
    type Output = V;
    #[inline(always)]
    fn call<L: Lanes>(self) -> V {
        let (c, rho_w, i) = (&self.0.moment, self.0.rho_w, self.1);
        let zero = L::zero();
        let xi = splat_vec::<L, V>(c.pos[i]);
        let rho_i = L::splat(rho_w[i]);
        let mut m = [zero; 9];
        let mut s = [zero; 3];
        for g in c.list.groups::<L, V>(i) {
            let (idx, idx_v) = (L::index(&g.js, 1), L::index(&g.js, V::DIM as u32));
            // SAFETY: the list holds particle indices, the padding is i
            let (vol, rho_j) = unsafe { (L::gather(c.vol.as_ptr(), idx), L::gather(rho_w.as_ptr(), idx)) };
            let (xij, r2) = g.separation::<V>(&xi, c.pos, idx_v);
            // ∇_i W_ij = f x_ij; vol is 0 for the padding and non-water neighbours
            let f = L::select(g.valid, c.kernel.grad_factor_lanes(r2.sqrt()), zero).mul(vol);
            let df = rho_j.sub(rho_i).mul(f);
            for d in 0..V::DIM {
                let vg = f.mul(xij[d]);
                s[d] = s[d].add(df.mul(xij[d]));
                for e in 0..V::DIM {
                    m[d * 3 + e] = m[d * 3 + e].sub(vg.mul(xij[e]));
                }
            }
        }
        let mut moment = [0.0; 9];
        for (o, l) in moment.iter_mut().zip(&m) {
            *o = l.sum();
        }
        if V::DIM == 2 {
            moment[8] = 1.0;
        }
        let l = invert(&moment, V::DIM);
        let raw: [f64; 3] = std::array::from_fn(|d| s[d].sum());
        let mut g = V::ZERO;
        for d in 0..V::DIM {
            g.set(d, (0..V::DIM).map(|e| l[d * 3 + e] * raw[e]).sum());
        }
        g
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solver::core::kernel::KernelKind;
    use crate::solver::core::lanes::Isa;
    use crate::solver::core::neighbours::Grid;
    use glam::DVec2;

    /// A square lattice of water with a given density field; returns the particles, list, kernel.
    fn lattice(field: impl Fn(DVec2) -> f64) -> (Particles<DVec2>, NeighbourList, Kernel) {
        let dx = 0.1;
        let kernel = Kernel::new(KernelKind::CubicSpline, 1.3 * dx, 2);
        let mut pos = Vec::new();
        for a in 0..12 {
            for b in 0..12 {
                pos.push(DVec2::new((a as f64 + 0.5) * dx, (b as f64 + 0.5) * dx));
            }
        }
        let support = KernelKind::CubicSpline.support_factor() * kernel.h;
        let mut grid = Grid::new(2, [0.0; 3], [1.2, 1.2, 1.0], [false; 3], support);
        let order = grid.build(&pos).unwrap();
        let mut p = Particles::<DVec2>::default();
        for &k in &order {
            let x = pos[k as usize];
            let rho = field(x);
            p.push(Kind::Fluid, 0, x, DVec2::ZERO, rho, rho * dx * dx);
        }
        let mut list = NeighbourList::default();
        list.build(&grid, &p.pos, &p.kind, Isa::Portable);
        (p, list, kernel)
    }

    #[test]
    fn the_gradient_of_a_linear_field_is_exact_also_at_the_edge() {
        let a = DVec2::new(3.0, -7.0);
        let (p, list, kernel) = lattice(|x| 1000.0 + a.dot(x));
        let mut g = Vec::new();
        density_gradient(&p, &list, &kernel, &[], &mut g, Isa::Portable);
        for (i, gi) in g.iter().enumerate() {
            assert!((*gi - a).length() < 1e-9 * a.length(), "particle {i} at {:?}: {gi:?}", p.pos[i]);
        }
    }

    #[test]
    fn the_porosity_divides_the_density() {
        let a = DVec2::new(0.0, 5.0);
        let (p, list, kernel) = lattice(|x| 0.4 * (1000.0 + a.dot(x)));
        let mut g = Vec::new();
        density_gradient(&p, &list, &kernel, &vec![0.4; p.len()], &mut g, Isa::Portable);
        assert!(g.iter().all(|gi| (*gi - a).length() < 1e-9 * a.length()));
    }
}
