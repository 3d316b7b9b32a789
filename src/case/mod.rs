//! Case files: find and [`load`] (parse → check) → [`Scene`] → [`build`] → [`AnySimulation`].

pub mod build;
pub mod builtin;
pub mod check;
pub mod load;
pub mod message;
mod parse;
pub mod presets;
pub mod scene;

pub use build::{AnySimulation, build, material_model};
pub use load::{CaseError, CaseSource, find_case, load, load_scene};
pub use scene::Scene;
