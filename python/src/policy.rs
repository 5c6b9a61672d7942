//! Policies for Python: a baseline or a trained policy (`Policy`), and the evaluation of a
//! scheme, a run directory or a Python callable on the standard episodes.

use std::path::PathBuf;

use numpy::prelude::*;
use numpy::{PyArray1, PyReadonlyArray1};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert::{py_err, resolve, settings_of};
use uav_isac::agents::policy::PolicyFile;
use uav_isac::baselines::Policy as RustPolicy;
use uav_isac::env::{Env as _, IsacEnv};
use uav_isac::eval::{episode_columns, Actor};
use uav_isac::schemes::Scheme;
use uav_isac::SystemParams;

/// A baseline (`sags`, `kf-rand`, `kf-follow`, `kf-greedy`) or the trained policy of a run
#[pyclass(name = "Policy", module = "uav_isac._core")]
pub(crate) struct PolicyHandle {
    /// Behind a mutex: a Python object may be shared between threads.
    policy: std::sync::Mutex<Box<dyn RustPolicy>>,
    actor: Actor,
}

impl PolicyHandle {
    pub(crate) fn lock(&self) -> std::sync::MutexGuard<'_, Box<dyn RustPolicy>> {
        // A panic inside a policy leaves no partial state worth refusing.
        self.policy.lock().unwrap_or_else(|e| e.into_inner())
    }
}

#[pymethods]
impl PolicyHandle {
    /// `scheme`: a scheme name; `run_dir`: the run directory of a learned scheme (sac, a2c, rsac).
    #[new]
    #[pyo3(signature = (scheme, run_dir=None))]
    fn new(scheme: &str, run_dir: Option<PathBuf>) -> PyResult<Self> {
        let scheme: Scheme = scheme.parse().map_err(py_err)?;
        let actor = Actor::load(scheme, run_dir.as_deref()).map_err(py_err)?;
        Ok(PolicyHandle {
            policy: std::sync::Mutex::new(actor.make().map_err(py_err)?),
            actor,
        })
    }

    /// Starts episode `seed` (seeds the policy's own randomness, as in `evaluate`).
    fn reset(&mut self, seed: u64) {
        self.lock().reset(seed);
    }

    /// The deterministic action of a trained policy for one observation (numpy in, numpy out,
    /// computed by the Rust actor).
    fn act<'py>(
        &mut self,
        py: Python<'py>,
        obs: PyReadonlyArray1<'py, f32>,
    ) -> PyResult<Bound<'py, PyArray1<f32>>> {
        match &mut self.actor {
            Actor::Learned { policy, .. } => {
                let o = obs.as_slice()?;
                let Some(expected) = policy.obs_dim() else {
                    return Err(PyValueError::new_err(
                        "R-SAC acts through the planner on the environment's state, not on an \
                         observation: use env.step_policy(policy)",
                    ));
                };
                if o.len() != expected {
                    return Err(PyValueError::new_err(format!(
                        "observation: expected length {expected}, got {}",
                        o.len()
                    )));
                }
                let mut out = vec![0.0f32; policy.act_dim()];
                policy.act(o, &mut out);
                Ok(out.into_pyarray(py))
            }
            Actor::Bound(_) => Err(PyValueError::new_err(
                "the lower bound is not a policy: it has an evaluation, no actions",
            )),
            Actor::Baseline(s) | Actor::Configured { scheme: s, .. } => {
                Err(PyValueError::new_err(format!(
                    "{s} is a baseline: it acts on the environment's state, use env.step_policy(policy)"
                )))
            }
        }
    }

    /// The parameters a run of this policy starts from (its training parameters, or the
    /// defaults for a baseline), as YAML.
    #[getter]
    fn base_params_yaml(&self) -> String {
        self.actor.base_params().to_yaml()
    }
}

/// Evaluates a scheme (or run directory) on episodes 100, 101, … as `uav-isac evaluate --out`
/// does (`settings`: the scheme's own settings, as `--settings`); returns the per-episode table
/// as a dict of column name → list.
#[pyfunction]
#[pyo3(signature = (scheme, run_dir=None, episodes=100, threads=None, settings=None, **params))]
pub(crate) fn evaluate<'py>(
    py: Python<'py>,
    scheme: &str,
    run_dir: Option<PathBuf>,
    episodes: usize,
    threads: Option<usize>,
    settings: Option<&Bound<'py, PyDict>>,
    params: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    if !(1..=100_000).contains(&episodes) {
        return Err(PyValueError::new_err(format!(
            "invalid episodes = {episodes}: valid range 1..=100000"
        )));
    }
    let scheme_id: Scheme = scheme.parse().map_err(py_err)?;
    let actor = Actor::with_settings(
        scheme_id,
        run_dir.as_deref(),
        PolicyFile::Returned,
        settings_of(settings)?,
    )
    .map_err(py_err)?;
    let p = resolve(actor.base_params(), params)?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.unwrap_or(0))
        .build()
        .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
    let stats = py
        .detach(|| pool.install(|| actor.evaluate(&p, episodes)))
        .map_err(py_err)?;
    let out = PyDict::new(py);
    out.set_item("scheme", vec![scheme_id.name(); stats.len()])?;
    out.set_item("seed", stats.iter().map(|s| s.seed).collect::<Vec<_>>())?;
    for (name, values) in episode_columns(&stats) {
        out.set_item(name, values)?;
    }
    Ok(out)
}

/// Evaluates `policy`, any callable from an observation (a float32 numpy array) to an action
/// (K + 4 numbers), on episodes 100, 101, … as `evaluate` does a scheme, through the same
/// episode loop; returns the same table, its `scheme` column `scheme`. A result of the wrong
/// length, a non-finite entry or an exception raised by `policy` is one `ValueError` naming
/// the episode and the slot (the policy's exception as its cause).
#[pyfunction]
#[pyo3(signature = (policy, scheme, episodes=100, **params))]
pub(crate) fn evaluate_callable<'py>(
    py: Python<'py>,
    policy: &Bound<'py, PyAny>,
    scheme: &str,
    episodes: usize,
    params: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    if !(1..=100_000).contains(&episodes) {
        return Err(PyValueError::new_err(format!(
            "invalid episodes = {episodes}: valid range 1..=100000"
        )));
    }
    let p = resolve(SystemParams::default(), params)?;
    let stats = run_callable(py, policy, p, episodes)?;
    let out = PyDict::new(py);
    out.set_item("scheme", vec![scheme; stats.len()])?;
    out.set_item("seed", stats.iter().map(|s| s.seed).collect::<Vec<_>>())?;
    for (name, values) in episode_columns(&stats) {
        out.set_item(name, values)?;
    }
    Ok(out)
}

/// The episodes 100, 101, … of `policy` (a callable `obs -> action`) at `params`, through the
/// one episode loop; a failure of the callable is one `ValueError` naming episode and slot.
pub(crate) fn run_callable(
    py: Python<'_>,
    policy: &Bound<'_, PyAny>,
    params: SystemParams,
    episodes: usize,
) -> PyResult<Vec<uav_isac::episode::EpisodeStats>> {
    let mut env = IsacEnv::new(params).map_err(py_err)?;
    let (obs_dim, act_dim) = (env.obs_dim(), env.act_dim());
    let mut obs = vec![0.0f32; obs_dim];
    let mut stats = Vec::with_capacity(episodes);
    for seed in uav_isac::episode::eval_seeds(episodes) {
        // The policy's own failure, kept whole for the exception's cause.
        let mut failure: Option<(usize, PyErr)> = None;
        let result = uav_isac::episode::run_episode_with(
            &mut env,
            seed,
            &mut |env, d| {
                let slot = env.slots_done();
                let fail = |failure: &mut Option<(usize, PyErr)>, e: PyErr| {
                    *failure = Some((slot, e));
                    uav_isac::error::SimError::param("policy", "the callable", "failed")
                };
                env.observe(&mut obs);
                let out = policy
                    .call1((obs.clone().into_pyarray(py),))
                    .map_err(|e| fail(&mut failure, e))?;
                let action: Vec<f32> = out.extract().map_err(|_| {
                    // An array's shape says what went wrong (a batch axis, say) better than
                    // its type alone.
                    let shape = out
                        .getattr("shape")
                        .ok()
                        .and_then(|s| s.str().ok())
                        .map_or(String::new(), |s| format!(" of shape {s}"));
                    let e = PyValueError::new_err(format!(
                        "returned {}{shape}, not a sequence of {act_dim} numbers (K + 4, one \
                         action)",
                        out.get_type()
                            .name()
                            .map(|n| n.to_string())
                            .unwrap_or_default()
                    ));
                    fail(&mut failure, e)
                })?;
                if action.len() != act_dim {
                    let e = PyValueError::new_err(format!(
                        "returned {} numbers; the action has K + 4 = {act_dim}",
                        action.len()
                    ));
                    return Err(fail(&mut failure, e));
                }
                if let Some(i) = action.iter().position(|a| !a.is_finite()) {
                    let e = PyValueError::new_err(format!(
                        "returned a non-finite entry {} at index {i}",
                        action[i]
                    ));
                    return Err(fail(&mut failure, e));
                }
                env.action_to_decision(&action, d)
            },
            |_| {},
        );
        match (result, failure) {
            (Ok(s), _) => stats.push(s),
            (Err(_), Some((slot, cause))) => {
                let e = PyValueError::new_err(format!(
                    "policy failed at evaluation episode seed {seed}, slot {slot}: {}",
                    cause.value(py)
                ));
                e.set_cause(py, Some(cause));
                return Err(e);
            }
            (Err(e), None) => {
                return Err(PyValueError::new_err(format!(
                    "evaluation episode seed {seed}: {e}"
                )))
            }
        }
    }
    Ok(stats)
}
