//! The `[plate]` section: its shape, the keys of its mode and their ranges.

use super::values::{COORDINATE_MAX, Check, check_shape, magnitude, non_negative, positive, speed, time};
use crate::case::message::num;
use crate::case::scene::{MaterialType, PlateModeSpec, PlateSpec, Scene, Shape};

/// The `[plate]` section: shape, mode-specific keys and their ranges.
pub fn check_plate(pl: &PlateSpec, s: &Scene) -> Check {
    if !matches!(pl.shape, Shape::Box { .. }) {
        return Err(("plate.shape.type".into(), "a plate must be a \"box\"".into()));
    }
    check_shape("plate.shape", &pl.shape, s.dimension)?;
    non_negative("plate.start", pl.start)?;
    time("plate.start", pl.start)?;
    if let Some(dt) = pl.log_interval {
        positive("plate.log_interval", dt)?;
        time("plate.log_interval", dt)?;
    }
    if !s.materials.values().any(|m| m.kind != MaterialType::Fluid)
        || !s.regions.iter().any(|r| s.materials.get(&r.material).is_some_and(|m| m.kind != MaterialType::Fluid))
    {
        return Err((
            "plate".into(),
            "a plate loads soil or an elastic solid, and this scene has none: pushed into water it would meet the \
             floor with no reaction to measure (add a soil or elastic region under it)"
                .into(),
        ));
    }
    let (mode, foreign) = match pl.mode {
        PlateModeSpec::Velocity => (
            "velocity",
            [
                ("mass", pl.mass.is_some()),
                ("initial_speed", pl.initial_speed.is_some()),
                ("load", pl.load.is_some()),
                ("load_ramp", pl.load_ramp.is_some()),
            ]
            .to_vec(),
        ),
        PlateModeSpec::Impact => (
            "impact",
            [
                ("speed", pl.speed.is_some()),
                ("schedule", pl.schedule.is_some()),
                ("max_settlement", pl.max_settlement.is_some()),
            ]
            .to_vec(),
        ),
    };
    if let Some((key, _)) = foreign.iter().find(|(_, set)| *set) {
        return Err((format!("plate.{key}"), format!("does not apply to mode = \"{mode}\"")));
    }
    match pl.mode {
        PlateModeSpec::Velocity => {
            match (&pl.speed, &pl.schedule) {
                (Some(v), None) => {
                    non_negative("plate.speed", *v)?;
                    speed("plate.speed", *v)?;
                }
                (None, Some(sch)) => {
                    if sch.is_empty() {
                        return Err(("plate.schedule".into(), "needs at least one [time, speed] pair".into()));
                    }
                    for (k, [t, v]) in sch.iter().enumerate() {
                        non_negative(&format!("plate.schedule[{k}]"), *t)?;
                        non_negative(&format!("plate.schedule[{k}]"), *v)?;
                        time(&format!("plate.schedule[{k}]"), *t)?;
                        speed(&format!("plate.schedule[{k}]"), *v)?;
                        if k > 0 && *t <= sch[k - 1][0] {
                            return Err((format!("plate.schedule[{k}]"), "times must increase".into()));
                        }
                    }
                }
                (Some(_), Some(_)) => return Err(("plate.schedule".into(), "give speed or schedule, not both".into())),
                (None, None) => {
                    return Err((
                        "plate.speed".into(),
                        "is required for mode = \"velocity\" (m/s, >= 0; or a schedule)".into(),
                    ));
                }
            }
            if let Some(m) = pl.max_settlement
                && !(m > 0.0 && m <= COORDINATE_MAX)
            {
                return Err((
                    "plate.max_settlement".into(),
                    format!(
                        "is {}; must be in (0, {max}] m (every coordinate of a case is within ±{max} m)",
                        num(m),
                        max = num(COORDINATE_MAX)
                    ),
                ));
            }
        }
        PlateModeSpec::Impact => check_impact(pl)?,
    }
    Ok(())
}

/// The keys of an impact plate: mass, initial speed, dead load and its ramp.
fn check_impact(pl: &PlateSpec) -> Check {
    let m = pl.mass.ok_or_else(|| {
        ("plate.mass".to_string(), "is required for mode = \"impact\" (kg/m in 2D, kg in 3D, > 0)".into())
    })?;
    positive("plate.mass", m)?;
    magnitude("plate.mass", m, (1e-6, 1e12), "kg/m in 2D, kg in 3D")?;
    let v = pl.initial_speed.unwrap_or(0.0);
    if !v.is_finite() {
        return Err(("plate.initial_speed".into(), format!("is {}; must be a finite speed in m/s", num(v))));
    }
    magnitude("plate.initial_speed", v.abs(), (0.0, super::values::SPEED_MAX), "m/s (in magnitude)")
        .map_err(|(k, _)| (k, format!("is {}; must be within ±{} m/s", num(v), num(super::values::SPEED_MAX))))?;
    if let Some(q) = pl.load {
        non_negative("plate.load", q)?;
        magnitude("plate.load", q, (0.0, 1e10), "Pa")?;
    }
    if let Some(r) = pl.load_ramp {
        non_negative("plate.load_ramp", r)?;
        time("plate.load_ramp", r)?;
        if pl.load.is_none() {
            return Err(("plate.load_ramp".into(), "needs a plate.load to ramp (Pa)".into()));
        }
    }
    Ok(())
}
