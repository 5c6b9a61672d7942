//! One look for every figure: IEEE single-column size, the shipped serif font, and a fixed
//! colour / marker / dash per scheme (its descriptor's, `schemes::look`) that stays
//! distinguishable in greyscale.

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

use crate::schemes::look::style;
pub use crate::schemes::look::{Marker, SchemeStyle};

/// How `scheme` is drawn (its descriptor's style).
pub fn scheme_style(scheme: Scheme) -> SchemeStyle {
    scheme.style()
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
