//! Process-wide counters of the work done by every simulation, for the benchmarks that time
//! runs whose simulations they do not see (a validation case's).

use std::sync::atomic::{AtomicU64, Ordering};

/// Steps and particle-steps taken by every simulation of the process: benchmarks read the
/// difference around a run whose simulations they do not see (a validation case's).
pub struct Work {
    /// Steps.
    pub steps: AtomicU64,
    /// Particle-steps (all particles, walls included).
    pub particle_steps: AtomicU64,
}

/// The process's [`Work`] counters.
pub static WORK: Work = Work { steps: AtomicU64::new(0), particle_steps: AtomicU64::new(0) };

impl Work {
    /// Counts one step of `particles` particles.
    pub fn add_step(&self, particles: usize) {
        self.steps.fetch_add(1, Ordering::Relaxed);
        self.particle_steps.fetch_add(particles as u64, Ordering::Relaxed);
    }
}
