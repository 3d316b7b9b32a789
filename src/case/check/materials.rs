//! The keys of one material: those of its type present and in range, none of another type,
//! and the pore structure of a porous one.

use super::values::{Check, in_range, magnitude, non_negative, positive};
use crate::case::message::num;
use crate::case::presets;
use crate::case::scene::{Formulation, MaterialSpec, MaterialType};
use crate::solver::core::material::SeepageLaw;

/// Allowed magnitudes of the material keys, `(low, high)` inclusive: far beyond any soil,
/// water or solid, but narrow enough that the time step and the pressures stay representable
/// (1e-300 or 1e300 diverged at the first step).
pub const DENSITY_RANGE: (f64, f64) = (0.1, 1e5);
/// c0 of a fluid (m/s); the micro-channel cases use 0.01.
pub const SOUND_SPEED_RANGE: (f64, f64) = (1e-4, 1e5);
/// E, K and G of a solid (Pa).
pub const MODULUS_RANGE: (f64, f64) = (1.0, 1e13);
/// Cohesion of a soil (Pa): up to strong rock.
pub const COHESION_RANGE: (f64, f64) = (0.0, 1e10);
/// Dynamic viscosity of a fluid (Pa s): water 1e-3, up to pitch.
pub const VISCOSITY_RANGE: (f64, f64) = (0.0, 1e8);
/// Grain size of a porous soil (m): clay to boulders.
pub const GRAIN_SIZE_RANGE: (f64, f64) = (1e-7, 1.0);
/// Intrinsic permeability of a porous soil (m²): clay about 1e-18, gravel 1e-7.
pub const PERMEABILITY_RANGE: (f64, f64) = (1e-22, 1e-2);
/// Porosity of a porous soil: dense rock 0.01 to the loosest clay 0.95 (a pore space near 0
/// holds water particles of almost no mass, which race through it).
pub const POROSITY_RANGE: (f64, f64) = (0.01, 0.95);
/// Artificial viscosity α and β (dimensionless; 0.01-1 usual).
pub const ARTIFICIAL_VISCOSITY_RANGE: (f64, f64) = (0.0, 100.0);

/// Checks one material spec, e.g. one edited in the app: `Err("PATH.key: message")`.
pub fn check_material_spec(path: &str, m: &MaterialSpec) -> Result<(), String> {
    check_material(path, m).map_err(|(key, msg)| format!("{key}: {msg}"))
}

/// Type-specific keys of a material: required ones present, ranges, and no key of another type.
pub fn check_material(p: &str, m: &MaterialSpec) -> Check {
    check_foreign_keys(p, m)?;
    if let Some(name) = &m.preset {
        presets::find(name).map_err(|e| (format!("{p}.preset"), e.to_string()))?;
    }
    magnitude(&format!("{p}.density"), m.density, DENSITY_RANGE, "kg/m³")?;
    non_negative(&format!("{p}.alpha"), m.alpha.unwrap_or(0.0))?;
    check_porous(p, m)?;
    non_negative(&format!("{p}.beta"), m.beta.unwrap_or(0.0))?;
    magnitude(&format!("{p}.beta"), m.beta.unwrap_or(0.0), ARTIFICIAL_VISCOSITY_RANGE, "")?;
    magnitude(&format!("{p}.alpha"), m.alpha.unwrap_or(0.0), ARTIFICIAL_VISCOSITY_RANGE, "")?;
    match m.kind {
        MaterialType::Fluid => {
            let c = m.sound_speed.ok_or_else(|| {
                (format!("{p}.sound_speed"), "is required for type = \"fluid\" (m/s, > 0)".to_string())
            })?;
            magnitude(&format!("{p}.sound_speed"), c, SOUND_SPEED_RANGE, "m/s")?;
            non_negative(&format!("{p}.viscosity"), m.viscosity.unwrap_or(0.0))?;
            magnitude(&format!("{p}.viscosity"), m.viscosity.unwrap_or(0.0), VISCOSITY_RANGE, "Pa s")?;
        }
        MaterialType::Soil | MaterialType::Elastic => check_solid(p, m)?,
    }
    Ok(())
}

/// No key of another type than the material's.
fn check_foreign_keys(p: &str, m: &MaterialSpec) -> Check {
    let kind = match m.kind {
        MaterialType::Fluid => "fluid",
        MaterialType::Soil => "soil",
        MaterialType::Elastic => "elastic",
    };
    let fluid_keys =
        [("sound_speed", m.sound_speed.is_some()), ("eos", m.eos.is_some()), ("viscosity", m.viscosity.is_some())];
    let solid_keys = [
        ("young_modulus", m.young_modulus.is_some()),
        ("poisson_ratio", m.poisson_ratio.is_some()),
        ("bulk_modulus", m.bulk_modulus.is_some()),
        ("shear_modulus", m.shear_modulus.is_some()),
        ("artificial_stress", m.artificial_stress.is_some()),
        ("artificial_stress_n", m.artificial_stress_n.is_some()),
        ("preset", m.preset.is_some()),
        ("hourglass", m.hourglass.is_some()),
        ("hourglass_stiffness", m.hourglass_stiffness.is_some()),
    ];
    let elastic_keys = [("formulation", m.formulation.is_some())];
    let porous_keys = [
        ("porosity", m.porosity.is_some()),
        ("grain_size", m.grain_size.is_some()),
        ("permeability", m.permeability.is_some()),
        ("seepage_law", m.seepage_law.is_some()),
    ];
    let soil_keys = [
        ("cohesion", m.cohesion.is_some()),
        ("friction_angle", m.friction_angle.is_some()),
        ("dilatancy_angle", m.dilatancy_angle.is_some()),
        ("flow_rule", m.flow_rule.is_some()),
    ];
    let foreign: Vec<&(&str, bool)> = match m.kind {
        MaterialType::Fluid => {
            solid_keys.iter().chain(soil_keys.iter()).chain(elastic_keys.iter()).chain(porous_keys.iter()).collect()
        }
        MaterialType::Soil => fluid_keys.iter().chain(elastic_keys.iter()).collect(),
        MaterialType::Elastic => fluid_keys.iter().chain(soil_keys.iter()).collect(),
    };
    if let Some((key, _)) = foreign.iter().find(|(_, set)| *set) {
        return Err((format!("{p}.{key}"), format!("does not apply to type = \"{kind}\"")));
    }
    Ok(())
}

/// Moduli, artificial stress and hourglass control of a soil or elastic solid; strength of a soil.
fn check_solid(p: &str, m: &MaterialSpec) -> Check {
    match (m.young_modulus, m.poisson_ratio, m.bulk_modulus, m.shear_modulus) {
        (Some(e), Some(nu), None, None) => {
            magnitude(&format!("{p}.young_modulus"), e, MODULUS_RANGE, "Pa")?;
            in_range(&format!("{p}.poisson_ratio"), nu, 0.0, 0.499, "in [0, 0.499]")?;
        }
        (None, None, Some(k), Some(g)) => {
            magnitude(&format!("{p}.bulk_modulus"), k, MODULUS_RANGE, "Pa")?;
            magnitude(&format!("{p}.shear_modulus"), g, MODULUS_RANGE, "Pa")?;
        }
        _ => {
            return Err((
                format!("{p}.young_modulus"),
                "give either young_modulus and poisson_ratio, or bulk_modulus and shear_modulus".into(),
            ));
        }
    }
    in_range(&format!("{p}.artificial_stress"), m.artificial_stress.unwrap_or(0.0), 0.0, 1.0, "in [0, 1]")?;
    in_range(&format!("{p}.artificial_stress_n"), m.artificial_stress_n.unwrap_or(2.55), 0.5, 10.0, "in [0.5, 10]")?;
    in_range(&format!("{p}.hourglass"), m.hourglass.unwrap_or(0.0), 0.0, 100.0, "in [0, 100]")?;
    in_range(&format!("{p}.hourglass_stiffness"), m.hourglass_stiffness.unwrap_or(0.0), 0.0, 1.0, "in [0, 1]")?;
    if m.formulation == Some(Formulation::TotalLagrangian) && m.hourglass_stiffness.is_some() {
        return Err((
            format!("{p}.hourglass_stiffness"),
            "does not apply to formulation = \"total_lagrangian\" (its `hourglass` is a stiffness already)".to_string(),
        ));
    }
    if m.kind == MaterialType::Soil {
        let c = m
            .cohesion
            .ok_or_else(|| (format!("{p}.cohesion"), "is required for type = \"soil\" (Pa, >= 0)".to_string()))?;
        non_negative(&format!("{p}.cohesion"), c)?;
        magnitude(&format!("{p}.cohesion"), c, COHESION_RANGE, "Pa")?;
        let phi = m.friction_angle.ok_or_else(|| {
            (format!("{p}.friction_angle"), "is required for type = \"soil\" (degrees, in [0, 89])".to_string())
        })?;
        in_range(&format!("{p}.friction_angle"), phi, 0.0, 89.0, "in [0, 89] degrees")?;
        let psi = m.dilatancy_angle.unwrap_or(0.0);
        in_range(&format!("{p}.dilatancy_angle"), psi, 0.0, phi, "in [0, friction_angle] degrees")?;
        if phi == 0.0 && c == 0.0 {
            return Err((format!("{p}.cohesion"), "a soil with c = 0 and φ = 0 has no strength".into()));
        }
    }
    Ok(())
}

/// The pore structure of a soil or elastic material: porosity in (0, 1), what the seepage law
/// needs, and no seepage key without a porosity.
fn check_porous(p: &str, m: &MaterialSpec) -> Check {
    let Some(n) = m.porosity else {
        let stray = [
            ("grain_size", m.grain_size.is_some()),
            ("permeability", m.permeability.is_some()),
            ("seepage_law", m.seepage_law.is_some()),
        ];
        if let Some((key, _)) = stray.iter().find(|(_, set)| *set) {
            return Err((
                format!("{p}.{key}"),
                "applies to porous materials only: give porosity (0 < n < 1) too".into(),
            ));
        }
        return Ok(());
    };
    if !(n.is_finite() && n > 0.0 && n < 1.0) {
        return Err((format!("{p}.porosity"), format!("is {}; must be in (0, 1), exclusive", num(n))));
    }
    magnitude(&format!("{p}.porosity"), n, POROSITY_RANGE, "(soils and porous rock)")?;
    if m.formulation == Some(Formulation::TotalLagrangian) {
        return Err((
            format!("{p}.porosity"),
            "a total-Lagrangian body cannot be porous (use updated_lagrangian)".into(),
        ));
    }
    if let Some(d) = m.grain_size {
        positive(&format!("{p}.grain_size"), d).map_err(|(k, msg)| (k, format!("{msg} (m)")))?;
        magnitude(&format!("{p}.grain_size"), d, GRAIN_SIZE_RANGE, "m")?;
    }
    if let Some(k) = m.permeability {
        positive(&format!("{p}.permeability"), k).map_err(|(key, msg)| (key, format!("{msg} (m², intrinsic)")))?;
        magnitude(&format!("{p}.permeability"), k, PERMEABILITY_RANGE, "m², intrinsic")?;
    }
    let law = m.seepage_law.unwrap_or_default();
    let needs_d = match law {
        SeepageLaw::Darcy => {
            if m.permeability.is_none() {
                return Err((format!("{p}.permeability"), "is required with seepage_law = \"darcy\" (intrinsic permeability, m², > 0); or choose kozeny_carman, ergun or den_adel with grain_size".into()));
            }
            false
        }
        SeepageLaw::KozenyCarman => m.permeability.is_none(),
        SeepageLaw::Ergun | SeepageLaw::DenAdel => true,
    };
    if needs_d && m.grain_size.is_none() {
        return Err((
            format!("{p}.grain_size"),
            format!("is required with seepage_law = \"{}\" (m, > 0)", law_name(law)),
        ));
    }
    Ok(())
}

fn law_name(l: SeepageLaw) -> &'static str {
    match l {
        SeepageLaw::Darcy => "darcy",
        SeepageLaw::KozenyCarman => "kozeny_carman",
        SeepageLaw::Ergun => "ergun",
        SeepageLaw::DenAdel => "den_adel",
    }
}
