//! `fvsc.reproduce`'s Rust side: the paper's comparison, as `fvsc reproduce` runs it.

use fvsc_sim::reproduce::Options;
use fvsc_sim::Record;
use pyo3::prelude::*;

use crate::{errors, interrupt, simulation};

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
    fn traces(&self) -> Vec<(String, String, simulation::PySimResult)> {
        self.report
            .traces
            .iter()
            .map(|(c, k, r)| {
                (
                    c.clone(),
                    k.clone(),
                    simulation::PySimResult::new(r.clone(), Record::All, self.metrics, None),
                )
            })
            .collect()
    }
}

/// Runs a scenario (TOML text; the built-in `scenarios/paper.toml` when `None`) like `fvsc
/// reproduce`, keeping the full traces of the `(case, controller)` pairs in `traces`;
/// `stiffness` runs its PD-stiffness sweep instead (`fvsc reproduce --stiffness`).
#[pyfunction]
#[pyo3(signature = (scenario_toml = None, seeds = 1, traces = Vec::new(), stiffness = false, scenario_file = None))]
pub fn _reproduce(
    py: Python<'_>,
    scenario_toml: Option<&str>,
    seeds: u64,
    traces: Vec<(String, String)>,
    stiffness: bool,
    scenario_file: Option<&str>,
) -> PyResult<PyReport> {
    let spec = crate::pyserde::scenario(scenario_toml, scenario_file)?;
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
