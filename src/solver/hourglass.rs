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
use super::neighbours::Neighbours;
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

/// ½ (L_i + L_j) x_ij for row-major 3x3 gradients.
#[inline(always)]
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
/// has `hourglass > 0` (gather over solid neighbours; thread-count independent).
pub fn hourglass_forces<V: Vector, N: Neighbours>(
    p: &mut Particles<V>,
    grid: &N,
    kernel: &Kernel,
    models: &[SolidModel],
    vel_grad: &[[f64; 9]],
) {
    let h = kernel.h;
    let eta2 = 0.01 * h * h;
    // ν ρ of each material (0 where off, or for total-Lagrangian solids)
    let nu_rho: Vec<f64> = models
        .iter()
        .map(|m| if m.total_lagrangian { 0.0 } else { m.hourglass * m.p_wave_speed() * h / 8.0 * m.rho0 })
        .collect();
    let Particles { kind, group, pos, vel, rho, mass, acc, .. } = p;
    let (kind, group, pos, vel, rho, mass) = (&*kind, &*group, &*pos, &*vel, &*rho, &*mass);
    acc.par_iter_mut().enumerate().with_min_len(128).for_each(|(i, a_out)| {
        if kind[i] != Kind::Solid || nu_rho[group[i] as usize] == 0.0 {
            return;
        }
        // the material's ν ρ scaled to the particle's density
        let mi = &models[group[i] as usize];
        let ni = nu_rho[group[i] as usize] * rho[i] / mi.rho0;
        let mut a = V::ZERO;
        grid.for_each_neighbour(pos, i, |j, xij, r2| {
            if kind[j] != Kind::Solid || models[group[j] as usize].total_lagrangian {
                return;
            }
            let nj = nu_rho[group[j] as usize] * rho[j] / models[group[j] as usize].rho0;
            let e = (vel[i] - vel[j]) - mean_gradient_times(&vel_grad[i], &vel_grad[j], xij);
            let f = r2 * kernel.grad_factor(r2.sqrt()) / (r2 + eta2);
            a += e * (mass[j] * (ni + nj) / (rho[i] * rho[j]) * f);
        });
        *a_out += a;
    });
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
