//! The columns of every result table, by table. Writers build their frames with these names
//! and readers look them up with the same constants, so a renamed column is a compile-time
//! change in one place. Training curves' columns are the learning layer's
//! (`uav_isac_rl::agents::curve::CURVE_FIELDS`); the ones read here are named below.

/// Columns the sweep adds to every merged row (`annotate`), and that every evaluation row has.
pub mod job {
    pub const JOB_ID: &str = "job_id";
    /// The training seed of a learned scheme's job, −1 for a baseline.
    pub const TRAIN_SEED: &str = "train_seed";
    pub const SCHEME: &str = "scheme";
}

/// The evaluation table: one row per evaluation episode.
pub mod eval {
    pub const SCHEME: &str = super::job::SCHEME;
    pub const SEED: &str = "seed";
    pub const MEAN_AOI: &str = "mean_aoi";
    pub const MEAN_SINR_DB: &str = "mean_sinr_db";
    pub const MEAN_SNR_P_DB: &str = "mean_snr_p_db";
    pub const FRAC_SENSED: &str = "frac_sensed";
    pub const FRAC_SINR_OK: &str = "frac_sinr_ok";
    pub const EPISODE_RETURN: &str = "episode_return";
}

/// Held-out judgements of trainings: the evaluation table's columns and which policy.
pub mod holdout {
    use uav_isac_rl::agents::policy::PolicyFile;

    /// `returned` (the policy the training returned: keep-best's) or `final`.
    pub const POLICY: &str = "policy";

    /// The `policy` column's value for `which`.
    pub fn policy_name(which: PolicyFile) -> &'static str {
        match which {
            PolicyFile::Returned => "returned",
            PolicyFile::Final => "final",
        }
    }
}

/// Training curves: one row per training episode (the curve columns read by figures).
pub mod curve {
    pub const EPISODE: &str = "episode";
    pub const ENV_STEPS: &str = "env_steps";
    pub const RETURN: &str = "return";
    pub const EVAL_MEAN_AOI: &str = "eval_mean_aoi";
    /// Columns of a curve that depend on the machine, not only on the run's specification: kept in
    /// the run directory, left out of the sweep tables.
    pub const MACHINE_DEPENDENT: [&str; 2] = ["wall_s", "cpu_s"];
}

/// Per-slot traces: one row per slot and user.
pub mod trace {
    pub const SLOT: &str = "slot";
    pub const USER: &str = "user";
    pub const UAV_X: &str = "uav_x";
    pub const UAV_Y: &str = "uav_y";
    pub const USER_X: &str = "user_x";
    pub const USER_Y: &str = "user_y";
    pub const TARGET_X: &str = "target_x";
    pub const TARGET_Y: &str = "target_y";
    pub const BEAM_X: &str = "beam_x";
    pub const BEAM_Y: &str = "beam_y";
    pub const RHO_TARGET: &str = "rho_target";
    pub const RHO_USER: &str = "rho_user";
    pub const SCHEDULED: &str = "scheduled";
    pub const SINR: &str = "sinr";
    pub const SNR_P: &str = "snr_p";
    pub const SENSED: &str = "sensed";
    pub const AOI: &str = "aoi";
    pub const KF_X: &str = "kf_x";
    pub const KF_Y: &str = "kf_y";
    pub const KF_VX: &str = "kf_vx";
    pub const KF_VY: &str = "kf_vy";
    pub const MEAS_X: &str = "meas_x";
    pub const MEAS_Y: &str = "meas_y";
}

/// Snapshots: topology and EIRP footprint at one slot, in long form.
pub mod snapshot {
    /// `eirp`, `user`, `uav` or `target`.
    pub const KIND: &str = "kind";
    pub const X: &str = "x";
    pub const Y: &str = "y";
    pub const VALUE: &str = "value";
    pub const OK: &str = "ok";
}

/// `bench learn --out`: one row per run, budget and validation point.
pub mod bench_learn {
    pub const POINT: &str = "point";
    pub const TRAIN_SEED: &str = super::job::TRAIN_SEED;
    pub const EPISODE: &str = super::curve::EPISODE;
    pub const CPU_S: &str = "cpu_s";
    pub const VAL_AOI: &str = "val_aoi";
    pub const TEST_AOI: &str = "test_aoi";
}
