//! Live edits: the parameters a running simulation takes between two steps, through one path.

use super::Simulation;
use crate::solver::core::material::MaterialModel;
use crate::solver::core::vector::Vector;
use crate::solver::pipeline::Pipeline;
use crate::solver::settings::Damping;

/// A parameter change applied to a running simulation between two steps.
#[derive(Clone, Debug, PartialEq)]
pub enum Change {
    /// Replace the model of material `index` (same kind: fluid stays fluid, solid stays solid).
    Material {
        /// Index into `Simulation::materials`.
        index: usize,
        /// The new model.
        model: MaterialModel,
    },
    /// New soil damping (coefficient, end time).
    DampingSoil(Damping),
    /// New water damping (coefficient, end time).
    DampingWater(Damping),
    /// New time-step factor (CFL number).
    Cfl(f64),
    /// New constant downward speed of a velocity-driven plate (m/s).
    PlateSpeed(f64),
    /// A reservoir's level held from now on (m), replacing its schedule.
    ReservoirLevel {
        /// Index of the reservoir, in the case's order.
        index: usize,
        /// The new level (m, within the domain's height).
        level: f64,
    },
}

impl<V: Vector> Simulation<V> {
    /// Applies a live parameter change between steps: the one path the app and scripts use.
    pub fn apply(&mut self, change: Change) -> Result<(), String> {
        match change {
            Change::Material { index, model } => {
                if index >= self.materials.len() {
                    return Err(format!("material {index}: the scene has {} materials", self.materials.len()));
                }
                let same_kind = matches!(
                    (&self.materials[index].model, &model),
                    (MaterialModel::Fluid(_), MaterialModel::Fluid(_))
                        | (MaterialModel::Solid(_), MaterialModel::Solid(_))
                );
                if !same_kind {
                    return Err(format!("material {index}: a fluid cannot become a solid or back (reset instead)"));
                }
                if let (MaterialModel::Solid(old), MaterialModel::Solid(new)) = (&self.materials[index].model, &model)
                    && old.total_lagrangian != new.total_lagrangian
                {
                    return Err(format!(
                        "material {index}: the formulation cannot change while running (reset instead)"
                    ));
                }
                if let (MaterialModel::Solid(old), MaterialModel::Solid(new)) = (&self.materials[index].model, &model)
                    && old.porous.is_some() != new.porous.is_some()
                {
                    return Err(format!(
                        "material {index}: porosity cannot be added or removed while running (reset instead)"
                    ));
                }
                match &model {
                    MaterialModel::Fluid(f) => self.fluid.models[index] = f.clone(),
                    MaterialModel::Solid(s) => self.soil.models[index] = s.clone(),
                }
                self.materials[index].model = model;
                // hourglass control switched on or off changes the passes
                self.pipeline = Pipeline::assemble(self.scene_features());
            }
            Change::DampingSoil(d) => self.settings.damping_soil = d,
            Change::DampingWater(d) => self.settings.damping_water = d,
            Change::PlateSpeed(v) => match self.plate.as_mut() {
                Some(p) => p.set_speed(v)?,
                None => return Err("this scene has no plate".into()),
            },
            Change::ReservoirLevel { index, level } => {
                let (lo, hi) = (self.settings.domain_min[V::DIM - 1], self.settings.domain_max[V::DIM - 1]);
                let Some(o) = self.open.as_mut().filter(|o| index < o.reservoirs.len()) else {
                    return Err(format!("reservoir {index}: the scene has no such reservoir"));
                };
                if !(level.is_finite() && level >= lo && level <= hi) {
                    return Err(format!("level {level} m: allowed within the domain's height [{lo}, {hi}] m"));
                }
                o.set_level(index, self.time, level);
            }
            Change::Cfl(c) => {
                if !(c > 0.0 && c <= 1.0) {
                    return Err(format!("CFL factor {c}: allowed 0 < cfl <= 1"));
                }
                self.settings.cfl = c;
            }
        }
        Ok(())
    }
}
