//! An episode as an animated GIF (`uav-isac animate`): one frame per slot, and with several
//! schemes one panel each, side by side, all on the same episode (same seed: same layout, target
//! path and noise). The file is written through a temporary and renamed, so a failed run leaves
//! nothing.

use std::path::Path;

use plotters::prelude::*;

use crate::error::{Error, Result};
use crate::eval::Actor;
use crate::figures::draw::pe;
use crate::figures::frame::{FrameRenderer, FRAME_PX};
use crate::figures::style::scheme_style;
use crate::schemes::Scheme;
use uav_isac_sim::baselines::Policy;
use uav_isac_sim::env::{Decision, IsacEnv};
use uav_isac_sim::params::SystemParams;

/// One panel: a scheme, what acts for it, and its environment and renderer.
struct Panel {
    env: IsacEnv,
    policy: Box<dyn Policy>,
    renderer: FrameRenderer,
    decision: Decision,
}

/// What `animate` writes.
#[derive(Debug, Clone, Copy)]
pub enum Output {
    /// Every slot, as a GIF at this many frames per second.
    Gif {
        /// Frames per second.
        fps: u32,
    },
    /// The state after this many slots, as one PNG.
    Still {
        /// Slots played before the frame.
        slot: usize,
    },
}

/// Writes episode `seed` of each `(scheme, actor)` at `params` to `out`; returns the number of
/// frames written.
pub fn animate(
    panels: &[(Scheme, Actor)],
    params: &SystemParams,
    seed: u64,
    output: Output,
    out: &Path,
) -> Result<usize> {
    if panels.is_empty() || panels.len() > 4 {
        return Err(Error::param("scheme", panels.len(), "give 1 to 4 schemes"));
    }
    match output {
        Output::Gif { fps } if !(1..=50).contains(&fps) => {
            return Err(Error::param("fps", fps, "valid range 1..=50"));
        }
        Output::Still { slot } if slot > params.n_slots => {
            let reason = format!("valid range 0..={} (n_slots)", params.n_slots);
            return Err(Error::param("still", slot, reason));
        }
        _ => {}
    }
    let mut live = Vec::new();
    for (scheme, actor) in panels {
        actor.check_params(params)?;
        let mut env = IsacEnv::new(params.clone())?;
        env.reset_episode(seed);
        let mut policy = actor.make()?;
        policy.reset(seed);
        let mut renderer = FrameRenderer::new(scheme.label(), scheme_style(*scheme).color);
        renderer.restart(&env);
        live.push(Panel {
            decision: Decision::new(params.k_users),
            env,
            policy,
            renderer,
        });
    }
    let size = (FRAME_PX.0 * live.len() as u32, FRAME_PX.1);
    let fps = match output {
        Output::Still { slot } => {
            for _ in 0..slot {
                live.iter_mut().try_for_each(step)?;
            }
            uav_isac_sim::io::write_atomic_path(out, |tmp| {
                let root = BitMapBackend::new(tmp, size).into_drawing_area();
                draw_panels(&root, &live)?;
                root.present().map_err(pe)
            })?;
            return Ok(1);
        }
        Output::Gif { fps } => fps,
    };
    let mut frames = 0;
    uav_isac_sim::io::write_atomic_path(out, |tmp| {
        let root = BitMapBackend::gif(tmp, size, 1000 / fps)
            .map_err(pe)?
            .into_drawing_area();
        while !live[0].env.done() {
            live.iter_mut().try_for_each(step)?;
            draw_panels(&root, &live)?;
            root.present().map_err(pe)?;
            frames += 1;
        }
        Ok::<(), Error>(())
    })?;
    Ok(frames)
}

/// One slot of a panel's episode.
fn step(p: &mut Panel) -> Result<()> {
    p.policy.decide(&p.env, &mut p.decision);
    p.env.step_decision(&p.decision)?;
    p.renderer.record(&p.env);
    Ok(())
}

/// Every panel side by side on `root`.
fn draw_panels<DB: DrawingBackend>(
    root: &DrawingArea<DB, plotters::coord::Shift>,
    live: &[Panel],
) -> Result<()> {
    for (p, area) in live.iter().zip(root.split_evenly((1, live.len()))) {
        p.renderer.draw(&area, &p.env)?;
    }
    Ok(())
}
