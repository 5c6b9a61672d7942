//! The line charts: AoI against a parameter, training curves, SNR_p and SINR against σ_req.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::*;

/// One line of an "AoI versus a parameter" chart: its legend label, look and (x, mean, CI).
#[derive(Clone)]
pub(crate) struct Series {
    pub label: String,
    pub style: crate::figures::style::SchemeStyle,
    pub points: Vec<(f64, f64, f64)>,
    /// A lower bound: drawn as a shaded region from 0 up to its values (what no scheme can
    /// reach), beneath the schemes' lines.
    pub floor: bool,
}

/// Lines of mean AoI with 95 % error bars against categorical x values, in the given order;
/// `note` (what the bars are) is the legend's last row.
pub(crate) fn draw_series_vs<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    series: &[Series],
    x_desc: &str,
    y_desc: &str,
    note: Option<&str>,
) -> Result<()> {
    draw_series_ticked(root, series, x_desc, y_desc, None, note)
}

/// [`draw_series_vs`] with the i-th category's tick labelled `ticks[i]` (its x value when
/// `ticks` is None).
pub(crate) fn draw_series_ticked<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    series: &[Series],
    x_desc: &str,
    y_desc: &str,
    ticks: Option<&[String]>,
    note: Option<&str>,
) -> Result<()> {
    let xs: Vec<f64> = {
        let mut v: Vec<f64> = series.iter().flat_map(|s| &s.points).map(|p| p.0).collect();
        v.sort_by(f64::total_cmp);
        v.dedup();
        v
    };
    // The swept values are categories, equally spaced as in the paper's figures.
    let index = |x: f64| xs.iter().position(|v| *v == x).unwrap_or(0) as f64;
    let indexed: Vec<Vec<(f64, f64, f64)>> = series
        .iter()
        .map(|s| s.points.iter().map(|p| (index(p.0), p.1, p.2)).collect())
        .collect();
    root.fill(&WHITE).map_err(pe)?;
    let (x0, x1) = (-0.4, xs.len() as f64 - 0.6);
    let (_, y1) = range(indexed.iter().flatten().map(|p| p.1 + p.2), 0.08);
    let y_top = (y1 * 1.5).max(if y1 < 1.0 { 0.0 } else { 1.5 });
    let y_top = y_top.max(legend_headroom(root, series, &indexed, (x0, x1), note));
    // Small ranges (gaps of a fraction of a slot) need a decimal on the axis.
    let decimals = if y_top < 3.0 { 1 } else { 0 };
    let mut chart = ChartBuilder::on(root)
        .margin(50)
        .x_label_area_size(150)
        .y_label_area_size(170)
        // Headroom above the data keeps the legend (upper left) off the curves.
        .build_cartesian_2d(x0..x1, 0.0..y_top)
        .map_err(pe)?;
    house_style(&mut chart.configure_mesh())
        .x_desc(x_desc)
        .y_desc(y_desc)
        .x_labels(xs.len().max(2))
        .x_label_formatter(&|x| {
            let i = x.round();
            match (xs.get(i as usize), ticks.and_then(|t| t.get(i as usize))) {
                (Some(_), Some(t)) if (x - i).abs() < 1e-6 && i >= 0.0 => t.clone(),
                (Some(v), None) if (x - i).abs() < 1e-6 && i >= 0.0 => format!("{v}"),
                _ => String::new(),
            }
        })
        .y_label_formatter(&|y| format!("{y:.*}", tick_decimals(*y, decimals)))
        .draw()
        .map_err(pe)?;
    draw_floors(&mut chart, series, &indexed)?;
    for (s, pts) in series.iter().zip(&indexed).filter(|(s, _)| !s.floor) {
        let st = s.style;
        let stroke = st.color.stroke_width(6);
        let line: Vec<(f64, f64)> = pts.iter().map(|p| (p.0, p.1)).collect();
        let anno = if st.dash.0 == 0 {
            chart
                .draw_series(LineSeries::new(line.clone(), stroke))
                .map_err(pe)?
        } else {
            chart
                .draw_series(DashedLineSeries::new(
                    line.clone(),
                    st.dash.0,
                    st.dash.1,
                    stroke,
                ))
                .map_err(pe)?
        };
        let (c, dash) = (st.color, st.dash);
        anno.label(s.label.as_str())
            .legend(move |(x, y)| legend_line(x, y, c, dash));
        chart
            .draw_series(pts.iter().map(|p| {
                ErrorBar::new_vertical(p.0, p.1 - p.2, p.1, p.1 + p.2, st.color.stroke_width(4), 24)
            }))
            .map_err(pe)?;
        draw_markers(&mut chart, &line, &st)?;
    }
    if let Some(note) = note {
        chart
            .draw_series(std::iter::empty::<EmptyElement<(f64, f64), DB>>())
            .map_err(pe)?
            .label(note)
            .legend(|(x, y)| EmptyElement::at((x, y)));
    }
    draw_legend(&mut chart, SeriesLabelPosition::UpperLeft, 0.8)?;
    Ok(())
}

/// The top of the y axis at which the legend (upper left, one row per series and the note)
/// covers no data: every point (with its error bar) under the legend's width, and the
/// segments leaving them, stay below its bottom edge. Estimated from the legend's font size
/// and the labels' lengths; at most 4 × the data's top.
fn legend_headroom<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    series: &[Series],
    indexed: &[Vec<(f64, f64, f64)>],
    (x0, x1): (f64, f64),
    note: Option<&str>,
) -> f64 {
    // The plot area (the chart's margins and label areas off) and the legend at font 0.8.
    let (w, h) = root.dim_in_pixel();
    let (plot_w, plot_h) = ((w as f64 - 270.0).max(1.0), (h as f64 - 250.0).max(1.0));
    let row_px = 0.8 * crate::figures::style::FONT_PX * 1.26;
    let labels = series.iter().map(|s| s.label.as_str()).chain(note);
    let (rows, chars) = labels.fold((0usize, 0usize), |(r, c), l| {
        (r + 1, c.max(l.chars().count()))
    });
    let legend_h = rows as f64 * row_px + 45.0;
    let legend_w = chars as f64 * 0.45 * 0.8 * crate::figures::style::FONT_PX + 200.0;
    let covered_x = x0 + legend_w / plot_w * (x1 - x0) + 1.0;
    let free = (1.0 - legend_h / plot_h).max(0.25);
    let top = indexed
        .iter()
        .flatten()
        .filter(|p| p.0 <= covered_x)
        .map(|p| p.1 + p.2)
        .fold(0.0, f64::max);
    let all_top = indexed
        .iter()
        .flatten()
        .map(|p| p.1 + p.2)
        .fold(0.0, f64::max);
    (top * 1.04 / free).min(4.0 * all_top)
}

/// The series drawn as floors (a bound): each a shaded region under its line.
fn draw_floors<DB: DrawingBackend>(
    chart: &mut crate::figures::draw::Chart<'_, DB>,
    series: &[Series],
    indexed: &[Vec<(f64, f64, f64)>],
) -> Result<()> {
    for (s, pts) in series.iter().zip(indexed).filter(|(s, _)| s.floor) {
        let c = s.style.color;
        let mut poly: Vec<(f64, f64)> = pts.iter().map(|p| (p.0, p.1)).collect();
        poly.push((pts.last().map_or(0.0, |p| p.0), 0.0));
        poly.push((pts.first().map_or(0.0, |p| p.0), 0.0));
        chart
            .draw_series(std::iter::once(Polygon::new(poly, c.mix(0.22).filled())))
            .map_err(pe)?
            .label(s.label.as_str())
            .legend(move |(x, y)| {
                Rectangle::new(
                    [(x, y - 18), (x + LEGEND_LINE_PX, y + 18)],
                    c.mix(0.22).filled(),
                )
            });
        chart
            .draw_series(LineSeries::new(
                pts.iter().map(|p| (p.0, p.1)),
                c.stroke_width(3),
            ))
            .map_err(pe)?;
    }
    Ok(())
}

/// Each point of `line` marked in `st`'s marker.
fn draw_markers<DB: DrawingBackend>(
    chart: &mut crate::figures::draw::Chart<'_, DB>,
    line: &[(f64, f64)],
    st: &crate::figures::style::SchemeStyle,
) -> Result<()> {
    let (fill, r) = (st.color.filled(), 14);
    match st.marker {
        Marker::Circle => chart.draw_series(line.iter().map(|&p| Circle::new(p, r, fill))),
        Marker::Square => chart.draw_series(
            line.iter()
                .map(|&p| EmptyElement::at(p) + Rectangle::new([(-r, -r), (r, r)], fill)),
        ),
        Marker::Triangle => {
            chart.draw_series(line.iter().map(|&p| TriangleMarker::new(p, r + 4, fill)))
        }
        Marker::TriangleDown => chart.draw_series(line.iter().map(|&p| {
            EmptyElement::at(p) + Polygon::new(vec![(0, r + 4), (r + 4, -r), (-r - 4, -r)], fill)
        })),
        Marker::Diamond => chart.draw_series(line.iter().map(|&p| {
            EmptyElement::at(p)
                + Polygon::new(vec![(0, -r - 4), (r + 4, 0), (0, r + 4), (-r - 4, 0)], fill)
        })),
        Marker::Cross => chart.draw_series(
            line.iter()
                .map(|&p| Cross::new(p, r + 2, st.color.stroke_width(5))),
        ),
    }
    .map_err(pe)?;
    Ok(())
}

/// Two [`draw_series_vs`] charts side by side (left and right halves of `root`), `note` in the
/// left one's legend.
pub(crate) fn draw_panels_vs<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    series: [&[Series]; 2],
    x_desc: &str,
    y_desc: [&str; 2],
    note: Option<&str>,
) -> Result<()> {
    let (left, right) = root.split_horizontally(root.dim_in_pixel().0 / 2);
    draw_series_vs(&left, series[0], x_desc, y_desc[0], note)?;
    draw_series_vs(&right, series[1], x_desc, y_desc[1], None)
}

/// One panel of [`draw_grid_vs`]: its lines, its category ticks and its x axis title.
pub(crate) type Panel = (Vec<Series>, Vec<String>, String);

/// A grid of [`draw_series_ticked`] charts: `panels[r][c]` = (series, ticks, x title) in row
/// r, column c, all with y title `y_desc`.
pub(crate) fn draw_grid_vs<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    panels: &[Vec<Panel>],
    y_desc: &str,
) -> Result<()> {
    let cols = panels.iter().map(Vec::len).max().unwrap_or(1);
    let areas = root.split_evenly((panels.len(), cols));
    for (r, row) in panels.iter().enumerate() {
        for (c, (series, ticks, x_desc)) in row.iter().enumerate() {
            let area = &areas[r * cols + c];
            draw_series_ticked(area, series, x_desc, y_desc, Some(ticks), None)?;
        }
    }
    Ok(())
}

/// One training-curve series: label, colour index, dashed?, points and band (lo, hi).
pub(crate) struct Curve {
    pub(crate) label: String,
    pub(crate) color: RGBColor,
    pub(crate) dashed: bool,
    pub(crate) points: Vec<(f64, f64)>,
    pub(crate) band: Vec<(f64, f64, f64)>,
}

/// Mean episode return vs training steps (log scale), bands over seeds.
pub(crate) fn draw_curves<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    curves: &[Curve],
) -> Result<()> {
    root.fill(&WHITE).map_err(pe)?;
    let xs = curves.iter().flat_map(|c| c.points.iter().map(|p| p.0));
    let (x0, x1) = xs.fold((f64::INFINITY, 0f64), |(a, b), x| (a.min(x), b.max(x)));
    let (x0, x1) = if x0.is_finite() {
        (x0.max(1.0), x1.max(x0 * 10.0))
    } else {
        (1.0, 10.0)
    };
    let (y0, y1) = range(
        curves
            .iter()
            .flat_map(|c| c.band.iter().flat_map(|b| [b.1, b.2])),
        0.05,
    );
    // Returns reach four digits and a sign ("−1000"): the label area leaves the axis title
    // clear of them.
    let mut chart = ChartBuilder::on(root)
        .margin(50)
        .x_label_area_size(150)
        .y_label_area_size(260)
        .build_cartesian_2d((x0..x1 * 1.05).log_scale(), y0..y1)
        .map_err(pe)?;
    house_style(&mut chart.configure_mesh())
        .x_desc("Training steps")
        .y_desc("Mean episode return")
        .y_label_formatter(&|v| format!("{v:.0}"))
        .x_label_formatter(&|x| power_of_ten(*x))
        .draw()
        .map_err(pe)?;
    for c in curves {
        if c.band.iter().any(|b| b.2 > b.1) {
            let mut poly: Vec<(f64, f64)> = c.band.iter().map(|b| (b.0, b.2)).collect();
            poly.extend(c.band.iter().rev().map(|b| (b.0, b.1)));
            chart
                .draw_series(std::iter::once(Polygon::new(
                    poly,
                    c.color.mix(0.18).filled(),
                )))
                .map_err(pe)?;
        }
        let stroke = c.color.stroke_width(5);
        let anno = if c.dashed {
            chart
                .draw_series(DashedLineSeries::new(c.points.clone(), 30, 18, stroke))
                .map_err(pe)?
        } else {
            chart
                .draw_series(LineSeries::new(c.points.clone(), stroke))
                .map_err(pe)?
        };
        let (col, dash) = (c.color, if c.dashed { (30, 18) } else { (0, 0) });
        anno.label(c.label.clone())
            .legend(move |(x, y)| legend_line(x, y, col, dash));
    }
    draw_legend(&mut chart, SeriesLabelPosition::LowerRight, 0.65)?;
    Ok(())
}

/// (σ_req, mean SNR_p dB, SNR_th dB, mean SINR dB).
pub(crate) fn draw_snr_sinr<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    rows: &[(f64, f64, f64, f64)],
) -> Result<()> {
    root.fill(&WHITE).map_err(pe)?;
    let (y0, y1) = range(rows.iter().flat_map(|r| [r.1, r.2]), 0.1);
    let y0 = y0 - 0.35 * (y1 - y0); // room for the legend below the data
    let (s0, s1) = range(rows.iter().map(|r| r.3), 0.3);
    let mut chart = ChartBuilder::on(root)
        .margin(50)
        .x_label_area_size(150)
        .y_label_area_size(170)
        .right_y_label_area_size(240)
        .build_cartesian_2d((0.08..5.0).log_scale(), y0..y1)
        .map_err(pe)?
        .set_secondary_coord((0.08..5.0).log_scale(), s0..s1);
    house_style(&mut chart.configure_mesh())
        .x_desc("σ_req (m)")
        .y_desc("Radar SNR_p (dB)")
        .x_label_formatter(&|v| {
            if rows.iter().any(|r| (r.0 - v).abs() < 1e-9 * r.0.max(1.0)) {
                format!("{v}")
            } else {
                String::new()
            }
        })
        .y_label_formatter(&|v| format!("{v:.0}"))
        .draw()
        .map_err(pe)?;
    chart
        .configure_secondary_axes()
        .y_desc("Average user SINR (dB)")
        .y_label_formatter(&|v| format!("{v:.1}"))
        .label_style(font(0.9))
        .axis_desc_style(font(1.0))
        .axis_style(BLACK.stroke_width(3))
        .draw()
        .map_err(pe)?;
    let snr: Vec<(f64, f64)> = rows.iter().map(|r| (r.0, r.1)).collect();
    let th: Vec<(f64, f64)> = rows.iter().map(|r| (r.0, r.2)).collect();
    let sinr: Vec<(f64, f64)> = rows.iter().map(|r| (r.0, r.3)).collect();
    let (k, b, r) = (
        RGBColor(0, 0, 0),
        RGBColor(0, 90, 181),
        RGBColor(200, 30, 30),
    );
    chart
        .draw_series(LineSeries::new(snr.clone(), k.stroke_width(6)))
        .map_err(pe)?
        .label("SNR_p (left)")
        .legend(move |(x, y)| legend_line(x, y, k, (0, 0)));
    chart
        .draw_series(snr.iter().map(|&p| Circle::new(p, 14, k.filled())))
        .map_err(pe)?;
    chart
        .draw_series(DashedLineSeries::new(th, 20, 14, r.stroke_width(5)))
        .map_err(pe)?
        .label("SNR_th (left)")
        .legend(move |(x, y)| legend_line(x, y, r, (20, 14)));
    chart
        .draw_secondary_series(LineSeries::new(sinr.clone(), b.stroke_width(6)))
        .map_err(pe)?
        .label("SINR (right)")
        .legend(move |(x, y)| legend_line(x, y, b, (0, 0)));
    chart
        .draw_secondary_series(
            sinr.iter()
                .map(|&p| EmptyElement::at(p) + Rectangle::new([(-14, -14), (14, 14)], b.filled())),
        )
        .map_err(pe)?;
    draw_legend(&mut chart, SeriesLabelPosition::LowerLeft, 0.8)?;
    Ok(())
}

/// A log axis tick as 10ⁿ (a power of ten), else no label.
pub(crate) fn power_of_ten(x: f64) -> String {
    const SUP: [char; 10] = ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'];
    let e = x.log10();
    if !(x > 0.0) || (e - e.round()).abs() > 1e-9 {
        return String::new();
    }
    let e = e.round() as i64;
    let digits: String = e
        .unsigned_abs()
        .to_string()
        .chars()
        .map(|d| SUP[d.to_digit(10).unwrap_or(0) as usize])
        .collect();
    format!("10{}{digits}", if e < 0 { "⁻" } else { "" })
}

/// Decimals for a tick label at `y`: at least `min`, and as many (up to 2) as the value needs,
/// so ticks half a unit apart do not print the same label twice.
fn tick_decimals(y: f64, min: usize) -> usize {
    (min..=2)
        .find(|&d| {
            let scaled = y * 10f64.powi(d as i32);
            (scaled - scaled.round()).abs() < 1e-6
        })
        .unwrap_or(2)
}

#[cfg(test)]
mod tests {
    #[test]
    fn log_ticks_read_as_powers_of_ten() {
        assert_eq!(super::power_of_ten(100.0), "10²");
        assert_eq!(super::power_of_ten(1e13), "10¹³");
        assert_eq!(super::power_of_ten(0.01), "10⁻²");
        assert_eq!(super::power_of_ten(1.0), "10⁰");
        assert_eq!(super::power_of_ten(300.0), "");
    }
}
