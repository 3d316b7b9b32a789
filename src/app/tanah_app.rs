//! `TanahApp`: the eframe application: layout, frame intake, the particle view with its
//! legend, the status bar and the keyboard.

use super::colormap::ColorMap;
use super::fields::{DisplaySpec, Field, FieldClass, NO_VALUE, Visible};
use super::renderer::{self, ParticleCallback};
use super::solver_thread::{Command, Frame, RunState, SolverHandle, Status};
use super::view::{Clip, View, bounds, floor_grid};
use super::{AppOptions, dialogs};
use crate::case::Scene;
use eframe::egui::{self, Color32, Key, RichText, Sense, Vec2};
use eframe::egui_wgpu;
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::mpsc::{Receiver, Sender, channel};
use std::time::{Duration, Instant};

/// How the colour range follows the data.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum RangeMode {
    /// Minimum to maximum of the shown particles (symmetric about zero for signed fields).
    Auto,
    /// Clip the lowest and highest `p` percent.
    Percentile(f32),
    /// Fixed limits.
    Fixed(f32, f32),
}

/// What is drawn and how.
#[derive(Clone, Debug, PartialEq)]
pub struct Display {
    /// Field to colour by.
    pub field: Field,
    /// Colour map; None picks one for the field.
    pub map: Option<ColorMap>,
    /// Range mode.
    pub range: RangeMode,
    /// Sprite diameter in particle spacings.
    pub point_size: f32,
    /// The kinds of particle drawn (water, soil, walls).
    pub visible: Visible,
    /// 3D clipping plane.
    pub clip: Clip,
    /// Walls and the plate take the field's colour (else a neutral grey).
    pub colour_walls: bool,
    /// The colour range only widens while the run goes on (Rescale fits it anew).
    pub hold_range: bool,
    /// Deformation drawn f times its size (positions at x0 + f u), for small settlements.
    pub exaggeration: f32,
    /// Stresses and pressures kernel-averaged for display (the particle-scale checkerboard
    /// hidden).
    pub smooth: bool,
}

/// The sprite size a view starts with, in particle spacings. 2D: squares of 1.45 dx, which
/// cover a lattice sheared or opened by up to 45 % without black cracks between particles (a
/// lattice needs 1, a disc would need sqrt 2); 3D: shaded spheres slightly larger than dx.
pub fn default_point_size(dim: usize) -> f32 {
    if dim == 2 { 1.45 } else { 1.15 }
}

/// The range mode a field starts with: percentiles for stresses and plastic strain (a few
/// plate-corner or toe particles would set the ends), 0 ... 1 for the yield ratio (1 is
/// yielding, drawn in the marker colour), min ... max otherwise.
pub fn default_range(field: Field) -> RangeMode {
    match field {
        Field::YieldRatio => RangeMode::Fixed(0.0, 1.0),
        f if f.unit() == "Pa" || f == Field::PlasticStrain => RangeMode::Percentile(2.0),
        _ => RangeMode::Auto,
    }
}

impl Display {
    /// What the solver's frames must carry.
    pub fn spec(&self) -> DisplaySpec {
        DisplaySpec {
            field: self.field,
            visible: self.visible,
            colour_walls: self.colour_walls,
            exaggeration: self.exaggeration,
            smooth: self.smooth,
        }
    }

    /// The colour map in use.
    pub fn colormap(&self) -> ColorMap {
        self.map.unwrap_or(match self.field.class() {
            FieldClass::Magnitude => ColorMap::Viridis,
            FieldClass::Signed => ColorMap::CoolWarm,
            FieldClass::Category => ColorMap::Categorical,
        })
    }
}

/// Results of worker threads (file dialogs, screenshots) for the UI.
pub(super) enum UiEvent {
    /// A case file was picked (None: cancelled).
    Opened(Option<PathBuf>),
    /// A screenshot was written (or failed).
    Screenshot(Result<PathBuf, String>),
}

/// Wall-clock figures of the UI's own work, for the status bar and `--measure`.
#[derive(Debug, Default)]
pub(super) struct Timing {
    /// CPU time of each `ui()` call (s), the last few hundred.
    pub ui: Vec<f64>,
    /// eframe's CPU time of whole frames (ui + tessellation + paint submission), when known.
    pub frame: Vec<f64>,
    /// Frames drawn.
    pub frames: u64,
    /// Measurement window: (start instant, solver step at start).
    pub window: Option<(Instant, u64)>,
    /// When the last frames were drawn (the last two seconds), for the frame rate shown.
    pub stamps: std::collections::VecDeque<Instant>,
}

impl Timing {
    /// Frames drawn per second over the last two seconds (None before two frames).
    pub fn fps(&self) -> Option<f64> {
        let (first, last) = (self.stamps.front()?, self.stamps.back()?);
        let span = last.duration_since(*first).as_secs_f64();
        (self.stamps.len() >= 2 && span > 0.0).then(|| (self.stamps.len() - 1) as f64 / span)
    }

    fn stamp(&mut self, now: Instant) {
        self.stamps.push_back(now);
        while self.stamps.front().is_some_and(|t| now.duration_since(*t) > Duration::from_secs(2)) {
            self.stamps.pop_front();
        }
    }

    fn push(v: &mut Vec<f64>, x: f64) {
        if v.len() >= 600 {
            v.remove(0);
        }
        v.push(x);
    }
}

/// The desktop app.
pub struct TanahApp {
    pub(super) solver: SolverHandle,
    /// The scene as edited in the panels.
    pub(super) scene: Scene,
    /// Where the scene came from (file or `cases/NAME.toml`).
    pub(super) source: String,
    /// An edit waits for a reset (geometry, resolution, kernel, density).
    pub(super) reset_pending: bool,
    pub(super) opts: AppOptions,
    pub(super) display: Display,
    pub(super) view: View,
    need_fit: bool,
    frame: Option<Frame>,
    draw: Arc<Vec<[f32; 4]>>,
    draw_version: u64,
    resort: bool,
    pub(super) range: (f32, f32),
    /// The next frame sets the colour range afresh (field, mode or scene changed, Rescale).
    range_fresh: bool,
    /// The presentation scale is on.
    projector: bool,
    /// The left control panels are shown (the projector hides them at first).
    pub(super) show_controls: bool,
    gpu: bool,
    pub(super) status: Status,
    /// Per material name: why the last edit was not applied.
    pub(super) material_errors: std::collections::BTreeMap<String, String>,
    /// Per material name: the spec last sent to the solver (a refused edit reverts to it).
    pub(super) applied_specs: std::collections::BTreeMap<String, crate::case::scene::MaterialSpec>,
    pub(super) log: Vec<String>,
    seen_message: u64,
    pub(super) events_tx: Sender<UiEvent>,
    events: Receiver<UiEvent>,
    pub(super) timing: Timing,
    started: Instant,
    screenshot_requested: bool,
    pub(super) threads: usize,
    view_rect: Option<egui::Rect>,
    last_request: Instant,
    /// The soil presets (empty if the embedded file were broken; the message says so).
    pub(super) presets: Vec<crate::case::presets::Preset>,
}

impl TanahApp {
    /// Starts the solver thread on the options' case and sets up the renderer.
    pub fn new(cc: &eframe::CreationContext<'_>, opts: AppOptions, scene: Scene, source: String) -> Self {
        let gpu = renderer::init(cc.wgpu_render_state.as_ref());
        let ctx = cc.egui_ctx.clone();
        let solver = SolverHandle::start(scene.clone(), opts.threads, move || ctx.request_repaint());
        let display = Display {
            field: opts.field,
            map: None,
            range: default_range(opts.field),
            point_size: default_point_size(scene.dimension),
            // in 3D the walls enclose the soil and would hide it
            visible: Visible { walls: scene.dimension == 2, ..Visible::ALL },
            clip: Clip::default(),
            colour_walls: false,
            hold_range: true,
            exaggeration: 1.0,
            smooth: opts.smooth,
        };
        solver.send(Command::Display(display.spec()));
        if opts.run {
            solver.send(Command::Run);
        }
        let (events_tx, events) = channel();
        let (presets, preset_error) = match crate::case::presets::presets() {
            Ok(p) => (p, None),
            Err(e) => (Vec::new(), Some(e.to_string())),
        };
        let threads = opts.threads.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
        let mut app = TanahApp {
            status: solver.status(),
            solver,
            scene,
            source,
            reset_pending: false,
            opts,
            display,
            view: View::default(),
            need_fit: true,
            frame: None,
            draw: Arc::new(Vec::new()),
            draw_version: 0,
            resort: false,
            range: (0.0, 1.0),
            range_fresh: true,
            projector: false,
            show_controls: true,
            gpu,
            material_errors: Default::default(),
            applied_specs: Default::default(),
            log: Vec::new(),
            seen_message: 0,
            events_tx,
            events,
            timing: Timing::default(),
            started: Instant::now(),
            screenshot_requested: false,
            threads,
            view_rect: None,
            last_request: Instant::now() - FRAME_INTERVAL,
            presets,
        };
        if let Some(e) = preset_error {
            app.say(e);
        }
        app.applied_specs = app.scene.materials.clone();
        if app.opts.projector {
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
        &self.display
    }

    /// What the run is doing before its plate starts ("settling under gravity until 0.20 s,
    /// then the plate moves"), None once it moves or without a plate.
    pub fn phase(&self) -> Option<String> {
        let plate = self.scene.plate.as_ref()?;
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
    }

    /// The field the last frame from the solver carries.
    pub fn frame_field(&self) -> Option<Field> {
        self.frame.as_ref().and_then(|f| f.field)
    }

    /// The scene as edited.
    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    /// The latest frame received from the solver.
    pub fn frame(&self) -> Option<&Frame> {
        self.frame.as_ref()
    }

    /// The current colour range.
    pub fn range(&self) -> (f32, f32) {
        self.range
    }

    /// Messages shown to the user so far (newest last).
    pub fn messages(&self) -> &[String] {
        &self.log
    }

    /// Where the particle view was last drawn (screen points).
    pub fn view_rect(&self) -> Option<egui::Rect> {
        self.view_rect
    }

    /// Why the last edit of a material was not applied, if it was not.
    pub fn material_error(&self, name: &str) -> Option<&str> {
        self.material_errors.get(name).map(|s| s.as_str())
    }

    /// The field coloured by.
    pub fn display_field(&self) -> Field {
        self.display.field
    }

    /// The kinds of particle drawn.
    pub fn visible(&self) -> Visible {
        self.display.visible
    }

    /// Shows or hides water, soil and wall particles (what the Display panel's boxes do).
    pub fn set_visible(&mut self, visible: Visible) {
        self.display.visible = visible;
        self.send_display();
    }

    /// Colours by another field (what the Display panel's menu does).
    pub fn set_field(&mut self, field: Field) {
        if self.display.field != field {
            self.display.range = default_range(field);
        }
        self.display.field = field;
        self.send_display();
        self.rescale();
    }

    /// Sets the sprite size in particle spacings and the kernel-averaged stress display, and
    /// the 3D clipping plane (what the Display panel's controls do).
    pub fn set_drawing(&mut self, point_size: f32, smooth: bool, clip: Clip) {
        self.display.point_size = point_size;
        self.display.clip = clip;
        if self.display.smooth != smooth {
            self.display.smooth = smooth;
            self.send_display();
        }
    }

    /// Fits the colour range to the current frame (it then widens only, while held).
    pub fn rescale(&mut self) {
        self.range_fresh = true;
        self.update_range();
    }

    /// The colour range drawn (low, high).
    pub fn colour_range(&self) -> (f32, f32) {
        self.range
    }

    /// The camera.
    pub fn view(&self) -> &View {
        &self.view
    }

    /// True when the wgpu particle renderer is set up.
    pub fn has_renderer(&self) -> bool {
        self.gpu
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
        self.solver.send(Command::Display(self.display.spec()));
    }

    /// Rebuilds the simulation from the edited scene (checked first).
    pub(super) fn reset(&mut self) {
        match super::checked_scene(&self.scene) {
            Ok(scene) => {
                self.solver.send(Command::Reset(Box::new(scene)));
                self.reset_pending = false;
                self.need_fit = true;
                self.material_errors.clear();
                self.applied_specs = self.scene.materials.clone();
            }
            Err(e) => self.say(format!("not reset: {e}")),
        }
    }

    /// Replaces the scene (a new case) and rebuilds.
    pub(super) fn load_scene(&mut self, scene: Scene, source: String) {
        self.scene = scene;
        self.source = source;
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
        self.opts.out.clone().unwrap_or_else(|| PathBuf::from("out").join(&self.scene.name))
    }

    fn intake(&mut self) {
        self.status = self.solver.status();
        if self.status.message_id != self.seen_message {
            self.seen_message = self.status.message_id;
            if let Some(m) = self.status.message.clone() {
                self.say(m);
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
                UiEvent::Screenshot(Ok(p)) => self.say(format!("screenshot saved to {}", p.display())),
                UiEvent::Screenshot(Err(e)) => self.say(format!("screenshot not saved: {e}")),
            }
        }
        if let Some(f) = self.solver.take_frame() {
            if self.frame.as_ref().is_none_or(|old| old.generation != f.generation) {
                self.need_fit = true;
                self.range_fresh = true;
                self.view.dim = f.dim;
                // a new case may not have the field shown (plastic strain of water, ...)
                if !self.display.field.available(self.status.kinds) && self.status.generation == f.generation {
                    self.set_field(Field::Pressure);
                }
            }
            if let Some(old) = self.frame.replace(f) {
                self.solver.recycle(old);
            }
            self.update_range();
            self.resort = true;
        }
    }

    /// Fits the view to the particles at the next frame.
    pub(super) fn request_fit(&mut self) {
        self.need_fit = true;
    }

    /// Colour range of the current frame under the range mode; while held, a new frame only
    /// widens it, so that colours keep their meaning as the run goes on.
    fn update_range(&mut self) {
        let Some(f) = &self.frame else { return };
        if f.field != Some(self.display.field) {
            return;
        }
        let class = self.display.field.class();
        let (lo, hi) = match self.display.range {
            _ if class == FieldClass::Category => (-0.5, 255.5),
            RangeMode::Fixed(a, b) => (a, b),
            RangeMode::Auto => data_range(&f.points, 0.0, class == FieldClass::Signed),
            RangeMode::Percentile(p) => data_range(&f.points, p, class == FieldClass::Signed),
        };
        let widen = self.display.hold_range && !self.range_fresh && !matches!(self.display.range, RangeMode::Fixed(..));
        self.range = if widen { (self.range.0.min(lo), self.range.1.max(hi)) } else { (lo, hi) };
        self.range_fresh = false;
    }

    /// The points in drawing order: as they come in 2D, far to near in 3D.
    fn prepare_draw(&mut self) {
        if !self.resort {
            return;
        }
        self.resort = false;
        let Some(f) = &self.frame else { return };
        self.draw_version += 1;
        if f.dim == 2 {
            self.draw = f.points.clone();
            return;
        }
        let r = self.view.rotation();
        let mut keyed: Vec<(f32, u32)> = f
            .points
            .iter()
            .enumerate()
            .map(|(i, p)| (self.view.to_view(&r, [p[0], p[1], p[2]])[2], i as u32))
            .collect();
        keyed.sort_unstable_by(|a, b| a.0.total_cmp(&b.0));
        self.draw = Arc::new(keyed.iter().map(|&(_, i)| f.points[i as usize]).collect());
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

    fn particle_view(&mut self, ui: &mut egui::Ui) {
        let (rect, response) = ui.allocate_exact_size(ui.available_size(), Sense::click_and_drag());
        self.view_rect = Some(rect);
        ui.painter().rect_filled(rect, 0.0, Color32::from_gray(24));
        let size = rect.size();
        if self.need_fit
            && let Some(f) = &self.frame
            && !f.points.is_empty()
        {
            self.view.dim = f.dim;
            match f.focus {
                Some((lo, hi)) => self.view.fit_box(lo, hi, size),
                None => self.view.fit(&f.points, size),
            }
            self.need_fit = false;
            self.resort = true;
        }
        if self.view.handle_input(ui, &response, rect) && self.view.dim == 3 {
            self.resort = true;
        }
        self.prepare_draw();
        let dx = self.frame.as_ref().map_or(0.01, |f| f.dx) as f32;
        let clip = (self.view.dim == 3 && self.display.clip.enabled)
            .then(|| bounds(&self.draw).map(|(lo, hi)| self.view.clip_plane(self.display.clip, lo, hi)))
            .flatten();
        let floor = (self.view.dim == 3)
            .then(|| self.frame.as_ref().and_then(|f| f.focus))
            .flatten()
            .map(|(lo, hi)| floor_grid(lo, hi));
        if let Some((lines, _)) = &floor {
            // under the particles: painted before them
            let stroke = egui::Stroke::new(1.0, Color32::from_gray(70));
            for &[a, b] in lines {
                ui.painter().line_segment([self.view.to_screen(rect, a), self.view.to_screen(rect, b)], stroke);
            }
        }
        if self.gpu {
            let point_size = (self.display.point_size * dx * self.view.scale).max(1.5);
            let cb = ParticleCallback {
                points: self.draw.clone(),
                version: self.draw_version,
                view: self.view.matrix(size),
                range: self.range,
                map: self.display.colormap(),
                marker_top: self.display.field == Field::YieldRatio,
                point_size,
                size: [size.x, size.y],
                clip,
                cut_depth: dx,
                shade: self.view.dim == 3,
                // 2D squares tile the lattice; discs would leave gaps at their corners
                round: self.view.dim == 3,
            };
            ui.painter().add(egui_wgpu::Callback::new_paint_callback(rect, cb));
        } else {
            ui.painter().text(
                rect.center(),
                egui::Align2::CENTER_CENTER,
                "no wgpu renderer: particles cannot be drawn",
                egui::FontId::proportional(16.0),
                Color32::LIGHT_RED,
            );
        }
        if let Some(phase) = self.phase() {
            ui.painter().text(
                rect.left_top() + Vec2::new(12.0, 12.0),
                egui::Align2::LEFT_TOP,
                phase,
                egui::FontId::proportional(18.0),
                Color32::from_rgb(255, 214, 102),
            );
        }
        if let RunState::Diverged(m) | RunState::Failed(m) = &self.status.state {
            let banner = egui::Rect::from_min_size(rect.min + Vec2::new(8.0, 8.0), Vec2::new(rect.width() - 16.0, 0.0));
            ui.scope_builder(egui::UiBuilder::new().max_rect(banner.with_max_y(rect.max.y)), |ui| {
                egui::Frame::popup(ui.style()).fill(Color32::from_rgb(90, 20, 20)).show(ui, |ui| {
                    ui.label(RichText::new(m).color(Color32::WHITE));
                    ui.label(RichText::new("Press Reset (R) to start again.").color(Color32::WHITE));
                });
            });
        }
        if let Some((_, step)) = floor {
            self.axes_triad(ui, rect, step);
        }
        self.legend(ui, rect);
    }

    /// The 3D view's axes triad (x red, y green, z blue, z up) and the floor grid's spacing,
    /// in the view's lower left corner.
    fn axes_triad(&self, ui: &egui::Ui, rect: egui::Rect, grid_step: f32) {
        let origin = rect.left_bottom() + Vec2::new(60.0, -70.0);
        let colours = [Color32::from_rgb(230, 80, 80), Color32::from_rgb(90, 200, 90), Color32::from_rgb(90, 140, 255)];
        let painter = ui.painter();
        for (k, d) in self.view.axis_directions().into_iter().enumerate() {
            let tip = origin + d * 40.0;
            painter.line_segment([origin, tip], egui::Stroke::new(3.0, colours[k]));
            painter.text(
                origin + d * 54.0,
                egui::Align2::CENTER_CENTER,
                ["x", "y", "z"][k],
                egui::FontId::proportional(18.0),
                colours[k],
            );
        }
        painter.text(
            origin + Vec2::new(-40.0, 52.0),
            egui::Align2::LEFT_BOTTOM,
            format!("floor grid {}", fmt_length(grid_step)),
            egui::FontId::proportional(15.0),
            Color32::from_gray(170),
        );
    }

    fn legend(&self, ui: &mut egui::Ui, view: egui::Rect) {
        let w = 240.0f32.min(view.width() - 20.0).max(120.0);
        let area = egui::Rect::from_min_size(egui::pos2(view.max.x - w - 10.0, view.min.y + 10.0), Vec2::new(w, 90.0));
        ui.scope_builder(egui::UiBuilder::new().max_rect(area), |ui| {
            egui::Frame::popup(ui.style()).show(ui, |ui| {
                ui.set_width(w - 20.0);
                ui.label(RichText::new(self.display.field.title()).strong());
                let (bar, _) = ui.allocate_exact_size(Vec2::new(w - 20.0, 14.0), Sense::hover());
                let map = self.display.colormap();
                let n = 48;
                let mut mesh = egui::Mesh::default();
                for k in 0..=n {
                    let t = k as f32 / n as f32;
                    let x = bar.min.x + t * bar.width();
                    let c = if self.display.field.class() == FieldClass::Category {
                        // ten palette entries side by side
                        map.color32((t * 9.999).floor() / 255.0)
                    } else {
                        map.color32(t)
                    };
                    mesh.colored_vertex(egui::pos2(x, bar.min.y), c);
                    mesh.colored_vertex(egui::pos2(x, bar.max.y), c);
                    if k > 0 {
                        let b = 2 * k as u32;
                        mesh.add_triangle(b - 2, b - 1, b);
                        mesh.add_triangle(b - 1, b, b + 1);
                    }
                }
                ui.painter().add(mesh);
                let (lo, hi) = self.range;
                if self.display.field.class() == FieldClass::Category {
                    let names: Vec<&str> = self.status.materials.iter().map(|m| m.name.as_str()).collect();
                    ui.label(format!("materials: {}", names.join(", ")));
                } else {
                    let mode = match self.display.range {
                        RangeMode::Auto => "auto".to_string(),
                        RangeMode::Percentile(p) => format!("{p}-{}% percentiles", 100.0 - p),
                        RangeMode::Fixed(..) => "fixed".to_string(),
                    };
                    let k = self.display.field.shown_unit().1;
                    let (lo, hi) = (lo * k, hi * k);
                    let span = hi - lo;
                    if span <= f32::EPSILON * hi.abs().max(1e-30) {
                        ui.label(format!("uniform: {}", fmt_value(hi, hi.abs().max(1e-30))));
                    } else {
                        let held = if self.display.hold_range && !matches!(self.display.range, RangeMode::Fixed(..)) {
                            ", held"
                        } else {
                            ""
                        };
                        ui.label(format!("{} … {}  ({mode}{held})", fmt_value(lo, span), fmt_value(hi, span)));
                    }
                    if self.display.field == Field::YieldRatio {
                        ui.label(RichText::new("red: yielding (ratio ≥ 0.99, on the yield surface)").color(
                            Color32::from_rgb(
                                (renderer::MARKER[0] * 255.0) as u8,
                                (renderer::MARKER[1] * 255.0) as u8,
                                (renderer::MARKER[2] * 255.0) as u8,
                            ),
                        ));
                    }
                }
            });
        });
    }

    fn status_bar(&mut self, ui: &mut egui::Ui) {
        let s = &self.status;
        ui.horizontal_wrapped(|ui| {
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
            if let Some(last) = s.warnings.last() {
                ui.separator();
                let n = s.warnings.len();
                let text = if n == 1 { "1 warning".to_string() } else { format!("{n} warnings") };
                ui.label(RichText::new(text).color(Color32::ORANGE).strong()).on_hover_text(s.warnings.join("\n"));
                ui.label(RichText::new(last).color(Color32::ORANGE).small());
            }
            ui.separator();
            // what the window really draws, not the UI's own CPU time per frame
            if let Some(fps) = self.timing.fps() {
                ui.label(format!("{fps:.1} frames/s drawn"));
            }
        });
        if let Some(m) = self.log.last() {
            ui.label(RichText::new(m).small());
        }
    }

    /// `--screenshot`, `--exit-after`, `--measure`: the scripted runs of the app.
    fn scripted(&mut self, ctx: &egui::Context) {
        let age = self.started.elapsed().as_secs_f64();
        if let Some(secs) = self.opts.measure
            && self.timing.window.is_none()
            && age > 2.0
        {
            self.timing.window = Some((Instant::now(), self.status.step));
            self.timing.ui.clear();
            self.timing.frame.clear();
            self.timing.frames = 0;
            self.opts.exit_after = Some(age + secs);
        }
        if let Some(path) = self.opts.screenshot.clone()
            && !self.screenshot_requested
            && age > self.opts.screenshot_delay
            && self.frame.as_ref().is_some_and(|f| !f.points.is_empty())
        {
            self.screenshot_requested = true;
            // close after it unless the run is timed
            dialogs::screenshot(ctx, path, self.events_tx.clone(), self.opts.exit_after.is_none());
        }
        if let Some(t) = self.opts.exit_after
            && age > t
        {
            ctx.send_viewport_cmd(egui::ViewportCommand::Close);
        }
    }

    /// The `--measure` report: UI frame cost and solver throughput with the app open.
    pub fn measurement(&self) -> Option<String> {
        let (start, step0) = self.timing.window?;
        let secs = start.elapsed().as_secs_f64();
        let steps = self.status.step.saturating_sub(step0);
        let stats = |v: &[f64]| {
            let mut s = v.to_vec();
            s.sort_by(f64::total_cmp);
            let mean = s.iter().sum::<f64>() / s.len().max(1) as f64;
            let p95 = s.get((s.len() as f64 * 0.95) as usize).copied().unwrap_or(0.0);
            (mean * 1e3, p95 * 1e3)
        };
        let (ui_mean, ui_p95) = stats(&self.timing.ui);
        let (fr_mean, fr_p95) = stats(&self.timing.frame);
        Some(format!(
            "app: {} particles shown, {} frames in {secs:.1} s ({:.1} fps); ui() CPU {ui_mean:.2} ms mean, {ui_p95:.2} ms p95; \
             eframe frame CPU {fr_mean:.2} ms mean, {fr_p95:.2} ms p95; solver {:.1} steps/s with the app open",
            self.frame.as_ref().map_or(0, |f| f.points.len()),
            self.timing.frames,
            self.timing.frames as f64 / secs,
            steps as f64 / secs
        ))
    }
}

impl eframe::App for TanahApp {
    fn ui(&mut self, ui: &mut egui::Ui, frame: &mut eframe::Frame) {
        let t0 = Instant::now();
        self.timing.stamp(t0);
        let ctx = ui.ctx().clone();
        if let Some(cpu) = frame.info().cpu_usage {
            Timing::push(&mut self.timing.frame, cpu as f64);
        }
        self.intake();
        self.keyboard(&ctx);
        egui::Panel::top("toolbar").show(ui, |ui| self.toolbar(ui));
        egui::Panel::bottom("status").show(ui, |ui| self.status_bar(ui));
        if self.show_controls {
            egui::Panel::left("controls").resizable(true).default_size(330.0).show(ui, |ui| {
                egui::ScrollArea::vertical().show(ui, |ui| self.side_panels(ui));
            });
        }
        egui::Panel::right("plots").resizable(true).default_size(290.0).show(ui, |ui| self.plots(ui));
        egui::CentralPanel::default().show(ui, |ui| self.particle_view(ui));
        self.scripted(&ctx);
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
        if self.running() || self.opts.screenshot.is_some() || self.opts.exit_after.is_some() {
            // the status bar and plots move on even while a long step runs
            ctx.request_repaint_after(Duration::from_millis(250));
        }
        self.timing.frames += 1;
        Timing::push(&mut self.timing.ui, t0.elapsed().as_secs_f64());
    }

    fn on_exit(&mut self) {
        if let Some(m) = self.measurement() {
            println!("{m}");
        }
    }
}

/// The presentation scale's zoom factor.
pub const PROJECTOR_ZOOM: f32 = 1.5;

/// Shortest time between two frames asked of the solver (60 Hz).
const FRAME_INTERVAL: Duration = Duration::from_micros(16_667);

/// Value range of the points (NO_VALUE skipped), clipping `percent` at each end;
/// symmetric about zero when `signed`.
pub fn data_range(points: &[[f32; 4]], percent: f32, signed: bool) -> (f32, f32) {
    let (lo, hi) = if percent <= 0.0 {
        points
            .iter()
            .map(|p| p[3])
            .filter(|v| *v < NO_VALUE)
            .fold((f32::MAX, f32::MIN), |(a, b), v| (a.min(v), b.max(v)))
    } else {
        let mut v: Vec<f32> = points.iter().map(|p| p[3]).filter(|v| *v < NO_VALUE).collect();
        if v.is_empty() {
            (f32::MAX, f32::MIN)
        } else {
            let k = ((percent / 100.0) * (v.len() - 1) as f32).round() as usize;
            let k = k.min((v.len() - 1) / 2);
            let top = v.len() - 1 - k;
            let lo = *v.select_nth_unstable_by(k, f32::total_cmp).1;
            let hi = *v.select_nth_unstable_by(top, f32::total_cmp).1;
            (lo, hi)
        }
    };
    if lo > hi {
        return (0.0, 1.0);
    }
    let (lo, hi) = if signed {
        let a = lo.abs().max(hi.abs());
        (-a, a)
    } else {
        (lo, hi)
    };
    // a uniform field keeps its value as both ends (the legend then says "uniform")
    (lo, hi)
}

/// A legend number: about 4 significant digits, exponent form for large or small values,
/// 0 for values below 1e-6 of the range's `span` (round-off around zero).
pub fn fmt_value(v: f32, span: f32) -> String {
    let a = v.abs();
    if a <= 1e-6 * span.abs() {
        return "0".into();
    }
    if !(1e-2..1e5).contains(&a) {
        return format!("{v:.3e}");
    }
    let decimals = (3 - a.log10().floor() as i32).max(0) as usize;
    format!("{v:.decimals$}")
}

/// A round length for labels: "0.2 m", "5 mm".
fn fmt_length(x: f32) -> String {
    let (v, unit) = if x < 0.01 { (x * 1000.0, "mm") } else { (x, "m") };
    let s = format!("{v:.3}");
    format!("{} {unit}", s.trim_end_matches('0').trim_end_matches('.'))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn range_skips_missing_values_and_centres_signed_fields() {
        let pts: Vec<[f32; 4]> = [-1.0, 3.0, NO_VALUE, 2.0].iter().map(|&v| [0.0, 0.0, 0.0, v]).collect();
        assert_eq!(data_range(&pts, 0.0, false), (-1.0, 3.0));
        assert_eq!(data_range(&pts, 0.0, true), (-3.0, 3.0));
    }

    #[test]
    fn percentile_range_drops_outliers() {
        let mut pts: Vec<[f32; 4]> = (0..1000).map(|k| [0.0, 0.0, 0.0, k as f32 / 1000.0]).collect();
        pts.push([0.0, 0.0, 0.0, 1e9]);
        let (lo, hi) = data_range(&pts, 1.0, false);
        assert!(lo > 0.005 && lo < 0.015, "{lo}");
        assert!(hi > 0.98 && hi < 1.0, "{hi}");
    }

    #[test]
    fn legend_numbers_have_four_significant_digits() {
        assert_eq!(fmt_value(1866.8324, 1866.8), "1867");
        assert_eq!(fmt_value(0.012345, 1.0), "0.01235");
        assert_eq!(fmt_value(-1.48e-15, 1866.8), "0");
        assert_eq!(fmt_value(2.5e6, 1e6), "2.500e6");
    }

    #[test]
    fn a_constant_field_keeps_its_value_as_both_ends() {
        // the legend then says "uniform: 5", not a made-up -1 ... 1 around it
        let pts = vec![[0.0, 0.0, 0.0, 5.0]; 3];
        assert_eq!(data_range(&pts, 0.0, false), (5.0, 5.0));
        let zero = vec![[0.0, 0.0, 0.0, 0.0]; 3];
        assert_eq!(data_range(&zero, 0.0, true), (0.0, 0.0));
        assert_eq!(data_range(&[], 0.0, false), (0.0, 1.0));
    }
}
