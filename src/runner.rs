//! Headless runs: a scene to completion with VTK snapshots, a progress bar and a summary.

use crate::case::{AnySimulation, Scene, build};
use crate::output::{PvdWriter, snapshot, write_atomic, write_vtu};
use crate::solver::{Divergence, Simulation, Vector};
use anyhow::{Context, Result};
use indicatif::{ProgressBar, ProgressStyle};
use serde::Serialize;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Options of a headless run.
#[derive(Clone, Debug, Default)]
pub struct RunOptions {
    /// Output folder (created).
    pub out: PathBuf,
    /// End time instead of the case's.
    pub until: Option<f64>,
    /// Show a progress bar.
    pub progress: bool,
}

/// `summary.json`.
#[derive(Clone, Debug, Serialize)]
pub struct Summary {
    /// Case name.
    pub case: String,
    /// 2 or 3.
    pub dimension: usize,
    /// All particles (free and wall).
    pub particles: usize,
    /// Free (integrated) particles.
    pub free_particles: usize,
    /// Steps taken.
    pub steps: u64,
    /// Simulated time reached (s).
    pub simulated_time: f64,
    /// Wall-clock time of the stepping loop, output included (s).
    pub wall_seconds: f64,
    /// particles x steps / wall_seconds.
    pub particle_steps_per_second: f64,
    /// Threads used.
    pub threads: usize,
    /// VTK snapshots written.
    pub snapshots: usize,
    /// "completed" or "diverged".
    pub status: String,
    /// The divergence message, if any.
    pub message: Option<String>,
    /// The passes of one step.
    pub passes: Vec<String>,
}

/// Writes snapshots at the case's output interval into a `.pvd` series.
pub struct SeriesWriter {
    dir: PathBuf,
    name: String,
    pvd: PvdWriter,
    interval: f64,
    next: f64,
    count: usize,
    last_time: f64,
}

impl SeriesWriter {
    /// A series `DIR/NAME.pvd` + `DIR/NAME_NNNN.vtu`; creates the folder.
    pub fn new(dir: &Path, name: &str, interval: f64) -> Result<Self> {
        std::fs::create_dir_all(dir).with_context(|| format!("cannot create the output folder {}", dir.display()))?;
        Ok(SeriesWriter {
            dir: dir.to_path_buf(),
            name: name.to_string(),
            pvd: PvdWriter::new(dir.join(format!("{name}.pvd"))),
            interval,
            next: 0.0,
            count: 0,
            last_time: f64::NAN,
        })
    }

    /// Writes a snapshot when the interval has passed (`force` writes one regardless).
    pub fn observe<V: Vector>(&mut self, sim: &Simulation<V>, force: bool) -> Result<()> {
        let due = sim.time >= self.next - 1e-12 * self.interval.max(1e-300) && self.interval > 0.0;
        if !(due || force || self.count == 0) || sim.time == self.last_time {
            return Ok(());
        }
        let file = format!("{}_{:04}.vtu", self.name, self.count);
        write_vtu(&self.dir.join(&file), &snapshot(sim))?;
        self.pvd.add(sim.time, &file)?;
        self.count += 1;
        self.last_time = sim.time;
        if self.interval > 0.0 {
            while self.next <= sim.time + 1e-12 * self.interval {
                self.next += self.interval;
            }
        }
        Ok(())
    }

    /// Snapshots written so far.
    pub fn count(&self) -> usize {
        self.count
    }
}

fn run_dim<V: Vector>(scene: &Scene, sim: &mut Simulation<V>, opts: &RunOptions) -> Result<Summary> {
    let end = opts.until.unwrap_or(scene.solver.end_time);
    let mut series = SeriesWriter::new(&opts.out, &scene.name, scene.output.interval)?;
    let bar = if opts.progress { ProgressBar::new(1000) } else { ProgressBar::hidden() };
    bar.set_style(
        ProgressStyle::with_template("{spinner} [{elapsed_precise}] {wide_bar} {percent:>3}% ETA {eta} {msg}")
            .expect("valid template"),
    );
    series.observe(sim, true)?;
    let start = Instant::now();
    let mut failure: Option<Divergence> = None;
    while sim.time < end {
        if let Err(d) = sim.step() {
            failure = Some(d);
            break;
        }
        series.observe(sim, false)?;
        if sim.step.is_multiple_of(20) {
            bar.set_position((1000.0 * sim.time / end).min(1000.0) as u64);
            bar.set_message(format!("t = {:.4} s, step {}, dt = {:.2e} s", sim.time, sim.step, sim.dt));
        }
    }
    if failure.is_none() {
        series.observe(sim, true)?;
    }
    bar.finish_and_clear();
    let wall = start.elapsed().as_secs_f64();
    let n = sim.particles.len();
    Ok(Summary {
        case: scene.name.clone(),
        dimension: V::DIM,
        particles: n,
        free_particles: sim.free_particles(),
        steps: sim.step,
        simulated_time: sim.time,
        wall_seconds: wall,
        particle_steps_per_second: n as f64 * sim.step as f64 / wall.max(1e-9),
        threads: rayon::current_num_threads(),
        snapshots: series.count(),
        status: if failure.is_some() { "diverged".into() } else { "completed".into() },
        message: failure.map(|d| d.to_string()),
        passes: sim.pipeline.passes.iter().map(|p| p.to_string()).collect(),
    })
}

/// Runs a scene headless, writing snapshots and `summary.json` into `opts.out`. A divergence
/// is not an `Err`: the summary says `"diverged"` and carries the message.
pub fn run_scene(scene: &Scene, opts: &RunOptions) -> Result<Summary> {
    let mut sim = build(scene).map_err(|e| anyhow::anyhow!("case `{}`: {e}", scene.name))?;
    let summary = match &mut sim {
        AnySimulation::D2(s) => run_dim(scene, s, opts)?,
        AnySimulation::D3(s) => run_dim(scene, s, opts)?,
    };
    let json = serde_json::to_string_pretty(&summary)?;
    write_atomic(&opts.out.join("summary.json"), json.as_bytes())?;
    Ok(summary)
}

/// Runs `f` on a rayon pool of `threads` threads (None: all cores).
pub fn with_threads<T: Send>(threads: Option<usize>, f: impl FnOnce() -> T + Send) -> Result<T> {
    match threads {
        None => Ok(f()),
        Some(n) => {
            let pool =
                rayon::ThreadPoolBuilder::new().num_threads(n).build().context("cannot start the thread pool")?;
            Ok(pool.install(f))
        }
    }
}
