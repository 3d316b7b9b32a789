//! The physics: a library with no dependency on the app or the CLI.
//!
//! Two floors: `core` (what every physics uses) and `physics` (one module per physics);
//! above them `pipeline` (the passes a scene needs), `simulation` (the state and the step
//! that dispatches the pipeline) and the small modules around the simulation.

pub mod core;
pub mod divergence;
pub mod physics;
pub mod pipeline;
pub mod settings;
pub mod simulation;
pub mod work;

pub use core::material::{Material, MaterialModel};
pub use core::vector::Vector;
pub use divergence::Divergence;
pub use physics::monitor::{Warning, WarningKind};
pub use physics::plate::{Plate, PlateMode, PlateState};
pub use settings::{Damping, Settings};
pub use simulation::{Change, DynamicState, Simulation};
