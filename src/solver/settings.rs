//! Solver settings that apply to the whole scene, and the settling damping.

use crate::solver::core::integrate::Scheme;
use crate::solver::core::material::{Material, MaterialModel};
use crate::solver::core::vector::Vector;
use crate::solver::physics::fluid::ContinuityForm;

/// Solver settings that apply to the whole scene.
#[derive(Clone, Debug, PartialEq)]
pub struct Settings<V: Vector> {
    /// Initial particle spacing.
    pub dx: f64,
    /// Integration scheme.
    pub scheme: Scheme,
    /// Verlet: an Euler step every this many steps.
    pub euler_every: u32,
    /// Factor C of the time-step limits.
    pub cfl: f64,
    /// Fixed time step (overrides the limits).
    pub fixed_dt: Option<f64>,
    /// Body force per unit mass.
    pub gravity: V,
    /// Gravity ramp time: g(t) = g (sin((t/t_r - 1/2) π) + 1)/2 for t < t_r.
    pub gravity_ramp: f64,
    /// Shepard filter interval in steps (0 = off).
    pub shepard_every: u32,
    /// XSPH ε (0 = off), for water and solids alike.
    pub xsph: f64,
    /// δ of the density diffusion term (0 = off; 0.1 is usual).
    pub density_diffusion: f64,
    /// Continuity form.
    pub continuity: ContinuityForm,
    /// A time step below this fraction of the first one counts as a collapse.
    pub dt_collapse: f64,
    /// Correct the kernel gradient in the solids' strain rate and spin.
    pub gradient_correction: bool,
    /// Geostatic damping of the solids: coefficient ξ and end time; a -= ξ √(E/(ρh²)) v.
    pub damping_soil: Damping,
    /// Damping of the water: coefficient ξ and end time; a -= ξ c0/h v.
    pub damping_water: Damping,
    /// Lower corner of the box the free particles must stay in.
    pub domain_min: [f64; 3],
    /// Upper corner of that box.
    pub domain_max: [f64; 3],
    /// Stop the run (as a divergence) when the unphysical-state monitor warns.
    pub strict: bool,
}

/// Linear viscous damping a -= D v while t < `until` (D from the coefficient, see `Settings`).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Damping {
    /// Dimensionless coefficient ξ (0 = off).
    pub coefficient: f64,
    /// End time (s).
    pub until: f64,
}

impl Damping {
    /// Is the damping on at time t?
    pub fn active(&self, t: f64) -> bool {
        self.coefficient > 0.0 && t < self.until
    }
}

impl<V: Vector> Settings<V> {
    /// Damping coefficients D per material at time t (zero where off), for smoothing length h:
    /// D = ξ √(E/(ρ h²)) for solids, ξ c0/h for fluids.
    pub fn damping_coefficients(&self, materials: &[Material], h: f64, t: f64) -> Vec<f64> {
        let (ds, dw) = (self.damping_soil, self.damping_water);
        materials
            .iter()
            .map(|m| match &m.model {
                MaterialModel::Solid(s) if ds.active(t) => ds.coefficient * (s.e / (s.rho0 * h * h)).sqrt(),
                MaterialModel::Fluid(f) if dw.active(t) => dw.coefficient * f.c0 / h,
                _ => 0.0,
            })
            .collect()
    }

    /// Is this step (number `step`) one of modified Verlet's Euler steps?
    pub fn euler_step(&self, step: u64) -> bool {
        self.euler_every > 0 && step.is_multiple_of(self.euler_every as u64)
    }
}
