//! `Scene`: the plain data of a case file. Everything a user can set lives here, so the CLI's
//! `--set key=value` and (later) the app edit the same structure.
//!
//! The file format is documented in `docs/case-format.md`.

use crate::solver::core::integrate::Scheme;
use crate::solver::core::kernel::KernelKind;
use crate::solver::core::material::EosKind;
use crate::solver::core::material::FlowRule;
use crate::solver::core::material::SeepageLaw;
use crate::solver::physics::fluid::ContinuityForm;
use crate::solver::physics::walls::Slip;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

impl Scene {
    /// A refusal of the builder, naming the file and the case:
    /// `cases/x.toml: case `x`: walls[0] ...`.
    pub fn refusal(&self, e: &str) -> String {
        if self.file.is_empty() {
            format!("case `{}`: {e}", self.name)
        } else {
            format!("{}: case `{}`: {e}", self.file, self.name)
        }
    }
}

/// A whole case file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// The case file it was loaded from (set by the loader; for messages).
    #[serde(skip)]
    pub file: String,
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
    /// Linear viscous damping (geostatic settling).
    #[serde(default)]
    pub damping: DampingSpec,
    /// The rigid plate (plate load test, impact).
    pub plate: Option<PlateSpec>,
    /// Reservoirs holding a water level on the scene's edge.
    #[serde(default)]
    pub reservoirs: Vec<ReservoirSpec>,
    /// Boxes where water leaves the scene.
    #[serde(default)]
    pub drains: Vec<DrainSpec>,
    /// The Kerr foundation model to set beside the plate (2D cases with a plate).
    pub kerr: Option<KerrSpec>,
}

/// `[kerr]`: the Kerr foundation whose prediction for the plate is logged beside the SPH one:
/// a soil `preset` (its table row's k1, k2, G, see [`super::presets::Preset::kerr_values`]), or
/// `c`, `k` and `G` in SI units.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct KerrSpec {
    /// A soil preset (`tanah presets`).
    pub preset: Option<String>,
    /// Upper spring layer c (N/m³).
    pub c: Option<f64>,
    /// Lower spring layer k (N/m³).
    pub k: Option<f64>,
    /// Shear layer G (N/m).
    #[serde(rename = "G", alias = "g")]
    pub g: Option<f64>,
    /// The parameters as the checks resolved them (set by the loader; not part of the file).
    #[serde(skip)]
    pub resolved: Option<KerrResolved>,
}

/// The parameters of a checked `[kerr]`, in SI units, and the preset they come from.
#[derive(Clone, Debug, PartialEq)]
pub struct KerrResolved {
    /// Upper spring layer c (N/m³).
    pub c: f64,
    /// Lower spring layer k (N/m³).
    pub k: f64,
    /// Shear layer G (N/m).
    pub g: f64,
    /// The preset they come from, if any.
    pub preset: Option<String>,
}

/// How the plate is driven.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum PlateModeSpec {
    /// Pushed down at a prescribed speed.
    #[default]
    Velocity,
    /// Dropped with a mass and an initial speed, then free.
    Impact,
}

/// Contact between plate and soil.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Contact {
    /// No slip along the plate (no-slip wall).
    #[default]
    Rough,
    /// No shear traction (free-slip wall).
    Smooth,
}

/// Schedule rows of exactly two numbers, `[time, value]` (an array of `[f64; 2]` alone would
/// take a third number and drop it); `entry` names them for the message, e.g.
/// "[time, speed]: two numbers (s, m/s)".
fn pairs<E: serde::de::Error>(rows: &[Vec<f64>], entry: &str) -> Result<Vec<[f64; 2]>, E> {
    rows.iter()
        .enumerate()
        .map(|(k, r)| match r[..] {
            [t, v] => Ok([t, v]),
            _ => Err(E::custom(format!("entry {k} has {} numbers; each entry is {entry}", r.len()))),
        })
        .collect()
}

/// A plate schedule: `[time, speed]` pairs.
fn time_speed_pairs<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Option<Vec<[f64; 2]>>, D::Error> {
    let rows: Option<Vec<Vec<f64>>> = Deserialize::deserialize(d)?;
    rows.map(|rows| pairs(&rows, "[time, speed]: two numbers (s, m/s)")).transpose()
}

/// `[plate]`: a rigid box of particles moving as one body, downwards (-y in 2D, -z in 3D).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlateSpec {
    /// The plate's box (its particles replace any region they overlap).
    pub shape: Shape,
    /// `velocity` (default) or `impact`.
    #[serde(default)]
    pub mode: PlateModeSpec,
    /// `rough` (default) or `smooth`.
    #[serde(default)]
    pub contact: Contact,
    /// Loading starts at this time (s): after geostatic settling.
    #[serde(default)]
    pub start: f64,
    /// Velocity mode: downward speed (m/s).
    pub speed: Option<f64>,
    /// Velocity mode: [[time, speed], ...] instead of `speed`, piecewise linear.
    #[serde(default, deserialize_with = "time_speed_pairs")]
    pub schedule: Option<Vec<[f64; 2]>>,
    /// Velocity mode: the run ends when the settlement reaches this (m).
    pub max_settlement: Option<f64>,
    /// Impact mode: the plate's mass (kg/m in 2D, kg in 3D).
    pub mass: Option<f64>,
    /// Impact mode: downward speed at `start` (m/s).
    pub initial_speed: Option<f64>,
    /// Impact mode: a constant downward pressure on the plate besides its weight (Pa): a
    /// dead load, as in a consolidation test.
    pub load: Option<f64>,
    /// Impact mode: the load rises smoothly over this time after `start` (s), as
    /// load (1 - cos(π t/t_r))/2 [default 0: applied at once].
    pub load_ramp: Option<f64>,
    /// Water passes through the plate (a porous loading plate, as an oedometer's porous
    /// stone): the water does not see its particles; the soil does. Default false.
    #[serde(default)]
    pub permeable: bool,
    /// Interval of the rows of plate.csv (s) [default: output.interval / 10].
    pub log_interval: Option<f64>,
}

/// Damping of soil and water, each with a coefficient and an end time.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct DampingSpec {
    /// Soil and elastic solids: a -= ξ √(E/(ρ h²)) v.
    pub soil: Option<DampingEntry>,
    /// Water: a -= ξ c0/h v.
    pub water: Option<DampingEntry>,
}

/// One damping setting.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DampingEntry {
    /// Dimensionless coefficient ξ (0.02 is usual).
    pub coefficient: f64,
    /// Time at which the damping stops (s).
    pub until: f64,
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
    /// Solids: corrected kernel gradient in the strain rate and spin (Randles & Libersky).
    #[serde(default = "default_true")]
    pub gradient_correction: bool,
    /// Stop the run when the unphysical-state monitor warns (default: warn and go on).
    #[serde(default)]
    pub strict: bool,
}

fn default_true() -> bool {
    true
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
        OutputSpec { interval: default_interval() }
    }
}

/// Kind of material.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MaterialType {
    /// Weakly compressible fluid (water).
    Fluid,
    /// Elastic-perfectly plastic Drucker-Prager soil.
    Soil,
    /// Linear elastic solid (Jaumann rate).
    Elastic,
}

/// A material. Which keys apply depends on `type`; the loader rejects keys of other types.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialSpec {
    /// Kind of material.
    #[serde(rename = "type")]
    pub kind: MaterialType,
    /// Soil, elastic: a soil preset (`tanah presets`); the loader fills from it every key the
    /// material does not set.
    pub preset: Option<String>,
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
    /// Solids: Young's modulus E (Pa); give E and ν, or K and G.
    pub young_modulus: Option<f64>,
    /// Solids: Poisson's ratio ν.
    pub poisson_ratio: Option<f64>,
    /// Solids: bulk modulus K (Pa).
    pub bulk_modulus: Option<f64>,
    /// Solids: shear modulus G (Pa).
    pub shear_modulus: Option<f64>,
    /// Soil: cohesion c (Pa).
    pub cohesion: Option<f64>,
    /// Soil: friction angle φ (degrees).
    pub friction_angle: Option<f64>,
    /// Soil: dilatancy angle ψ (degrees, default 0; ignored for associated flow).
    pub dilatancy_angle: Option<f64>,
    /// Soil: flow rule.
    pub flow_rule: Option<FlowRule>,
    /// Solids: artificial stress ε (0 = off; 0.3-0.5 usual).
    pub artificial_stress: Option<f64>,
    /// Solids: artificial stress exponent n (default 2.55).
    pub artificial_stress_n: Option<f64>,
    /// Elastic: how the kernel follows the body (default updated Lagrangian).
    pub formulation: Option<Formulation>,
    /// Elastic, total Lagrangian: hourglass-control coefficient (default 1; 0 = off).
    pub hourglass: Option<f64>,
    /// Soil, updated elastic: hourglass stiffness ε_k (default 0 = off).
    pub hourglass_stiffness: Option<f64>,
    /// Soil, elastic: porosity n, 0 < n < 1. A porous material takes part in seepage: water
    /// regions overlap it and exchange drag with it; its `density` is then the skeleton's dry
    /// bulk density (1 - n) ρ_grain.
    pub porosity: Option<f64>,
    /// Porous: grain size d (m), for the laws that derive k and F2 from it.
    pub grain_size: Option<f64>,
    /// Porous: intrinsic permeability k (m²); required by `darcy`, overrides the law's k.
    pub permeability: Option<f64>,
    /// Porous: `darcy` (default), `kozeny_carman`, `ergun` or `den_adel`.
    pub seepage_law: Option<SeepageLaw>,
}

/// Kernel formulation of an elastic solid.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Formulation {
    /// Neighbours and kernel gradients of the current positions (as soil and water).
    #[default]
    UpdatedLagrangian,
    /// Neighbours and corrected kernel gradients of the initial positions, fixed for the run:
    /// no tensile instability, exact derivative of the discrete elastic energy.
    TotalLagrangian,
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
    /// 2D regions: a polygon given by its corners (in order), filled with the square lattice
    /// of its bounding box (points strictly inside).
    Polygon {
        /// Corners [[x, y], ...], at least three.
        points: Vec<[f64; 2]>,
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

impl Shape {
    /// Lower and upper corner of the shape's bounding box (a polygon's, padded with zeros).
    pub fn bounds(&self) -> (Vec<f64>, Vec<f64>) {
        match self {
            Shape::Box { min, max } | Shape::Container { min, max, .. } => (min.clone(), max.clone()),
            Shape::Polygon { points } => {
                let fold = |a: usize, f: fn(f64, f64) -> f64, init: f64| points.iter().map(|p| p[a]).fold(init, f);
                (
                    vec![fold(0, f64::min, f64::MAX), fold(1, f64::min, f64::MAX)],
                    vec![fold(0, f64::max, f64::MIN), fold(1, f64::max, f64::MIN)],
                )
            }
        }
    }
}

/// Is the 2D point strictly inside the polygon (crossing number)?
pub fn inside_polygon(points: &[[f64; 2]], x: f64, y: f64) -> bool {
    let mut inside = false;
    let n = points.len();
    for k in 0..n {
        let (a, b) = (points[k], points[(k + 1) % n]);
        if (a[1] > y) != (b[1] > y) {
            let xc = a[0] + (y - a[1]) * (b[0] - a[0]) / (b[1] - a[1]);
            if x < xc {
                inside = !inside;
            }
        }
    }
    inside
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
    /// Solids only: start from the geostatic stress of the overburden, σ_v = -Σ ρ g Δz over
    /// the solid particles above, σ_h = K0 σ_v.
    #[serde(default)]
    pub geostatic: bool,
    /// K0 of the geostatic stress (default ν/(1 - ν)).
    pub k0: Option<f64>,
    /// An initial velocity field instead of the uniform `velocity`.
    pub velocity_profile: Option<VelocityProfile>,
    /// Particle arrangement of the region.
    #[serde(default)]
    pub lattice: Lattice,
}

/// How a region's particles are arranged; each particle stands for a volume dx^D either way.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Lattice {
    /// Square (cubic) lattice of spacing dx, centred in the box.
    #[default]
    Square,
    /// 2D only: hexagonal (triangular) lattice, neighbours a = dx √(2/√3) ≈ 1.075 dx apart, rows
    /// a √3/2 ≈ 0.931 dx apart, every other row shifted by a/2 (particle area dx² as on the
    /// square lattice); one lattice for all hexagonal regions of a case, anchored at the first
    /// one's lower corner.
    Hexagonal,
}

impl Lattice {
    /// Neighbour distance a and row spacing of the hexagonal lattice for a spacing dx.
    pub fn hexagonal_spacing(dx: f64) -> (f64, f64) {
        let a = dx * (2.0 / 3f64.sqrt()).sqrt();
        (a, a * 3f64.sqrt() / 2.0)
    }
}

/// Initial velocity fields.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum VelocityProfile {
    /// First bending mode of a cantilever clamped at x = `clamp_x`, free at
    /// `clamp_x + length` (Gray et al. 2001): v_y = V_f c0 [M (cos kx - cosh kx) -
    /// N (sin kx - sinh kx)]/Q, kL = 1.875104, c0 = √(K/ρ).
    CantileverMode {
        /// V_f.
        amplitude: f64,
        /// Free length L.
        length: f64,
        /// x of the clamp.
        clamp_x: f64,
    },
}

/// A reservoir's level: a constant (m) or a schedule of `[time, level]` pairs.
fn level_schedule<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Vec<[f64; 2]>, D::Error> {
    #[derive(Deserialize)]
    #[serde(untagged)]
    enum Raw {
        Constant(f64),
        Schedule(Vec<Vec<f64>>),
    }
    let wanted = "wanted a level in m or a schedule [[time, level], ...] of two numbers each (s, m)";
    match Raw::deserialize(d).map_err(|_| serde::de::Error::custom(wanted))? {
        Raw::Constant(y) => Ok(vec![[0.0, y]]),
        Raw::Schedule(rows) => pairs(&rows, "[time, level]: two numbers (s, m)"),
    }
}

/// `[[reservoirs]]`: a box on the scene's edge whose water surface follows `level`; water is
/// created in it below the level and removed above (`solver/physics/open_boundary.rs`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReservoirSpec {
    /// Name, for reservoir.csv's columns and the summary (default `reservoir<k>`).
    #[serde(default)]
    pub name: String,
    /// The fluid material it holds (default: the scene's only fluid).
    pub material: Option<String>,
    /// The box.
    pub shape: Shape,
    /// Free-surface level (m, the vertical coordinate), or [[time, level], ...] linear between
    /// the points and held after the last.
    #[serde(deserialize_with = "level_schedule")]
    pub level: Vec<[f64; 2]>,
}

impl ReservoirSpec {
    /// Its name, or `reservoir<k>` for reservoir `k` without one.
    pub fn label(&self, k: usize) -> String {
        if self.name.is_empty() { format!("reservoir{k}") } else { self.name.clone() }
    }
}

impl DrainSpec {
    /// Its name, or `drain<k>` for drain `k` without one.
    pub fn label(&self, k: usize) -> String {
        if self.name.is_empty() { format!("drain{k}") } else { self.name.clone() }
    }
}

/// `[[drains]]`: a box where water leaves the scene (removed and counted).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DrainSpec {
    /// Name (default `drain<k>`).
    #[serde(default)]
    pub name: String,
    /// The box.
    pub shape: Shape,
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
