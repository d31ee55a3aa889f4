//! `fvsc.study`'s Rust side: a study's canonical specification, its size, and the runs of a
//! subset of its indices (the unit of work a Dask task executes), without the GIL.

use fvsc_sim::StudySpec;
use pyo3::prelude::*;

use crate::errors;

/// A spec file's text (an I/O error names the path).
fn read(path: &str) -> PyResult<(String, &std::path::Path)> {
    let path = std::path::Path::new(path);
    let text = std::fs::read_to_string(path).map_err(|source| {
        errors::sim(fvsc_sim::SimError::Io {
            path: path.display().to_string(),
            source,
        })
    })?;
    Ok((text, path))
}

fn parse(spec_json: &str) -> PyResult<StudySpec> {
    StudySpec::from_json(spec_json).map_err(errors::sim)
}

/// The canonical JSON of a study (base scenario inlined, every field checked, the first point
/// built): `study_json` is the study dict as JSON, `scenario_toml` a scenario file's text that
/// replaces its `base`.
#[pyfunction]
#[pyo3(signature = (study_json, scenario_toml = None))]
pub fn _study_spec(study_json: &str, scenario_toml: Option<&str>) -> PyResult<String> {
    let mut doc: serde_json::Value = serde_json::from_str(study_json)
        .map_err(|e| errors::FvscError::new_err(format!("study: {e}")))?;
    if let (Some(text), Some(map)) = (scenario_toml, doc.as_object_mut()) {
        let scenario = fvsc_sim::ScenarioSpec::from_toml(text).map_err(errors::sim)?;
        map.remove("base");
        map.insert(
            "scenario".into(),
            serde_json::to_value(scenario)
                .map_err(|e| errors::FvscError::new_err(format!("scenario: {e}")))?,
        );
    }
    let spec = parse(&doc.to_string())?;
    spec.validate().map_err(errors::sim)?;
    serde_json::to_string(&spec).map_err(|e| errors::FvscError::new_err(e.to_string()))
}

/// The canonical JSON of a study file (`fvsc study FILE`'s format; a `base` file is found
/// beside it), checked like [`_study_spec`].
#[pyfunction]
pub fn _study_file(path: &str) -> PyResult<String> {
    let (text, path) = read(path)?;
    let spec = StudySpec::from_toml(&text, path.parent()).map_err(errors::sim)?;
    spec.validate().map_err(errors::sim)?;
    serde_json::to_string(&spec).map_err(|e| errors::FvscError::new_err(e.to_string()))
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
pub fn _study_size(spec_json: &str) -> PyResult<(usize, usize)> {
    Ok(parse(spec_json)?.size())
}

/// The study table's column names for `dof` joints (`fvsc_sim::study::column_names`).
#[pyfunction]
pub fn _study_columns(spec_json: &str, dof: usize) -> PyResult<Vec<String>> {
    Ok(fvsc_sim::study::column_names(&parse(spec_json)?, dof))
}

/// The rows (dicts) of runs `indices` (all when `None`), in the order asked, on Rust threads
/// without the GIL; Ctrl-C stops them.
#[pyfunction]
#[pyo3(signature = (spec_json, indices = None))]
pub fn _study_run(
    py: Python<'_>,
    spec_json: &str,
    indices: Option<Vec<usize>>,
) -> PyResult<Py<PyAny>> {
    let spec = parse(spec_json)?;
    let rows = crate::interrupt::interruptible(py, |cancel| {
        fvsc_sim::run_study(&spec, indices.as_deref(), None, Some(cancel))
    })?
    .map_err(errors::sim)?;
    Ok(pythonize::pythonize(py, &rows)
        .map_err(|e| errors::FvscError::new_err(e.to_string()))?
        .unbind())
}

/// The canonical JSON of a comparison (`fvsc_sim::compare::CompareSpec`): `spec_json` is the
/// Python dict as JSON (`base`/`scenario` as in a study), every field checked.
#[pyfunction]
pub fn _compare_spec(spec_json: &str) -> PyResult<String> {
    let spec = fvsc_sim::CompareSpec::from_json(spec_json).map_err(errors::sim)?;
    spec.validate().map_err(errors::sim)?;
    serde_json::to_string(&spec).map_err(|e| errors::FvscError::new_err(e.to_string()))
}

/// The canonical JSON of a comparison file (`fvsc compare FILE`'s format; a `base` file is
/// found beside it), checked like [`_compare_spec`].
#[pyfunction]
pub fn _compare_file(path: &str) -> PyResult<String> {
    let (text, path) = read(path)?;
    let spec = fvsc_sim::CompareSpec::from_toml(&text, path.parent()).map_err(errors::sim)?;
    spec.validate().map_err(errors::sim)?;
    serde_json::to_string(&spec).map_err(|e| errors::FvscError::new_err(e.to_string()))
}

/// Each joint's inertia `M_jj` where `case` of the scenario (JSON) starts
/// (`fvsc_sim::compare::joint_inertia`).
#[pyfunction]
pub fn _joint_inertia(scenario_json: &str, case: &str) -> PyResult<Vec<f64>> {
    let spec: fvsc_sim::ScenarioSpec =
        fvsc_sim::spec::from_json(scenario_json).map_err(errors::sim)?;
    fvsc_sim::compare::joint_inertia(&spec, case).map_err(errors::sim)
}
