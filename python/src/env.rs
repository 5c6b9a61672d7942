//! The environments Python steps: one ISAC environment (`Env`) and N of them in lockstep
//! inside Rust (`VecEnv`), each with the frames of its episode when rendering is on.

use numpy::prelude::*;
use numpy::{PyArray1, PyArray2, PyArray3, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert::{
    bounds, frame, info_dict, py_err, python_renderer, resolve, Step, RENDER_OFF,
};
use crate::policy::PolicyHandle;
use uav_isac::env::{Decision, Env as _, IsacEnv};
use uav_isac::figures::frame::FrameRenderer;
use uav_isac::SystemParams;

/// One ISAC environment: `reset(seed)` and `step(action)` of Section III-B, or
/// `step_policy(policy)` for a baseline or trained policy acting on the same state.
#[pyclass(module = "uav_isac._core")]
pub(crate) struct Env {
    env: IsacEnv,
    obs: Vec<f32>,
    decision: Decision,
    /// Present once rendering is enabled (`render_mode="rgb_array"`); None costs nothing.
    renderer: Option<FrameRenderer>,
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
        bounds(py, &self.env)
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

/// next-step autoreset: after a sub-environment's episode ends, its next `step` resets it
/// (seed = its last seed + N) and returns the first observation with reward 0.
#[pyclass(module = "uav_isac._core")]
pub(crate) struct VecEnv {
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
        bounds(py, self.envs.env(0))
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
