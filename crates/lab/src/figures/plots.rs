//! The registered figures: each loads its tables through the results contract, turns them into
//! the plain data of its panels, and hands that to the drawing functions of `draw`, on both
//! backends.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use plotters::prelude::*;

use super::data::SchemeSeries;
use super::data::{aoi_by_scheme, best_known, gaps_by_scheme, smooth, sweep_base_params};
use super::draw::*;
use super::style::{register_font, series_color, shown_style, SIZE_PX};
use super::FigureDef;
use crate::error::{Error, Result};
use crate::results::columns::{curve, eval, job, snapshot as snap, trace};
use crate::results::table::Table;
use crate::results::SweepTable;
use crate::schemes::{self, Scheme, Shown};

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
            draw_stamp(&root)?;
            root.present().map_err(pe)
        })?;
        let svg = out.join(format!("{name}.svg"));
        uav_isac_sim::io::write_atomic_path(&svg, |tmp| {
            let root = SVGBackend::new(tmp, $size).into_drawing_area();
            ($draw)(&root)?;
            draw_stamp(&root)?;
            root.present().map_err(pe)
        })?;
        Ok::<Vec<PathBuf>, Error>(vec![png, svg])
    }};
}

/// The schemes whose training the paper's training-curve figures show (R-SAC starts at the
/// planner's return and stays there; its curves are in the `_curves` tables).
const TRAINING_FIGURE_SCHEMES: [&str; 2] = [schemes::sac::SCHEME.name, schemes::a2c::SCHEME.name];

/// The training curves of SAC and A2C at every value of `param` in a `_curves` table.
fn training_curves(t: &Table, param: &str, label: impl Fn(f64) -> String) -> Result<Vec<Curve>> {
    let (scheme, x, steps, ret, seed) = (
        t.schemes()?,
        t.f64s(param)?,
        t.f64s(curve::ENV_STEPS)?,
        t.f64s(curve::RETURN)?,
        t.f64s(job::TRAIN_SEED)?,
    );
    // (scheme, param) → seed → [(steps, return)] in file order (episode order).
    type BySeed = BTreeMap<u64, Vec<(f64, f64)>>;
    let mut groups: BTreeMap<(String, u64), BySeed> = BTreeMap::new();
    for i in (0..t.height()).filter(|&i| TRAINING_FIGURE_SCHEMES.contains(&scheme[i].as_str())) {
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
            dashed: s != schemes::sac::SCHEME.name,
            points,
            band,
        });
    }
    Ok(curves)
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
    let series = scheme_series(&t.shown()?, &aoi_by_scheme(&t, param)?);
    let note = interval_note(&t, "95 % CI")?;
    both!(out, fig.name, |root| draw_series_vs(
        root,
        &series,
        x_desc,
        "Average AoI (slots)",
        Some(&note)
    ))
}

/// What a figure's error bars are (`what`: `95 % CI`, `paired 95 % CI`) and over how many
/// evaluation episodes per point (the table's distinct episode seeds).
fn interval_note(t: &Table, what: &str) -> Result<String> {
    let mut seeds: Vec<u64> = t.f64s(eval::SEED)?.iter().map(|s| s.to_bits()).collect();
    seeds.sort_unstable();
    seeds.dedup();
    Ok(format!("bars: {what}, {} episodes per point", seeds.len()))
}

/// One line per scheme of `data`, in legend order, each in its look (the bound as a floor).
fn scheme_series(shown: &[Shown], data: &SchemeSeries) -> Vec<Series> {
    shown
        .iter()
        .filter(|s| data.contains_key(s.name()))
        .map(|s| Series {
            label: s.label().to_string(),
            style: shown_style(s),
            points: data[s.name()].clone(),
            floor: s.is_bound(),
        })
        .collect()
}

/// Average AoI against Γ_th (Fig. aoi_vs_gamma_th).
pub fn aoi_vs_gamma_th(fig: &FigureDef, results: &Path, out: &Path) -> Result<Vec<PathBuf>> {
    aoi_vs(fig, results, out, "gamma_th_db", "SINR threshold Γ_th (dB)")
}
/// Average AoI against σ_req (Fig. aoi_vs_sigma_req).
pub fn aoi_vs_sigma_req(fig: &FigureDef, results: &Path, out: &Path) -> Result<Vec<PathBuf>> {
    aoi_vs(
        fig,
        results,
        out,
        "sigma_req_m",
        "Position accuracy threshold σ_req (m)",
    )
}
/// Average AoI against the UPA size M (Fig. aoi_vs_upa).
pub fn aoi_vs_upa(fig: &FigureDef, results: &Path, out: &Path) -> Result<Vec<PathBuf>> {
    aoi_vs(fig, results, out, "mx", "UPA size M_x = M_y")
}
/// Average AoI against the number of users K (Fig. aoi_vs_users).
pub fn aoi_vs_users(fig: &FigureDef, results: &Path, out: &Path) -> Result<Vec<PathBuf>> {
    aoi_vs(fig, results, out, "k_users", "Number of users K")
}

/// AoI vs K of one R-SAC policy trained once on a mix of K (the `any_k` sweep, with the
/// baselines at every K) beside R-SAC trained at each K (the users sweep's), when that table
/// has R-SAC rows.
pub fn aoi_vs_any_k(fig: &FigureDef, results: &Path, out: &Path) -> Result<Vec<PathBuf>> {
    register_font();
    let t = Table::sweep_eval(results, fig.sweep)?;
    let data = aoi_by_scheme(&t, "k_users")?;
    let rsac = Scheme::of(&schemes::rsac::SCHEME);
    let mut series = scheme_series(&t.shown()?, &data);
    for s in series.iter_mut().filter(|s| s.label == rsac.label()) {
        s.label = format!("{}, trained once (K = 3…15)", rsac.label());
    }
    let users = Table::sweep_eval(results, "users")?;
    if let Some(per_k) = aoi_by_scheme(&users, "k_users")?.remove(rsac.name()) {
        series.push(Series {
            label: format!("{}, trained per K", rsac.label()),
            style: super::style::SchemeStyle {
                marker: super::style::Marker::Square,
                dash: (0, 0),
                ..super::style::scheme_style(rsac)
            },
            points: per_k,
            floor: false,
        });
    }
    let note = interval_note(&t, "95 % CI")?;
    both!(out, fig.name, |root| draw_series_vs(
        root,
        &series,
        "Number of users K",
        "Average AoI (slots)",
        Some(&note)
    ))
}

/// Average AoI under model uncertainty (the `mismatch` sweep): a row of panels per K, one
/// panel per kind of uncertainty, its levels from the paper's model (first tick) to severe.
pub fn aoi_vs_mismatch(fig: &FigureDef, results: &Path, out: &Path) -> Result<Vec<PathBuf>> {
    register_font();
    let t = Table::sweep_eval(results, fig.sweep)?;
    let shown = t.shown()?;
    let mut ks = t.f64s("k_users")?;
    ks.sort_by(f64::total_cmp);
    ks.dedup();
    let mut panels = Vec::new();
    for &k in &ks {
        let axes = super::data::mismatch_levels(&t, k)?;
        let row: Vec<Panel> = axes
            .into_iter()
            .zip(super::data::MISMATCH_AXES)
            .map(|(levels, (_, title, _))| {
                let ticks = levels.iter().map(|l| l.0.clone()).collect();
                let mut data: SchemeSeries = BTreeMap::new();
                for (i, (_, d)) in levels.into_iter().enumerate() {
                    for (name, points) in d {
                        let entry = data.entry(name).or_default();
                        entry.extend(points.into_iter().map(|p| (i as f64, p.1, p.2)));
                    }
                }
                (
                    scheme_series(&shown, &data),
                    ticks,
                    format!("{title}, K = {k}"),
                )
            })
            .collect();
        panels.push(row);
    }
    let cols = panels.iter().map(Vec::len).max().unwrap_or(1) as u32;
    let size = (cols * SIZE_PX.0, panels.len().max(1) as u32 * SIZE_PX.1);
    both_sized!(out, fig.name, size, |root| draw_grid_vs(
        root,
        &panels,
        "Average AoI (slots)"
    ))
}

/// Each scheme's gap to the lower bound (AoI − bound on the same episodes, 95 % intervals)
/// against K: the users sweep at K = 3…15 with every scheme, and the any_k sweep's
/// non-learned schemes at the K the users sweep does not have (its R-SAC is one policy for
/// every K, not the users sweep's, so it is left out). The sandwich is shaded from 0 up to
/// the best known policy's gap at each K of the users sweep (`data::best_known`): the
/// optimum's gap to the bound lies in it.
pub fn aoi_gap_vs_users(fig: &FigureDef, results: &Path, out: &Path) -> Result<Vec<PathBuf>> {
    register_font();
    let users = Table::sweep_eval(results, fig.sweep)?;
    let note = interval_note(&users, "paired 95 % CI")?;
    let mut data = gaps_by_scheme(&users, "k_users")?;
    let ks: Vec<f64> = data.values().flatten().map(|p| p.0).collect();
    let best = best_known(&users, "k_users")?;
    let mut width: Vec<(f64, f64, f64)> = best
        .iter()
        .filter_map(|(x, name)| {
            let x = f64::from_bits(*x);
            data.get(name)?.iter().find(|p| p.0 == x).copied()
        })
        .collect();
    width.sort_by(|a, b| a.0.total_cmp(&b.0));
    if let Ok(any_k) = Table::sweep_eval(results, "any_k") {
        for (name, points) in gaps_by_scheme(&any_k, "k_users")? {
            // One policy for every K (R-SAC), or an external scheme's, which may be either.
            if name.parse::<Scheme>().map_or(true, |s| s.is_learned()) {
                continue;
            }
            let entry = data.entry(name).or_default();
            entry.extend(points.into_iter().filter(|p| !ks.contains(&p.0)));
            entry.sort_by(|a, b| a.0.total_cmp(&b.0));
        }
    }
    let sandwich = Series {
        label: "optimum within (best known − bound)".into(),
        style: schemes::bound::SCHEME.style,
        points: width,
        floor: true,
    };
    let series: Vec<Series> = std::iter::once(sandwich)
        .chain(
            scheme_series(&users.shown()?, &data)
                .into_iter()
                .map(|s| Series { floor: false, ..s }),
        )
        .collect();
    // The planners' gaps are a fraction of a slot, the paper's schemes' up to tens: a second
    // panel shows the schemes that stay within `NEAR_SLOTS` of the bound at every K, on their
    // own scale.
    const NEAR_SLOTS: f64 = 2.0;
    let near: Vec<Series> = series
        .iter()
        .filter(|s| s.points.iter().all(|p| p.1 + p.2 < NEAR_SLOTS))
        .cloned()
        .collect();
    both_sized!(out, fig.name, (2 * SIZE_PX.0, SIZE_PX.1), |root| {
        draw_panels_vs(
            root,
            [&series, &near],
            "Number of users K",
            [
                "AoI − lower bound (slots)",
                "AoI − bound, schemes near it (slots)",
            ],
            Some(&note),
        )
    })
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
    let t = Table::sweep(results, SweepTable::Curves, fig.sweep)?;
    let curves = training_curves(&t, param, label)?;
    both!(out, fig.name, |root| draw_curves(root, &curves))
}

/// Training curves of the Γ_th sweep.
pub fn training_gamma_th(fig: &FigureDef, results: &Path, out: &Path) -> Result<Vec<PathBuf>> {
    training(fig, results, out, "gamma_th_db", |v| {
        format!("Γ_th = {v} dB")
    })
}
/// Training curves of the UPA sweep.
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
    let t = Table::sweep(results, SweepTable::Traces, fig.sweep)?;
    let (scheme, sigma) = (t.schemes()?, t.f64s("sigma_req_m")?);
    let mut by_sigma: BTreeMap<u64, Vec<usize>> = BTreeMap::new();
    for i in (0..t.height()).filter(|&i| scheme[i] == schemes::sac::SCHEME.name) {
        by_sigma.entry(sigma[i].to_bits()).or_default().push(i);
    }
    if by_sigma.is_empty() {
        return Err(Error::table(&t.path, "no SAC rows"));
    }
    let mut sigmas: Vec<f64> = by_sigma.keys().map(|b| f64::from_bits(*b)).collect();
    sigmas.sort_by(f64::total_cmp);
    Ok(SacTraces {
        user: t.f64s(trace::USER)?,
        slot: t.f64s(trace::SLOT)?,
        t,
        by_sigma,
        sigmas,
    })
}

/// UAV and target trajectories of one episode per scheme.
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
        t.f64s(trace::UAV_X)?,
        t.f64s(trace::UAV_Y)?,
        t.f64s(trace::TARGET_X)?,
        t.f64s(trace::TARGET_Y)?,
        t.f64s(trace::USER_X)?,
        t.f64s(trace::USER_Y)?,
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
    let (snr, sinr) = (t.f64s(trace::SNR_P)?, t.f64s(trace::SINR)?);
    let sigma0 = uav_isac_sim::physics::radar::sigma0_m(sweep_base_params(&t)?.bandwidth_hz);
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

/// Topology and EIRP footprint at one slot per scheme.
pub fn snapshots(fig: &FigureDef, results: &Path, out: &Path) -> Result<Vec<PathBuf>> {
    register_font();
    let t = Table::sweep(results, SweepTable::Snapshots, fig.sweep)?;
    let (kind, x, y, value, m) = (
        t.strs(snap::KIND)?,
        t.f64s(snap::X)?,
        t.f64s(snap::Y)?,
        t.f64s(snap::VALUE)?,
        t.f64s("mx")?,
    );
    let ok = t.f64s(snap::OK)?;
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
