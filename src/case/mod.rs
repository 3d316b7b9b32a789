//! Case files: [`find_case`] → [`load`] (parse → check) → [`Scene`] → [`build`] → [`AnySimulation`].

pub mod build;
pub mod builtin;
pub mod check;
pub mod load;
pub mod message;
mod parse;
pub mod presets;
pub mod scene;
pub mod source;

pub use build::{AnySimulation, build, material_model};
pub use load::{load, load_scene};
pub use message::CaseError;
pub use scene::Scene;
pub use source::{CaseSource, find_case};
