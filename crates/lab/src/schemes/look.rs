//! How a scheme is drawn in every figure, as plain data: its colour, marker and dash. Each
//! scheme's descriptor carries its look; `figures::style` draws with it.

use plotters::style::RGBColor;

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

/// A look from its colour's RGB, its marker and its dash.
pub const fn style(rgb: (u8, u8, u8), marker: Marker, dash: (u32, u32)) -> SchemeStyle {
    SchemeStyle {
        color: RGBColor(rgb.0, rgb.1, rgb.2),
        marker,
        dash,
    }
}
