#![doc = include_str!("../README.md")]
#![warn(missing_docs)]

mod cli;
mod control;
mod disturbance;
mod errors;
mod fuzzy;
mod fuzzy_recipe;
mod interrupt;
mod pil;
mod pyserde;
mod reference;
mod reproduce;
mod robot;
mod robot_batch;
mod simulation;
mod study;

use pyo3::prelude::*;

pub use robot::PyRobot;

#[pymodule]
fn _fvsc(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyRobot>()?;
    m.add_class::<fuzzy::PyEngine>()?;
    m.add_class::<control::PyController>()?;
    m.add_class::<simulation::PySimResult>()?;
    m.add_class::<reproduce::PyReport>()?;
    m.add_function(wrap_pyfunction!(reproduce::_reproduce, m)?)?;
    m.add_function(wrap_pyfunction!(cli::_cli, m)?)?;
    m.add_function(wrap_pyfunction!(cli::_progress_line, m)?)?;
    m.add_function(wrap_pyfunction!(cli::_isa, m)?)?;
    m.add_function(wrap_pyfunction!(control::_law_spec, m)?)?;
    m.add_function(wrap_pyfunction!(fuzzy::_term_membership, m)?)?;
    m.add_function(wrap_pyfunction!(fuzzy::_fuzzy_limits, m)?)?;
    m.add_function(wrap_pyfunction!(fuzzy_recipe::_operator_name, m)?)?;
    m.add_function(wrap_pyfunction!(simulation::_simulate, m)?)?;
    m.add_function(wrap_pyfunction!(simulation::_run_scenario, m)?)?;
    m.add_function(wrap_pyfunction!(pil::_pil, m)?)?;
    m.add_function(wrap_pyfunction!(reference::_reference_eval, m)?)?;
    m.add_function(wrap_pyfunction!(reference::_reference_dof, m)?)?;
    m.add_function(wrap_pyfunction!(disturbance::_noise_sample, m)?)?;
    m.add_function(wrap_pyfunction!(disturbance::_noise_spec, m)?)?;
    m.add_function(wrap_pyfunction!(study::_study_spec, m)?)?;
    m.add_function(wrap_pyfunction!(study::_study_file, m)?)?;
    m.add_function(wrap_pyfunction!(study::_compare_spec, m)?)?;
    m.add_function(wrap_pyfunction!(study::_compare_file, m)?)?;
    m.add_function(wrap_pyfunction!(study::_joint_inertia, m)?)?;
    m.add_function(wrap_pyfunction!(study::_study_size, m)?)?;
    m.add_function(wrap_pyfunction!(study::_study_layout, m)?)?;
    m.add_function(wrap_pyfunction!(study::_check_output, m)?)?;
    m.add_function(wrap_pyfunction!(study::_study_run, m)?)?;
    m.add_function(wrap_pyfunction!(study::_study_json, m)?)?;
    m.add_function(wrap_pyfunction!(study::_set_paths, m)?)?;
    m.add_function(wrap_pyfunction!(study::_get_path, m)?)?;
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
    // Each metric's unit (for axis labels).
    let units = pyo3::types::PyDict::new(m.py());
    for (name, unit) in fvsc_sim::metrics::UNITS {
        units.set_item(name, unit)?;
    }
    m.add("METRIC_UNITS", units)?;
    m.add(
        "PAPER_CONTROLLERS",
        fvsc_sim::scenario::PAPER_CONTROLLERS.to_vec(),
    )?;
    m.add("PD", fvsc_sim::scenario::PD)?;
    m.add("PROPOSED", fvsc_sim::scenario::PROPOSED)?;
    errors::register(m)
}
