//! One module per physics, each owning its per-step state and exposing its passes as
//! methods that take what they read and write. A physics module imports `core` only.

pub mod density_gradient;
pub mod fluid;
pub mod hourglass;
pub mod monitor;
pub mod open_boundary;
pub mod plate;
pub mod seepage;
pub mod soil;
pub mod total_lagrangian;
pub mod wall_contact;
pub mod walls;
pub mod wetting;
