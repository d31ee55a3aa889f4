//! `fvsc.disturbance`'s Rust side: a noise dict is a `fvsc_sim::scenario::NoiseSpec`, checked
//! and sampled here.

use fvsc_sim::disturbance::BandLimitedWhiteNoise;
use numpy::{PyArray1, PyReadonlyArray1};
use pyo3::prelude::*;

use crate::errors::{self, FvscError};
use crate::pyserde::from_py;

/// Checks a `NoiseSpec` dict; returns the joint count its values imply.
#[pyfunction]
pub fn _noise_spec(spec: &Bound<'_, PyAny>) -> PyResult<Option<usize>> {
    let s: fvsc_sim::scenario::NoiseSpec = from_py(spec, "noise")?;
    let v = [&s.std, &s.power, &s.relative];
    let dof = v.iter().flat_map(|x| x.as_ref()).find_map(|x| x.dof());
    s.level(dof.unwrap_or(1), "noise.").map_err(errors::sim)?;
    Ok(dof)
}

/// Band-limited white noise (a `NoiseSpec` dict with `std` or `power`) for `n` channels,
/// sampled at each time (any order): `(len(t) × n)` flattened.
#[pyfunction]
pub fn _noise_sample<'py>(
    py: Python<'py>,
    spec: &Bound<'py, PyAny>,
    n: usize,
    t: PyReadonlyArray1<'py, f64>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let s: fvsc_sim::scenario::NoiseSpec = from_py(spec, "noise")?;
    let std = s
        .level(n, "noise.")
        .map_err(errors::sim)?
        .std(s.sample_time)
        .ok_or_else(|| {
            FvscError::new_err("relative noise is sized by a run; sample a std or power block")
        })?;
    let mut b: BandLimitedWhiteNoise = s.block(&std, s.seed).map_err(errors::sim)?;
    let t = t.as_array();
    if let Some(x) = t.iter().find(|x| !x.is_finite()) {
        return Err(errors::NonFiniteError::new_err(format!("t contains {x}")));
    }
    let mut out = errors::try_vec(t.len().saturating_mul(n), "the noise samples")?;
    for ti in t.iter() {
        out.extend_from_slice(b.value(*ti));
    }
    Ok(PyArray1::from_vec(py, out))
}
