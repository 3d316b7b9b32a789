//! Starting the app: the options of `tanah app`, the demo case and its quick settings, the
//! optional headless measurement before the window, and the window itself (the product app,
//! wrapped in the automation when a screenshot, a timed close or a measurement is asked for).

use super::automation::{Script, Scripted};
use super::fields;
use super::tanah_app::{Settings, TanahApp};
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
    /// Window size in points (None: the window fills the screen).
    pub size: Option<[f32; 2]>,
    /// Field to colour by at the start.
    pub field: fields::Field,
    /// Start at the presentation scale (text and panels 1.5x).
    pub projector: bool,
    /// Start with stresses and pressures shown kernel-averaged.
    pub smooth: bool,
}

/// What `tanah` with no case opens: the default case made quick enough for a lecture hall on
/// a small laptop (the plate moves about 5 s after launch with software rendering on two
/// cores: coarser, dx = 0.1 instead of 0.08, and 0.1 s of gravity settling from the K0 start
/// instead of 0.3 s, which changes the load-settlement curve by less than 0.1 %).
/// `tanah app plate_load` opens the case as written; `--set` values come after these.
pub const DEMO_OVERRIDES: [&str; 3] = ["solver.dx=0.1", "plate.start=0.1", "damping.soil.until=0.1"];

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
            size: None,
            field: fields::Field::Pressure,
            projector: false,
            smooth: false,
        }
    }
}

impl AppOptions {
    /// What the product window starts with.
    pub fn settings(&self) -> Settings {
        Settings {
            out: self.out.clone(),
            threads: self.threads,
            run: self.run,
            dialogs: self.dialogs,
            field: self.field,
            projector: self.projector,
            smooth: self.smooth,
        }
    }

    /// The scripted actions asked for (screenshot, timed close, measurement).
    pub fn script(&self) -> Script {
        Script {
            screenshot: self.screenshot.clone(),
            screenshot_delay: self.screenshot_delay,
            exit_after: self.exit_after,
            measure: self.measure,
        }
    }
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
        crate::outln!("headless: {n} particles, {rate:.1} steps/s ({:.3e} particle-steps/s)", rate * n as f64);
        opts.run = true;
    }
    // no --size: the window fills the screen (1400x850 is what it returns to)
    let maximized = opts.size.is_none();
    let native = eframe::NativeOptions {
        viewport: eframe::egui::ViewportBuilder::default()
            .with_title(format!("tanah — {}", scene.name))
            .with_inner_size(opts.size.unwrap_or([1400.0, 850.0]))
            .with_maximized(maximized),
        renderer: eframe::Renderer::Wgpu,
        ..Default::default()
    };
    eframe::run_native(
        "tanah",
        native,
        Box::new(move |cc| {
            let script = opts.script();
            let app = TanahApp::new(cc, opts.settings(), scene, source);
            Ok(if script.is_some() {
                Box::new(Scripted::new(app, script))
            } else {
                Box::new(app) as Box<dyn eframe::App>
            })
        }),
    )
    .map_err(|e| anyhow::anyhow!("{e}"))
    .context("the app window could not be opened (no display? `tanah run CASE` runs headless)")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_case_is_built_in() {
        assert!(builtin::get(default_case()).is_some());
    }
}
