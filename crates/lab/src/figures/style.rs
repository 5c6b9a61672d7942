//! One look for every figure: IEEE single-column size, the shipped serif font, and a fixed
//! colour / marker / dash per scheme that stays distinguishable in greyscale.

use plotters::prelude::*;

use crate::schemes::{Scheme, Shown};

/// 3.5 in × 2.6 in at 600 dpi.
pub const SIZE_PX: (u32, u32) = (2100, 1560);
/// 8 pt at 600 dpi.
pub const FONT_PX: f64 = 67.0;
/// The font family of every figure.
pub const FONT: &str = "serif";
static FONT_BYTES: &[u8] = include_bytes!("../../../../assets/fonts/DejaVuSerif.ttf");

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
    /// A filled circle.
    Circle,
    /// A filled square.
    Square,
    /// A triangle pointing up.
    Triangle,
    /// A triangle pointing down.
    TriangleDown,
    /// A diamond.
    Diamond,
    /// A cross.
    Cross,
}

/// How one scheme is drawn.
#[derive(Debug, Clone, Copy)]
pub struct SchemeStyle {
    /// The scheme's colour.
    pub color: RGBColor,
    /// The scheme's marker.
    pub marker: Marker,
    /// Dash length and gap in px (0 = solid).
    pub dash: (u32, u32),
}

const fn style(rgb: (u8, u8, u8), marker: Marker, dash: (u32, u32)) -> SchemeStyle {
    SchemeStyle {
        color: RGBColor(rgb.0, rgb.1, rgb.2),
        marker,
        dash,
    }
}

/// Each registered scheme's look, by scheme name (a test checks that every scheme has one and
/// that they differ in colour and dash).
pub const SCHEME_STYLES: [(&str, SchemeStyle); 11] = [
    ("sac", style((0, 0, 0), Marker::Circle, (0, 0))),
    ("a2c", style((0, 90, 181), Marker::Square, (40, 20))),
    ("sags", style((200, 30, 30), Marker::Triangle, (12, 12))),
    ("kf-rand", style((0, 140, 70), Marker::Diamond, (40, 12))),
    ("kf-follow", style((150, 90, 0), Marker::Cross, (6, 18))),
    (
        "kf-greedy",
        style((120, 0, 140), Marker::TriangleDown, (24, 8)),
    ),
    (
        "kf-lookahead",
        style((0, 150, 170), Marker::Square, (30, 6)),
    ),
    ("kf-robust", style((170, 0, 60), Marker::Diamond, (18, 4))),
    ("kf-search", style((60, 60, 200), Marker::Cross, (10, 3))),
    ("rsac", style((230, 120, 0), Marker::Circle, (4, 6))),
    // Drawn as a shaded floor (`draw_series_vs`), not as a policy's line.
    ("bound", style((110, 110, 110), Marker::Square, (2, 10))),
];

/// How `scheme` is drawn.
pub fn scheme_style(scheme: Scheme) -> SchemeStyle {
    SCHEME_STYLES
        .iter()
        .find(|(name, _)| *name == scheme.name())
        .map(|(_, st)| *st)
        .unwrap_or_else(|| panic!("scheme {scheme} has no entry in SCHEME_STYLES"))
}

/// The automatic looks of external schemes (`schemes::external`), in declaration order: each
/// differs from every registered scheme's in colour and dash (a test checks it); past the
/// last, they repeat.
const EXTERNAL_STYLES: [SchemeStyle; 4] = [
    style((220, 0, 120), Marker::Triangle, (50, 10)),
    style((90, 150, 0), Marker::Diamond, (16, 4)),
    style((30, 60, 110), Marker::Cross, (60, 20)),
    style((170, 110, 90), Marker::Circle, (8, 8)),
];

/// How a shown scheme is drawn: a registered one in its own style, an external one in the
/// automatic style of its place among the declared ones.
pub fn shown_style(scheme: &Shown) -> SchemeStyle {
    match scheme {
        Shown::Registered(s) => scheme_style(*s),
        Shown::External(_, i) => EXTERNAL_STYLES[i % EXTERNAL_STYLES.len()],
    }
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

/// The figures' font at `scale` × the base size.
pub fn font(scale: f64) -> TextStyle<'static> {
    (FONT, FONT_PX * scale).into_font().color(&BLACK)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_scheme_has_its_own_style() {
        let all: Vec<Scheme> = Scheme::all().collect();
        assert_eq!(all.len(), SCHEME_STYLES.len(), "a style without a scheme");
        for (i, &a) in all.iter().enumerate() {
            for &b in &all[i + 1..] {
                let (sa, sb) = (scheme_style(a), scheme_style(b));
                assert!(
                    sa.color != sb.color && sa.dash != sb.dash,
                    "{a} and {b} must differ in colour and dash"
                );
            }
            for (i, e) in EXTERNAL_STYLES.iter().enumerate() {
                let sa = scheme_style(a);
                assert!(
                    sa.color != e.color && sa.dash != e.dash,
                    "{a} and external style {i}"
                );
            }
        }
        for (i, a) in EXTERNAL_STYLES.iter().enumerate() {
            for b in &EXTERNAL_STYLES[i + 1..] {
                assert!(a.color != b.color && a.dash != b.dash);
            }
        }
    }
}
