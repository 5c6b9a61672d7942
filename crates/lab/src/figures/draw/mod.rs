//! Drawing: each figure's panels from plain data (no table is read here), line charts in
//! `charts`, maps in `maps`, and the axes, legends and ranges they share. Every drawing function
//! is generic over the plotters backend, so PNG and SVG come from the same code.

mod charts;
mod maps;

pub(super) use charts::*;
pub(super) use maps::*;

use plotters::chart::MeshStyle;
use plotters::coord::ranged1d::Ranged;
use plotters::element::DashedPathElement;
use plotters::prelude::*;

use super::style::{font, series_color, Marker};
use crate::error::{Error, Result};

/// A drawing error (`figures::render` names the figure).
pub(crate) fn pe<E: std::fmt::Debug>(e: E) -> Error {
    Error::plot("", e)
}

thread_local! {
    /// The corner note of the figure being drawn on this thread (`figures::render` sets it
    /// from the tables' profile): a figure of a smoke or other non-record profile says so.
    pub(crate) static STAMP: std::cell::RefCell<Option<String>> = const { std::cell::RefCell::new(None) };
}

/// Writes [`STAMP`], when set, in the top right corner of `root`.
pub(crate) fn draw_stamp<DB: DrawingBackend>(
    root: &DrawingArea<DB, plotters::coord::Shift>,
) -> Result<()> {
    let Some(text) = STAMP.with(|s| s.borrow().clone()) else {
        return Ok(());
    };
    let (w, _) = root.dim_in_pixel();
    let style = font(0.75)
        .color(&RGBColor(170, 0, 0))
        .pos(plotters::style::text_anchor::Pos::new(
            plotters::style::text_anchor::HPos::Right,
            plotters::style::text_anchor::VPos::Top,
        ));
    root.draw_text(&text, &style, (w as i32 - 12, 8))
        .map_err(pe)
}

/// Axes of a map panel (ground coordinates in metres) of the snapshot figure.
pub(super) fn map_axes<'m, 'a, 'b, X, Y, DB>(
    mesh: &'m mut MeshStyle<'a, 'b, X, Y, DB>,
) -> &'m mut MeshStyle<'a, 'b, X, Y, DB>
where
    X: Ranged<ValueType = f64>,
    Y: Ranged<ValueType = f64>,
    DB: DrawingBackend,
{
    mesh.x_desc("x (m)")
        .y_desc("y (m)")
        .x_labels(5)
        .y_labels(5)
        .x_label_formatter(&|v| format!("{v:.0}"))
        .y_label_formatter(&|v| format!("{v:.0}"))
        .label_style(font(0.8))
        .axis_desc_style(font(0.9))
        .axis_style(BLACK.stroke_width(3))
}

/// The axis and grid style every figure uses: white minor lines, light-grey major lines, the
/// serif font at 0.9 (ticks) and 1.0 (axis titles), heavy axes.
pub(super) fn house_style<'m, 'a, 'b, X: Ranged, Y: Ranged, DB: DrawingBackend>(
    mesh: &'m mut MeshStyle<'a, 'b, X, Y, DB>,
) -> &'m mut MeshStyle<'a, 'b, X, Y, DB> {
    mesh.light_line_style(WHITE)
        .bold_line_style(RGBColor(225, 225, 225).stroke_width(2))
        .label_style(font(0.9))
        .axis_desc_style(font(1.0))
        .axis_style(BLACK.stroke_width(3))
}

/// A chart on f64 axes, the kind every figure draws.
pub(crate) type Chart<'a, DB> = ChartContext<
    'a,
    DB,
    plotters::coord::cartesian::Cartesian2d<
        plotters::coord::types::RangedCoordf64,
        plotters::coord::types::RangedCoordf64,
    >,
>;

/// The legend box every single-axis figure uses.
pub(super) fn draw_legend<'a, DB: DrawingBackend + 'a, CT: plotters::coord::CoordTranslate>(
    chart: &mut ChartContext<'a, DB, CT>,
    position: SeriesLabelPosition,
    font_scale: f64,
) -> Result<()> {
    chart
        .configure_series_labels()
        .legend_area_size(LEGEND_LINE_PX + 30)
        .position(position)
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK.stroke_width(2))
        .label_font(font(font_scale))
        .margin(15)
        .draw()
        .map_err(pe)
}

/// Length of a legend's sample line; the legend reserves a little more.
const LEGEND_LINE_PX: i32 = 110;

pub(super) fn range(values: impl Iterator<Item = f64>, pad: f64) -> (f64, f64) {
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
        (a.min(v), b.max(v))
    });
    let (lo, hi) = if lo.is_finite() { (lo, hi) } else { (0.0, 1.0) };
    let span = (hi - lo).max(1e-9);
    (lo - pad * span, hi + pad * span)
}

/// A legend line, dashed like its series (dash = (0, _) is solid).
pub(super) fn legend_line(
    x: i32,
    y: i32,
    c: RGBColor,
    dash: (u32, u32),
) -> DashedPathElement<std::vec::IntoIter<(i32, i32)>, u32> {
    let (on, off) = if dash.0 == 0 {
        (100, 0)
    } else {
        (dash.0.min(40), dash.1.min(30))
    };
    DashedPathElement::new(
        vec![(x, y), (x + LEGEND_LINE_PX, y)],
        on,
        off,
        c.stroke_width(6),
    )
}
