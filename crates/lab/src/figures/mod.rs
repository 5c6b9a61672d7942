//! The paper's figures (Section IV-B) rendered from the sweep tables only, as PNG (600 dpi at
//! IEEE single-column width) and SVG, in one style: a serif font shipped in the repository, one
//! colour, marker and line style per scheme in every figure.

pub mod data;
pub(crate) mod draw;
pub mod frame;
pub mod plots;
pub mod style;

use std::path::{Path, PathBuf};

use crate::error::{Error, Result};

/// A figure: its file stem, the paper figure it reproduces, the sweep that feeds it, and the
/// function that draws it (so a registered figure cannot lack one).
pub struct FigureDef {
    /// The figure's file name (without extension).
    pub name: &'static str,
    /// The paper's figure it reproduces (or `ours`).
    pub paper: &'static str,
    /// The sweep whose tables it reads.
    pub sweep: &'static str,
    /// Draws it from the tables into the output directory.
    pub render: plots::Render,
}

/// Every figure `uav-isac figures` renders, in the paper's order.
pub const FIGURES: &[FigureDef] = &[
    FigureDef {
        name: "training_gamma_th",
        paper: "Fig. 3: training curves under different Γ_th",
        render: plots::training_gamma_th,
        sweep: "gamma_th",
    },
    FigureDef {
        name: "training_upa",
        paper: "Fig. 4: training curves under different UPA sizes",
        render: plots::training_upa,
        sweep: "upa",
    },
    FigureDef {
        name: "aoi_vs_gamma_th",
        paper: "Fig. 5: average AoI vs Γ_th",
        render: plots::aoi_vs_gamma_th,
        sweep: "gamma_th",
    },
    FigureDef {
        name: "aoi_vs_sigma_req",
        paper: "Fig. 6: average AoI vs σ_req",
        render: plots::aoi_vs_sigma_req,
        sweep: "sigma_req",
    },
    FigureDef {
        name: "trajectories",
        paper: "Fig. 7: UAV trajectories under different σ_req",
        render: plots::trajectories,
        sweep: "trajectories",
    },
    FigureDef {
        name: "snr_sinr_vs_sigma_req",
        paper: "Fig. 8: radar SNR_p and user SINR vs σ_req",
        render: plots::snr_sinr_vs_sigma_req,
        sweep: "trajectories",
    },
    FigureDef {
        name: "snapshots",
        paper: "Fig. 9: topology and EIRP footprints at slot 40, 3×3 and 6×6",
        render: plots::snapshots,
        sweep: "snapshot",
    },
    FigureDef {
        name: "aoi_vs_upa",
        paper: "Fig. 10: average AoI vs UPA size",
        render: plots::aoi_vs_upa,
        sweep: "upa",
    },
    FigureDef {
        name: "aoi_vs_users",
        paper: "Fig. 11: average AoI vs number of users K",
        render: plots::aoi_vs_users,
        sweep: "users",
    },
    FigureDef {
        name: "aoi_gap_vs_users",
        paper: "(not in the paper) each scheme's AoI minus the lower bound vs K, 3…30",
        render: plots::aoi_gap_vs_users,
        sweep: "users",
    },
    FigureDef {
        name: "aoi_vs_any_k",
        paper: "(not in the paper) one R-SAC policy trained on a mix of K, evaluated at K = 3…30",
        render: plots::aoi_vs_any_k,
        sweep: "any_k",
    },
    FigureDef {
        name: "aoi_vs_mismatch",
        paper: "ours: average AoI under model uncertainty (target acceleration, Rician channels, Swerling I)",
        render: plots::aoi_vs_mismatch,
        sweep: "mismatch",
    },
];

/// What [`render_available`] did: the files written, and each figure it could not draw with
/// the reason (a missing table names the sweep that produces it).
#[derive(Debug, Default)]
pub struct Rendered {
    /// Files written.
    pub written: Vec<PathBuf>,
    /// Figures not drawn, with why.
    pub skipped: Vec<(&'static str, Error)>,
}

/// The profile a sweep's tables in `results` hold ([`crate::sweep::collect::table_profile`]),
/// when it is not the committed record's `quick`: the note a figure drawn from them carries.
fn profile_note(results: &Path, sweep: &str) -> Option<String> {
    use crate::results::SweepTable;
    SweepTable::ALL
        .iter()
        .map(|t| t.path(results, sweep))
        .filter(|p| p.exists())
        .find_map(|p| crate::sweep::collect::table_profile(&p))
        .filter(|p| p != "quick")
        .map(|p| {
            // A profile that trains for a handful of episodes (smoke) shows untrained learners.
            let most = crate::sweep::profile::builtin_profiles()
                .get(&p)
                .and_then(|prof| prof.episodes.values().copied().max());
            match most {
                Some(n) if n < UNTRAINED_EPISODES => {
                    format!("profile: {p} (learners trained {n} episodes or fewer: untrained)")
                }
                _ => format!("profile: {p}"),
            }
        })
}

/// Below this many training episodes a learner's curve is marked as untrained.
const UNTRAINED_EPISODES: usize = 100;

/// Renders every figure (or the one named `only`) whose tables are in `results` into `out`;
/// a figure that cannot be drawn is reported in [`Rendered::skipped`] and the others go on.
pub fn render_available(results: &Path, out: &Path, only: Option<&str>) -> Result<Rendered> {
    if let Some(name) = only {
        if !FIGURES.iter().any(|f| f.name == name) {
            return Err(Error::param(
                "only",
                name,
                format!(
                    "valid figures: {}",
                    FIGURES
                        .iter()
                        .map(|f| f.name)
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            ));
        }
    }
    std::fs::create_dir_all(out).map_err(|e| Error::io(out, e))?;
    let mut done = Rendered::default();
    for fig in FIGURES.iter().filter(|f| only.is_none_or(|o| o == f.name)) {
        draw::STAMP.with(|s| *s.borrow_mut() = profile_note(results, fig.sweep));
        // Drawing code does not know which figure it draws; the error is named here.
        let result = (fig.render)(fig, results, out).map_err(|e| match e {
            Error::Plot { message, .. } => Error::Plot {
                figure: fig.name.to_string(),
                message,
            },
            other => other,
        });
        draw::STAMP.with(|s| *s.borrow_mut() = None);
        match result {
            Ok(files) => done.written.extend(files),
            Err(e) => done.skipped.push((fig.name, e)),
        }
    }
    Ok(done)
}

/// Renders the figures (all, or the one named `only`) from `results` into `out`; returns the
/// files written. The first figure that cannot be drawn is the error (a missing table names
/// its sweep); [`render_available`] draws the others and lists the failures.
pub fn render(results: &Path, out: &Path, only: Option<&str>) -> Result<Vec<PathBuf>> {
    let mut done = render_available(results, out, only)?;
    if done.skipped.is_empty() {
        Ok(done.written)
    } else {
        Err(done.skipped.remove(0).1)
    }
}
