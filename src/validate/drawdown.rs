//! Rapid drawdown: the river-side slope of the reference embankment, saturated by a river held
//! at its level, and the same slope after the river is lowered faster than the slope drains.
//!
//! The factor of safety by strength reduction (c/F and tan φ/F in every c-φ soil, bisection on
//! F; failure: the largest displacement of the river-side slope's soil grows by more than
//! 0.5 % of its height after the damping, [`super::stand`]) of two scenes: "before", the case
//! with the river's level held at its first value for the whole run, and "after", the case as
//! given (the drawdown within the run). The watched particles are the soil above the river's
//! base on the river's side of the domain's middle, so that the land side (whose standing water
//! drains through the embankment after the drawdown) does not decide. Textbooks (e.g. Duncan,
//! Wright & Brandon 2014, Soil Strength and Slope Stability, ch. 7) expect F after < F before:
//! the river's pressure on the face is gone while the pore water has not drained. Reported
//! rows; the water mass balance of the F = 1 run with the drawdown is bounded.

use super::flood::balance_row;
use super::outcome::{Outcome, Rows, refused};
use super::stand::{Watched, bisect_factor, run_reduced_where};
use crate::case::scene::Shape;
use crate::case::{Scene, load};
use crate::solver::Simulation;
use crate::solver::core::particles::Kind;
use anyhow::{Context, Result};
use glam::DVec2;

/// Width of the final bracket on F.
const TOLERANCE: f64 = 0.06;

/// What the F = 1 run shows at its end: (mean pore pressure in the watched soil (Pa), largest
/// displacement of the watched soil (m)).
fn slope_state(sim: &Simulation<DVec2>, watched: Watched) -> (f64, f64) {
    let p = &sim.particles;
    let pore = sim.seepage().map(|s| &s.pore_pressure);
    let (mut sum, mut n, mut u) = (0.0, 0usize, 0.0f64);
    for i in 0..p.len() {
        if p.kind[i] == Kind::Solid && watched(&sim.materials[p.group[i] as usize].name, p.pos0[i]) {
            sum += pore.map_or(0.0, |q| q[i]);
            n += 1;
            u = u.max((p.pos[i] - p.pos0[i]).length());
        }
    }
    (sum / n.max(1) as f64, u)
}

/// One scene's factor of safety.
struct Factor {
    /// F, the number of runs, the final bracket.
    f: f64,
    runs: usize,
    bracket: (f64, f64),
    /// The run at F = 1 at its end.
    at_one: Simulation<DVec2>,
}

/// One scene's factor of safety (the bisection's first run is at F = 1).
fn factor(scene: &Scene, watched: Watched) -> Result<Factor> {
    let mut at_one = None;
    let (f, runs, bracket) = bisect_factor(1.0 / 0.7, TOLERANCE, &mut |f| {
        let (run, sim) = run_reduced_where(scene, f, watched)?;
        if (f - 1.0).abs() < 1e-12 {
            at_one = Some(sim);
        }
        Ok(run.fails())
    })?;
    Ok(Factor { f, runs, bracket, at_one: at_one.context("the bisection starts at F = 1")? })
}

/// The river-side slope's factor of safety before and after the drawdown.
pub fn rapid_drawdown(overrides: &[String]) -> Result<Outcome> {
    let after = load("rapid_drawdown", overrides)?;
    let k = after
        .reservoirs
        .iter()
        .position(|r| r.name == "river")
        .ok_or_else(|| refused("rapid_drawdown: the case needs a reservoir named `river`"))?;
    let schedule = after.reservoirs[k].level.clone();
    let (high, low) = (schedule[0][1], schedule[schedule.len() - 1][1]);
    let fall = schedule.iter().rev().find(|s| s[1] == high).map_or(0.0, |s| s[0]);
    let end_fall = schedule.iter().find(|s| s[1] == low).map_or(0.0, |s| s[0]);
    if low >= high || end_fall >= after.solver.end_time {
        return Err(refused("rapid_drawdown: the river's level must fall, and reach its last value before the end"));
    }
    let mut before = after.clone();
    before.reservoirs[k].level = vec![[0.0, high]];
    let (base, river_x) = match &after.reservoirs[k].shape {
        Shape::Box { min, max } => (min[1], 0.5 * (min[0] + max[0])),
        _ => return Err(refused("rapid_drawdown: the river is a box")),
    };
    let middle = match (&after.domain.min, &after.domain.max) {
        (Some(a), Some(b)) => 0.5 * (a[0] + b[0]),
        _ => return Err(refused("rapid_drawdown: the case gives its domain")),
    };
    let side = (river_x - middle).signum();
    let watched = move |_: &str, x: DVec2| x.y > base && (x.x - middle) * side > 0.0;
    let b = factor(&before, &watched)?;
    let a = factor(&after, &watched)?;
    let span = |f: &Factor| format!("[{:.3}, {:.3}], {} runs", f.bracket.0, f.bracket.1, f.runs);
    let ((p_b, u_b), (p_a, u_a)) = (slope_state(&b.at_one, &watched), slope_state(&a.at_one, &watched));
    let mut rows = Rows::new();
    rows.push((
        format!(
            "factor of safety before: the river held at {high} m ({}; at F = 1: slope's mean pore pressure \
             {:.1} kPa, largest displacement {u_b:.4} m)",
            span(&b),
            p_b / 1e3
        ),
        b.f,
        None,
    ));
    rows.push((
        format!(
            "factor of safety after: lowered {high} -> {low} m over {:.1} s ({}; at F = 1, {:.1} s after: \
             slope's mean pore pressure {:.1} kPa, largest displacement {u_a:.4} m)",
            end_fall - fall,
            span(&a),
            after.solver.end_time - end_fall,
            p_a / 1e3
        ),
        a.f,
        None,
    ));
    rows.push(("factor of safety after / before".into(), a.f / b.f, None));
    rows.push(balance_row(&a.at_one)?);
    Ok(rows.into())
}
