//! `uav_isac._core`: the Rust simulator, baselines and trained policies of uav-isac for Python.
//! The Python package (`uav_isac`) wraps these in Gymnasium's `Env` / `VectorEnv`; everything
//! numeric happens here, on the same code the command line runs.

mod external;

use std::path::PathBuf;

use numpy::prelude::*;
use numpy::{PyArray1, PyArray2, PyArray3, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use uav_isac::baselines::Policy as RustPolicy;
use uav_isac::env::{Decision, Env as _, IsacEnv, SlotInfo};
use uav_isac::eval::{episode_columns, Actor};
use uav_isac::figures::frame::{FrameRenderer, FRAME_PX};
use uav_isac::params::lin_to_db;
use uav_isac::schemes::Scheme;
use uav_isac::SystemParams;

/// An error of any layer as a Python exception: bad values are `ValueError`s with the CLI's
/// message.
fn py_err(e: impl Into<uav_isac::Error>) -> PyErr {
    use uav_isac::error::SimError;
    let e = e.into();
    match e.sim() {
        Some(
            SimError::InvalidParam { .. }
            | SimError::UnknownParam { .. }
            | SimError::Yaml { .. }
            | SimError::Shape { .. },
        ) => PyValueError::new_err(e.to_string()),
        _ => PyRuntimeError::new_err(e.to_string()),
    }
}

/// A Python value as YAML text (the form `--set name=value` takes).
fn yaml_of(v: &Bound<'_, PyAny>) -> PyResult<String> {
    if v.is_none() {
        return Ok("null".into());
    }
    if let Ok(b) = v.extract::<bool>() {
        return Ok(b.to_string());
    }
    if let Ok(s) = v.extract::<String>() {
        // A quoted scalar, so that "1" stays a string and `drawn` a name.
        return Ok(format!("'{}'", s.replace('\'', "''")));
    }
    if let Ok(list) = v.cast::<PyList>() {
        let items: PyResult<Vec<String>> = list.iter().map(|x| yaml_of(&x)).collect();
        return Ok(format!("[{}]", items?.join(", ")));
    }
    if let Ok(t) = v.extract::<Vec<Bound<'_, PyAny>>>() {
        let items: PyResult<Vec<String>> = t.iter().map(yaml_of).collect();
        return Ok(format!("[{}]", items?.join(", ")));
    }
    Ok(v.str()?.to_string())
}

/// The defaults of Table I with `params` (keyword arguments) applied, validated.
fn resolve(base: SystemParams, params: Option<&Bound<'_, PyDict>>) -> PyResult<SystemParams> {
    let mut sets = Vec::new();
    if let Some(d) = params {
        for (k, v) in d.iter() {
            sets.push(format!("{}={}", k.extract::<String>()?, yaml_of(&v)?));
        }
    }
    base.with_overrides(&sets).map_err(py_err)
}

/// The slot's physics as a dict (the `trace` columns, per user as arrays).
fn info_dict<'py>(py: Python<'py>, env: &IsacEnv, info: &SlotInfo) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let xy = |p: [f64; 2]| vec![p[0], p[1]].into_pyarray(py);
    d.set_item("slot", info.slot)?;
    d.set_item(
        "aoi",
        info.aoi
            .iter()
            .map(|&a| a as i64)
            .collect::<Vec<_>>()
            .into_pyarray(py),
    )?;
    d.set_item("mean_aoi", info.mean_aoi)?;
    d.set_item(
        "sinr_db",
        info.sinr
            .iter()
            .map(|&g| lin_to_db(g))
            .collect::<Vec<_>>()
            .into_pyarray(py),
    )?;
    d.set_item("scheduled", info.scheduled.clone().into_pyarray(py))?;
    d.set_item("rho_target", info.rho_target)?;
    d.set_item("rho_users", info.rho_users.clone().into_pyarray(py))?;
    d.set_item("snr_p_db", lin_to_db(info.snr_p))?;
    d.set_item("sensed", info.sensed)?;
    d.set_item("uav", xy(info.uav_m))?;
    d.set_item("target", xy(info.target_m))?;
    d.set_item("beam", xy(info.beam_m))?;
    d.set_item("kf", info.kf_state.to_vec().into_pyarray(py))?;
    d.set_item("measurement", xy(info.meas_m))?;
    let users: Vec<f64> = env.users().iter().flat_map(|u| [u[0], u[1]]).collect();
    d.set_item(
        "users",
        PyArray1::from_vec(py, users).reshape([env.users().len(), 2])?,
    )?;
    Ok(d)
}

/// What `step` returns: (obs, reward, terminated, truncated, info).
type Step<'py> = PyResult<(
    Bound<'py, PyArray1<f32>>,
    f64,
    bool,
    bool,
    Bound<'py, PyDict>,
)>;

/// One ISAC environment: `reset(seed)` and `step(action)` of Section III-B, or
/// `step_policy(policy)` for a baseline or trained policy acting on the same state.
#[pyclass(module = "uav_isac._core")]
struct Env {
    env: IsacEnv,
    obs: Vec<f32>,
    decision: Decision,
    /// Present once rendering is enabled (`render_mode="rgb_array"`); None costs nothing.
    renderer: Option<FrameRenderer>,
}

/// What `render` says when the environment was made without a render mode.
const RENDER_OFF: &str = "rendering is off: create the environment with render_mode=\"rgb_array\"";

/// A new frame renderer for the Python environments (no scheme: drawn in black).
fn python_renderer() -> FrameRenderer {
    FrameRenderer::plain("uav_isac/Isac-v0")
}

/// `renderer`'s frame of `env` as an (H, W, 3) uint8 array.
fn frame<'py>(
    py: Python<'py>,
    renderer: &FrameRenderer,
    env: &IsacEnv,
) -> PyResult<Bound<'py, PyArray3<u8>>> {
    let (w, h) = (FRAME_PX.0 as usize, FRAME_PX.1 as usize);
    let mut rgb = vec![0u8; w * h * 3];
    renderer.render_rgb(env, &mut rgb).map_err(py_err)?;
    PyArray1::from_vec(py, rgb).reshape([h, w, 3])
}

impl Env {
    /// The step's tuple from the environment's state after the slot.
    fn finish<'py>(&mut self, py: Python<'py>, out: uav_isac::env::StepOutcome) -> Step<'py> {
        if let Some(r) = self.renderer.as_mut() {
            r.record(&self.env);
        }
        let info = info_dict(py, &self.env, self.env.info())?;
        Ok((
            self.obs.clone().into_pyarray(py),
            out.reward,
            out.terminated,
            out.truncated,
            info,
        ))
    }
}

#[pymethods]
impl Env {
    #[new]
    #[pyo3(signature = (**params))]
    fn new(params: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let p = resolve(SystemParams::default(), params)?;
        let env = IsacEnv::new(p).map_err(py_err)?;
        let k = env.params().k_users;
        Ok(Env {
            obs: vec![0.0; env.obs_dim()],
            decision: Decision::new(k),
            renderer: None,
            env,
        })
    }

    /// Length of an observation.
    #[getter]
    fn obs_dim(&self) -> usize {
        self.env.obs_dim()
    }
    /// Length of an action (K + 4; each component in [−1, 1]).
    #[getter]
    fn act_dim(&self) -> usize {
        self.env.act_dim()
    }
    /// Lower and upper bounds of each observation feature.
    fn observation_bounds<'py>(
        &self,
        py: Python<'py>,
    ) -> (Bound<'py, PyArray1<f32>>, Bound<'py, PyArray1<f32>>) {
        let (lo, hi) = self.env.observation_bounds();
        (lo.into_pyarray(py), hi.into_pyarray(py))
    }
    /// Slots per episode.
    #[getter]
    fn n_slots(&self) -> usize {
        self.env.params().n_slots
    }
    /// The resolved parameters as YAML (what `uav-isac params` prints, without comments).
    #[getter]
    fn params_yaml(&self) -> String {
        self.env.params().to_yaml()
    }

    /// Starts episode `seed` (layout, target path, noise: the same episode as that seed in
    /// `uav-isac evaluate`/`trace`); returns the first observation.
    fn reset<'py>(&mut self, py: Python<'py>, seed: u64) -> Bound<'py, PyArray1<f32>> {
        self.env.reset(seed, &mut self.obs);
        if let Some(r) = self.renderer.as_mut() {
            r.restart(&self.env);
        }
        self.obs.clone().into_pyarray(py)
    }

    /// Starts keeping what frames need (the UAV's recent path); `render` works from here on.
    fn enable_render(&mut self) {
        let mut r = python_renderer();
        r.restart(&self.env);
        self.renderer = Some(r);
    }

    /// The current state as an (H, W, 3) uint8 frame (`enable_render` first).
    fn render<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray3<u8>>> {
        let r = self
            .renderer
            .as_ref()
            .ok_or_else(|| PyRuntimeError::new_err(RENDER_OFF))?;
        frame(py, r, &self.env)
    }

    /// One slot under `action`: (obs, reward, terminated, truncated, info).
    fn step<'py>(&mut self, py: Python<'py>, action: PyReadonlyArray1<'py, f32>) -> Step<'py> {
        let a = action.as_slice()?;
        let out = self.env.step(a, &mut self.obs).map_err(py_err)?;
        self.finish(py, out)
    }

    /// One slot decided by `policy` from the environment's state (a baseline acts on the
    /// KF prediction and the users' AoI, a trained policy on the observation).
    fn step_policy<'py>(&mut self, py: Python<'py>, policy: &mut PolicyHandle) -> Step<'py> {
        policy.lock().decide(&self.env, &mut self.decision);
        let out = self.env.step_decision(&self.decision).map_err(py_err)?;
        self.env.observe(&mut self.obs);
        self.finish(py, out)
    }

    /// Time-averaged AoI Δ̄ of the episode so far.
    fn time_average_aoi(&self) -> f64 {
        self.env.time_average_aoi()
    }
}

/// N environments stepped in lockstep inside Rust (the GIL released), with Gymnasium's
/// next-step autoreset: after a sub-environment's episode ends, its next `step` resets it
/// (seed = its last seed + N) and returns the first observation with reward 0.
#[pyclass(module = "uav_isac._core")]
struct VecEnv {
    envs: uav_isac::env::VecEnv<IsacEnv>,
    needs_reset: Vec<bool>,
    /// One per sub-environment once rendering is enabled.
    renderers: Vec<FrameRenderer>,
}

#[pymethods]
impl VecEnv {
    #[new]
    #[pyo3(signature = (num_envs, **params))]
    fn new(num_envs: usize, params: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        if !(1..=4096).contains(&num_envs) {
            return Err(PyValueError::new_err(format!(
                "invalid num_envs = {num_envs}: valid range 1..=4096"
            )));
        }
        let p = resolve(SystemParams::default(), params)?;
        let env = IsacEnv::new(p).map_err(py_err)?;
        Ok(VecEnv {
            envs: uav_isac::env::VecEnv::new(&env, num_envs),
            needs_reset: vec![false; num_envs],
            renderers: Vec::new(),
        })
    }

    #[getter]
    fn num_envs(&self) -> usize {
        self.envs.len()
    }
    #[getter]
    fn obs_dim(&self) -> usize {
        self.envs.obs_dim()
    }
    #[getter]
    fn act_dim(&self) -> usize {
        self.envs.act_dim()
    }
    /// Lower and upper bounds of each observation feature (of one sub-environment).
    fn observation_bounds<'py>(
        &self,
        py: Python<'py>,
    ) -> (Bound<'py, PyArray1<f32>>, Bound<'py, PyArray1<f32>>) {
        let (lo, hi) = self.envs.env(0).observation_bounds();
        (lo.into_pyarray(py), hi.into_pyarray(py))
    }

    /// Resets every sub-environment; sub-environment i gets seed `seed + i`.
    fn reset<'py>(&mut self, py: Python<'py>, seed: u64) -> PyResult<Bound<'py, PyArray2<f32>>> {
        let (n, d) = (self.envs.len(), self.envs.obs_dim());
        for i in 0..n {
            self.envs.reset(i, seed + i as u64);
        }
        for (i, r) in self.renderers.iter_mut().enumerate() {
            r.restart(self.envs.env(i));
        }
        self.needs_reset.iter_mut().for_each(|r| *r = false);
        PyArray1::from_vec(py, self.envs.obs().to_vec()).reshape([n, d])
    }

    /// Starts keeping what frames need; `render` works from here on.
    fn enable_render(&mut self) {
        self.renderers = (0..self.envs.len())
            .map(|i| {
                let mut r = python_renderer();
                r.restart(self.envs.env(i));
                r
            })
            .collect();
    }

    /// One (H, W, 3) uint8 frame per sub-environment (`enable_render` first).
    fn render<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyArray3<u8>>>> {
        if self.renderers.is_empty() {
            return Err(PyRuntimeError::new_err(RENDER_OFF));
        }
        (0..self.envs.len())
            .map(|i| frame(py, &self.renderers[i], self.envs.env(i)))
            .collect()
    }

    /// Steps every sub-environment with its row of `actions` (N × act_dim):
    /// (obs N × obs_dim, rewards, terminated, truncated, mean AoI of each slot).
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: PyReadonlyArray2<'py, f32>,
    ) -> PyResult<(
        Bound<'py, PyArray2<f32>>,
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray1<bool>>,
        Bound<'py, PyArray1<bool>>,
        Bound<'py, PyArray1<f64>>,
    )> {
        let n = self.envs.len();
        let (d, a) = (self.envs.obs_dim(), self.envs.act_dim());
        let shape = actions.shape();
        if shape != [n, a] {
            return Err(PyValueError::new_err(format!(
                "actions: expected shape ({n}, {a}), got {shape:?}"
            )));
        }
        let acts = actions.as_slice()?.to_vec();
        let (envs, needs_reset) = (&mut self.envs, &mut self.needs_reset);
        let renderers = &mut self.renderers;
        let result = py.detach(move || -> uav_isac::Result<_> {
            let mut rew = vec![0.0; n];
            let mut term = vec![false; n];
            let mut trunc = vec![false; n];
            let mut aoi = vec![f64::NAN; n];
            for i in 0..n {
                if needs_reset[i] {
                    envs.reset(i, envs.seed(i) + n as u64);
                    needs_reset[i] = false;
                    if let Some(r) = renderers.get_mut(i) {
                        r.restart(envs.env(i));
                    }
                    continue;
                }
                let out = envs.step(i, &acts[i * a..(i + 1) * a])?;
                rew[i] = out.reward;
                term[i] = out.terminated;
                trunc[i] = out.truncated;
                aoi[i] = envs.env(i).info().mean_aoi;
                needs_reset[i] = out.terminated || out.truncated;
                if let Some(r) = renderers.get_mut(i) {
                    r.record(envs.env(i));
                }
            }
            Ok((envs.obs().to_vec(), rew, term, trunc, aoi))
        });
        let (obs, rew, term, trunc, aoi) = result.map_err(py_err)?;
        Ok((
            PyArray1::from_vec(py, obs).reshape([n, d])?,
            rew.into_pyarray(py),
            term.into_pyarray(py),
            trunc.into_pyarray(py),
            aoi.into_pyarray(py),
        ))
    }
}

/// A baseline (`sags`, `kf-rand`, `kf-follow`, `kf-greedy`) or the trained policy of a run
/// directory written by `uav-isac train`.
#[pyclass(name = "Policy", module = "uav_isac._core")]
struct PolicyHandle {
    /// Behind a mutex: a Python object may be shared between threads.
    policy: std::sync::Mutex<Box<dyn RustPolicy>>,
    actor: Actor,
}

impl PolicyHandle {
    fn lock(&self) -> std::sync::MutexGuard<'_, Box<dyn RustPolicy>> {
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
            Actor::Baseline(s) => Err(PyValueError::new_err(format!(
                "{s} is a baseline: it acts on the environment's state, use env.step_policy(policy)"
            ))),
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
/// does; returns the per-episode table as a dict of column name → list.
#[pyfunction]
#[pyo3(signature = (scheme, run_dir=None, episodes=100, threads=None, **params))]
fn evaluate<'py>(
    py: Python<'py>,
    scheme: &str,
    run_dir: Option<PathBuf>,
    episodes: usize,
    threads: Option<usize>,
    params: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    if !(1..=100_000).contains(&episodes) {
        return Err(PyValueError::new_err(format!(
            "invalid episodes = {episodes}: valid range 1..=100000"
        )));
    }
    let scheme_id: Scheme = scheme.parse().map_err(py_err)?;
    let actor = Actor::load(scheme_id, run_dir.as_deref()).map_err(py_err)?;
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
fn evaluate_callable<'py>(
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
fn run_callable(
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
                    let e = PyValueError::new_err(format!(
                        "returned {}, not a sequence of {act_dim} numbers",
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

/// The observation's layout at `k_users`: (name, start, count, stride, doc) for each part, in
/// order; entries `start + i * stride` for i < count.
#[pyfunction]
fn observation_layout(k_users: usize) -> Vec<LayoutRow> {
    layout_rows(uav_isac::env::observation::observation_layout(k_users))
}

/// The action's layout at `k_users`, as [`observation_layout`].
#[pyfunction]
fn action_layout(k_users: usize) -> Vec<LayoutRow> {
    layout_rows(uav_isac::env::observation::action_layout(k_users))
}

/// A layout part as Python sees it: (name, start, count, stride, doc).
type LayoutRow = (&'static str, usize, usize, usize, &'static str);

fn layout_rows(parts: Vec<uav_isac::env::observation::Part>) -> Vec<LayoutRow> {
    parts
        .into_iter()
        .map(|p| (p.name, p.start, p.count, p.stride, p.doc))
        .collect()
}

/// The registered schemes, in legend order.
#[pyfunction]
fn schemes() -> Vec<&'static str> {
    Scheme::all().map(|s| s.name()).collect()
}

/// The documented parameters: (name, unit, description) for every keyword of `Env`.
#[pyfunction]
fn parameters() -> Vec<(&'static str, &'static str, &'static str)> {
    uav_isac::params::PARAM_DOCS.to_vec()
}

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Env>()?;
    m.add_class::<VecEnv>()?;
    m.add_class::<PolicyHandle>()?;
    m.add_function(wrap_pyfunction!(evaluate, m)?)?;
    m.add_function(wrap_pyfunction!(evaluate_callable, m)?)?;
    m.add_function(wrap_pyfunction!(external::evaluate_sweep, m)?)?;
    m.add_function(wrap_pyfunction!(observation_layout, m)?)?;
    m.add_function(wrap_pyfunction!(action_layout, m)?)?;
    m.add_function(wrap_pyfunction!(schemes, m)?)?;
    m.add_function(wrap_pyfunction!(parameters, m)?)?;
    Ok(())
}
