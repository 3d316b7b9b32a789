//! The particle view: the camera, what is drawn and how, the latest frame from the solver in
//! drawing order and its colour range; draws the particles, the 3D floor grid and axes, the
//! phase and divergence banners and the legend.

use super::display::{Display, RangeMode, data_range, fmt_value};
use super::fields::{Field, FieldClass};
use super::renderer::{self, ParticleCallback};
use super::solver_thread::{Frame, RunState, Status};
use super::view::{View, bounds, floor_grid};
use eframe::egui::{self, Color32, RichText, Sense, Vec2};
use eframe::egui_wgpu;
use std::sync::Arc;

/// The view's state: camera, display options, the frame shown and its colour range.
pub(super) struct Picture {
    pub display: Display,
    pub view: View,
    /// Fit the camera to the particles at the next frame.
    pub need_fit: bool,
    pub frame: Option<Frame>,
    /// The frame's points in drawing order, and a counter the renderer sees them change by.
    draw: Arc<Vec<[f32; 4]>>,
    draw_version: u64,
    /// The drawing order must be redone (new frame, camera turned).
    pub resort: bool,
    pub range: (f32, f32),
    /// The next frame sets the colour range afresh (field, mode or scene changed, Rescale).
    pub range_fresh: bool,
    /// The wgpu particle renderer is set up.
    pub gpu: bool,
    /// Where the particle view was last drawn (screen points).
    pub view_rect: Option<egui::Rect>,
    /// What the view drew over the particles last frame, and where (legend, banners, scale).
    pub overlays: Vec<(&'static str, egui::Rect)>,
}

impl Picture {
    /// A view that fits itself to the first frame.
    pub fn new(display: Display, gpu: bool) -> Self {
        Picture {
            display,
            view: View::default(),
            need_fit: true,
            frame: None,
            draw: Arc::new(Vec::new()),
            draw_version: 0,
            resort: false,
            range: (0.0, 1.0),
            range_fresh: true,
            gpu,
            view_rect: None,
            overlays: Vec::new(),
        }
    }

    /// Colour range of the current frame under the range mode; while held, a new frame only
    /// widens it, so that colours keep their meaning as the run goes on.
    pub fn update_range(&mut self) {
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
            // water (z = 1) first, so that soil in the same place is drawn over it
            let water = |p: &&[f32; 4]| p[2] > 0.5;
            self.draw = if f.points.iter().any(|p| water(&p)) && f.points.iter().any(|p| !water(&p)) {
                Arc::new(f.points.iter().filter(water).chain(f.points.iter().filter(|p| !water(p))).copied().collect())
            } else {
                f.points.clone()
            };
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

    /// Draws the particle view into the rest of `ui`; `banners` are the phase and notices.
    pub fn show(&mut self, ui: &mut egui::Ui, banners: &[(String, Color32)], status: &Status) {
        let (rect, response) = ui.allocate_exact_size(ui.available_size(), Sense::click_and_drag());
        self.view_rect = Some(rect);
        self.overlays.clear();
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
        // water among soil: drawn as a tint behind it, its surface as the phreatic line
        let both = status.kinds.fluid && status.kinds.solid;
        self.particles(ui, rect, both);
        let phreatic = both && self.phreatic_line(ui, rect);
        let open = self.open_boxes(ui, rect);
        let legend = self.legend(ui, rect, status, phreatic, open);
        self.overlays.push(("legend", legend));
        // banners beside the legend, or under it in a narrow view
        let beside = legend.min.x - rect.min.x - 24.0;
        let (mut at, width) = if beside >= 260.0 {
            (rect.min + Vec2::new(10.0, 10.0), beside)
        } else {
            (egui::pos2(rect.min.x + 10.0, legend.max.y + 8.0), rect.width() - 20.0)
        };
        let mut all: Vec<(String, Color32, Color32)> =
            banners.iter().map(|(t, c)| (t.clone(), *c, Color32::from_black_alpha(190))).collect();
        if let RunState::Diverged(m) | RunState::Failed(m) = &status.state {
            all.push((format!("{m}\nPress Reset (R) to start again."), Color32::WHITE, Color32::from_rgb(90, 20, 20)));
        }
        for (text, colour, fill) in all {
            let r = banner(ui, at, width, &text, colour, fill);
            self.overlays.push(("banner", r));
            at.y = r.max.y + 6.0;
        }
        if let Some((_, step)) = floor {
            let r = self.axes_triad(ui, rect, step);
            self.overlays.push(("axes", r));
        } else if self.view.dim == 2
            && self.frame.is_some()
            && let Some(r) = self.scale_bar(ui, rect)
        {
            self.overlays.push(("scale", r));
        }
    }

    /// The particles (the wgpu callback), or why they cannot be drawn.
    fn particles(&self, ui: &egui::Ui, rect: egui::Rect, tint_water: bool) {
        let size = rect.size();
        let dx = self.frame.as_ref().map_or(0.01, |f| f.dx) as f32;
        let clip = (self.view.dim == 3 && self.display.clip.enabled)
            .then(|| bounds(&self.draw).map(|(lo, hi)| self.view.clip_plane(self.display.clip, lo, hi)))
            .flatten();
        if !self.gpu {
            ui.painter().text(
                rect.center(),
                egui::Align2::CENTER_CENTER,
                "no wgpu renderer: particles cannot be drawn",
                egui::FontId::proportional(16.0),
                Color32::LIGHT_RED,
            );
            return;
        }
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
            // water behind soil as a tint (2D scenes of both)
            water_alpha: if tint_water && self.view.dim == 2 { WATER_ALPHA } else { 1.0 },
        };
        ui.painter().add(egui_wgpu::Callback::new_paint_callback(rect, cb));
    }

    /// The phreatic line over the particles (2D scenes of water and soil): in a seepage scene
    /// the top of the saturated region (the solver's, `flows::saturated_top`), else the top of
    /// the water particles shown. True when drawn.
    fn phreatic_line(&self, ui: &egui::Ui, rect: egui::Rect) -> bool {
        let Some(f) = self.frame.as_ref().filter(|f| f.dim == 2) else { return false };
        let line = match &f.phreatic {
            Some(runs) => runs.clone(),
            None => {
                let water: Vec<[f32; 2]> = f.points.iter().filter(|p| p[2] > 0.5).map(|p| [p[0], p[1]]).collect();
                water_surface(&water, 2.0 * f.dx as f32)
            }
        };
        if line.is_empty() {
            return false;
        }
        let stroke = egui::Stroke::new(3.0, PHREATIC);
        for run in line {
            let pts: Vec<egui::Pos2> = run.iter().map(|&[x, y]| self.view.to_screen(rect, [x, y, 0.0])).collect();
            ui.painter().add(egui::Shape::line(pts, stroke));
        }
        true
    }

    /// Each reservoir's box (outline), its level (a line across the box, labelled with its name
    /// and level) and each drain's box (dashed, named); 3D: the boxes' edges and the level's
    /// rectangle. True when the scene has any.
    fn open_boxes(&self, ui: &egui::Ui, rect: egui::Rect) -> bool {
        let Some(f) = self.frame.as_ref().filter(|f| !f.open.is_empty()) else { return false };
        let painter = ui.painter().with_clip_rect(rect);
        let at = |p: [f32; 3]| self.view.to_screen(rect, p);
        for b in &f.open {
            let colour = if b.level.is_some() { RESERVOIR } else { DRAIN };
            let edges = box_edges(b.min, b.max, f.dim);
            for [p, q] in &edges {
                let seg = [at(*p), at(*q)];
                if b.level.is_some() {
                    painter.line_segment(seg, egui::Stroke::new(1.5, colour));
                } else {
                    painter.extend(egui::Shape::dashed_line(&seg, egui::Stroke::new(2.0, colour), 6.0, 4.0));
                }
            }
            let up = f.dim - 1;
            let (text, anchor_y) = match b.level {
                Some(level) => {
                    let mut lo = b.min;
                    let mut hi = b.max;
                    (lo[up], hi[up]) = (level as f32, level as f32);
                    for [p, q] in box_edges(lo, hi, f.dim) {
                        painter.line_segment([at(p), at(q)], egui::Stroke::new(3.0, LEVEL));
                    }
                    (format!("{} {level:.2} m", b.name), level as f32)
                }
                None => (format!("{} (drain)", b.name), b.max[up]),
            };
            // the label above the box's middle at the level (or the drain's top), kept in the view
            let mut mid: [f32; 3] = std::array::from_fn(|k| 0.5 * (b.min[k] + b.max[k]));
            mid[up] = anchor_y;
            let p = at(mid) - Vec2::new(0.0, 4.0);
            let p = egui::pos2(p.x.clamp(rect.min.x + 60.0, rect.max.x - 60.0), p.y);
            let colour = if b.level.is_some() { LEVEL } else { DRAIN };
            let galley = painter.layout_no_wrap(text, egui::FontId::proportional(16.0), colour);
            let r = egui::Align2::CENTER_BOTTOM.anchor_size(p, galley.size());
            painter.rect_filled(r.expand(2.0), 3.0, Color32::from_black_alpha(150));
            painter.galley(r.min, galley, colour);
        }
        true
    }

    /// A length scale in the view's lower left corner (2D): a round length of 80-200 points.
    fn scale_bar(&self, ui: &egui::Ui, rect: egui::Rect) -> Option<egui::Rect> {
        let len = round_length(120.0 / self.view.scale)?;
        let px = len * self.view.scale;
        let a = rect.left_bottom() + Vec2::new(16.0, -16.0);
        let b = a + Vec2::new(px, 0.0);
        let stroke = egui::Stroke::new(2.5, Color32::from_gray(230));
        let p = ui.painter();
        p.line_segment([a, b], stroke);
        p.line_segment([a, a - Vec2::new(0.0, 8.0)], stroke);
        p.line_segment([b, b - Vec2::new(0.0, 8.0)], stroke);
        let text = if self.display.exaggeration != 1.0 {
            format!("{} (deformation × {})", fmt_length(len), self.display.exaggeration)
        } else {
            fmt_length(len)
        };
        let t = p.text(
            a - Vec2::new(0.0, 12.0),
            egui::Align2::LEFT_BOTTOM,
            text,
            egui::FontId::proportional(16.0),
            Color32::from_gray(230),
        );
        Some(t.union(egui::Rect::from_two_pos(a, b)))
    }

    /// The 3D view's axes triad (x red, y green, z blue, z up) and the floor grid's spacing,
    /// in the view's lower left corner.
    fn axes_triad(&self, ui: &egui::Ui, rect: egui::Rect, grid_step: f32) -> egui::Rect {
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
        let label = painter.text(
            origin + Vec2::new(-40.0, 52.0),
            egui::Align2::LEFT_BOTTOM,
            format!("floor grid {}", fmt_length(grid_step)),
            egui::FontId::proportional(15.0),
            Color32::from_gray(170),
        );
        label.union(egui::Rect::from_center_size(origin, Vec2::splat(120.0)))
    }

    /// The legend in the view's upper right corner: field, unit, colour bar and range (or
    /// each material's swatch and name), the phreatic line and the deformation factor.
    fn legend(&self, ui: &mut egui::Ui, view: egui::Rect, status: &Status, phreatic: bool, open: bool) -> egui::Rect {
        let w = 260.0f32.min(view.width() - 20.0).max(120.0);
        let area = egui::Rect::from_min_size(egui::pos2(view.max.x - w - 10.0, view.min.y + 10.0), Vec2::new(w, 90.0));
        let r = ui.scope_builder(egui::UiBuilder::new().max_rect(area), |ui| {
            egui::Frame::popup(ui.style()).show(ui, |ui| {
                ui.set_width(w - 20.0);
                ui.label(RichText::new(self.display.field.title()).strong());
                if self.display.field.class() == FieldClass::Category {
                    self.material_swatches(ui, status);
                } else {
                    self.colour_bar(ui, w - 20.0);
                }
                if phreatic {
                    ui.label(
                        RichText::new("blue line: phreatic line (top of the water); water alone: dim colours")
                            .color(PHREATIC),
                    );
                }
                if open {
                    ui.label(RichText::new("white line: a reservoir's level in its box; dashed: a drain").color(LEVEL));
                }
                if self.display.exaggeration != 1.0 {
                    ui.label(
                        RichText::new(format!("deformation drawn × {}", self.display.exaggeration))
                            .color(Color32::YELLOW),
                    );
                }
            });
        });
        r.response.rect
    }

    /// One swatch and name per material (the categorical colours of the material field).
    fn material_swatches(&self, ui: &mut egui::Ui, status: &Status) {
        let map = self.display.colormap();
        for (k, m) in status.materials.iter().enumerate() {
            ui.horizontal(|ui| {
                let (sw, _) = ui.allocate_exact_size(Vec2::new(18.0, 14.0), Sense::hover());
                ui.painter().rect_filled(sw, 2.0, map.color32(k as f32 / 255.0));
                ui.label(&m.name);
            });
        }
    }

    /// The colour bar and its range (with the range mode; the yielding points' colour).
    fn colour_bar(&self, ui: &mut egui::Ui, width: f32) {
        let (bar, _) = ui.allocate_exact_size(Vec2::new(width, 14.0), Sense::hover());
        let map = self.display.colormap();
        let n = 48;
        let mut mesh = egui::Mesh::default();
        for k in 0..=n {
            let t = k as f32 / n as f32;
            let x = bar.min.x + t * bar.width();
            let c = map.color32(t);
            mesh.colored_vertex(egui::pos2(x, bar.min.y), c);
            mesh.colored_vertex(egui::pos2(x, bar.max.y), c);
            if k > 0 {
                let b = 2 * k as u32;
                mesh.add_triangle(b - 2, b - 1, b);
                mesh.add_triangle(b - 1, b, b + 1);
            }
        }
        ui.painter().add(mesh);
        let mode = match self.display.range {
            RangeMode::Auto => "auto".to_string(),
            RangeMode::Percentile(p) => format!("{p}-{}% percentiles", 100.0 - p),
            RangeMode::Fixed(..) => "fixed".to_string(),
        };
        let k = self.display.field.shown_unit().1;
        let (lo, hi) = (self.range.0 * k, self.range.1 * k);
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
            let [r, g, b] = renderer::MARKER.map(|c| (c * 255.0) as u8);
            ui.label(RichText::new("red: yielding (ratio ≥ 0.99); kernel-averaged").color(Color32::from_rgb(r, g, b)));
        }
    }
}

/// A banner of text at `at`, at most `width` wide; where it was drawn.
fn banner(ui: &mut egui::Ui, at: egui::Pos2, width: f32, text: &str, colour: Color32, fill: Color32) -> egui::Rect {
    let area = egui::Rect::from_min_size(at, Vec2::new(width, 0.0));
    let r = ui.scope_builder(egui::UiBuilder::new().max_rect(area.with_max_y(at.y + 400.0)), |ui| {
        egui::Frame::popup(ui.style()).fill(fill).show(ui, |ui| {
            ui.set_max_width(width - 20.0);
            ui.label(RichText::new(text).color(colour).size(17.0));
        });
    });
    r.response.rect
}

/// The top of the water: per column `width` wide, the highest water particle, as runs of
/// neighbouring columns (a gap of empty columns breaks the line).
pub fn water_surface(water: &[[f32; 2]], width: f32) -> Vec<Vec<[f32; 2]>> {
    let x0 = water.iter().map(|p| p[0]).fold(f32::MAX, f32::min);
    let mut top: Vec<Option<f32>> = Vec::new();
    for p in water {
        let k = ((p[0] - x0) / width) as usize;
        if top.len() <= k {
            top.resize(k + 1, None);
        }
        top[k] = Some(top[k].map_or(p[1], |t: f32| t.max(p[1])));
    }
    let mut runs = vec![Vec::new()];
    for (k, t) in top.iter().enumerate() {
        match t {
            Some(y) => runs.last_mut().expect("one run at least").push([x0 + (k as f32 + 0.5) * width, *y]),
            None if runs.last().is_some_and(|r| !r.is_empty()) => runs.push(Vec::new()),
            None => {}
        }
    }
    runs.retain(|r| r.len() >= 2);
    runs
}

/// A round length (1, 2 or 5 times a power of ten) near `x`, not above it.
fn round_length(x: f32) -> Option<f32> {
    if !(x.is_finite() && x > 0.0) {
        return None;
    }
    let p = 10f32.powf(x.log10().floor());
    Some([5.0, 2.0, 1.0].iter().map(|m| m * p).find(|l| *l <= x).unwrap_or(p))
}

/// The strength of the colours of water drawn behind soil (a dim tint).
const WATER_ALPHA: f32 = 0.4;
/// The phreatic line's colour.
const PHREATIC: Color32 = Color32::from_rgb(80, 220, 255);
/// A reservoir's box.
const RESERVOIR: Color32 = Color32::from_rgb(170, 190, 230);
/// A reservoir's level and its label.
const LEVEL: Color32 = Color32::from_rgb(245, 245, 245);
/// A drain's box and its label.
const DRAIN: Color32 = Color32::from_rgb(255, 170, 90);

/// The edges of the box [lo, hi]: its 4 sides in 2D (z = 0), its 12 edges in 3D; a box flat
/// along the vertical (a level) gives its outline at that height.
fn box_edges(lo: [f32; 3], hi: [f32; 3], dim: usize) -> Vec<[[f32; 3]; 2]> {
    let corner =
        |c: usize| -> [f32; 3] { std::array::from_fn(|k| if k < dim && c >> k & 1 == 1 { hi[k] } else { lo[k] }) };
    let n = 1 << dim;
    let mut edges = Vec::new();
    for a in 0..n {
        for k in 0..dim {
            let b = a | 1 << k;
            let e = [corner(a), corner(b)];
            if b != a && e[0] != e[1] && !edges.contains(&e) {
                edges.push(e);
            }
        }
    }
    edges
}

/// A round length for labels: "0.2 m", "5 mm".
fn fmt_length(x: f32) -> String {
    let (v, unit) = if x < 0.01 { (x * 1000.0, "mm") } else { (x, "m") };
    let s = format!("{v:.3}");
    format!("{} {unit}", s.trim_end_matches('0').trim_end_matches('.'))
}
