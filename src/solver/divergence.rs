//! The divergence guard: a run stops with the step, time, particle and cause.

use crate::solver::core::particles::Particles;
use crate::solver::core::vector::Vector;
use rayon::prelude::*;
use std::fmt;

/// Why a run stopped: the step, time, particle and cause.
#[derive(Clone, Debug, PartialEq)]
pub struct Divergence {
    /// Step number at which the problem was found.
    pub step: u64,
    /// Simulated time.
    pub time: f64,
    /// Original id of the particle.
    pub particle: u32,
    /// Its position (padded to 3 components).
    pub position: [f64; 3],
    /// What went wrong.
    pub cause: String,
}

impl fmt::Display for Divergence {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "run diverged at step {}, t = {:.6e} s: particle {} at ({:.4}, {:.4}, {:.4}): {}",
            self.step, self.time, self.particle, self.position[0], self.position[1], self.position[2], self.cause
        )
    }
}

impl std::error::Error for Divergence {}

impl Divergence {
    /// The divergence of particle `i` (its original id and position) at a step and time.
    pub fn of<V: Vector>(p: &Particles<V>, i: usize, step: u64, time: f64, cause: String) -> Self {
        Divergence { step, time, particle: p.id[i], position: p.pos[i].to_array3(), cause }
    }
}

/// The first free particle (in particle order, for any thread count) whose position,
/// velocity or density is not finite, or that left the box [lo, hi).
pub fn first_invalid<V: Vector>(p: &Particles<V>, lo: [f64; 3], hi: [f64; 3]) -> Option<(usize, &'static str)> {
    let cause = |i: usize| -> Option<&'static str> {
        if !p.kind[i].is_free() {
            None
        } else if !p.pos[i].is_finite_vec() {
            Some("position is not finite")
        } else if !p.vel[i].is_finite_vec() {
            Some("velocity is not finite")
        } else if !(p.rho[i].is_finite() && p.rho[i] > 0.0) {
            Some("density is not finite or not positive")
        } else if (0..V::DIM).any(|a| p.pos[i].get(a) < lo[a] || p.pos[i].get(a) >= hi[a]) {
            Some("left the simulation domain")
        } else {
            None
        }
    };
    // blocks of particles scanned serially (a task per particle costs more than the test)
    const BLOCK: usize = 4096;
    let n = p.len();
    (0..n.div_ceil(BLOCK))
        .into_par_iter()
        .find_map_first(|b| (b * BLOCK..((b + 1) * BLOCK).min(n)).find_map(|i| cause(i).map(|c| (i, c))))
}
