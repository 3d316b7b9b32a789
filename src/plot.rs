//! PNG figures drawn with plotters on its bitmap backend. The text uses the Ubuntu Light
//! face that egui ships (epaint_default_fonts), registered once as "sans-serif", so that no
//! system font (or fontconfig) is needed.

use std::sync::OnceLock;

/// The font family name figures use.
pub const FONT: &str = "sans-serif";

/// Registers [`FONT`] (once); returns an error message if the face cannot be read.
pub fn fonts() -> Result<(), String> {
    static DONE: OnceLock<Result<(), String>> = OnceLock::new();
    DONE.get_or_init(|| {
        plotters::style::register_font(FONT, plotters::style::FontStyle::Normal, epaint_default_fonts::UBUNTU_LIGHT)
            .map_err(|_| "the figure font could not be read".to_string())
    })
    .clone()
}

/// Draws the series labels in the upper right corner (the figures' one legend style) and
/// writes the picture.
pub fn legend_and_present<'a, DB, CT>(
    chart: &mut plotters::chart::ChartContext<'a, DB, CT>,
    root: &plotters::drawing::DrawingArea<DB, plotters::coord::Shift>,
) -> Result<(), String>
where
    DB: plotters::prelude::DrawingBackend + 'a,
    CT: plotters::coord::CoordTranslate,
{
    use plotters::prelude::*;
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .label_font((FONT, 14))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK.mix(0.3))
        .draw()
        .map_err(|x| x.to_string())?;
    root.present().map_err(|x| x.to_string())
}
