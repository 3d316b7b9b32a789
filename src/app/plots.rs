//! Live plots (egui_plot) of the solver's history: kinetic energy against time.

use super::app::TanahApp;
use eframe::egui::{self, RichText};
use egui_plot::{Legend, Line, Plot, PlotPoints};

impl TanahApp {
    pub(super) fn plots(&mut self, ui: &mut egui::Ui) {
        let h = (ui.available_height() - 40.0).max(120.0);
        ui.label(RichText::new("Kinetic energy").strong());
        let unit = if self.scene.dimension == 2 { "J/m" } else { "J" };
        let points: Vec<[f64; 2]> = self.solver.with_history(|hist| hist.kinetic_energy.clone());
        Plot::new("kinetic_energy")
            .height(h)
            .x_axis_label("t (s)")
            .y_axis_label(format!("kinetic energy ({unit})"))
            .legend(Legend::default())
            .show(ui, |p| {
                p.line(Line::new("kinetic energy", PlotPoints::from(points)));
            });
    }
}
