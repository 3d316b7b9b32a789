//! The `[plate]` section: its shape, the keys of its mode and their ranges.

use super::values::{Check, check_shape, non_negative, positive};
use crate::case::message::num;
use crate::case::scene::{PlateModeSpec, PlateSpec, Scene, Shape};

/// The `[plate]` section: shape, mode-specific keys and their ranges.
pub fn check_plate(pl: &PlateSpec, s: &Scene) -> Check {
    if !matches!(pl.shape, Shape::Box { .. }) {
        return Err(("plate.shape.type".into(), "a plate must be a \"box\"".into()));
    }
    check_shape("plate.shape", &pl.shape, s.dimension)?;
    non_negative("plate.start", pl.start)?;
    if let Some(dt) = pl.log_interval {
        positive("plate.log_interval", dt)?;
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
                (Some(v), None) => non_negative("plate.speed", *v)?,
                (None, Some(sch)) => {
                    if sch.is_empty() {
                        return Err(("plate.schedule".into(), "needs at least one [time, speed] pair".into()));
                    }
                    for (k, [t, v]) in sch.iter().enumerate() {
                        non_negative(&format!("plate.schedule[{k}]"), *t)?;
                        non_negative(&format!("plate.schedule[{k}]"), *v)?;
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
            if let Some(m) = pl.max_settlement {
                positive("plate.max_settlement", m)?;
            }
        }
        PlateModeSpec::Impact => {
            let m = pl.mass.ok_or_else(|| {
                ("plate.mass".to_string(), "is required for mode = \"impact\" (kg/m in 2D, kg in 3D, > 0)".into())
            })?;
            positive("plate.mass", m)?;
            let v = pl.initial_speed.unwrap_or(0.0);
            if !v.is_finite() {
                return Err(("plate.initial_speed".into(), format!("is {}; must be a finite speed in m/s", num(v))));
            }
            if let Some(q) = pl.load {
                non_negative("plate.load", q)?;
            }
            if let Some(r) = pl.load_ramp {
                non_negative("plate.load_ramp", r)?;
                if pl.load.is_none() {
                    return Err(("plate.load_ramp".into(), "needs a plate.load to ramp (Pa)".into()));
                }
            }
        }
    }
    Ok(())
}
