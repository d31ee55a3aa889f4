//! Specifications across the boundary: a Python dict is deserialised straight into the serde
//! type (pythonize; no JSON text, so NaN and infinities reach the checks that refuse them), and
//! results go back as Python objects.

use pyo3::prelude::*;

use crate::errors;

/// Any spec type from a Python dict; errors name the field path under `path`.
pub(crate) fn from_py<T: serde::de::DeserializeOwned>(
    d: &Bound<'_, PyAny>,
    path: &str,
) -> PyResult<T> {
    let mut de = pythonize::Depythonizer::from_object(d);
    fvsc_sim::spec::from_deserializer(&mut de).map_err(|e| errors::sim(e.within(path)))
}

/// `v` as Python objects (dicts, lists, floats).
pub(crate) fn to_py<T: serde::Serialize>(py: Python<'_>, v: &T) -> PyResult<Py<PyAny>> {
    Ok(pythonize::pythonize(py, v)
        .map_err(|e| errors::FvscError::new_err(e.to_string()))?
        .unbind())
}

/// A specification as Python objects, in its JSON shape (fixed-size arrays as lists, as the
/// spec files and `json` have them; pythonize alone would make them tuples).
pub(crate) fn spec_to_py<T: serde::Serialize>(py: Python<'_>, v: &T) -> PyResult<Py<PyAny>> {
    let v = serde_json::to_value(v).map_err(|e| errors::FvscError::new_err(e.to_string()))?;
    to_py(py, &v)
}

/// A scenario file's text parsed (the built-in `scenarios/paper.toml` without one); errors
/// name `file` (the path the text was read from) with the line and column.
pub fn scenario(text: Option<&str>, file: Option<&str>) -> PyResult<fvsc_sim::ScenarioSpec> {
    let Some(text) = text else {
        return Ok(fvsc_sim::ScenarioSpec::paper());
    };
    fvsc_sim::ScenarioSpec::from_toml(text).map_err(|e| {
        crate::errors::sim(match file {
            Some(f) => e.in_file(std::path::Path::new(f)),
            None => e,
        })
    })
}
