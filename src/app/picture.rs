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

    /// Draws the particle view into the rest of `ui`; `phase` is the settling banner.
    pub fn show(&mut self, ui: &mut egui::Ui, phase: Option<String>, status: &Status) {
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
        if let Some(phase) = phase {
            ui.painter().text(
                rect.left_top() + Vec2::new(12.0, 12.0),
                egui::Align2::LEFT_TOP,
                phase,
                egui::FontId::proportional(18.0),
                Color32::from_rgb(255, 214, 102),
            );
        }
        if let RunState::Diverged(m) | RunState::Failed(m) = &status.state {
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
        self.legend(ui, rect, status);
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

    fn legend(&self, ui: &mut egui::Ui, view: egui::Rect, status: &Status) {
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
                    let names: Vec<&str> = status.materials.iter().map(|m| m.name.as_str()).collect();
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
}

/// A round length for labels: "0.2 m", "5 mm".
fn fmt_length(x: f32) -> String {
    let (v, unit) = if x < 0.01 { (x * 1000.0, "mm") } else { (x, "m") };
    let s = format!("{v:.3}");
    format!("{} {unit}", s.trim_end_matches('0').trim_end_matches('.'))
}
