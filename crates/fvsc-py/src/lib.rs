//! pyo3 layer of fvsc: `fvsc.Robot` (puma-dyn) in full, and the compiled halves of
//! `fvsc.fuzzy`, `fvsc.control` and `fvsc.simulate`, whose pure-Python halves (`python/fvsc`)
//! convert and check the arguments. Work runs with the GIL released where it is worth it, and
//! every Rust error becomes an exception that subclasses `ValueError`.

mod control;
mod dispatch;
mod errors;
mod fuzzy;
mod robot;
mod sim;

use numpy::PyArray1;
use pyo3::prelude::*;

use errors::FvscError;
pub use robot::PyRobot;

/// `(scenario, controller, t, q, q_des)` of one run, `q` and `q_des` flattened row-major.
type Trace<'py> = (
    String,
    String,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
);

/// Runs the paper's scenarios (`fvsc reproduce`) from TOML text (the built-in
/// `scenarios/paper.toml` when `None`). Returns the table as JSON text and, for PD and the
/// proposed controller in each scenario, `(t, q, q_des)` as float64 arrays.
#[pyfunction]
#[pyo3(signature = (scenario_toml = None))]
fn reproduce<'py>(
    py: Python<'py>,
    scenario_toml: Option<&str>,
) -> PyResult<(String, Vec<Trace<'py>>)> {
    use fvsc::scenario::{ScenarioFile, Table, CONTROLLERS, PAPER_TOML};
    let text = scenario_toml.unwrap_or(PAPER_TOML).to_string();
    let sim_err = errors::sim;
    let (table, traces) = py
        .detach(|| -> Result<_, fvsc::Error> {
            let file = ScenarioFile::from_toml(&text)?;
            let std = file.noise_std()?;
            let mut table = Table::default();
            let mut traces = Vec::new();
            for scenario in ["sine", "sine_noise"] {
                for c in CONTROLLERS {
                    let r = file.run(
                        c,
                        if scenario == "sine_noise" {
                            Some(&std)
                        } else {
                            None
                        },
                        file.noise.seed,
                    )?;
                    table
                        .scenarios
                        .entry(scenario.to_string())
                        .or_default()
                        .insert(c.to_string(), file.cell(&r));
                    if c == "pd" || c == "pd_fvsc" {
                        let flat = |rows: &[Vec<f64>]| {
                            rows.iter().flatten().copied().collect::<Vec<f64>>()
                        };
                        traces.push((
                            scenario.to_string(),
                            c.to_string(),
                            r.t.clone(),
                            flat(&r.q),
                            flat(&r.q_des),
                        ));
                    }
                }
            }
            Ok((table, traces))
        })
        .map_err(sim_err)?;
    let json = serde_json::to_string(&table).map_err(|e| FvscError::new_err(e.to_string()))?;
    let out = traces
        .into_iter()
        .map(|(s, c, t, q, qd)| {
            (
                s,
                c,
                PyArray1::from_vec(py, t),
                PyArray1::from_vec(py, q),
                PyArray1::from_vec(py, qd),
            )
        })
        .collect();
    Ok((json, out))
}

#[pymodule]
fn _fvsc(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyRobot>()?;
    m.add_class::<fuzzy::PyEngine>()?;
    m.add_class::<control::PyController>()?;
    m.add_class::<sim::PySimResult>()?;
    m.add_function(wrap_pyfunction!(reproduce, m)?)?;
    m.add_function(wrap_pyfunction!(fuzzy::_term_membership, m)?)?;
    m.add_function(wrap_pyfunction!(fuzzy::_fuzzy_limits, m)?)?;
    m.add_function(wrap_pyfunction!(sim::_simulate, m)?)?;
    m.add_function(wrap_pyfunction!(sim::_reference_eval, m)?)?;
    m.add_function(wrap_pyfunction!(sim::_noise_sample, m)?)?;
    m.add("MAX_JOINTS", dispatch::MAX_JOINTS)?;
    errors::register(m)
}
