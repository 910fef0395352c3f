//! The figures' one font, DejaVu Sans (bundled, so that a figure is the same on every
//! machine), and plotters' errors as the crate's.

use plotters::style::FontStyle;

pub(crate) const FONT: &str = "DejaVu Sans";
pub(crate) fn register_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        // The bundled font is valid TTF; a failure would only lose text, so it is ignored.
        let _ = plotters::style::register_font(FONT, FontStyle::Normal, dejavu::sans::regular());
    });
}

/// A plotters error as a figure error.
pub(crate) fn err<E: std::fmt::Debug>(e: E) -> crate::Error {
    crate::error::error!("drawing failed: {e:?}")
}
