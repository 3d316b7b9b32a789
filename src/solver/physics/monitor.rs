//! The unphysical-state monitor: every [`EVERY`] steps it checks what the divergence guard
//! cannot see, a run that stays finite but goes wrong.
//!
//! - **Energy from nowhere.** With E = KE + U (kinetic plus stored elastic energy of the free
//!   particles) and W the work of gravity and of the plate on them, E - W can only fall
//!   (viscosity, plasticity, damping and drag dissipate). The monitor integrates
//!   W_g = ∫ g(t)·P dt with P = Σ m v (trapezoidal between checks) and W_plate = ∫ F ds,
//!   and warns when E - W rises above its lowest value by more than [`ENERGY_RISE`] of the
//!   energy in play (the largest E so far plus |W_g| + |W_plate|) at [`PERSIST`] checks in a
//!   row. Stored energy: soil and solids V (p²/(2K) + s:s/(4G)) (linear elasticity, σ the
//!   stress, p = -tr σ/3, s its deviator); water m_i/ρ_i p²/(2ρ0 c0²) with ρ_i its intrinsic
//!   density (the acoustic energy of the weakly compressible fluid). Walls that move with a
//!   prescribed velocity and reservoirs and drains do unknown work, so a scene with them
//!   skips this check.
//! - **Water too compressed.** The intrinsic density of a water particle outside
//!   [0.8, 1.2] ρ0: the weakly compressible model is meant for about 1 %.
//! - **Sound speed too low.** c0 below [`MACH_FACTOR`] = 5 times the speed of more than
//!   [`MACH_SHARE`] of the water particles (a few splash droplets do not count). The rule of
//!   docs/case-format.md is 10 (Mach 0.1, density errors near 1 %); the monitor warns at
//!   Mach 0.2, where they pass 4 % (∝ M²): the validated dam break, c0 = 10 √(g H), reaches
//!   Mach 0.18 at its front.
//!
//! Each kind warns once per run. The sums run in fixed chunks added in order, so that the
//! monitor's results do not depend on the thread count.

use crate::solver::core::material::FluidModel;
use crate::solver::core::material::SolidModel;
use crate::solver::core::particles::{Kind, Particles};
use crate::solver::core::tensor::Sym3;
use crate::solver::core::vector::Vector;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::fmt;

/// The monitor runs every this many steps.
pub const EVERY: u64 = 20;
/// Allowed rise of E - W above its minimum, as a fraction of the energy in play.
pub const ENERGY_RISE: f64 = 0.1;
/// Checks in a row the rise must last.
pub const PERSIST: u32 = 3;
/// Water density bounds, as ratios of ρ0.
pub const DENSITY_BOUNDS: [f64; 2] = [0.8, 1.2];
/// The sound speed must be at least this many times the water's speed (Mach 0.2).
pub const MACH_FACTOR: f64 = 5.0;
/// Share of the water particles above c0/[`MACH_FACTOR`] that counts as too fast.
pub const MACH_SHARE: f64 = 0.01;
const CHUNK: usize = 4096;

/// What the monitor found.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum WarningKind {
    /// Energy rose with no work done on the particles.
    EnergyGrowth,
    /// Water density outside its bounds.
    Density,
    /// Sound speed below 10 times the flow speed.
    SoundSpeed,
}

/// One warning: when, what, and the numbers.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Warning {
    /// Step at which it was found.
    pub step: u64,
    /// Simulated time (s).
    pub time: f64,
    /// Its kind.
    pub kind: WarningKind,
    /// Original id of the particle it concerns (energy: the fastest particle).
    pub particle: u32,
    /// The message, with the numbers and what to change.
    pub message: String,
}

impl fmt::Display for Warning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "step {}, t = {:.4e} s: {}", self.step, self.time, self.message)
    }
}

/// What the monitor reads of the simulation at a check.
pub struct Probe<'a, V: Vector> {
    /// The particles.
    pub particles: &'a Particles<V>,
    /// Solid models by material.
    pub solids: &'a [SolidModel],
    /// Fluid models by material.
    pub fluids: &'a [FluidModel],
    /// Porosity at each particle (empty without seepage): water's density is ρ/n.
    pub porosity: &'a [f64],
    /// Step and time.
    pub step: u64,
    /// Simulated time (s).
    pub time: f64,
    /// Gravity at the middle of the interval since the last check.
    pub gravity_mid: V,
    /// The plate's (settlement, force), if there is one.
    pub plate: Option<(f64, f64)>,
    /// Walls with a prescribed velocity do work the monitor cannot count.
    pub moving_walls: bool,
}

/// The monitor's state (part of a checkpoint).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Monitor {
    started: bool,
    last_time: f64,
    last_momentum: [f64; 3],
    last_plate: (f64, f64),
    work_gravity: f64,
    work_plate: f64,
    min_budget: f64,
    max_energy: f64,
    rising: u32,
    /// Warnings so far, in order.
    pub warnings: Vec<Warning>,
}

/// Per-chunk sums: kinetic, stored, momentum, water counts.
#[derive(Clone, Copy, Default)]
struct Sums {
    kinetic: f64,
    stored: f64,
    momentum: [f64; 3],
    water: usize,
    fast: usize,
    /// (|ρ/ρ0 - 1|, ρ/ρ0, particle index) of the worst water particle (none without water:
    /// a chunk with no water must not name a particle).
    worst_density: Option<(f64, f64, usize)>,
    /// (speed, c0) of the fastest water particle.
    fastest: (f64, f64),
    /// (speed, particle index) of the fastest free particle.
    fastest_any: (f64, usize),
}

impl Sums {
    fn add(mut self, o: Sums) -> Sums {
        self.kinetic += o.kinetic;
        self.stored += o.stored;
        for a in 0..3 {
            self.momentum[a] += o.momentum[a];
        }
        self.water += o.water;
        self.fast += o.fast;
        // the larger deviation wins; a NaN one (the divergence guard's case) loses to any other
        self.worst_density = match (self.worst_density, o.worst_density) {
            (Some(a), Some(b)) if !(b.0 > a.0 || a.0.is_nan()) => Some(a),
            (a, None) => a,
            (_, b) => b,
        };
        if o.fastest.0 > self.fastest.0 {
            self.fastest = o.fastest;
        }
        if o.fastest_any.0 > self.fastest_any.0 {
            self.fastest_any = o.fastest_any;
        }
        self
    }
}

/// Linear-elastic energy density of a stress: p²/(2K) + s:s/(4G).
fn elastic_energy_density(s: &Sym3, k: f64, g: f64) -> f64 {
    let p = -(s[0] + s[1] + s[2]) / 3.0;
    let (dx, dy, dz) = (s[0] + p, s[1] + p, s[2] + p);
    let ss = dx * dx + dy * dy + dz * dz + 2.0 * (s[3] * s[3] + s[4] * s[4] + s[5] * s[5]);
    let mut u = 0.0;
    if k > 0.0 {
        u += p * p / (2.0 * k);
    }
    if g > 0.0 {
        u += ss / (4.0 * g);
    }
    u
}

fn sums<V: Vector>(pr: &Probe<V>) -> Sums {
    let p = pr.particles;
    let one = |i: usize| {
        let mut s = Sums::default();
        let m = p.mass[i];
        let v = p.vel[i];
        s.kinetic = 0.5 * m * v.length_squared();
        s.fastest_any = (v.length(), i);
        for a in 0..V::DIM {
            s.momentum[a] = m * v.get(a);
        }
        let group = p.group[i] as usize;
        match p.kind[i] {
            Kind::Solid => {
                if let Some(model) = pr.solids.get(group) {
                    s.stored = m / p.rho[i] * elastic_energy_density(&p.stress[i], model.k, model.g);
                }
            }
            Kind::Fluid => {
                if let Some(model) = pr.fluids.get(group).filter(|f| f.rho0 > 0.0 && f.c0 > 0.0) {
                    let n = pr.porosity.get(i).copied().unwrap_or(1.0).max(1e-9);
                    let rho = p.rho[i] / n;
                    let pressure = p.pressure[i];
                    s.stored = m / rho * pressure * pressure / (2.0 * model.rho0 * model.c0 * model.c0);
                    let ratio = rho / model.rho0;
                    s.water = 1;
                    s.worst_density = Some(((ratio - 1.0).abs(), ratio, i));
                    let speed = v.length();
                    s.fastest = (speed, model.c0);
                    s.fast = usize::from(speed * MACH_FACTOR > model.c0);
                }
            }
            Kind::Wall => {}
        }
        s
    };
    let chunks: Vec<Sums> = (0..p.len())
        .into_par_iter()
        .step_by(CHUNK)
        .map(|start| {
            (start..(start + CHUNK).min(p.len()))
                .filter(|&i| p.kind[i].is_free())
                .map(one)
                .fold(Sums::default(), Sums::add)
        })
        .collect();
    chunks.into_iter().fold(Sums::default(), Sums::add)
}

impl Monitor {
    /// Time of the last check (0 before the first).
    pub fn last_time(&self) -> f64 {
        self.last_time
    }

    /// Checks the state; returns the warnings found at this check (each kind at most once
    /// per run).
    pub fn check<V: Vector>(&mut self, pr: &Probe<V>) -> Vec<Warning> {
        let s = sums(pr);
        let mut found = Vec::new();
        let mut warn = |kind: WarningKind, index: usize, message: String| {
            if !self.warnings.iter().any(|w| w.kind == kind) {
                let particle = pr.particles.id.get(index).copied().unwrap_or(0);
                let w = Warning { step: pr.step, time: pr.time, kind, particle, message };
                self.warnings.push(w.clone());
                found.push(w);
            }
        };
        let energy = s.kinetic + s.stored;
        if self.started {
            let dt = pr.time - self.last_time;
            let mut work = 0.0;
            for a in 0..V::DIM {
                work += pr.gravity_mid.get(a) * 0.5 * (s.momentum[a] + self.last_momentum[a]);
            }
            self.work_gravity += work * dt;
            if let Some((settlement, force)) = pr.plate {
                self.work_plate += 0.5 * (force + self.last_plate.1) * (settlement - self.last_plate.0);
            }
        }
        let budget = energy - self.work_gravity - self.work_plate;
        if !self.started {
            self.min_budget = budget;
        }
        self.min_budget = self.min_budget.min(budget);
        self.max_energy = self.max_energy.max(energy);
        let in_play = self.max_energy + self.work_gravity.abs() + self.work_plate.abs();
        let rise = budget - self.min_budget;
        if !pr.moving_walls && in_play > 0.0 && rise > ENERGY_RISE * in_play {
            self.rising += 1;
        } else {
            self.rising = 0;
        }
        if self.rising >= PERSIST {
            warn(
                WarningKind::EnergyGrowth,
                s.fastest_any.1,
                format!(
                    "the energy grew by {rise:.3e} J{} ({:.0} % of the {in_play:.3e} in play) with no work done on the \
                     particles: a numerical instability (kinetic energy now {:.3e}); lower solver.cfl, or check the \
                     artificial stress and hourglass control of stiff soil",
                    if V::DIM == 2 { "/m" } else { "" },
                    100.0 * rise / in_play,
                    s.kinetic
                ),
            );
        }
        if let Some((dev, ratio, i)) = s.worst_density
            && !(DENSITY_BOUNDS[0]..=DENSITY_BOUNDS[1]).contains(&ratio)
            && dev.is_finite()
        {
            warn(
                WarningKind::Density,
                i,
                format!(
                    "water particle {} has density {ratio:.3} rho0, outside [{}, {}]: the sound speed is too low for \
                     this flow (raise sound_speed)",
                    pr.particles.id[i], DENSITY_BOUNDS[0], DENSITY_BOUNDS[1]
                ),
            );
        }
        if s.water > 0 && s.fast as f64 > MACH_SHARE * s.water as f64 {
            warn(
                WarningKind::SoundSpeed,
                s.fastest_any.1,
                format!(
                    "sound_speed {:.4} m/s is below {MACH_FACTOR} times the speed of {} of {} water particles \
                     (fastest {:.4} m/s): raise sound_speed to at least {:.4} m/s",
                    s.fastest.1,
                    s.fast,
                    s.water,
                    s.fastest.0,
                    MACH_FACTOR * s.fastest.0
                ),
            );
        }
        self.started = true;
        self.last_time = pr.time;
        self.last_momentum = s.momentum;
        if let Some(p) = pr.plate {
            self.last_plate = p;
        }
        found
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn elastic_energy_of_a_uniaxial_stress_is_sigma_squared_over_2e() {
        // σ_xx = σ alone: U = σ²/(2E) for any ν
        let (e, nu) = (1e7, 0.3);
        let k = e / (3.0 * (1.0 - 2.0 * nu));
        let g = e / (2.0 * (1.0 + nu));
        let sigma = 1e4;
        let u = elastic_energy_density(&[sigma, 0.0, 0.0, 0.0, 0.0, 0.0], k, g);
        assert!((u - sigma * sigma / (2.0 * e)).abs() < 1e-12 * u, "{u}");
    }
}
