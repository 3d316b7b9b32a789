//! Time integration and time-step control.
//!
//! - Modified Verlet (Verlet 1967, as in DualSPHysics): x ← x + dt v + dt²/2 a,
//!   v ← v(n-1) + 2 dt a, ρ ← ρ(n-1) + 2 dt dρ/dt; every `euler_every` steps an Euler step
//!   v ← v + dt a, ρ ← ρ + dt dρ/dt decouples the two interleaved sequences.
//! - Leapfrog, half-step form: v(n+½) = v(n-½) + dt a(n), x(n+1) = x(n) + dt v(n+½); the
//!   rates of the next step are evaluated at the predicted v(n+1) = v(n+½) + dt/2 a(n).
//!   The first step starts from v(-½) = v(0) - dt/2 a(0).
//! - Time step: dt = C min(h/(c_max + v_max), h²/(2 ν_max), sqrt(h/a_max)); with C = 0.25
//!   these are the usual limits 0.25 h/(c+v), 0.125 h²/ν and 0.25 sqrt(h/|a|).

use super::particles::Particles;
use super::vector::Vector;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Time integration scheme.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Scheme {
    /// Modified Verlet with an Euler step every N steps.
    #[default]
    Verlet,
    /// Leapfrog (half-step form).
    Leapfrog,
}

/// The stable time step for the given maxima (see the module documentation).
pub fn stable_dt(cfl: f64, h: f64, c_max: f64, v_max: f64, nu_max: f64, a_max: f64) -> f64 {
    let mut dt = h / (c_max + v_max);
    if nu_max > 0.0 {
        dt = dt.min(0.5 * h * h / nu_max);
    }
    if a_max > 0.0 {
        dt = dt.min((h / a_max).sqrt());
    }
    cfl * dt
}

/// Advances the free particles by one step of the scheme. `first` marks the very first step
/// (leapfrog's start-up half kick); `euler` requests Verlet's Euler step.
pub fn advance<V: Vector>(p: &mut Particles<V>, scheme: Scheme, dt: f64, euler: bool, first: bool) {
    let Particles { kind, pos, vel, rho, vel_aux, rho_aux, acc, drho, xsph, .. } = p;
    let (kind, acc, drho, xsph) = (&*kind, &*acc, &*drho, &*xsph);
    pos.par_iter_mut()
        .zip(vel.par_iter_mut())
        .zip(rho.par_iter_mut())
        .zip(vel_aux.par_iter_mut())
        .zip(rho_aux.par_iter_mut())
        .enumerate()
        .with_min_len(512)
        .for_each(|(i, ((((x, v), r), va), ra))| {
            if !kind[i].is_free() {
                return;
            }
            let (a, d) = (acc[i], drho[i]);
            (*x, *v, *va) = advance_point(scheme, *x, *v, *va, a, xsph[i], dt, euler, first);
            match scheme {
                Scheme::Verlet => {
                    let rn = if euler { *r + d * dt } else { *ra + d * (2.0 * dt) };
                    *ra = *r;
                    *r = rn;
                }
                Scheme::Leapfrog => {
                    if first {
                        *ra = *r - d * (0.5 * dt);
                    }
                    *ra += d * dt;
                    *r = *ra + d * (0.5 * dt);
                }
            }
        });
}

/// One step of the scheme for a point with position x, velocity v, the scheme's auxiliary
/// velocity va (v(n-1) for Verlet, v(n-½) for leapfrog), acceleration a and an extra drift
/// velocity (XSPH); returns the new (x, v, va). Used for particles and the rigid plate.
#[allow(clippy::too_many_arguments)]
#[inline]
pub fn advance_point<V: Vector>(
    scheme: Scheme,
    x: V,
    v: V,
    va: V,
    a: V,
    drift: V,
    dt: f64,
    euler: bool,
    first: bool,
) -> (V, V, V) {
    match scheme {
        Scheme::Verlet => {
            let x = x + (v + drift) * dt + a * (0.5 * dt * dt);
            let vn = if euler { v + a * dt } else { va + a * (2.0 * dt) };
            (x, vn, v)
        }
        Scheme::Leapfrog => {
            let va = if first { v - a * (0.5 * dt) } else { va } + a * dt;
            (x + (va + drift) * dt, va + a * (0.5 * dt), va)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solver::core::particles::Kind;
    use glam::DVec2;

    fn one(a: DVec2, v0: DVec2) -> Particles<DVec2> {
        let mut p = Particles::default();
        p.push(Kind::Fluid, 0, DVec2::new(1.0, 2.0), v0, 1000.0, 1.0);
        p.acc[0] = a;
        p.drho[0] = 3.0;
        p
    }

    #[test]
    fn verlet_euler_step_and_verlet_step() {
        let a = DVec2::new(0.5, -9.81);
        let v0 = DVec2::new(1.0, 0.0);
        let dt = 0.01;
        let mut p = one(a, v0);
        advance(&mut p, Scheme::Verlet, dt, true, true);
        let x1 = DVec2::new(1.0, 2.0) + v0 * dt + a * (0.5 * dt * dt);
        assert!((p.pos[0] - x1).length() < 1e-15);
        assert!((p.vel[0] - (v0 + a * dt)).length() < 1e-15);
        assert!((p.rho[0] - (1000.0 + 3.0 * dt)).abs() < 1e-12);
        // A second, non-Euler step uses the level n-1: v2 = v0 + 2 dt a.
        advance(&mut p, Scheme::Verlet, dt, false, false);
        assert!((p.vel[0] - (v0 + a * (2.0 * dt))).length() < 1e-14);
        assert!((p.rho[0] - (1000.0 + 6.0 * dt)).abs() < 1e-12);
        // Constant acceleration: Verlet positions are exact.
        let x2 = DVec2::new(1.0, 2.0) + v0 * (2.0 * dt) + a * (0.5 * 4.0 * dt * dt);
        assert!((p.pos[0] - x2).length() < 1e-14);
    }

    #[test]
    fn leapfrog_is_exact_for_constant_acceleration() {
        let a = DVec2::new(0.0, -9.81);
        let v0 = DVec2::new(2.0, 1.0);
        let dt = 0.02;
        let mut p = one(a, v0);
        for k in 0..5 {
            advance(&mut p, Scheme::Leapfrog, dt, false, k == 0);
        }
        let t = 5.0 * dt;
        let x = DVec2::new(1.0, 2.0) + v0 * t + a * (0.5 * t * t);
        assert!((p.pos[0] - x).length() < 1e-13, "{:?} vs {:?}", p.pos[0], x);
        assert!((p.vel[0] - (v0 + a * t)).length() < 1e-13);
    }

    #[test]
    fn walls_are_not_integrated() {
        let mut p = Particles::<DVec2>::default();
        p.push(Kind::Wall, 0, DVec2::ZERO, DVec2::ZERO, 1000.0, 1.0);
        p.acc[0] = DVec2::new(1.0, 1.0);
        advance(&mut p, Scheme::Verlet, 0.1, true, true);
        assert_eq!(p.pos[0], DVec2::ZERO);
    }

    #[test]
    fn time_step_takes_the_smallest_limit() {
        assert!((stable_dt(0.25, 0.1, 10.0, 0.0, 0.0, 0.0) - 0.0025).abs() < 1e-15);
        assert!((stable_dt(0.25, 0.1, 10.0, 0.0, 1.0, 0.0) - 0.25 * 0.005).abs() < 1e-15);
        assert!((stable_dt(0.25, 0.1, 1.0, 0.0, 0.0, 1000.0) - 0.25 * 0.01).abs() < 1e-15);
    }
}
