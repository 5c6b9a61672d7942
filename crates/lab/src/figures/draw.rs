//! Drawing: each figure's panels from plain data (no table is read here). Every drawing
//! function is generic over the plotters backend, so PNG and SVG come from the same code.

use plotters::chart::MeshStyle;
use plotters::coord::ranged1d::Ranged;
use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;

use super::data::SchemeSeries;
use super::style::{font, series_color, Marker};
use crate::schemes::Scheme;
use uav_isac_sim::error::{Error, Result};

/// A drawing error (`figures::render` names the figure).
pub(super) fn pe<E: std::fmt::Debug>(e: E) -> Error {
    Error::plot("", e)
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

/// Average AoI vs a swept parameter, every scheme, 95 % CI error bars.
pub(super) fn draw_aoi_vs<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    data: &SchemeSeries,
    x_desc: &str,
) -> Result<()> {
    let xs: Vec<f64> = {
        let mut v: Vec<f64> = data.values().flatten().map(|p| p.0).collect();
        v.sort_by(f64::total_cmp);
        v.dedup();
        v
    };
    // The swept values are categories, equally spaced as in the paper's figures.
    let index = |x: f64| xs.iter().position(|v| *v == x).unwrap_or(0) as f64;
    let data: SchemeSeries = data
        .iter()
        .map(|(k, v)| {
            (
                k.clone(),
                v.iter().map(|p| (index(p.0), p.1, p.2)).collect(),
            )
        })
        .collect();
    let data = &data;
    root.fill(&WHITE).map_err(pe)?;
    let (x0, x1) = (-0.4, xs.len() as f64 - 0.6);
    let (_, y1) = range(data.values().flatten().map(|p| p.1 + p.2), 0.08);
    let mut chart = ChartBuilder::on(root)
        .margin(50)
        .x_label_area_size(150)
        .y_label_area_size(170)
        // Headroom above the data keeps the legend (upper left) off the curves.
        .build_cartesian_2d(x0..x1, 0.0..(y1 * 1.5).max(1.5))
        .map_err(pe)?;
    house_style(&mut chart.configure_mesh())
        .x_desc(x_desc)
        .y_desc("Average AoI (slots)")
        .x_labels(xs.len().max(2))
        .x_label_formatter(&|x| {
            let i = x.round();
            match xs.get(i as usize) {
                Some(v) if (x - i).abs() < 1e-6 && i >= 0.0 => format!("{v}"),
                _ => String::new(),
            }
        })
        .y_label_formatter(&|y| format!("{y:.0}"))
        .draw()
        .map_err(pe)?;
    for scheme in Scheme::all().filter(|s| data.contains_key(s.name())) {
        let st = super::style::scheme_style(scheme);
        let pts = &data[scheme.name()];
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
        anno.label(scheme.label())
            .legend(move |(x, y)| legend_line(x, y, c, dash));
        chart
            .draw_series(pts.iter().map(|p| {
                ErrorBar::new_vertical(p.0, p.1 - p.2, p.1, p.1 + p.2, st.color.stroke_width(4), 24)
            }))
            .map_err(pe)?;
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
                EmptyElement::at(p)
                    + Polygon::new(vec![(0, r + 4), (r + 4, -r), (-r - 4, -r)], fill)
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
    }
    draw_legend(&mut chart, SeriesLabelPosition::UpperLeft, 0.8)?;
    Ok(())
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

/// One training-curve series: label, colour index, dashed?, points and band (lo, hi).
pub(super) struct Curve {
    pub(super) label: String,
    pub(super) color: RGBColor,
    pub(super) dashed: bool,
    pub(super) points: Vec<(f64, f64)>,
    pub(super) band: Vec<(f64, f64, f64)>,
}

/// Mean episode return vs training steps (log scale), bands over seeds.
pub(super) fn draw_curves<DB: DrawingBackend>(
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
    let mut chart = ChartBuilder::on(root)
        .margin(50)
        .x_label_area_size(150)
        .y_label_area_size(190)
        .build_cartesian_2d((x0..x1 * 1.05).log_scale(), y0..y1)
        .map_err(pe)?;
    house_style(&mut chart.configure_mesh())
        .x_desc("Training steps")
        .y_desc("Mean episode return")
        .y_label_formatter(&|v| format!("{v:.0}"))
        .x_label_formatter(&|x| format!("{x:.0e}"))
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

/// Per σ_req: the SAC UAV path, and the target path and users of the fixed layout.
pub(super) struct Trajectories {
    pub(super) paths: Vec<(f64, Vec<(f64, f64)>)>,
    pub(super) target: Vec<(f64, f64)>,
    pub(super) users: Vec<(f64, f64)>,
}

pub(super) fn draw_trajectories<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    t: &Trajectories,
) -> Result<()> {
    root.fill(&WHITE).map_err(pe)?;
    let mut chart = ChartBuilder::on(root)
        .margin(50)
        .x_label_area_size(150)
        .y_label_area_size(190)
        .build_cartesian_2d(0.0..1600.0, 0.0..1600.0)
        .map_err(pe)?;
    house_style(&mut chart.configure_mesh())
        .x_desc("x (m)")
        .y_desc("y (m)")
        .x_label_formatter(&|v| format!("{v:.0}"))
        .y_label_formatter(&|v| format!("{v:.0}"))
        .draw()
        .map_err(pe)?;
    chart
        .draw_series(DashedLineSeries::new(
            t.target.clone(),
            20,
            14,
            RGBColor(110, 110, 110).stroke_width(5),
        ))
        .map_err(pe)?
        .label("Target path")
        .legend(|(x, y)| legend_line(x, y, RGBColor(110, 110, 110), (20, 14)));
    chart
        .draw_series(t.users.iter().map(|&p| {
            EmptyElement::at(p)
                + Rectangle::new([(-16, -16), (16, 16)], RGBColor(0, 140, 70).filled())
        }))
        .map_err(pe)?
        .label("Users")
        .legend(|(x, y)| {
            Rectangle::new(
                [(x + 39, y - 16), (x + 71, y + 16)],
                RGBColor(0, 140, 70).filled(),
            )
        });
    for (i, (sigma, path)) in t.paths.iter().enumerate() {
        let c = series_color(i);
        chart
            .draw_series(LineSeries::new(path.clone(), c.stroke_width(5)))
            .map_err(pe)?
            .label(format!("SAC, σ_req = {sigma} m"))
            .legend(move |(x, y)| legend_line(x, y, c, (0, 0)));
        if let Some(&start) = path.first() {
            chart
                .draw_series(std::iter::once(Circle::new(start, 12, c.filled())))
                .map_err(pe)?;
        }
    }
    draw_legend(&mut chart, SeriesLabelPosition::UpperRight, 0.7)?;
    Ok(())
}

/// (σ_req, mean SNR_p dB, SNR_th dB, mean SINR dB).
pub(super) fn draw_snr_sinr<DB: DrawingBackend>(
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

/// One UPA size's slot snapshot: users (x, y, Γ dB, ok), UAV (x, y, P_r dBm), target, EIRP grid.
pub(super) struct Snapshot {
    pub(super) m: f64,
    pub(super) users: Vec<(f64, f64, f64, bool)>,
    pub(super) uav: (f64, f64, f64),
    pub(super) target: (f64, f64),
    pub(super) eirp: Vec<(f64, f64, f64)>,
}

pub(super) fn draw_topology<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    s: &Snapshot,
    tag: &str,
) -> Result<()> {
    let mut chart = ChartBuilder::on(area)
        .margin(40)
        .caption(format!("({tag}) Topology, {0}×{0} UPA", s.m), font(1.0))
        .x_label_area_size(120)
        .y_label_area_size(150)
        .build_cartesian_2d(0.0..1600.0, 0.0..1600.0)
        .map_err(pe)?;
    map_axes(
        chart
            .configure_mesh()
            .light_line_style(WHITE)
            .bold_line_style(RGBColor(225, 225, 225).stroke_width(2)),
    )
    .draw()
    .map_err(pe)?;
    let (green, red) = (RGBColor(0, 140, 70), RGBColor(200, 30, 30));
    for &(x, y, g, ok) in &s.users {
        let c = if ok { green } else { red };
        chart
            .draw_series(std::iter::once(
                EmptyElement::at((x, y))
                    + Circle::new((0, 0), 18, c.filled())
                    + Text::new(
                        if g.is_finite() {
                            format!("{g:.1} dB")
                        } else {
                            "no beam".to_string()
                        },
                        (22, -50),
                        font(0.7).color(&c),
                    ),
            ))
            .map_err(pe)?;
    }
    chart
        .draw_series(std::iter::once(Cross::new(
            s.target,
            20,
            RGBColor(110, 110, 110).stroke_width(6),
        )))
        .map_err(pe)?;
    chart
        .draw_series(std::iter::once(
            EmptyElement::at((s.uav.0, s.uav.1))
                + TriangleMarker::new((0, 0), 24, BLACK.filled())
                + Text::new(format!("P_r = {:.1} dBm", s.uav.2), (26, 10), font(0.7)),
        ))
        .map_err(pe)?;
    Ok(())
}

pub(super) fn draw_eirp<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    s: &Snapshot,
    tag: &str,
    range_db: (f64, f64),
) -> Result<()> {
    let (main, bar) = area.split_horizontally(area.dim_in_pixel().0 as i32 - 230);
    let cell = s
        .eirp
        .windows(2)
        .map(|w| (w[1].1 - w[0].1).abs())
        .find(|d| *d > 0.0)
        .unwrap_or(40.0);
    let mut chart = ChartBuilder::on(&main)
        .margin(40)
        .caption(
            format!("({tag}) EIRP footprint, {0}×{0} UPA", s.m),
            font(1.0),
        )
        .x_label_area_size(120)
        .y_label_area_size(150)
        .build_cartesian_2d(0.0..1600.0, 0.0..1600.0)
        .map_err(pe)?;
    map_axes(chart.configure_mesh().disable_mesh())
        .draw()
        .map_err(pe)?;
    let (lo, hi) = range_db;
    let colour = |v: f64| ViridisRGB::get_color_normalized(v.clamp(lo, hi), lo, hi);
    chart
        .draw_series(s.eirp.iter().map(|&(x, y, v)| {
            Rectangle::new(
                [
                    (x - cell / 2.0, y - cell / 2.0),
                    (x + cell / 2.0, y + cell / 2.0),
                ],
                colour(v).filled(),
            )
        }))
        .map_err(pe)?;
    chart
        .draw_series(
            s.users
                .iter()
                .map(|&(x, y, _, _)| Circle::new((x, y), 12, WHITE.stroke_width(4))),
        )
        .map_err(pe)?;
    chart
        .draw_series(std::iter::once(TriangleMarker::new(
            (s.uav.0, s.uav.1),
            18,
            WHITE.filled(),
        )))
        .map_err(pe)?;
    // Colour bar with its scale in dBm.
    let mut cb = ChartBuilder::on(&bar)
        .margin_top(140)
        .margin_bottom(160)
        .margin_right(10)
        .y_label_area_size(0)
        .right_y_label_area_size(150)
        .build_cartesian_2d(0.0..1.0, lo..hi)
        .map_err(pe)?;
    cb.configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_desc("EIRP (dBm)")
        .y_labels(5)
        .y_label_formatter(&|v| format!("{v:.0}"))
        .label_style(font(0.7))
        .axis_desc_style(font(0.8))
        .draw()
        .map_err(pe)?;
    let steps = 60;
    cb.draw_series((0..steps).map(|i| {
        let (a, b) = (
            lo + (hi - lo) * i as f64 / steps as f64,
            lo + (hi - lo) * (i + 1) as f64 / steps as f64,
        );
        Rectangle::new([(0.0, a), (1.0, b)], colour((a + b) / 2.0).filled())
    }))
    .map_err(pe)?;
    Ok(())
}

pub(super) fn draw_snapshots<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    snaps: &[Snapshot],
) -> Result<()> {
    root.fill(&WHITE).map_err(pe)?;
    let all = snaps
        .iter()
        .flat_map(|s| s.eirp.iter().map(|e| e.2))
        .filter(|v| v.is_finite());
    let hi = all.fold(f64::NEG_INFINITY, f64::max);
    let range_db = (hi - 40.0, hi);
    let panels = root.split_evenly((snaps.len(), 2));
    let tags = ["a", "b", "c", "d", "e", "f"];
    for (i, s) in snaps.iter().enumerate() {
        draw_topology(&panels[2 * i], s, tags[(2 * i) % 6])?;
        draw_eirp(&panels[2 * i + 1], s, tags[(2 * i + 1) % 6], range_db)?;
    }
    Ok(())
}
