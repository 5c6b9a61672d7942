//! The columns of every result table, by table. Writers build their frames with these names
//! and readers look them up with the same constants, so a renamed column is a compile-time
//! change in one place. Training curves' columns are the learning layer's
//! (`uav_isac_rl::agents::curve::CURVE_FIELDS`); the ones read here are named below.

/// Columns the sweep adds to every merged row (`annotate`), and that every evaluation row has.
pub mod job {
    /// The job's id (the hash of its specification).
    pub const JOB_ID: &str = "job_id";
    /// The training seed of a learned scheme's job, −1 for a baseline.
    pub const TRAIN_SEED: &str = "train_seed";
    /// The scheme's name.
    pub const SCHEME: &str = "scheme";
}

/// The evaluation table: one row per evaluation episode.
pub mod eval {
    /// The scheme's name.
    pub const SCHEME: &str = super::job::SCHEME;
    /// The evaluation episode's seed.
    pub const SEED: &str = "seed";
    /// Δ̄, the episode's time-averaged AoI over users and slots.
    pub const MEAN_AOI: &str = "mean_aoi";
    /// 10 log10 of the linear mean of Γ_k over all users and slots.
    pub const MEAN_SINR_DB: &str = "mean_sinr_db";
    /// 10 log10 of the linear mean of SNR_p over the slots.
    pub const MEAN_SNR_P_DB: &str = "mean_snr_p_db";
    /// Fraction of slots whose sensing succeeded.
    pub const FRAC_SENSED: &str = "frac_sensed";
    /// Fraction of user-slots with Γ_k ≥ Γ_th.
    pub const FRAC_SINR_OK: &str = "frac_sinr_ok";
    /// The episode's return.
    pub const EPISODE_RETURN: &str = "episode_return";
    /// Every column of a merged evaluation row that is not one of the grid point's
    /// parameters: the episode's statistics and the sweep's annotations.
    pub const NOT_PARAMETERS: [&str; 10] = [
        SCHEME,
        SEED,
        MEAN_AOI,
        MEAN_SINR_DB,
        MEAN_SNR_P_DB,
        FRAC_SENSED,
        FRAC_SINR_OK,
        EPISODE_RETURN,
        super::job::JOB_ID,
        super::job::TRAIN_SEED,
    ];
}

/// Held-out judgements of trainings: the evaluation table's columns and which policy.
pub mod holdout {
    use uav_isac_rl::agents::policy::PolicyFile;

    /// `returned` (the policy the training returned: keep-best's), `final`, or [`BASELINE`].
    pub const POLICY: &str = "policy";

    /// The `policy` of a baseline's rows: its one policy, the reference on the same episodes.
    pub const BASELINE: &str = "baseline";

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
    /// The training episode (0-based).
    pub const EPISODE: &str = "episode";
    /// Environment steps when it ended.
    pub const ENV_STEPS: &str = "env_steps";
    /// Its return.
    pub const RETURN: &str = "return";
    /// Validation AoI after it (NaN when no validation followed).
    pub const EVAL_MEAN_AOI: &str = "eval_mean_aoi";
    /// Columns of a curve that depend on the machine, not only on the run's specification: kept in
    /// the run directory, left out of the sweep tables.
    pub const MACHINE_DEPENDENT: [&str; 2] = ["wall_s", "cpu_s"];
}

/// Per-slot traces: one row per slot and user.
pub mod trace {
    /// The slot (0-based).
    pub const SLOT: &str = "slot";
    /// The user (0-based).
    pub const USER: &str = "user";
    /// UAV position x (m).
    pub const UAV_X: &str = "uav_x";
    /// UAV position y (m).
    pub const UAV_Y: &str = "uav_y";
    /// User position x (m).
    pub const USER_X: &str = "user_x";
    /// User position y (m).
    pub const USER_Y: &str = "user_y";
    /// True target position x (m).
    pub const TARGET_X: &str = "target_x";
    /// True target position y (m).
    pub const TARGET_Y: &str = "target_y";
    /// Where the sensing beam pointed, x (m).
    pub const BEAM_X: &str = "beam_x";
    /// Where the sensing beam pointed, y (m).
    pub const BEAM_Y: &str = "beam_y";
    /// ρ_T, the sensing beam's power share.
    pub const RHO_TARGET: &str = "rho_target";
    /// ρ_k, the user's power share.
    pub const RHO_USER: &str = "rho_user";
    /// Whether the user was scheduled.
    pub const SCHEDULED: &str = "scheduled";
    /// Γ_k, the user's SINR (linear).
    pub const SINR: &str = "sinr";
    /// SNR_p, the radar SNR (linear).
    pub const SNR_P: &str = "snr_p";
    /// Whether sensing succeeded.
    pub const SENSED: &str = "sensed";
    /// Δ_k, the user's AoI after the slot.
    pub const AOI: &str = "aoi";
    /// Kalman position estimate x (m).
    pub const KF_X: &str = "kf_x";
    /// Kalman position estimate y (m).
    pub const KF_Y: &str = "kf_y";
    /// Kalman velocity estimate x (m/s).
    pub const KF_VX: &str = "kf_vx";
    /// Kalman velocity estimate y (m/s).
    pub const KF_VY: &str = "kf_vy";
    /// The radar's measurement x (m; NaN without one).
    pub const MEAS_X: &str = "meas_x";
    /// The radar's measurement y (m; NaN without one).
    pub const MEAS_Y: &str = "meas_y";
}

/// Snapshots: topology and EIRP footprint at one slot, in long form.
pub mod snapshot {
    /// `eirp`, `user`, `uav` or `target`.
    pub const KIND: &str = "kind";
    /// Position x (m).
    pub const X: &str = "x";
    /// Position y (m).
    pub const Y: &str = "y";
    /// An EIRP cell's EIRP (dBm), a user's SINR (dB), the UAV's received echo power (dBm), 0
    /// for the target.
    pub const VALUE: &str = "value";
    /// A user's SINR ≥ Γ_th; the UAV's and the target's: sensing succeeded (false for cells).
    pub const OK: &str = "ok";
}

/// `bench learn --out`: one row per run, budget and validation point.
pub mod bench_learn {
    /// The grid point's label.
    pub const POINT: &str = "point";
    /// The run's training seed.
    pub const TRAIN_SEED: &str = super::job::TRAIN_SEED;
    /// Training episodes done.
    pub const EPISODE: &str = super::curve::EPISODE;
    /// Core-seconds of training.
    pub const CPU_S: &str = "cpu_s";
    /// Validation AoI.
    pub const VAL_AOI: &str = "val_aoi";
    /// AoI on the evaluation episodes (NaN when not measured).
    pub const TEST_AOI: &str = "test_aoi";
}
