//! `tanah validate`: runs each validation case, compares with its reference and reports
//! relative errors as fractions (0.01 = 1 %).

pub mod reference;
pub mod seepage;

use crate::case::{AnySimulation, build, load};
use crate::output::write_atomic;
use crate::solver::Simulation;
use crate::solver::particles::Kind;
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
    /// Bound (fraction).
    pub bound: f64,
    /// value <= bound.
    pub pass: bool,
    /// Wall time of the case's run (s).
    pub wall_seconds: f64,
}

/// Metrics of one case: (metric, value, bound).
pub type Rows = Vec<(String, f64, f64)>;

/// A validation case: its name and the function that runs it with `--set` overrides.
pub struct Case {
    /// Case name (a built-in case of the same name is run).
    pub name: &'static str,
    /// Runs the case and returns its metrics (wall time filled in by the caller).
    pub run: fn(&[String]) -> Result<Rows>,
}

/// All validation cases.
pub const CASES: &[Case] = &[
    Case { name: "poiseuille", run: poiseuille },
    Case { name: "couette", run: couette },
    Case { name: "hydrostatic", run: hydrostatic },
    Case { name: "dam_break", run: dam_break },
    Case { name: "oscillating_plate", run: oscillating_plate },
    Case { name: "geostatic", run: geostatic },
    Case { name: "column_collapse", run: column_collapse },
    Case { name: "column_collapse_3d", run: column_collapse_3d },
    Case { name: "footing_prandtl", run: footing_prandtl },
    Case { name: "footing_frictional", run: footing_frictional },
    Case { name: "darcy_column", run: seepage::darcy_column },
    Case { name: "submerged_column", run: seepage::submerged_column },
    Case { name: "terzaghi", run: seepage::terzaghi },
    Case { name: "seepage_embankment", run: seepage::seepage_embankment },
];

/// Runs one case and times it.
pub fn run_case(case: &Case, overrides: &[String]) -> Result<Vec<Metric>> {
    let start = Instant::now();
    let rows = (case.run)(overrides).with_context(|| format!("validation case `{}`", case.name))?;
    let wall = start.elapsed().as_secs_f64();
    Ok(rows
        .into_iter()
        .map(|(metric, value, bound)| Metric {
            name: case.name.into(),
            metric,
            value,
            bound,
            pass: value <= bound,
            wall_seconds: wall,
        })
        .collect())
}

/// Runs the named cases (all when `names` is empty), prints the table, writes
/// `out/validation.json`; true when every metric passes.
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
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    println!("{:<12} {:<44} {:>10} {:>8} {:>5} {:>9}", "case", "metric", "value", "bound", "pass", "wall s");
    let mut all = Vec::new();
    for case in selected {
        let rows = match run_case(case, overrides) {
            Ok(r) => r,
            Err(e) => vec![Metric {
                name: case.name.into(),
                metric: format!("run failed: {e:#}"),
                value: f64::INFINITY,
                bound: 0.0,
                pass: false,
                wall_seconds: 0.0,
            }],
        };
        for m in &rows {
            println!(
                "{:<12} {:<44} {:>10.5} {:>8.4} {:>5} {:>9.1}",
                m.name,
                m.metric,
                m.value,
                m.bound,
                if m.pass { "yes" } else { "NO" },
                m.wall_seconds
            );
        }
        all.extend(rows);
    }
    #[derive(Serialize)]
    struct Report<'a> {
        cases: &'a [Metric],
    }
    let json = serde_json::to_string_pretty(&Report { cases: &all })?;
    write_atomic(&out.join("validation.json"), json.as_bytes())?;
    Ok(all.iter().all(|m| m.pass))
}

fn sim2(name: &str, overrides: &[String]) -> Result<Simulation<DVec2>> {
    let scene = load(name, overrides)?;
    match build(&scene).map_err(anyhow::Error::msg)? {
        AnySimulation::D2(s) => Ok(s),
        AnySimulation::D3(_) => bail!("{name}: expected a 2D case"),
    }
}

fn fluid_of(sim: &Simulation<DVec2>) -> Result<crate::solver::fluid::FluidModel> {
    sim.materials.iter().find_map(|m| m.fluid().cloned()).context("no fluid material")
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

/// Poiseuille: RMS(v - v_a)/v_max at t = 0.0225, 0.045, 0.1125, 0.225 s and at steady state.
fn poiseuille(overrides: &[String]) -> Result<Rows> {
    let mut sim = sim2("poiseuille", overrides)?;
    let (f, l) = (sim.settings.gravity.x, 1e-3);
    let nu = fluid_of(&sim)?.nu();
    let vmax = f * l * l / (8.0 * nu);
    let worst = worst_profile_error(&mut sim, &[0.0225, 0.045, 0.1125, 0.225, 1.0], vmax, &|y, t| {
        reference::poiseuille(y, t, f, l, nu)
    })?;
    Ok(vec![("max RMS(v-v_a)/v_max over 5 times".to_string(), worst, 0.01)])
}

/// Couette: RMS(v - v_a)/V0 at t = 0.0225, 0.045, 0.1125 s and at steady state.
fn couette(overrides: &[String]) -> Result<Rows> {
    let mut sim = sim2("couette", overrides)?;
    let l = 1e-3;
    let v0 = sim.walls.iter().map(|w| w.velocity.x).fold(0.0, f64::max);
    let nu = fluid_of(&sim)?.nu();
    let worst =
        worst_profile_error(&mut sim, &[0.0225, 0.045, 0.1125, 1.0], v0, &|y, t| reference::couette(y, t, v0, l, nu))?;
    Ok(vec![("max RMS(v-v_a)/V0 over 4 times".to_string(), worst, 0.01)])
}

/// Hydrostatic tank: pressures averaged over the last third of the run against the
/// hydrostatic reference; the gap between water and walls.
fn hydrostatic(overrides: &[String]) -> Result<Rows> {
    let mut sim = sim2("hydrostatic", overrides)?;
    let fluid = fluid_of(&sim)?;
    let g = sim.settings.gravity.length();
    let dx = sim.settings.dx;
    let (depth, width) = (0.9, 2.0);
    let end = load("hydrostatic", overrides)?.solver.end_time;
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
        let pr = reference::hydrostatic_pressure(ym, g, depth, &rho_of_p);
        num += (pm - pr) * (pm - pr);
        den += pr * pr;
        if ym < dx {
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
    let gap = [min_y, min_x, width - max_x].iter().map(|d| d - 0.5 * dx).fold(0.0, f64::max) / dx;
    Ok(vec![
        ("bottom pressure, time-averaged".into(), bottom, 0.01),
        ("L2 of p(y), time-averaged".into(), l2, 0.01),
        ("widest water-wall gap beyond dx/2, in dx".into(), gap, 0.5),
    ])
}

/// Dam break: surge front against Martin & Moyce (1952) and Koshizuka & Oka (1996) for T <= 2.5.
fn dam_break(overrides: &[String]) -> Result<Rows> {
    let mut sim = sim2("dam_break", overrides)?;
    let a = 1.0;
    let g = sim.settings.gravity.length();
    let dx = sim.settings.dx;
    let t_scale = (2.0 * g / a).sqrt();
    let mut history: Vec<(f64, f64)> = Vec::new();
    let front = |s: &Simulation<DVec2>| {
        let p = &s.particles;
        (0..p.len()).filter(|&i| p.kind[i] == Kind::Fluid).map(|i| p.pos[i].x).fold(f64::MIN, f64::max) + 0.5 * dx
    };
    history.push((0.0, front(&sim) / a));
    while sim.time * t_scale < 2.6 {
        sim.step()?;
        history.push((sim.time * t_scale, front(&sim) / a));
    }
    let worst = |table: &[(f64, f64)]| -> Result<f64> {
        let mut w: f64 = 0.0;
        for &(t, z) in table {
            if t > 0.0 && t <= 2.5 {
                let zs = reference::interpolate(&history, t).context("front history too short")?;
                w = w.max((zs - z).abs() / z);
            }
        }
        Ok(w)
    };
    Ok(vec![
        ("front max abs(Z-Z_exp)/Z_exp, T<=2.5, Martin&Moyce".into(), worst(&reference::MARTIN_MOYCE)?, 0.05),
        ("front max abs(Z-Z_exp)/Z_exp, T<=2.5, Koshizuka&Oka".into(), worst(&reference::KOSHIZUKA_OKA)?, 0.05),
    ])
}

/// Geostatic column: σ_yy against -γ z and σ_xx against -K0 γ z (z the initial depth below
/// the top, so that γ z is the weight above), L2 over the particles above the two bottom
/// layers, at the end of the run.
fn geostatic(overrides: &[String]) -> Result<Rows> {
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
        ("L2 of sigma_yy against gamma z".into(), (ny / dy).sqrt(), 0.02),
        ("L2 of sigma_xx against K0 gamma z".into(), (nx / dxx).sqrt(), 0.02),
    ])
}

/// Oscillating plate: the period from the zero crossings of the tip's vertical velocity
/// against the thin-plate value ω² = E H² k⁴/(12 ρ (1 - ν²)), kL = 1.875104; and the same
/// plate's static sag under gravity (`plate_sag`).
fn oscillating_plate(overrides: &[String]) -> Result<Rows> {
    let scene = load("oscillating_plate", overrides)?;
    let mut sim = sim2("oscillating_plate", overrides)?;
    let s = sim.solid_models().iter().find(|m| m.e > 0.0).context("no solid material")?.clone();
    let nu = (3.0 * s.k - 2.0 * s.g) / (2.0 * (3.0 * s.k + s.g));
    let (length, thick): (f64, f64) = (0.2, 0.02);
    let k = 1.875104 / length;
    let omega = (s.e * thick * thick * k.powi(4) / (12.0 * s.rho0 * (1.0 - nu * nu))).sqrt();
    let t_ref = 2.0 * std::f64::consts::PI / omega;
    // the tip particle: the one farthest out, nearest the mid-plane
    let p = &sim.particles;
    let tip_id = (0..p.len())
        .filter(|&i| p.kind[i] == Kind::Solid)
        .max_by(|&a, &b| {
            let score = |i: usize| p.pos[i].x - (p.pos[i].y - 0.5 * thick).abs();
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
        (format!("period {period:.4} s vs thin plate {t_ref:.4} s"), (period - t_ref).abs() / t_ref, 0.03),
        (
            format!("static tip sag under g = 1: {:.3} mm vs {:.3} mm (with shear)", sag * 1e3, sag_ref * 1e3),
            (sag - sag_ref).abs() / sag_ref,
            0.03,
        ),
    ])
}

/// The same plate at rest under g = 1 m/s², settled by damping: the tip's deflection against
/// q L⁴/(8 E'I) + q L²/(2 κ G H) (plane-strain plate with shear, κ = 5/6, q = ρ g H).
fn plate_sag(
    overrides: &[String],
    s: &crate::solver::soil::SolidModel,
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

/// Run-out, height and failure-line angles of a granular column collapse.
struct Collapse {
    runout: f64,
    height: f64,
    /// Failure line at the onset of the collapse (the edge of the plastic zone).
    onset_deg: f64,
    /// Edge of the undisturbed region in the final deposit.
    final_deg: f64,
}

/// Toe of the deposit: the farthest solid particle (plus dx/2) before the first gap wider
/// than 2 dx along x, so that single particles thrown ahead of the front do not count.
fn toe(p: &crate::solver::particles::Particles<DVec2>, solid: &[usize], dx: f64) -> f64 {
    let mut xs: Vec<f64> = solid.iter().map(|&i| p.pos[i].x).collect();
    xs.sort_by(f64::total_cmp);
    let end = xs.windows(2).position(|w| w[1] - w[0] > 2.0 * dx).unwrap_or(xs.len() - 1);
    xs[end] + 0.5 * dx
}

/// Angle (degrees from the horizontal) of the boundary of the particles for which `inside`
/// holds, in the initial configuration: in each initial row the farthest such particle; a
/// straight line through these points between 10 % and 90 % of the column height h0.
fn boundary_angle(
    p: &crate::solver::particles::Particles<DVec2>,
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

/// Runs the collapse. The failure line is taken at the onset, when the toe has advanced by
/// a tenth of the column height: the edge of the zone whose accumulated plastic shear strain
/// exceeds 1 %. (Later the flowing layer erodes the top of the static wedge, whose 45-55°
/// face a cohesionless soil cannot keep, so the final undisturbed region is flatter; its
/// edge — particles that moved less than dx/2 — is reported as `final_deg`.)
fn collapse_run(overrides: &[String]) -> Result<Collapse> {
    let scene = load("column_collapse", overrides)?;
    let (mut sim, onset_deg, h0) = collapse_onset(overrides)?;
    let dx = sim.settings.dx;
    sim.run_until(scene.solver.end_time)?;
    let p = &sim.particles;
    let solid = solids(&sim);
    let runout = toe(p, &solid, dx);
    let height = solid.iter().filter(|&&i| p.pos[i].x < 2.0 * dx).map(|&i| p.pos[i].y).fold(0.0, f64::max) + 0.5 * dx;
    let final_deg = boundary_angle(p, &solid, dx, h0, |i| (p.pos[i] - p.pos0[i]).length() < 0.5 * dx)?;
    Ok(Collapse { runout, height, onset_deg, final_deg })
}

/// Indices of the solid particles (their order changes with the cell sort of every step).
fn solids(s: &Simulation<DVec2>) -> Vec<usize> {
    (0..s.particles.len()).filter(|&i| s.particles.kind[i] == Kind::Solid).collect()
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

/// Granular column collapse (Bui et al. 2008): failure-line angle at the onset against the
/// Rankine angle 45° + φ/2, for the case as given and, as a check of the theory behind that
/// bound, with associated flow (ψ = φ); and convergence of the run-out (toe of the deposit)
/// between the two finest of three resolutions.
fn column_collapse(overrides: &[String]) -> Result<Rows> {
    let scene = load("column_collapse", overrides)?;
    let (soil, phi) =
        scene.materials.iter().find_map(|(n, m)| m.friction_angle.map(|phi| (n, phi))).context("no soil")?;
    let dx = scene.solver.dx;
    let mut runs = Vec::new();
    for f in [2.0, 4.0 / 3.0, 1.0] {
        let mut o = overrides.to_vec();
        o.push(format!("solver.dx={}", dx * f));
        runs.push(collapse_run(&o).with_context(|| format!("at dx = {}", dx * f))?);
    }
    let fine = &runs[2];
    let rankine = 45.0 + phi / 2.0;
    let mut o = overrides.to_vec();
    o.push(format!("materials.{soil}.flow_rule=associated"));
    let associated = collapse_onset_angle(&o).context("with associated flow")?;
    let conv = (runs[2].runout - runs[1].runout).abs() / runs[2].runout;
    Ok(vec![
        (
            format!(
                "failure angle at onset {:.1} deg vs 45+phi/2 = {rankine:.1} (deg/90; final wedge {:.1})",
                fine.onset_deg, fine.final_deg
            ),
            (fine.onset_deg - rankine).abs() / 90.0,
            5.0 / 90.0,
        ),
        (
            format!("the same with associated flow (psi = phi): {associated:.1} deg vs {rankine:.1} (deg/90)"),
            (associated - rankine).abs() / 90.0,
            5.0 / 90.0,
        ),
        (
            format!(
                "run-out {:.4} m / {:.4} m at dx, 4dx/3 (height {:.4} m)",
                runs[2].runout, runs[1].runout, fine.height
            ),
            conv,
            0.05,
        ),
    ])
}

/// 3D column collapse: runs to rest: the final kinetic energy against its peak.
fn column_collapse_3d(overrides: &[String]) -> Result<Rows> {
    let scene = load("column_collapse_3d", overrides)?;
    let mut sim = match build(&scene).map_err(anyhow::Error::msg)? {
        AnySimulation::D3(s) => s,
        AnySimulation::D2(_) => bail!("expected a 3D case"),
    };
    let mut peak: f64 = 0.0;
    while sim.time < scene.solver.end_time {
        sim.step()?;
        peak = peak.max(sim.kinetic_energy());
    }
    let ratio = sim.kinetic_energy() / peak.max(1e-300);
    Ok(vec![("at rest: final / peak kinetic energy".into(), ratio, 0.01)])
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
fn footing(name: &str, bound: f64, overrides: &[String]) -> Result<Rows> {
    let scene = load(name, overrides)?;
    let soil = scene.materials.values().find(|m| m.cohesion.is_some()).context("no soil")?;
    let (c, phi) = (soil.cohesion.unwrap_or(0.0), soil.friction_angle.unwrap_or(0.0));
    let nc = reference::bearing_capacity_nc(phi);
    let (q, _) = footing_plateau(name, overrides)?;
    Ok(vec![(format!("plateau {:.3} c vs N_c = {nc:.3} (phi = {phi})", q / c), (q / (c * nc) - 1.0).abs(), bound)])
}

/// Rough strip footing on weightless Tresca soil: plateau within 5 % of (2 + π) c.
fn footing_prandtl(overrides: &[String]) -> Result<Rows> {
    footing("footing_prandtl", 0.05, overrides)
}

/// Rough strip footing on weightless c-φ soil (φ = 20°): plateau within 10 % of 14.83 c.
fn footing_frictional(overrides: &[String]) -> Result<Rows> {
    footing("footing_frictional", 0.10, overrides)
}
