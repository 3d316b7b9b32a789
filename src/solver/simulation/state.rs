//! The dynamic state of a simulation: what a checkpoint holds to continue bit for bit.

use super::Simulation;
use crate::solver::core::particles::{Kind, Particles};
use crate::solver::core::vector::Vector;
use crate::solver::physics::monitor::Monitor;
use crate::solver::physics::open_boundary::Flows;
use crate::solver::physics::plate::Plate;
use serde::{Deserialize, Serialize};

/// What changes as a simulation runs: with the scene it was built from, everything a
/// resumed run needs to continue bit for bit (a checkpoint). The rest of [`Simulation`] is
/// either built from the scene (models, walls, settings, the total-Lagrangian reference
/// neighbourhoods) or recomputed by every step (grid, pair inputs, seepage pairs).
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(bound = "")]
pub struct DynamicState<V: Vector> {
    /// Particle state, in the current (sorted) order.
    pub particles: Particles<V>,
    /// Simulated time.
    pub time: f64,
    /// Steps taken.
    pub step: u64,
    /// Last time step.
    pub dt: f64,
    /// The first time step (the collapse check's reference).
    pub first_dt: Option<f64>,
    /// Largest acceleration of the last step (the next step's force limit).
    pub a_max: f64,
    /// The plate's kinematics.
    pub plate: Option<Plate<V>>,
    /// The unphysical-state monitor.
    pub monitor: Monitor,
    /// The reservoirs' and drains' running state.
    pub flows: Option<Flows>,
    /// The wetting front's offsets, by particle id (seepage).
    pub wetting: Vec<(u32, f64)>,
}

impl<V: Vector> Simulation<V> {
    /// A copy of what changes as the simulation runs (for a checkpoint).
    pub fn dynamic_state(&self) -> DynamicState<V> {
        DynamicState {
            particles: self.particles.clone(),
            time: self.time,
            step: self.step,
            dt: self.dt,
            first_dt: self.first_dt,
            a_max: self.a_max,
            plate: self.plate.clone(),
            monitor: self.monitor.clone(),
            flows: self.open.as_ref().map(|o| o.flows.clone()),
            wetting: self.wetting.offsets.iter().map(|(&k, &v)| (k, v)).collect(),
        }
    }

    /// Continues from a [`dynamic_state`](Self::dynamic_state) of a simulation built from the
    /// same scene; refuses a state whose particles or plate do not match this one's.
    pub fn restore(&mut self, state: DynamicState<V>) -> Result<(), String> {
        let (mine, theirs) = (&self.particles, &state.particles);
        let mut ids: Vec<u32> = theirs.id.clone();
        ids.sort_unstable();
        match (&self.open, &state.flows) {
            // water comes and goes: the walls and solids are the scene's, the ids unique
            (Some(o), Some(f)) => {
                let fixed = |p: &Particles<V>| p.len() - p.count(Kind::Fluid);
                if fixed(theirs) != fixed(mine) || ids.windows(2).any(|w| w[0] == w[1]) {
                    return Err("the particle ids are not those of the scene".into());
                }
                if f.schedules.len() != o.reservoirs.len() || f.drained.len() != o.drains.len() {
                    return Err("the reservoirs and drains do not match the scene's".into());
                }
            }
            (None, None) => {
                if theirs.len() != mine.len() {
                    return Err(format!("{} particles, but the scene builds {}", theirs.len(), mine.len()));
                }
                if ids.iter().enumerate().any(|(k, &id)| id as usize != k) {
                    return Err("the particle ids are not those of the scene".into());
                }
            }
            _ => return Err("the reservoirs and drains do not match the scene's".into()),
        }
        if state.plate.is_some() != self.plate.is_some() {
            return Err("the plate does not match the scene's".into());
        }
        if !state.wetting.is_empty() && self.seepage.is_none() {
            return Err("wetting-front offsets, but the scene has no seepage".into());
        }
        if state.wetting.iter().any(|(id, _)| ids.binary_search(id).is_err()) {
            return Err("a wetting-front offset names no particle of the state".into());
        }
        self.particles = state.particles;
        self.time = state.time;
        self.step = state.step;
        self.dt = state.dt;
        self.first_dt = state.first_dt;
        self.a_max = state.a_max;
        self.plate = state.plate;
        self.monitor = state.monitor;
        if let (Some(o), Some(f)) = (self.open.as_mut(), state.flows) {
            o.flows = f;
        }
        self.wetting.offsets = state.wetting.into_iter().collect();
        Ok(())
    }
}
