//! `[[reservoirs]]` and `[[drains]]`: boxes inside the domain, a reservoir on the scene's edge
//! (against the domain's boundary or a wall) with a level inside the domain, its water a fluid
//! of the scene, no solid in either box, and water in a scene that has a drain.

use super::values::{Check, check_shape, time};
use crate::case::message::{num, nums};
use crate::case::scene::{MaterialType, Scene, Shape};

/// Bounds of a box shape, or the problem of another shape.
fn box_of(path: &str, shape: &Shape, dim: usize, what: &str) -> Result<(Vec<f64>, Vec<f64>), (String, String)> {
    check_shape(&format!("{path}.shape"), shape, dim)?;
    match shape {
        Shape::Box { min, max } => Ok((min.clone(), max.clone())),
        _ => Err((format!("{path}.shape.type"), format!("a {what} must be a \"box\""))),
    }
}

/// Do the boxes overlap (with positive volume)?
fn overlap(a: &(Vec<f64>, Vec<f64>), b: &(Vec<f64>, Vec<f64>), dim: usize) -> bool {
    (0..dim).all(|k| a.0[k] < b.1[k] && b.0[k] < a.1[k])
}

/// The box inside the domain, and holding no solid region.
fn placed(path: &str, b: &(Vec<f64>, Vec<f64>), s: &Scene, lo: &[f64], hi: &[f64]) -> Check {
    let dim = s.dimension;
    if (0..dim).any(|k| b.0[k] < lo[k] || b.1[k] > hi[k]) {
        return Err((
            format!("{path}.shape"),
            format!(
                "{} to {} is not inside the domain {} to {}",
                nums(&b.0[..dim]),
                nums(&b.1[..dim]),
                nums(&lo[..dim]),
                nums(&hi[..dim])
            ),
        ));
    }
    for (k, r) in s.regions.iter().enumerate() {
        let solid = s.materials.get(&r.material).is_some_and(|m| m.kind != MaterialType::Fluid);
        if solid && overlap(b, &r.shape.bounds(), dim) {
            return Err((
                format!("{path}.shape"),
                format!("overlaps regions[{k}] (materials.{}): the box may hold water only", r.material),
            ));
        }
    }
    Ok(())
}

/// Does one side face of the box (across a horizontal axis: the river or lake lies beyond
/// it) lie on the domain's boundary or against a wall (within dx)? A container's walls are
/// its sides, a box wall is its whole box.
fn on_edge(b: &(Vec<f64>, Vec<f64>), s: &Scene, lo: &[f64], hi: &[f64]) -> bool {
    let (dim, dx) = (s.dimension, s.solver.dx);
    let across =
        |w: &(Vec<f64>, Vec<f64>), a: usize| (0..dim).filter(|&k| k != a).all(|k| w.0[k] < b.1[k] && b.0[k] < w.1[k]);
    (0..dim - 1).any(|a| {
        [(b.0[a], lo[a]), (b.1[a], hi[a])].iter().any(|&(f, edge)| {
            (f - edge).abs() <= dx
                || s.walls.iter().any(|w| {
                    let bw = w.shape.bounds();
                    match w.shape {
                        Shape::Container { .. } => {
                            ((f - bw.0[a]).abs() <= dx || (f - bw.1[a]).abs() <= dx) && across(&bw, a)
                        }
                        _ => bw.0[a] <= f + dx && bw.1[a] >= f - dx && across(&bw, a),
                    }
                })
        })
    })
}

/// The level schedule: times increasing, levels inside the domain's height.
fn check_level(path: &str, level: &[[f64; 2]], lo: f64, hi: f64) -> Check {
    if level.is_empty() {
        return Err((path.into(), "needs a level (m) or at least one [time, level] pair".into()));
    }
    for (k, [t, y]) in level.iter().enumerate() {
        let at = if level.len() == 1 { path.to_string() } else { format!("{path}[{k}]") };
        time(&at, *t)?;
        if !(y.is_finite() && *y >= lo && *y <= hi) {
            return Err((
                at,
                format!("level {} m is outside the domain's height [{}, {}] m", num(*y), num(lo), num(hi)),
            ));
        }
        if k > 0 && *t <= level[k - 1][0] {
            return Err((at, "times must increase".into()));
        }
    }
    Ok(())
}

/// Every reservoir and drain of the scene.
pub fn check_open_boundaries(s: &Scene) -> Check {
    if s.reservoirs.is_empty() && s.drains.is_empty() {
        return Ok(());
    }
    let dim = s.dimension;
    let (Some(lo), Some(hi)) = (&s.domain.min, &s.domain.max) else {
        let key = if s.reservoirs.is_empty() { "drains" } else { "reservoirs" };
        return Err((key.into(), "needs domain.min and domain.max (the boxes lie on the domain's edge)".into()));
    };
    let fluids: Vec<&String> =
        s.materials.iter().filter(|(_, m)| m.kind == MaterialType::Fluid).map(|(n, _)| n).collect();
    let mut names: Vec<String> = Vec::new();
    for (k, r) in s.reservoirs.iter().enumerate() {
        let path = format!("reservoirs[{k}]");
        let b = box_of(&path, &r.shape, dim, "reservoir")?;
        placed(&path, &b, s, lo, hi)?;
        if !on_edge(&b, s, lo, hi) {
            return Err((
                format!("{path}.shape"),
                "does not touch the scene's edge: one side face must lie on the domain's boundary or against a \
                 side wall (within dx), where the river or lake it stands for lies beyond"
                    .into(),
            ));
        }
        match (&r.material, fluids.len()) {
            (Some(m), _) if !fluids.contains(&m) => {
                return Err((format!("{path}.material"), format!("`{m}` is not a fluid material of the scene")));
            }
            (None, 0) => return Err((path, "the scene has no fluid material for its water".into())),
            (None, n) if n > 1 => {
                return Err((format!("{path}.material"), "is required: the scene has more than one fluid".into()));
            }
            _ => {}
        }
        check_level(&format!("{path}.level"), &r.level, lo[dim - 1], hi[dim - 1])?;
        names.push(r.label(k));
    }
    let water = !s.reservoirs.is_empty()
        || s.regions.iter().any(|r| s.materials.get(&r.material).is_some_and(|m| m.kind == MaterialType::Fluid));
    for (k, d) in s.drains.iter().enumerate() {
        let path = format!("drains[{k}]");
        let b = box_of(&path, &d.shape, dim, "drain")?;
        placed(&path, &b, s, lo, hi)?;
        if !water {
            return Err((path, "the scene has no water to drain (no fluid region and no reservoir)".into()));
        }
        names.push(d.label(k));
    }
    for (k, n) in names.iter().enumerate() {
        let ok = n.chars().all(|c| c.is_alphanumeric() || c == '_');
        if !ok || names[..k].contains(n) {
            let (list, i) = if k < s.reservoirs.len() { ("reservoirs", k) } else { ("drains", k - s.reservoirs.len()) };
            let why = if ok { "is used twice" } else { "must have only letters, digits and `_`" };
            return Err((format!("{list}[{i}].name"), format!("`{n}` {why} (it names columns of reservoir.csv)")));
        }
    }
    Ok(())
}
