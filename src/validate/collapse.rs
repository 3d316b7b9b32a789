//! Granular column collapse against Bui et al. (2008), aluminium bars
//! (../shared/data/validation.md, case 7).
//!
//! Bounded: the experiment's final deposit (surface profile over ten digitised points, the
//! height at the wall, the run-out where the deposit thins below 2 mm) and, as a check of the
//! model against plasticity theory, the failure line at the onset of motion (45° + ψ/2 for the
//! flow rule in use, 45° + φ/2 with associated flow). Reported: the final failure line
//! against the experiment's 34°.

use super::outcome::{Outcome, sim2, toe};
use super::reference;
use crate::case::load;
use crate::solver::Simulation;
use crate::solver::core::material::FlowRule;
use crate::solver::core::particles::{Kind, Particles};
use anyhow::{Context, Result, bail};
use glam::DVec2;
use std::fmt::Write;

/// The deposit's thickness that ends the run-out (m): about one bar.
const RUNOUT_THICKNESS: f64 = 0.002;

/// Indices of the solid particles (their order changes with the cell sort of every step).
fn solids(s: &Simulation<DVec2>) -> Vec<usize> {
    (0..s.particles.len()).filter(|&i| s.particles.kind[i] == Kind::Solid).collect()
}

/// Angle (degrees from the horizontal) of the boundary of the particles for which `inside`
/// holds, in the initial configuration: in each initial row the farthest such particle; a
/// straight line through these points between 10 % and 90 % of the column height h0.
fn boundary_angle(
    p: &Particles<DVec2>,
    solid: &[usize],
    dx: f64,
    h0: f64,
    inside: impl Fn(usize) -> bool,
) -> Result<f64> {
    let mut rows: std::collections::BTreeMap<i64, f64> = std::collections::BTreeMap::new();
    for &i in solid {
        if inside(i) {
            let r = (p.pos0[i].y / dx).floor() as i64;
            let e = rows.entry(r).or_insert(f64::MIN);
            *e = e.max(p.pos0[i].x);
        }
    }
    let pts: Vec<(f64, f64)> =
        rows.iter().map(|(&r, &x)| (x, (r as f64 + 0.5) * dx)).filter(|&(_, y)| y > 0.1 * h0 && y < 0.9 * h0).collect();
    if pts.len() < 3 {
        bail!("no static wedge found: the whole column moved");
    }
    let n = pts.len() as f64;
    let (mx, my) = (pts.iter().map(|p| p.0).sum::<f64>() / n, pts.iter().map(|p| p.1).sum::<f64>() / n);
    let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let syy: f64 = pts.iter().map(|p| (p.1 - my).powi(2)).sum();
    // x = a + b y  →  the line rises at atan(-1/b) from the horizontal
    Ok((-1.0 / (sxy / syy)).atan().to_degrees())
}

/// Runs the column collapse to the onset (toe advanced by h0/10) and returns the simulation,
/// the failure-line angle there (edge of the zone with more than 1 % plastic shear strain)
/// and the column height h0.
fn collapse_onset(overrides: &[String]) -> Result<(Simulation<DVec2>, f64, f64)> {
    let scene = load("column_collapse", overrides)?;
    let mut sim = sim2("column_collapse", overrides)?;
    let dx = sim.settings.dx;
    let solid = solids(&sim);
    let h0 = solid.iter().map(|&i| sim.particles.pos0[i].y).fold(0.0, f64::max) + 0.5 * dx;
    let toe0 = toe(&sim.particles, &solid, dx);
    while toe(&sim.particles, &solids(&sim), dx) < toe0 + 0.1 * h0 {
        if sim.time >= scene.solver.end_time {
            bail!("the toe did not advance by h0/10 by t = {}", sim.time);
        }
        sim.step()?;
    }
    let p = &sim.particles;
    let angle = boundary_angle(p, &solids(&sim), dx, h0, |i| p.plastic[i] < 0.01)?;
    Ok((sim, angle, h0))
}

/// Failure-line angle (degrees) at the onset of the column collapse with these overrides.
pub fn collapse_onset_angle(overrides: &[String]) -> Result<f64> {
    Ok(collapse_onset(overrides)?.1)
}

/// Deposit thickness at `x` (m from the back wall): the volume of the solid particles (dx²
/// each) whose centres lie within `band` of x, per unit length (so a sparse single layer
/// counts for less than a spacing); the band is cut at the wall.
fn thickness(p: &Particles<DVec2>, solid: &[usize], dx: f64, x: f64, band: f64) -> f64 {
    let (lo, hi) = ((x - 0.5 * band).max(0.0), x + 0.5 * band);
    let n = solid.iter().filter(|&&i| p.pos[i].x >= lo && p.pos[i].x < hi).count();
    n as f64 * dx * dx / (hi - lo)
}

/// The collapse: onset angles, then the final deposit against the experiment.
pub fn column_collapse(overrides: &[String]) -> Result<Outcome> {
    let scene = load("column_collapse", overrides)?;
    let (soil, m) = scene.materials.iter().find(|(_, m)| m.friction_angle.is_some()).context("no soil")?;
    let phi = m.friction_angle.unwrap_or(0.0);
    let psi = match m.flow_rule.unwrap_or_default() {
        FlowRule::Associated => phi,
        FlowRule::NonAssociated => m.dilatancy_angle.unwrap_or(0.0),
    };
    let (expected, expected_assoc) = (45.0 + psi / 2.0, 45.0 + phi / 2.0);
    let (mut sim, onset, h0) = collapse_onset(overrides)?;
    let mut o = overrides.to_vec();
    o.push(format!("materials.{soil}.flow_rule=associated"));
    let assoc = collapse_onset_angle(&o).context("with associated flow")?;

    sim.run_until(scene.solver.end_time)?;
    let dx = sim.settings.dx;
    let p = &sim.particles;
    let solid = solids(&sim);
    let band = 4.0 * dx;
    let profile: Vec<(f64, f64, f64)> =
        reference::BUI_DEPOSIT.iter().map(|&(x, h)| (x, h, thickness(p, &solid, dx, x, band))).collect();
    let rms = (profile.iter().map(|(_, h, s)| (s - h).powi(2)).sum::<f64>() / profile.len() as f64).sqrt() / h0;
    // the top of the pile at the wall: particles within two spacings of it
    let wall = solid.iter().filter(|&&i| p.pos[i].x < 2.0 * dx).map(|&i| p.pos[i].y).fold(0.0, f64::max) + 0.5 * dx;
    let h_wall = reference::BUI_DEPOSIT[0].1;
    // run-out: the first x, going out from the wall, where the thickness falls below 2 mm
    let (x_max, step) = (solid.iter().map(|&i| p.pos[i].x).fold(0.0, f64::max) + band, 0.25 * dx);
    let mut curve = String::from("x,thickness\n");
    let (mut runout, mut prev) = (None, (0.0, thickness(p, &solid, dx, 0.0, band)));
    let mut x = step;
    while x <= x_max {
        let t = thickness(p, &solid, dx, x, band);
        writeln!(curve, "{x:.5},{t:.5}")?;
        if runout.is_none() && t < RUNOUT_THICKNESS && prev.1 >= RUNOUT_THICKNESS {
            runout = Some(prev.0 + (prev.1 - RUNOUT_THICKNESS) / (prev.1 - t) * (x - prev.0));
        }
        prev = (x, t);
        x += step;
    }
    let runout = runout.context("the deposit never thins below 2 mm")?;
    // the experiment's 2 mm point, between its last two digitised points
    let [.., (xa, ha), (xb, hb)] = reference::BUI_DEPOSIT;
    let runout_exp = xa + (ha - RUNOUT_THICKNESS) / (ha - hb) * (xb - xa);
    let final_deg = boundary_angle(p, &solid, dx, h0, |i| (p.pos[i] - p.pos0[i]).length() < 0.5 * dx)?;
    let mut points = String::from("x,h_exp,h_sim\n");
    for (x, h, s) in &profile {
        writeln!(points, "{x},{h},{s:.5}")?;
    }
    let toe_x = toe(p, &solid, dx);
    Ok(Outcome {
        rows: vec![
            (format!("deposit profile RMS(h-h_exp)/H0 over 10 points (toe {toe_x:.3} m)"), rms, Some(0.1)),
            (format!("height at the wall {wall:.4} m vs {h_wall} m"), (wall - h_wall).abs() / h_wall, Some(0.05)),
            (
                format!("run-out (thinner than 2 mm) {runout:.3} m vs {runout_exp:.3} m"),
                (runout - runout_exp).abs() / runout_exp,
                Some(0.1),
            ),
            (
                format!("failure line at onset {onset:.1} deg vs 45+psi/2 = {expected:.1} (deg)"),
                (onset - expected).abs(),
                Some(5.0),
            ),
            (
                format!("the same, associated flow: {assoc:.1} deg vs 45+phi/2 = {expected_assoc:.1} (deg)"),
                (assoc - expected_assoc).abs(),
                Some(5.0),
            ),
            (
                format!("final failure line {final_deg:.1} deg vs the experiment's 34 (deg)"),
                (final_deg - 34.0).abs(),
                None,
            ),
        ],
        curves: vec![("column_collapse_deposit.csv".into(), curve), ("column_collapse_points.csv".into(), points)],
    })
}
