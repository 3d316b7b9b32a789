//! The particle fields the view can colour by: name, unit, which scenes have them, and the
//! per-particle value (one `f32` each, computed on the solver thread for the shown field only).

use crate::solver::core::particles::Kind;
use crate::solver::core::tensor::{j2, trace};
use crate::solver::{Simulation, Vector};
use rayon::prelude::*;

/// The value drawn in grey: the field does not apply to that particle (e.g. plastic strain
/// of water), and walls unless they are coloured by the field. The shader tests `v > NO_VALUE / 2`.
pub const NO_VALUE: f32 = f32::MAX;

/// What a scene holds, which decides the fields offered.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SceneKinds {
    /// 2 or 3.
    pub dim: usize,
    /// Free water particles.
    pub fluid: bool,
    /// Free soil or elastic particles.
    pub solid: bool,
    /// A material with a yield surface.
    pub soil: bool,
    /// Water and porous soil share the scene (pore pressure, seepage, porosity).
    pub seepage: bool,
}

impl SceneKinds {
    /// The kinds of a simulation's particles and materials.
    pub fn of<V: Vector>(sim: &Simulation<V>) -> Self {
        let k = &sim.particles.kind;
        SceneKinds {
            dim: V::DIM,
            fluid: k.contains(&Kind::Fluid),
            solid: k.contains(&Kind::Solid),
            soil: sim.solid_models().iter().any(|m| m.yield_surface.is_some()),
            seepage: sim.seepage().is_some(),
        }
    }
}

/// A field to colour particles by.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Field {
    /// Water pressure, or the mean stress p = -tr σ/3 of solids (compression positive).
    Pressure,
    /// σ_xx (tension positive; -p for water).
    SigmaXx,
    /// σ_yy.
    SigmaYy,
    /// σ_zz (3D; in 2D it is the plane-strain out-of-plane stress, offered there too).
    SigmaZz,
    /// σ_xy.
    SigmaXy,
    /// √J2, the deviatoric (von Mises-like) stress.
    SqrtJ2,
    /// Mobilised strength √J2 / (k_c - α_φ I1): 1 on the yield surface.
    YieldRatio,
    /// Accumulated plastic strain ∫ λ̇ dt.
    PlasticStrain,
    /// |u| = |x - x0|.
    Displacement,
    /// u_x.
    DisplacementX,
    /// u_y.
    DisplacementY,
    /// u_z (3D).
    DisplacementZ,
    /// |v|.
    Speed,
    /// Density ρ.
    Density,
    /// Material index (walls: their own colour).
    Material,
    /// Pore water pressure: the water's own, and at porous soil the water pressure
    /// interpolated there (seepage scenes), where the soil's stress is the effective stress.
    PorePressure,
    /// |q|, the specific discharge q = n (v_w - v_s) at water and porous soil (seepage scenes).
    SeepageSpeed,
    /// Porosity n at water (of the skeleton around it) and porous soil (seepage scenes).
    Porosity,
}

/// Which colour map suits a field by default.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FieldClass {
    /// Non-negative magnitude: a sequential map.
    Magnitude,
    /// Signed: a diverging map centred on zero.
    Signed,
    /// Categories (material index).
    Category,
}

impl Field {
    /// Every field, in menu order.
    pub const ALL: [Field; 18] = [
        Field::Pressure,
        Field::SigmaXx,
        Field::SigmaYy,
        Field::SigmaZz,
        Field::SigmaXy,
        Field::SqrtJ2,
        Field::YieldRatio,
        Field::PlasticStrain,
        Field::Displacement,
        Field::DisplacementX,
        Field::DisplacementY,
        Field::DisplacementZ,
        Field::Speed,
        Field::Density,
        Field::Material,
        Field::PorePressure,
        Field::SeepageSpeed,
        Field::Porosity,
    ];

    /// Short name for the command line (`--field`).
    pub fn key(self) -> &'static str {
        match self {
            Field::Pressure => "pressure",
            Field::SigmaXx => "sxx",
            Field::SigmaYy => "syy",
            Field::SigmaZz => "szz",
            Field::SigmaXy => "sxy",
            Field::SqrtJ2 => "sqrt_j2",
            Field::YieldRatio => "yield_ratio",
            Field::PlasticStrain => "plastic_strain",
            Field::Displacement => "displacement",
            Field::DisplacementX => "ux",
            Field::DisplacementY => "uy",
            Field::DisplacementZ => "uz",
            Field::Speed => "speed",
            Field::Density => "density",
            Field::Material => "material",
            Field::PorePressure => "pore_pressure",
            Field::SeepageSpeed => "seepage_velocity",
            Field::Porosity => "porosity",
        }
    }

    /// The field of a `--field` key; the error lists the keys.
    pub fn from_key(key: &str) -> Result<Field, String> {
        Field::ALL
            .into_iter()
            .find(|f| f.key() == key)
            .ok_or_else(|| format!("--field {key}: unknown field; fields: {}", Field::ALL.map(|f| f.key()).join(", ")))
    }

    /// Name shown in the menu and the legend.
    pub fn name(self) -> &'static str {
        match self {
            Field::Pressure => "pressure / mean stress p",
            Field::SigmaXx => "σxx",
            Field::SigmaYy => "σyy",
            Field::SigmaZz => "σzz",
            Field::SigmaXy => "σxy",
            Field::SqrtJ2 => "√J2 (deviatoric stress)",
            Field::YieldRatio => "yield ratio √J2/(k_c - α I1)",
            Field::PlasticStrain => "plastic strain",
            Field::Displacement => "displacement |u|",
            Field::DisplacementX => "displacement ux",
            Field::DisplacementY => "displacement uy",
            Field::DisplacementZ => "displacement uz",
            Field::Speed => "velocity |v|",
            Field::Density => "density ρ",
            Field::Material => "material",
            Field::PorePressure => "pore water pressure",
            Field::SeepageSpeed => "seepage velocity |q|",
            Field::Porosity => "porosity n",
        }
    }

    /// SI unit ("" when dimensionless).
    pub fn unit(self) -> &'static str {
        match self {
            Field::Pressure
            | Field::SigmaXx
            | Field::SigmaYy
            | Field::SigmaZz
            | Field::SigmaXy
            | Field::SqrtJ2
            | Field::PorePressure => "Pa",
            Field::Displacement | Field::DisplacementX | Field::DisplacementY | Field::DisplacementZ => "m",
            Field::Speed | Field::SeepageSpeed => "m/s",
            Field::Density => "kg/m³",
            Field::YieldRatio | Field::PlasticStrain | Field::Material | Field::Porosity => "",
        }
    }

    /// Default colour map class.
    pub fn class(self) -> FieldClass {
        match self {
            Field::SigmaXx
            | Field::SigmaYy
            | Field::SigmaZz
            | Field::SigmaXy
            | Field::DisplacementX
            | Field::DisplacementY
            | Field::DisplacementZ => FieldClass::Signed,
            Field::Material => FieldClass::Category,
            _ => FieldClass::Magnitude,
        }
    }

    /// Does a scene of these kinds have this field?
    pub fn available(self, k: SceneKinds) -> bool {
        match self {
            Field::SigmaXy | Field::SqrtJ2 => k.solid,
            Field::SigmaXx | Field::SigmaYy | Field::SigmaZz => k.solid,
            Field::YieldRatio | Field::PlasticStrain => k.soil,
            Field::DisplacementZ => k.dim == 3,
            // water beside dry soil: its own pressure (seepage implies both kinds)
            Field::PorePressure => k.seepage || (k.fluid && k.solid),
            Field::SeepageSpeed | Field::Porosity => k.seepage,
            _ => true,
        }
    }

    /// The fields a scene has.
    pub fn available_in(k: SceneKinds) -> Vec<Field> {
        Field::ALL.into_iter().filter(|f| f.available(k)).collect()
    }

    /// The unit values are shown in (stresses and pressures in kPa) and the factor from SI.
    pub fn shown_unit(self) -> (&'static str, f32) {
        match self.unit() {
            "Pa" => ("kPa", 1e-3),
            // displacements in mm, as the plots' settlement
            "m" => ("mm", 1e3),
            u => (u, 1.0),
        }
    }

    /// Stresses and pressures: the fields a kernel average may smooth for display.
    pub fn smoothable(self) -> bool {
        self.unit() == "Pa"
    }

    /// Legend title: name and the unit shown.
    pub fn title(self) -> String {
        let unit = self.shown_unit().0;
        if unit.is_empty() { self.name().to_string() } else { format!("{} ({unit})", self.name()) }
    }
}

/// The value of `field` at particle `i` ([`NO_VALUE`] where it does not apply).
fn value<V: Vector>(sim: &Simulation<V>, field: Field, i: usize) -> f32 {
    let p = &sim.particles;
    let kind = p.kind[i];
    let fluid = kind == Kind::Fluid;
    let s = &p.stress[i];
    let stress = |c: usize| if fluid { if c < 3 { -p.pressure[i] } else { 0.0 } } else { s[c] };
    let seepage = sim.seepage();
    // soil with a pore structure (the seepage arrays hold nothing of use at dry solids)
    let porous = kind == Kind::Solid && sim.solid_models().get(p.group[i] as usize).is_some_and(|m| m.porous.is_some());
    let v = match field {
        // the mean stress of solids from the stress itself (the pressure array is filled in the step)
        Field::Pressure if kind == Kind::Solid => -trace(s) / 3.0,
        Field::Pressure => p.pressure[i],
        Field::SigmaXx => stress(0),
        Field::SigmaYy => stress(1),
        Field::SigmaZz => stress(2),
        Field::SigmaXy => stress(3),
        Field::SqrtJ2 => {
            if fluid {
                0.0
            } else {
                j2(s).sqrt()
            }
        }
        Field::YieldRatio => {
            let m = sim.solid_models().get(p.group[i] as usize).and_then(|m| m.yield_surface.as_ref());
            match (kind, m) {
                (Kind::Solid, Some(y)) => {
                    let strength = y.k_c - y.alpha_phi * trace(s);
                    if strength > 0.0 { j2(s).sqrt() / strength } else { 1.0 }
                }
                _ => return NO_VALUE,
            }
        }
        Field::PlasticStrain => {
            if kind == Kind::Solid {
                p.plastic[i]
            } else {
                return NO_VALUE;
            }
        }
        Field::Displacement => (p.pos[i] - p.pos0[i]).length(),
        Field::DisplacementX => (p.pos[i] - p.pos0[i]).get(0),
        Field::DisplacementY => (p.pos[i] - p.pos0[i]).get(1),
        Field::DisplacementZ => {
            if V::DIM == 3 {
                (p.pos[i] - p.pos0[i]).get(2)
            } else {
                0.0
            }
        }
        Field::Speed => p.vel[i].length(),
        Field::Density => p.rho[i],
        Field::Material => {
            if kind.is_free() {
                p.group[i] as f64
            } else {
                return NO_VALUE;
            }
        }
        Field::PorePressure => match (kind, seepage) {
            (Kind::Fluid, _) => p.pressure[i],
            (Kind::Solid, Some(s)) if porous => s.pore_pressure[i],
            _ => return NO_VALUE,
        },
        Field::SeepageSpeed | Field::Porosity => match seepage {
            Some(s) if fluid || porous => {
                if field == Field::Porosity {
                    s.porosity[i]
                } else {
                    s.seepage_velocity[i].length()
                }
            }
            _ => return NO_VALUE,
        },
    };
    let v = v as f32;
    if v.is_finite() { v } else { NO_VALUE }
}

/// Which particles a frame shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Visible {
    /// Free water particles.
    pub water: bool,
    /// Free soil and elastic-solid particles.
    pub solid: bool,
    /// Wall (boundary) particles.
    pub walls: bool,
}

impl Visible {
    /// Every particle.
    pub const ALL: Visible = Visible { water: true, solid: true, walls: true };

    /// Are particles of this kind shown?
    pub fn shows(self, kind: Kind) -> bool {
        match kind {
            Kind::Fluid => self.water,
            Kind::Solid => self.solid,
            Kind::Wall => self.walls,
        }
    }
}

impl Default for Visible {
    fn default() -> Self {
        Visible::ALL
    }
}

/// What a frame holds: the field, which particles are included and how they are drawn.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DisplaySpec {
    /// The field of the fourth component.
    pub field: Field,
    /// The kinds of particle included (water, soil, walls).
    pub visible: Visible,
    /// Walls and the plate take the field's colour (else the neutral grey).
    pub colour_walls: bool,
    /// Positions drawn at x0 + f u (1: as they are).
    pub exaggeration: f32,
    /// Stresses and pressures shown kernel-averaged ([`Field::smoothable`]).
    pub smooth: bool,
}

impl DisplaySpec {
    /// A field of every particle, walls coloured by it, as they are (tests and tools).
    pub fn plain(field: Field) -> Self {
        DisplaySpec { field, visible: Visible::ALL, colour_walls: true, exaggeration: 1.0, smooth: false }
    }
}

/// Fills `out` with one `[x, y, z, value]` per shown particle (those of the `visible` kinds),
/// in particle order (in 2D, z is 1 for water and 0 otherwise), reusing its allocation. This is the one copy of the state per displayed
/// frame.
pub fn fill_points<V: Vector>(sim: &Simulation<V>, spec: &DisplaySpec, out: &mut Vec<[f32; 4]>) {
    let p = &sim.particles;
    let (field, visible, exaggeration) = (spec.field, spec.visible, spec.exaggeration as f64);
    // walls and the plate in the neutral colour, so that they stand apart from the soil
    let raw = |i: usize| if spec.colour_walls || p.kind[i].is_free() { value(sim, field, i) } else { NO_VALUE };
    // the yield ratio always averaged: a particle's own ratio flickers in a checkerboard
    let smooth = (spec.smooth && field.smoothable()) || field == Field::YieldRatio;
    let smoothed: Option<Vec<f32>> = smooth.then(|| {
        let raw: Vec<f32> = (0..p.len()).into_par_iter().with_min_len(4096).map(raw).collect();
        kernel_average(sim, &raw)
    });
    let point = |i: usize| {
        // drawn at x0 + f u: small settlements made visible (f = 1: where they are)
        let x = if exaggeration == 1.0 { p.pos[i] } else { p.pos0[i] + (p.pos[i] - p.pos0[i]) * exaggeration };
        let x = x.to_array3();
        let v = smoothed.as_ref().map_or_else(|| raw(i), |s| s[i]);
        // 2D: z flags water (drawn behind soil, as a tint)
        let z = if V::DIM == 2 { f32::from(p.kind[i] == Kind::Fluid) } else { x[2] as f32 };
        [x[0] as f32, x[1] as f32, z, v]
    };
    out.clear();
    if visible == Visible::ALL {
        (0..p.len()).into_par_iter().with_min_len(4096).map(point).collect_into_vec(out);
    } else {
        let shown = |i: &usize| visible.shows(p.kind[*i]);
        out.par_extend((0..p.len()).into_par_iter().with_min_len(4096).filter(shown).map(point));
    }
}

/// The Shepard (kernel-normalised) average of `values` over each particle's neighbours of its
/// own kind, v̄_i = Σ_j V_j W_ij v_j / Σ_j V_j W_ij with V_j = m_j/ρ_j (display only: it hides
/// the particle-scale checkerboard of stress fields, not a solver quantity). Particles without
/// a value ([`NO_VALUE`]) neither get nor give one; before the first step (no grid yet) the
/// values are returned as they are.
fn kernel_average<V: Vector>(sim: &Simulation<V>, values: &[f32]) -> Vec<f32> {
    let p = &sim.particles;
    let (kernel, grid) = (&sim.kernel, &sim.grid);
    let w0 = kernel.w(0.0);
    (0..p.len())
        .into_par_iter()
        .with_min_len(1024)
        .map(|i| {
            if values[i] == NO_VALUE || !grid.holds(p.pos[i]) {
                return values[i];
            }
            let vi = p.mass[i] / p.rho[i] * w0;
            let (mut sum, mut weight) = (vi * values[i] as f64, vi);
            grid.for_each_neighbour(&p.pos, i, |j, _, r2| {
                if j == i || p.kind[j] != p.kind[i] || values[j] == NO_VALUE {
                    return;
                }
                let w = p.mass[j] / p.rho[j] * kernel.w(r2.sqrt());
                sum += w * values[j] as f64;
                weight += w;
            });
            (sum / weight) as f32
        })
        .collect()
}
