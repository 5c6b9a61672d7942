//! System parameters of Table I (plus the scenario choices the paper leaves open), loaded from
//! YAML, overridden with `--set name=value`, validated once, and turned into the derived linear
//! quantities every equation uses.
//!
//! Units are in the names wherever a bare number could be misread (`_db`, `_dbm`, `_m`, `_hz`,
//! `_mps`); a name without a unit is dimensionless or linear.

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::physics::constants::SPEED_OF_LIGHT_MPS;
use crate::yaml;

/// How the Kalman filter is started (see docs/MODEL.md, "KF initial state").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum KfInit {
    /// Known start position and nominal velocity, small covariance: the UAV is pre-deployed
    /// beside the target (Section IV-A). The default.
    Locked,
    /// Known start position, zero velocity, broad covariance: shows the lost-track failure.
    Cold,
}

/// Every parameter of the system model. Defaults are Table I of the paper.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SystemParams {
    /// K, number of ground users.
    pub k_users: usize,
    /// N, number of time slots per episode.
    pub n_slots: usize,
    /// δt, slot duration in seconds.
    pub slot_s: f64,
    /// v_max, UAV maximum horizontal speed.
    pub uav_speed_max_mps: f64,
    /// H, UAV altitude.
    pub altitude_m: f64,
    /// M_x, UPA elements along x.
    pub mx: usize,
    /// M_y, UPA elements along y.
    pub my: usize,
    /// f_c, carrier frequency.
    pub carrier_hz: f64,
    /// P_max, maximum total transmit power.
    pub p_max_dbm: f64,
    /// G_elem, per-element antenna gain of the UAV.
    pub g_elem_dbi: f64,
    /// G_user, antenna gain of each user.
    pub g_user_dbi: f64,
    /// ξ², receiver noise power of each user.
    pub noise_dbm: f64,
    /// Γ_th, SINR decoding threshold.
    pub gamma_th_db: f64,
    /// σ_T, target radar cross-section.
    pub rcs_m2: f64,
    /// T_0, system noise temperature.
    pub temperature_k: f64,
    /// B, radar matched-filter bandwidth.
    pub bandwidth_hz: f64,
    /// F, radar receiver noise figure.
    pub noise_figure_db: f64,
    /// N_p, coherently integrated pulses per slot.
    pub n_pulses: usize,
    /// σ_req, required 1-σ horizontal position accuracy.
    pub sigma_req_m: f64,
    /// q_0², process-noise variance of the constant-velocity model (Q = q_0² I_4).
    pub q0_sq: f64,
    /// V_max^T, target maximum speed.
    pub target_speed_max_mps: f64,
    /// Side of the square service area [0, area_m]².
    pub area_m: f64,
    /// p_0, target start position.
    pub target_start_m: [f64; 2],
    /// p_N, target end position.
    pub target_end_m: [f64; 2],
    /// Standard deviation of the UAV's start offset from p_0 (per axis).
    pub uav_start_std_m: f64,
    /// Fixed user positions; when absent (`null`) they are drawn uniformly on the area from
    /// the episode seed. When given, its length must equal `k_users`.
    pub users_m: Option<Vec<[f64; 2]>>,
    /// How the Kalman filter is initialised: `locked` (default) or `cold`.
    pub kf_init: KfInit,
    /// Locked start: 1-σ position error of the initial estimate (and its covariance).
    pub kf_init_pos_std_m: f64,
    /// Locked start: 1-σ velocity error of the initial estimate (and its covariance).
    pub kf_init_vel_std_mps: f64,
    /// ε of Eq. (Rcov), keeps R finite when SNR_p = 0.
    pub snr_eps: f64,
    /// Lower bound 10⁻⁹ of the adaptive RZF regulariser α (Section III-C).
    pub rzf_alpha_floor: f64,
    /// Action → logit scale: ℓ_i and τ equal this times the action component in [−1, 1].
    pub logit_scale: f64,
    /// Model uncertainty: per-axis standard deviation of the target's white-noise acceleration
    /// (0, the default, is the paper's path; docs/MODEL.md, "Model uncertainty"). Left out of
    /// the serialised form at 0, so no job id changed.
    #[serde(skip_serializing_if = "is_zero")]
    pub target_accel_std_mps2: f64,
    /// The Kalman filter's process noise: false (the default) keeps the paper's Q = q₀² I₄
    /// whatever σ_a is; true adds the white-noise acceleration of `target_accel_std_mps2`
    /// (docs/MODEL.md, "Model uncertainty"), for every scheme. Left out of the serialised form
    /// when false, and a no-op at σ_a = 0.
    #[serde(skip_serializing_if = "is_false")]
    pub kf_matched_process_noise: bool,
    /// Model uncertainty: Rician K-factor of the user channels (None, the default, is the
    /// paper's pure line of sight); the scattered part is drawn per slot.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rician_k_db: Option<f64>,
    /// Model uncertainty: the target's RCS fluctuation, 0 (constant, the paper) or 1 (Swerling
    /// I: exponential per slot with mean `rcs_m2`).
    #[serde(skip_serializing_if = "is_zero_u8")]
    pub rcs_swerling: u8,
}

fn is_zero(v: &f64) -> bool {
    *v == 0.0
}

fn is_false(v: &bool) -> bool {
    !*v
}

fn is_zero_u8(v: &u8) -> bool {
    *v == 0
}

impl Default for SystemParams {
    fn default() -> Self {
        SystemParams {
            k_users: 6,
            n_slots: 60,
            slot_s: 1.0,
            uav_speed_max_mps: 20.0,
            altitude_m: 50.0,
            mx: 4,
            my: 4,
            carrier_hz: 2e9,
            p_max_dbm: 20.0,
            g_elem_dbi: 3.0,
            g_user_dbi: 0.0,
            noise_dbm: -90.0,
            gamma_th_db: 10.0,
            rcs_m2: 1.0,
            temperature_k: 290.0,
            bandwidth_hz: 100e6,
            noise_figure_db: 20.0,
            n_pulses: 32,
            sigma_req_m: 1.0,
            q0_sq: 0.25,
            target_speed_max_mps: 15.0,
            area_m: 1600.0,
            target_start_m: [350.0, 350.0],
            target_end_m: [1150.0, 1150.0],
            uav_start_std_m: 10.0,
            users_m: None,
            kf_init: KfInit::Locked,
            kf_init_pos_std_m: 1.0,
            kf_init_vel_std_mps: 1.0,
            snr_eps: 1e-12,
            rzf_alpha_floor: 1e-9,
            logit_scale: 4.0,
            target_accel_std_mps2: 0.0,
            kf_matched_process_noise: false,
            rician_k_db: None,
            rcs_swerling: 0,
        }
    }
}

/// The schemes' settings that were system parameters until 0.2.0 (CHANGELOG.md): KF-RAND's
/// readings and the planners' margins. A sweep file or `--set` still names them as before and
/// the lab routes them to the schemes that read them; a parameter file or `SystemParams` does
/// not have them.
pub const MOVED_TO_SCHEMES: [&str; 5] = [
    "kf_rand_sigma_logit",
    "kf_rand_jitter_m",
    "kf_rand_sensing",
    "planner_sinr_margin_db",
    "planner_sensing_margin_db",
];

/// Name, unit and meaning of every parameter, in declaration order: the source of
/// `uav-isac params`, the README table and the list of valid names in error messages.
pub const PARAM_DOCS: &[(&str, &str, &str)] = &[
    ("k_users", "-", "K, number of ground users (1..=64)"),
    ("n_slots", "slots", "N, time slots per episode (2..=100000)"),
    ("slot_s", "s", "δt, slot duration (> 0)"),
    (
        "uav_speed_max_mps",
        "m/s",
        "v_max, UAV max horizontal speed (>= 0)",
    ),
    ("altitude_m", "m", "H, UAV altitude (> 0)"),
    ("mx", "-", "M_x, UPA elements along x (1..=32)"),
    ("my", "-", "M_y, UPA elements along y (1..=32)"),
    ("carrier_hz", "Hz", "f_c, carrier frequency (> 0)"),
    ("p_max_dbm", "dBm", "P_max, max transmit power (finite)"),
    ("g_elem_dbi", "dBi", "G_elem, per-element gain (finite)"),
    ("g_user_dbi", "dBi", "G_user, user antenna gain (finite)"),
    ("noise_dbm", "dBm", "ξ², user receiver noise power (finite)"),
    (
        "gamma_th_db",
        "dB",
        "Γ_th, SINR decoding threshold (finite)",
    ),
    ("rcs_m2", "m²", "σ_T, target radar cross-section (> 0)"),
    ("temperature_k", "K", "T_0, system noise temperature (> 0)"),
    ("bandwidth_hz", "Hz", "B, matched-filter bandwidth (> 0)"),
    (
        "noise_figure_db",
        "dB",
        "F, radar receiver noise figure (finite)",
    ),
    ("n_pulses", "-", "N_p, pulses per slot (>= 1)"),
    (
        "sigma_req_m",
        "m",
        "σ_req, required 1-σ position accuracy (> 0)",
    ),
    (
        "q0_sq",
        "m², (m/s)²",
        "q_0², process-noise variance, Q = q_0² I_4 (> 0)",
    ),
    (
        "target_speed_max_mps",
        "m/s",
        "V_max^T, target max speed (> 0)",
    ),
    ("area_m", "m", "side of the square area [0, area_m]² (> 0)"),
    (
        "target_start_m",
        "m",
        "p_0, target start [x, y] (inside the area)",
    ),
    (
        "target_end_m",
        "m",
        "p_N, target end [x, y] (inside the area)",
    ),
    (
        "uav_start_std_m",
        "m",
        "σ of the UAV start offset from p_0, per axis (>= 0)",
    ),
    (
        "users_m",
        "m",
        "fixed user positions [[x, y], ...] or null for uniform random (length K)",
    ),
    (
        "kf_init",
        "-",
        "KF start: locked (known state, small covariance) or cold (zero velocity)",
    ),
    (
        "kf_init_pos_std_m",
        "m",
        "locked KF start: 1-σ position error (> 0)",
    ),
    (
        "kf_init_vel_std_mps",
        "m/s",
        "locked KF start: 1-σ velocity error (> 0)",
    ),
    ("snr_eps", "-", "ε of R = σ0²/(SNR_p + ε) I (> 0)"),
    (
        "rzf_alpha_floor",
        "-",
        "floor of the adaptive RZF regulariser α (> 0)",
    ),
    ("logit_scale", "-", "action → logit scale for ℓ and τ (> 0)"),
    (
        "target_accel_std_mps2",
        "m/s²",
        "σ_a, per-axis std of the target's white-noise acceleration (0 = the paper; 0..=100)",
    ),
    (
        "kf_matched_process_noise",
        "-",
        "Kalman process noise: false = the paper's q0² I; true adds σ_a's white-noise acceleration",
    ),
    (
        "rician_k_db",
        "dB",
        "K-factor of Rician user channels, scattered part per slot (null = line of sight; -30..=60)",
    ),
    (
        "rcs_swerling",
        "-",
        "target RCS fluctuation: 0 constant (the paper) or 1 Swerling I (exponential per slot)",
    ),
];

/// Linear quantities derived from [`SystemParams`] once, so no equation converts units.
#[derive(Debug, Clone, PartialEq)]
pub struct Derived {
    /// λ = c / f_c.
    pub wavelength_m: f64,
    /// M = M_x M_y.
    pub m_elems: usize,
    /// P_max in watts.
    pub p_max_w: f64,
    /// G_elem, linear.
    pub g_elem: f64,
    /// G_user, linear.
    pub g_user: f64,
    /// ξ² in watts.
    pub noise_w: f64,
    /// Γ_th, linear.
    pub gamma_th: f64,
    /// F, linear.
    pub noise_figure: f64,
    /// k_B T_0 B F, radar thermal noise power in watts (Eq. SNRp).
    pub radar_noise_w: f64,
    /// σ0 = c / (√8 π B) (Eq. Rcov).
    pub sigma0_m: f64,
    /// SNR_th = (σ0 / σ_req)² (Eq. SNR_threshold), linear.
    pub snr_th: f64,
    /// v_max δt, the largest UAV displacement per slot (constraint C2).
    pub uav_step_max_m: f64,
    /// V_max^T δt, the largest target displacement per slot.
    pub target_step_max_m: f64,
    /// The Rician K-factor, linear (None: line of sight).
    pub rician_k: Option<f64>,
}

/// dB → linear power ratio.
pub fn db_to_lin(db: f64) -> f64 {
    10f64.powf(db / 10.0)
}

/// dBm → watts.
pub fn dbm_to_w(dbm: f64) -> f64 {
    db_to_lin(dbm - 30.0)
}

/// Linear power ratio → dB (−∞ for 0).
pub fn lin_to_db(lin: f64) -> f64 {
    10.0 * lin.log10()
}

impl SystemParams {
    /// Whether `name` is a parameter.
    pub fn has_key(name: &str) -> bool {
        PARAM_DOCS.iter().any(|d| d.0 == name)
    }

    /// Names of every parameter, comma-separated, for error messages.
    pub fn valid_names() -> String {
        PARAM_DOCS
            .iter()
            .map(|d| d.0)
            .collect::<Vec<_>>()
            .join(", ")
    }

    /// Parses a YAML document (all keys optional), then validates. `origin` names the source
    /// (a file path) in error messages.
    pub fn from_yaml_str(text: &str, origin: &str) -> Result<Self> {
        let p: SystemParams = yaml::parse(text, origin)?;
        p.validate()?;
        Ok(p)
    }

    /// Reads and validates a YAML parameter file.
    pub fn from_yaml_file(path: &std::path::Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        Self::from_yaml_str(&text, &path.display().to_string())
    }

    /// Applies one `name=value` override (value in YAML syntax: `4`, `0.5`, `[1, 2]`, `null`).
    /// Does not validate cross-field consistency: call [`SystemParams::validate`] after the
    /// last override.
    pub fn set(&mut self, assignment: &str) -> Result<()> {
        let (name, value) = assignment.split_once('=').ok_or_else(|| {
            Error::param(assignment, "", "expected name=value, e.g. --set k_users=9")
        })?;
        let (name, value) = (name.trim(), value.trim());
        self.set_value(
            name,
            yaml::parse_value(value)
                .map_err(|e| Error::param(name, value, format!("not a YAML value: {e}")))?,
        )
    }

    /// The parameters that the serialised form leaves out at their defaults (added after job
    /// ids existed, so that no id changed), with those defaults.
    pub fn left_out_at_default() -> [(&'static str, yaml::Value); 4] {
        [
            ("target_accel_std_mps2", yaml::Value::from(0.0)),
            ("kf_matched_process_noise", yaml::Value::from(false)),
            ("rician_k_db", yaml::Value::Null),
            ("rcs_swerling", yaml::Value::from(0)),
        ]
    }

    /// Parameter `name`'s value as YAML (None: no such parameter).
    pub fn value(&self, name: &str) -> Option<yaml::Value> {
        yaml::field(self, name).or_else(|| {
            Self::left_out_at_default()
                .into_iter()
                .find(|(n, _)| *n == name)
                .map(|(_, v)| v)
        })
    }

    /// Sets one parameter from a YAML value (used by `--set` and by sweep files).
    pub fn set_value(&mut self, name: &str, value: yaml::Value) -> Result<()> {
        let Some(doc) = PARAM_DOCS.iter().find(|d| d.0 == name) else {
            if MOVED_TO_SCHEMES.contains(&name) {
                return Err(Error::param(
                    name,
                    yaml::to_inline(&value),
                    "a scheme's setting, not a system parameter (docs/USAGE.md, \"Scheme \
                     settings\"): give it with --set beside a --scheme that reads it, or in a \
                     sweep file's base, axes or paired",
                ));
            }
            return Err(Error::unknown(name, &Self::valid_names()));
        };
        *self = yaml::with_field(&*self, name, value, "", doc.2)?;
        Ok(())
    }

    /// Applies several overrides and validates the result.
    pub fn with_overrides<S: AsRef<str>>(mut self, sets: &[S]) -> Result<Self> {
        for s in sets {
            self.set(s.as_ref())?;
        }
        self.validate()?;
        Ok(self)
    }

    /// Checks every range and every cross-field constraint; the error names the parameter and
    /// its valid range.
    pub fn validate(&self) -> Result<()> {
        self.validate_ranges()?;
        self.validate_positions()
    }

    /// Each parameter's own range.
    fn validate_ranges(&self) -> Result<()> {
        fn positive(name: &str, v: f64) -> Result<()> {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(Error::param(name, v, "must be finite and > 0"))
            }
        }
        fn non_negative(name: &str, v: f64) -> Result<()> {
            if v.is_finite() && v >= 0.0 {
                Ok(())
            } else {
                Err(Error::param(name, v, "must be finite and >= 0"))
            }
        }
        fn finite(name: &str, v: f64) -> Result<()> {
            if v.is_finite() {
                Ok(())
            } else {
                Err(Error::param(name, v, "must be finite"))
            }
        }
        fn int_range(name: &str, v: usize, lo: usize, hi: usize) -> Result<()> {
            if (lo..=hi).contains(&v) {
                Ok(())
            } else {
                Err(Error::param(name, v, format!("valid range {lo}..={hi}")))
            }
        }
        int_range("k_users", self.k_users, 1, 64)?;
        int_range("n_slots", self.n_slots, 2, 100_000)?;
        int_range("mx", self.mx, 1, 32)?;
        int_range("my", self.my, 1, 32)?;
        int_range("n_pulses", self.n_pulses, 1, 1_000_000)?;
        positive("slot_s", self.slot_s)?;
        non_negative("uav_speed_max_mps", self.uav_speed_max_mps)?;
        positive("altitude_m", self.altitude_m)?;
        positive("carrier_hz", self.carrier_hz)?;
        finite("p_max_dbm", self.p_max_dbm)?;
        finite("g_elem_dbi", self.g_elem_dbi)?;
        finite("g_user_dbi", self.g_user_dbi)?;
        finite("noise_dbm", self.noise_dbm)?;
        finite("gamma_th_db", self.gamma_th_db)?;
        positive("rcs_m2", self.rcs_m2)?;
        positive("temperature_k", self.temperature_k)?;
        positive("bandwidth_hz", self.bandwidth_hz)?;
        finite("noise_figure_db", self.noise_figure_db)?;
        positive("sigma_req_m", self.sigma_req_m)?;
        positive("q0_sq", self.q0_sq)?;
        positive("target_speed_max_mps", self.target_speed_max_mps)?;
        positive("area_m", self.area_m)?;
        non_negative("uav_start_std_m", self.uav_start_std_m)?;
        positive("kf_init_pos_std_m", self.kf_init_pos_std_m)?;
        positive("kf_init_vel_std_mps", self.kf_init_vel_std_mps)?;
        positive("snr_eps", self.snr_eps)?;
        positive("rzf_alpha_floor", self.rzf_alpha_floor)?;
        positive("logit_scale", self.logit_scale)?;
        if !(0.0..=100.0).contains(&self.target_accel_std_mps2) {
            return Err(Error::param(
                "target_accel_std_mps2",
                self.target_accel_std_mps2,
                "valid range 0..=100 (0: the paper's path)",
            ));
        }
        if let Some(k) = self.rician_k_db.filter(|k| !(-30.0..=60.0).contains(k)) {
            return Err(Error::param(
                "rician_k_db",
                k,
                "valid range -30..=60 dB, or null for pure line of sight (the paper)",
            ));
        }
        if self.rcs_swerling > 1 {
            return Err(Error::param(
                "rcs_swerling",
                self.rcs_swerling,
                "valid cases 0 (constant RCS, the paper) and 1 (Swerling I)",
            ));
        }
        Ok(())
    }

    /// The target's path and fixed user positions inside the area, and one per user.
    fn validate_positions(&self) -> Result<()> {
        let inside = |p: &[f64; 2]| {
            p.iter()
                .all(|c| c.is_finite() && *c >= 0.0 && *c <= self.area_m)
        };
        for (name, p) in [
            ("target_start_m", &self.target_start_m),
            ("target_end_m", &self.target_end_m),
        ] {
            if !inside(p) {
                return Err(Error::param(
                    name,
                    format!("{p:?}"),
                    format!("each coordinate must lie in [0, area_m = {}]", self.area_m),
                ));
            }
        }
        if let Some(users) = &self.users_m {
            if users.len() != self.k_users {
                return Err(Error::param(
                    "users_m",
                    format!("{} positions", users.len()),
                    format!("must list exactly k_users = {} positions", self.k_users),
                ));
            }
            if let Some(p) = users.iter().find(|p| !inside(p)) {
                return Err(Error::param(
                    "users_m",
                    format!("{p:?}"),
                    format!("each coordinate must lie in [0, area_m = {}]", self.area_m),
                ));
            }
        }
        Ok(())
    }

    /// The derived linear quantities (computed once per environment).
    pub fn derived(&self) -> Derived {
        let wavelength_m = SPEED_OF_LIGHT_MPS / self.carrier_hz;
        let noise_figure = db_to_lin(self.noise_figure_db);
        let sigma0_m = crate::physics::radar::sigma0_m(self.bandwidth_hz);
        Derived {
            wavelength_m,
            m_elems: self.mx * self.my,
            p_max_w: dbm_to_w(self.p_max_dbm),
            g_elem: db_to_lin(self.g_elem_dbi),
            g_user: db_to_lin(self.g_user_dbi),
            noise_w: dbm_to_w(self.noise_dbm),
            gamma_th: db_to_lin(self.gamma_th_db),
            noise_figure,
            radar_noise_w: crate::physics::radar::thermal_noise_w(
                self.temperature_k,
                self.bandwidth_hz,
                noise_figure,
            ),
            sigma0_m,
            snr_th: crate::physics::radar::snr_threshold(sigma0_m, self.sigma_req_m),
            uav_step_max_m: self.uav_speed_max_mps * self.slot_s,
            target_step_max_m: self.target_speed_max_mps * self.slot_s,
            rician_k: self.rician_k_db.map(db_to_lin),
        }
    }

    /// YAML with each parameter's unit and meaning as a trailing comment.
    pub fn to_annotated_yaml(&self) -> String {
        let mut out = String::new();
        for (name, unit, doc) in PARAM_DOCS {
            let v = self.value(name).expect("PARAM_DOCS names fields");
            out.push_str(&format!(
                "{name}: {}  # [{unit}] {doc}\n",
                yaml::to_inline(&v)
            ));
        }
        out
    }

    /// Plain YAML (round-trips through [`SystemParams::from_yaml_str`]).
    pub fn to_yaml(&self) -> String {
        yaml::to_string(self)
    }
}
