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
#[derive(Debug, Clone, Copy)]
pub enum Marker {
    Circle,
    Square,
    Triangle,
    Diamond,
    Cross,
}

/// How one scheme is drawn.
#[derive(Debug, Clone, Copy)]
pub struct SchemeStyle {
    pub label: &'static str,
    pub color: RGBColor,
    pub marker: Marker,
    /// Dash length and gap in px (0 = solid).
    pub dash: (u32, u32),
}

/// The style of a scheme (unknown names get a neutral grey).
pub fn scheme_style(scheme: &str) -> SchemeStyle {
    match scheme {
        "sac" => SchemeStyle {
            label: "SAC (proposed)",
            color: RGBColor(0, 0, 0),
            marker: Marker::Circle,
            dash: (0, 0),
        },
        "a2c" => SchemeStyle {
            label: "A2C",
            color: RGBColor(0, 90, 181),
            marker: Marker::Square,
            dash: (40, 20),
        },
        "sags" => SchemeStyle {
            label: "SAGS",
            color: RGBColor(200, 30, 30),
            marker: Marker::Triangle,
            dash: (12, 12),
        },
        "kf-rand" => SchemeStyle {
            label: "KF-RAND",
            color: RGBColor(0, 140, 70),
            marker: Marker::Diamond,
            dash: (40, 12),
        },
        "kf-follow" => SchemeStyle {
            label: "KF-FOLLOW (ours)",
            color: RGBColor(150, 90, 0),
            marker: Marker::Cross,
            dash: (6, 18),
        },
        _ => SchemeStyle {
            label: "other",
            color: RGBColor(120, 120, 120),
            marker: Marker::Circle,
            dash: (0, 0),
        },
    }
}

/// Scheme order in legends.
pub const SCHEME_ORDER: [&str; 5] = ["sac", "a2c", "sags", "kf-rand", "kf-follow"];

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
