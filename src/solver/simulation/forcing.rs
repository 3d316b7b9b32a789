//! Benchmark forcing: work a scene's pipeline leaves out, put back to measure what leaving it
//! out saves (`tanah bench`).

use super::Simulation;
use crate::solver::core::pair_inputs::SolidInputs;
use crate::solver::core::vector::Vector;
use crate::solver::pipeline::{Pipeline, Skipped};

impl<V: Vector> Simulation<V> {
    /// The kinds of work this scene's pipeline leaves out (each can be [`force`](Self::force)d).
    pub fn skipped(&self) -> Vec<Skipped> {
        let f = self.scene_features();
        Skipped::ALL.into_iter().filter(|w| w.applies(&f)).collect()
    }

    /// Forces work that the scene's pipeline leaves out back into every step, for the
    /// benchmark rows that measure what leaving it out saves (`tanah bench`). Returns false,
    /// changing nothing, where the scene does that work anyway. The forced passes find nothing
    /// to do, so the results stay bitwise the same (test); a later [`Change`] of a material
    /// re-assembles the scene's own pipeline.
    pub fn force(&mut self, what: Skipped) -> bool {
        let mut f = self.scene_features();
        if !what.applies(&f) {
            return false;
        }
        what.force(&mut f);
        self.pipeline = Pipeline::assemble(f);
        let n = self.particles.len();
        match what {
            Skipped::IdleWalls => self.neighbour_list.every_wall = true,
            Skipped::SolidPasses => self.soil.inputs = SolidInputs::zeroed(n),
            Skipped::FluidPasses | Skipped::MoveWalls => {}
        }
        true
    }
}
