//! Hourglass control of the updated-Lagrangian solids: a viscosity on the part of each pair's
//! relative velocity that the two particles' velocity gradients do not explain, and an
//! optional stiffness on the displacement that part has accumulated.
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
//!
//! A viscosity resists the modes' rate, not their accumulation: under a standing load the
//! particles still shuffle slowly and the loaded zone gives way at rest (a held plate loses
//! 12 % of its load in 3 s on the embankment, docs/seepage.md). The optional **hourglass
//! stiffness** (`hourglass_stiffness` ε_k) is the elastic counterpart, after Ganzenmüller's
//! (2015) stiffness on the deviation from the smooth deformation, for a body whose neighbours
//! change: each particle carries the displacement d_i it has made away from the velocity its
//! neighbours' gradients predict for it,
//!
//!   v̂_i = Σ_j V_j W_ij (v_j + L_j x_ij) / Σ_j V_j W_ij,   ḋ_i = v_i - v̂_i - (λ̇_i/ε_m) d_i,
//!
//! (zero for any linear velocity field; forgotten over a plastic strain ε_m = [`MEMORY`], so
//! that flowing soil rearranges freely while soil at rest holds d), and feels the same
//! operator as the viscosity on d instead of e:
//!
//!   a_i += Σ_j m_j (κ_i ρ_i + κ_j ρ_j)/(ρ_i ρ_j) (x_ij · ∇_i W_ij)/(r_ij² + 0.01 h²) (d_i - d_j),
//!   κ = ε_k G/ρ,
//!
//! a Laplacian of d with the shear wave speed's scale: equal and opposite pair terms, a
//! restoring force on the odd-even modes, none on a smooth displacement. It holds a load at
//! rest, but a slowly loaded embankment then oscillates by about ±8 % (docs/seepage.md): off
//! by default and in the built-in cases.

use crate::solver::core::kernel::Kernel;
use crate::solver::core::lanes::{Isa, LaneFn, Lanes, gather_vec, run, splat_vec, sum_vec};
use crate::solver::core::material::SolidModel;
use crate::solver::core::neighbour_list::NeighbourList;
use crate::solver::core::particles::{Kind, Particles};
use crate::solver::core::vector::Vector;
use rayon::prelude::*;

/// Does any updated-Lagrangian solid material ask for hourglass control?
pub fn wanted(models: &[SolidModel]) -> bool {
    models.iter().any(|m| !m.total_lagrangian && (m.hourglass > 0.0 || m.hourglass_stiffness > 0.0))
}

/// The plastic strain over which the hourglass displacement is forgotten, d ∝ e^{-λ/MEMORY}
/// (λ the accumulated plastic multiplier): a flowing soil rearranges its particles without
/// storing the rearrangement as a spring, while at rest (λ̇ = 0) d is held. A strain, not a
/// time, so that the term stays rate independent.
pub const MEMORY: f64 = 0.02;

/// The step limit of the explicit hyperviscosity and stiffness over the materials that use
/// them (∞ if none). Explicit diffusion needs dt <= C h²/ν; for the viscosity's form C = 1/80
/// was found to hold (the column collapse with ε_hg = 1 diverged at dt = 0.25 h/c_p and ran
/// at 0.1), so dt <= 0.1 h/(ε_hg c_p): at the default ε_hg = 0.1 it is h/c_p, far above the
/// CFL step. The stiffness's form has the same operator, ω² <= 80 κ/h², and the explicit
/// oscillator needs dt <= 2/ω; taken with a factor 1/2, dt <= h/√(80 κ): 0.8 h/c_s at
/// ε_k = 0.02, above the CFL step for ε_k below about 0.5 (an embankment run with ε_k = 0.5
/// diverged without this limit).
pub fn stable_dt(models: &[SolidModel], h: f64) -> f64 {
    let viscous = |m: &SolidModel| {
        if m.hourglass > 0.0 { 0.1 * h / (m.hourglass * m.p_wave_speed()) } else { f64::INFINITY }
    };
    let elastic = |m: &SolidModel| {
        let kappa = m.hourglass_stiffness * m.g / m.rho0;
        if kappa > 0.0 { h / (80.0 * kappa).sqrt() } else { f64::INFINITY }
    };
    models.iter().filter(|m| !m.total_lagrangian).map(|m| viscous(m).min(elastic(m))).fold(f64::INFINITY, f64::min)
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
/// has `hourglass > 0` or `hourglass_stiffness > 0` (gather over solid neighbours, eight at a
/// time on the lanes of `isa`; thread-count and instruction-set independent), and advances
/// each such particle's hourglass displacement d by this step (explicit, with the step's
/// velocities; forgotten over the plastic strain [`MEMORY`]).
pub fn hourglass_forces<V: Vector>(
    p: &mut Particles<V>,
    list: &NeighbourList,
    kernel: &Kernel,
    models: &[SolidModel],
    vel_grad: &[[f64; 9]],
    isa: Isa,
    dt: f64,
) {
    let h = kernel.h;
    // ν ρ and κ ρ of each material (0 where off, or for total-Lagrangian solids)
    let updated = |m: &SolidModel| !m.total_lagrangian;
    let nu_rho: Vec<f64> = models
        .iter()
        .map(|m| if updated(m) { m.hourglass * m.p_wave_speed() * h / 8.0 * m.rho0 } else { 0.0 })
        .collect();
    let kappa_rho: Vec<f64> =
        models.iter().map(|m| if updated(m) { m.hourglass_stiffness * m.g } else { 0.0 }).collect();
    let on: Vec<bool> = (0..models.len()).map(|g| nu_rho[g] > 0.0 || kappa_rho[g] > 0.0).collect();
    let Particles { kind, group, pos, vel, rho, mass, acc, hourglass_disp, plastic_rate, .. } = p;
    let (kind, group) = (&*kind, &*group);
    assert!(vel_grad.len() >= kind.len(), "the lanes gather the velocity gradient of any neighbour");
    // per particle: (ν ρ, κ ρ) scaled to its density for updated solids, ν ρ = -1 for the
    // particles the term does not see (water, walls, total-Lagrangian solids)
    let coefficients: Vec<[f64; 2]> = (0..kind.len())
        .into_par_iter()
        .with_min_len(4096)
        .map(|j| {
            let g = group[j] as usize;
            if kind[j] == Kind::Solid && updated(&models[g]) {
                let rho0 = models[g].rho0;
                [nu_rho[g] * rho[j] / rho0, kappa_rho[g] * rho[j] / rho0]
            } else {
                [-1.0, 0.0]
            }
        })
        .collect();
    let row =
        HourglassRow { pos, vel, rho, mass, coefficients: &coefficients, disp: hourglass_disp, vel_grad, kernel, list };
    // adds one particle's acceleration, returns the velocity its neighbours predict for it
    let add_rates = |(i, a): (usize, &mut V)| -> V {
        if kind[i] != Kind::Solid || !on[group[i] as usize] {
            return vel[i];
        }
        let (da, predicted) = run(isa, HourglassRates(&row, i));
        *a += da;
        predicted
    };
    if !kappa_rho.iter().any(|&k| k > 0.0) {
        acc.par_iter_mut().enumerate().with_min_len(128).for_each(|x| {
            add_rates(x);
        });
        return;
    }
    let predicted: Vec<V> = acc.par_iter_mut().enumerate().with_min_len(128).map(add_rates).collect();
    hourglass_disp.par_iter_mut().enumerate().with_min_len(4096).for_each(|(i, d)| {
        if kind[i] == Kind::Solid && kappa_rho[group[i] as usize] > 0.0 {
            // d' = v - v̂, forgotten as e^{-Δλ/MEMORY} over the step's plastic strain
            *d = (*d + (vel[i] - predicted[i]) * dt) * (-dt * plastic_rate[i] / MEMORY).exp();
        }
    });
}

/// What the hourglass pair terms of one particle read.
struct HourglassRow<'a, V: Vector> {
    pos: &'a [V],
    vel: &'a [V],
    rho: &'a [f64],
    mass: &'a [f64],
    vel_grad: &'a [[f64; 9]],
    kernel: &'a Kernel,
    list: &'a NeighbourList,
    /// (ν ρ, κ ρ) per particle, ν ρ = -1 for those the term does not see.
    coefficients: &'a [[f64; 2]],
    /// The hourglass displacement d per particle.
    disp: &'a [V],
}

/// The hourglass acceleration of one particle and the velocity its neighbours predict for
/// it, v̂_i, as a lane computation.
struct HourglassRates<'a, V: Vector>(&'a HourglassRow<'a, V>, usize);

impl<V: Vector> LaneFn for HourglassRates<'_, V> {
    type Output = (V, V);
    #[inline(always)]
    fn call<L: Lanes>(self) -> (V, V) {
        let (c, i) = (self.0, self.1);
        let (zero, half) = (L::zero(), L::splat(0.5));
        let h = c.kernel.h;
        let eta2 = L::splat(0.01 * h * h);
        let (xi, vi) = (splat_vec::<L, V>(c.pos[i]), splat_vec::<L, V>(c.vel[i]));
        let [nu_i, kappa_i] = c.coefficients[i];
        let (ni, ki, rhoi) = (L::splat(nu_i), L::splat(kappa_i), L::splat(c.rho[i]));
        // the stiffness and the prediction v̂ only where the material asks for them: without,
        // the pass is the viscosity alone, bit for bit
        let stiff = kappa_i > 0.0;
        let di = splat_vec::<L, V>(c.disp[i]);
        let li = &c.vel_grad[i];
        let coef = c.coefficients.as_ptr().cast::<f64>();
        let (mut a, mut vh, mut wsum) = ([zero; 3], [zero; 3], zero);
        for g in c.list.groups::<L, V>(i) {
            let (idx, idx_v, idx_g) = (L::index(&g.js, 1), L::index(&g.js, V::DIM as u32), L::index(&g.js, 9));
            let idx_c = L::index(&g.js, 2);
            // SAFETY: the list holds particle indices, the padding is i
            let (vj, nj, rhoj, mj) = unsafe {
                (
                    gather_vec::<L, V>(c.vel, idx_v),
                    L::gather(coef, idx_c),
                    L::gather(c.rho.as_ptr(), idx),
                    L::gather(c.mass.as_ptr(), idx),
                )
            };
            let (xij, r2) = g.separation::<V>(&xi, c.pos, idx_v);
            let seen = L::and(g.valid, L::splat(-0.5).lt(nj));
            let f = L::select(seen, r2.mul(c.kernel.grad_factor_lanes(r2.sqrt())).div(r2.add(eta2)), zero);
            let s = mj.mul(ni.add(nj)).div(rhoi.mul(rhoj)).mul(f);
            // SAFETY: as above (the gradients' stride 9)
            let lj = |k: usize| unsafe { L::gather(c.vel_grad.as_ptr().cast::<f64>().add(k), idx_g) };
            for axis in 0..V::DIM {
                // e_ij = v_ij - ½ (L_i + L_j) x_ij
                let mut lx = zero;
                for (b, x) in xij.iter().enumerate().take(V::DIM) {
                    let k = axis * 3 + b;
                    lx = lx.add(L::splat(li[k]).add(lj(k)).mul(*x));
                }
                let e = vi[axis].sub(vj[axis]).sub(half.mul(lx));
                a[axis] = a[axis].add(e.mul(s));
            }
            if stiff {
                // SAFETY: as above
                let (dj, kj) = unsafe { (gather_vec::<L, V>(c.disp, idx_v), L::gather(coef.add(1), idx_c)) };
                let sk = mj.mul(ki.add(kj)).div(rhoi.mul(rhoj)).mul(f);
                let w = L::select(seen, mj.div(rhoj).mul(c.kernel.w_lanes(r2.sqrt())), zero);
                wsum = wsum.add(w);
                for axis in 0..V::DIM {
                    a[axis] = a[axis].add(di[axis].sub(dj[axis]).mul(sk));
                    // v_j + L_j x_ij, the velocity j's gradient predicts at i
                    let mut ljx = zero;
                    for (b, x) in xij.iter().enumerate().take(V::DIM) {
                        ljx = ljx.add(lj(axis * 3 + b).mul(*x));
                    }
                    vh[axis] = vh[axis].add(w.mul(vj[axis].add(ljx)));
                }
            }
        }
        let ws = wsum.sum();
        let predicted = if ws > 0.0 { sum_vec::<L, V>(&vh) * (1.0 / ws) } else { c.vel[i] };
        (sum_vec::<L, V>(&a), predicted)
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
