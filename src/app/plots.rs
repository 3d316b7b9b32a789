//! Live plots (egui_plot) of the solver's history: the plate's curve (when the scene has a
//! plate) and the kinetic energy against time. An impact plate shows its settlement against
//! time, a driven plate its load against its settlement; a case with `[kerr]` draws the Kerr
//! model's curve for the same plate beside the SPH one.

use super::tanah_app::TanahApp;
use crate::case::scene::PlateModeSpec;
use crate::kerr::Prediction;
use eframe::egui::{self, RichText};
use egui_plot::{AxisHints, GridMark, HLine, Legend, Line, Plot, PlotPoints, VLine};

/// A tick label with as many decimals as the tick spacing needs (0.002, 0.004, ... rather
/// than 0.0, 0.0, ...), in plain notation.
pub fn tick_label(mark: GridMark, _range: &std::ops::RangeInclusive<f64>) -> String {
    let step = mark.step_size.abs().max(1e-12);
    let decimals = (-step.log10().floor()).clamp(0.0, 9.0) as usize;
    let v = if mark.value.abs() < 1e-3 * step { 0.0 } else { mark.value };
    format!("{v:.decimals$}")
}

/// The x axis of the side plots: labelled ticks every 18 points or more (egui_plot's 60 leaves
/// a 250-point plot with "0" alone; a label that does not fit its spacing is still skipped).
fn x_axis<'a>(label: &'a str) -> Vec<AxisHints<'a>> {
    vec![AxisHints::new_x().label(label).formatter(tick_label).label_spacing(18.0..=30.0)]
}

/// The plate plot's data: title, axis labels, the SPH curve and the Kerr curve (empty
/// without `[kerr]`).
#[derive(Clone, Debug, PartialEq)]
pub struct PlateCurves {
    /// Plot title.
    pub title: String,
    /// x-axis label.
    pub x_label: &'static str,
    /// y-axis label.
    pub y_label: &'static str,
    /// The SPH plate's curve.
    pub sph: Vec<[f64; 2]>,
    /// The Kerr model's curve for the same plate.
    pub kerr: Vec<[f64; 2]>,
}

impl TanahApp {
    /// The plate curves of the history so far: settlement (mm) against time for an impact
    /// plate, mean contact pressure (kPa) against settlement (mm) for a driven one.
    pub fn plate_curves(&self) -> PlateCurves {
        let kerr = Prediction::from_scene(self.scene());
        let impact = self.scene().plate.as_ref().is_some_and(|p| p.mode == PlateModeSpec::Impact);
        let with = if kerr.is_some() { " (SPH and Kerr)" } else { "" };
        let start = self.scene().plate.as_ref().map_or(0.0, |p| p.start);
        let sph: Vec<[f64; 2]> = self.solver().with_history(|h| {
            // from the plate's start: the settling before it would draw a line at zero settlement
            let rows = h.plate.iter().filter(|s| s.time > 0.0 && s.time >= start);
            if impact {
                rows.map(|s| [s.time, 1e3 * s.settlement]).collect()
            } else {
                rows.map(|s| [1e3 * s.settlement, s.pressure / 1e3]).collect()
            }
        });
        let kerr_curve = match &kerr {
            Some(k) if impact => {
                // the model from the plate's start to the last SPH time, finely enough to show its cycles
                let t_end = sph.last().map_or(k.start, |p| p[0]);
                let n = 400;
                (0..=n)
                    .map(|i| k.start + (t_end - k.start).max(0.0) * i as f64 / n as f64)
                    .map(|t| [t, 1e3 * k.value(t, 0.0)])
                    .collect()
            }
            Some(k) => {
                let w = 1e-3 * sph.iter().map(|p| p[0]).fold(0.0, f64::max);
                vec![[0.0, 0.0], [1e3 * w, k.value(0.0, w) / k.width / 1e3]]
            }
            None => Vec::new(),
        };
        if impact {
            PlateCurves {
                title: format!("Plate: settlement against time{with}"),
                x_label: "t (s)",
                y_label: "settlement (mm)",
                sph,
                kerr: kerr_curve,
            }
        } else {
            PlateCurves {
                title: format!("Plate: load against settlement{with}"),
                x_label: "settlement (mm)",
                y_label: "mean contact pressure (kPa)",
                sph,
                kerr: kerr_curve,
            }
        }
    }

    /// The load plot's reference line for a driven strip plate on soil (2D): the bearing
    /// pressure q_u = c N_c + ½ γ B N_γ of the layer right under the plate's middle, with the
    /// plate's width B (Terzaghi's superposition, Prandtl-Reissner N_c, Vesić N_γ; a surface
    /// footing on that layer alone, so a stronger or weaker layer below moves the real
    /// plateau). The formula assumes level ground: soil must extend one plate width beyond
    /// each edge at the plate's base (not so on an embankment's crest, whose slopes fail
    /// first). Returns (q_u in kPa, legend text); None for impact plates, 3D, no soil, or no
    /// level ground beside the plate.
    pub fn bearing_reference(&self) -> Option<(f64, String)> {
        use crate::case::scene::{MaterialType, Shape};
        let scene = self.scene();
        let plate = scene.plate.as_ref()?;
        if scene.dimension != 2 || plate.mode == PlateModeSpec::Impact {
            return None;
        }
        let Shape::Box { min, max } = &plate.shape else { return None };
        let (x, y) = (0.5 * (min[0] + max[0]), min[1] - 0.5 * scene.solver.dx);
        let b = max[0] - min[0];
        let inside_at = |shape: &Shape, x: f64| match shape {
            Shape::Box { min, max } => min[0] <= x && x <= max[0] && min[1] <= y && y <= max[1],
            Shape::Polygon { points } => crate::case::scene::inside_polygon(points, x, y),
            Shape::Container { .. } => false,
        };
        let soil_at = |x: f64| {
            scene.regions.iter().any(|r| {
                inside_at(&r.shape, x) && scene.materials.get(&r.material).is_some_and(|m| m.kind == MaterialType::Soil)
            })
        };
        let region = scene.regions.iter().find(|r| inside_at(&r.shape, x))?;
        let (name, m) = scene.materials.get_key_value(&region.material)?;
        if m.kind != MaterialType::Soil || !soil_at(min[0] - b) || !soil_at(max[0] + b) {
            return None;
        }
        let (c, phi) = (m.cohesion?, m.friction_angle.unwrap_or(0.0));
        let g = scene.solver.gravity.iter().map(|v| v * v).sum::<f64>().sqrt();
        let q = crate::validate::reference::strip_bearing_capacity(c, phi, m.density * g, b) / 1e3;
        let text = format!(
            "bearing capacity of `{name}` (c = {:.1} kPa, φ = {phi:.0}°, B = {b} m): q_u = c N_c + ½γB N_γ = {q:.0} kPa",
            c / 1e3
        );
        Some((q, text))
    }

    /// The live changes applied so far: (time, settlement, label), for the plots' markers.
    pub fn change_markers(&self) -> Vec<(f64, Option<f64>, String)> {
        self.solver().with_history(|h| h.markers.iter().map(|m| (m.time, m.settlement, m.label.clone())).collect())
    }

    pub(super) fn plots(&mut self, ui: &mut egui::Ui) {
        let ke: Vec<[f64; 2]> = self.solver.with_history(|h| h.kinetic_energy.clone());
        let markers = self.change_markers();
        let marker_colour = egui::Color32::from_rgb(255, 214, 102);
        let has_plate = self.status.plate;
        let total = ui.available_height() - 50.0;
        let h = if has_plate { (total / 2.0 - 20.0).max(120.0) } else { total.max(120.0) };
        if has_plate {
            let c = self.plate_curves();
            ui.label(RichText::new(&c.title).strong());
            if let Some(phase) = self.phase() {
                ui.label(RichText::new(phase).color(egui::Color32::from_rgb(255, 214, 102)));
            }
            // empty plots start at the origin, not at negative ranges
            let mut plot = Plot::new("plate_load")
                .height(h)
                .custom_x_axes(x_axis(c.x_label))
                .y_axis_label(c.y_label)
                .include_x(0.0)
                .include_y(0.0)
                .include_x(if c.sph.len() < 2 { 1.0 } else { 0.0 })
                .include_y(if c.sph.len() < 2 { 10.0 } else { 0.0 })
                .y_axis_formatter(tick_label);
            if !c.kerr.is_empty() {
                plot = plot.legend(Legend::default());
            }
            let impact = c.x_label.starts_with("t ");
            let reference = self.bearing_reference();
            if let Some((_, text)) = &reference {
                plot = plot.legend(Legend::default());
                ui.label(RichText::new(text).small().color(egui::Color32::from_rgb(120, 200, 255)));
            }
            plot.show(ui, |p| {
                p.line(Line::new("SPH", PlotPoints::from(c.sph)));
                if !c.kerr.is_empty() {
                    p.line(Line::new("Kerr", PlotPoints::from(c.kerr)));
                }
                if let Some((q, _)) = &reference {
                    let name = format!("q_u {q:.0} kPa");
                    p.hline(HLine::new(name, *q).color(egui::Color32::from_rgb(120, 200, 255)));
                }
                // each live change where it happened: at its time (impact) or settlement
                for (t, w, label) in &markers {
                    let x = if impact { Some(*t) } else { w.map(|w| 1e3 * w) };
                    if let Some(x) = x {
                        p.vline(VLine::new(label.as_str(), x).color(marker_colour));
                    }
                }
            });
        }
        ui.label(RichText::new("Kinetic energy").strong());
        let unit = if self.scene().dimension == 2 { "J/m" } else { "J" };
        Plot::new("kinetic_energy")
            .height(h)
            .include_x(0.0)
            .include_y(0.0)
            .custom_x_axes(x_axis("t (s)"))
            .y_axis_formatter(tick_label)
            // before the first samples: 0 ... 0.1 s and 0 ... 1, not -0.5 ... 0.5
            .include_x(if ke.len() < 2 { 0.1 } else { 0.0 })
            .include_y(if ke.len() < 2 { 1.0 } else { 0.0 })
            .y_axis_label(format!("kinetic energy ({unit})"))
            .legend(Legend::default())
            .show(ui, |p| {
                p.line(Line::new("kinetic energy", PlotPoints::from(ke)));
                for (t, _, label) in &markers {
                    p.vline(VLine::new(label.as_str(), *t).color(marker_colour));
                }
            });
    }
}
