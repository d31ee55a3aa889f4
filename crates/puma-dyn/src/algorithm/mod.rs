//! The algorithms, one per file. Each takes `(&Model, &mut Data, ...)`, checks the sizes and
//! finiteness of its arguments on entry, writes into `Data` and returns a reference to its result.

pub mod aba;
pub mod aba_batch;
pub mod cholesky;
pub mod coriolis;
pub mod crba;
pub mod jacobian;
pub mod kinematics;
pub mod rnea;
pub mod rnea_batch;

use crate::data::Data;
use crate::error::{Error, Result};
use crate::model::{JointKind, Model};
use crate::spatial::Motion;

/// Checks that `data` was made for `model`.
pub(crate) fn check_data(model: &Model, data: &Data) -> Result<()> {
    if data.nv() != model.nv() {
        return Err(Error::SizeMismatch {
            what: "data (dof)",
            expected: model.nv(),
            got: data.nv(),
        });
    }
    if data.o_m_f.len() != model.frames().len() {
        return Err(Error::SizeMismatch {
            what: "data (frames)",
            expected: model.frames().len(),
            got: data.o_m_f.len(),
        });
    }
    Ok(())
}

/// Checks `data` against `model` and each `(name, vector)` argument's length and finiteness.
pub(crate) fn check_args(
    model: &Model,
    data: &Data,
    args: &[(&'static str, &[f64])],
) -> Result<()> {
    check_data(model, data)?;
    for (name, x) in args {
        model.check_vector(name, x)?;
    }
    Ok(())
}

/// The joint's motion subspace `S` times `x`, in the joint frame.
#[inline]
pub(crate) fn motion_subspace(model: &Model, i: usize, x: f64) -> Motion {
    let ax = model.axes[i] * x;
    match model.kinds[i] {
        JointKind::Revolute => Motion {
            linear: nalgebra::Vector3::zeros(),
            angular: ax,
        },
        JointKind::Prismatic => Motion {
            linear: ax,
            angular: nalgebra::Vector3::zeros(),
        },
    }
}

/// `Sᵀ f` for the joint's motion subspace.
#[inline]
pub(crate) fn project_force(model: &Model, i: usize, f: &crate::spatial::Force) -> f64 {
    match model.kinds[i] {
        JointKind::Revolute => model.axes[i].dot(&f.angular),
        JointKind::Prismatic => model.axes[i].dot(&f.linear),
    }
}

/// Whether every value is finite, without a branch per value: `x · 0` is 0 for finite `x` and
/// NaN for ±∞ and NaN, and four running sums of it vectorise.
#[inline]
pub(crate) fn all_finite(values: &[f64]) -> bool {
    let mut acc = [0.0; 4];
    let chunks = values.chunks_exact(4);
    let rest = chunks.remainder();
    for c in chunks {
        for k in 0..4 {
            acc[k] += c[k] * 0.0;
        }
    }
    for (a, x) in acc.iter_mut().zip(rest) {
        *a += x * 0.0;
    }
    (acc[0] + acc[1] + acc[2] + acc[3]) == 0.0
}

/// Checks that a result computed from finite arguments is finite: huge (finite) velocities,
/// accelerations or torques can overflow. `what` names the result, `rows` its row count
/// (nalgebra's column-major storage, so `values[k]` is entry `(k % rows, k / rows)`).
#[inline]
pub(crate) fn check_result(what: &'static str, values: &[f64], rows: usize) -> Result<()> {
    if all_finite(values) {
        return Ok(());
    }
    match values.iter().position(|v| !v.is_finite()) {
        None => Ok(()),
        Some(k) => {
            Err(Error::NonFinite {
                what: if rows == values.len() {
                    format!("{what}[{k}] (overflow: the arguments or the model's parameters are too large)")
                } else {
                    format!(
                    "{what}[{}, {}] (overflow: the arguments or the model's parameters are too large)",
                    k % rows,
                    k / rows
                )
                },
                value: values[k],
            })
        }
    }
}
