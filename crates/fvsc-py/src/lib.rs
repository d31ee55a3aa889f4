#![doc = include_str!("../README.md")]
#![warn(missing_docs)]

mod control;
mod errors;
mod fuzzy;
mod fuzzy_recipe;
mod interrupt;
mod pil;
mod robot;
mod robot_batch;
mod sim;
mod study;

use fvsc_sim::reproduce::Options;
use fvsc_sim::{Record, ScenarioSpec};
use pyo3::prelude::*;

pub use robot::PyRobot;

/// The result of `reproduce`: the table (`str()`), its JSON, and the kept traces.
#[pyclass(name = "_Report", module = "fvsc._fvsc", frozen)]
pub struct PyReport {
    report: fvsc_sim::Report,
    metrics: fvsc_sim::MetricsOptions,
}

#[pymethods]
impl PyReport {
    /// The table, exactly as `fvsc reproduce` prints it.
    fn __str__(&self) -> String {
        self.report.to_string()
    }
    /// The table as JSON text.
    fn to_json(&self) -> String {
        self.report.to_json()
    }
    /// `[(case, controller, run)]` for the traces asked for.
    fn traces(&self) -> Vec<(String, String, sim::PySimResult)> {
        self.report
            .traces
            .iter()
            .map(|(c, k, r)| {
                (
                    c.clone(),
                    k.clone(),
                    sim::PySimResult::new(r.clone(), Record::All, self.metrics, None),
                )
            })
            .collect()
    }
}

/// Runs a scenario (TOML text; the built-in `scenarios/paper.toml` when `None`) like `fvsc
/// reproduce`, keeping the full traces of the `(case, controller)` pairs in `traces`;
/// `stiffness` runs its PD-stiffness sweep instead (`fvsc reproduce --stiffness`).
#[pyfunction]
#[pyo3(signature = (scenario_toml = None, seeds = 1, traces = Vec::new(), stiffness = false))]
fn _reproduce(
    py: Python<'_>,
    scenario_toml: Option<&str>,
    seeds: u64,
    traces: Vec<(String, String)>,
    stiffness: bool,
) -> PyResult<PyReport> {
    let spec = match scenario_toml {
        Some(t) => ScenarioSpec::from_toml(t),
        None => Ok(ScenarioSpec::paper()),
    }
    .map_err(errors::sim)?;
    let spec = if stiffness {
        fvsc_sim::reproduce::stiffness_sweep(
            &spec,
            &[fvsc_sim::scenario::PD, fvsc_sim::scenario::PROPOSED],
            &fvsc_sim::scenario::STIFFNESS_CASES,
        )
        .map_err(errors::sim)?
    } else {
        spec
    };
    let options = Options {
        seeds,
        traces,
        progress: None,
        cancel: None,
    };
    let report = interrupt::interruptible(py, |cancel| {
        let options = Options {
            cancel: Some(cancel),
            ..options
        };
        fvsc_sim::reproduce(&spec, &options)
    })?
    .map_err(errors::sim)?;
    Ok(PyReport {
        report,
        metrics: spec.metrics,
    })
}

#[pymodule]
fn _fvsc(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyRobot>()?;
    m.add_class::<fuzzy::PyEngine>()?;
    m.add_class::<control::PyController>()?;
    m.add_class::<sim::PySimResult>()?;
    m.add_class::<PyReport>()?;
    m.add_function(wrap_pyfunction!(_reproduce, m)?)?;
    m.add_function(wrap_pyfunction!(control::_law_spec, m)?)?;
    m.add_function(wrap_pyfunction!(fuzzy::_term_membership, m)?)?;
    m.add_function(wrap_pyfunction!(fuzzy::_fuzzy_limits, m)?)?;
    m.add_function(wrap_pyfunction!(sim::_simulate, m)?)?;
    m.add_function(wrap_pyfunction!(sim::_run_scenario, m)?)?;
    m.add_function(wrap_pyfunction!(pil::_pil, m)?)?;
    m.add_function(wrap_pyfunction!(sim::_reference_eval, m)?)?;
    m.add_function(wrap_pyfunction!(sim::_reference_dof, m)?)?;
    m.add_function(wrap_pyfunction!(sim::_noise_sample, m)?)?;
    m.add_function(wrap_pyfunction!(sim::_noise_spec, m)?)?;
    m.add_function(wrap_pyfunction!(study::_study_spec, m)?)?;
    m.add_function(wrap_pyfunction!(study::_study_file, m)?)?;
    m.add_function(wrap_pyfunction!(study::_compare_spec, m)?)?;
    m.add_function(wrap_pyfunction!(study::_compare_file, m)?)?;
    m.add_function(wrap_pyfunction!(study::_joint_inertia, m)?)?;
    m.add_function(wrap_pyfunction!(study::_study_size, m)?)?;
    m.add_function(wrap_pyfunction!(study::_study_columns, m)?)?;
    m.add_function(wrap_pyfunction!(study::_check_output, m)?)?;
    m.add_function(wrap_pyfunction!(study::_study_run, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("MAX_JOINTS", fvsc_sim::MAX_JOINTS)?;
    // The layouts Rust owns, for Python to read instead of copying them.
    m.add("TABLES", fvsc_sim::sim::TABLES.to_vec())?;
    m.add("LAW_NAMES", fvsc_sim::law::LAW_NAMES.to_vec())?;
    m.add("PAPER_TOML", fvsc_sim::PAPER_TOML)?;
    m.add(
        "STIFFNESS_CASES",
        fvsc_sim::scenario::STIFFNESS_CASES.to_vec(),
    )?;
    m.add("PAPER_CASES", fvsc_sim::scenario::PAPER_CASES.to_vec())?;
    // Every per-joint metric's name, in the study tables' order.
    let metrics: Vec<&str> = fvsc_sim::JointMetrics::default()
        .values()
        .iter()
        .map(|(n, _)| *n)
        .collect();
    m.add("METRICS", metrics)?;
    m.add(
        "PAPER_CONTROLLERS",
        fvsc_sim::scenario::PAPER_CONTROLLERS.to_vec(),
    )?;
    m.add("PD", fvsc_sim::scenario::PD)?;
    m.add("PROPOSED", fvsc_sim::scenario::PROPOSED)?;
    errors::register(m)
}
