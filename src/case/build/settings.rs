//! The solver settings of a scene.

use crate::case::scene::{DampingEntry, Scene};
use crate::solver::core::integrate::Scheme;
use crate::solver::{Damping, Settings, Vector};

/// The settings of `[solver]` and `[damping]`, with the domain's corners `lo` and `hi`.
pub fn settings<V: Vector>(scene: &Scene, gravity: V, lo: [f64; 3], hi: [f64; 3]) -> Settings<V> {
    let sv = &scene.solver;
    Settings {
        dx: sv.dx,
        scheme: sv.scheme,
        euler_every: if sv.scheme == Scheme::Verlet { sv.euler_every } else { 0 },
        cfl: sv.cfl,
        fixed_dt: sv.dt,
        gravity,
        gravity_ramp: sv.gravity_ramp,
        shepard_every: sv.shepard_every,
        xsph: sv.xsph,
        density_diffusion: sv.density_diffusion,
        gradient_correction: sv.gradient_correction,
        continuity: sv.continuity,
        dt_collapse: 1e-4,
        damping_soil: damping(scene.damping.soil),
        damping_water: damping(scene.damping.water),
        domain_min: lo,
        domain_max: hi,
        strict: sv.strict,
    }
}

fn damping(d: Option<DampingEntry>) -> Damping {
    d.map_or(Damping::default(), |d| Damping { coefficient: d.coefficient, until: d.until })
}
