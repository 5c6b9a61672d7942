//! Conversions between Python and the library: errors as exceptions, keyword arguments as
//! parameters, a slot's physics as a dict, frames as arrays.

use numpy::prelude::*;
use numpy::{PyArray1, PyArray3};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use uav_isac::env::{IsacEnv, SlotInfo};
use uav_isac::figures::frame::{FrameRenderer, FRAME_PX};
use uav_isac::params::lin_to_db;
use uav_isac::yaml::Mapping;
use uav_isac::SystemParams;

/// An error of any layer as a Python exception: bad values are `ValueError`s with the CLI's
/// message.
pub(crate) fn py_err(e: impl Into<uav_isac::Error>) -> PyErr {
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
pub(crate) fn yaml_of(v: &Bound<'_, PyAny>) -> PyResult<String> {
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

/// A scheme's settings given as a dict (`evaluate(..., settings={...})`) as the mapping the
/// scheme reads; its keys are checked by the scheme.
pub(crate) fn settings_of(settings: Option<&Bound<'_, PyDict>>) -> PyResult<Mapping> {
    let mut given = Mapping::new();
    for (k, v) in settings.into_iter().flat_map(|d| d.iter()) {
        let name = k.extract::<String>()?;
        let text = yaml_of(&v)?;
        let value = uav_isac::yaml::parse_value(&text).map_err(|e| {
            PyValueError::new_err(format!(
                "settings[{name:?}] = {text}: not a YAML value: {e}"
            ))
        })?;
        given.insert(name.into(), value);
    }
    Ok(given)
}

/// The defaults of Table I with `params` (keyword arguments) applied, validated.
pub(crate) fn resolve(
    base: SystemParams,
    params: Option<&Bound<'_, PyDict>>,
) -> PyResult<SystemParams> {
    let mut sets = Vec::new();
    if let Some(d) = params {
        for (k, v) in d.iter() {
            sets.push(format!("{}={}", k.extract::<String>()?, yaml_of(&v)?));
        }
    }
    base.with_overrides(&sets).map_err(py_err)
}

/// The slot's physics as a dict (the `trace` columns, per user as arrays).
pub(crate) fn info_dict<'py>(
    py: Python<'py>,
    env: &IsacEnv,
    info: &SlotInfo,
) -> PyResult<Bound<'py, PyDict>> {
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
pub(crate) type Step<'py> = PyResult<(
    Bound<'py, PyArray1<f32>>,
    f64,
    bool,
    bool,
    Bound<'py, PyDict>,
)>;

/// What `render` says when the environment was made without a render mode.
pub(crate) const RENDER_OFF: &str =
    "rendering is off: create the environment with render_mode=\"rgb_array\"";

/// A new frame renderer for the Python environments (no scheme: drawn in black).
pub(crate) fn python_renderer() -> FrameRenderer {
    FrameRenderer::plain("uav_isac/Isac-v0")
}

/// `renderer`'s frame of `env` as an (H, W, 3) uint8 array.
pub(crate) fn frame<'py>(
    py: Python<'py>,
    renderer: &FrameRenderer,
    env: &IsacEnv,
) -> PyResult<Bound<'py, PyArray3<u8>>> {
    let (w, h) = (FRAME_PX.0 as usize, FRAME_PX.1 as usize);
    let mut rgb = vec![0u8; w * h * 3];
    renderer.render_rgb(env, &mut rgb).map_err(py_err)?;
    PyArray1::from_vec(py, rgb).reshape([h, w, 3])
}

/// The observation's lower and upper bounds of `env` as arrays.
pub(crate) fn bounds<'py>(
    py: Python<'py>,
    env: &IsacEnv,
) -> (Bound<'py, PyArray1<f32>>, Bound<'py, PyArray1<f32>>) {
    let (lo, hi) = env.observation_bounds();
    (lo.into_pyarray(py), hi.into_pyarray(py))
}
