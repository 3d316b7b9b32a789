//! The `tanah` command line.

use anyhow::Result;
use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;
use tanah::case::{builtin, load, presets};
use tanah::runner::{RunOptions, run_scene, with_threads};

#[derive(Parser)]
#[command(name = "tanah", version, about = "SPH for soil and water: simulate soil deformation and watch it live")]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// Open the desktop app (also what `tanah` with no subcommand does).
    App(AppArgs),
    /// Run a case headless: VTK series, summary.json.
    Run {
        /// A case file, or the name of a built-in case (see `tanah cases`).
        case: String,
        /// Output folder [default: out/NAME].
        #[arg(long)]
        out: Option<PathBuf>,
        /// Simulated end time in seconds, instead of the case's.
        #[arg(long)]
        until: Option<f64>,
        /// Number of threads [default: all cores].
        #[arg(long)]
        threads: Option<usize>,
        /// Override a case value, e.g. --set solver.dx=0.01 (repeatable).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
    },
    /// List the built-in cases.
    Cases,
    /// List the soil presets (use one with `preset = "NAME"` in a soil material).
    Presets,
    /// Run validation cases against their references.
    Validate {
        /// Cases to validate [default: all].
        names: Vec<String>,
        /// Output folder.
        #[arg(long, default_value = "out/validate")]
        out: PathBuf,
        /// Number of threads [default: all cores].
        #[arg(long)]
        threads: Option<usize>,
        /// Override a value of every case run, e.g. --set solver.dx=0.01 (repeatable).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
    },
    /// Measure throughput in particle-steps per second.
    Bench {
        /// Output folder.
        #[arg(long, default_value = "out/bench")]
        out: PathBuf,
        /// Steps per measurement.
        #[arg(long, default_value_t = 200)]
        steps: u64,
        /// Print where each run's time goes, pass by pass.
        #[arg(long)]
        passes: bool,
        /// Only the scenes of these cases (default: all).
        cases: Vec<String>,
    },
}

#[derive(clap::Args)]
struct AppArgs {
    /// A case file, or the name of a built-in case [default: plate_load if built in, else column_collapse].
    case: Option<String>,
    /// Override a case value, e.g. --set solver.dx=0.01 (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
    /// Output folder for snapshots, series and screenshots [default: out/NAME].
    #[arg(long)]
    out: Option<PathBuf>,
    /// Number of solver threads [default: all cores].
    #[arg(long)]
    threads: Option<usize>,
    /// Start running at once.
    #[arg(long)]
    run: bool,
    /// Save a PNG screenshot of the window once particles are drawn, then close (unless --exit-after).
    #[arg(long, value_name = "PNG")]
    screenshot: Option<PathBuf>,
    /// Seconds before that screenshot.
    #[arg(long, default_value_t = 2.0, value_name = "SECONDS")]
    screenshot_delay: f64,
    /// Close the window after this many seconds.
    #[arg(long, value_name = "SECONDS")]
    exit_after: Option<f64>,
    /// Step headless for SECONDS, then as long with the app open and running; print steps/s
    /// of both and the UI's frame cost.
    #[arg(long, value_name = "SECONDS")]
    measure: Option<f64>,
    /// Field to colour by at the start: pressure, sxx, syy, szz, sxy, sqrt_j2, yield_ratio,
    /// plastic_strain, displacement, ux, uy, uz, speed, density, material, pore_pressure,
    /// seepage_velocity, porosity.
    #[arg(long, default_value = "pressure")]
    field: String,
    /// Window size in points, WIDTHxHEIGHT.
    #[arg(long, default_value = "1400x850", value_parser = parse_size)]
    size: [f32; 2],
}

fn parse_size(s: &str) -> Result<[f32; 2], String> {
    let (w, h) = s.split_once('x').ok_or_else(|| format!("`{s}`: expected WIDTHxHEIGHT, e.g. 1400x850"))?;
    let p = |v: &str| v.trim().parse::<f32>().ok().filter(|x| (200.0..=10_000.0).contains(x));
    match (p(w), p(h)) {
        (Some(w), Some(h)) => Ok([w, h]),
        _ => Err(format!("`{s}`: width and height must be numbers in 200..=10000")),
    }
}

#[cfg(feature = "app")]
fn app(a: AppArgs) -> Result<bool> {
    if a.threads == Some(0) {
        anyhow::bail!("--threads 0: must be at least 1");
    }
    for (name, v) in
        [("--exit-after", a.exit_after), ("--measure", a.measure), ("--screenshot-delay", Some(a.screenshot_delay))]
    {
        if let Some(v) = v
            && !(v.is_finite() && v >= 0.0)
        {
            anyhow::bail!("{name} {v}: must be a number of seconds >= 0");
        }
    }
    let field = tanah::app::fields::Field::from_key(&a.field).map_err(anyhow::Error::msg)?;
    let defaults = tanah::app::AppOptions::default();
    tanah::app::run(tanah::app::AppOptions {
        case: a.case.unwrap_or(defaults.case),
        overrides: a.set,
        out: a.out,
        threads: a.threads,
        run: a.run,
        screenshot: a.screenshot,
        screenshot_delay: a.screenshot_delay,
        exit_after: a.exit_after,
        measure: a.measure,
        dialogs: true,
        size: a.size,
        field,
    })?;
    Ok(true)
}

#[cfg(not(feature = "app"))]
fn app(_: AppArgs) -> Result<bool> {
    anyhow::bail!("this tanah was built without the app (feature `app`); `tanah run CASE` runs a case headless")
}

fn run(case: &str, out: Option<PathBuf>, until: Option<f64>, threads: Option<usize>, set: &[String]) -> Result<bool> {
    if let Some(t) = until
        && !(t.is_finite() && t > 0.0)
    {
        anyhow::bail!("--until {t}: must be a time in seconds > 0");
    }
    if threads == Some(0) {
        anyhow::bail!("--threads 0: must be at least 1");
    }
    let scene = load(case, set)?;
    let out = out.unwrap_or_else(|| PathBuf::from("out").join(&scene.name));
    let opts = RunOptions { out: out.clone(), until, progress: true };
    let summary = with_threads(threads, || run_scene(&scene, &opts))??;
    println!(
        "{}: {} particles, {} steps to t = {:.4} s in {:.1} s ({:.3e} particle-steps/s, {} threads); {} snapshots in {}",
        summary.case,
        summary.particles,
        summary.steps,
        summary.simulated_time,
        summary.wall_seconds,
        summary.particle_steps_per_second,
        summary.threads,
        summary.snapshots,
        out.display()
    );
    if let Some(p) = &summary.plate {
        println!(
            "plate: settlement {:.4} m (largest {:.4} m, rebound {:.4} m), force {:.4e}, pressure {:.4e} Pa \
             (peak {:.4e} Pa); {} rows in {}",
            p.settlement,
            p.max_settlement,
            p.rebound,
            p.force,
            p.pressure,
            p.peak_pressure,
            p.rows,
            out.join("plate.csv").display()
        );
    }
    if let Some(m) = &summary.message {
        eprintln!("error: {m}");
        eprintln!("the snapshots written before it are kept in {}", out.display());
        return Ok(false);
    }
    Ok(true)
}

/// One line per soil preset: name, region / soil type, E, ν, c, φ, ψ, density.
fn list_presets() -> Result<bool> {
    for p in presets::presets()? {
        println!(
            "{:<28} {:<42} E {:>5.1} MPa  nu {:.2}  c {:>4.1} kPa  phi {:>2.0} deg  psi {:.0} deg  density {:.0} kg/m3",
            p.name,
            format!("{} / {}", p.region, p.soil_type),
            p.young_modulus / 1e6,
            p.poisson_ratio,
            p.cohesion / 1e3,
            p.friction_angle,
            p.dilatancy_angle,
            p.density
        );
    }
    Ok(true)
}

fn main() -> ExitCode {
    // no subcommand: the app with its defaults, as `tanah app` parses them
    let command = match Cli::parse().command {
        Some(c) => c,
        None => Cli::parse_from(["tanah", "app"]).command.expect("`tanah app` parses to the app command"),
    };
    let result = match command {
        Command::App(a) => app(a),
        Command::Run { case, out, until, threads, set } => run(&case, out, until, threads, &set),
        Command::Cases => {
            for b in builtin::all() {
                println!("{:<20} {}", b.name, builtin::description(b));
            }
            Ok(true)
        }
        Command::Presets => list_presets(),
        Command::Validate { names, out, threads, set } => {
            with_threads(threads, || tanah::validate::run_validation(&names, &out, &set)).and_then(|r| r)
        }
        Command::Bench { out, steps, passes, cases } => {
            tanah::bench::run_bench(&out, steps, &cases, passes).map(|_| true)
        }
    };
    match result {
        Ok(true) => ExitCode::SUCCESS,
        Ok(false) => ExitCode::FAILURE,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(2)
        }
    }
}
