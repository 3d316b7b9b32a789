//! `tanah stability CASE`: a case's stability map. For each integration scheme and kernel the
//! time-step factor (solver.cfl) is swept up from the case's default and bisected to the
//! largest stable value; at the default step the artificial viscosity, artificial stress and
//! stiffness (Young's modulus, or the water's sound speed) are swept where the case has them.
//! Each run is classified
//! - `stable`: finite and no warning of the unphysical-state monitor (`solver/monitor.rs`),
//! - `unphysical`: finite, but the monitor warned (energy from nowhere, water compressed past
//!   [0.8, 1.2] ρ0, Mach above 0.2): the cause is the warning,
//! - `diverged`: the divergence guard stopped it (its message is the cause),
//! - `refused`: the loader or the builder refused the combination (e.g. density diffusion
//!   with the Verlet scheme).
//!
//! Writes DIR/stability.json, DIR/stability.md (the table) and DIR/stability.png (the map:
//! a row per scheme and kernel, each tried cfl marked by its class); scripts/plot_stability.py
//! draws several cases' maps in one figure from their JSON.

use crate::case::message::num;
use crate::case::{AnySimulation, CaseSource, build, load_scene};
use crate::runner::MAX_STEPS;
use crate::solver::{Simulation, Vector};
use anyhow::{Context, Result};
use serde::Serialize;
use std::fmt::Write as _;
use std::path::Path;
use std::time::Instant;

/// Kernels of the map (the quadratic and Gaussian kernels are left out to keep it short).
pub const KERNELS: [&str; 3] = ["cubic_spline", "wendland_c2", "quintic_spline"];
/// Schemes of the map.
pub const SCHEMES: [&str; 2] = ["leapfrog", "verlet"];
/// Bisection steps after the edge is bracketed.
pub const BISECTIONS: usize = 3;

/// One run of the map.
#[derive(Clone, Debug, Serialize)]
pub struct Run {
    /// Scheme.
    pub scheme: String,
    /// Kernel.
    pub kernel: String,
    /// solver.cfl.
    pub cfl: f64,
    /// The swept key besides the step, if any (e.g. `materials.clay.alpha`).
    pub key: Option<String>,
    /// Its value.
    pub value: Option<f64>,
    /// `stable`, `unphysical`, `diverged` or `refused`.
    pub class: String,
    /// The warning, divergence or refusal.
    pub cause: Option<String>,
    /// Simulated time reached (s).
    pub time: f64,
    /// Steps taken.
    pub steps: u64,
    /// Wall-clock seconds.
    pub wall_seconds: f64,
}

/// The step's edge of one scheme and kernel.
#[derive(Clone, Debug, Serialize)]
pub struct Edge {
    /// Scheme.
    pub scheme: String,
    /// Kernel.
    pub kernel: String,
    /// The case's solver.cfl.
    pub default_cfl: f64,
    /// Largest stable solver.cfl found (None: not even the smallest tried).
    pub largest_stable_cfl: Option<f64>,
    /// Smallest cfl found not stable (None: stable up to 1, the allowed maximum).
    pub smallest_unstable_cfl: Option<f64>,
    /// largest_stable_cfl / default_cfl: the margin of the default.
    pub safety_factor: Option<f64>,
}

/// stability.json.
#[derive(Clone, Debug, Serialize)]
pub struct Map {
    /// Case name.
    pub case: String,
    /// Simulated time of each run (s).
    pub until: f64,
    /// The user's overrides.
    pub overrides: Vec<String>,
    /// The step's edges.
    pub edges: Vec<Edge>,
    /// Every run.
    pub runs: Vec<Run>,
}

fn step_until<V: Vector>(sim: &mut Simulation<V>, until: f64) -> (String, Option<String>) {
    while sim.time < until && !sim.finished() {
        if let Err(d) = sim.step() {
            return ("diverged".into(), Some(d.to_string()));
        }
    }
    match sim.warnings().first() {
        Some(w) => ("unphysical".into(), Some(w.to_string())),
        None => ("stable".into(), None),
    }
}

fn one(source: &CaseSource, overrides: &[String], until: f64) -> (String, Option<String>, f64, u64) {
    let scene = match load_scene(source, overrides) {
        Ok(s) => s,
        Err(e) => return ("refused".into(), Some(e.to_string()), 0.0, 0),
    };
    match build(&scene) {
        Err(e) => ("refused".into(), Some(e), 0.0, 0),
        Ok(AnySimulation::D2(mut s)) => {
            let (c, m) = step_until(&mut s, until);
            (c, m, s.time, s.step)
        }
        Ok(AnySimulation::D3(mut s)) => {
            let (c, m) = step_until(&mut s, until);
            (c, m, s.time, s.step)
        }
    }
}

struct Mapper<'a> {
    source: &'a CaseSource,
    base: &'a [String],
    until: f64,
    runs: Vec<Run>,
}

impl Mapper<'_> {
    fn run(&mut self, scheme: &str, kernel: &str, cfl: f64, extra: Option<(String, f64)>) -> bool {
        let mut o = self.base.to_vec();
        o.push(format!("solver.scheme={scheme}"));
        o.push(format!("solver.kernel={kernel}"));
        o.push(format!("solver.cfl={cfl}"));
        if let Some((k, v)) = &extra {
            o.push(format!("{k}={v}"));
        }
        let started = Instant::now();
        let (class, cause, time, steps) = one(self.source, &o, self.until);
        let wall = started.elapsed().as_secs_f64();
        let what = extra.as_ref().map_or(String::new(), |(k, v)| format!(" {k} = {v}"));
        crate::errln!("{scheme:>8} {kernel:<14} cfl {cfl:<6.4}{what}: {class} ({steps} steps, {wall:.1} s)");
        let stable = class == "stable";
        self.runs.push(Run {
            scheme: scheme.into(),
            kernel: kernel.into(),
            cfl,
            key: extra.as_ref().map(|e| e.0.clone()),
            value: extra.map(|e| e.1),
            class,
            cause,
            time,
            steps,
            wall_seconds: wall,
        });
        stable
    }

    /// Brackets and bisects the largest stable cfl from `c0`.
    fn edge(&mut self, scheme: &str, kernel: &str, c0: f64) -> Edge {
        let (mut lo, mut hi): (Option<f64>, Option<f64>) = (None, None);
        let mut c = c0;
        for _ in 0..6 {
            if self.run(scheme, kernel, c, None) {
                lo = Some(c);
                if c >= 1.0 {
                    break;
                }
                c = (2.0 * c).min(1.0);
            } else {
                hi = Some(c);
                if lo.is_some() {
                    break;
                }
                c *= 0.5;
            }
            if lo.is_some() && hi.is_some() {
                break;
            }
        }
        if let (Some(_), Some(_)) = (lo, hi) {
            for _ in 0..BISECTIONS {
                let (l, h) = (lo.unwrap_or(0.0), hi.unwrap_or(1.0));
                let mid = 0.5 * (l + h);
                if self.run(scheme, kernel, mid, None) {
                    lo = Some(mid);
                } else {
                    hi = Some(mid);
                }
            }
        }
        Edge {
            scheme: scheme.into(),
            kernel: kernel.into(),
            default_cfl: c0,
            largest_stable_cfl: lo,
            smallest_unstable_cfl: hi,
            safety_factor: lo.map(|l| l / c0),
        }
    }
}

/// The fewest steps a run of the map takes at the case's time step: two checks of the
/// unphysical-state monitor (every 20 steps); a shorter run is "stable" whatever it does.
pub const MIN_STEPS: f64 = 2.0 * crate::solver::physics::monitor::EVERY as f64;

/// Refuses an end time that cannot judge stability: fewer than [`MIN_STEPS`] steps of the
/// base scene's first step, or more than `tanah run` takes ([`MAX_STEPS`]).
fn check_until(base: AnySimulation, until: f64) -> Result<()> {
    let dt = match base {
        AnySimulation::D2(mut s) => s.step().map(|()| s.dt),
        AnySimulation::D3(mut s) => s.step().map(|()| s.dt),
    }
    .map_err(|d| anyhow::anyhow!("the case diverges at its first step: {d}"))?;
    let steps = until / dt;
    if steps < MIN_STEPS {
        anyhow::bail!(
            "--until {} s is {} steps of the case's dt = {:.3e} s: too short to judge stability; a run needs at \
             least {MIN_STEPS} steps (two checks of the monitor): --until {} or more",
            num(until),
            num((steps * 10.0).floor() / 10.0),
            dt,
            num(MIN_STEPS * dt)
        );
    }
    if steps > MAX_STEPS {
        anyhow::bail!(
            "--until {} s needs about {steps:.1e} steps of dt = {dt:.3e} s per run, more than {MAX_STEPS:.0e}: shorten it",
            num(until)
        );
    }
    Ok(())
}

/// Maps the stability of a case; writes stability.json and stability.md into `out`.
pub fn run_stability(
    case: impl AsRef<std::ffi::OsStr>,
    overrides: &[String],
    until: Option<f64>,
    out: &Path,
) -> Result<Map> {
    let source = crate::case::find_case(case)?;
    let scene = load_scene(&source, overrides)?;
    let until = until.unwrap_or(scene.solver.end_time / 5.0);
    anyhow::ensure!(until.is_finite() && until > 0.0, "--until {}: must be a time in seconds > 0", num(until));
    // a base scene that does not build would refuse every run: say so once, up front
    let base = build(&scene).map_err(|e| anyhow::anyhow!(scene.refusal(&e)))?;
    check_until(base, until)?;
    let c0 = scene.solver.cfl;
    let scheme0 = serde_json::to_value(scene.solver.scheme)?.as_str().unwrap_or("leapfrog").to_string();
    let kernel0 = serde_json::to_value(scene.solver.kernel)?.as_str().unwrap_or("cubic_spline").to_string();
    let mut m = Mapper { source: &source, base: overrides, until, runs: Vec::new() };
    let mut edges = Vec::new();
    for scheme in SCHEMES {
        for kernel in KERNELS {
            edges.push(m.edge(scheme, kernel, c0));
        }
    }
    // the models' own knobs at the case's step, scheme and kernel
    for (name, mat) in &scene.materials {
        let key = |k: &str| format!("materials.{name}.{k}");
        let mut sweeps: Vec<(String, Vec<f64>)> = vec![(key("alpha"), vec![0.0, 0.01, 0.1, 0.5, 1.0])];
        use crate::case::scene::MaterialType;
        match mat.kind {
            MaterialType::Fluid => {
                if let Some(c) = mat.sound_speed {
                    sweeps.push((key("sound_speed"), vec![0.25 * c, 0.5 * c, 2.0 * c]));
                }
            }
            MaterialType::Soil | MaterialType::Elastic => {
                if mat.formulation.is_none() {
                    sweeps.push((key("artificial_stress"), vec![0.0, 0.1, 0.3, 0.5, 1.0]));
                }
                if let Some(e) = mat.young_modulus {
                    sweeps.push((key("young_modulus"), vec![0.1 * e, 10.0 * e, 100.0 * e]));
                }
            }
        }
        for (k, values) in sweeps {
            for v in values {
                m.run(&scheme0, &kernel0, c0, Some((k.clone(), v)));
            }
        }
    }
    let map = Map { case: scene.name.clone(), until, overrides: overrides.to_vec(), edges, runs: m.runs };
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    crate::output::write_atomic(&out.join("stability.json"), serde_json::to_string_pretty(&map)?.as_bytes())?;
    let table = table(&map);
    crate::output::write_atomic(&out.join("stability.md"), table.as_bytes())?;
    draw_map(&map, &out.join("stability.png"))
        .map_err(|e| anyhow::anyhow!("{}: {e}", out.join("stability.png").display()))?;
    crate::console::out_text(&table);
    Ok(map)
}

/// The map as Markdown: the step's edges, then the parameter sweeps.
pub fn table(map: &Map) -> String {
    let mut t = format!("# Stability map of {} ({} s per run)\n\n", map.case, map.until);
    t.push_str("| scheme | kernel | default cfl | largest stable cfl | first unstable (class) | safety factor |\n");
    t.push_str("|---|---|---|---|---|---|\n");
    for e in &map.edges {
        let first_bad = e.smallest_unstable_cfl.map_or("none up to 1".to_string(), |c| {
            let class = map
                .runs
                .iter()
                .find(|r| r.key.is_none() && r.scheme == e.scheme && r.kernel == e.kernel && r.cfl == c)
                .map_or("", |r| r.class.as_str());
            format!("{c:.4} ({class})")
        });
        let _ = writeln!(
            t,
            "| {} | {} | {} | {} | {} | {} |",
            e.scheme,
            e.kernel,
            e.default_cfl,
            e.largest_stable_cfl.map_or("-".into(), |c| format!("{c:.4}")),
            first_bad,
            e.safety_factor.map_or("-".into(), |f| format!("{f:.2}"))
        );
    }
    let sweeps: Vec<&Run> = map.runs.iter().filter(|r| r.key.is_some()).collect();
    if !sweeps.is_empty() {
        t.push_str("\n| key | value | class | cause |\n|---|---|---|---|\n");
        for r in sweeps {
            let cause = r.cause.as_deref().unwrap_or("").chars().take(120).collect::<String>();
            let _ = writeln!(
                t,
                "| {} | {:.4e} | {} | {} |",
                r.key.as_deref().unwrap_or(""),
                r.value.unwrap_or(f64::NAN),
                r.class,
                cause.replace('|', "/")
            );
        }
    }
    t
}

/// Colour and name of each class in the PNG map.
const CLASSES: [(&str, (u8, u8, u8)); 4] = [
    ("stable", (42, 157, 63)),
    ("unphysical", (233, 162, 39)),
    ("diverged", (192, 57, 43)),
    ("refused", (119, 119, 119)),
];

/// The PNG map: a row per scheme and kernel, each tried cfl a dot coloured by its class, the
/// stable range a line, the case's default cfl a black line.
pub fn draw_map(map: &Map, path: &Path) -> Result<(), String> {
    use plotters::prelude::*;
    crate::plot::fonts()?;
    let e = |e: &dyn std::fmt::Display| e.to_string();
    let n = map.edges.len() as i32;
    let root = BitMapBackend::new(path, (900, 120 + 48 * n as u32)).into_drawing_area();
    root.fill(&WHITE).map_err(|x| e(&x))?;
    let font = crate::plot::FONT;
    let mut chart = ChartBuilder::on(&root)
        .caption(format!("{}: stability of the time step ({} s per run)", map.case, map.until), (font, 22))
        .margin(12)
        .x_label_area_size(44)
        .y_label_area_size(190)
        .build_cartesian_2d(0.0f64..1.4, (0..(n - 1).max(0)).into_segmented())
        .map_err(|x| e(&x))?;
    let labels: Vec<String> = map.edges.iter().map(|x| format!("{} / {}", x.scheme, x.kernel)).collect();
    chart
        .configure_mesh()
        .x_desc("solver.cfl")
        .y_labels(n as usize)
        .y_label_formatter(&|v| match v {
            SegmentValue::CenterOf(i) => labels.get(*i as usize).cloned().unwrap_or_default(),
            _ => String::new(),
        })
        .label_style((font, 15))
        .axis_desc_style((font, 16))
        .disable_y_mesh()
        .light_line_style(WHITE)
        .draw()
        .map_err(|x| e(&x))?;
    for (row, edge) in map.edges.iter().enumerate() {
        let y = || SegmentValue::CenterOf(row as i32);
        if let Some(l) = edge.largest_stable_cfl {
            let green = RGBColor(42, 157, 63).mix(0.5);
            chart.draw_series(LineSeries::new([(0.0, y()), (l, y())], green.stroke_width(2))).map_err(|x| e(&x))?;
        }
        let dots = map.runs.iter().filter(|r| r.key.is_none() && r.scheme == edge.scheme && r.kernel == edge.kernel);
        chart
            .draw_series(dots.map(|r| {
                let (_, (cr, cg, cb)) = CLASSES.iter().find(|c| c.0 == r.class).copied().unwrap_or(CLASSES[3]);
                Circle::new((r.cfl, y()), 7, RGBColor(cr, cg, cb).filled())
            }))
            .map_err(|x| e(&x))?;
    }
    if let Some(c0) = map.edges.first().map(|x| x.default_cfl) {
        let line = PathElement::new([(c0, SegmentValue::Exact(0)), (c0, SegmentValue::Last)], BLACK.stroke_width(2));
        chart
            .draw_series(std::iter::once(line))
            .map_err(|x| e(&x))?
            .label(format!("default cfl {c0}"))
            .legend(|(x, y)| PathElement::new([(x, y), (x + 16, y)], BLACK.stroke_width(2)));
    }
    for (name, (cr, cg, cb)) in CLASSES {
        chart
            .draw_series(std::iter::empty::<Circle<(f64, SegmentValue<i32>), i32>>())
            .map_err(|x| e(&x))?
            .label(name)
            .legend(move |(x, y)| Circle::new((x + 8, y), 6, RGBColor(cr, cg, cb).filled()));
    }
    crate::plot::legend_and_present(&mut chart, &root)
}
