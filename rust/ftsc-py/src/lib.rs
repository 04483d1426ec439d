//! Python bindings of `ftsc-core`: type and error conversion only.
//!
//! Scenarios cross as JSON text (the Python front resolves and checks keys, the
//! core validates values); results come back as numpy arrays. Every core error maps
//! to an exception defined in `ftsc.errors`; long runs release the GIL.

use ftsc_core::{run_range_cancellable, Metrics, Run, Sampler, TrajectorySpec, Variation, N_COLUMNS};
use ftsc_core::{Error, Scenario};
use numpy::ndarray::{Array2, Array3};
use numpy::{IntoPyArray, PyArray1};
use pyo3::prelude::*;
use pyo3::types::PyDict;

mod interrupt;
mod stepping;

pyo3::import_exception!(ftsc.errors, ConfigError);
pyo3::import_exception!(ftsc.errors, DivergenceError);

fn run_to_dict<'py>(py: Python<'py>, run: Run) -> PyResult<Bound<'py, PyDict>> {
    let out = PyDict::new(py);
    let rows = run.rows;
    let data = Array2::from_shape_vec((rows, N_COLUMNS), run.data).expect("rows × columns matches the recorded length");
    out.set_item("data", data.into_pyarray(py))?;
    let metrics = PyDict::new(py);
    for (name, values) in run.metrics.arrays() {
        metrics.set_item(name, PyArray1::from_slice(py, &values))?;
    }
    out.set_item("metrics", metrics)?;
    out.set_item("steps", run.steps)?;
    out.set_item("step", PyArray1::from_slice(py, &run.step))?;
    out.set_item("set_point", PyArray1::from_slice(py, &run.set_point))?;
    out.set_item("warning", run.warning)?;
    Ok(out)
}

pub(crate) fn to_py_err(py: Python<'_>, err: Error) -> PyErr {
    let mut message = err.to_string();
    if let Error::Diverged(d) = &err {
        if let Some(w) = &d.partial.warning {
            message = format!("{message}; note: {w}");
        }
    }
    match err {
        Error::Config { .. } | Error::Parse { .. } => ConfigError::new_err(message),
        Error::Cancelled { .. } => pyo3::exceptions::PyKeyboardInterrupt::new_err(message),
        Error::Diverged(d) => {
            let state: Py<PyAny> = PyArray1::from_slice(py, &d.state).into_any().unbind();
            match run_to_dict(py, d.partial) {
                Ok(partial) => DivergenceError::new_err((message, d.t, state, partial.into_any().unbind())),
                Err(e) => e,
            }
        }
        // `Error` is non-exhaustive: a variant this binding does not know yet is
        // an `ftsc.errors.FtscError` (the base class) with its message
        _ => interrupt::FtscError::new_err(message),
    }
}

pub(crate) fn parse(scenario_json: &str) -> PyResult<Scenario> {
    Python::attach(|py| Scenario::from_json(scenario_json).map_err(|e| to_py_err(py, e)))
}

/// Runs one scenario (JSON text of the documented shape). With `record` false only
/// the metrics are computed. Returns `{"data": (rows, 48) array, "metrics": {...},
/// "steps": int}`; raises `ftsc.errors.ConfigError` or `ftsc.errors.DivergenceError`.
#[pyfunction]
#[pyo3(signature = (scenario_json, record = true))]
fn simulate<'py>(py: Python<'py>, scenario_json: &str, record: bool) -> PyResult<Bound<'py, PyDict>> {
    let sc = parse(scenario_json)?;
    let run = interrupt::interruptible(py, move |cancel| {
        ftsc_core::simulate_opts(&sc, &ftsc_core::RunOptions { record, thin: 1, cancel: Some(cancel) })
    })?;
    match run {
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

/// What the front end needs to know about the format and the results, as JSON
/// (signals, columns, channels, metrics, statuses, choices, constants).
#[pyfunction]
fn schema() -> String {
    ftsc_core::schema::schema_json()
}

/// The compiled copies of the closed loop this process runs (single runs,
/// blocks), why, those the CPU can run, and whether the copies were compiled
/// with hardware gathers: ``{"single", "block", "reason", "available",
/// "gathers"}``. Raises ``ConfigError`` for an invalid ``FTSC_SIMD``.
#[pyfunction]
fn simd_paths(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let paths = ftsc_core::simd_paths().map_err(|e| to_py_err(py, e))?;
    let out = PyDict::new(py);
    out.set_item("single", paths.single.name())?;
    out.set_item("block", paths.block.name())?;
    out.set_item("reason", paths.reason)?;
    out.set_item("available", ftsc_core::simd_available().iter().map(|s| s.name()).collect::<Vec<_>>())?;
    out.set_item("gathers", ftsc_core::hardware_gathers())?;
    Ok(out)
}

/// Number of rows the recording of a scenario has.
#[pyfunction]
fn record_rows(scenario_json: &str) -> PyResult<u64> {
    Ok(parse(scenario_json)?.record_rows())
}

/// The step sizes and final set-points (6 each, NaN where none) a run of the
/// scenario measures overshoot and settling against.
#[pyfunction]
fn step_response(scenario_json: &str) -> PyResult<(Vec<f64>, Vec<f64>)> {
    let (step, set) =
        Python::attach(|py| ftsc_core::step_response(&parse(scenario_json)?).map_err(|e| to_py_err(py, e)))?;
    Ok((step.to_vec(), set.to_vec()))
}

/// One of the paper's runs as built in Rust (`case1`, `case1-tsmc`, `case2`, `case2-do`).
#[pyfunction]
fn paper_scenario(name: &str) -> PyResult<String> {
    Scenario::paper(name).map(|sc| sc.to_json()).ok_or_else(|| {
        ConfigError::new_err(format!("unknown paper scenario {name:?}; choose one of {:?}", Scenario::PAPER_NAMES))
    })
}

fn sampler(scenario_json: &str, vary_json: &str) -> PyResult<Sampler> {
    let sc = parse(scenario_json)?;
    let vary: Vec<Variation> =
        serde_json::from_str(vary_json).map_err(|e| ConfigError::new_err(format!("montecarlo.vary: {e}")))?;
    Python::attach(|py| Sampler::new(&sc, vary).map_err(|e| to_py_err(py, e)))
}

/// Runs `start..stop` of a Monte Carlo batch on `threads` threads (0: all cores),
/// with the GIL released. Returns `{"values": (m, n_vary), "status": (m,) uint8,
/// "messages": list[str], "metrics": (m, 8, 6), "trajectories": (m, rows, 48) or
/// None}`; `trajectory_every` > 0 keeps every that many recorded samples.
#[pyfunction]
#[pyo3(signature = (scenario_json, vary_json, seed, start, stop, threads = 0, trajectory_every = 0))]
#[allow(clippy::too_many_arguments)]
fn monte_carlo_chunk<'py>(
    py: Python<'py>,
    scenario_json: &str,
    vary_json: &str,
    seed: u64,
    start: u64,
    stop: u64,
    threads: usize,
    trajectory_every: u64,
) -> PyResult<Bound<'py, PyDict>> {
    if stop < start {
        return Err(ConfigError::new_err(format!("run range {start}..{stop} is empty or reversed")));
    }
    let s = sampler(scenario_json, vary_json)?;
    let traj = (trajectory_every > 0).then_some(TrajectorySpec { every: trajectory_every });
    let nv = s.len();
    let outcomes = interrupt::interruptible(py, move |cancel| {
        run_range_cancellable(&s, seed, start, stop, threads, traj, Some(cancel))
    })?
    .map_err(|e| to_py_err(py, e))?;
    let m = outcomes.len();
    let mut values = Vec::with_capacity(m * nv);
    let mut status = Vec::with_capacity(m);
    let mut messages = Vec::with_capacity(m);
    let n_metrics = Metrics::NAMES.len();
    let mut metrics = Vec::with_capacity(m * n_metrics * 6);
    for o in &outcomes {
        values.extend_from_slice(&o.values);
        status.push(o.status as u8);
        messages.push(o.message.clone());
        for (_, arr) in o.metrics.arrays() {
            metrics.extend_from_slice(&arr);
        }
    }
    let out = PyDict::new(py);
    out.set_item("values", Array2::from_shape_vec((m, nv), values).expect("m × n_vary").into_pyarray(py))?;
    out.set_item("status", PyArray1::from_vec(py, status))?;
    out.set_item("messages", messages)?;
    out.set_item(
        "metrics",
        Array3::from_shape_vec((m, n_metrics, 6), metrics).expect("m × metrics × 6").into_pyarray(py),
    )?;
    if traj.is_some() {
        let rows = outcomes.iter().find_map(|o| o.trajectory.as_ref().map(|t| t.len() / N_COLUMNS));
        let rows = rows.unwrap_or(0);
        let mut data = Vec::with_capacity(m * rows * N_COLUMNS);
        for o in outcomes {
            match o.trajectory {
                Some(t) if t.len() == rows * N_COLUMNS => data.extend_from_slice(&t),
                Some(_) => {
                    return Err(ConfigError::new_err(
                        "trajectories need the same number of samples in every run: \
                         do not vary simulation.dt, simulation.duration or simulation.record_every",
                    ))
                }
                None => data.extend(std::iter::repeat_n(f64::NAN, rows * N_COLUMNS)),
            }
        }
        out.set_item(
            "trajectories",
            Array3::from_shape_vec((m, rows, N_COLUMNS), data).expect("m × rows × columns").into_pyarray(py),
        )?;
    } else {
        out.set_item("trajectories", py.None())?;
    }
    Ok(out)
}

/// Checks a list of variations against a scenario (paths, distribution
/// parameters); raises `ConfigError` naming the first bad one.
#[pyfunction]
fn check_vary(scenario_json: &str, vary_json: &str) -> PyResult<()> {
    sampler(scenario_json, vary_json).map(|_| ())
}

/// Stops every long call (run, batch chunk) running now, on any thread: they
/// raise `KeyboardInterrupt` within a fraction of a second.
#[pyfunction]
fn cancel_running() {
    interrupt::cancel_running();
}

/// Run `run`'s sampled values and its scenario as JSON (or the reason it is invalid).
#[pyfunction]
fn monte_carlo_sample(
    scenario_json: &str,
    vary_json: &str,
    seed: u64,
    run: u64,
) -> PyResult<(Vec<f64>, Option<String>, String)> {
    let s = sampler(scenario_json, vary_json)?;
    let (values, sc) = s.sample(seed, run);
    Ok(match sc {
        Ok(sc) => (values, Some(sc.to_json()), String::new()),
        Err(e) => (values, None, e.to_string()),
    })
}

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    // load numpy's C API now: loading it lazily inside a call that a pending
    // KeyboardInterrupt disturbs fails (and pyo3-numpy panics)
    let _ = PyArray1::<f64>::zeros(m.py(), 1, false);
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(validate, m)?)?;
    m.add_function(wrap_pyfunction!(defaults, m)?)?;
    m.add_function(wrap_pyfunction!(paper_scenario, m)?)?;
    m.add_function(wrap_pyfunction!(monte_carlo_chunk, m)?)?;
    m.add_function(wrap_pyfunction!(monte_carlo_sample, m)?)?;
    m.add_function(wrap_pyfunction!(check_vary, m)?)?;
    m.add_function(wrap_pyfunction!(cancel_running, m)?)?;
    m.add_function(wrap_pyfunction!(simd_paths, m)?)?;
    m.add_function(wrap_pyfunction!(schema, m)?)?;
    m.add_function(wrap_pyfunction!(record_rows, m)?)?;
    m.add_function(wrap_pyfunction!(step_response, m)?)?;
    m.add_class::<stepping::ControllerStepperPy>()?;
    m.add_class::<stepping::PlantStepperPy>()?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
