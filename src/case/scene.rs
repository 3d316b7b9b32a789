//! `Scene`: the plain data of a case file. Everything a user can set lives here, so the CLI's
//! `--set key=value` and (later) the app edit the same structure.
//!
//! The file format is documented in `docs/case-format.md`.

use crate::solver::boundary::Slip;
use crate::solver::fluid::{ContinuityForm, EosKind};
use crate::solver::integrate::Scheme;
use crate::solver::kernel::KernelKind;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// A whole case file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// Short name, used for output file names.
    pub name: String,
    /// One line saying what the case is.
    #[serde(default)]
    pub description: String,
    /// 2 or 3.
    pub dimension: usize,
    /// Simulation box and periodic axes.
    #[serde(default)]
    pub domain: Domain,
    /// Numerical settings.
    pub solver: SolverSpec,
    /// Output settings.
    #[serde(default)]
    pub output: OutputSpec,
    /// Materials by name.
    pub materials: BTreeMap<String, MaterialSpec>,
    /// Particle regions, filled in order (a lattice point taken by an earlier region or a
    /// wall is skipped).
    #[serde(default)]
    pub regions: Vec<RegionSpec>,
    /// Wall bodies of fixed (or moving) particles.
    #[serde(default)]
    pub walls: Vec<WallSpec>,
}

/// The simulation box.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct Domain {
    /// Lower corner; default: the particles' bounding box enlarged by half its size.
    pub min: Option<Vec<f64>>,
    /// Upper corner.
    pub max: Option<Vec<f64>>,
    /// Periodic axes (x, y[, z]); a periodic axis needs `min` and `max`.
    #[serde(default)]
    pub periodic: Vec<bool>,
}

/// Numerical settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SolverSpec {
    /// Initial particle spacing (m).
    pub dx: f64,
    /// Smoothing length h = h_factor dx.
    #[serde(default = "default_h_factor")]
    pub h_factor: f64,
    /// Kernel function.
    #[serde(default)]
    pub kernel: KernelKind,
    /// Integration scheme.
    #[serde(default)]
    pub scheme: Scheme,
    /// Verlet: an Euler step every N steps.
    #[serde(default = "default_euler_every")]
    pub euler_every: u32,
    /// Factor of the time-step limits.
    #[serde(default = "default_cfl")]
    pub cfl: f64,
    /// Fixed time step (s); overrides the limits.
    pub dt: Option<f64>,
    /// End of the run (s).
    pub end_time: f64,
    /// Body force per unit mass (m/s²).
    #[serde(default)]
    pub gravity: Vec<f64>,
    /// Gravity ramp time (s), 0 = none.
    #[serde(default)]
    pub gravity_ramp: f64,
    /// Shepard density filter every N steps (0 = off).
    #[serde(default)]
    pub shepard_every: u32,
    /// XSPH ε (0 = off).
    #[serde(default)]
    pub xsph: f64,
    /// δ of the density diffusion term between fluid particles (0 = off, 0.1 usual).
    #[serde(default)]
    pub density_diffusion: f64,
    /// Continuity equation form.
    #[serde(default)]
    pub continuity: ContinuityForm,
}

fn default_h_factor() -> f64 {
    1.3
}
fn default_euler_every() -> u32 {
    40
}
fn default_cfl() -> f64 {
    0.25
}
fn default_interval() -> f64 {
    0.05
}

/// Output settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputSpec {
    /// Simulated time between VTK snapshots (s); 0 writes only the first and last.
    #[serde(default = "default_interval")]
    pub interval: f64,
}

impl Default for OutputSpec {
    fn default() -> Self {
        OutputSpec {
            interval: default_interval(),
        }
    }
}

/// Kind of material.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MaterialType {
    /// Weakly compressible fluid (water).
    Fluid,
}

/// A material. Which keys apply depends on `type`; the loader rejects keys of other types.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialSpec {
    /// Kind of material.
    #[serde(rename = "type")]
    pub kind: MaterialType,
    /// Reference density (kg/m³).
    pub density: f64,
    /// Fluid: reference sound speed c0 (m/s).
    pub sound_speed: Option<f64>,
    /// Fluid: equation of state.
    pub eos: Option<EosKind>,
    /// Fluid: dynamic viscosity (Pa s).
    pub viscosity: Option<f64>,
    /// Artificial viscosity α.
    pub alpha: Option<f64>,
    /// Artificial viscosity β.
    pub beta: Option<f64>,
}

/// A geometric shape. Boxes are filled with round(L/dx) particles per axis, starting half a
/// spacing inside `min`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum Shape {
    /// An axis-aligned box.
    Box {
        /// Lower corner.
        min: Vec<f64>,
        /// Upper corner.
        max: Vec<f64>,
    },
    /// Wall layers around the box [min, max] (outside it), optionally open at the top
    /// (the highest coordinate of the last axis).
    Container {
        /// Lower corner of the inside.
        min: Vec<f64>,
        /// Upper corner of the inside.
        max: Vec<f64>,
        /// Leave the top open.
        #[serde(default)]
        open_top: bool,
    },
}

/// A region of particles of one material.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RegionSpec {
    /// Material name (a key of `materials`).
    pub material: String,
    /// Where the particles are.
    pub shape: Shape,
    /// Initial velocity.
    #[serde(default)]
    pub velocity: Vec<f64>,
    /// Fluid only: start with the hydrostatic density below the region's top.
    #[serde(default)]
    pub hydrostatic: bool,
}

/// A wall body.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WallSpec {
    /// Name, for messages and output.
    #[serde(default)]
    pub name: String,
    /// Box of wall particles, or a container of wall layers.
    pub shape: Shape,
    /// Number of particle layers of a container (default: enough to cover the kernel support).
    pub layers: Option<usize>,
    /// Prescribed constant velocity.
    #[serde(default)]
    pub velocity: Vec<f64>,
    /// Tangential condition.
    #[serde(default)]
    pub slip: Slip,
}
