//! Hourglass control of the updated-Lagrangian solids: a viscosity on the part of each pair's
//! relative velocity that the two particles' velocity gradients do not explain.
//!
//! The SPH strain rate does not see particle-scale modes (neighbouring columns moving up and
//! down in turn: their contributions to Σ_j V_j v_ji ⊗ ∇W_ij cancel), so the stress does not
//! resist them; under a standing stress field they grow slowly, and a body below its limit
//! does not come to rest. Like Ganzenmüller's (2015) control of the total-Lagrangian solid,
//! which penalises each pair's deviation from the smooth deformation, this term acts on the
//! pair's deviation from the smooth velocity field:
//!
//!   e_ij = v_ij - ½ (L_i + L_j) x_ij,   L = ∂v/∂x of the SolidForces pass,
//!
//! which is zero for any linear velocity field (rigid motion, uniform strain rate) and, as
//! v_ij = x_ij · H x̄_ij exactly, also for a quadratic one: the term is a hyperviscosity that
//! only the particle-scale modes feel. It is applied with Morris et al.'s (1997) viscous form
//!
//!   a_i += Σ_j m_j (ν_i ρ_i + ν_j ρ_j)/(ρ_i ρ_j) (x_ij · ∇_i W_ij)/(r_ij² + 0.01 h²) e_ij,
//!   ν = ε_hg c_p h / 8,
//!
//! (ε_hg the material's `hourglass`, c_p its P-wave speed: the scale of an artificial
//! viscosity α = ε_hg), over solid-solid pairs of updated-Lagrangian materials only. The pair
//! terms are equal and opposite (momentum is conserved) and dissipative.

use super::kernel::Kernel;
use super::lanes::{Isa, LaneFn, Lanes, gather_vec, run, splat_vec, sum_vec};
use super::neighbour_list::NeighbourList;
use super::particles::{Kind, Particles};
use super::soil::SolidModel;
use super::vector::Vector;
use rayon::prelude::*;

/// Does any updated-Lagrangian solid material ask for hourglass control?
pub fn wanted(models: &[SolidModel]) -> bool {
    models.iter().any(|m| !m.total_lagrangian && m.hourglass > 0.0)
}

/// The explicit hyperviscosity's step limit, dt <= 0.1 h/(ε_hg c_p) over the materials that
/// use it (∞ if none). Explicit diffusion needs dt <= C h²/ν; for this form C = 1/80 was found
/// to hold (the column collapse with ε_hg = 1 diverged at dt = 0.25 h/c_p and ran at 0.1):
/// at the default ε_hg = 0.1 it is h/c_p, far above the CFL step.
pub fn stable_dt(models: &[SolidModel], h: f64) -> f64 {
    models
        .iter()
        .filter(|m| !m.total_lagrangian && m.hourglass > 0.0)
        .map(|m| 0.1 * h / (m.hourglass * m.p_wave_speed()))
        .fold(f64::INFINITY, f64::min)
}

/// ½ (L_i + L_j) x_ij for row-major 3x3 gradients: the scalar form of what
/// [`HourglassRates`] computes in lanes (the test checks that it explains smooth fields).
#[cfg(test)]
fn mean_gradient_times<V: Vector>(li: &[f64; 9], lj: &[f64; 9], x: V) -> V {
    let mut out = V::ZERO;
    for a in 0..V::DIM {
        let mut s = 0.0;
        for b in 0..V::DIM {
            s += (li[a * 3 + b] + lj[a * 3 + b]) * x.get(b);
        }
        out.set(a, 0.5 * s);
    }
    out
}

/// Adds the hourglass-control acceleration to every updated solid particle whose material
/// has `hourglass > 0` (gather over solid neighbours, eight at a time on the lanes of `isa`;
/// thread-count and instruction-set independent).
pub fn hourglass_forces<V: Vector>(
    p: &mut Particles<V>,
    list: &NeighbourList,
    kernel: &Kernel,
    models: &[SolidModel],
    vel_grad: &[[f64; 9]],
    isa: Isa,
) {
    let h = kernel.h;
    // ν ρ of each material (0 where off, or for total-Lagrangian solids)
    let nu_rho: Vec<f64> = models
        .iter()
        .map(|m| if m.total_lagrangian { 0.0 } else { m.hourglass * m.p_wave_speed() * h / 8.0 * m.rho0 })
        .collect();
    let Particles { kind, group, pos, vel, rho, mass, acc, .. } = p;
    let (kind, group) = (&*kind, &*group);
    assert!(vel_grad.len() >= kind.len(), "the lanes gather the velocity gradient of any neighbour");
    // per particle: ν ρ scaled to its density for updated solids, -1 for the particles the
    // term does not see (water, walls, total-Lagrangian solids)
    let nu: Vec<f64> = (0..kind.len())
        .into_par_iter()
        .with_min_len(4096)
        .map(|j| {
            let g = group[j] as usize;
            if kind[j] == Kind::Solid && !models[g].total_lagrangian {
                nu_rho[g] * rho[j] / models[g].rho0
            } else {
                -1.0
            }
        })
        .collect();
    let row = HourglassRow { pos, vel, rho, mass, nu: &nu, vel_grad, kernel, list };
    acc.par_iter_mut().enumerate().with_min_len(128).for_each(|(i, a_out)| {
        if kind[i] != Kind::Solid || nu_rho[group[i] as usize] == 0.0 {
            return;
        }
        *a_out += run(isa, HourglassRates(&row, i));
    });
}

/// What the hourglass pair terms of one particle read.
struct HourglassRow<'a, V: Vector> {
    pos: &'a [V],
    vel: &'a [V],
    rho: &'a [f64],
    mass: &'a [f64],
    nu: &'a [f64],
    vel_grad: &'a [[f64; 9]],
    kernel: &'a Kernel,
    list: &'a NeighbourList,
}

/// The hourglass acceleration of one particle, as a lane computation.
struct HourglassRates<'a, V: Vector>(&'a HourglassRow<'a, V>, usize);

impl<V: Vector> LaneFn for HourglassRates<'_, V> {
    type Output = V;
    #[inline(always)]
    fn call<L: Lanes>(self) -> V {
        let (c, i) = (self.0, self.1);
        let (zero, half) = (L::zero(), L::splat(0.5));
        let h = c.kernel.h;
        let eta2 = L::splat(0.01 * h * h);
        let (xi, vi) = (splat_vec::<L, V>(c.pos[i]), splat_vec::<L, V>(c.vel[i]));
        let (ni, rhoi) = (L::splat(c.nu[i]), L::splat(c.rho[i]));
        let li = &c.vel_grad[i];
        let mut a = [zero; 3];
        for g in c.list.groups::<L, V>(i) {
            let (idx, idx_v, idx_g) = (L::index(&g.js, 1), L::index(&g.js, V::DIM as u32), L::index(&g.js, 9));
            // SAFETY: the list holds particle indices, the padding is i
            let (vj, nj, rhoj, mj) = unsafe {
                (
                    gather_vec::<L, V>(c.vel, idx_v),
                    L::gather(c.nu.as_ptr(), idx),
                    L::gather(c.rho.as_ptr(), idx),
                    L::gather(c.mass.as_ptr(), idx),
                )
            };
            let (xij, r2) = g.separation::<V>(&xi, c.pos, idx_v);
            let seen = L::and(g.valid, L::splat(-0.5).lt(nj));
            let f = L::select(seen, r2.mul(c.kernel.grad_factor_lanes(r2.sqrt())).div(r2.add(eta2)), zero);
            let s = mj.mul(ni.add(nj)).div(rhoi.mul(rhoj)).mul(f);
            for axis in 0..V::DIM {
                // e_ij = v_ij - ½ (L_i + L_j) x_ij
                let mut lx = zero;
                for (b, x) in xij.iter().enumerate().take(V::DIM) {
                    let k = axis * 3 + b;
                    // SAFETY: as above (stride 9)
                    let lj = unsafe { L::gather(c.vel_grad.as_ptr().cast::<f64>().add(k), idx_g) };
                    lx = lx.add(L::splat(li[k]).add(lj).mul(*x));
                }
                let e = vi[axis].sub(vj[axis]).sub(half.mul(lx));
                a[axis] = a[axis].add(e.mul(s));
            }
        }
        sum_vec::<L, V>(&a)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_mean_gradient_explains_linear_and_quadratic_fields() {
        use glam::DVec2;
        // v = (a x + b y + ½ c x², d x + e y + f x y): gradients at two points, and the pair's
        // relative velocity, agree exactly
        let (a, b, c, d, e, f) = (0.3, -1.2, 0.7, 0.5, 0.1, -0.4);
        let v = |x: DVec2| DVec2::new(a * x.x + b * x.y + 0.5 * c * x.x * x.x, d * x.x + e * x.y + f * x.x * x.y);
        let l = |x: DVec2| [a + c * x.x, b, 0.0, d + f * x.y, e + f * x.x, 0.0, 0.0, 0.0, 0.0];
        let (xi, xj) = (DVec2::new(0.2, 0.1), DVec2::new(0.25, 0.04));
        let vij = v(xi) - v(xj);
        let pred = mean_gradient_times(&l(xi), &l(xj), xi - xj);
        assert!((vij - pred).length() < 1e-15, "{vij} vs {pred}");
    }
}
