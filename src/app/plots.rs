//! Live plots (egui_plot) of the solver's history: the plate's curve (when the scene has a
//! plate) and the kinetic energy against time. An impact plate shows its settlement against
//! time, a driven plate its load against its settlement; a case with `[kerr]` draws the Kerr
//! model's curve for the same plate beside the SPH one.

use super::tanah_app::TanahApp;
use crate::case::scene::PlateModeSpec;
use crate::kerr::Prediction;
use eframe::egui::{self, RichText};
use egui_plot::{Legend, Line, Plot, PlotPoints, VLine};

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
    /// plate, mean contact pressure (kPa) against settlement (m) for a driven one.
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
                rows.map(|s| [s.settlement, s.pressure / 1e3]).collect()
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
                let w = sph.iter().map(|p| p[0]).fold(0.0, f64::max);
                vec![[0.0, 0.0], [w, k.value(0.0, w) / k.width / 1e3]]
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
                x_label: "settlement (m)",
                y_label: "mean contact pressure (kPa)",
                sph,
                kerr: kerr_curve,
            }
        }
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
                .x_axis_label(c.x_label)
                .y_axis_label(c.y_label)
                .include_x(0.0)
                .include_y(0.0);
            if !c.kerr.is_empty() {
                plot = plot.legend(Legend::default());
            }
            let impact = c.x_label.starts_with("t ");
            plot.show(ui, |p| {
                p.line(Line::new("SPH", PlotPoints::from(c.sph)));
                if !c.kerr.is_empty() {
                    p.line(Line::new("Kerr", PlotPoints::from(c.kerr)));
                }
                // each live change where it happened: at its time (impact) or settlement
                for (t, w, label) in &markers {
                    let x = if impact { Some(*t) } else { *w };
                    if let Some(x) = x {
                        p.vline(VLine::new(label.as_str(), x).color(marker_colour));
                    }
                }
            });
        }
        ui.label(RichText::new("Kinetic energy").strong());
        let unit = if self.scene.dimension == 2 { "J/m" } else { "J" };
        Plot::new("kinetic_energy")
            .height(h)
            .include_x(0.0)
            .include_y(0.0)
            .x_axis_label("t (s)")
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
