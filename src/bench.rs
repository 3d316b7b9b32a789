//! `tanah bench`: throughput in particle-steps per second (all particles, walls included,
//! times steps, over wall-clock seconds) of the built-in scenes at several sizes, on one
//! thread and on all cores. Each figure is the median of three timed blocks after a warm-up.

use crate::case::build::check_spacing;
use crate::case::scene::Shape;
use crate::case::{AnySimulation, build, load};
use crate::output::write_atomic;
use crate::solver::pipeline::Skipped;
use crate::with_sim;
use anyhow::{Context, Result};
use serde::Serialize;
use std::path::Path;
use std::time::Instant;

/// One measured configuration.
#[derive(Clone, Debug, Serialize)]
pub struct BenchRun {
    /// Built-in case.
    pub case: String,
    /// Spatial dimension.
    pub dimension: usize,
    /// Particle spacing used.
    pub dx: f64,
    /// All particles.
    pub particles: usize,
    /// Threads.
    pub threads: usize,
    /// Steps per timed block.
    pub steps: u64,
    /// Median wall seconds of a block.
    pub wall_seconds: f64,
    /// particles x steps / seconds (median block).
    pub particle_steps_per_second: f64,
    /// Where the time of the timed blocks went, pass by pass, in pipeline order.
    pub passes: Vec<PassTime>,
    /// Particles with a neighbour list at the end (free particles and the walls near them).
    pub listed: usize,
    /// Mean neighbours per listed particle.
    pub neighbours: f64,
    /// Bytes of the neighbour list per particle.
    pub list_bytes_per_particle: f64,
    /// Growth of the process's resident memory over building and running the scene, per
    /// particle (0 where /proc/self/statm is missing). Meaningful for a process's first run
    /// and for large scenes (whose arrays are fresh mappings); a small scene after others may
    /// reuse memory the allocator kept and show less.
    pub memory_bytes_per_particle: f64,
    /// The instruction set of the lane passes (`portable`, `avx2`, `avx512`; `TANAH_SIMD`).
    pub simd: String,
}

/// The share of one pipeline pass in a measured configuration.
#[derive(Clone, Debug, Serialize)]
pub struct PassTime {
    /// Pass name, as `Pass` prints it.
    pub pass: String,
    /// Mean wall seconds per step spent in the pass.
    pub seconds_per_step: f64,
    /// Fraction of the step's time.
    pub share: f64,
}

/// What leaving out work that a scene does not need saves: the scene as assembled against
/// the same scene with that work forced back in ([`Simulation::force`](crate::solver::Simulation::force)),
/// the two measured back to back.
#[derive(Clone, Debug, Serialize)]
pub struct SkippedRun {
    /// Built-in case.
    pub case: String,
    /// All particles.
    pub particles: usize,
    /// Threads.
    pub threads: usize,
    /// The work forced back in (`idle_walls`, `fluid_passes`, `solid_passes`, `move_walls`).
    pub skipped: String,
    /// Particle-steps per second as assembled (the scene's own pipeline).
    pub assembled: f64,
    /// Particle-steps per second with the work forced in.
    pub forced: f64,
    /// Fraction of the forced step's time that leaving the work out saves.
    pub saving: f64,
    /// Particles with a neighbour list, forced (as assembled: the matching run's `listed`).
    pub listed: usize,
}

/// A benchmark scene: a built-in case scaled to about `target` particles.
struct Target {
    case: &'static str,
    target: usize,
}

/// The scenes whose skipped work is measured too (one size each).
const SKIPPED_AT: &[(&str, usize)] =
    &[("dam_break", 21_000), ("dam_break_3d", 50_000), ("column_collapse", 20_000), ("embankment", 18_600)];

const TARGETS: &[Target] = &[
    Target { case: "dam_break", target: 10_000 },
    Target { case: "dam_break", target: 21_000 },
    Target { case: "dam_break", target: 40_000 },
    Target { case: "dam_break", target: 160_000 },
    // linear to a million: the same per-particle throughput as at 160k
    Target { case: "dam_break", target: 1_000_000 },
    Target { case: "dam_break_3d", target: 50_000 },
    Target { case: "column_collapse", target: 20_000 },
    Target { case: "column_collapse", target: 80_000 },
    Target { case: "oscillating_plate", target: 20_000 },
    // water + two porous soils + seepage + plate: the reference case at its own resolution
    Target { case: "embankment", target: 18_600 },
];

pub(crate) fn count(case: &str, dx: f64) -> Result<(usize, usize)> {
    let scene = load(case, &[format!("solver.dx={dx}")])?;
    let sim = build(&scene).map_err(anyhow::Error::msg)?;
    Ok((with_sim!(&sim, s => s.particles.len()), scene.dimension))
}

/// The spacing that gives about `target` particles (dx ∝ N^(-1/D)), snapped to the nearest
/// spacing that divides every box of the case.
fn spacing_for(case: &str, target: usize) -> Result<f64> {
    let base = load(case, &[])?;
    let mut dx = base.solver.dx;
    for _ in 0..3 {
        let (n, dim) = count(case, dx)?;
        dx *= (n as f64 / target as f64).powf(1.0 / dim as f64);
        dx = snap(case, dx)?;
    }
    Ok(dx)
}

/// The spacing closest to `dx` of the form L/n, L the shortest box edge of the case, for
/// which every box holds a whole number of spacings.
pub(crate) fn snap(case: &str, dx: f64) -> Result<f64> {
    let scene = load(case, &[])?;
    let l_min = scene
        .regions
        .iter()
        .map(|r| &r.shape)
        .chain(scene.walls.iter().map(|w| &w.shape))
        .filter(|s| !matches!(s, Shape::Polygon { .. }))
        .flat_map(|s| {
            let (min, max) = s.bounds();
            (0..scene.dimension).map(|a| max[a] - min[a]).collect::<Vec<_>>()
        })
        .fold(f64::MAX, f64::min);
    let n0 = (l_min / dx).round().max(1.0) as i64;
    let ok = |d: f64| load(case, &[format!("solver.dx={d}")]).map(|s| check_spacing(&s).is_ok()).unwrap_or(false);
    for k in 0..n0 {
        for n in [n0 + k, n0 - k] {
            if n >= 1 && ok(l_min / n as f64) {
                return Ok(l_min / n as f64);
            }
        }
    }
    Ok(scene.solver.dx)
}

/// Resident memory of this process (bytes), from /proc/self/statm.
fn resident_bytes() -> Option<u64> {
    let statm = std::fs::read_to_string("/proc/self/statm").ok()?;
    let pages: u64 = statm.split_whitespace().nth(1)?.parse().ok()?;
    Some(pages * 4096)
}

fn measure(case: &str, dx: f64, threads: usize, steps: u64, force: Option<Skipped>) -> Result<BenchRun> {
    let scene = load(case, &[format!("solver.dx={dx}")])?;
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build()?;
    let rss_before = resident_bytes();
    pool.install(|| {
        let mut sim: AnySimulation = build(&scene).map_err(anyhow::Error::msg)?;
        if let Some(what) = force {
            with_sim!(&mut sim, s => s.force(what));
        }
        let simd = with_sim!(&sim, s => s.simd.name().to_string());
        let n = with_sim!(&sim, s => s.particles.len());
        let mut blocks = Vec::new();
        let times = with_sim!(&mut sim, s => {
            for _ in 0..5 {
                s.step()?;
            }
            s.reset_pass_times();
            for _ in 0..3 {
                let t0 = Instant::now();
                for _ in 0..steps {
                    s.step()?;
                }
                blocks.push(t0.elapsed().as_secs_f64());
            }
            (s.pass_times(), s.neighbour_list.listed(), s.neighbour_list.pairs(), s.neighbour_list.memory_bytes())
        });
        let (times, listed, pairs, list_bytes) = times;
        let memory = match (rss_before, resident_bytes()) {
            (Some(a), Some(b)) => b.saturating_sub(a) as f64 / n.max(1) as f64,
            _ => 0.0,
        };
        let total: f64 = times.iter().map(|(_, t)| t).sum::<f64>().max(f64::MIN_POSITIVE);
        let passes = times
            .iter()
            .map(|(p, t)| PassTime { pass: p.to_string(), seconds_per_step: t / (3 * steps) as f64, share: t / total })
            .collect();
        blocks.sort_by(f64::total_cmp);
        let median = blocks[1];
        Ok(BenchRun {
            case: case.to_string(),
            dimension: scene.dimension,
            dx,
            particles: n,
            threads,
            steps,
            wall_seconds: median,
            particle_steps_per_second: n as f64 * steps as f64 / median,
            passes,
            listed,
            neighbours: pairs as f64 / listed.max(1) as f64,
            list_bytes_per_particle: list_bytes as f64 / n.max(1) as f64,
            memory_bytes_per_particle: memory,
            simd,
        })
    })
}

/// The kinds of skipped work that the scene `case` leaves out.
fn skipped_in(case: &str, dx: f64) -> Result<Vec<Skipped>> {
    let scene = load(case, &[format!("solver.dx={dx}")])?;
    let sim = build(&scene).map_err(anyhow::Error::msg)?;
    Ok(with_sim!(&sim, s => s.skipped()))
}

/// Runs the benchmark scenes (all, or those of the named cases) on one thread and on all
/// cores, and for the scenes of `SKIPPED_AT` each kind of skipped work forced back in; prints
/// the tables (and with `show_passes` each run's per-pass breakdown) and writes
/// `out/bench.json` (`runs`, `skipped`).
pub fn run_bench(out: &Path, steps: u64, cases: &[String], show_passes: bool) -> Result<Vec<BenchRun>> {
    if steps == 0 {
        anyhow::bail!("--steps 0: must be at least 1");
    }
    for c in cases {
        if !TARGETS.iter().any(|t| t.case == c) {
            let mut known: Vec<&str> = TARGETS.iter().map(|t| t.case).collect();
            known.dedup(); // TARGETS lists each case's sizes together
            anyhow::bail!("`{c}` is not a benchmark scene (allowed: {})", known.join(", "));
        }
    }
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    let all = std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1);
    let mut threads = vec![1];
    if all > 1 {
        threads.push(all);
    }
    crate::outln!(
        "{:<14} {:>3} {:>9} {:>10} {:>7} {:>7} {:>9} {:>14}",
        "case",
        "dim",
        "dx",
        "particles",
        "threads",
        "steps",
        "median s",
        "particle-steps/s"
    );
    let mut runs = Vec::new();
    let mut skipped = Vec::new();
    for t in TARGETS.iter().filter(|t| cases.is_empty() || cases.iter().any(|c| c == t.case)) {
        let dx = spacing_for(t.case, t.target)?;
        for &th in &threads {
            let steps = (steps as f64 * (40_000.0 / t.target as f64).clamp(0.25, 4.0)).ceil() as u64;
            let r = measure(t.case, dx, th, steps, None)?;
            print_run(&r, show_passes);
            if SKIPPED_AT.contains(&(t.case, t.target)) {
                skipped.extend(measure_skipped(t.case, dx, th, steps)?);
            }
            runs.push(r);
        }
    }
    print_skipped(&skipped);
    #[derive(Serialize)]
    struct Report<'a> {
        cores: usize,
        runs: &'a [BenchRun],
        skipped: &'a [SkippedRun],
    }
    let json = serde_json::to_string_pretty(&Report { cores: all, runs: &runs, skipped: &skipped })?;
    write_atomic(&out.join("bench.json"), json.as_bytes())?;
    Ok(runs)
}

/// One run's table row (and with `show_passes` its list and per-pass breakdown).
fn print_run(r: &BenchRun, show_passes: bool) {
    crate::outln!(
        "{:<14} {:>3} {:>9.5} {:>10} {:>7} {:>7} {:>9.3} {:>14.3e}",
        r.case,
        r.dimension,
        r.dx,
        r.particles,
        r.threads,
        r.steps,
        r.wall_seconds,
        r.particle_steps_per_second
    );
    if show_passes {
        crate::outln!(
            "    {} of {} particles listed, {:.1} neighbours each, list {:.0} bytes per particle, \
             {:.0} bytes per particle in all, lanes {}",
            r.listed,
            r.particles,
            r.neighbours,
            r.list_bytes_per_particle,
            r.memory_bytes_per_particle,
            r.simd
        );
        for p in &r.passes {
            crate::outln!("    {:<28} {:>10.3e} s/step {:>6.1} %", p.pass, p.seconds_per_step, 100.0 * p.share);
        }
    }
}

/// Each kind of work the scene skips, forced back in, measured back to back with the
/// scene's own pipeline so that both see the same machine.
fn measure_skipped(case: &str, dx: f64, threads: usize, steps: u64) -> Result<Vec<SkippedRun>> {
    let mut out = Vec::new();
    for what in skipped_in(case, dx)? {
        let a = measure(case, dx, threads, steps, None)?;
        let f = measure(case, dx, threads, steps, Some(what))?;
        out.push(SkippedRun {
            case: case.to_string(),
            particles: f.particles,
            threads,
            skipped: what.name().to_string(),
            assembled: a.particle_steps_per_second,
            forced: f.particle_steps_per_second,
            saving: 1.0 - f.particle_steps_per_second / a.particle_steps_per_second,
            listed: f.listed,
        });
    }
    Ok(out)
}

/// The table of skipped work forced back in.
fn print_skipped(skipped: &[SkippedRun]) {
    if skipped.is_empty() {
        return;
    }
    crate::outln!("\nwork the scenes skip, forced back in (particle-steps/s):");
    crate::outln!(
        "{:<14} {:>10} {:>7} {:<13} {:>11} {:>11} {:>7} {:>9}",
        "case",
        "particles",
        "threads",
        "forced",
        "assembled",
        "forced",
        "saving",
        "listed"
    );
    for k in skipped {
        crate::outln!(
            "{:<14} {:>10} {:>7} {:<13} {:>11.3e} {:>11.3e} {:>6.1}% {:>9}",
            k.case,
            k.particles,
            k.threads,
            k.skipped,
            k.assembled,
            k.forced,
            100.0 * k.saving,
            k.listed
        );
    }
}
