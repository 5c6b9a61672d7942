//! `uav_isac._core`: the Rust simulator, baselines and trained policies of uav-isac for Python.
//! The Python package (`uav_isac`) wraps these in Gymnasium's `Env` / `VectorEnv`; everything
//! numeric happens here, on the same code the command line runs.

mod convert;
mod env;
mod external;
mod policy;

use pyo3::prelude::*;

use env::{Env, VecEnv};
use policy::{evaluate, evaluate_callable, PolicyHandle};
use uav_isac::schemes::Scheme;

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
