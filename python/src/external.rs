//! A Python policy in the record: `evaluate_sweep` evaluates a user's policy at every grid point
//! of a sweep on the evaluation episodes, writes each point's job file as a sweep job does,
//! declares the scheme in the results directory (`schemes::external`) and merges the sweep's
//! tables, so `figures`, `summary` and `docs` show it beside ours.

use std::path::PathBuf;

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use uav_isac::eval::episodes_frame;
use uav_isac::schemes::external;
use uav_isac::sweep::collect::collect;
use uav_isac::sweep::job::{write_result, Layout};
use uav_isac::sweep::SweepFile;
use uav_isac::yaml::Value;

use crate::convert::py_err;
use crate::policy::run_callable;

/// A grid value for Python: a number as float (an integer as int), anything else as its YAML.
fn py_value(py: Python<'_>, v: &Value) -> PyResult<Py<PyAny>> {
    Ok(match v {
        Value::Number(n) if n.is_i64() => n.as_i64().into_pyobject(py)?.into_any().unbind(),
        Value::Number(n) => n.as_f64().into_pyobject(py)?.into_any().unbind(),
        Value::Bool(b) => b.into_pyobject(py)?.to_owned().into_any().unbind(),
        Value::String(s) => s.into_pyobject(py)?.into_any().unbind(),
        other => uav_isac::yaml::to_inline(other)
            .into_pyobject(py)?
            .into_any()
            .unbind(),
    })
}

/// Evaluates `make_policy(point)` (a callable `obs -> action`) at each grid point of `sweep`
/// at `profile` and merges the results into `results`' tables as scheme `scheme` (label
/// `label`). Points already evaluated are kept unless `force`. Returns a dict: `evaluated`,
/// `already_done`, `tables` (the merge's lines).
#[pyfunction]
#[pyo3(signature = (sweep, make_policy, scheme, label, results, profile, force=false))]
#[allow(clippy::too_many_arguments)]
pub fn evaluate_sweep<'py>(
    py: Python<'py>,
    sweep: PathBuf,
    make_policy: &Bound<'py, PyAny>,
    scheme: &str,
    label: &str,
    results: PathBuf,
    profile: &str,
    force: bool,
) -> PyResult<Bound<'py, PyDict>> {
    external::validate(scheme, label).map_err(py_err)?;
    let file = SweepFile::load(&sweep).map_err(py_err)?;
    let exp = file
        .expand(profile, &sweep.display().to_string())
        .map_err(py_err)?;
    let layout = Layout::new(&results);
    // A bad declarations file fails before any evaluation.
    external::declared(&results).map_err(py_err)?;
    let (mut evaluated, mut already_done) = (0usize, 0usize);
    for (job, point) in exp.external_jobs(scheme) {
        if layout.is_done(&job.id) && !force {
            already_done += 1;
            continue;
        }
        let at = PyDict::new(py);
        for (name, v) in &point {
            at.set_item(name, py_value(py, v)?)?;
        }
        at.set_item("k_users", job.spec.params.k_users)?;
        let policy = make_policy.call1((&at,))?;
        let started = std::time::Instant::now();
        let stats =
            run_callable(py, &policy, job.spec.params.clone(), job.spec.episodes).map_err(|e| {
                let shown = uav_isac::sweep::expand::show_point(&point);
                let wrapped = PyValueError::new_err(format!(
                    "{scheme} at {}: {}",
                    if shown.is_empty() {
                        "the base point".into()
                    } else {
                        shown
                    },
                    e.value(py)
                ));
                wrapped.set_cause(py, e.cause(py));
                wrapped
            })?;
        let mut df = episodes_frame(scheme, &stats).map_err(py_err)?;
        write_result(&job, &layout, &mut df, started.elapsed().as_secs_f64()).map_err(py_err)?;
        evaluated += 1;
    }
    external::declare(&results, scheme, label, &exp.name).map_err(py_err)?;
    let merged = collect(&exp, &layout).map_err(py_err)?;
    let out = PyDict::new(py);
    out.set_item("evaluated", evaluated)?;
    out.set_item("already_done", already_done)?;
    out.set_item("tables", merged.lines())?;
    Ok(out)
}
