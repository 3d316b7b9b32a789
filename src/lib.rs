//! tanah: Smoothed Particle Hydrodynamics for soil and water.
//!
//! The solver (`solver`) is independent of the front ends; `case` turns case files into
//! scenes and simulations, `output` writes VTK, CSV and JSON, `validate` compares runs
//! with analytic and experimental references, `kerr` is the Kerr foundation model set beside
//! the plate runs, and `app` (feature `app`, on by default) is
//! the desktop front end.

#[cfg(feature = "app")]
pub mod app;
pub mod bench;
pub mod case;
pub mod console;
pub mod kerr;
pub mod output;
pub mod plot;
pub mod precision;
pub mod runner;
pub mod signals;
pub mod solver;
pub mod stability;
pub mod validate;
