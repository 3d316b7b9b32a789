//! The desktop app: a solver thread steps the simulation at full speed while the UI draws
//! the particles with wgpu, edits the scene's parameters live, plots and saves output.
//!
//! The solver library (`solver`, `case`, `output`) does not depend on this module; the app
//! drives the same `Simulation` through `Simulation::apply(Change)` and rebuilds it from the
//! edited `Scene` on reset.

mod automation;
pub mod colormap;
mod dialogs;
mod display;
mod edits;
pub mod fields;
pub mod flows;
mod launch;
mod panels;
mod picture;
pub mod plots;
pub mod renderer;
pub mod solver_thread;
mod tanah_app;
pub mod view;

pub use automation::{Script, Scripted};
pub use dialogs::write_png;
pub use display::{Display, RangeMode, data_range, default_point_size};
pub use edits::checked_scene;
pub use launch::{AppOptions, DEMO_CASES, DEMO_OVERRIDES, default_case, run};
pub use tanah_app::{Settings, TanahApp};
