//! Drawing each figure on both backends. Every drawing function is generic over the plotters
//! backend, so PNG and SVG come from the same code.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use plotters::chart::MeshStyle;
use plotters::coord::ranged1d::Ranged;
use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;

use super::data::{aoi_by_scheme, smooth, SchemeSeries, Table};
use super::style::{font, register_font, series_color, Marker, SIZE_PX};
use super::FigureDef;
use crate::schemes::Scheme;
use crate::sweep::collect::suffix;
use uav_isac_sim::error::{Error, Result};

/// A drawing error (`figures::render` names the figure).
fn pe<E: std::fmt::Debug>(e: E) -> Error {
    Error::plot("", e)
}

/// Renders `$draw` (a closure taking `&DrawingArea<_, Shift>`) to `<out>/<name>.png` and `.svg`,
/// each through a temporary file and a rename. The closure text is expanded once per backend.
macro_rules! both {
    ($out:expr, $name:expr, $draw:expr) => {
        both_sized!($out, $name, SIZE_PX, $draw)
    };
}

/// [`both!`] at a given pixel size; each file is written atomically (`io::write_atomic_path`).
macro_rules! both_sized {
    ($out:expr, $name:expr, $size:expr, $draw:expr) => {{
        let (out, name): (&Path, &str) = ($out, $name);
        let png = out.join(format!("{name}.png"));
        uav_isac_sim::io::write_atomic_path(&png, |tmp| {
            let root = BitMapBackend::new(tmp, $size).into_drawing_area();
            ($draw)(&root)?;
            root.present().map_err(pe)
        })?;
        let svg = out.join(format!("{name}.svg"));
        uav_isac_sim::io::write_atomic_path(&svg, |tmp| {
            let root = SVGBackend::new(tmp, $size).into_drawing_area();
            ($draw)(&root)?;
            root.present().map_err(pe)
        })?;
        Ok::<Vec<PathBuf>, Error>(vec![png, svg])
    }};
}

/// Axes of a map panel (ground coordinates in metres) of the snapshot figure.
fn map_axes<'m, 'a, 'b, X, Y, DB>(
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
fn house_style<'m, 'a, 'b, X: Ranged, Y: Ranged, DB: DrawingBackend>(
    mesh: &'m mut MeshStyle<'a, 'b, X, Y, DB>,
) -> &'m mut MeshStyle<'a, 'b, X, Y, DB> {
    mesh.light_line_style(WHITE)
        .bold_line_style(RGBColor(225, 225, 225).stroke_width(2))
        .label_style(font(0.9))
        .axis_desc_style(font(1.0))
        .axis_style(BLACK.stroke_width(3))
}

/// The legend box every single-axis figure uses.
fn draw_legend<'a, DB: DrawingBackend + 'a, CT: plotters::coord::CoordTranslate>(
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

fn range(values: impl Iterator<Item = f64>, pad: f64) -> (f64, f64) {
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
        (a.min(v), b.max(v))
    });
    let (lo, hi) = if lo.is_finite() { (lo, hi) } else { (0.0, 1.0) };
    let span = (hi - lo).max(1e-9);
    (lo - pad * span, hi + pad * span)
}

/// Average AoI vs a swept parameter, every scheme, 95 % CI error bars.
fn draw_aoi_vs<DB: DrawingBackend>(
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
fn legend_line(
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
struct Curve {
    label: String,
    color: RGBColor,
    dashed: bool,
    points: Vec<(f64, f64)>,
    band: Vec<(f64, f64, f64)>,
}

/// Mean episode return vs training steps (log scale), bands over seeds.
fn draw_curves<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, curves: &[Curve]) -> Result<()> {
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

/// The training curves of SAC and A2C at every value of `param` in a `_curves` table.
fn training_curves(t: &Table, param: &str, label: impl Fn(f64) -> String) -> Result<Vec<Curve>> {
    let (scheme, x, steps, ret, seed) = (
        t.schemes()?,
        t.f64s(param)?,
        t.f64s("env_steps")?,
        t.f64s("return")?,
        t.f64s("train_seed")?,
    );
    // (scheme, param) → seed → [(steps, return)] in file order (episode order).
    let mut groups: BTreeMap<(String, u64), BTreeMap<u64, Vec<(f64, f64)>>> = BTreeMap::new();
    for i in 0..t.height() {
        groups
            .entry((scheme[i].clone(), x[i].to_bits()))
            .or_default()
            .entry(seed[i].to_bits())
            .or_default()
            .push((steps[i], ret[i]));
    }
    let params: Vec<u64> = {
        let mut v: Vec<u64> = groups.keys().map(|k| k.1).collect();
        v.sort_by(|a, b| f64::from_bits(*a).total_cmp(&f64::from_bits(*b)));
        v.dedup();
        v
    };
    let mut curves = Vec::new();
    for ((s, xb), seeds) in &groups {
        let n = seeds.values().map(|v| v.len()).min().unwrap_or(0);
        if n == 0 {
            continue;
        }
        let w = (n / 40).max(1);
        let smoothed: Vec<Vec<f64>> = seeds
            .values()
            .map(|v| smooth(&v[..n].iter().map(|p| p.1).collect::<Vec<_>>(), w))
            .collect();
        let steps_of = &seeds.values().next().unwrap()[..n];
        let stride = (n / 400).max(1);
        let idx: Vec<usize> = (0..n).step_by(stride).collect();
        let points = idx
            .iter()
            .map(|&i| {
                (
                    steps_of[i].0,
                    smoothed.iter().map(|s| s[i]).sum::<f64>() / smoothed.len() as f64,
                )
            })
            .collect();
        let band = idx
            .iter()
            .map(|&i| {
                let (lo, hi) = smoothed
                    .iter()
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), s| {
                        (a.min(s[i]), b.max(s[i]))
                    });
                (steps_of[i].0, lo, hi)
            })
            .collect();
        let ci = params.iter().position(|p| p == xb).unwrap_or(0);
        curves.push(Curve {
            label: format!(
                "{}, {}",
                s.parse::<Scheme>()?.label().split(' ').next().unwrap_or(s),
                label(f64::from_bits(*xb))
            ),
            color: series_color(ci),
            dashed: s != "sac",
            points,
            band,
        });
    }
    Ok(curves)
}

/// Per σ_req: the SAC UAV path, and the target path and users of the fixed layout.
struct Trajectories {
    paths: Vec<(f64, Vec<(f64, f64)>)>,
    target: Vec<(f64, f64)>,
    users: Vec<(f64, f64)>,
}

fn draw_trajectories<DB: DrawingBackend>(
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
fn draw_snr_sinr<DB: DrawingBackend>(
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
struct Snapshot {
    m: f64,
    users: Vec<(f64, f64, f64, bool)>,
    uav: (f64, f64, f64),
    target: (f64, f64),
    eirp: Vec<(f64, f64, f64)>,
}

fn draw_topology<DB: DrawingBackend>(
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

fn draw_eirp<DB: DrawingBackend>(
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

fn draw_snapshots<DB: DrawingBackend>(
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

/// A figure's rendering: (figure, results directory, output directory) → files written.
pub type Render = fn(&FigureDef, &Path, &Path) -> Result<Vec<PathBuf>>;

/// An "average AoI versus a swept parameter" figure from the sweep's table.
fn aoi_vs(
    fig: &FigureDef,
    results: &Path,
    out: &Path,
    param: &str,
    x_desc: &str,
) -> Result<Vec<PathBuf>> {
    register_font();
    let t = Table::sweep_eval(results, fig.sweep)?;
    let data = aoi_by_scheme(&t, param)?;
    both!(out, fig.name, |root| draw_aoi_vs(root, &data, x_desc))
}

pub fn aoi_vs_gamma_th(fig: &FigureDef, results: &Path, out: &Path) -> Result<Vec<PathBuf>> {
    aoi_vs(fig, results, out, "gamma_th_db", "SINR threshold Γ_th (dB)")
}
pub fn aoi_vs_sigma_req(fig: &FigureDef, results: &Path, out: &Path) -> Result<Vec<PathBuf>> {
    aoi_vs(
        fig,
        results,
        out,
        "sigma_req_m",
        "Position accuracy threshold σ_req (m)",
    )
}
pub fn aoi_vs_upa(fig: &FigureDef, results: &Path, out: &Path) -> Result<Vec<PathBuf>> {
    aoi_vs(fig, results, out, "mx", "UPA size M_x = M_y")
}
pub fn aoi_vs_users(fig: &FigureDef, results: &Path, out: &Path) -> Result<Vec<PathBuf>> {
    aoi_vs(fig, results, out, "k_users", "Number of users K")
}

/// Training curves of a sweep, one per value of `param`.
fn training(
    fig: &FigureDef,
    results: &Path,
    out: &Path,
    param: &str,
    label: fn(f64) -> String,
) -> Result<Vec<PathBuf>> {
    register_font();
    let t = Table::load(
        results,
        &format!("{}{}", fig.sweep, suffix::CURVES),
        fig.sweep,
    )?;
    let curves = training_curves(&t, param, label)?;
    both!(out, fig.name, |root| draw_curves(root, &curves))
}

pub fn training_gamma_th(fig: &FigureDef, results: &Path, out: &Path) -> Result<Vec<PathBuf>> {
    training(fig, results, out, "gamma_th_db", |v| {
        format!("Γ_th = {v} dB")
    })
}
pub fn training_upa(fig: &FigureDef, results: &Path, out: &Path) -> Result<Vec<PathBuf>> {
    training(fig, results, out, "mx", |v| format!("{v}×{v}"))
}

/// The SAC rows of the trajectories sweep's traces, by σ_req.
struct SacTraces {
    t: Table,
    user: Vec<f64>,
    slot: Vec<f64>,
    by_sigma: BTreeMap<u64, Vec<usize>>,
    sigmas: Vec<f64>,
}

fn sac_traces(fig: &FigureDef, results: &Path) -> Result<SacTraces> {
    let t = Table::load(
        results,
        &format!("{}{}", fig.sweep, suffix::TRACES),
        fig.sweep,
    )?;
    let (scheme, sigma) = (t.schemes()?, t.f64s("sigma_req_m")?);
    let mut by_sigma: BTreeMap<u64, Vec<usize>> = BTreeMap::new();
    for i in (0..t.height()).filter(|&i| scheme[i] == "sac") {
        by_sigma.entry(sigma[i].to_bits()).or_default().push(i);
    }
    if by_sigma.is_empty() {
        return Err(Error::table(&t.path, "no SAC rows"));
    }
    let mut sigmas: Vec<f64> = by_sigma.keys().map(|b| f64::from_bits(*b)).collect();
    sigmas.sort_by(f64::total_cmp);
    Ok(SacTraces {
        user: t.f64s("user")?,
        slot: t.f64s("slot")?,
        t,
        by_sigma,
        sigmas,
    })
}

pub fn trajectories(fig: &FigureDef, results: &Path, out: &Path) -> Result<Vec<PathBuf>> {
    register_font();
    let SacTraces {
        t,
        user,
        slot,
        by_sigma,
        sigmas,
    } = sac_traces(fig, results)?;
    let (ux, uy, tx, ty, ax, ay) = (
        t.f64s("uav_x")?,
        t.f64s("uav_y")?,
        t.f64s("target_x")?,
        t.f64s("target_y")?,
        t.f64s("user_x")?,
        t.f64s("user_y")?,
    );
    let first = &by_sigma[&sigmas[0].to_bits()];
    let mut target: Vec<(f64, f64, f64)> = first
        .iter()
        .filter(|&&i| user[i] == 0.0)
        .map(|&i| (slot[i], tx[i], ty[i]))
        .collect();
    target.sort_by(|a, b| a.0.total_cmp(&b.0));
    let max_user = first.iter().map(|&i| user[i] as usize).max().unwrap_or(0);
    let users: Vec<(f64, f64)> = (0..=max_user)
        .filter_map(|k| {
            first
                .iter()
                .find(|&&i| user[i] as usize == k)
                .map(|&i| (ax[i], ay[i]))
        })
        .collect();
    let paths = sigmas
        .iter()
        .map(|s| {
            let mut p: Vec<(f64, f64, f64)> = by_sigma[&s.to_bits()]
                .iter()
                .filter(|&&i| user[i] == 0.0)
                .map(|&i| (slot[i], ux[i], uy[i]))
                .collect();
            p.sort_by(|a, b| a.0.total_cmp(&b.0));
            (*s, p.into_iter().map(|q| (q.1, q.2)).collect())
        })
        .collect();
    let data = Trajectories {
        paths,
        target: target.into_iter().map(|q| (q.1, q.2)).collect(),
        users,
    };
    both!(out, fig.name, |root| draw_trajectories(root, &data))
}

/// Radar SNR_p and user SINR per σ_req; the SNR_th line comes from the sweep's own
/// parameters (the bandwidth sets σ0).
pub fn snr_sinr_vs_sigma_req(fig: &FigureDef, results: &Path, out: &Path) -> Result<Vec<PathBuf>> {
    register_font();
    let SacTraces {
        t,
        user,
        by_sigma,
        sigmas,
        ..
    } = sac_traces(fig, results)?;
    let (snr, sinr) = (t.f64s("snr_p")?, t.f64s("sinr")?);
    let sigma0 = uav_isac_sim::physics::radar::sigma0_m(t.sweep_base_params()?.bandwidth_hz);
    let rows: Vec<(f64, f64, f64, f64)> = sigmas
        .iter()
        .map(|s| {
            let idx = &by_sigma[&s.to_bits()];
            let per_slot: Vec<f64> = idx
                .iter()
                .filter(|&&i| user[i] == 0.0)
                .map(|&i| snr[i])
                .collect();
            let snr_db = uav_isac_sim::params::lin_to_db(uav_isac_sim::stats::mean(&per_slot));
            let sinr_db = uav_isac_sim::params::lin_to_db(
                idx.iter().map(|&i| sinr[i]).sum::<f64>() / idx.len() as f64,
            );
            let th_db = uav_isac_sim::params::lin_to_db(
                uav_isac_sim::physics::radar::snr_threshold(sigma0, *s),
            );
            (*s, snr_db, th_db, sinr_db)
        })
        .collect();
    both!(out, fig.name, |root| draw_snr_sinr(root, &rows))
}

pub fn snapshots(fig: &FigureDef, results: &Path, out: &Path) -> Result<Vec<PathBuf>> {
    register_font();
    let t = Table::load(
        results,
        &format!("{}{}", fig.sweep, suffix::SNAPSHOTS),
        fig.sweep,
    )?;
    let (kind, x, y, value, m) = (
        t.strs("kind")?,
        t.f64s("x")?,
        t.f64s("y")?,
        t.f64s("value")?,
        t.f64s("mx")?,
    );
    let ok = t.f64s("ok")?;
    let mut sizes: Vec<f64> = m.clone();
    sizes.sort_by(f64::total_cmp);
    sizes.dedup();
    let snaps: Vec<Snapshot> = sizes
        .iter()
        .map(|&size| {
            let rows: Vec<usize> = (0..t.height()).filter(|&i| m[i] == size).collect();
            let kind = &kind;
            let of = |k: &'static str| {
                rows.iter()
                    .copied()
                    .filter(move |&i| kind[i] == k)
                    .collect::<Vec<usize>>()
                    .into_iter()
            };
            Snapshot {
                m: size,
                users: of("user")
                    .map(|i| (x[i], y[i], value[i], ok[i] > 0.5))
                    .collect(),
                uav: of("uav")
                    .map(|i| (x[i], y[i], value[i]))
                    .next()
                    .unwrap_or_default(),
                target: of("target")
                    .map(|i| (x[i], y[i]))
                    .next()
                    .unwrap_or_default(),
                eirp: of("eirp").map(|i| (x[i], y[i], value[i])).collect(),
            }
        })
        .collect();
    both_sized!(
        out,
        fig.name,
        (2 * SIZE_PX.0, snaps.len() as u32 * SIZE_PX.0),
        |root| draw_snapshots(root, &snaps)
    )
}
