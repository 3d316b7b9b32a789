//! Dam break against Martin & Moyce (1952), n² = 2.
//!
//! Martin & Moyce did not record the instant of release; every run's clock was set so that
//! it read T = 1.19 when the front was at Z = 1.44. The simulated clock is shifted the same
//! way before the front (Table 2) is compared. The residual height at the wall (Table 6) is
//! compared on the measured clock (t = 0 at release): the anchor describes the front's late
//! start, not the column's fall at the wall; bounded for τ ≤ 1.84, reported for τ 2.00-3.44.
//! The unanchored front and Koshizuka & Oka (1996) are reported without a bound.

use super::outcome::{Outcome, refused, toe};
use super::reference;
use crate::case::scene::Shape;
use crate::case::{AnySimulation, build, load};
use crate::solver::Simulation;
use crate::solver::core::particles::Kind;
use anyhow::{Context, Result, bail};
use glam::DVec2;
use std::fmt::Write;

/// The column and tank as loaded: the back wall at `x0`, the floor at `y0`, width `a`.
#[derive(Debug)]
struct Column {
    x0: f64,
    y0: f64,
    a: f64,
}

/// Finds the water column (a box region of fluid, height 2a) standing against the back wall
/// of the scene's container; lengthens the tank to 8a when it is shorter, so that neither the
/// front nor a reflected wave reaches the compared points.
fn prepare(scene: &mut crate::case::Scene) -> Result<Column> {
    if scene.dimension != 2 {
        return Err(refused(format!("dam_break validates a 2D scene (dimension = {})", scene.dimension)));
    }
    let fluid: Vec<&str> = scene
        .materials
        .iter()
        .filter(|(_, m)| m.kind == crate::case::scene::MaterialType::Fluid)
        .map(|(n, _)| n.as_str())
        .collect();
    let regions: Vec<_> = scene.regions.iter().filter(|r| fluid.contains(&r.material.as_str())).collect();
    let [region] = regions.as_slice() else {
        return Err(refused(format!("dam_break needs exactly one water region (found {})", regions.len())));
    };
    let Shape::Box { min, max } = &region.shape else {
        return Err(refused("dam_break: the water region must be a box (Martin & Moyce's rectangular column)"));
    };
    let (a, height) = (max[0] - min[0], max[1] - min[1]);
    if ((height / a) - 2.0).abs() > 1e-6 {
        return Err(refused(format!(
            "dam_break: Martin & Moyce's tables used here are for n^2 = 2 (height 2a); the water region is \
             {a} m wide and {height} m high (regions.*.shape)"
        )));
    }
    let dx = scene.solver.dx;
    let wall = scene
        .walls
        .iter_mut()
        .find_map(|w| match &mut w.shape {
            Shape::Container { min: cmin, max: cmax, .. } => Some((cmin, cmax)),
            _ => None,
        })
        .ok_or_else(|| refused("dam_break needs a container wall (the tank)"))?;
    let (cmin, cmax) = wall;
    if (cmin[0] - min[0]).abs() > 0.5 * dx || (cmin[1] - min[1]).abs() > 0.5 * dx {
        return Err(refused(format!(
            "dam_break: the water column must stand in the tank's corner (tank from {:?}, column from {:?})",
            cmin, min
        )));
    }
    let length = cmax[0] - cmin[0];
    if length < 8.0 * a {
        let grow = cmin[0] + 8.0 * a - cmax[0];
        cmax[0] += grow;
        if let Some(dmax) = scene.domain.max.as_mut() {
            dmax[0] += grow;
        }
    }
    Ok(Column { x0: min[0], y0: min[1], a })
}

/// Top of the continuous water column at the wall: the fluid particles within two spacings
/// of the back wall, from the floor up to the first gap wider than 2 dx (a few particles
/// cling to a no-slip wall above the column), plus dx/2.
fn wall_height(s: &Simulation<DVec2>, c: &Column) -> f64 {
    let (p, dx) = (&s.particles, s.settings.dx);
    let mut ys: Vec<f64> = (0..p.len())
        .filter(|&i| p.kind[i] == Kind::Fluid && p.pos[i].x - c.x0 < 2.0 * dx)
        .map(|i| p.pos[i].y - c.y0)
        .collect();
    ys.sort_by(f64::total_cmp);
    if ys.is_empty() || ys[0] > 2.0 * dx {
        return 0.0;
    }
    let end = ys.windows(2).position(|w| w[1] - w[0] > 2.0 * dx).unwrap_or(ys.len() - 1);
    ys[end] + 0.5 * dx
}

/// Time at which a rising history first reaches `z` (linear interpolation).
fn time_at(history: &[(f64, f64)], z: f64) -> Option<f64> {
    history
        .windows(2)
        .find(|w| w[0].1 < z && w[1].1 >= z)
        .map(|w| w[0].0 + (z - w[0].1) / (w[1].1 - w[0].1) * (w[1].0 - w[0].0))
}

/// Largest relative front error against `table` over its points with `lo < T <= hi`, the
/// simulated clock shifted by `shift` (T_exp = T_sim + shift).
fn front_error(history: &[(f64, f64)], table: &[(f64, f64)], shift: f64, lo: f64, hi: f64) -> Result<f64> {
    let mut worst: f64 = 0.0;
    for &(t, z) in table.iter().filter(|(t, _)| *t > lo && *t <= hi) {
        let zs = reference::interpolate(history, t - shift)
            .with_context(|| format!("the front history does not reach T = {t} (shift {shift:.3})"))?;
        worst = worst.max((zs - z).abs() / z);
    }
    Ok(worst)
}

/// Last τ of the bounded residual heights; the later ones, to [`TAU_LATE`], are reported.
const TAU_EARLY: f64 = 1.84;
/// Last τ of the reported residual heights.
const TAU_LATE: f64 = 3.44;

/// Largest |H - H_exp| against Table 6 over its points with `lo < τ <= hi`, on the measured
/// clock (T = √2 τ from the release, no shift).
fn height_error(heights: &[(f64, f64)], lo: f64, hi: f64) -> Result<f64> {
    let mut worst: f64 = 0.0;
    for &(tau, h) in reference::MARTIN_MOYCE_HEIGHT.iter().filter(|p| p.0 > lo && p.0 <= hi) {
        let hs = reference::interpolate(heights, std::f64::consts::SQRT_2 * tau)
            .with_context(|| format!("no height at tau = {tau}"))?;
        worst = worst.max((hs - h).abs());
    }
    Ok(worst)
}

/// What one run recorded after every step: (T_sim, Z) and (T_sim, H), and the clock shift
/// that puts its front at Z = 1.44 at T = 1.19.
struct Histories {
    fronts: Vec<(f64, f64)>,
    heights: Vec<(f64, f64)>,
    shift: f64,
}

/// Steps the dam break until every compared point is passed: the front's on the anchored
/// clock, the heights' on the measured one, Koshizuka & Oka's.
fn record(sim: &mut Simulation<DVec2>, col: &Column) -> Result<Histories> {
    let g = sim.settings.gravity.length();
    let dx = sim.settings.dx;
    let t_scale = (2.0 * g / col.a).sqrt();
    let front = |s: &Simulation<DVec2>| {
        let p = &s.particles;
        let fluid: Vec<usize> = (0..p.len()).filter(|&i| p.kind[i] == Kind::Fluid).collect();
        (toe(p, &fluid, dx) - col.x0) / col.a
    };
    let mut fronts = vec![(0.0, front(sim))];
    let mut heights = vec![(0.0, wall_height(sim, col) / (2.0 * col.a))];
    let (t_anchor, z_anchor) = reference::MARTIN_MOYCE_ANCHOR;
    let t_front_end = reference::MARTIN_MOYCE.last().map_or(0.0, |p| p.0);
    let t_end = (std::f64::consts::SQRT_2 * TAU_LATE).max(reference::KOSHIZUKA_OKA[8].0) + 0.05;
    let mut shift = None;
    loop {
        let t = sim.time * t_scale;
        if let Some(s) = shift {
            if t > t_end && t > t_front_end - s + 0.05 {
                break;
            }
        } else if t > 4.0 * t_anchor {
            bail!("the front did not reach Z = {z_anchor} by T = {t:.2}");
        }
        sim.step()?;
        let t = sim.time * t_scale;
        fronts.push((t, front(sim)));
        heights.push((t, wall_height(sim, col) / (2.0 * col.a)));
        if shift.is_none() {
            shift = time_at(&fronts, z_anchor).map(|ts| t_anchor - ts);
        }
    }
    Ok(Histories { fronts, heights, shift: shift.context("no anchor")? })
}

/// The CSV files: the histories (both clocks) and the reference tables.
fn curves(r: &Histories) -> Result<Vec<(String, String)>> {
    let mut history = String::from("T_sim,T_anchored,Z,H\n");
    for (f, h) in r.fronts.iter().zip(&r.heights) {
        writeln!(history, "{:.5},{:.5},{:.5},{:.5}", f.0, f.0 + r.shift, f.1, h.1)?;
    }
    let mut table = String::from("table,T,value\n");
    for (t, z) in reference::MARTIN_MOYCE {
        writeln!(table, "front,{t},{z}")?;
    }
    for (tau, h) in reference::MARTIN_MOYCE_HEIGHT {
        writeln!(table, "height,{},{h}", std::f64::consts::SQRT_2 * tau)?;
    }
    for (t, z) in reference::KOSHIZUKA_OKA {
        writeln!(table, "koshizuka_oka,{t},{z}")?;
    }
    Ok(vec![("dam_break_history.csv".into(), history), ("dam_break_reference.csv".into(), table)])
}

/// Runs the dam break and compares the front (anchored clock) and the residual height at the
/// wall (measured clock) with Martin & Moyce.
pub fn dam_break(overrides: &[String]) -> Result<Outcome> {
    let mut scene = load("dam_break", overrides)?;
    let col = prepare(&mut scene)?;
    let mut sim = match build(&scene).map_err(anyhow::Error::msg)? {
        AnySimulation::D2(s) => s,
        AnySimulation::D3(_) => bail!("dam_break: expected a 2D scene"),
    };
    let r = record(&mut sim, &col)?;
    let (t_anchor, _) = reference::MARTIN_MOYCE_ANCHOR;
    let t_front_end = reference::MARTIN_MOYCE.last().map_or(0.0, |p| p.0);
    let front_anchored = front_error(&r.fronts, &reference::MARTIN_MOYCE, r.shift, t_anchor, t_front_end)?;
    let front_raw = front_error(&r.fronts, &reference::MARTIN_MOYCE, 0.0, 0.0, t_front_end)?;
    let ko = front_error(&r.fronts, &reference::KOSHIZUKA_OKA, 0.0, 0.0, f64::INFINITY)?;
    let early = height_error(&r.heights, 0.0, TAU_EARLY)?;
    let late = height_error(&r.heights, TAU_EARLY, TAU_LATE)?;
    Ok(Outcome {
        rows: vec![
            (
                format!("front, clock anchored (shift {:+.3}), max |Z-Z_exp|/Z_exp, 1.19<T<=3.33", r.shift),
                front_anchored,
                Some(0.05),
            ),
            (
                format!("residual height at the wall, measured clock, max |H-H_exp|, tau<={TAU_EARLY}"),
                early,
                Some(0.03),
            ),
            (
                format!("residual height at the wall, measured clock, max |H-H_exp|, {TAU_EARLY}<tau<={TAU_LATE}"),
                late,
                None,
            ),
            ("front, clock unanchored (t=0 at release), max |Z-Z_exp|/Z_exp, T<=3.33".into(), front_raw, None),
            ("front against Koshizuka & Oka 1996, unanchored, T<=3.1".into(), ko, None),
        ],
        curves: curves(&r)?,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_tank_is_lengthened_to_8a_and_other_columns_are_refused() {
        let mut scene = load("dam_break", &[]).unwrap();
        let col = prepare(&mut scene).unwrap();
        assert_eq!((col.x0, col.y0, col.a), (0.0, 0.0, 1.0));
        let Shape::Container { max, .. } = &scene.walls[0].shape else { panic!("a container") };
        assert!((max[0] - 8.0).abs() < 1e-12, "tank to {}", max[0]);
        assert!(scene.domain.max.as_ref().unwrap()[0] > 8.0);
        // a 0.5 m column, 1 m high: followed (a = 0.5, the tank already 8a long)
        let mut half = load("dam_break", &["regions.0.shape.max=[0.5, 1.0]".into()]).unwrap();
        assert_eq!(prepare(&mut half).unwrap().a, 0.5);
        let Shape::Container { max, .. } = &half.walls[0].shape else { panic!("a container") };
        assert_eq!(max[0], 4.0);
        // n² = 1.5 has no table here
        let mut low = load("dam_break", &["regions.0.shape.max=[1.0, 1.5]".into()]).unwrap();
        let e = prepare(&mut low).unwrap_err().to_string();
        assert!(e.contains("n^2 = 2"), "{e}");
    }
}
