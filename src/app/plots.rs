//! Live plots (egui_plot) of the solver's history: the plate's load against its settlement
//! (when the scene has a plate) and the kinetic energy against time.

use super::tanah_app::TanahApp;
use eframe::egui::{self, RichText};
use egui_plot::{Legend, Line, Plot, PlotPoints};

impl TanahApp {
    pub(super) fn plots(&mut self, ui: &mut egui::Ui) {
        let (ke, plate): (Vec<[f64; 2]>, Vec<[f64; 2]>) = self.solver.with_history(|h| {
            let plate = h.plate.iter().filter(|s| s.time > 0.0).map(|s| [s.settlement, s.pressure / 1e3]).collect();
            (h.kinetic_energy.clone(), plate)
        });
        let has_plate = self.status.plate;
        let total = ui.available_height() - 50.0;
        let h = if has_plate { (total / 2.0 - 20.0).max(120.0) } else { total.max(120.0) };
        if has_plate {
            ui.label(RichText::new("Plate: load against settlement").strong());
            Plot::new("plate_load")
                .height(h)
                .x_axis_label("settlement (m)")
                .y_axis_label("mean contact pressure (kPa)")
                .show(ui, |p| p.line(Line::new("plate", PlotPoints::from(plate))));
        }
        ui.label(RichText::new("Kinetic energy").strong());
        let unit = if self.scene.dimension == 2 { "J/m" } else { "J" };
        Plot::new("kinetic_energy")
            .height(h)
            .x_axis_label("t (s)")
            .y_axis_label(format!("kinetic energy ({unit})"))
            .legend(Legend::default())
            .show(ui, |p| p.line(Line::new("kinetic energy", PlotPoints::from(ke))));
    }
}
