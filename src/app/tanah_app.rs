//! `TanahApp`: the eframe application: layout, frame intake, the status bar and the
//! keyboard. Its state is split into what the lecturer edits ([`Edits`]), the particle view
//! ([`Picture`]) and the window's own (solver, messages, panels shown).

use super::dialogs::UiEvent;
use super::display::{Display, default_point_size, default_range};
use super::edits::Edits;
use super::fields::{Field, Visible};
use super::picture::Picture;
use super::renderer;
use super::solver_thread::{Command, Frame, RunState, SolverHandle, Status};
use super::view::{Clip, View};
use crate::case::Scene;
use eframe::egui::{self, Color32, Key, RichText};
use std::path::PathBuf;
use std::sync::mpsc::{Receiver, Sender, channel};
use std::time::{Duration, Instant};

/// What the product window starts with.
#[derive(Clone, Debug)]
pub struct Settings {
    /// Output folder [default: out/NAME].
    pub out: Option<PathBuf>,
    /// Solver threads [default: all cores].
    pub threads: Option<usize>,
    /// Start running at once.
    pub run: bool,
    /// Use native file dialogs where available (tests turn them off).
    pub dialogs: bool,
    /// Field to colour by at the start.
    pub field: Field,
    /// Start at the presentation scale (text and panels 1.5x).
    pub projector: bool,
    /// Start with stresses and pressures shown kernel-averaged.
    pub smooth: bool,
}

/// When the last frames were drawn (the last two seconds), for the frame rate shown.
#[derive(Debug, Default)]
struct FrameRate(std::collections::VecDeque<Instant>);

impl FrameRate {
    /// Frames drawn per second over the last two seconds (None before two frames).
    fn fps(&self) -> Option<f64> {
        let (first, last) = (self.0.front()?, self.0.back()?);
        let span = last.duration_since(*first).as_secs_f64();
        (self.0.len() >= 2 && span > 0.0).then(|| (self.0.len() - 1) as f64 / span)
    }

    fn stamp(&mut self, now: Instant) {
        self.0.push_back(now);
        while self.0.front().is_some_and(|t| now.duration_since(*t) > Duration::from_secs(2)) {
            self.0.pop_front();
        }
    }
}

/// The desktop app.
pub struct TanahApp {
    pub(super) solver: SolverHandle,
    /// The solver's status as of this frame.
    pub(super) status: Status,
    /// What the lecturer edits.
    pub(super) edits: Edits,
    /// The particle view.
    pub(super) picture: Picture,
    pub(super) settings: Settings,
    /// The presentation scale is on.
    projector: bool,
    /// The left control panels are shown (the projector hides them at first).
    pub(super) show_controls: bool,
    pub(super) log: Vec<String>,
    seen_message: u64,
    pub(super) events_tx: Sender<UiEvent>,
    events: Receiver<UiEvent>,
    frame_rate: FrameRate,
    last_request: Instant,
    /// A notice shown over the view for a few seconds (an edit that does nothing, the end of
    /// the run) and when it came.
    notice: Option<(String, Instant)>,
    /// The load plot's x and y ranges as last drawn.
    pub(super) load_plot_bounds: Option<([f64; 2], [f64; 2])>,
}

impl TanahApp {
    /// Starts the solver thread on the scene and sets up the renderer.
    pub fn new(cc: &eframe::CreationContext<'_>, settings: Settings, scene: Scene, source: String) -> Self {
        let gpu = renderer::init(cc.wgpu_render_state.as_ref());
        readable_text(&cc.egui_ctx);
        let ctx = cc.egui_ctx.clone();
        let solver = SolverHandle::start(scene.clone(), settings.threads, move || ctx.request_repaint());
        let display = Display {
            field: settings.field,
            map: None,
            range: default_range(settings.field),
            point_size: default_point_size(scene.dimension),
            // in 3D the walls enclose the soil and would hide it
            visible: Visible { walls: scene.dimension == 2, ..Visible::ALL },
            clip: Clip::default(),
            colour_walls: false,
            hold_range: true,
            exaggeration: 1.0,
            smooth: settings.smooth,
        };
        solver.send(Command::Display(display.spec()));
        if settings.run {
            solver.send(Command::Run);
        }
        let (events_tx, events) = channel();
        let threads = settings.threads.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
        let (edits, preset_error) = Edits::new(scene, source, threads);
        let mut app = TanahApp {
            status: solver.status(),
            solver,
            edits,
            picture: Picture::new(display, gpu),
            settings,
            projector: false,
            show_controls: true,
            log: Vec::new(),
            seen_message: 0,
            events_tx,
            events,
            frame_rate: FrameRate::default(),
            last_request: Instant::now() - FRAME_INTERVAL,
            load_plot_bounds: None,
            notice: None,
        };
        if let Some(e) = preset_error {
            app.say(e);
        }
        if app.settings.projector {
            app.set_projector(&cc.egui_ctx, true);
        }
        app
    }

    /// The solver thread (tests read its status).
    pub fn solver(&self) -> &SolverHandle {
        &self.solver
    }

    /// What is drawn and how.
    pub fn display(&self) -> &Display {
        &self.picture.display
    }

    /// What the run is doing before its plate starts ("settling under gravity until 0.10 s,
    /// then the plate moves"), None once it moves or without a plate.
    pub fn phase(&self) -> Option<String> {
        let plate = self.edits.scene.plate.as_ref()?;
        (self.status.time < plate.start).then(|| {
            let then = match plate.mode {
                crate::case::scene::PlateModeSpec::Impact => "then the block is released",
                _ => "then the plate moves",
            };
            format!("settling under gravity until {:.2} s, {then} (t = {:.3} s)", plate.start, self.status.time)
        })
    }

    /// Is the presentation scale on?
    pub fn projector(&self) -> bool {
        self.projector
    }

    /// The presentation scale: everything (text, legend, panels) 1.5x for a lecture hall.
    pub fn set_projector(&mut self, ctx: &egui::Context, on: bool) {
        self.projector = on;
        // the room sees the particles and the plots; the controls come back with their button
        self.show_controls = !on;
        ctx.set_zoom_factor(if on { PROJECTOR_ZOOM } else { 1.0 });
        // the view's size changes with the zoom: frame the particles anew
        self.picture.need_fit = true;
    }

    /// The notice shown over the view now (None when there is none or it is old).
    pub fn notice(&self) -> Option<&str> {
        self.notice.as_ref().filter(|(_, at)| at.elapsed() < NOTICE_TIME).map(|(m, _)| m.as_str())
    }

    /// Says `m` in the status bar and, for a few seconds, over the view.
    pub fn notify(&mut self, m: impl Into<String>) {
        let m = m.into();
        self.say(m.clone());
        self.notice = Some((m, Instant::now()));
    }

    /// Where things were drawn over the particle view last frame: (what, rectangle), the
    /// legend first (tests check that none overlaps another).
    pub fn overlays(&self) -> &[(&'static str, egui::Rect)] {
        &self.picture.overlays
    }

    /// The field the last frame from the solver carries.
    pub fn frame_field(&self) -> Option<Field> {
        self.picture.frame.as_ref().and_then(|f| f.field)
    }

    /// The load plot's x and y ranges as last drawn (None before it is drawn).
    pub fn load_plot_bounds(&self) -> Option<([f64; 2], [f64; 2])> {
        self.load_plot_bounds
    }

    /// The scene as edited.
    pub fn scene(&self) -> &Scene {
        &self.edits.scene
    }

    /// The latest frame received from the solver.
    pub fn frame(&self) -> Option<&Frame> {
        self.picture.frame.as_ref()
    }

    /// The current colour range.
    pub fn range(&self) -> (f32, f32) {
        self.picture.range
    }

    /// Messages shown to the user so far (newest last).
    pub fn messages(&self) -> &[String] {
        &self.log
    }

    /// Where the particle view was last drawn (screen points).
    pub fn view_rect(&self) -> Option<egui::Rect> {
        self.picture.view_rect
    }

    /// Why the last edit of a material was not applied, if it was not.
    pub fn material_error(&self, name: &str) -> Option<&str> {
        self.edits.material_errors.get(name).map(|s| s.as_str())
    }

    /// The field coloured by.
    pub fn display_field(&self) -> Field {
        self.picture.display.field
    }

    /// The kinds of particle drawn.
    pub fn visible(&self) -> Visible {
        self.picture.display.visible
    }

    /// Shows or hides water, soil and wall particles (what the Display panel's boxes do).
    pub fn set_visible(&mut self, visible: Visible) {
        self.picture.display.visible = visible;
        self.send_display();
    }

    /// Colours by another field (what the Display panel's menu does).
    pub fn set_field(&mut self, field: Field) {
        if self.picture.display.field != field {
            self.picture.display.range = default_range(field);
        }
        self.picture.display.field = field;
        self.send_display();
        self.rescale();
    }

    /// Sets the sprite size in particle spacings and the kernel-averaged stress display, and
    /// the 3D clipping plane (what the Display panel's controls do).
    pub fn set_drawing(&mut self, point_size: f32, smooth: bool, clip: Clip) {
        self.picture.display.point_size = point_size;
        self.picture.display.clip = clip;
        if self.picture.display.smooth != smooth {
            self.picture.display.smooth = smooth;
            self.send_display();
        }
    }

    /// Fits the colour range to the current frame (it then widens only, while held).
    pub fn rescale(&mut self) {
        self.picture.range_fresh = true;
        self.picture.update_range();
    }

    /// The colour range drawn (low, high).
    pub fn colour_range(&self) -> (f32, f32) {
        self.picture.range
    }

    /// The camera.
    pub fn view(&self) -> &View {
        &self.picture.view
    }

    /// True when the wgpu particle renderer is set up.
    pub fn has_renderer(&self) -> bool {
        self.picture.gpu
    }

    pub(super) fn say(&mut self, m: impl Into<String>) {
        let m = m.into();
        if self.log.len() > 200 {
            self.log.remove(0);
        }
        self.log.push(m);
    }

    /// Tells the solver what the frames must carry.
    pub(super) fn send_display(&self) {
        self.solver.send(Command::Display(self.picture.display.spec()));
    }

    /// Rebuilds the simulation from the edited scene (checked first).
    pub(super) fn reset(&mut self) {
        match self.edits.checked() {
            Ok(scene) => {
                self.solver.send(Command::Reset(Box::new(scene)));
                self.picture.need_fit = true;
            }
            Err(e) => self.say(format!("not reset: {e}")),
        }
    }

    /// Replaces the scene (a new case) and rebuilds.
    pub(super) fn load_scene(&mut self, scene: Scene, source: String) {
        self.edits.scene = scene;
        self.edits.source = source;
        self.reset();
    }

    pub(super) fn running(&self) -> bool {
        self.status.state == RunState::Running
    }

    pub(super) fn toggle_run(&mut self) {
        self.solver.send(if self.running() { Command::Pause } else { Command::Run });
    }

    /// The output folder: `--out`, or `out/NAME`.
    pub(super) fn out_dir(&self) -> PathBuf {
        self.settings.out.clone().unwrap_or_else(|| PathBuf::from("out").join(&self.edits.scene.name))
    }

    fn intake(&mut self) {
        self.status = self.solver.status();
        if self.status.message_id != self.seen_message {
            self.seen_message = self.status.message_id;
            if let Some(m) = self.status.message.clone() {
                // the run stopped by itself: say so over the view, not only in the status bar
                if m.starts_with("reached") || m.starts_with("the plate reached") {
                    self.notify(m);
                } else {
                    self.say(m);
                }
            }
        }
        while let Ok(ev) = self.events.try_recv() {
            match ev {
                UiEvent::Opened(Some(path)) => {
                    let p = path.to_string_lossy().into_owned();
                    match crate::case::load(&p, &[]) {
                        Ok(scene) => {
                            self.say(format!("opened {p}"));
                            self.load_scene(scene, p);
                        }
                        Err(e) => self.say(format!("cannot open: {e}")),
                    }
                }
                UiEvent::Opened(None) => {}
                UiEvent::Screenshot(Ok(p)) => {
                    self.say(format!("screenshot saved to {}", super::display::full_path(&p)))
                }
                UiEvent::Screenshot(Err(e)) => self.say(format!("screenshot not saved: {e}")),
            }
        }
        if let Some(f) = self.solver.take_frame() {
            if self.picture.frame.as_ref().is_none_or(|old| old.generation != f.generation) {
                self.picture.need_fit = true;
                self.picture.range_fresh = true;
                self.picture.view.dim = f.dim;
                // a new case may not have the field shown (plastic strain of water, ...)
                if !self.picture.display.field.available(self.status.kinds) && self.status.generation == f.generation {
                    self.set_field(Field::Pressure);
                }
            }
            if let Some(old) = self.picture.frame.replace(f) {
                self.solver.recycle(old);
            }
            self.picture.update_range();
            self.picture.resort = true;
        }
    }

    /// Fits the view to the particles at the next frame.
    pub(super) fn request_fit(&mut self) {
        self.picture.need_fit = true;
    }

    fn keyboard(&mut self, ctx: &egui::Context) {
        if ctx.egui_wants_keyboard_input() {
            return;
        }
        let (space, s, r, f) = ctx.input(|i| {
            (i.key_pressed(Key::Space), i.key_pressed(Key::S), i.key_pressed(Key::R), i.key_pressed(Key::F))
        });
        if ctx.input(|i| i.key_pressed(Key::P)) {
            self.set_projector(ctx, !self.projector);
        }
        if space {
            self.toggle_run();
        }
        if s {
            self.solver.send(Command::Step);
        }
        if r {
            self.reset();
        }
        if f {
            self.request_fit();
        }
    }

    /// Two lines that never grow: the run's numbers, then the last message (or warning),
    /// cut at the window's edge (the Messages panel and the tooltip keep them whole).
    fn status_bar(&mut self, ui: &mut egui::Ui) {
        let s = &self.status;
        ui.horizontal(|ui| {
            ui.label(format!("t = {:.5} s", s.time));
            ui.separator();
            ui.label(format!("step {}", s.step));
            ui.separator();
            ui.label(format!("dt = {:.3e} s", s.dt));
            ui.separator();
            ui.label(format!("solver {:.0} steps/s", s.steps_per_second));
            ui.separator();
            ui.label(format!("{} particles ({} free)", s.particles, s.free_particles));
            ui.separator();
            let colour = match s.state {
                RunState::Running => Color32::LIGHT_GREEN,
                RunState::Diverged(_) | RunState::Failed(_) => Color32::LIGHT_RED,
                _ => ui.visuals().text_color(),
            };
            ui.label(RichText::new(s.state.label()).color(colour).strong());
            if let Some(dir) = &s.recording {
                ui.separator();
                ui.label(RichText::new(format!("recording into {}", dir.display())).color(Color32::LIGHT_RED));
            }
            if !s.warnings.is_empty() {
                ui.separator();
                let n = s.warnings.len();
                let text = if n == 1 { "1 warning".to_string() } else { format!("{n} warnings") };
                ui.label(RichText::new(text).color(Color32::ORANGE).strong()).on_hover_text(s.warnings.join("\n"));
            }
            ui.separator();
            // what the window really draws, not the UI's own CPU time per frame
            if let Some(fps) = self.frame_rate.fps() {
                ui.label(format!("{fps:.1} frames/s drawn"));
            }
        });
        let warning = s.warnings.last().filter(|_| self.log.is_empty());
        let (text, colour) = match (self.log.last(), warning) {
            (Some(m), _) => (m.clone(), ui.visuals().text_color()),
            (None, Some(w)) => (w.clone(), Color32::ORANGE),
            (None, None) => (String::new(), ui.visuals().text_color()),
        };
        let last = s.warnings.last().map_or(String::new(), |w| format!("\nlast warning: {w}"));
        ui.add(egui::Label::new(RichText::new(text.clone()).color(colour)).truncate())
            .on_hover_text(format!("{text}{last}"));
    }
}

/// Text a room can read without the Projector: body 16 points, small 14, headings 20.
fn readable_text(ctx: &egui::Context) {
    use egui::{FontFamily, FontId, TextStyle};
    ctx.all_styles_mut(|style| {
        style.text_styles = [
            (TextStyle::Small, FontId::new(14.0, FontFamily::Proportional)),
            (TextStyle::Body, FontId::new(16.0, FontFamily::Proportional)),
            (TextStyle::Button, FontId::new(16.0, FontFamily::Proportional)),
            (TextStyle::Monospace, FontId::new(15.0, FontFamily::Monospace)),
            (TextStyle::Heading, FontId::new(20.0, FontFamily::Proportional)),
        ]
        .into();
    });
}

impl eframe::App for TanahApp {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        self.frame_rate.stamp(Instant::now());
        let ctx = ui.ctx().clone();
        self.intake();
        self.keyboard(&ctx);
        egui::Panel::top("toolbar").show(ui, |ui| self.toolbar(ui));
        egui::Panel::bottom("status").show(ui, |ui| self.status_bar(ui));
        if self.show_controls {
            egui::Panel::left("controls").resizable(true).default_size(330.0).show(ui, |ui| {
                egui::ScrollArea::vertical().show(ui, |ui| self.side_panels(ui));
            });
        }
        egui::Panel::right("plots").resizable(true).default_size(360.0).show(ui, |ui| self.plots(ui));
        let mut banners: Vec<(String, Color32)> =
            self.phase().map(|p| (p, Color32::from_rgb(255, 214, 102))).into_iter().collect();
        if let Some(n) = self.notice() {
            banners.push((n.to_string(), Color32::WHITE));
        }
        egui::CentralPanel::default().show(ui, |ui| self.picture.show(ui, &banners, &self.status));
        // Ask for a new frame at most every 1/60 s: the solver wakes the UI when it has one, so
        // the view redraws at display rate or at the solver's step rate, whichever is lower
        // (a big scene at 4 steps/s costs 4 UI frames per second, not 60).
        let since = self.last_request.elapsed();
        if since >= FRAME_INTERVAL {
            self.solver.request_frame();
            self.last_request = Instant::now();
        } else {
            ctx.request_repaint_after(FRAME_INTERVAL - since);
        }
        if self.running() {
            // the status bar and plots move on even while a long step runs
            ctx.request_repaint_after(Duration::from_millis(250));
        }
    }
}

/// How long a notice stays over the view.
const NOTICE_TIME: Duration = Duration::from_secs(10);

/// The presentation scale's zoom factor.
pub const PROJECTOR_ZOOM: f32 = 1.5;

/// Shortest time between two frames asked of the solver (60 Hz).
const FRAME_INTERVAL: Duration = Duration::from_micros(16_667);
