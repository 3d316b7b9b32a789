//! The physics: a library with no dependency on the app or the CLI.

pub mod boundary;
pub mod density_gradient;
pub mod fluid;
pub mod hourglass;
pub mod integrate;
pub mod kernel;
pub mod lanes;
pub mod monitor;
pub mod neighbour_list;
pub mod neighbours;
pub mod particles;
pub mod pipeline;
pub mod plate;
pub mod seepage;
pub mod simulation;
pub mod soil;
pub mod total_lagrangian;
pub mod vector;

pub use monitor::{Warning, WarningKind};
pub use plate::{Plate, PlateMode, PlateState};
pub use simulation::{Change, Damping, Divergence, DynamicState, Material, MaterialModel, Settings, Simulation};
pub use vector::Vector;
