//! Python bindings of `ftsc-core`: type and error conversion only.
//!
//! Scenarios cross as JSON text (the Python front resolves and checks keys, the
//! core validates values); results come back as numpy arrays. Every core error maps
//! to an exception defined in `ftsc.errors`; long runs release the GIL.

use ftsc_core::closed_loop::{Run, N_COLUMNS, SIGNALS};
use ftsc_core::metrics::{CHANNELS, CONTROLS};
use ftsc_core::{Error, Scenario};
use numpy::{IntoPyArray, PyArray1};
use pyo3::prelude::*;
use pyo3::types::PyDict;

pyo3::import_exception!(ftsc.errors, ConfigError);
pyo3::import_exception!(ftsc.errors, DivergenceError);

fn run_to_dict<'py>(py: Python<'py>, run: Run) -> PyResult<Bound<'py, PyDict>> {
    let out = PyDict::new(py);
    let rows = run.rows;
    let data = numpy::ndarray::Array2::from_shape_vec((rows, N_COLUMNS), run.data)
        .expect("rows × columns matches the recorded length");
    out.set_item("data", data.into_pyarray(py))?;
    let metrics = PyDict::new(py);
    for (name, values) in run.metrics.arrays() {
        metrics.set_item(name, PyArray1::from_slice(py, &values))?;
    }
    out.set_item("metrics", metrics)?;
    out.set_item("steps", run.steps)?;
    Ok(out)
}

fn to_py_err(py: Python<'_>, err: Error) -> PyErr {
    let message = err.to_string();
    match err {
        Error::Config { .. } | Error::Parse { .. } => ConfigError::new_err(message),
        Error::Diverged(d) => {
            let state: Py<PyAny> = PyArray1::from_slice(py, &d.state).into_any().unbind();
            match run_to_dict(py, d.partial) {
                Ok(partial) => DivergenceError::new_err((message, d.t, state, partial.into_any().unbind())),
                Err(e) => e,
            }
        }
    }
}

fn parse(scenario_json: &str) -> PyResult<Scenario> {
    Python::attach(|py| Scenario::from_json(scenario_json).map_err(|e| to_py_err(py, e)))
}

/// Runs one scenario (JSON text of the documented shape). With `record` false only
/// the metrics are computed. Returns `{"data": (rows, 48) array, "metrics": {...},
/// "steps": int}`; raises `ftsc.errors.ConfigError` or `ftsc.errors.DivergenceError`.
#[pyfunction]
#[pyo3(signature = (scenario_json, record = true))]
fn simulate<'py>(py: Python<'py>, scenario_json: &str, record: bool) -> PyResult<Bound<'py, PyDict>> {
    let sc = parse(scenario_json)?;
    match py.detach(|| ftsc_core::simulate_with(&sc, record)) {
        Ok(run) => run_to_dict(py, run),
        Err(e) => Err(to_py_err(py, e)),
    }
}

/// Validates a scenario; returns it back as canonical JSON (every field present).
#[pyfunction]
fn validate(scenario_json: &str) -> PyResult<String> {
    Ok(parse(scenario_json)?.to_json())
}

/// Default values, as JSON: `{"scenario", "controller": {"ftsc", "tsmc"}, "disturbance"}`.
#[pyfunction]
fn defaults() -> String {
    ftsc_core::scenario::defaults_json()
}

/// One of the paper's runs as built in Rust (`case1`, `case1-tsmc`, `case2`, `case2-do`).
#[pyfunction]
fn paper_scenario(name: &str) -> PyResult<String> {
    Scenario::paper(name)
        .map(|sc| sc.to_json())
        .ok_or_else(|| ConfigError::new_err(format!("unknown paper scenario {name:?}; choose one of {:?}", Scenario::PAPER_NAMES)))
}

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(validate, m)?)?;
    m.add_function(wrap_pyfunction!(defaults, m)?)?;
    m.add_function(wrap_pyfunction!(paper_scenario, m)?)?;
    m.add("SIGNALS", SIGNALS.to_vec())?;
    m.add("N_COLUMNS", N_COLUMNS)?;
    m.add("CHANNELS", CHANNELS.to_vec())?;
    m.add("CONTROLS", CONTROLS.to_vec())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
