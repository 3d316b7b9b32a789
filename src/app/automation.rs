//! Scripted runs of the app (`--screenshot`, `--exit-after`, `--measure`): a wrapper around
//! the product app that takes the screenshot once particles are drawn, closes the window on
//! time and reports the UI's frame cost and the solver's rate with the window open.

use super::dialogs;
use super::tanah_app::TanahApp;
use eframe::egui;
use std::path::PathBuf;
use std::time::{Duration, Instant};

/// What a scripted run does.
#[derive(Clone, Debug, Default)]
pub struct Script {
    /// Take a screenshot to this PNG once particles are drawn, then close.
    pub screenshot: Option<PathBuf>,
    /// Seconds after start before that screenshot.
    pub screenshot_delay: f64,
    /// Close after this many seconds.
    pub exit_after: Option<f64>,
    /// Measure the app for that many seconds (after two seconds of warming up), then close.
    pub measure: Option<f64>,
}

impl Script {
    /// Is there anything to do?
    pub fn is_some(&self) -> bool {
        self.screenshot.is_some() || self.exit_after.is_some() || self.measure.is_some()
    }
}

/// CPU time of the UI's frames, for the `--measure` report.
#[derive(Debug, Default)]
struct FrameCost {
    /// CPU time of each `ui()` call (s), the last few hundred.
    ui: Vec<f64>,
    /// eframe's CPU time of whole frames (ui + tessellation + paint submission), when known.
    frame: Vec<f64>,
    /// Frames drawn.
    frames: u64,
    /// Measurement window: (start instant, solver step at start).
    window: Option<(Instant, u64)>,
}

fn push(v: &mut Vec<f64>, x: f64) {
    if v.len() >= 600 {
        v.remove(0);
    }
    v.push(x);
}

/// The product app driven by a [`Script`].
pub struct Scripted {
    app: TanahApp,
    script: Script,
    started: Instant,
    screenshot_requested: bool,
    cost: FrameCost,
}

impl Scripted {
    /// Wraps `app`; the script's clock starts now.
    pub fn new(app: TanahApp, script: Script) -> Self {
        Scripted { app, script, started: Instant::now(), screenshot_requested: false, cost: FrameCost::default() }
    }

    /// Starts the measurement, takes the screenshot and closes the window when they are due.
    fn act(&mut self, ctx: &egui::Context) {
        let age = self.started.elapsed().as_secs_f64();
        if let Some(secs) = self.script.measure
            && self.cost.window.is_none()
            && age > 2.0
        {
            self.cost.window = Some((Instant::now(), self.app.status.step));
            self.cost.ui.clear();
            self.cost.frame.clear();
            self.cost.frames = 0;
            self.script.exit_after = Some(age + secs);
        }
        if let Some(path) = self.script.screenshot.clone()
            && !self.screenshot_requested
            && age > self.script.screenshot_delay
            && self.app.frame().is_some_and(|f| !f.points.is_empty())
        {
            self.screenshot_requested = true;
            // close after it unless the run is timed
            dialogs::screenshot(ctx, path, self.app.events_tx.clone(), self.script.exit_after.is_none());
        }
        if let Some(t) = self.script.exit_after
            && age > t
        {
            ctx.send_viewport_cmd(egui::ViewportCommand::Close);
        }
    }

    /// The `--measure` report: UI frame cost and solver throughput with the app open.
    pub fn measurement(&self) -> Option<String> {
        let (start, step0) = self.cost.window?;
        let secs = start.elapsed().as_secs_f64();
        let steps = self.app.status.step.saturating_sub(step0);
        let stats = |v: &[f64]| {
            let mut s = v.to_vec();
            s.sort_by(f64::total_cmp);
            let mean = s.iter().sum::<f64>() / s.len().max(1) as f64;
            let p95 = s.get((s.len() as f64 * 0.95) as usize).copied().unwrap_or(0.0);
            (mean * 1e3, p95 * 1e3)
        };
        let (ui_mean, ui_p95) = stats(&self.cost.ui);
        let (fr_mean, fr_p95) = stats(&self.cost.frame);
        Some(format!(
            "app: {} particles shown, {} frames in {secs:.1} s ({:.1} fps); ui() CPU {ui_mean:.2} ms mean, {ui_p95:.2} ms p95; \
             eframe frame CPU {fr_mean:.2} ms mean, {fr_p95:.2} ms p95; solver {:.1} steps/s with the app open",
            self.app.frame().map_or(0, |f| f.points.len()),
            self.cost.frames,
            self.cost.frames as f64 / secs,
            steps as f64 / secs
        ))
    }
}

impl eframe::App for Scripted {
    fn ui(&mut self, ui: &mut egui::Ui, frame: &mut eframe::Frame) {
        let t0 = Instant::now();
        if let Some(cpu) = frame.info().cpu_usage {
            push(&mut self.cost.frame, cpu as f64);
        }
        self.app.ui(ui, frame);
        let ctx = ui.ctx().clone();
        self.act(&ctx);
        if self.script.screenshot.is_some() || self.script.exit_after.is_some() {
            // the clock of the script goes on while the solver is paused
            ctx.request_repaint_after(Duration::from_millis(250));
        }
        self.cost.frames += 1;
        push(&mut self.cost.ui, t0.elapsed().as_secs_f64());
    }

    fn on_exit(&mut self) {
        if let Some(m) = self.measurement() {
            crate::outln!("{m}");
        }
    }
}
