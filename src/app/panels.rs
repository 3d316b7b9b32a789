//! The controls: toolbar (run, pause, step, reset, fit, output) and the side panel's
//! sections (case, materials, damping, solver, display, output). Materials, cases and
//! fields are listed from the scene and the solver, so new ones appear without changes here.

use super::colormap::ColorMap;
use super::dialogs;
use super::display::{Display, RangeMode, default_range};
use super::fields::{Field, SceneKinds};
use super::solver_thread::{Command, RunState};
use super::tanah_app::TanahApp;
use crate::case::builtin;
use crate::case::load::check_material_spec;
use crate::case::material_model;
use crate::case::presets::Preset;
use crate::case::scene::{DampingEntry, Formulation, MaterialSpec, MaterialType, PlateModeSpec};
use crate::kerr::KerrParams;
use crate::solver::core::integrate::Scheme;
use crate::solver::core::kernel::KernelKind;
use crate::solver::core::material::FlowRule;
use crate::solver::{Change, Damping};
use eframe::egui::{self, Color32, DragValue, RichText};

/// A labelled number in a two-column grid; true when the user changed it.
fn number(ui: &mut egui::Ui, label: &str, value: &mut f64, speed: f64, range: std::ops::RangeInclusive<f64>) -> bool {
    let l = ui.label(label);
    // Edits go to a copy: a typed value applies on Enter or when the field loses focus, never
    // per keystroke (the "0" of "0.5" must not reach the solver); a drag applies as it moves.
    let mut v = *value;
    let r = ui.add(DragValue::new(&mut v).speed(speed).max_decimals(6)).labelled_by(l.id);
    ui.end_row();
    let id = l.id.with("refused");
    let pending = l.id.with("typed");
    let show_refusal = |ui: &mut egui::Ui| {
        if let Some(why) = ui.data(|d| d.get_temp::<String>(id)) {
            ui.label("");
            ui.label(RichText::new(why).color(Color32::LIGHT_RED).small());
            ui.end_row();
        }
    };
    if r.has_focus() {
        // being typed: keep the latest value, apply it when the field lets go
        if r.changed() {
            ui.data_mut(|d| d.insert_temp(pending, v));
        }
        show_refusal(ui);
        return false;
    }
    let typed = if r.lost_focus() { ui.data_mut(|d| d.remove_temp::<f64>(pending)) } else { None };
    let Some(v) = typed.or(r.changed().then_some(v)).filter(|x| *x != *value) else {
        show_refusal(ui);
        return false;
    };
    if !(v.is_finite() && range.contains(&v)) {
        // refused, not clamped: the field keeps what the solver runs and says why
        let why = format!(
            "{} refused: must be in [{}, {}]",
            fmt_number(v),
            fmt_number(*range.start()),
            fmt_number(*range.end())
        );
        ui.data_mut(|d| d.insert_temp(id, why));
        return false;
    }
    ui.data_mut(|d| d.remove::<String>(id));
    *value = v;
    true
}

/// A slider under a typed field for the values a lecturer turns most (in `unit` = value /
/// `factor`); true when it is let go at a new value (a drag applies once, not per frame).
fn slider_row(
    ui: &mut egui::Ui,
    what: &str,
    value: &mut f64,
    factor: f64,
    range: std::ops::RangeInclusive<f64>,
) -> bool {
    ui.label("");
    let id = ui.make_persistent_id(("slider", what));
    let mut shown = ui.data(|d| d.get_temp::<f64>(id)).unwrap_or(*value / factor);
    let r = ui.add(egui::Slider::new(&mut shown, range).show_value(false)).on_hover_text(format!("drag: {what}"));
    ui.end_row();
    if r.dragged() {
        ui.data_mut(|d| d.insert_temp(id, shown));
        return false;
    }
    ui.data_mut(|d| d.remove::<f64>(id));
    let let_go = r.drag_stopped() || (r.changed() && !r.dragged());
    if let_go && shown * factor != *value {
        *value = shown * factor;
        return true;
    }
    false
}

/// A kernel's name for people.
fn kernel_name(k: KernelKind) -> &'static str {
    match k {
        KernelKind::CubicSpline => "cubic spline",
        KernelKind::Quadratic => "quadratic",
        KernelKind::WendlandC2 => "Wendland C2",
        KernelKind::Gaussian => "Gaussian",
        KernelKind::QuinticSpline => "quintic spline",
    }
}

/// A scheme's name for people.
fn scheme_name(s: Scheme) -> &'static str {
    match s {
        Scheme::Verlet => "Verlet",
        Scheme::Leapfrog => "leapfrog",
    }
}

/// A tidy number for messages: up to 6 significant digits, no trailing zeros.
fn fmt_number(v: f64) -> String {
    if v != 0.0 && (v.abs() >= 1e6 || v.abs() < 1e-3) {
        format!("{v:.3e}")
    } else {
        let s = format!("{v:.6}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    }
}

/// A number shown in `unit` (value = shown × factor), e.g. E in MPa.
fn scaled(ui: &mut egui::Ui, label: &str, value: &mut f64, factor: f64, range: std::ops::RangeInclusive<f64>) -> bool {
    let mut shown = *value / factor;
    let speed = (shown.abs() * 0.005).max(1e-3);
    if number(ui, label, &mut shown, speed, range) {
        *value = shown * factor;
        true
    } else {
        false
    }
}

impl TanahApp {
    /// One row that neither wraps nor moves: the run buttons, the field menu (fixed width),
    /// the panels and the Projector, and the Save menu.
    pub(super) fn toolbar(&mut self, ui: &mut egui::Ui) {
        ui.horizontal(|ui| {
            let running = self.running();
            if ui.add_enabled(!running, egui::Button::new("Run")).on_hover_text("Space").clicked() {
                self.solver.send(Command::Run);
            }
            if ui.add_enabled(running, egui::Button::new("Pause")).on_hover_text("Space").clicked() {
                self.solver.send(Command::Pause);
            }
            if ui.button("Step").on_hover_text("S: one time step").clicked() {
                self.solver.send(Command::Step);
            }
            let reset = if self.edits.reset_pending {
                egui::Button::new(RichText::new("Reset").color(Color32::YELLOW))
            } else {
                egui::Button::new("Reset")
            };
            let hover = if self.edits.reset_pending {
                "R: an edit waits for Reset: rebuild the scene from the panel values"
            } else {
                "R: rebuild the scene from the panel values"
            };
            if ui.add(reset).on_hover_text(hover).clicked() {
                self.reset();
            }
            if ui.button("Fit view").on_hover_text("F").clicked() {
                self.request_fit();
            }
            ui.separator();
            // the field selector where the room can see it, not below the fold of a panel
            let fields = Field::available_in(self.status.kinds);
            let mut field = self.picture.display.field;
            egui::ComboBox::from_id_salt("field_toolbar")
                .selected_text(field.name())
                .width(210.0)
                .truncate()
                .show_ui(ui, |ui| {
                    for f in &fields {
                        ui.selectable_value(&mut field, *f, f.name());
                    }
                })
                .response
                .on_hover_text("colour by");
            if field != self.picture.display.field {
                self.set_field(field);
            }
            ui.toggle_value(&mut self.show_controls, "Controls").on_hover_text("show or hide the panels on the left");
            let mut projector = self.projector();
            if ui
                .toggle_value(&mut projector, "Projector")
                .on_hover_text("P: text and panels 1.5x for a lecture hall")
                .changed()
            {
                self.set_projector(ui.ctx(), projector);
            }
            ui.separator();
            ui.menu_button("Save…", |ui| self.output_buttons(ui));
        });
    }

    fn output_buttons(&mut self, ui: &mut egui::Ui) {
        if ui.button("Save VTK snapshot…").clicked() {
            self.save_snapshot();
        }
        let mut rec = self.status.recording.is_some();
        let interval = self.edits.scene.output.interval;
        if ui
            .checkbox(&mut rec, "Record series")
            .on_hover_text(format!(".vtu + .pvd every {interval} s of simulated time"))
            .changed()
        {
            if rec {
                let dir = self.out_dir();
                if self.settings.dialogs && dialogs::available() {
                    dialogs::record_series(self.solver.sender(), dir);
                } else {
                    self.solver.send(Command::Record(Some(dir)));
                }
            } else {
                self.solver.send(Command::Record(None));
            }
        }
        if ui.button("Save screenshot").clicked() {
            let path = dialogs::numbered(&self.out_dir(), "screenshot", "png");
            dialogs::screenshot(ui.ctx(), path, self.events_tx.clone(), false);
        }
    }

    /// Save VTK snapshot: a dialog where there is one, else straight into the output folder.
    pub(super) fn save_snapshot(&mut self) {
        let dir = self.out_dir();
        let name = format!("{}_step{:07}.vtu", self.edits.scene.name, self.status.step);
        if self.settings.dialogs && dialogs::available() {
            dialogs::save_snapshot(self.solver.sender(), dir, name);
        } else {
            let path = dialogs::numbered(&dir, &self.edits.scene.name, "vtu");
            self.say(format!("no file dialog here: saving into the output folder {}", super::display::full_path(&dir)));
            self.solver.send(Command::SaveSnapshot(path));
        }
    }

    pub(super) fn side_panels(&mut self, ui: &mut egui::Ui) {
        egui::CollapsingHeader::new("Case").default_open(true).show(ui, |ui| self.case_panel(ui));
        egui::CollapsingHeader::new("Materials").default_open(true).show(ui, |ui| self.materials_panel(ui));
        if !self.edits.scene.reservoirs.is_empty() {
            egui::CollapsingHeader::new("Reservoirs").default_open(true).show(ui, |ui| self.reservoir_panel(ui));
        }
        if self.edits.scene.plate.is_some() {
            egui::CollapsingHeader::new("Plate").default_open(true).show(ui, |ui| self.plate_panel(ui));
        }
        egui::CollapsingHeader::new("Damping")
            .default_open(self.edits.scene.plate.is_some())
            .show(ui, |ui| self.damping_panel(ui));
        egui::CollapsingHeader::new("Solver").default_open(false).show(ui, |ui| self.solver_panel(ui));
        egui::CollapsingHeader::new("Display").default_open(true).show(ui, |ui| self.display_panel(ui));
        egui::CollapsingHeader::new("Messages").default_open(false).show(ui, |ui| {
            for m in self.log.iter().rev().take(30) {
                ui.label(RichText::new(m).small());
            }
        });
    }

    fn case_panel(&mut self, ui: &mut egui::Ui) {
        ui.label(RichText::new(&self.edits.scene.name).strong());
        if !self.edits.scene.description.is_empty() {
            ui.label(RichText::new(&self.edits.scene.description).small());
        }
        ui.label(RichText::new(format!("from {}", self.edits.source)).small().weak());
        let mut picked = None;
        egui::ComboBox::from_label("Built-in case").selected_text(self.edits.scene.name.clone()).show_ui(ui, |ui| {
            for b in builtin::all() {
                let r =
                    ui.selectable_label(b.name == self.edits.scene.name, b.name).on_hover_text(builtin::description(b));
                if r.clicked() {
                    picked = Some(b.name);
                }
            }
        });
        if let Some(name) = picked {
            match crate::case::load(name, &[]) {
                Ok(scene) => self.load_scene(scene, format!("cases/{name}.toml")),
                Err(e) => self.say(format!("cannot load {name}: {e}")),
            }
        }
        ui.horizontal(|ui| {
            if ui.button("Open…").on_hover_text("a case file (.toml)").clicked() {
                if dialogs::available() && self.settings.dialogs {
                    dialogs::open_case(self.events_tx.clone(), ui.ctx().clone());
                } else {
                    self.say("no file dialog here: give the case on the command line, `tanah app FILE.toml`");
                }
            }
            if ui.button("Reset").clicked() {
                self.reset();
            }
        });
    }

    fn materials_panel(&mut self, ui: &mut egui::Ui) {
        let dim = self.edits.scene.dimension;
        let names: Vec<String> = self.edits.scene.materials.keys().cloned().collect();
        for (index, name) in names.iter().enumerate() {
            let Some(spec) = self.edits.scene.materials.get_mut(name) else { continue };
            let kind = spec.kind;
            let title = format!(
                "{name} ({})",
                match kind {
                    MaterialType::Fluid => "water",
                    MaterialType::Soil => "soil",
                    MaterialType::Elastic => "elastic",
                }
            );
            let mut live = false;
            let mut reset_only = false;
            ui.label(RichText::new(title).strong());
            if kind != MaterialType::Fluid
                && let Some(p) = preset_menu(ui, name, spec, &self.edits.presets)
            {
                apply_preset(spec, &p);
                live = true;
                reset_only = true;
            }
            egui::Grid::new(("material", name)).num_columns(2).show(ui, |ui| {
                reset_only |= number(ui, "Density ρ (kg/m³)", &mut spec.density, 10.0, 1.0..=30_000.0);
                match kind {
                    MaterialType::Fluid => live |= fluid_rows(ui, spec),
                    MaterialType::Soil | MaterialType::Elastic => live |= solid_rows(ui, spec, kind, name),
                }
            });
            if reset_only {
                self.edits.reset_pending = true;
            }
            if live {
                let path = format!("materials.{name}");
                match check_material_spec(&path, spec) {
                    Ok(()) => {
                        let model = material_model(spec, dim);
                        self.solver.send(Command::Change(Change::Material { index, model }));
                        self.edits.material_errors.remove(name);
                        self.edits.applied_specs.insert(name.clone(), spec.clone());
                    }
                    Err(e) => {
                        // back to what the solver runs, with the reason under the material
                        if let Some(running) = self.edits.applied_specs.get(name) {
                            *spec = running.clone();
                        }
                        self.edits.material_errors.insert(name.clone(), e);
                    }
                }
            }
            if let Some(e) = self.edits.material_errors.get(name) {
                ui.label(
                    RichText::new(format!("not applied (the field shows what runs): {e}")).color(Color32::LIGHT_RED),
                );
            }
            ui.add_space(6.0);
        }
        ui.label(RichText::new("Changes apply to the running simulation at the next step; density at Reset.").small());
    }

    fn plate_panel(&mut self, ui: &mut egui::Ui) {
        let Some(pl) = &mut self.edits.scene.plate else { return };
        let mut pending = false;
        let mut live_speed = None;
        ui.horizontal(|ui| {
            let l = ui.label("Mode");
            let before = pl.mode;
            ui.radio_value(&mut pl.mode, PlateModeSpec::Velocity, "velocity").labelled_by(l.id);
            ui.radio_value(&mut pl.mode, PlateModeSpec::Impact, "impact").labelled_by(l.id);
            if pl.mode != before {
                pending = true;
                match pl.mode {
                    PlateModeSpec::Velocity => {
                        pl.speed = Some(0.1);
                        (pl.mass, pl.initial_speed) = (None, None);
                    }
                    PlateModeSpec::Impact => {
                        (pl.mass, pl.initial_speed) = (Some(1000.0), Some(1.0));
                        (pl.speed, pl.schedule, pl.max_settlement) = (None, None, None);
                    }
                }
            }
        });
        egui::Grid::new("plate").num_columns(2).show(ui, |ui| {
            match pl.mode {
                PlateModeSpec::Velocity => {
                    let mut v = pl.speed.unwrap_or(0.0);
                    let typed = number(ui, "Speed (m/s, live)", &mut v, 0.001, 0.0..=100.0);
                    if typed | slider_row(ui, "plate speed", &mut v, 1.0, 0.0..=1.0) {
                        pl.speed = Some(v);
                        pl.schedule = None;
                        live_speed = Some(v);
                    }
                    let mut m = pl.max_settlement.unwrap_or(0.0);
                    if number(ui, "Max settlement (m, 0 = none)", &mut m, 0.001, 0.0..=1e3) {
                        pl.max_settlement = (m > 0.0).then_some(m);
                        pending = true;
                    }
                }
                PlateModeSpec::Impact => {
                    let mut m = pl.mass.unwrap_or(0.0);
                    pending |= number(ui, "Mass (kg/m in 2D, kg in 3D)", &mut m, 1.0, 1e-6..=1e9);
                    pl.mass = Some(m);
                    let mut v = pl.initial_speed.unwrap_or(0.0);
                    pending |= number(ui, "Initial speed (m/s)", &mut v, 0.01, -1e3..=1e3);
                    pl.initial_speed = Some(v);
                }
            }
            pending |= number(ui, "Start time (s)", &mut pl.start, 0.01, 0.0..=1e6);
        });
        if pl.schedule.is_some() {
            ui.label(RichText::new("The case gives a speed schedule; a new speed replaces it.").small());
        }
        if let Some(v) = live_speed {
            self.solver.send(Command::Change(Change::PlateSpeed(v)));
            if v == 0.0 {
                self.notify("plate speed 0: the plate stops and is held where it is (it pushes no further)");
            }
        }
        if pending {
            self.edits.reset_pending = true;
        }
        if let Some(s) = self.solver.with_history(|h| h.plate.last().copied()) {
            let unit = if self.edits.scene.dimension == 2 { "kN/m" } else { "kN" };
            // tidy engineering numbers; -0.0 shows as 0
            let tidy =
                |v: f64, d: usize| format!("{:.d$}", if v.abs() < 0.5 * 10f64.powi(-(d as i32)) { 0.0 } else { v });
            ui.label(format!(
                "settlement {} mm, force {} {unit}, pressure {} kPa, speed {} m/s",
                tidy(1e3 * s.settlement, 1),
                tidy(s.force / 1e3, 1),
                tidy(s.pressure / 1e3, 1),
                tidy(s.speed, 3)
            ));
        }
        if ui.button("Export plate.csv").clicked() {
            let path = dialogs::numbered(&self.out_dir(), "plate", "csv");
            self.solver.send(Command::ExportPlate(path));
        }
        ui.label(RichText::new("Mode, start, max settlement and mass apply at Reset.").small());
    }

    /// Each reservoir's level, live: a typed field (within the domain's height) and a slider
    /// (over its box); a new level is held from now on and replaces the case's schedule.
    fn reservoir_panel(&mut self, ui: &mut egui::Ui) {
        let (lo, hi) = self.status.level_range;
        let up = self.edits.scene.dimension - 1;
        let mut live = Vec::new();
        let mut scheduled = false;
        egui::Grid::new("reservoirs").num_columns(2).show(ui, |ui| {
            for (index, r) in self.edits.scene.reservoirs.iter_mut().enumerate() {
                let name = if r.name.is_empty() { format!("reservoir{index}") } else { r.name.clone() };
                let Some(mut v) = self.status.reservoir_levels.get(index).copied() else { continue };
                let typed = number(ui, &format!("{name} level (m, live)"), &mut v, 0.01, lo..=hi);
                let (b0, b1) = match &r.shape {
                    crate::case::scene::Shape::Box { min, max } => (min[up], max[up]),
                    _ => (lo, hi),
                };
                if typed | slider_row(ui, &format!("{name} level"), &mut v, 1.0, b0..=b1) {
                    r.level = vec![[0.0, v]];
                    live.push((index, v));
                }
                scheduled |= r.level.len() > 1;
            }
        });
        for (index, level) in live {
            self.solver.send(Command::Change(Change::ReservoirLevel { index, level }));
        }
        if scheduled {
            ui.label(RichText::new("The case gives a level schedule; a new level replaces it.").small());
        }
        ui.label(RichText::new("Water is created in the box below the level and removed above it.").small());
    }

    fn damping_panel(&mut self, ui: &mut egui::Ui) {
        let has = self.status.kinds;
        let rows: [(&str, bool); 2] = [("soil", has.solid), ("water", has.fluid)];
        let mut notice = None;
        egui::Grid::new("damping").num_columns(2).show(ui, |ui| {
            for (what, present) in rows {
                if !present {
                    continue;
                }
                let entry = if what == "soil" {
                    &mut self.edits.scene.damping.soil
                } else {
                    &mut self.edits.scene.damping.water
                };
                let mut d = entry.unwrap_or(DampingEntry { coefficient: 0.0, until: 0.0 });
                let mut changed = number(ui, &format!("{what}: coefficient ξ"), &mut d.coefficient, 0.001, 0.0..=10.0);
                changed |= number(ui, &format!("{what}: until t (s)"), &mut d.until, 0.01, 0.0..=1e6);
                if changed {
                    *entry = Some(d);
                    if d.until <= self.status.time {
                        notice = Some(format!(
                            "{what} damping edit has no effect: it acts only while t < until ({} s), and t = {:.2} s; \
                             raise `until` to damp from now on",
                            d.until, self.status.time
                        ));
                    }
                    let damping = Damping { coefficient: d.coefficient, until: d.until };
                    let c = if what == "soil" { Change::DampingSoil(damping) } else { Change::DampingWater(damping) };
                    self.solver.send(Command::Change(c));
                }
            }
        });
        if let Some(n) = notice {
            self.notify(n);
        }
        ui.label(RichText::new("a -= ξ √(E/(ρh²)) v for soil, ξ c0/h v for water, while t < until.").small());
    }

    fn solver_panel(&mut self, ui: &mut egui::Ui) {
        let sv = &mut self.edits.scene.solver;
        let mut pending = false;
        egui::Grid::new("solver").num_columns(2).show(ui, |ui| {
            let l = ui.label("Kernel");
            egui::ComboBox::from_id_salt("kernel")
                .selected_text(kernel_name(sv.kernel))
                .show_ui(ui, |ui| {
                    for k in KernelKind::ALL {
                        pending |= ui.selectable_value(&mut sv.kernel, k, kernel_name(k)).changed();
                    }
                })
                .response
                .labelled_by(l.id);
            ui.end_row();
            let l = ui.label("Scheme");
            egui::ComboBox::from_id_salt("scheme")
                .selected_text(scheme_name(sv.scheme))
                .show_ui(ui, |ui| {
                    for s in [Scheme::Verlet, Scheme::Leapfrog] {
                        pending |= ui.selectable_value(&mut sv.scheme, s, scheme_name(s)).changed();
                    }
                })
                .response
                .labelled_by(l.id);
            ui.end_row();
            let speed = sv.dx * 0.01;
            pending |= number(ui, "Resolution dx (m)", &mut sv.dx, speed, 1e-5..=10.0);
            if number(ui, "CFL factor (live)", &mut sv.cfl, 0.005, 0.01..=1.0) {
                self.solver.send(Command::Change(Change::Cfl(sv.cfl)));
            }
            let max = std::thread::available_parallelism().map_or(64, |n| n.get().max(64));
            let l = ui.label("Threads");
            let mut t = self.edits.threads;
            // a whole number ("Threads 2", not "2.00")
            if ui.add(DragValue::new(&mut t).range(1..=max).speed(0.05)).labelled_by(l.id).changed() {
                self.edits.threads = t;
                self.solver.send(Command::Threads(self.edits.threads));
            }
            ui.end_row();
        });
        if pending {
            self.edits.reset_pending = true;
        }
        ui.label(
            RichText::new(format!(
                "Kernel, scheme and dx rebuild the scene at Reset (box lengths must be whole multiples of dx). \
                 {} threads stepping.",
                self.status.threads
            ))
            .small(),
        );
    }

    fn display_panel(&mut self, ui: &mut egui::Ui) {
        let before = self.picture.display.clone();
        let fields = Field::available_in(self.status.kinds);
        let (mut changed, mut rescale) = (false, false);
        egui::Grid::new("display").num_columns(2).show(ui, |ui| {
            (changed, rescale) = colour_rows(ui, &mut self.picture.display, &fields, self.picture.range);
            changed |= drawing_rows(ui, &mut self.picture.display, self.status.kinds, self.picture.view.dim);
        });
        if self.picture.display.field != before.field {
            self.picture.display.range = default_range(self.picture.display.field);
        }
        if changed {
            self.send_display();
        }
        if self.picture.display != before || rescale {
            self.rescale();
        }
        if let RunState::Diverged(m) = &self.status.state {
            ui.label(RichText::new(m).color(Color32::LIGHT_RED));
        }
    }
}

/// The Display panel's colour rows (field, map, range); (display changed, Rescale pressed).
fn colour_rows(ui: &mut egui::Ui, d: &mut Display, fields: &[Field], range: (f32, f32)) -> (bool, bool) {
    let (mut changed, mut rescale) = (false, false);
    let l = ui.label("Colour by");
    egui::ComboBox::from_id_salt("field")
        .selected_text(d.field.name())
        .show_ui(ui, |ui| {
            for f in fields {
                changed |= ui.selectable_value(&mut d.field, *f, f.name()).changed();
            }
        })
        .response
        .labelled_by(l.id);
    ui.end_row();
    ui.label("Colour map");
    let current = d.map.map_or("by field", |m| m.name());
    egui::ComboBox::from_id_salt("map")
        .selected_text(current)
        .show_ui(ui, |ui| {
            ui.selectable_value(&mut d.map, None, "by field");
            for m in ColorMap::ALL {
                ui.selectable_value(&mut d.map, Some(m), m.name());
            }
        })
        .response
        .labelled_by(l.id);
    ui.end_row();
    ui.label("Range");
    ui.horizontal(|ui| {
        let r = &mut d.range;
        let (lo, hi) = range;
        if ui.radio(matches!(r, RangeMode::Auto), "auto").clicked() {
            *r = RangeMode::Auto;
        }
        if ui.radio(matches!(r, RangeMode::Percentile(_)), "percentile").clicked() {
            *r = RangeMode::Percentile(2.0);
        }
        if ui.radio(matches!(r, RangeMode::Fixed(..)), "fixed").clicked() {
            *r = RangeMode::Fixed(lo, hi);
        }
    });
    ui.end_row();
    ui.label("");
    ui.horizontal(|ui| {
        ui.checkbox(&mut d.hold_range, "hold (only widens)")
            .on_hover_text("while the run goes on the range only widens, so a colour keeps its value");
        if ui.button("Rescale").on_hover_text("fit the range to the particles now").clicked() {
            rescale = true;
        }
    });
    ui.end_row();
    match &mut d.range {
        RangeMode::Percentile(p) => {
            let l = ui.label("Clip each end (%)");
            ui.add(DragValue::new(p).range(0.1..=20.0).speed(0.05)).labelled_by(l.id);
            ui.end_row();
        }
        RangeMode::Fixed(a, b) => {
            let speed = ((*b - *a).abs() * 0.005).max(1e-6);
            ui.label("Range min, max");
            ui.horizontal(|ui| {
                let l = ui.label("min");
                ui.add(DragValue::new(a).speed(speed)).labelled_by(l.id);
                let l = ui.label("max");
                ui.add(DragValue::new(b).speed(speed)).labelled_by(l.id);
            });
            ui.end_row();
        }
        RangeMode::Auto => {}
    }
    (changed, rescale)
}

/// A labelled check box in a two-column grid; true when the user changed it.
fn checkbox_row(ui: &mut egui::Ui, label: &str, value: &mut bool, text: &str, hover: &str) -> bool {
    ui.label(label);
    let changed = ui.checkbox(value, text).on_hover_text(hover).changed();
    ui.end_row();
    changed
}

/// The Display panel's drawing rows (size, kinds shown, walls, deformation, smoothing, clip);
/// true when the frames must carry something else.
fn drawing_rows(ui: &mut egui::Ui, d: &mut Display, kinds: SceneKinds, dim: usize) -> bool {
    let mut changed = false;
    let l = ui.label("Point size (× dx)");
    ui.add(DragValue::new(&mut d.point_size).range(0.2..=4.0).speed(0.01)).labelled_by(l.id);
    ui.end_row();
    ui.label("Show particles");
    ui.horizontal(|ui| {
        let (has, v) = (kinds, &mut d.visible);
        // a box per kind the scene has (walls always: most scenes have them)
        if has.fluid {
            changed |= ui.checkbox(&mut v.water, "water").changed();
        }
        if has.solid {
            changed |= ui.checkbox(&mut v.solid, "soil").changed();
        }
        changed |= ui.checkbox(&mut v.walls, "boundary").changed();
    });
    ui.end_row();
    let hover = "off: walls and the plate in grey, apart from the soil";
    changed |= checkbox_row(ui, "Boundary colour", &mut d.colour_walls, "by the field", hover);
    let l = ui.label("Deformation × (drawn)");
    changed |= ui
        .add(DragValue::new(&mut d.exaggeration).range(1.0..=1000.0).speed(0.2))
        .labelled_by(l.id)
        .on_hover_text("positions drawn at x0 + f u: 10 makes a 15 mm settlement look like 15 cm")
        .changed();
    ui.end_row();
    if d.field.smoothable() {
        let hover = "stresses and pressures drawn as the kernel average of each particle's neighbours \
                     (display only): hides the particle-scale checkerboard";
        changed |= checkbox_row(ui, "Smoothing", &mut d.smooth, "kernel average", hover);
    }
    if dim == 3 {
        let c = &mut d.clip;
        ui.label("Clipping plane");
        ui.horizontal(|ui| {
            ui.checkbox(&mut c.enabled, "on");
            for (k, n) in ["x", "y", "z"].iter().enumerate() {
                ui.radio_value(&mut c.axis, k, *n);
            }
        });
        ui.end_row();
        let l = ui.label("Plane at (fraction of extent)");
        ui.add(DragValue::new(&mut c.fraction).range(0.0..=1.0).speed(0.005)).labelled_by(l.id);
        ui.end_row();
    }
    changed
}

/// An optional value (`None` shown as 0), in `unit` = value / `factor`; true when changed.
fn optional(
    ui: &mut egui::Ui,
    label: &str,
    slot: &mut Option<f64>,
    factor: f64,
    speed: f64,
    range: std::ops::RangeInclusive<f64>,
) -> bool {
    let mut shown = slot.unwrap_or(0.0) / factor;
    let changed = number(ui, label, &mut shown, speed, range);
    if changed {
        *slot = Some(shown * factor);
    }
    changed
}

fn fluid_rows(ui: &mut egui::Ui, spec: &mut MaterialSpec) -> bool {
    let mut changed = optional(ui, "Sound speed c0 (m/s)", &mut spec.sound_speed, 1.0, 0.1, 0.01..=1e4);
    changed |= optional(ui, "Viscosity μ (Pa s)", &mut spec.viscosity, 1.0, 1e-4, 0.0..=1e3);
    changed |= optional(ui, "Artificial viscosity α", &mut spec.alpha, 1.0, 0.001, 0.0..=5.0);
    changed
}

fn solid_rows(ui: &mut egui::Ui, spec: &mut MaterialSpec, kind: MaterialType, name: &str) -> bool {
    let mut changed = false;
    if let (Some(e), Some(nu)) = (&mut spec.young_modulus, &mut spec.poisson_ratio) {
        changed |= scaled(ui, "Young's modulus E (MPa)", e, 1e6, 1e-6..=1e6);
        changed |= number(ui, "Poisson's ratio ν", nu, 0.002, 0.0..=0.499);
    } else if let (Some(k), Some(g)) = (&mut spec.bulk_modulus, &mut spec.shear_modulus) {
        changed |= scaled(ui, "Bulk modulus K (MPa)", k, 1e6, 1e-6..=1e6);
        changed |= scaled(ui, "Shear modulus G (MPa)", g, 1e6, 1e-6..=1e6);
    }
    if kind == MaterialType::Elastic {
        ui.label("Formulation");
        ui.label(match spec.formulation.unwrap_or_default() {
            Formulation::UpdatedLagrangian => "updated Lagrangian",
            Formulation::TotalLagrangian => "total Lagrangian (from the case file)",
        });
        ui.end_row();
    }
    if kind == MaterialType::Soil {
        let speed = (spec.cohesion.unwrap_or(0.0) / 1e3 * 0.005).max(1e-3);
        changed |= optional(ui, "Cohesion c (kPa)", &mut spec.cohesion, 1e3, speed, 0.0..=1e5);
        if let Some(c) = &mut spec.cohesion {
            changed |= slider_row(ui, &format!("{name} cohesion"), c, 1e3, 0.0..=50.0);
        }
        changed |= optional(ui, "Friction angle φ (°)", &mut spec.friction_angle, 1.0, 0.1, 0.0..=89.0);
        if let Some(phi) = &mut spec.friction_angle {
            changed |= slider_row(ui, &format!("{name} friction angle"), phi, 1.0, 0.0..=45.0);
        }
        changed |= optional(ui, "Dilatancy angle ψ (°)", &mut spec.dilatancy_angle, 1.0, 0.1, 0.0..=89.0);
        let l = ui.label("Flow rule");
        let mut rule = spec.flow_rule.unwrap_or_default();
        let before = rule;
        egui::ComboBox::from_id_salt(("flow", name))
            .selected_text(flow_rule_label(rule))
            .show_ui(ui, |ui| {
                for r in [FlowRule::Associated, FlowRule::NonAssociated] {
                    ui.selectable_value(&mut rule, r, flow_rule_label(r));
                }
            })
            .response
            .labelled_by(l.id);
        ui.end_row();
        if rule != before {
            spec.flow_rule = Some(rule);
            changed = true;
        }
    }
    changed
}

/// The preset drop-down of a soil or elastic material; returns the preset picked this frame.
fn preset_menu(ui: &mut egui::Ui, name: &str, spec: &MaterialSpec, all: &[Preset]) -> Option<Preset> {
    if all.is_empty() {
        return None;
    }
    let mut picked = None;
    ui.horizontal(|ui| {
        let l = ui.label("Preset");
        let current = spec.preset.clone().unwrap_or_else(|| "(case values)".into());
        egui::ComboBox::from_id_salt(("preset", name))
            .selected_text(current)
            .width(200.0)
            .show_ui(ui, |ui| {
                for p in all {
                    let k = KerrParams::from_preset(p);
                    let hover = format!(
                        "{}, {}: E = {:.1} MPa, ν = {}, ρ = {:.0} kg/m³, c = {:.1} kPa, φ = {}°, ψ = {}° ({})\n\
                         Kerr: upper springs c = {:.3e} N/m³ (k1 = {} read as kN/m³), lower springs k = {:.3e} N/m³ \
                         (k2 = {} read as kN/m³), shear layer G = {:.3e} N/m ({} read as kN/m); \
                         a 1 m strip: P/w0 = {:.3e} N/m²",
                        p.region,
                        p.soil_type,
                        p.young_modulus / 1e6,
                        p.poisson_ratio,
                        p.density,
                        p.cohesion / 1e3,
                        p.friction_angle,
                        p.dilatancy_angle,
                        p.typical_source,
                        k.c,
                        p.raw.k1_n_per_m2,
                        k.k,
                        p.raw.k2_n_per_m2,
                        k.g,
                        p.raw.g_kn_per_m2,
                        k.strip_stiffness(1.0)
                    );
                    let selected = spec.preset.as_deref() == Some(p.name.as_str());
                    if ui.selectable_label(selected, &p.name).on_hover_text(hover).clicked() {
                        picked = Some(p.clone());
                    }
                }
            })
            .response
            .labelled_by(l.id);
    });
    picked
}

/// Sets a material's values from a preset (E and ν replace K and G).
fn apply_preset(spec: &mut MaterialSpec, p: &Preset) {
    spec.preset = Some(p.name.clone());
    spec.bulk_modulus = None;
    spec.shear_modulus = None;
    for (key, v) in p.values(spec.kind) {
        let slot = match key {
            "density" => {
                spec.density = v;
                continue;
            }
            "young_modulus" => &mut spec.young_modulus,
            "poisson_ratio" => &mut spec.poisson_ratio,
            "cohesion" => &mut spec.cohesion,
            "friction_angle" => &mut spec.friction_angle,
            "dilatancy_angle" => &mut spec.dilatancy_angle,
            _ => continue,
        };
        *slot = Some(v);
    }
}

/// The flow rule as the panel shows it (ψ only matters for the non-associated rule).
fn flow_rule_label(rule: FlowRule) -> &'static str {
    match rule {
        FlowRule::Associated => "associated (ψ = φ)",
        FlowRule::NonAssociated => "non-associated (ψ)",
    }
}
