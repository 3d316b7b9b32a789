//! The material models: parameters and point-wise laws (equation of state, elasticity and
//! Drucker-Prager plasticity, permeability). The physics passes discretise them.

mod fluid;
mod porous;
mod solid;

pub use fluid::{EosKind, FluidModel};
pub use porous::{Porous, SeepageLaw};
pub use solid::{FlowRule, SolidModel, Yield, drucker_prager_constants};

/// A material of the scene.
#[derive(Clone, Debug, PartialEq)]
pub struct Material {
    /// Name from the case file.
    pub name: String,
    /// The physical model.
    pub model: MaterialModel,
}

impl Material {
    /// The fluid model, if this material is a fluid.
    pub fn fluid(&self) -> Option<&FluidModel> {
        match &self.model {
            MaterialModel::Fluid(f) => Some(f),
            MaterialModel::Solid(_) => None,
        }
    }

    /// The solid model, if this material is a soil or an elastic solid.
    pub fn solid(&self) -> Option<&SolidModel> {
        match &self.model {
            MaterialModel::Solid(s) => Some(s),
            MaterialModel::Fluid(_) => None,
        }
    }
}

/// The physical model of a material.
#[derive(Clone, Debug, PartialEq)]
pub enum MaterialModel {
    /// Weakly compressible fluid.
    Fluid(FluidModel),
    /// Elastic solid or Drucker-Prager soil.
    Solid(SolidModel),
}
