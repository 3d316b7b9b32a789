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
