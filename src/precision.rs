//! `tanah bench --precision`: run time against error. Each validation case with a scalar
//! error runs on a ladder of resolutions (and, where the choice matters, with three kernels
//! and both schemes); per run the validation's first bounded metric, the wall time and the
//! particle-steps. The observed order p of a ladder is the least-squares slope of ln(error)
//! against ln(dx). Writes precision.json, precision.csv and a work-precision PNG per case.

use crate::bench::snap;
use crate::case::build::check_spacing;
use crate::case::scene::Shape;
use crate::case::{build, load};
use crate::output::write_atomic;
use crate::solver::work::WORK;
use crate::validate::{CASES, Case, run_case};
use anyhow::{Context, Result, bail};
use serde::Serialize;
use std::path::Path;
use std::sync::atomic::Ordering;
use std::time::Instant;

/// Which kernels and schemes a ladder runs.
#[derive(Clone, Copy, PartialEq)]
enum Variants {
    /// The case's own.
    Own,
    /// The three kernels with the case's scheme.
    Kernels,
    /// The three kernels with both schemes.
    All,
}

/// A case's ladder: resolution factors (dx = default dx / f, fitted to the case's boxes).
struct Ladder {
    case: &'static str,
    factors: &'static [f64],
    variants: Variants,
}

/// Finer than the default where a run costs seconds; from a third of the default resolution
/// up to it where a run costs minutes (so that the full set stays within an hour here).
const CHEAP: &[f64] = &[0.5, 0.75, 1.0, 1.5];
const COSTLY: &[f64] = &[1.0 / 3.0, 0.5, 2.0 / 3.0, 1.0];

const LADDERS: &[Ladder] = &[
    Ladder { case: "poiseuille", factors: CHEAP, variants: Variants::All },
    Ladder { case: "couette", factors: CHEAP, variants: Variants::Own },
    Ladder { case: "hydrostatic", factors: COSTLY, variants: Variants::Own },
    Ladder { case: "dam_break", factors: COSTLY, variants: Variants::All },
    // the plate is H/10 thick at the default: H/4 is the thinnest usable
    Ladder { case: "oscillating_plate", factors: &[0.4, 0.6, 0.8, 1.0], variants: Variants::Own },
    // its period of 1 m must hold three kernel supports: dx <= 0.125 m
    Ladder { case: "geostatic", factors: &[0.8, 1.0, 1.5, 2.0], variants: Variants::Own },
    Ladder { case: "column_collapse", factors: COSTLY, variants: Variants::Kernels },
    Ladder { case: "footing_prandtl", factors: COSTLY, variants: Variants::Own },
    Ladder { case: "footing_frictional", factors: COSTLY, variants: Variants::Own },
    Ladder { case: "darcy_column", factors: CHEAP, variants: Variants::Own },
    // its periodic width of 0.5 m holds three kernel supports only for dx <= 0.064 m
    Ladder { case: "submerged_column", factors: &[0.8, 1.0, 1.25, 1.5], variants: Variants::Own },
];

/// The quick ladders (CI): two rungs of the two cheapest cases.
const QUICK: &[Ladder] = &[
    Ladder { case: "poiseuille", factors: &[0.5, 1.0], variants: Variants::Own },
    Ladder { case: "couette", factors: &[0.5, 1.0], variants: Variants::Own },
];

const KERNELS: [&str; 3] = ["cubic_spline", "wendland_c2", "quintic_spline"];
const SCHEMES: [&str; 2] = ["verlet", "leapfrog"];

/// One run of a ladder.
#[derive(Clone, Debug, Serialize)]
pub struct PrecisionRun {
    /// Validation case.
    pub case: String,
    /// Particle spacing.
    pub dx: f64,
    /// Kernel (case-file name).
    pub kernel: String,
    /// Integration scheme.
    pub scheme: String,
    /// The case's first bounded validation metric (relative error).
    pub error: f64,
    /// Its bound.
    pub bound: f64,
    /// Wall seconds of the validation run (all its simulations).
    pub wall_seconds: f64,
    /// Particles of the case's scene at this spacing.
    pub particles: usize,
    /// Steps taken by the run's simulations.
    pub steps: u64,
    /// Particle-steps taken by the run's simulations.
    pub particle_steps: u64,
    /// Solver threads.
    pub threads: usize,
}

/// The observed order of one ladder.
#[derive(Clone, Debug, Serialize)]
pub struct Order {
    /// Validation case.
    pub case: String,
    /// Kernel.
    pub kernel: String,
    /// Scheme.
    pub scheme: String,
    /// Least-squares slope of ln(error) against ln(dx).
    pub order: f64,
    /// Rungs that went into the fit.
    pub rungs: usize,
}

/// The cheapest run of a case that meets its bound.
#[derive(Clone, Debug, Serialize)]
pub struct Cheapest {
    /// Validation case.
    pub case: String,
    /// Its spacing, kernel and scheme.
    pub dx: f64,
    /// Kernel.
    pub kernel: String,
    /// Scheme.
    pub scheme: String,
    /// Its error.
    pub error: f64,
    /// Its wall time.
    pub wall_seconds: f64,
    /// The case's default spacing, for comparison.
    pub default_dx: f64,
}

/// A run that did not give an error (diverged or refused).
#[derive(Clone, Debug, Serialize)]
pub struct Failed {
    /// Validation case.
    pub case: String,
    /// Spacing, kernel and scheme.
    pub dx: f64,
    /// Kernel.
    pub kernel: String,
    /// Scheme.
    pub scheme: String,
    /// Why.
    pub message: String,
}

/// What precision.json holds.
#[derive(Clone, Debug, Serialize)]
pub struct Report {
    /// Every run with an error.
    pub runs: Vec<PrecisionRun>,
    /// Observed order per ladder.
    pub orders: Vec<Order>,
    /// Per case, the cheapest run within the bound.
    pub cheapest: Vec<Cheapest>,
    /// Runs without an error.
    pub failed: Vec<Failed>,
    /// Wall seconds per case (all its runs).
    pub case_seconds: Vec<(String, f64)>,
}

/// The least-squares slope of ln(y) against ln(x) over the points with x, y > 0 (None with
/// fewer than two).
pub fn log_slope(points: &[(f64, f64)]) -> Option<f64> {
    let p: Vec<(f64, f64)> =
        points.iter().filter(|(x, y)| *x > 0.0 && *y > 0.0).map(|(x, y)| (x.ln(), y.ln())).collect();
    if p.len() < 2 {
        return None;
    }
    let n = p.len() as f64;
    let (mx, my) = (p.iter().map(|q| q.0).sum::<f64>() / n, p.iter().map(|q| q.1).sum::<f64>() / n);
    let sxx: f64 = p.iter().map(|q| (q.0 - mx) * (q.0 - mx)).sum();
    let sxy: f64 = p.iter().map(|q| (q.0 - mx) * (q.1 - my)).sum();
    (sxx > 0.0).then(|| sxy / sxx)
}

/// The spacing nearest `target` at which the case's boxes hold whole numbers of spacings, and
/// the overrides that scene needs there: `solver.dx`, and wall and plate boxes that are a few
/// layers of the default spacing thick (the walls under a geostatic column, the plates of a
/// channel, a footing's plate) rescaled to as many layers of the new spacing, their face
/// toward the particles kept, with the domain grown to hold them.
fn rung(case: &str, target: f64) -> Result<(f64, Vec<String>)> {
    let scene = load(case, &[])?;
    let dim = scene.dimension;
    let dx0 = scene.solver.dx;
    // the free particles' centre: which face of a wall layer touches them
    let (mut lo, mut hi) = (vec![f64::MAX; dim], vec![f64::MIN; dim]);
    for r in &scene.regions {
        let (a, b) = r.shape.bounds();
        for k in 0..dim {
            lo[k] = lo[k].min(a[k]);
            hi[k] = hi[k].max(b[k]);
        }
    }
    let centre: Vec<f64> = (0..dim).map(|k| 0.5 * (lo[k] + hi[k])).collect();
    let overrides_at = |dx: f64| -> Vec<String> {
        let mut set = vec![format!("solver.dx={dx}")];
        let (mut dlo, mut dhi) = (vec![f64::MAX; dim], vec![f64::MIN; dim]);
        // the walls' boxes and the plate's
        let boxes = scene
            .walls
            .iter()
            .enumerate()
            .map(|(w, wall)| (format!("walls.{w}.shape"), &wall.shape))
            .chain(scene.plate.iter().map(|p| ("plate.shape".to_string(), &p.shape)));
        for (key, shape) in boxes {
            let Shape::Box { min, max } = shape else { continue };
            let (mut a, mut b) = (min.clone(), max.clone());
            for k in 0..dim {
                let layers = (max[k] - min[k]) / dx0;
                let whole = (layers - layers.round()).abs() < 1e-6 && (1.0..=6.0).contains(&layers.round());
                if whole {
                    let t = layers.round() * dx;
                    if (max[k] - centre[k]).abs() < (min[k] - centre[k]).abs() {
                        a[k] = max[k] - t;
                    } else {
                        b[k] = min[k] + t;
                    }
                }
            }
            for k in 0..dim {
                dlo[k] = dlo[k].min(a[k]);
                dhi[k] = dhi[k].max(b[k]);
            }
            if (a.clone(), b.clone()) != (min.clone(), max.clone()) {
                set.push(format!("{key}.min={a:?}"));
                set.push(format!("{key}.max={b:?}"));
            }
        }
        // grow a given domain on its non-periodic axes where the rescaled walls leave it
        if set.len() > 1
            && let (Some(min), Some(max)) = (&scene.domain.min, &scene.domain.max)
        {
            let periodic = |k: usize| scene.domain.periodic.get(k).copied().unwrap_or(false);
            let a: Vec<f64> = (0..dim).map(|k| if periodic(k) { min[k] } else { min[k].min(dlo[k] - dx) }).collect();
            let b: Vec<f64> = (0..dim).map(|k| if periodic(k) { max[k] } else { max[k].max(dhi[k] + dx) }).collect();
            if (&a, &b) != (min, max) {
                set.push(format!("domain.min={a:?}"));
                set.push(format!("domain.max={b:?}"));
            }
        }
        set
    };
    // candidates L/n around the target, L the shortest edge of the regions' boxes
    let l_min = scene
        .regions
        .iter()
        .filter(|r| !matches!(r.shape, Shape::Polygon { .. }))
        .flat_map(|r| {
            let (a, b) = r.shape.bounds();
            (0..dim).map(move |k| b[k] - a[k])
        })
        .fold(f64::MAX, f64::min);
    if l_min == f64::MAX {
        let dx = snap(case, target)?;
        return Ok((dx, vec![format!("solver.dx={dx}")]));
    }
    let n0 = (l_min / target).round().max(1.0) as i64;
    for k in 0..n0.max(8) {
        for n in [n0 + k, n0 - k] {
            if n < 1 {
                continue;
            }
            let dx = l_min / n as f64;
            let set = overrides_at(dx);
            if load(case, &set).map(|s| check_spacing(&s).is_ok()).unwrap_or(false) {
                return Ok((dx, set));
            }
        }
    }
    bail!("{case}: no spacing near {target} fits its boxes")
}

fn key_name<T: Serialize>(v: &T) -> String {
    serde_json::to_string(v).unwrap_or_default().trim_matches('"').to_string()
}

/// Particles of the case's scene with these overrides.
fn count(case: &str, set: &[String]) -> Result<usize> {
    let sim = build(&load(case, set)?).map_err(anyhow::Error::msg)?;
    Ok(crate::with_sim!(&sim, s => s.particles.len()))
}

/// Runs the ladders (all, or those of `cases`; `quick`: the two-rung CI set), prints each run
/// and the order table, writes `out/precision.json`, `.csv` and `out/precision_CASE.png`.
/// In quick mode it fails unless every ladder's error falls with refinement.
pub fn run_precision(out: &Path, cases: &[String], quick: bool) -> Result<Report> {
    let ladders = if quick { QUICK } else { LADDERS };
    for c in cases {
        if !ladders.iter().any(|l| l.case == c) {
            let known: Vec<&str> = ladders.iter().map(|l| l.case).collect();
            bail!("`{c}` has no precision ladder (allowed: {})", known.join(", "));
        }
    }
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    let threads = rayon::current_num_threads();
    let mut report = Report {
        runs: Vec::new(),
        orders: Vec::new(),
        cheapest: Vec::new(),
        failed: Vec::new(),
        case_seconds: Vec::new(),
    };
    crate::outln!(
        "{:<18} {:>10} {:<15} {:<9} {:>10} {:>8} {:>9} {:>10}",
        "case",
        "dx",
        "kernel",
        "scheme",
        "error",
        "bound",
        "wall s",
        "particles"
    );
    for ladder in ladders.iter().filter(|l| cases.is_empty() || cases.iter().any(|c| c == l.case)) {
        run_ladder(ladder, threads, out, &mut report)?;
    }
    print_summary(&report);
    write_atomic(&out.join("precision.json"), serde_json::to_string_pretty(&report)?.as_bytes())?;
    write_csv(out, &report)?;
    crate::outln!("wrote {}", out.join("precision.json").display());
    if quick {
        check_falls(&report)?;
    }
    Ok(report)
}

/// One ladder: every variant on every rung, then each variant's order, the cheapest run
/// within the bound and the work-precision plot.
fn run_ladder(ladder: &Ladder, threads: usize, out: &Path, report: &mut Report) -> Result<()> {
    let case = CASES.iter().find(|c| c.name == ladder.case).context("a ladder names a validation case")?;
    let scene = load(ladder.case, &[])?;
    let (kernel0, scheme0) = (key_name(&scene.solver.kernel), key_name(&scene.solver.scheme));
    let schemes: Vec<String> = match ladder.variants {
        Variants::All => SCHEMES.iter().map(|s| s.to_string()).collect(),
        _ => vec![scheme0.clone()],
    };
    let kernels: Vec<String> = match ladder.variants {
        Variants::Own => vec![kernel0.clone()],
        _ => KERNELS.iter().map(|k| k.to_string()).collect(),
    };
    let variants: Vec<(String, String)> =
        schemes.iter().flat_map(|s| kernels.iter().map(move |k| (k.clone(), s.clone()))).collect();
    // the rungs: spacings fitted to the boxes, each once
    let mut rungs: Vec<(f64, Vec<String>)> = Vec::new();
    for &f in ladder.factors {
        let r = rung(ladder.case, scene.solver.dx / f)?;
        if !rungs.iter().any(|q| (q.0 - r.0).abs() < 1e-9 * r.0) {
            rungs.push(r);
        }
    }
    let started = Instant::now();
    for (kernel, scheme) in &variants {
        for (dx, set) in &rungs {
            run_rung(case, *dx, set, (kernel, scheme), threads, report);
        }
        record_order(report, ladder.case, kernel, scheme);
    }
    report.case_seconds.push((ladder.case.into(), started.elapsed().as_secs_f64()));
    let cheapest = report
        .runs
        .iter()
        .filter(|r| r.case == ladder.case && r.error <= r.bound)
        .min_by(|a, b| a.wall_seconds.total_cmp(&b.wall_seconds));
    if let Some(c) = cheapest {
        report.cheapest.push(Cheapest {
            case: c.case.clone(),
            dx: c.dx,
            kernel: c.kernel.clone(),
            scheme: c.scheme.clone(),
            error: c.error,
            wall_seconds: c.wall_seconds,
            default_dx: scene.solver.dx,
        });
    }
    let runs: Vec<&PrecisionRun> = report.runs.iter().filter(|r| r.case == ladder.case).collect();
    if !runs.is_empty() {
        let png = out.join(format!("precision_{}.png", ladder.case));
        if let Err(e) = draw(ladder.case, &runs, &png) {
            crate::errln!("warning: {}: {e}", png.display());
        }
    }
    Ok(())
}

/// One run of a ladder: `case` at spacing `dx` (overrides `set`) with a kernel and a scheme,
/// recorded in the report as a run or a failure.
fn run_rung(case: &Case, dx: f64, set: &[String], (kernel, scheme): (&str, &str), threads: usize, report: &mut Report) {
    let mut set = set.to_vec();
    let particles = count(case.name, &set).unwrap_or(0);
    set.push(format!("solver.kernel={kernel}"));
    set.push(format!("solver.scheme={scheme}"));
    let (s0, ps0) = (WORK.steps.load(Ordering::Relaxed), WORK.particle_steps.load(Ordering::Relaxed));
    let t0 = Instant::now();
    let result = run_case(case, &set);
    let wall = t0.elapsed().as_secs_f64();
    let metric = result.as_ref().ok().and_then(|r| r.metrics.iter().find(|m| m.bound.is_some()).cloned());
    match (result, metric) {
        (Ok(_), Some(m)) if m.value.is_finite() => {
            let run = PrecisionRun {
                case: case.name.into(),
                dx,
                kernel: kernel.to_string(),
                scheme: scheme.to_string(),
                error: m.value,
                bound: m.bound.unwrap_or(f64::NAN),
                wall_seconds: wall,
                particles,
                steps: WORK.steps.load(Ordering::Relaxed) - s0,
                particle_steps: WORK.particle_steps.load(Ordering::Relaxed) - ps0,
                threads,
            };
            crate::outln!(
                "{:<18} {:>10.4e} {:<15} {:<9} {:>10.4e} {:>8} {:>9.1} {:>10}",
                run.case,
                dx,
                kernel,
                scheme,
                run.error,
                run.bound,
                wall,
                particles
            );
            report.runs.push(run);
        }
        (r, _) => {
            let message = match r {
                Err(e) => format!("{e:#}"),
                Ok(_) => "no finite bounded metric".into(),
            };
            crate::outln!("{:<18} {:>10.4e} {:<15} {:<9} failed: {message}", case.name, dx, kernel, scheme);
            report.failed.push(Failed {
                case: case.name.into(),
                dx,
                kernel: kernel.to_string(),
                scheme: scheme.to_string(),
                message,
            });
        }
    }
}

/// The observed order of one variant of a ladder, from its runs (if it has two or more).
fn record_order(report: &mut Report, case: &str, kernel: &str, scheme: &str) {
    let rungs: Vec<(f64, f64)> = report
        .runs
        .iter()
        .filter(|r| r.case == case && r.kernel == kernel && r.scheme == scheme)
        .map(|r| (r.dx, r.error))
        .collect();
    if let Some(order) = log_slope(&rungs) {
        report.orders.push(Order {
            case: case.into(),
            kernel: kernel.to_string(),
            scheme: scheme.to_string(),
            order,
            rungs: rungs.len(),
        });
    }
}

/// precision.csv: one row per run.
fn write_csv(out: &Path, report: &Report) -> Result<()> {
    let mut csv =
        String::from("case,dx,kernel,scheme,error,bound,wall_seconds,particles,steps,particle_steps,threads\n");
    for r in &report.runs {
        csv += &format!(
            "{},{},{},{},{},{},{},{},{},{},{}\n",
            r.case,
            r.dx,
            r.kernel,
            r.scheme,
            r.error,
            r.bound,
            r.wall_seconds,
            r.particles,
            r.steps,
            r.particle_steps,
            r.threads
        );
    }
    write_atomic(&out.join("precision.csv"), csv.as_bytes())?;
    Ok(())
}

/// Quick mode: every ladder's error at its finest rung is below the one at its coarsest.
fn check_falls(report: &Report) -> Result<()> {
    let mut groups: Vec<(&str, &str, &str)> =
        report.runs.iter().map(|r| (r.case.as_str(), r.kernel.as_str(), r.scheme.as_str())).collect();
    groups.dedup();
    if !report.failed.is_empty() {
        bail!("{} precision run(s) failed: {}", report.failed.len(), report.failed[0].message);
    }
    for (case, kernel, scheme) in groups {
        let rungs: Vec<&PrecisionRun> =
            report.runs.iter().filter(|r| r.case == case && r.kernel == kernel && r.scheme == scheme).collect();
        let coarse = rungs.iter().max_by(|a, b| a.dx.total_cmp(&b.dx)).map(|r| (r.dx, r.error));
        let fine = rungs.iter().min_by(|a, b| a.dx.total_cmp(&b.dx)).map(|r| (r.dx, r.error));
        if let (Some(c), Some(f)) = (coarse, fine)
            && f.1.partial_cmp(&c.1) != Some(std::cmp::Ordering::Less)
        {
            bail!(
                "{case} ({kernel}, {scheme}): the error does not fall with refinement: {} at dx {} vs {} at dx {}",
                f.1,
                f.0,
                c.1,
                c.0
            );
        }
    }
    crate::outln!("the error falls with refinement on every ladder");
    Ok(())
}

fn print_summary(report: &Report) {
    crate::outln!("\n{:<18} {:<15} {:<9} {:>6} {:>6}", "observed order", "kernel", "scheme", "p", "rungs");
    for o in &report.orders {
        crate::outln!("{:<18} {:<15} {:<9} {:>6.2} {:>6}", o.case, o.kernel, o.scheme, o.order, o.rungs);
    }
    crate::outln!(
        "\n{:<18} {:>10} {:>10} {:<15} {:<9} {:>10} {:>8}",
        "cheapest in bound",
        "dx",
        "default",
        "kernel",
        "scheme",
        "error",
        "wall s"
    );
    for c in &report.cheapest {
        crate::outln!(
            "{:<18} {:>10.4e} {:>10.4e} {:<15} {:<9} {:>10.4e} {:>8.1}",
            c.case,
            c.dx,
            c.default_dx,
            c.kernel,
            c.scheme,
            c.error,
            c.wall_seconds
        );
    }
    crate::outln!();
    for (case, s) in &report.case_seconds {
        crate::outln!("{case}: {s:.0} s");
    }
}

/// Error against wall time on log-log axes: a line per kernel and scheme (rungs in order of
/// spacing), the bound as a dashed horizontal line.
fn draw(case: &str, runs: &[&PrecisionRun], path: &Path) -> Result<(), String> {
    use plotters::prelude::*;
    crate::plot::fonts()?;
    let e = |e: &dyn std::fmt::Display| e.to_string();
    let font = crate::plot::FONT;
    let bound = runs[0].bound;
    let (mut t_lo, mut t_hi) = (f64::MAX, f64::MIN);
    let (mut e_lo, mut e_hi) = (bound, bound);
    for r in runs {
        t_lo = t_lo.min(r.wall_seconds);
        t_hi = t_hi.max(r.wall_seconds);
        e_lo = e_lo.min(r.error);
        e_hi = e_hi.max(r.error);
    }
    let (t_lo, t_hi) = (t_lo.max(1e-3) / 1.5, t_hi.max(1e-3) * 1.5);
    let (e_lo, e_hi) = (e_lo.max(1e-12) / 2.0, e_hi.max(1e-12) * 2.0);
    let root = BitMapBackend::new(path, (800, 560)).into_drawing_area();
    root.fill(&WHITE).map_err(|x| e(&x))?;
    let mut chart = ChartBuilder::on(&root)
        .caption(format!("{case}: error against run time"), (font, 22))
        .margin(14)
        .x_label_area_size(46)
        .y_label_area_size(70)
        .build_cartesian_2d((t_lo..t_hi).log_scale(), (e_lo..e_hi).log_scale())
        .map_err(|x| e(&x))?;
    chart
        .configure_mesh()
        .x_desc("wall time (s)")
        .y_desc("error (validation metric)")
        .label_style((font, 14))
        .axis_desc_style((font, 16))
        .x_label_formatter(&|v| format!("{v:.3}"))
        .y_label_formatter(&|v| format!("{v:.1e}"))
        .draw()
        .map_err(|x| e(&x))?;
    let mut variants: Vec<(String, String)> = runs.iter().map(|r| (r.kernel.clone(), r.scheme.clone())).collect();
    variants.sort();
    variants.dedup();
    for (k, (kernel, scheme)) in variants.iter().enumerate() {
        let colour = Palette99::pick(k).to_rgba();
        let mut pts: Vec<(f64, f64, f64)> = runs
            .iter()
            .filter(|r| &r.kernel == kernel && &r.scheme == scheme)
            .map(|r| (r.dx, r.wall_seconds, r.error))
            .collect();
        pts.sort_by(|a, b| b.0.total_cmp(&a.0));
        let line: Vec<(f64, f64)> = pts.iter().map(|p| (p.1, p.2)).collect();
        chart
            .draw_series(LineSeries::new(line.clone(), colour.stroke_width(2)))
            .map_err(|x| e(&x))?
            .label(format!("{kernel} / {scheme}"))
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 18, y)], colour.stroke_width(2)));
        chart.draw_series(line.iter().map(|&p| Circle::new(p, 4, colour.filled()))).map_err(|x| e(&x))?;
    }
    let dashes: Vec<(f64, f64)> =
        (0..=40).map(|k| t_lo * (t_hi / t_lo).powf(k as f64 / 40.0)).map(|t| (t, bound)).collect();
    chart
        .draw_series(dashes.chunks(2).map(|c| PathElement::new(c.to_vec(), BLACK.stroke_width(2))))
        .map_err(|x| e(&x))?
        .label(format!("bound {bound}"))
        .legend(|(x, y)| PathElement::new([(x, y), (x + 18, y)], BLACK.stroke_width(2)));
    crate::plot::legend_and_present(&mut chart, &root)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_order_is_the_log_log_slope() {
        let pts: Vec<(f64, f64)> = [0.1, 0.05, 0.025].iter().map(|&h: &f64| (h, 3.0 * h * h)).collect();
        assert!((log_slope(&pts).unwrap() - 2.0).abs() < 1e-12);
        assert_eq!(log_slope(&pts[..1]), None);
        assert_eq!(log_slope(&[(0.1, 0.0), (0.2, 1.0)]), None, "zero errors are left out");
    }

    #[test]
    fn every_ladder_names_a_validation_case_and_a_built_in_case() {
        for l in LADDERS.iter().chain(QUICK) {
            assert!(CASES.iter().any(|c| c.name == l.case), "{}", l.case);
            assert!(load(l.case, &[]).is_ok(), "{}", l.case);
            assert!(l.factors.len() >= 2 && l.factors.windows(2).all(|w| w[0] < w[1]));
        }
        assert!(LADDERS.iter().all(|l| l.factors.len() >= 4), "at least four rungs");
    }
}
