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
