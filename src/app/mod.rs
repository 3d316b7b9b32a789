//! The desktop app: a solver thread steps the simulation at full speed while the UI draws
//! the particles with wgpu, edits the scene's parameters live, plots and saves output.
//!
//! The solver library (`solver`, `case`, `output`) does not depend on this module; the app
//! drives the same `Simulation` through `Simulation::apply(Change)` and rebuilds it from the
//! edited `Scene` on reset.

pub mod colormap;
mod dialogs;
pub mod fields;
mod panels;
pub mod plots;
pub mod renderer;
pub mod solver_thread;
mod tanah_app;
pub mod view;

pub use dialogs::write_png;
pub use tanah_app::{Display, RangeMode, TanahApp, data_range, default_point_size};

use crate::case::load::{CaseSource, load_scene};
use crate::case::{Scene, build, builtin, load};
use anyhow::{Context, Result};
use std::path::PathBuf;
use std::time::Instant;

/// The built-in cases the app opens with no case given, best first.
pub const DEMO_CASES: [&str; 3] = ["plate_load", "column_collapse", "dam_break"];

/// The case the app opens with by default: the first of [`DEMO_CASES`] that is built in.
pub fn default_case() -> &'static str {
    DEMO_CASES.iter().copied().find(|c| builtin::get(c).is_some()).unwrap_or("dam_break")
}

/// How the app is started.
#[derive(Clone, Debug)]
pub struct AppOptions {
    /// A case file or built-in name.
    pub case: String,
    /// `--set KEY=VALUE` overrides.
    pub overrides: Vec<String>,
    /// Output folder [default: out/NAME].
    pub out: Option<PathBuf>,
    /// Solver threads [default: all cores].
    pub threads: Option<usize>,
    /// Start running at once.
    pub run: bool,
    /// Take a screenshot to this PNG once particles are drawn, then close.
    pub screenshot: Option<PathBuf>,
    /// Seconds after start before that screenshot.
    pub screenshot_delay: f64,
    /// Close after this many seconds.
    pub exit_after: Option<f64>,
    /// Measure: that many seconds headless, then as long with the app open; print both.
    pub measure: Option<f64>,
    /// Use native file dialogs where available (tests turn them off).
    pub dialogs: bool,
    /// Window size in points.
    pub size: [f32; 2],
    /// Field to colour by at the start.
    pub field: fields::Field,
    /// Start at the presentation scale (text and panels 1.5x).
    pub projector: bool,
    /// Start with stresses and pressures shown kernel-averaged.
    pub smooth: bool,
}

/// What `tanah` with no case opens: the default case made quick enough for a lecture hall on
/// a small laptop (the plate moves within about 15 s of pressing Run with software rendering
/// on two cores: coarser, dx = 0.1 instead of 0.08, and a 0.2 s gravity settling instead of
/// 0.3 s). `tanah app plate_load` opens the case as written; `--set` values come after these.
pub const DEMO_OVERRIDES: [&str; 3] = ["solver.dx=0.1", "plate.start=0.2", "damping.soil.until=0.2"];

impl Default for AppOptions {
    fn default() -> Self {
        AppOptions {
            case: default_case().to_string(),
            overrides: Vec::new(),
            out: None,
            threads: None,
            run: false,
            screenshot: None,
            screenshot_delay: 2.0,
            exit_after: None,
            measure: None,
            dialogs: true,
            size: [1400.0, 850.0],
            field: fields::Field::Pressure,
            projector: false,
            smooth: false,
        }
    }
}

/// Validates an edited scene with every check of the case loader (via its TOML text), so
/// that a bad value is reported with its key path instead of failing in the build.
pub fn checked_scene(scene: &Scene) -> Result<Scene, String> {
    let text = toml::to_string(scene).map_err(|e| format!("cannot write the scene as TOML: {e}"))?;
    let src = CaseSource { file: format!("(edited) {}", scene.name), text };
    let mut checked = load_scene(&src, &[]).map_err(|e| e.to_string())?;
    // still the case file it came from (for the builder's messages)
    checked.file = scene.file.clone();
    crate::case::build::check_spacing(&checked)?;
    Ok(checked)
}

/// Steps the scene headless for `secs` seconds: steps per second.
fn measure_headless(scene: &Scene, secs: f64, threads: Option<usize>) -> Result<(f64, usize)> {
    let mut sim = build(scene).map_err(|e| anyhow::anyhow!(scene.refusal(&e)))?;
    crate::runner::with_threads(threads, || {
        crate::with_sim!(&mut sim, s => {
            let start = Instant::now();
            let mut steps = 0u64;
            while start.elapsed().as_secs_f64() < secs {
                s.step().map_err(|d| anyhow::anyhow!("{d}"))?;
                steps += 1;
            }
            Ok((steps as f64 / start.elapsed().as_secs_f64(), s.particles.len()))
        })
    })?
}

/// Opens the app window (blocks until it is closed).
pub fn run(mut opts: AppOptions) -> Result<()> {
    let scene = load(&opts.case, &opts.overrides)?;
    let source = crate::case::find_case(&opts.case).map(|s| s.file).unwrap_or_else(|_| opts.case.clone());
    if let Some(secs) = opts.measure {
        let (rate, n) = measure_headless(&scene, secs, opts.threads)?;
        println!("headless: {n} particles, {rate:.1} steps/s ({:.3e} particle-steps/s)", rate * n as f64);
        opts.run = true;
    }
    let native = eframe::NativeOptions {
        viewport: eframe::egui::ViewportBuilder::default()
            .with_title(format!("tanah — {}", scene.name))
            .with_inner_size(opts.size),
        renderer: eframe::Renderer::Wgpu,
        ..Default::default()
    };
    eframe::run_native(
        "tanah",
        native,
        Box::new(move |cc| Ok(Box::new(TanahApp::new(cc, opts, scene, source)) as Box<dyn eframe::App>)),
    )
    .map_err(|e| anyhow::anyhow!("{e}"))
    .context("the app window could not be opened (no display? `tanah run CASE` runs headless)")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_built_in_case_survives_the_edit_check_unchanged() {
        for b in builtin::all() {
            let scene = load(b.name, &[]).unwrap();
            let checked = checked_scene(&scene).unwrap_or_else(|e| panic!("{}: {e}", b.name));
            assert_eq!(checked, scene, "{}", b.name);
        }
    }

    #[test]
    fn an_edited_value_out_of_range_is_named() {
        let mut scene = load("column_collapse", &[]).unwrap();
        scene.materials.get_mut("bars").unwrap().friction_angle = Some(95.0);
        let e = checked_scene(&scene).unwrap_err();
        assert!(e.contains("materials.bars.friction_angle") && e.contains("[0, 89]"), "{e}");
        let mut scene = load("column_collapse", &[]).unwrap();
        scene.solver.dx = 0.003;
        let e = checked_scene(&scene).unwrap_err();
        assert!(e.contains("whole multiples of dx"), "{e}");
    }

    #[test]
    fn the_default_case_is_built_in() {
        assert!(builtin::get(default_case()).is_some());
    }
}
