//! The one font the PNG pictures are drawn with, embedded in the binary so a report
//! needs no system fonts: DejaVu Sans (Bitstream Vera licence with DejaVu's public
//! domain changes; `font/LICENSE.DejaVu`), copied from Debian 12's
//! `fonts-dejavu-core` 2.37-6. SVG pictures name the family `sans-serif` and leave the
//! glyphs to the viewer.

use std::sync::Once;

use plotters::style::FontStyle;

/// The family every picture's text uses.
pub const FAMILY: &str = "sans-serif";

static FONT: &[u8] = include_bytes!("font/DejaVuSans.ttf");
static REGISTER: Once = Once::new();

/// Register the embedded font with plotters' text rasterizer (once per process).
pub fn register() {
    REGISTER.call_once(|| {
        // The embedded file is a valid TrueType font (the tests render text with it);
        // were it not, the pictures would have no text, which the tests would see.
        let _ = plotters::style::register_font(FAMILY, FontStyle::Normal, FONT);
    });
}
