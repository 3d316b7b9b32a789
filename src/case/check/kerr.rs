//! `[kerr]`: a 2D case with a plate; a preset or c, k and G in range; an impact plate that
//! starts moving down. The check resolves the parameters once, for the scene to carry.

use super::values::Problem;
use crate::case::presets;
use crate::case::scene::{KerrResolved, KerrSpec, PlateModeSpec, Scene};

/// Checks the scene's `[kerr]` and returns its parameters (None without `[kerr]`).
pub fn check_kerr(s: &Scene) -> Result<Option<KerrResolved>, Problem> {
    let Some(spec) = &s.kerr else { return Ok(None) };
    let resolved = resolve(spec)?;
    if s.dimension != 2 {
        return Err(("kerr".into(), "the Kerr strip model is plane strain: 2D cases only (dimension = 2)".into()));
    }
    let Some(plate) = &s.plate else {
        return Err(("kerr".into(), "needs a [plate]: the model predicts the plate's settlement or force".into()));
    };
    if plate.mode == PlateModeSpec::Impact && plate.initial_speed.unwrap_or(0.0) < 0.0 {
        return Err((
            "plate.initial_speed".into(),
            "must be >= 0 (m/s, downward) with [kerr]: the model starts at first contact".into(),
        ));
    }
    Ok(Some(resolved))
}

/// The parameters of a `[kerr]` and the preset they come from; the error is a key path
/// (`kerr.c`) and what is allowed.
fn resolve(spec: &KerrSpec) -> Result<KerrResolved, Problem> {
    let given = [("c", spec.c), ("k", spec.k), ("G", spec.g)];
    if let Some(name) = &spec.preset {
        if let Some((key, _)) = given.iter().find(|(_, v)| v.is_some()) {
            return Err((format!("kerr.{key}"), "give a preset or c, k and G, not both".into()));
        }
        let p = presets::find(name).map_err(|e| ("kerr.preset".to_string(), e.to_string()))?;
        let (c, k, g) = p.kerr_values();
        return Ok(KerrResolved { c, k, g, preset: Some(name.clone()) });
    }
    let units = |key: &str| if key == "G" { "N/m, >= 0" } else { "N/m³, > 0" };
    if let Some((key, _)) = given.iter().find(|(_, v)| v.is_none()) {
        return Err((
            format!("kerr.{key}"),
            format!("is required without a preset ({}); or give preset = \"NAME\" (`tanah presets`)", units(key)),
        ));
    }
    let (c, k, g) = (spec.c.unwrap_or(0.0), spec.k.unwrap_or(0.0), spec.g.unwrap_or(0.0));
    for (key, v) in [("c", c), ("k", k), ("G", g)] {
        let ok = v.is_finite() && (v > 0.0 || (key == "G" && v == 0.0));
        if !ok {
            return Err((format!("kerr.{key}"), format!("is {v}; must be a finite number ({})", units(key))));
        }
    }
    Ok(KerrResolved { c, k, g, preset: None })
}
