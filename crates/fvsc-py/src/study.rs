//! `fvsc.study`, `fvsc.compare` and `fvsc.tune`'s Rust side: a study's or comparison's
//! canonical specification (a Python dict in, the checked spec out as a dict), its size and
//! columns, the runs of a subset of its indices (the unit of work a Dask task executes) without
//! the GIL, and the field-path walker `tune` edits laws with.

use fvsc_sim::{CompareSpec, ScenarioSpec, StudySpec};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors;
use crate::pyserde::{from_py, spec_to_py, to_py};

/// A checked study.
fn study(spec: &Bound<'_, PyAny>) -> PyResult<StudySpec> {
    from_py(spec, "")
}

/// `spec` with its scenario replaced by the scenario file text `scenario_toml` (when given).
fn with_scenario<'py>(
    spec: &Bound<'py, PyAny>,
    scenario_toml: Option<&str>,
    scenario_file: Option<&str>,
) -> PyResult<Bound<'py, PyAny>> {
    if scenario_toml.is_none() {
        return Ok(spec.clone());
    }
    let scenario = crate::pyserde::scenario(scenario_toml, scenario_file)?;
    let copy = spec
        .cast::<PyDict>()
        .map_err(|_| errors::FvscError::new_err("a spec is a dict"))?
        .copy()?;
    // `base` is an alias of `scenario`: one of them, the file's.
    if copy.contains("base")? {
        copy.del_item("base")?;
    }
    copy.set_item("scenario", to_py(spec.py(), &scenario)?)?;
    Ok(copy.into_any())
}

/// The canonical study (base scenario inlined, every field checked, the first point built):
/// `spec` is the study dict (the file format), `scenario_toml` a scenario file's text that
/// replaces its `base`.
#[pyfunction]
#[pyo3(signature = (spec, scenario_toml = None, scenario_file = None))]
pub fn _study_spec(
    py: Python<'_>,
    spec: &Bound<'_, PyAny>,
    scenario_toml: Option<&str>,
    scenario_file: Option<&str>,
) -> PyResult<Py<PyAny>> {
    let spec = study(&with_scenario(spec, scenario_toml, scenario_file)?)?;
    spec.validate().map_err(errors::sim)?;
    spec_to_py(py, &spec)
}

/// The canonical study of a study file (`fvsc study FILE`'s format; a `base` file is found
/// beside it), checked like [`_study_spec`].
#[pyfunction]
pub fn _study_file(py: Python<'_>, path: &str) -> PyResult<Py<PyAny>> {
    let spec = StudySpec::load(std::path::Path::new(path)).map_err(errors::sim)?;
    spec.validate().map_err(errors::sim)?;
    spec_to_py(py, &spec)
}

/// A canonical study as the JSON text the Parquet writers store (`fvsc.study` metadata).
#[pyfunction]
pub fn _study_json(spec: &Bound<'_, PyAny>) -> PyResult<String> {
    serde_json::to_string(&study(spec)?).map_err(|e| errors::FvscError::new_err(e.to_string()))
}

/// Checks an output path before any work (`fvsc_sim::output::check_output`): its extension is
/// one of `extensions` (without the dot), its directory exists; `field` names it in the error.
#[pyfunction]
pub fn _check_output(path: &str, extensions: Vec<String>, field: &str) -> PyResult<()> {
    let exts: Vec<&str> = extensions.iter().map(String::as_str).collect();
    fvsc_sim::output::check_output(std::path::Path::new(path), &exts, field).map_err(errors::sim)
}

/// `(points, runs)` of a canonical study.
#[pyfunction]
pub fn _study_size(spec: &Bound<'_, PyAny>) -> PyResult<(usize, usize)> {
    Ok(study(spec)?.size())
}

/// The study table's layout for `dof` joints (`fvsc_sim::study::layout`): per column, its name
/// and where a row holds its value — `("field", key, 0)`, `("factor", "", k)` (`values[k]`) or
/// `("metric", name, j)` (`metrics[j][name]`).
#[pyfunction]
pub fn _study_layout(
    spec: &Bound<'_, PyAny>,
    dof: usize,
) -> PyResult<Vec<(String, &'static str, &'static str, usize)>> {
    use fvsc_sim::study::Source;
    Ok(fvsc_sim::study::layout(&study(spec)?, dof)
        .into_iter()
        .map(|(name, src)| match src {
            Source::Field(f) => (name, "field", f, 0),
            Source::Factor(k) => (name, "factor", "", k),
            Source::Metric(m, j) => (name, "metric", m, j),
            _ => (name, "field", "", 0),
        })
        .collect())
}

/// The rows (dicts) of runs `indices` (all when `None`), in the order asked, on Rust threads
/// without the GIL; Ctrl-C stops them. `progress(done)` is called every 20 ms that runs
/// finished, with the number done so far.
#[pyfunction]
#[pyo3(signature = (spec, indices = None, progress = None))]
pub fn _study_run(
    py: Python<'_>,
    spec: &Bound<'_, PyAny>,
    indices: Option<Vec<usize>>,
    progress: Option<&Bound<'_, PyAny>>,
) -> PyResult<Py<PyAny>> {
    let spec = study(spec)?;
    let rows = crate::interrupt::with_progress(py, progress, |cancel, tick| {
        fvsc_sim::run_study(&spec, indices.as_deref(), Some(tick), Some(cancel))
    })?
    .map_err(errors::sim)?;
    to_py(py, &rows)
}

/// The canonical comparison (`fvsc_sim::compare::CompareSpec`): `spec` is the Python dict
/// (`base`/`scenario` as in a study, the paper's scenario by default), every field checked.
#[pyfunction]
#[pyo3(signature = (spec, scenario_toml = None, scenario_file = None))]
pub fn _compare_spec(
    py: Python<'_>,
    spec: &Bound<'_, PyAny>,
    scenario_toml: Option<&str>,
    scenario_file: Option<&str>,
) -> PyResult<Py<PyAny>> {
    let spec: CompareSpec = from_py(&with_scenario(spec, scenario_toml, scenario_file)?, "")?;
    spec.validate().map_err(errors::sim)?;
    spec_to_py(py, &spec)
}

/// The canonical comparison of a comparison file (`fvsc compare FILE`'s format; a `base` file
/// is found beside it), checked like [`_compare_spec`].
#[pyfunction]
pub fn _compare_file(py: Python<'_>, path: &str) -> PyResult<Py<PyAny>> {
    let spec = CompareSpec::load(std::path::Path::new(path)).map_err(errors::sim)?;
    spec.validate().map_err(errors::sim)?;
    spec_to_py(py, &spec)
}

/// Each joint's inertia `M_jj` where `case` of the scenario (a dict) starts
/// (`fvsc_sim::compare::joint_inertia`).
#[pyfunction]
pub fn _joint_inertia(scenario: &Bound<'_, PyAny>, case: &str) -> PyResult<Vec<f64>> {
    let spec: ScenarioSpec = from_py(scenario, "scenario")?;
    fvsc_sim::compare::joint_inertia(&spec, case).map_err(errors::sim)
}

/// A copy of `doc` (a spec dict, e.g. a law) with `values` (field path → value) set, by
/// `fvsc_sim::study::set_path`: the walker the studies' factors use.
#[pyfunction]
pub fn _set_paths(
    py: Python<'_>,
    doc: &Bound<'_, PyAny>,
    values: &Bound<'_, PyDict>,
) -> PyResult<Py<PyAny>> {
    let mut doc: serde_json::Value = from_py(doc, "")?;
    for (path, v) in values.iter() {
        let (path, v): (String, f64) = (path.extract()?, v.extract()?);
        let value = serde_json::Number::from_f64(v)
            .map(serde_json::Value::Number)
            .ok_or_else(|| {
                errors::FvscError::new_err(format!("{path}: must be finite, got {v}"))
            })?;
        fvsc_sim::study::set_path(&mut doc, &path, value)
            .map_err(|e| errors::FvscError::new_err(format!("{path}: {e}")))?;
    }
    spec_to_py(py, &doc)
}

/// The value at field path `path` of `doc` (`None` when absent; `fvsc_sim::study::get_path`).
#[pyfunction]
pub fn _get_path(py: Python<'_>, doc: &Bound<'_, PyAny>, path: &str) -> PyResult<Py<PyAny>> {
    let doc: serde_json::Value = from_py(doc, "")?;
    let v = fvsc_sim::study::get_path(&doc, path)
        .map_err(|e| errors::FvscError::new_err(format!("{path}: {e}")))?;
    spec_to_py(py, &v)
}
