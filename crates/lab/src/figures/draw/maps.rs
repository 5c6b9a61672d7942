//! The map panels: UAV trajectories, and the topology and EIRP footprint of a snapshot.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::*;

/// Per σ_req: the SAC UAV path, and the target path and users of the fixed layout.
pub(crate) struct Trajectories {
    pub(crate) paths: Vec<(f64, Vec<(f64, f64)>)>,
    pub(crate) target: Vec<(f64, f64)>,
    pub(crate) users: Vec<(f64, f64)>,
}

pub(crate) fn draw_trajectories<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    t: &Trajectories,
) -> Result<()> {
    root.fill(&WHITE).map_err(pe)?;
    // The right margin holds half of the last tick label ("1600") past the plot's edge.
    let mut chart = ChartBuilder::on(root)
        .margin(50)
        .margin_right(120)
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

/// One UPA size's slot snapshot: users (x, y, Γ dB, ok), UAV (x, y, P_r dBm), target, EIRP grid.
pub(crate) struct Snapshot {
    pub(crate) m: f64,
    pub(crate) users: Vec<(f64, f64, f64, bool)>,
    pub(crate) uav: (f64, f64, f64),
    pub(crate) target: (f64, f64),
    pub(crate) eirp: Vec<(f64, f64, f64)>,
}

pub(crate) fn draw_topology<DB: DrawingBackend>(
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

pub(crate) fn draw_eirp<DB: DrawingBackend>(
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

pub(crate) fn draw_snapshots<DB: DrawingBackend>(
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
