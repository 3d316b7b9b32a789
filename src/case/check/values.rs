//! Plain checks of one value, each naming the key path and what is allowed.

use crate::case::message::{num, nums};
use crate::case::scene::Shape;

/// A problem: the key path and what is wrong and allowed.
pub type Problem = (String, String);

/// The result of a check.
pub type Check = Result<(), Problem>;

pub fn positive(path: &str, v: f64) -> Check {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err((path.into(), format!("is {}; must be a finite number > 0", num(v))))
    }
}

pub fn non_negative(path: &str, v: f64) -> Check {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err((path.into(), format!("is {}; must be a finite number >= 0", num(v))))
    }
}

pub fn finite(path: &str, v: f64, unit: &str) -> Check {
    if v.is_finite() { Ok(()) } else { Err((path.into(), format!("is {}; must be a finite number ({unit})", num(v)))) }
}

/// A positive value within `range` (inclusive), `unit` for the message.
pub fn magnitude(path: &str, v: f64, (lo, hi): (f64, f64), unit: &str) -> Check {
    if v.is_finite() && v >= lo && v <= hi {
        Ok(())
    } else {
        Err((path.into(), format!("is {}; must be in [{}, {}] {unit}", num(v), num(lo), num(hi))))
    }
}

/// The largest coordinate of a shape or the domain (m): far beyond any scene, small enough
/// that positions keep their precision.
pub const COORDINATE_MAX: f64 = 1e6;
/// The most corners of a polygon (each particle of the filling tests every corner).
pub const MAX_CORNERS: usize = 10_000;
/// The largest speed of a wall, a plate or a region's start (m/s).
pub const SPEED_MAX: f64 = 1e3;

/// The longest time of a case (s): end time, ramps, damping, plate start, output interval.
pub const TIME_MAX: f64 = 1e7;

/// A time (s) in [0, [`TIME_MAX`]].
pub fn time(path: &str, v: f64) -> Check {
    magnitude(path, v, (0.0, TIME_MAX), "s")
}

/// A speed (m/s) in [0, [`SPEED_MAX`]].
pub fn speed(path: &str, v: f64) -> Check {
    magnitude(path, v, (0.0, SPEED_MAX), "m/s")
}

/// A vector of `dim` finite numbers (or empty, if allowed), each within `max` in magnitude.
pub fn bounded_vector(path: &str, v: &[f64], dim: usize, allow_empty: bool, max: f64, unit: &str) -> Check {
    vector(path, v, dim, allow_empty)?;
    if let Some(x) = v.iter().find(|x| x.abs() > max) {
        return Err((path.into(), format!("has the component {}; each must be within ±{} {unit}", num(*x), num(max))));
    }
    Ok(())
}

pub fn vector(path: &str, v: &[f64], dim: usize, allow_empty: bool) -> Check {
    if (allow_empty && v.is_empty()) || (v.len() == dim && v.iter().all(|x| x.is_finite())) {
        Ok(())
    } else {
        Err((
            path.into(),
            format!("has {} components {}; must be {dim} finite numbers (dimension = {dim})", v.len(), nums(v)),
        ))
    }
}

pub fn check_shape(path: &str, s: &Shape, dim: usize) -> Check {
    if let Shape::Polygon { points } = s {
        if dim != 2 {
            return Err((format!("{path}.type"), "\"polygon\" is for 2D cases".into()));
        }
        if points.len() > MAX_CORNERS {
            return Err((
                format!("{path}.points"),
                format!("has {} corners; a polygon may have at most {MAX_CORNERS}", points.len()),
            ));
        }
        if points.len() < 3 {
            return Err((
                format!("{path}.points"),
                format!("has {} corners; needs at least 3 [x, y] pairs of finite numbers", points.len()),
            ));
        }
        if let Some(k) = points.iter().position(|c| c.iter().any(|x| !(x.is_finite() && x.abs() <= COORDINATE_MAX))) {
            return Err((
                format!("{path}.points"),
                format!(
                    "corner {k} is {}; every corner must be two finite numbers within ±{} m",
                    nums(&points[k]),
                    num(COORDINATE_MAX)
                ),
            ));
        }
        let n = points.len();
        let area: f64 =
            (0..n).map(|k| points[k][0] * points[(k + 1) % n][1] - points[(k + 1) % n][0] * points[k][1]).sum();
        if area.abs() < 1e-12 {
            return Err((format!("{path}.points"), "enclose no area".into()));
        }
        return Ok(());
    }
    let (min, max) = s.bounds();
    let (min, max) = (&min, &max);
    bounded_vector(&format!("{path}.min"), min, dim, false, COORDINATE_MAX, "m")?;
    bounded_vector(&format!("{path}.max"), max, dim, false, COORDINATE_MAX, "m")?;
    for a in 0..dim {
        if max[a] <= min[a] {
            return Err((
                format!("{path}.max"),
                format!("must be greater than min on every axis (axis {a}: {} <= {})", num(max[a]), num(min[a])),
            ));
        }
    }
    Ok(())
}

pub fn in_range(path: &str, v: f64, lo: f64, hi: f64, what: &str) -> Check {
    if v.is_finite() && v >= lo && v <= hi {
        Ok(())
    } else {
        Err((path.into(), format!("is {}; must be {what}", num(v))))
    }
}
