//! Per-slot, per-user trace of one episode, for debugging the physics and for tests.
//! Columns (one row per slot and user; per-slot values repeated on each user's row):
//! slot, user, uav_x, uav_y, user_x, user_y, target_x, target_y, beam_x, beam_y, rho_target,
//! rho_user, scheduled, sinr, snr_p, sensed, aoi, kf_x, kf_y, kf_vx, kf_vy, meas_x, meas_y.

use polars::prelude::*;

use crate::results::columns::{snapshot as s, trace as c};

use crate::error::{Error, Result};
use uav_isac_sim::baselines::Policy;
use uav_isac_sim::env::IsacEnv;
use uav_isac_sim::episode::run_episode;
use uav_isac_sim::params::SystemParams;

/// Column names of a trace, in order.
pub const TRACE_COLUMNS: [&str; 23] = [
    "slot",
    "user",
    "uav_x",
    "uav_y",
    "user_x",
    "user_y",
    "target_x",
    "target_y",
    "beam_x",
    "beam_y",
    "rho_target",
    "rho_user",
    "scheduled",
    "sinr",
    "snr_p",
    "sensed",
    "aoi",
    "kf_x",
    "kf_y",
    "kf_vx",
    "kf_vy",
    "meas_x",
    "meas_y",
];

#[derive(Default)]
struct Cols {
    i: [Vec<i64>; 3],  // slot, user, aoi
    f: [Vec<f64>; 18], // reals in TRACE_COLUMNS order, skipping ints and bools
    b: [Vec<bool>; 2], // scheduled, sensed
}

/// Runs episode `seed` of `policy` and returns its trace.
pub fn trace_episode(
    params: &SystemParams,
    policy: &mut dyn Policy,
    seed: u64,
) -> Result<DataFrame> {
    let mut env = IsacEnv::new(params.clone())?;
    let mut c = Cols::default();
    run_episode(&mut env, policy, seed, |env| {
        let info = env.info();
        for (k, user) in env.users().iter().enumerate() {
            c.i[0].push(info.slot as i64);
            c.i[1].push(k as i64);
            c.i[2].push(info.aoi[k] as i64);
            let reals = [
                info.uav_m[0],
                info.uav_m[1],
                user[0],
                user[1],
                info.target_m[0],
                info.target_m[1],
                info.beam_m[0],
                info.beam_m[1],
                info.rho_target,
                info.rho_users[k],
                info.sinr[k],
                info.snr_p,
                info.kf_state[0],
                info.kf_state[1],
                info.kf_state[2],
                info.kf_state[3],
                info.meas_m[0],
                info.meas_m[1],
            ];
            for (col, v) in c.f.iter_mut().zip(reals) {
                col.push(v);
            }
            c.b[0].push(info.scheduled[k]);
            c.b[1].push(info.sensed);
        }
    })?;
    let [slot, user, aoi] = c.i;
    let [uav_x, uav_y, user_x, user_y, target_x, target_y, beam_x, beam_y, rho_target, rho_user, sinr, snr_p, kf_x, kf_y, kf_vx, kf_vy, meas_x, meas_y] =
        c.f;
    let [scheduled, sensed] = c.b;
    let f = |name: &str, v: Vec<f64>| Column::new(name.into(), v);
    DataFrame::new_infer_height(vec![
        Column::new(c::SLOT.into(), slot),
        Column::new(c::USER.into(), user),
        f(c::UAV_X, uav_x),
        f(c::UAV_Y, uav_y),
        f(c::USER_X, user_x),
        f(c::USER_Y, user_y),
        f(c::TARGET_X, target_x),
        f(c::TARGET_Y, target_y),
        f(c::BEAM_X, beam_x),
        f(c::BEAM_Y, beam_y),
        f(c::RHO_TARGET, rho_target),
        f(c::RHO_USER, rho_user),
        Column::new(c::SCHEDULED.into(), scheduled),
        f(c::SINR, sinr),
        f(c::SNR_P, snr_p),
        Column::new(c::SENSED.into(), sensed),
        Column::new(c::AOI.into(), aoi),
        f(c::KF_X, kf_x),
        f(c::KF_Y, kf_y),
        f(c::KF_VX, kf_vx),
        f(c::KF_VY, kf_vy),
        f(c::MEAS_X, meas_x),
        f(c::MEAS_Y, meas_y),
    ])
    .map_err(|e| Error::table("<trace>", e))
}

/// The topology and EIRP footprint of slot `slot` (0-based) of episode `seed`, in long form:
/// `kind` ∈ {eirp, user, uav, target}, `x`, `y`, `value` (EIRP in dBm on a 40 × 40 grid of the
/// area; Γ_k in dB for users; P_r in dBm for the UAV; 0 for the target), `ok` (Γ_k ≥ Γ_th).
pub fn snapshot(
    params: &SystemParams,
    policy: &mut dyn Policy,
    seed: u64,
    slot: usize,
) -> Result<DataFrame> {
    if slot >= params.n_slots {
        return Err(Error::param(
            "snapshot_slot",
            slot,
            format!("must be < n_slots = {}", params.n_slots),
        ));
    }
    let mut env = IsacEnv::new(params.clone())?;
    env.reset_episode(seed);
    policy.reset(seed);
    let mut d = uav_isac_sim::env::Decision::new(params.k_users);
    while env.slots_done() <= slot {
        policy.decide(&env, &mut d);
        env.step_decision(&d)?;
    }
    let (mut kind, mut x, mut y, mut value, mut ok) = (vec![], vec![], vec![], vec![], vec![]);
    let cells = 40;
    let step = params.area_m / cells as f64;
    for i in 0..cells {
        for j in 0..cells {
            let p = [(i as f64 + 0.5) * step, (j as f64 + 0.5) * step];
            kind.push("eirp");
            x.push(p[0]);
            y.push(p[1]);
            value.push(uav_isac_sim::params::lin_to_db(env.eirp_w(p)) + 30.0);
            ok.push(false);
        }
    }
    let info = env.info().clone();
    let gamma_th = env.derived().gamma_th;
    for (k, u) in env.users().iter().enumerate() {
        kind.push("user");
        x.push(u[0]);
        y.push(u[1]);
        value.push(uav_isac_sim::params::lin_to_db(info.sinr[k]));
        ok.push(info.sinr[k] >= gamma_th);
    }
    kind.push("uav");
    x.push(info.uav_m[0]);
    y.push(info.uav_m[1]);
    value.push(uav_isac_sim::params::lin_to_db(info.p_r_w) + 30.0);
    ok.push(info.sensed);
    kind.push("target");
    x.push(info.target_m[0]);
    y.push(info.target_m[1]);
    value.push(0.0);
    ok.push(info.sensed);
    DataFrame::new_infer_height(vec![
        Column::new(s::KIND.into(), kind),
        Column::new(s::X.into(), x),
        Column::new(s::Y.into(), y),
        Column::new(s::VALUE.into(), value),
        Column::new(s::OK.into(), ok),
    ])
    .map_err(|e| Error::table("<snapshot>", e))
}
