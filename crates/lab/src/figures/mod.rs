//! The paper's figures (Section IV-B) rendered from the sweep tables only, as PNG (600 dpi at
//! IEEE single-column width) and SVG, in one style: a serif font shipped in the repository, one
//! colour, marker and line style per scheme in every figure.

pub mod data;
pub(crate) mod draw;
pub mod frame;
pub mod plots;
pub mod style;

use std::path::{Path, PathBuf};

use uav_isac_sim::error::{Error, Result};

/// A figure: its file stem, the paper figure it reproduces, the sweep that feeds it, and the
/// function that draws it (so a registered figure cannot lack one).
pub struct FigureDef {
    pub name: &'static str,
    pub paper: &'static str,
    pub sweep: &'static str,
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
        name: "aoi_vs_any_k",
        paper: "(not in the paper) one R-SAC policy trained on a mix of K, evaluated at K = 3…30",
        render: plots::aoi_vs_any_k,
        sweep: "any_k",
    },
];

/// Renders the figures (all, or the one named `only`) from `results` into `out`; returns the
/// files written. A figure whose table is missing fails with a message naming its sweep.
pub fn render(results: &Path, out: &Path, only: Option<&str>) -> Result<Vec<PathBuf>> {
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
    let mut written = Vec::new();
    for fig in FIGURES.iter().filter(|f| only.is_none_or(|o| o == f.name)) {
        // Drawing code does not know which figure it draws; the error is named here.
        let files = (fig.render)(fig, results, out).map_err(|e| match e {
            Error::Plot { message, .. } => Error::Plot {
                figure: fig.name.to_string(),
                message,
            },
            other => other,
        })?;
        written.extend(files);
    }
    Ok(written)
}
