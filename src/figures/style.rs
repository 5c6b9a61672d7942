//! One look for every figure: IEEE single-column size, the shipped serif font, and a fixed
//! colour / marker / dash per scheme that stays distinguishable in greyscale.

use plotters::prelude::*;

/// 3.5 in × 2.6 in at 600 dpi.
pub const SIZE_PX: (u32, u32) = (2100, 1560);
/// 8 pt at 600 dpi.
pub const FONT_PX: f64 = 67.0;
pub const FONT: &str = "serif";
static FONT_BYTES: &[u8] = include_bytes!("../../assets/fonts/DejaVuSerif.ttf");

/// Registers the shipped serif font with plotters (once).
pub fn register_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        // The font is compiled in; registration fails only for a corrupt file, which the
        // figure tests would catch.
        let _ = plotters::style::register_font(FONT, FontStyle::Normal, FONT_BYTES);
    });
}

/// Marker shapes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Marker {
    Circle,
    Square,
    Triangle,
    TriangleDown,
    Diamond,
    Cross,
}

/// How one scheme is drawn (each scheme's is in `crate::schemes::REGISTRY`).
#[derive(Debug, Clone, Copy)]
pub struct SchemeStyle {
    pub color: RGBColor,
    pub marker: Marker,
    /// Dash length and gap in px (0 = solid).
    pub dash: (u32, u32),
}

/// A sequence of distinct colours for series that are not schemes (parameter values).
pub fn series_color(i: usize) -> RGBColor {
    const C: [RGBColor; 6] = [
        RGBColor(0, 0, 0),
        RGBColor(0, 90, 181),
        RGBColor(200, 30, 30),
        RGBColor(0, 140, 70),
        RGBColor(150, 90, 0),
        RGBColor(120, 0, 140),
    ];
    C[i % C.len()]
}

pub fn font(scale: f64) -> TextStyle<'static> {
    (FONT, FONT_PX * scale).into_font().color(&BLACK)
}
