//! `fvsc.reference`'s Rust side: a reference dict is a `fvsc_sim::ReferenceSpec`, checked and
//! evaluated here.

use fvsc_sim::{Reference, ReferenceSpec};
use numpy::{PyArray1, PyReadonlyArray1};
use pyo3::prelude::*;

use crate::errors;
use crate::pyserde::from_py;

/// A reference spec dict built for `n` joints.
pub(crate) fn reference(spec: &Bound<'_, PyAny>, n: usize) -> PyResult<Reference> {
    let s: ReferenceSpec = from_py(spec, "reference")?;
    s.build(n).map_err(errors::sim)
}

/// `dof` implied by a reference spec dict (`None`: every value is one number).
#[pyfunction]
pub fn _reference_dof(spec: &Bound<'_, PyAny>) -> PyResult<Option<usize>> {
    let s: ReferenceSpec = from_py(spec, "reference")?;
    s.dof().map_err(errors::sim)
}

type Arrays3<'py> = (
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
);

/// `(q_des, qd_des, qdd_des)` of a reference at each time, each flattened `(len(t), n)`.
#[pyfunction]
pub fn _reference_eval<'py>(
    py: Python<'py>,
    spec: &Bound<'py, PyAny>,
    n: usize,
    t: PyReadonlyArray1<'py, f64>,
) -> PyResult<Arrays3<'py>> {
    let r = reference(spec, n)?;
    let t = t.as_array();
    if let Some(x) = t.iter().find(|x| !x.is_finite()) {
        return Err(errors::NonFiniteError::new_err(format!("t contains {x}")));
    }
    let len = t.len().saturating_mul(n);
    let zeros = |what| -> PyResult<Vec<f64>> {
        let mut v = errors::try_vec(len, what)?;
        v.resize(len, 0.0);
        Ok(v)
    };
    let (mut q, mut qd, mut qdd) = (zeros("q_des")?, zeros("qd_des")?, zeros("qdd_des")?);
    for (k, ti) in t.iter().enumerate() {
        let s = k * n..(k + 1) * n;
        let (a, b, c) = (&mut q[s.clone()], &mut qd[s.clone()], &mut qdd[s]);
        r.eval(*ti, a, b, c);
        for (what, v) in [("q_des", &*a), ("qd_des", &*b), ("qdd_des", &*c)] {
            if let Some(x) = v.iter().find(|x| !x.is_finite()) {
                return Err(errors::NonFiniteError::new_err(format!(
                    "the reference's {what} at t = {ti} is {x} (its parameters overflow)"
                )));
            }
        }
    }
    Ok((
        PyArray1::from_vec(py, q),
        PyArray1::from_vec(py, qd),
        PyArray1::from_vec(py, qdd),
    ))
}
