//! One frame of an episode, for watching a policy (`uav-isac animate`, the Python package's
//! `render_mode="rgb_array"`): the area with the target (true, and the Kalman estimate with its
//! 1-σ ellipse), the UAV and its recent path in the scheme's colour, the users coloured by age
//! with the served ones ringed and a beam line to each, the sensing beam (solid when the slot
//! sensed), and a strip of the slot's numbers. Frames are [`FRAME_PX`] pixels, in the figures'
//! font; the same state always draws the same pixels.

use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;

use super::draw::pe;
use super::style::{font, register_font};
use crate::error::Result;
use uav_isac_sim::env::IsacEnv;
use uav_isac_sim::params::lin_to_db;
use uav_isac_sim::physics::Xy;

/// Width × height of one frame in pixels (one panel; side by side, panels are placed in a row).
pub const FRAME_PX: (u32, u32) = (640, 720);
/// Slots of the UAV's path drawn behind it.
pub const TRAIL_SLOTS: usize = 12;
/// Ages at or above this are drawn in the last colour of the scale.
const AGE_SCALE_MAX: f64 = 20.0;
/// Font scale relative to the figures' 600-dpi text.
const TEXT: f64 = 0.3;

/// What a frame shows besides the environment: the scheme's label and colour, and the path so
/// far (the renderer keeps it across slots).
#[derive(Debug, Clone)]
pub struct FrameRenderer {
    /// The scheme's label, in the frame's corner.
    pub label: String,
    /// The scheme's colour, for the UAV and its path.
    pub color: RGBColor,
    trail: Vec<Xy>,
}

impl FrameRenderer {
    /// A renderer labelled `label`, drawing in `color`.
    pub fn new(label: impl Into<String>, color: RGBColor) -> Self {
        FrameRenderer {
            label: label.into(),
            color,
            trail: Vec::new(),
        }
    }

    /// A renderer that draws the UAV in black (no scheme).
    pub fn plain(label: impl Into<String>) -> Self {
        Self::new(label, BLACK)
    }

    /// Forgets the path and starts a new one at `env`'s UAV (a new episode).
    pub fn restart(&mut self, env: &IsacEnv) {
        self.trail.clear();
        self.record(env);
    }

    /// Notes the UAV's position after a slot (or at the start): the path's next point.
    pub fn record(&mut self, env: &IsacEnv) {
        self.trail.push(env.uav());
        let excess = self.trail.len().saturating_sub(TRAIL_SLOTS + 1);
        self.trail.drain(..excess);
    }

    /// Draws `env` as it is now onto `area`.
    pub fn draw<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        env: &IsacEnv,
    ) -> Result<()> {
        register_font();
        area.fill(&WHITE).map_err(pe)?;
        // A square map, as tall as the frame is wide; the strip takes the rest.
        let (map, strip) = area.split_vertically(FRAME_PX.0);
        self.draw_map(&map, env)?;
        self.draw_strip(&strip, env)
    }

    /// Renders `env` into `rgb`, `FRAME_PX.1` rows of `FRAME_PX.0` RGB pixels.
    pub fn render_rgb(&self, env: &IsacEnv, rgb: &mut [u8]) -> Result<()> {
        let root = BitMapBackend::with_buffer(rgb, FRAME_PX).into_drawing_area();
        self.draw(&root, env)?;
        root.present().map_err(pe)
    }

    fn draw_map<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        env: &IsacEnv,
    ) -> Result<()> {
        let side = env.params().area_m;
        let mut chart = ChartBuilder::on(area)
            .margin(12)
            .x_label_area_size(28)
            .y_label_area_size(44)
            .build_cartesian_2d(0.0..side, 0.0..side)
            .map_err(pe)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .label_style(font(TEXT))
            .x_labels(5)
            .y_labels(5)
            .x_label_formatter(&|v| format!("{v:.0}"))
            .y_label_formatter(&|v| format!("{v:.0}"))
            .draw()
            .map_err(pe)?;
        let started = env.slots_done() > 0;
        let info = env.info();
        let uav = tuple(env.uav());
        if started {
            draw_beams(&mut chart, env, uav)?;
        }
        let kf = env.kf();
        let estimate = kf.position();
        let ellipse = sigma_ellipse(estimate, [kf.cov[(0, 0)], kf.cov[(0, 1)], kf.cov[(1, 1)]]);
        chart
            .draw_series(std::iter::once(PathElement::new(
                ellipse,
                RGBColor(200, 30, 30).stroke_width(2),
            )))
            .map_err(pe)?;
        chart
            .draw_series(std::iter::once(TriangleMarker::new(
                tuple(estimate),
                7,
                RGBColor(200, 30, 30).filled(),
            )))
            .map_err(pe)?;
        let target = env.target_path()[env.slots_done().min(env.target_path().len() - 1)];
        chart
            .draw_series(std::iter::once(Cross::new(
                tuple(target),
                8,
                BLACK.stroke_width(3),
            )))
            .map_err(pe)?;
        for (k, u) in env.users().iter().enumerate() {
            let age = env.aoi()[k] as f64;
            let c = ViridisRGB::get_color_normalized(age.min(AGE_SCALE_MAX), 0.0, AGE_SCALE_MAX);
            chart
                .draw_series(std::iter::once(Circle::new(tuple(*u), 7, c.filled())))
                .map_err(pe)?;
            if started && info.scheduled[k] {
                chart
                    .draw_series(std::iter::once(Circle::new(
                        tuple(*u),
                        11,
                        BLACK.stroke_width(2),
                    )))
                    .map_err(pe)?;
            }
        }
        let trail: Vec<(f64, f64)> = self.trail.iter().map(|p| tuple(*p)).collect();
        chart
            .draw_series(std::iter::once(PathElement::new(
                trail,
                self.color.stroke_width(3),
            )))
            .map_err(pe)?;
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [
                    (uav.0 - side * 0.012, uav.1 - side * 0.012),
                    (uav.0 + side * 0.012, uav.1 + side * 0.012),
                ],
                self.color.filled(),
            )))
            .map_err(pe)?;
        Ok(())
    }

    fn draw_strip<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        env: &IsacEnv,
    ) -> Result<()> {
        let info = env.info();
        let n = env.params().n_slots;
        let snr_th_db = lin_to_db(env.derived().snr_th);
        let lines = if env.slots_done() == 0 {
            vec![
                format!("{}   slot 0/{n} (start)", self.label),
                format!("mean AoI {:.2}", mean_age(env.aoi())),
                String::new(),
            ]
        } else {
            let served = info.scheduled.iter().filter(|&&s| s).count();
            vec![
                format!("{}   slot {}/{n}", self.label, info.slot + 1),
                format!(
                    "mean AoI {:.2}   served {served}/{} (ringed; users by age, dark 0 → yellow {AGE_SCALE_MAX:.0}+)",
                    info.mean_aoi,
                    info.scheduled.len()
                ),
                format!(
                    "SNR_p {:.1} dB vs SNR_th {snr_th_db:.1} dB: {}   ρ_T {:.3}",
                    lin_to_db(info.snr_p),
                    if info.sensed { "sensed" } else { "not sensed" },
                    info.rho_target
                ),
            ]
        };
        for (i, line) in lines.iter().enumerate() {
            area.draw_text(line, &font(TEXT), (16, 8 + 24 * i as i32))
                .map_err(pe)?;
        }
        Ok(())
    }
}

fn tuple(p: Xy) -> (f64, f64) {
    (p[0], p[1])
}

fn mean_age(aoi: &[u32]) -> f64 {
    uav_isac_sim::stats::mean(&aoi.iter().map(|&a| a as f64).collect::<Vec<_>>())
}

/// The 1-σ ellipse of a 2-D Gaussian at `c` with covariance [[a, b], [b, d]] (`[a, b, d]`), as a
/// closed path of 64 points.
fn sigma_ellipse(c: Xy, [a, b, d]: [f64; 3]) -> Vec<(f64, f64)> {
    let mean = (a + d) / 2.0;
    let r = (((a - d) / 2.0).powi(2) + b * b).sqrt();
    let (l1, l2) = ((mean + r).max(0.0).sqrt(), (mean - r).max(0.0).sqrt());
    let theta = 0.5 * (2.0 * b).atan2(a - d);
    (0..=64)
        .map(|i| {
            let t = i as f64 / 64.0 * std::f64::consts::TAU;
            let (x, y) = (l1 * t.cos(), l2 * t.sin());
            (
                c[0] + x * theta.cos() - y * theta.sin(),
                c[1] + x * theta.sin() + y * theta.cos(),
            )
        })
        .collect()
}

/// The slot's beams, under the markers: one line to each served user, one to the sensing
/// beam's point (dashed when the radar did not sense).
fn draw_beams<DB: DrawingBackend>(
    chart: &mut crate::figures::draw::Chart<'_, DB>,
    env: &IsacEnv,
    uav: (f64, f64),
) -> Result<()> {
    let info = env.info();
    for (k, u) in env.users().iter().enumerate() {
        if info.scheduled[k] {
            let line = PathElement::new(vec![uav, tuple(*u)], RGBColor(90, 90, 90).stroke_width(1));
            chart.draw_series(std::iter::once(line)).map_err(pe)?;
        }
    }
    let beam = vec![uav, tuple(info.beam_m)];
    let style = RGBColor(200, 30, 30).stroke_width(2);
    if info.sensed {
        chart
            .draw_series(std::iter::once(PathElement::new(beam, style)))
            .map_err(pe)?;
    } else {
        chart
            .draw_series(std::iter::once(DashedPathElement::new(beam, 8, 6, style)))
            .map_err(pe)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_ellipse_has_the_covariance_axes() {
        // Variances 4 (x) and 1 (y), no correlation: semi-axes 2 and 1 along x and y.
        let e = sigma_ellipse([10.0, 20.0], [4.0, 0.0, 1.0]);
        let max_x = e.iter().map(|p| (p.0 - 10.0).abs()).fold(0.0, f64::max);
        let max_y = e.iter().map(|p| (p.1 - 20.0).abs()).fold(0.0, f64::max);
        assert!(
            (max_x - 2.0).abs() < 1e-9 && (max_y - 1.0).abs() < 1e-2,
            "{max_x} {max_y}"
        );
    }
}
