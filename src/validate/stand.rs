//! Stand or fail: a vertical cut and a c-φ slope (validation cases 13 and 14).
//!
//! Factor of safety by strength reduction: the case is run with c/F and tan φ/F and a
//! bisection finds the F at which it stops standing (the largest displacement grows by more
//! than 0.5 % of the height once the settling damping has ended). References:
//! - vertical cut: limit analysis, H_c = 3.83 c/γ tan(45° + φ/2) (the best upper bound,
//!   Chen 1975), the F that makes the case's height critical; Culmann's wedge 4 c/γ
//!   tan(45° + φ/2) is reported;
//! - slope: the published factor of safety of the case (Bishop & Morgenstern's charts, as
//!   used by Griffiths & Lane 1999 for their example 1, with their finite-element value).
//!
//! The limit theorems hold for associated flow, so the cases use it. The case as given
//! (F = 1) must stand and come to rest: its creep rate (growth of the largest displacement
//! over the last second, per unit height) and its kinetic energy at the end against the end
//! of the damping; and its displacement must stay bounded as dx is refined (the run at dx/2
//! no more than 10 % above the run at dx: a creeping body moves more when dx is halved).

use super::outcome::Outcome;
use crate::case::load;
use crate::case::{AnySimulation, Scene, build};
use crate::solver::Simulation;
use crate::solver::core::particles::Kind;
use anyhow::{Context, Result, bail};
use glam::DVec2;

/// A displacement growth beyond this fraction of the height after the damping ends is failure.
const FAILURE_GROWTH: f64 = 0.005;

/// What one run of a case shows.
pub(super) struct Run {
    /// Height of the measured soil (m).
    pub height: f64,
    /// Largest displacement of the measured particles at the end of the damping, one second
    /// before the end, and at the end (m).
    pub u_damped: f64,
    pub u_before: f64,
    pub u_end: f64,
    /// Kinetic energy at the end of the damping and at the end.
    pub ke_damped: f64,
    pub ke_end: f64,
}

impl Run {
    pub(super) fn fails(&self) -> bool {
        self.u_end - self.u_damped > FAILURE_GROWTH * self.height
    }
    /// Growth of the largest displacement over the last second, per unit height.
    fn creep_rate(&self) -> f64 {
        (self.u_end - self.u_before) / self.height
    }
}

/// The case's soil: (material name, c, φ in degrees, γ).
fn soil_of(scene: &Scene) -> Result<(String, f64, f64, f64)> {
    let (name, m) = scene
        .materials
        .iter()
        .find(|(_, m)| m.cohesion.is_some() && m.friction_angle.is_some())
        .context("the case needs a c-phi soil (cohesion and friction_angle)")?;
    let g = scene.solver.gravity.iter().map(|x| x * x).sum::<f64>().sqrt();
    Ok((name.clone(), m.cohesion.unwrap_or(0.0), m.friction_angle.unwrap_or(0.0), m.density * g))
}

/// Which soil particles a run watches: (material name, initial position) -> watched.
pub(super) type Watched<'a> = &'a dyn Fn(&str, DVec2) -> bool;

/// Every soil particle.
fn every(_: &str, _: DVec2) -> bool {
    true
}

/// `scene` with the strength of every c-φ soil divided by `f` (c/f, tan φ/f).
fn reduced(scene: &Scene, f: f64) -> Result<Scene> {
    let mut s = scene.clone();
    soil_of(scene)?;
    for m in s.materials.values_mut() {
        if let (Some(c), Some(phi)) = (m.cohesion, m.friction_angle) {
            m.cohesion = Some(c / f);
            m.friction_angle = Some((phi.to_radians().tan() / f).atan().to_degrees());
        }
    }
    Ok(s)
}

/// Runs `scene` with its soils' strength divided by `f`, watching every soil particle.
fn run_reduced(scene: &Scene, f: f64) -> Result<Run> {
    Ok(run_reduced_where(scene, f, &every)?.0)
}

/// Runs `scene` with its soils' strength divided by `f` (every c-φ soil), measuring the
/// displacement and height of the `watched` soil particles; returns the run and the
/// simulation at its end.
pub(super) fn run_reduced_where(scene: &Scene, f: f64, watched: Watched) -> Result<(Run, Simulation<DVec2>)> {
    let s = reduced(scene, f)?;
    let mut sim = match build(&s).map_err(anyhow::Error::msg)? {
        AnySimulation::D2(sim) => sim,
        AnySimulation::D3(_) => bail!("stand-or-fail cases are 2D"),
    };
    let dx = sim.settings.dx;
    let p = &sim.particles;
    let watch: Vec<usize> = (0..p.len())
        .filter(|&i| p.kind[i] == Kind::Solid && watched(&sim.materials[p.group[i] as usize].name, p.pos0[i]))
        .collect();
    if watch.is_empty() {
        bail!("no soil particle to watch");
    }
    let (lo, hi) = watch.iter().fold((f64::MAX, f64::MIN), |(lo, hi), &i| (lo.min(p.pos0[i].y), hi.max(p.pos0[i].y)));
    let height = hi - lo + dx;
    let mut ids: Vec<u32> = watch.iter().map(|&i| p.id[i]).collect();
    ids.sort_unstable();
    let u_max = |sim: &Simulation<DVec2>| {
        let p = &sim.particles;
        (0..p.len())
            .filter(|&i| p.kind[i] == Kind::Solid && ids.binary_search(&p.id[i]).is_ok())
            .map(|i| (p.pos[i] - p.pos0[i]).length())
            .fold(0.0, f64::max)
    };
    let damp_end = scene.damping.soil.map_or(0.0, |d| d.until);
    let end = scene.solver.end_time;
    if end < damp_end + 2.0 {
        return Err(super::outcome::refused(format!(
            "solver.end_time = {end} s: a stand-or-fail case needs at least 2 s after the damping ends ({damp_end} s)"
        )));
    }
    sim.run_until(damp_end)?;
    let (u_damped, ke_damped) = (u_max(&sim), sim.kinetic_energy());
    sim.run_until(end - 1.0)?;
    let u_before = u_max(&sim);
    sim.run_until(end)?;
    let (u_end, ke_end) = (u_max(&sim), sim.kinetic_energy());
    Ok((Run { height, u_damped, u_before, u_end, ke_damped, ke_end }, sim))
}

/// The factor of safety by strength reduction: bisection on F between a standing and a
/// failing run, to 1 % of `f_ref`, starting from [0.7, 1.3] f_ref (widened if needed).
fn factor_of_safety(scene: &Scene, f_ref: f64) -> Result<(f64, usize)> {
    let (f, runs, _) = bisect_factor(f_ref, 0.01 * f_ref, &mut |f| Ok(run_reduced(scene, f)?.fails()))?;
    Ok((f, runs))
}

/// Bisection on F for `fails(F)` (standing below, failing above) to a bracket of width
/// `tol`, starting from [0.7, 1.3] f_ref (widened if needed): (F, runs, bracket).
pub(super) fn bisect_factor(
    f_ref: f64,
    tol: f64,
    fails: &mut dyn FnMut(f64) -> Result<bool>,
) -> Result<(f64, usize, (f64, f64))> {
    let (mut lo, mut hi) = (0.7 * f_ref, 1.3 * f_ref);
    let mut runs = 0;
    while fails(lo)? {
        runs += 1;
        hi = lo;
        lo *= 0.7;
        if lo < 0.1 * f_ref {
            bail!("the case fails even with its strength multiplied by {:.2}", 1.0 / lo);
        }
    }
    while !fails(hi)? {
        runs += 1;
        lo = hi;
        hi *= 1.3;
        if hi > 10.0 * f_ref {
            bail!("the case stands even with its strength divided by {hi:.2}");
        }
    }
    runs += 2;
    while hi - lo > tol {
        let mid = 0.5 * (lo + hi);
        if fails(mid)? {
            hi = mid;
        } else {
            lo = mid;
        }
        runs += 1;
    }
    Ok((0.5 * (lo + hi), runs, (lo, hi)))
}

/// The F that makes a vertical cut of height `h` critical with H_c = n c/γ tan(45° + φ/2):
/// solves h = n (c/F)/γ tan(45° + φ_F/2), tan φ_F = tan φ/F (bisection; H_c falls with F).
pub fn cut_factor(n: f64, c: f64, phi_deg: f64, gamma: f64, h: f64) -> f64 {
    let hc = |f: f64| {
        let phi = (phi_deg.to_radians().tan() / f).atan();
        n * c / f / gamma * (std::f64::consts::FRAC_PI_4 + 0.5 * phi).tan()
    };
    let (mut lo, mut hi): (f64, f64) = (1e-3, 1e3);
    for _ in 0..200 {
        let mid = (lo * hi).sqrt();
        if hc(mid) > h { lo = mid } else { hi = mid }
    }
    (lo * hi).sqrt()
}

/// Rows shared by both cases: the case as given stands and comes to rest, and its
/// displacement converges (dx against dx/2).
fn at_rest_rows(scene: &Scene, overrides: &[String], name: &str) -> Result<(super::outcome::Rows, Run)> {
    let run = run_reduced(scene, 1.0)?;
    if run.fails() {
        bail!("{name}: the case as given does not stand (displacement grew by {:.3} m)", run.u_end - run.u_damped);
    }
    let mut o = overrides.to_vec();
    o.push(format!("solver.dx={}", scene.solver.dx / 2.0));
    let fine = run_reduced(&load(name, &o)?, 1.0).context("at dx/2")?;
    let rows = vec![
        (
            format!("as given: creep over the last second, per unit height per s (fine: {:.1e})", fine.creep_rate()),
            run.creep_rate().max(fine.creep_rate()),
            Some(1e-4),
        ),
        (
            format!(
                "as given: kinetic energy at the end / at the end of damping (fine: {:.2})",
                fine.ke_end / fine.ke_damped.max(1e-300)
            ),
            (run.ke_end / run.ke_damped.max(1e-300)).max(fine.ke_end / fine.ke_damped.max(1e-300)),
            Some(1.0),
        ),
        (
            format!(
                "as given: largest displacement {:.4} m at dx/2 over {:.4} m at dx (not growing)",
                fine.u_end, run.u_end
            ),
            fine.u_end / run.u_end,
            Some(1.1),
        ),
    ];
    Ok((rows, run))
}

/// A vertical cut in c-φ soil against limit analysis.
pub fn vertical_cut(overrides: &[String]) -> Result<Outcome> {
    let scene = load("vertical_cut", overrides)?;
    let (_, c, phi, gamma) = soil_of(&scene)?;
    let (mut rows, run) = at_rest_rows(&scene, overrides, "vertical_cut")?;
    let h = run.height;
    let f_la = cut_factor(3.83, c, phi, gamma, h);
    let f_culmann = cut_factor(4.0, c, phi, gamma, h);
    let (f, runs) = factor_of_safety(&scene, f_la)?;
    rows.insert(
        0,
        (
            format!(
                "factor of safety {f:.3} vs limit analysis {f_la:.3} (3.83 c/g tan(45+phi/2); Culmann {f_culmann:.3}; {runs} runs)"
            ),
            (f - f_la).abs() / f_la,
            Some(0.1),
        ),
    );
    Ok(rows.into())
}

/// A c-φ slope against its published factor of safety.
pub fn slope(overrides: &[String]) -> Result<Outcome> {
    let scene = load("slope", overrides)?;
    let (_, c, phi, gamma) = soil_of(&scene)?;
    let (mut rows, run) = at_rest_rows(&scene, overrides, "slope")?;
    // Bishop & Morgenstern (1960) for a 2:1 slope, phi = 20 deg, c/(gamma H) = 0.05, no
    // foundation layer: F = 1.38 (Griffiths & Lane 1999, example 1: 1.4 by finite elements)
    let (stab, slope_ok) = (c / (gamma * run.height), (phi - 20.0).abs() < 1e-9);
    if !slope_ok || (stab - 0.05).abs() > 0.002 {
        return Err(super::outcome::refused(format!(
            "slope: the published factor of safety is for phi = 20 deg and c/(gamma H) = 0.05; the case has phi = {phi}, \
             c/(gamma H) = {stab:.4}"
        )));
    }
    let f_ref = 1.38;
    let (f, runs) = factor_of_safety(&scene, f_ref)?;
    rows.insert(
        0,
        (
            format!("factor of safety {f:.3} vs Bishop & Morgenstern {f_ref} (Griffiths & Lane FE 1.4; {runs} runs)"),
            (f - f_ref).abs() / f_ref,
            Some(0.1),
        ),
    );
    Ok(rows.into())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_cut_factor_inverts_the_critical_height() {
        // at F = 1 the critical height itself
        let (c, phi, gamma) = (10e3, 20.0, 19620.0);
        let hc = 3.83 * c / gamma * (45f64 + phi / 2.0).to_radians().tan();
        assert!((cut_factor(3.83, c, phi, gamma, hc) - 1.0).abs() < 1e-9);
        // φ = 0: F = H_c/H exactly
        assert!((cut_factor(4.0, c, 0.0, gamma, 0.5 * 4.0 * c / gamma) - 2.0).abs() < 1e-9);
    }
}
