//! The `tanah` command line.

use anyhow::Result;
use clap::{Parser, Subcommand};
use std::ffi::{OsStr, OsString};
use std::path::PathBuf;
use std::process::ExitCode;
use tanah::case::message::num;
use tanah::case::{builtin, find_case, load, load_scene, presets};
use tanah::kerr::{Impact, KerrParams};
use tanah::runner::{CheckpointSpec, RunOptions, run_scene, with_threads};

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
        #[command(flatten)]
        case: CaseArgs,
        /// Allow this many particles [default: what the available memory holds, at most 2e7].
        #[arg(long)]
        max_particles: Option<usize>,
        /// Write OUT/checkpoint.bin every T seconds of simulated time (`tanah resume OUT`
        /// continues from it).
        #[arg(long, value_name = "T", allow_negative_numbers = true)]
        checkpoint_every: Option<f64>,
    },
    /// Continue a run from the checkpoint in its output folder (also after kill -9): the
    /// snapshots and plate.csv come out bitwise as those of the uninterrupted run.
    Resume {
        /// The run's output folder (holding checkpoint.bin).
        dir: PathBuf,
        /// Simulated end time in seconds [default: the original run's].
        #[arg(long, allow_negative_numbers = true)]
        until: Option<f64>,
        /// Number of threads [default: all cores].
        #[arg(long, allow_negative_numbers = true, value_parser = thread_count)]
        threads: Option<usize>,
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
        #[arg(long, allow_negative_numbers = true, value_parser = thread_count)]
        threads: Option<usize>,
        /// Override a value of every case run, e.g. --set solver.dx=0.01 (repeatable).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
    },
    /// The Kerr foundation model of a preset's soil under a rigid strip (plane strain, per
    /// metre of strip): stiffness P/w0, static settlement, and for a dropped mass w_max, F_max
    /// and the contact time. Or, with --fit CASE, fit c, k, G to SPH plate loadings of a case's
    /// soil. The preset's table row is read as c = k1, k = k2 (kN/m3, x 1e3 -> N/m3) and
    /// G (kN/m, x 1e3 -> N/m).
    Kerr(KerrArgs),
    /// A case's stability map: the largest stable time-step factor per scheme and kernel
    /// (bisection), and the artificial viscosity, artificial stress and stiffness swept; each
    /// run stable, unphysical (the monitor warned), diverged or refused. Writes
    /// stability.json, stability.md and stability.png.
    #[command(
        mut_arg("case", |a| a.help("A case file, or the name of a built-in case")),
        mut_arg("out", |a| a.help("Output folder [default: out/stability/NAME]")),
        mut_arg("until", |a| a.help("Simulated time of each run in seconds [default: a fifth of the case's end time]")),
        mut_arg("set", |a| a.help("Override a case value in every run, e.g. --set solver.dx=0.04 (repeatable)"))
    )]
    Stability(CaseArgs),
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
        /// Run time against error: each validation case on a ladder of resolutions (and
        /// kernels and schemes where they matter); writes precision.json, .csv and PNGs.
        #[arg(long, conflicts_with = "passes")]
        precision: bool,
        /// With --precision: the two-rung CI ladders; fails unless the error falls.
        #[arg(long, requires = "precision")]
        quick: bool,
        /// Only the scenes (with --precision: the validation cases) of these cases (default: all).
        cases: Vec<String>,
    },
}

/// What `tanah run` and `tanah stability` take: a case, where to write, how far, on how many
/// threads and with which overrides (`tanah stability` words the help for its many runs).
#[derive(clap::Args)]
struct CaseArgs {
    /// A case file, or the name of a built-in case (see `tanah cases`).
    case: OsString,
    /// Output folder [default: out/NAME].
    #[arg(long)]
    out: Option<PathBuf>,
    /// Simulated end time in seconds, instead of the case's.
    #[arg(long, allow_negative_numbers = true)]
    until: Option<f64>,
    /// Number of threads [default: all cores].
    #[arg(long, allow_negative_numbers = true, value_parser = thread_count)]
    threads: Option<usize>,
    /// Override a case value, e.g. --set solver.dx=0.01 (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
}

#[derive(clap::Args)]
#[command(group(clap::ArgGroup::new("source").args(["preset", "fit"]).required(true)), allow_negative_numbers = true)]
struct KerrArgs {
    /// A soil preset (see `tanah presets`).
    #[arg(long, value_name = "NAME")]
    preset: Option<String>,
    /// Strip width B (m, > 0); required with --preset.
    #[arg(long, value_name = "B")]
    width: Option<f64>,
    /// Mass dropped on the strip (kg per metre of strip, > 0); needs --speed.
    #[arg(long, value_name = "M", requires = "speed", conflicts_with = "load")]
    mass: Option<f64>,
    /// Downward speed of the mass at first contact (m/s, >= 0); needs --mass.
    #[arg(long, value_name = "V", requires = "mass")]
    speed: Option<f64>,
    /// Static line load on the strip (N per metre of strip, >= 0), instead of a mass.
    #[arg(long, value_name = "Q", conflicts_with_all = ["mass", "speed"])]
    load: Option<f64>,
    /// Print one JSON object.
    #[arg(long)]
    json: bool,
    /// Fit c, k, G to SPH elastic plate loadings of this case's soil (a case file or built-in name).
    #[arg(long, value_name = "CASE", conflicts_with_all = ["preset", "width", "mass", "speed", "load"])]
    fit: Option<OsString>,
    /// With --fit: number of threads [default: all cores].
    #[arg(long, requires = "fit", allow_negative_numbers = true, value_parser = thread_count)]
    threads: Option<usize>,
    /// With --fit: override a case value, e.g. --set solver.dx=0.1 (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE", requires = "fit")]
    set: Vec<String>,
}

#[derive(clap::Args)]
struct AppArgs {
    /// A case file, or the name of a built-in case [default: plate_load if built in, else column_collapse].
    #[arg(value_parser = clap::builder::TypedValueParser::try_map(clap::builder::OsStringValueParser::new(), utf8_case))]
    case: Option<String>,
    /// Override a case value, e.g. --set solver.dx=0.01 (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
    /// Output folder for snapshots, series and screenshots [default: out/NAME].
    #[arg(long)]
    out: Option<PathBuf>,
    /// Number of solver threads [default: all cores].
    #[arg(long, allow_negative_numbers = true, value_parser = thread_count)]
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
    /// seepage_velocity, porosity [default: plastic_strain for the demo, else pressure].
    #[arg(long)]
    field: Option<String>,
    /// Start at the presentation scale (text and panels 1.5x; P toggles it).
    #[arg(long)]
    projector: bool,
    /// Start with stresses and pressures shown kernel-averaged (display only).
    #[arg(long)]
    smooth: bool,
    /// Window size in points, WIDTHxHEIGHT (default: the window fills the screen).
    #[arg(long, value_parser = parse_size)]
    size: Option<[f32; 2]>,
}

/// The app's CASE, which it shows by name: UTF-8 (`tanah run` takes any path).
fn utf8_case(s: OsString) -> Result<String, String> {
    s.into_string().map_err(|s| {
        format!("the app takes a case path of UTF-8 text only; `tanah run {}` runs it", s.to_string_lossy())
    })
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
    for (name, v) in
        [("--exit-after", a.exit_after), ("--measure", a.measure), ("--screenshot-delay", Some(a.screenshot_delay))]
    {
        if let Some(v) = v
            && !(v.is_finite() && v >= 0.0)
        {
            anyhow::bail!("{name} {v}: must be a number of seconds >= 0");
        }
    }
    let demo = a.case.is_none() && tanah::app::default_case() == "plate_load";
    let field = a.field.as_deref().unwrap_or(if demo { "plastic_strain" } else { "pressure" });
    let field = tanah::app::fields::Field::from_key(field).map_err(anyhow::Error::msg)?;
    let defaults = tanah::app::AppOptions::default();
    let overrides = match demo {
        true => tanah::app::DEMO_OVERRIDES.iter().map(|s| s.to_string()).chain(a.set).collect(),
        false => a.set,
    };
    tanah::app::run(tanah::app::AppOptions {
        case: a.case.unwrap_or(defaults.case),
        overrides,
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
        projector: a.projector,
        smooth: a.smooth,
    })?;
    Ok(true)
}

#[cfg(not(feature = "app"))]
fn app(_: AppArgs) -> Result<bool> {
    anyhow::bail!("this tanah was built without the app (feature `app`); `tanah run CASE` runs a case headless")
}

fn run(
    case: &OsStr,
    out: Option<PathBuf>,
    until: Option<f64>,
    threads: Option<usize>,
    set: &[String],
    checkpoint_every: Option<f64>,
) -> Result<bool> {
    check_range("--until", until, UNTIL, "a time in seconds")?;
    check_range("--checkpoint-every", checkpoint_every, UNTIL, "a time in seconds")?;
    let source = find_case(case)?;
    let scene = load_scene(&source, set)?;
    let out = out.unwrap_or_else(|| PathBuf::from("out").join(&scene.name));
    let checkpoint = checkpoint_every.map(|every| CheckpointSpec { every, source, overrides: set.to_vec() });
    let opts = RunOptions { out: out.clone(), until, progress: true, checkpoint };
    tanah::runner::catch_interrupts();
    let summary = with_threads(threads, || run_scene(&scene, &opts))??;
    report(&summary, &out)
}

/// `tanah resume DIR`.
fn resume(dir: &std::path::Path, until: Option<f64>, threads: Option<usize>) -> Result<bool> {
    check_range("--until", until, UNTIL, "a time in seconds")?;
    tanah::runner::catch_interrupts();
    let summary = with_threads(threads, || tanah::runner::resume_run(dir, until, true))??;
    report(&summary, dir)
}

/// Prints a finished run's summary; exit 130 when interrupted, failure when diverged.
fn report(summary: &tanah::runner::Summary, out: &std::path::Path) -> Result<bool> {
    tanah::outln!(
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
        tanah::outln!(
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
    if summary.status == "interrupted" {
        tanah::errln!(
            "{}: the output so far (a final snapshot, {}summary.json) is in {}",
            summary.message.as_deref().unwrap_or("interrupted"),
            if summary.plate.is_some() { "plate.csv, " } else { "" },
            out.display()
        );
        std::process::exit(130);
    }
    match (&summary.message, summary.status == "diverged") {
        (Some(m), true) => {
            tanah::errln!("error: {m}");
            tanah::errln!("the snapshots written before it are kept in {}", out.display());
            Ok(false)
        }
        (Some(m), false) => {
            tanah::outln!("{m}");
            Ok(true)
        }
        (None, _) => Ok(true),
    }
}

/// One line per soil preset: name, region / soil type, E, ν, c, φ, ψ, density and the Kerr
/// parameters; then a comment line on how the table's k1, k2, G are read.
fn list_presets() -> Result<bool> {
    for p in presets::presets()? {
        let k = KerrParams::from_preset(&p);
        tanah::outln!(
            "{:<28} {:<42} E {:>5.1} MPa  nu {:.2}  c {:>4.1} kPa  phi {:>2.0} deg  psi {:.0} deg  density {:.0} kg/m3  \
             Kerr c {:.3e} N/m3 k {:.3e} N/m3 G {:.3e} N/m",
            p.name,
            format!("{} / {}", p.region, p.soil_type),
            p.young_modulus / 1e6,
            p.poisson_ratio,
            p.cohesion / 1e3,
            p.friction_angle,
            p.dilatancy_angle,
            p.density,
            k.c,
            k.k,
            k.g
        );
    }
    tanah::outln!(
        "# Kerr: upper springs c = k1, lower springs k = k2 (table values read as kN/m3, x 1e3 -> N/m3), \
         shear layer G (read as kN/m, x 1e3 -> N/m); E above = 0.492 m x c. `tanah kerr --preset NAME --width B` \
         gives the strip's stiffness."
    );
    Ok(true)
}

/// `--threads N`: a whole number >= 1 (more than the cores uses the cores).
fn thread_count(s: &str) -> Result<usize, String> {
    match s.trim().parse::<i128>() {
        Ok(n) if n >= 1 => Ok(usize::try_from(n).unwrap_or(usize::MAX)),
        _ => Err(format!("{s}: must be a whole number of threads >= 1")),
    }
}

/// `--until` and `--checkpoint-every`: a time in seconds, at most the longest end time of a
/// case file.
const UNTIL: (f64, f64, bool) = (0.0, tanah::case::check::TIME_MAX, true);

/// `tanah kerr`'s inputs: a strip up to a kilometre wide, up to 1e9 kg per metre at up to
/// 1 km/s, a load up to 1e12 N per metre.
const KERR_WIDTH: (f64, f64, bool) = (0.0, 1e3, true);
const KERR_MASS: (f64, f64, bool) = (0.0, 1e9, true);
const KERR_SPEED: (f64, f64, bool) = (0.0, 1e3, false);
const KERR_LOAD: (f64, f64, bool) = (0.0, 1e12, false);

/// A number in (lo, hi] (`strict`) or [lo, hi].
fn check_range(flag: &str, v: Option<f64>, (lo, hi, strict): (f64, f64, bool), unit: &str) -> Result<()> {
    if let Some(v) = v
        && !(v.is_finite() && (v > lo || (!strict && v == lo)) && v <= hi)
    {
        let open = if strict { "(" } else { "[" };
        anyhow::bail!("{flag} {}: must be in {open}{}, {}] ({unit})", num(v), num(lo), num(hi));
    }
    Ok(())
}

/// `tanah kerr`: the strip model of a preset's soil, or `--fit CASE`.
fn kerr(a: KerrArgs) -> Result<bool> {
    if let Some(case) = &a.fit {
        return kerr_fit(case, &a);
    }
    let name = a.preset.as_deref().expect("clap requires --preset or --fit");
    let p = presets::find(name)?;
    let width =
        a.width.ok_or_else(|| anyhow::anyhow!("--width B is required with --preset (strip width in m, > 0)"))?;
    check_range("--width", Some(width), KERR_WIDTH, "m")?;
    check_range("--mass", a.mass, KERR_MASS, "kg per metre of strip")?;
    check_range("--speed", a.speed, KERR_SPEED, "m/s, downward")?;
    check_range("--load", a.load, KERR_LOAD, "N per metre of strip")?;
    let params = KerrParams::from_preset(&p);
    let stiffness = params.strip_stiffness(width);
    let g = tanah::kerr::STANDARD_GRAVITY;
    let impact = a.mass.zip(a.speed).map(|(mass, speed)| Impact { stiffness, mass, speed, gravity: g });
    let (static_settlement, w_max, f_max, contact_time) = match (&impact, a.load) {
        (Some(i), _) => (Some(i.static_settlement()), Some(i.w_max()), Some(i.f_max()), Some(i.contact_time())),
        (None, Some(q)) => (Some(q / stiffness), Some(q / stiffness), Some(q), None),
        (None, None) => (None, None, None, None),
    };
    let results = [Some(stiffness), static_settlement, w_max, f_max, contact_time];
    if results.iter().flatten().any(|v| !v.is_finite()) {
        anyhow::bail!(
            "the Kerr model gives a non-finite result for these inputs (width, mass, speed or load too far apart)"
        );
    }
    if a.json {
        let j = serde_json::json!({
            "preset": p.name, "region": p.region, "soil_type": p.soil_type,
            "c": params.c, "k": params.k, "G": params.g,
            "reading": "c = k1, k = k2 (kN/m3 -> x 1e3 N/m3), G (kN/m -> x 1e3 N/m); plane strain, per metre of strip",
            "width": width, "mass": a.mass, "speed": a.speed, "load": a.load, "gravity": g,
            "stiffness": stiffness, "static_settlement": static_settlement,
            "w_max": w_max, "f_max": f_max, "contact_time": contact_time,
        });
        tanah::outln!("{}", serde_json::to_string_pretty(&j)?);
        return Ok(true);
    }
    tanah::outln!(
        "{} ({} / {}), Kerr model of a rigid strip, plane strain, per metre of strip",
        p.name,
        p.region,
        p.soil_type
    );
    tanah::outln!(
        "  c = {:.4e} N/m3 (k1 = {} read as kN/m3), k = {:.4e} N/m3 (k2 = {} read as kN/m3), G = {:.4e} N/m ({} read as kN/m)",
        params.c,
        p.raw.k1_n_per_m2,
        params.k,
        p.raw.k2_n_per_m2,
        params.g,
        p.raw.g_kn_per_m2
    );
    tanah::outln!("  width B = {} m: stiffness P/w0 = {stiffness:.4e} N/m per m of settlement (N/m2)", num(width));
    if let Some(i) = &impact {
        tanah::outln!(
            "  mass {} kg/m at {} m/s: static settlement {:.4e} m (m g/K), w_max {:.4e} m, F_max {:.4e} N/m \
             (mean pressure {:.4e} Pa), contact time {:.4e} s",
            num(i.mass),
            num(i.speed),
            i.static_settlement(),
            i.w_max(),
            i.f_max(),
            i.f_max() / width,
            i.contact_time()
        );
    } else if let Some(q) = a.load {
        tanah::outln!(
            "  load {} N/m: static settlement {:.4e} m (mean pressure {:.4e} Pa)",
            num(q),
            q / stiffness,
            q / width
        );
    }
    Ok(true)
}

/// `tanah kerr --fit CASE`.
fn kerr_fit(case: &OsStr, a: &KerrArgs) -> Result<bool> {
    let scene = load(case, &a.set)?;
    let table = match &scene.kerr {
        Some(_) => KerrParams::of_scene(&scene).map(|(p, _)| p),
        None => scene
            .materials
            .values()
            .find_map(|m| m.preset.as_deref())
            .map(|n| presets::find(n).map(|p| KerrParams::from_preset(&p)))
            .transpose()?,
    };
    let json = a.json;
    let r = with_threads(a.threads, || {
        tanah::kerr::fit::fit_case(&scene, table, |b, k| {
            if !json {
                tanah::errln!("  B = {b:.3} m: SPH P/w0 = {k:.4e} N/m2");
            }
        })
    })?
    .map_err(anyhow::Error::msg)?;
    if json {
        tanah::outln!("{}", serde_json::to_string_pretty(&r)?);
        return Ok(true);
    }
    tanah::outln!(
        "{}: elastic plate loadings (w0 = {:.2e} m, no gravity) at {} widths, {:.1} s",
        r.case,
        r.settlement,
        r.points.len(),
        r.wall_seconds
    );
    tanah::outln!("  {:>8} {:>12} {:>12} {:>12}", "B (m)", "SPH P/w0", "fitted", "table");
    for p in &r.points {
        let t = p.table.map_or("-".to_string(), |t| format!("{t:.4e}"));
        tanah::outln!("  {:>8.3} {:>12.4e} {:>12.4e} {:>12}", p.width, p.sph, p.fitted, t);
    }
    let f = r.fitted;
    tanah::outln!(
        "  fitted: c = {:.4e} N/m3, k = {:.4e} N/m3, G = {:.4e} N/m; RMS misfit {:.2} %",
        f.c,
        f.k,
        f.g,
        100.0 * r.residual
    );
    if let (Some(t), Some(res)) = (r.table, r.table_residual) {
        tanah::outln!(
            "  table:  c = {:.4e} N/m3, k = {:.4e} N/m3, G = {:.4e} N/m; RMS misfit {:.2} % (fitted/table: c {:.3}, k {:.3}, G {:.3})",
            t.c,
            t.k,
            t.g,
            100.0 * res,
            f.c / t.c,
            f.k / t.k,
            f.g / t.g
        );
    }
    Ok(true)
}

/// clap's help and version (stdout) written as every other output is (`console`: a full
/// device is exit code 2, a closed pipe is quiet); its usage errors go to stderr, exit code 2.
fn clap_output(e: &clap::Error) -> ExitCode {
    if e.use_stderr() {
        e.exit();
    }
    if let Err(io) = e.print().and_then(|()| std::io::Write::flush(&mut std::io::stdout())) {
        tanah::console::unwritable("stdout", &io);
    }
    ExitCode::SUCCESS
}

fn main() -> ExitCode {
    // SIGPIPE stays ignored (Rust's default): a closed output pipe is a write error that
    // `console` drops quietly, and the exit code stays the command's own
    if let Err(e) = tanah::solver::core::lanes::Isa::requested() {
        tanah::errln!("error: {e}");
        return ExitCode::from(2);
    }
    // no subcommand: the app with its defaults, as `tanah app` parses them
    let command = match Cli::try_parse().map(|c| c.command) {
        Ok(Some(c)) => c,
        Ok(None) => Cli::parse_from(["tanah", "app"]).command.expect("`tanah app` parses to the app command"),
        Err(e) => return clap_output(&e),
    };
    let result = match command {
        Command::App(a) => app(a),
        Command::Run { case: CaseArgs { case, out, until, threads, set }, max_particles, checkpoint_every } => {
            match max_particles {
                Some(0) => Err(anyhow::anyhow!("--max-particles 0: must be at least 1")),
                Some(n) => {
                    tanah::case::build::set_max_particles(n);
                    run(&case, out, until, threads, &set, checkpoint_every)
                }
                None => run(&case, out, until, threads, &set, checkpoint_every),
            }
        }
        Command::Resume { dir, until, threads } => resume(&dir, until, threads),
        Command::Stability(CaseArgs { case, out, until, threads, set }) => {
            check_range("--until", until, UNTIL, "a time in seconds").and_then(|_| {
                let name = std::path::Path::new(&case).file_stem().unwrap_or(&case).to_os_string();
                let out = out.unwrap_or_else(|| PathBuf::from("out/stability").join(name));
                with_threads(threads, || tanah::stability::run_stability(&case, &set, until, &out))
                    .and_then(|r| r.map(|_| true))
            })
        }
        Command::Cases => {
            for b in builtin::all() {
                tanah::outln!("{:<20} {}", b.name, builtin::description(b));
            }
            Ok(true)
        }
        Command::Presets => list_presets(),
        Command::Kerr(a) => kerr(a),
        Command::Validate { names, out, threads, set } => {
            with_threads(threads, || tanah::validate::run_validation(&names, &out, &set)).and_then(|r| r)
        }
        Command::Bench { out, precision: true, quick, cases, .. } => {
            tanah::precision::run_precision(&out, &cases, quick).map(|_| true)
        }
        Command::Bench { out, steps, passes, cases, .. } => {
            tanah::bench::run_bench(&out, steps, &cases, passes).map(|_| true)
        }
    };
    match result {
        Ok(true) => ExitCode::SUCCESS,
        Ok(false) => ExitCode::FAILURE,
        Err(e) => {
            tanah::errln!("error: {e:#}");
            ExitCode::from(2)
        }
    }
}
