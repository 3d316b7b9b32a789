//! `tanah validate`: runs each validation case, compares with its reference and reports
//! relative errors as fractions (0.01 = 1 %).

pub mod collapse;
pub mod dam_break;
pub mod drawdown;
pub mod flood;
mod outcome;
pub mod reference;
pub mod seepage;
pub mod stand;

pub use collapse::collapse_onset_angle;
pub use outcome::{Outcome, Rows};
use outcome::{fluid_of, is_refusal, refused, sim2};

use crate::case::{AnySimulation, build, load};
use crate::output::write_atomic;
use crate::solver::Simulation;
use crate::solver::core::particles::Kind;
use anyhow::{Context, Result, bail};
use glam::DVec2;
use serde::Serialize;
use std::path::Path;
use std::time::Instant;

/// One checked metric of one case (a line of the table, an entry of validation.json).
#[derive(Clone, Debug, Serialize)]
pub struct Metric {
    /// Case name.
    pub name: String,
    /// What is measured.
    pub metric: String,
    /// Measured relative error (fraction).
    pub value: f64,
    /// Bound (fraction); `None` for a reported row (shown, not judged).
    pub bound: Option<f64>,
    /// value <= bound; `None` for a reported row.
    pub pass: Option<bool>,
    /// Wall time of the case's run (s).
    pub wall_seconds: f64,
}

/// A case's metrics (wall time filled in) and its curves.
pub struct CaseResult {
    /// One entry per row.
    pub metrics: Vec<Metric>,
    /// CSV files: (file name, contents).
    pub curves: Vec<(String, String)>,
}

/// A validation case: its name and the function that runs it with `--set` overrides.
pub struct Case {
    /// Case name (a built-in case of the same name is run).
    pub name: &'static str,
    /// Runs the case and returns its metrics (wall time filled in by the caller).
    pub run: fn(&[String]) -> Result<Outcome>,
    /// The `--set` keys a case compared with an experiment can follow (dotted patterns, `*`
    /// one segment); `None`: any, the reference is computed from the scene as loaded.
    pub follows: Option<&'static [&'static str]>,
}

/// The `--set` keys a case compared with an experiment or a published value can follow:
/// the numerical model (resolution, kernel, scheme, stiffness, flow rule, artificial terms,
/// hourglass control, damping, lattice), not the geometry or the soil's weight and strength.
pub const MODEL_KEYS: &[&str] = &[
    "solver.*",
    "output.*",
    "damping.*",
    "damping.*.*",
    "regions.*.lattice",
    "materials.*.young_modulus",
    "materials.*.poisson_ratio",
    "materials.*.bulk_modulus",
    "materials.*.shear_modulus",
    "materials.*.dilatancy_angle",
    "materials.*.flow_rule",
    "materials.*.alpha",
    "materials.*.beta",
    "materials.*.artificial_stress",
    "materials.*.artificial_stress_n",
    "materials.*.hourglass",
];

/// All validation cases.
pub const CASES: &[Case] = &[
    Case { name: "poiseuille", run: poiseuille, follows: None },
    Case { name: "couette", run: couette, follows: None },
    Case { name: "hydrostatic", run: hydrostatic, follows: None },
    Case { name: "dam_break", run: dam_break::dam_break, follows: None },
    Case { name: "oscillating_plate", run: oscillating_plate, follows: None },
    Case { name: "geostatic", run: geostatic, follows: None },
    Case { name: "column_collapse", run: collapse::column_collapse, follows: Some(MODEL_KEYS) },
    Case { name: "column_collapse_3d", run: column_collapse_3d, follows: None },
    Case { name: "vertical_cut", run: stand::vertical_cut, follows: None },
    Case { name: "slope", run: stand::slope, follows: Some(MODEL_KEYS) },
    Case { name: "footing_prandtl", run: footing_prandtl, follows: None },
    Case { name: "footing_frictional", run: footing_frictional, follows: None },
    Case { name: "darcy_column", run: seepage::darcy_column, follows: None },
    Case { name: "submerged_column", run: seepage::submerged_column, follows: None },
    Case { name: "terzaghi", run: seepage::terzaghi, follows: None },
    Case { name: "seepage_embankment", run: seepage::seepage_embankment, follows: None },
    Case { name: "stage_rise", run: flood::stage_rise, follows: None },
    Case { name: "flood_steady", run: flood::flood_steady, follows: None },
    Case { name: "rapid_drawdown", run: drawdown::rapid_drawdown, follows: None },
];

/// Runs one case and times it.
pub fn run_case(case: &Case, overrides: &[String]) -> Result<CaseResult> {
    check_overrides(case, overrides)?;
    let start = Instant::now();
    let Outcome { rows, curves } = (case.run)(overrides).with_context(|| format!("validation case `{}`", case.name))?;
    let wall = start.elapsed().as_secs_f64();
    let metrics = rows
        .into_iter()
        .map(|(metric, value, bound)| Metric {
            name: case.name.into(),
            metric,
            value,
            bound,
            pass: bound.map(|b| value <= b),
            wall_seconds: wall,
        })
        .collect();
    Ok(CaseResult { metrics, curves })
}

/// Runs the named cases (all when `names` is empty), prints the table, writes
/// `out/validation.json`; true when every bounded metric passes (reported rows do not count).
pub fn run_validation(names: &[String], out: &Path, overrides: &[String]) -> Result<bool> {
    let selected: Vec<&Case> = if names.is_empty() {
        CASES.iter().collect()
    } else {
        names
            .iter()
            .map(|n| {
                CASES.iter().find(|c| c.name == n).with_context(|| {
                    format!(
                        "no validation case `{n}`; there are: {}",
                        CASES.iter().map(|c| c.name).collect::<Vec<_>>().join(", ")
                    )
                })
            })
            .collect::<Result<_>>()?
    };
    for case in &selected {
        check_overrides(case, overrides)?;
    }
    // a bad override (`solver.dx=nan`) is bad input, refused before any case runs
    for case in &selected {
        load(case.name, overrides)?;
    }
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    crate::outln!("{:<12} {:<44} {:>10} {:>8} {:>5} {:>9}", "case", "metric", "value", "bound", "pass", "wall s");
    let mut all = Vec::new();
    for case in selected {
        let rows = match run_case(case, overrides) {
            Ok(r) => {
                for (file, text) in &r.curves {
                    write_atomic(&out.join(file), text.as_bytes())?;
                }
                r.metrics
            }
            Err(e) if is_refusal(&e) => return Err(e),
            Err(e) => vec![Metric {
                name: case.name.into(),
                metric: format!("run failed: {e:#}"),
                value: f64::INFINITY,
                bound: Some(0.0),
                pass: Some(false),
                wall_seconds: 0.0,
            }],
        };
        for m in &rows {
            let bound = m.bound.map_or("-".to_string(), |b| format!("{b:.4}"));
            let pass = match m.pass {
                Some(true) => "yes",
                Some(false) => "NO",
                None => "rep.",
            };
            crate::outln!(
                "{:<12} {:<44} {:>10.5} {:>8} {:>5} {:>9.1}",
                m.name,
                m.metric,
                m.value,
                bound,
                pass,
                m.wall_seconds
            );
        }
        all.extend(rows);
    }
    write_atomic(&out.join("validation.json"), report_json(&all)?.as_bytes())?;
    if all.iter().any(|m| m.pass.is_none()) {
        crate::outln!("rep. = reported, not bounded (not counted in the exit code)");
    }
    Ok(bounded_rows_pass(&all))
}

/// validation.json: `{"cases": [metric, ...]}`, a reported row with `"bound": null, "pass": null`.
fn report_json(metrics: &[Metric]) -> Result<String> {
    #[derive(Serialize)]
    struct Report<'a> {
        cases: &'a [Metric],
    }
    Ok(serde_json::to_string_pretty(&Report { cases: metrics })?)
}

/// True when no bounded row fails; reported rows do not count.
fn bounded_rows_pass(metrics: &[Metric]) -> bool {
    metrics.iter().all(|m| m.pass != Some(false))
}

/// Refuses `--set` overrides whose key matches none of the case's `follows` patterns: a case
/// compared with an experiment cannot follow a change of the experiment's geometry or
/// material.
pub fn check_overrides(case: &Case, overrides: &[String]) -> Result<()> {
    let Some(allowed) = case.follows else { return Ok(()) };
    let matches = |key: &str, pattern: &str| {
        let (k, p): (Vec<&str>, Vec<&str>) = (key.split('.').collect(), pattern.split('.').collect());
        k.len() == p.len() && k.iter().zip(&p).all(|(k, p)| *p == "*" || k == p)
    };
    for o in overrides {
        let key = o.split_once('=').map_or(o.as_str(), |(k, _)| k).trim();
        if !allowed.iter().any(|p| matches(key, p)) {
            bail!(
                "validation case `{}` compares with an experiment and cannot follow `--set {key}`; it accepts: {}",
                case.name,
                allowed.join(", ")
            );
        }
    }
    Ok(())
}

/// RMS over the fluid particles of (v_x - v_ref(y)) / scale.
fn rms_profile_error(sim: &Simulation<DVec2>, v_ref: &dyn Fn(f64) -> f64, scale: f64) -> f64 {
    let p = &sim.particles;
    let (mut sum, mut n) = (0.0, 0usize);
    for i in 0..p.len() {
        if p.kind[i] == Kind::Fluid {
            let e = p.vel[i].x - v_ref(p.pos[i].y);
            sum += e * e;
            n += 1;
        }
    }
    (sum / n.max(1) as f64).sqrt() / scale
}

/// The worst RMS profile error over the sampling times (the reference taken at the
/// simulation's actual time, which may overshoot a sampling time by one step).
fn worst_profile_error(
    sim: &mut Simulation<DVec2>,
    times: &[f64],
    scale: f64,
    v_ref: &dyn Fn(f64, f64) -> f64,
) -> Result<f64> {
    let mut worst: f64 = 0.0;
    for &t in times {
        sim.run_until(t)?;
        let now = sim.time;
        worst = worst.max(rms_profile_error(sim, &|y| v_ref(y, now), scale));
    }
    Ok(worst)
}

/// The gap between two plates as loaded: the bottom plate's surface y0 and the width l,
/// half a spacing beyond the outermost fluid layers (the no-slip planes).
fn plate_gap(sim: &Simulation<DVec2>) -> Result<(f64, f64)> {
    let (lo, hi) = extent(sim, Kind::Fluid)?;
    let dx = sim.settings.dx;
    Ok((lo.y - 0.5 * dx, hi.y - lo.y + dx))
}

/// Lowest and highest initial position of the particles of one kind.
fn extent(sim: &Simulation<DVec2>, kind: Kind) -> Result<(DVec2, DVec2)> {
    let p = &sim.particles;
    let of_kind = (0..p.len()).filter(|&i| p.kind[i] == kind).map(|i| p.pos0[i]);
    let (lo, hi) = of_kind.fold((DVec2::MAX, DVec2::MIN), |(lo, hi), x| (lo.min(x), hi.max(x)));
    if lo.x > hi.x {
        bail!("the scene has no {kind:?} particles");
    }
    Ok((lo, hi))
}

/// Poiseuille: RMS(v - v_a)/v_max at t = 0.0225, 0.045, 0.1125, 0.225 s and at steady state;
/// the gap and body force as loaded.
fn poiseuille(overrides: &[String]) -> Result<Outcome> {
    let mut sim = sim2("poiseuille", overrides)?;
    let (y0, l) = plate_gap(&sim)?;
    let f = sim.settings.gravity.x;
    let nu = fluid_of(&sim)?.nu();
    let vmax = f * l * l / (8.0 * nu);
    let worst = worst_profile_error(&mut sim, &[0.0225, 0.045, 0.1125, 0.225, 1.0], vmax, &|y, t| {
        reference::poiseuille(y - y0, t, f, l, nu)
    })?;
    Ok(vec![(format!("max RMS(v-v_a)/v_max over 5 times (gap {l:.3e} m)"), worst, Some(0.01))].into())
}

/// Couette: RMS(v - v_a)/V0 at t = 0.0225, 0.045, 0.1125 s and at steady state; the gap and
/// plate speed as loaded.
fn couette(overrides: &[String]) -> Result<Outcome> {
    let mut sim = sim2("couette", overrides)?;
    let (y0, l) = plate_gap(&sim)?;
    let v0 = sim.walls.iter().map(|w| w.velocity.x).fold(0.0, f64::max);
    let nu = fluid_of(&sim)?.nu();
    let worst = worst_profile_error(&mut sim, &[0.0225, 0.045, 0.1125, 1.0], v0, &|y, t| {
        reference::couette(y - y0, t, v0, l, nu)
    })?;
    Ok(vec![(format!("max RMS(v-v_a)/V0 over 4 times (gap {l:.3e} m)"), worst, Some(0.01))].into())
}

/// Hydrostatic tank: pressures averaged over the last third of the run against the
/// hydrostatic reference; the gap between water and walls.
fn hydrostatic(overrides: &[String]) -> Result<Outcome> {
    let scene = load("hydrostatic", overrides)?;
    let mut sim = sim2("hydrostatic", overrides)?;
    let fluid = fluid_of(&sim)?;
    let g = sim.settings.gravity.length();
    let dx = sim.settings.dx;
    // the tank as loaded; the depth the water's volume (dx² a particle) fills across it
    let (t0, t1) = scene
        .walls
        .iter()
        .find_map(|w| match &w.shape {
            crate::case::scene::Shape::Container { min, max, .. } => Some((min.clone(), max.clone())),
            _ => None,
        })
        .context("hydrostatic needs a container wall (the tank)")?;
    let (x0, y0, width) = (t0[0], t0[1], t1[0] - t0[0]);
    let n_fluid = sim.particles.kind.iter().filter(|k| **k == Kind::Fluid).count();
    let depth = n_fluid as f64 * dx * dx / width;
    let end = scene.solver.end_time;
    let t_avg = end * 2.0 / 3.0;
    sim.run_until(t_avg)?;
    let n = sim.particles.len();
    let mut p_sum = vec![0.0; n];
    let mut y_sum = vec![0.0; n];
    let mut samples = 0usize;
    while sim.time < end {
        for _ in 0..10 {
            sim.step()?;
        }
        let p = &sim.particles;
        for i in 0..n {
            let id = p.id[i] as usize;
            p_sum[id] += p.pressure[i];
            y_sum[id] += p.pos[i].y;
        }
        samples += 1;
    }
    let p = &sim.particles;
    let rho_of_p = |pr: f64| fluid.density(pr);
    let (mut num, mut den) = (0.0, 0.0);
    let (mut bottom_sim, mut bottom_ref, mut bottom_n) = (0.0, 0.0, 0);
    for i in 0..n {
        if p.kind[i] != Kind::Fluid {
            continue;
        }
        let id = p.id[i] as usize;
        let (pm, ym) = (p_sum[id] / samples as f64, y_sum[id] / samples as f64);
        let pr = reference::hydrostatic_pressure(ym - y0, g, depth, &rho_of_p);
        num += (pm - pr) * (pm - pr);
        den += pr * pr;
        if ym - y0 < dx {
            bottom_sim += pm;
            bottom_ref += pr;
            bottom_n += 1;
        }
    }
    let l2 = (num / den).sqrt();
    let bottom = if bottom_n > 0 { (bottom_sim - bottom_ref).abs() / bottom_ref } else { f64::INFINITY };
    // Gap: distance of the nearest fluid particle to each wall surface, minus the ideal dx/2.
    let fluid_pos: Vec<DVec2> = (0..n).filter(|&i| p.kind[i] == Kind::Fluid).map(|i| p.pos[i]).collect();
    let min_y = fluid_pos.iter().map(|x| x.y).fold(f64::MAX, f64::min);
    let min_x = fluid_pos.iter().map(|x| x.x).fold(f64::MAX, f64::min);
    let max_x = fluid_pos.iter().map(|x| x.x).fold(f64::MIN, f64::max);
    let gap = [min_y - y0, min_x - x0, x0 + width - max_x].iter().map(|d| d - 0.5 * dx).fold(0.0, f64::max) / dx;
    Ok(vec![
        (format!("bottom pressure, time-averaged (depth {depth:.3} m)"), bottom, Some(0.01)),
        ("L2 of p(y), time-averaged".into(), l2, Some(0.01)),
        ("widest water-wall gap beyond dx/2, in dx".into(), gap, Some(0.5)),
    ]
    .into())
}

/// Geostatic column: σ_yy against -γ z and σ_xx against -K0 γ z (z the initial depth below
/// the top, so that γ z is the weight above), L2 over the particles above the two bottom
/// layers, at the end of the run.
fn geostatic(overrides: &[String]) -> Result<Outcome> {
    let scene = load("geostatic", overrides)?;
    let mut sim = sim2("geostatic", overrides)?;
    sim.run_until(scene.solver.end_time)?;
    let s = sim.solid_models().iter().find(|m| m.e > 0.0).context("no solid material")?.clone();
    let nu = (3.0 * s.k - 2.0 * s.g) / (2.0 * (3.0 * s.k + s.g));
    let k0 = nu / (1.0 - nu);
    let g = sim.settings.gravity.length();
    let dx = sim.settings.dx;
    let p = &sim.particles;
    let solid: Vec<usize> = (0..p.len()).filter(|&i| p.kind[i] == Kind::Solid).collect();
    // The weight above a particle per unit area is ρ0 g times its initial depth (mass is conserved).
    let top = solid.iter().map(|&i| p.pos0[i].y).fold(f64::MIN, f64::max) + 0.5 * dx;
    let bottom = solid.iter().map(|&i| p.pos0[i].y).fold(f64::MAX, f64::min);
    let (mut ny, mut dy, mut nx, mut dxx) = (0.0, 0.0, 0.0, 0.0);
    for &i in &solid {
        let y = p.pos0[i].y;
        if y < bottom + 2.0 * dx {
            continue;
        }
        let sv = -s.rho0 * g * (top - y);
        let st = p.stress[i];
        ny += (st[1] - sv).powi(2);
        dy += sv * sv;
        nx += (st[0] - k0 * sv).powi(2);
        dxx += (k0 * sv).powi(2);
    }
    Ok(vec![
        ("L2 of sigma_yy against gamma z".into(), (ny / dy).sqrt(), Some(0.02)),
        ("L2 of sigma_xx against K0 gamma z".into(), (nx / dxx).sqrt(), Some(0.02)),
    ]
    .into())
}

/// Oscillating plate: the period from the zero crossings of the tip's vertical velocity
/// against the thin-plate value ω² = E H² k⁴/(12 ρ (1 - ν²)), kL = 1.875104; and the same
/// plate's static sag under gravity (`plate_sag`).
fn oscillating_plate(overrides: &[String]) -> Result<Outcome> {
    let scene = load("oscillating_plate", overrides)?;
    let mut sim = sim2("oscillating_plate", overrides)?;
    let s = sim.solid_models().iter().find(|m| m.e > 0.0).context("no solid material")?.clone();
    let nu = (3.0 * s.k - 2.0 * s.g) / (2.0 * (3.0 * s.k + s.g));
    // the plate as loaded: its thickness, and its free length from the clamp's face
    let (dx, p) = (sim.settings.dx, &sim.particles);
    let (lo, hi) = extent(&sim, Kind::Solid).context("oscillating_plate needs a plate")?;
    let thick = hi.y - lo.y + dx;
    let clamp = (0..p.len())
        .filter(|&i| p.kind[i] == Kind::Wall && p.pos[i].y > lo.y - 0.5 * dx && p.pos[i].y < hi.y + 0.5 * dx)
        .map(|i| p.pos[i].x + 0.5 * dx)
        .fold(f64::MIN, f64::max);
    if clamp == f64::MIN {
        return Err(refused("oscillating_plate needs a clamp beside the plate"));
    }
    let length = hi.x + 0.5 * dx - clamp;
    let mid = 0.5 * (lo.y + hi.y);
    let k = 1.875104 / length;
    let omega = (s.e * thick * thick * k.powi(4) / (12.0 * s.rho0 * (1.0 - nu * nu))).sqrt();
    let t_ref = 2.0 * std::f64::consts::PI / omega;
    // the tip particle: the one farthest out, nearest the mid-plane
    let p = &sim.particles;
    let tip_id = (0..p.len())
        .filter(|&i| p.kind[i] == Kind::Solid)
        .max_by(|&a, &b| {
            let score = |i: usize| p.pos[i].x - (p.pos[i].y - mid).abs();
            score(a).total_cmp(&score(b))
        })
        .map(|i| p.id[i])
        .context("no plate particles")?;
    let tip_vy = |s: &Simulation<DVec2>| {
        let i = s.particles.id.iter().position(|&id| id == tip_id).expect("tip exists");
        s.particles.vel[i].y
    };
    let mut crossings = Vec::new();
    let (mut t_prev, mut v_prev) = (sim.time, tip_vy(&sim));
    while sim.time < scene.solver.end_time {
        sim.step()?;
        let v = tip_vy(&sim);
        if v_prev != 0.0 && v.signum() != v_prev.signum() {
            crossings.push(t_prev + (sim.time - t_prev) * v_prev / (v_prev - v));
        }
        t_prev = sim.time;
        v_prev = v;
    }
    if crossings.len() < 3 {
        bail!("only {} zero crossings of the tip velocity by t = {}", crossings.len(), sim.time);
    }
    let periods: Vec<f64> = crossings.windows(3).map(|w| w[2] - w[0]).collect();
    let period = periods.iter().sum::<f64>() / periods.len() as f64;
    let (sag, sag_ref) = plate_sag(overrides, &s, nu, length, thick)?;
    Ok(vec![
        (format!("period {period:.4} s vs thin plate {t_ref:.4} s"), (period - t_ref).abs() / t_ref, Some(0.03)),
        (
            format!("static tip sag under g = 1: {:.3} mm vs {:.3} mm (with shear)", sag * 1e3, sag_ref * 1e3),
            (sag - sag_ref).abs() / sag_ref,
            Some(0.03),
        ),
    ]
    .into())
}

/// The same plate at rest under g = 1 m/s², settled by damping: the tip's deflection against
/// q L⁴/(8 E'I) + q L²/(2 κ G H) (plane-strain plate with shear, κ = 5/6, q = ρ g H).
fn plate_sag(
    overrides: &[String],
    s: &crate::solver::core::material::SolidModel,
    nu: f64,
    length: f64,
    thick: f64,
) -> Result<(f64, f64)> {
    let mut o = overrides.to_vec();
    o.extend(
        [
            "solver.gravity=[0.0, -1.0]",
            "regions.0.velocity_profile.amplitude=0",
            "damping.soil={coefficient=0.003, until=1.0}",
        ]
        .map(String::from),
    );
    let mut sim = sim2("oscillating_plate", &o)?;
    sim.run_until(0.6)?;
    let p = &sim.particles;
    let x_tip = (0..p.len()).filter(|&i| p.kind[i] == Kind::Solid).map(|i| p.pos0[i].x).fold(f64::MIN, f64::max);
    let tip: Vec<f64> = (0..p.len())
        .filter(|&i| p.kind[i] == Kind::Solid && p.pos0[i].x > x_tip - 1e-9)
        .map(|i| p.pos0[i].y - p.pos[i].y)
        .collect();
    let sag = tip.iter().sum::<f64>() / tip.len() as f64;
    let q = s.rho0 * 1.0 * thick;
    let ei = s.e / (1.0 - nu * nu) * thick.powi(3) / 12.0;
    let sag_ref = q * length.powi(4) / (8.0 * ei) + q * length * length / (2.0 * 5.0 / 6.0 * s.g * thick);
    Ok((sag, sag_ref))
}

/// 3D column collapse: runs to rest: the final kinetic energy against its peak.
fn column_collapse_3d(overrides: &[String]) -> Result<Outcome> {
    let scene = load("column_collapse_3d", overrides)?;
    let mut sim = match build(&scene).map_err(refused)? {
        AnySimulation::D3(s) => s,
        AnySimulation::D2(_) => return Err(refused("expected a 3D case")),
    };
    let mut peak: f64 = 0.0;
    while sim.time < scene.solver.end_time {
        sim.step()?;
        peak = peak.max(sim.kinetic_energy());
    }
    let ratio = sim.kinetic_energy() / peak.max(1e-300);
    Ok(vec![("at rest: final / peak kinetic energy".into(), ratio, Some(0.01))].into())
}

/// Mean contact pressure over the second half of a velocity-driven plate's settlement range:
/// the plateau of the load-settlement curve. Also returns the curve (settlement, pressure).
pub fn footing_plateau(name: &str, overrides: &[String]) -> Result<(f64, Vec<(f64, f64)>)> {
    let scene = load(name, overrides)?;
    let plate = scene.plate.as_ref().context("the case has no plate")?;
    let max = plate.max_settlement.context("the case's plate has no max_settlement")?;
    let mut sim = sim2(name, overrides)?;
    let mut curve = Vec::new();
    while sim.time < scene.solver.end_time && !sim.finished() {
        sim.step()?;
        let s = sim.plate_state().context("no plate")?;
        curve.push((s.settlement, s.pressure));
    }
    let plateau: Vec<f64> = curve.iter().filter(|(s, _)| *s >= 0.5 * max).map(|c| c.1).collect();
    if plateau.is_empty() {
        bail!("the plate did not reach half its max_settlement {max} m by end_time");
    }
    Ok((plateau.iter().sum::<f64>() / plateau.len() as f64, curve))
}

/// Strip footing on weightless soil: the plateau against c N_c (Prandtl for φ = 0).
fn footing(name: &str, bound: f64, overrides: &[String]) -> Result<Outcome> {
    let scene = load(name, overrides)?;
    let soil = scene.materials.values().find(|m| m.cohesion.is_some()).context("no soil")?;
    let (c, phi) = (soil.cohesion.unwrap_or(0.0), soil.friction_angle.unwrap_or(0.0));
    let nc = reference::bearing_capacity_nc(phi);
    let (q, _) = footing_plateau(name, overrides)?;
    Ok(vec![(
        format!("plateau {:.3} c vs N_c = {nc:.3} (phi = {phi})", q / c),
        (q / (c * nc) - 1.0).abs(),
        Some(bound),
    )]
    .into())
}

/// Rough strip footing on weightless Tresca soil: plateau within 5 % of (2 + π) c.
fn footing_prandtl(overrides: &[String]) -> Result<Outcome> {
    footing("footing_prandtl", 0.05, overrides)
}

/// Rough strip footing on weightless c-φ soil (φ = 20°): plateau within 10 % of 14.83 c.
fn footing_frictional(overrides: &[String]) -> Result<Outcome> {
    footing("footing_frictional", 0.10, overrides)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn metric(value: f64, bound: Option<f64>) -> Metric {
        Metric {
            name: "c".into(),
            metric: "m".into(),
            value,
            bound,
            pass: bound.map(|b| value <= b),
            wall_seconds: 0.0,
        }
    }

    #[test]
    fn a_reported_row_is_written_as_null_and_does_not_decide_the_exit_code() {
        let rows = [metric(0.5, None), metric(0.01, Some(0.02))];
        assert!(bounded_rows_pass(&rows));
        let json: serde_json::Value = serde_json::from_str(&report_json(&rows).unwrap()).unwrap();
        assert!(json["cases"][0]["bound"].is_null() && json["cases"][0]["pass"].is_null());
        assert_eq!(json["cases"][1]["pass"], serde_json::Value::Bool(true));
        assert!(!bounded_rows_pass(&[metric(0.5, None), metric(0.03, Some(0.02))]));
    }

    #[test]
    fn an_experiment_refuses_the_overrides_it_cannot_follow() {
        let case = CASES.iter().find(|c| c.name == "column_collapse").unwrap();
        let ok = ["solver.dx=0.005", "materials.bars.flow_rule=associated", "materials.bars.alpha=0.2"];
        assert!(check_overrides(case, &ok.map(String::from)).is_ok());
        for bad in ["regions.0.shape.max=[0.3, 0.1]", "materials.bars.friction_angle=30", "materials.bars={}"] {
            let e = check_overrides(case, &[bad.to_string()]).unwrap_err().to_string();
            let key = bad.split('=').next().unwrap();
            assert!(e.contains(key) && e.contains("solver.*"), "{e}");
        }
        // a case whose reference follows the scene takes any key
        let hydro = CASES.iter().find(|c| c.name == "hydrostatic").unwrap();
        assert!(check_overrides(hydro, &["regions.0.shape.max=[2.0, 0.5]".to_string()]).is_ok());
    }
}
