//! The algorithms, one per file. Each takes `(&Model, &mut Data, ...)`, checks the sizes and
//! finiteness of its arguments on entry, writes into `Data` and returns a reference to its result.

pub mod aba;
pub mod aba_batch;
pub mod aba_lanes;
pub(crate) mod aba_passes;
pub mod cholesky;
pub mod coriolis;
pub mod crba;
pub mod jacobian;
pub mod kinematics;
pub mod rnea;
pub mod rnea_batch;

use crate::data::Data;
use crate::error::{Error, Result};
use crate::joint::coordinate_axis;
use crate::model::{JointKind, Model};
use crate::spatial::{Force, Inertia, Motion};
use nalgebra::Vector3;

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

/// `Sᵀ f` for the joint's motion subspace, with every product: a non-finite component of `f`
/// reaches the result (as NaN when the axis's component is 0).
#[inline]
pub(crate) fn project_force_full(model: &Model, i: usize, f: &Force) -> f64 {
    match model.kinds[i] {
        JointKind::Revolute => model.axes[i].dot(&f.angular),
        JointKind::Prismatic => model.axes[i].dot(&f.linear),
    }
}

/// `Sᵀ f` for the joint's motion subspace. About (along) `±e_k` that is `±f_k`: the value of
/// [`project_force_full`] for a finite `f` (only the sign of an exact zero may differ), without
/// its two products by zero. A non-finite component that is not read does not reach the
/// result, so the passes that use it check their forces for overflow themselves.
#[inline]
pub(crate) fn project_force(model: &Model, i: usize, f: &Force) -> f64 {
    let v = match model.kinds[i] {
        JointKind::Revolute => &f.angular,
        JointKind::Prismatic => &f.linear,
    };
    let a = &model.axes[i];
    match coordinate_axis(a) {
        Some((k, _, _)) => a[k] * v[k],
        None => a.dot(v),
    }
}

/// The momentum `Y S` of inertia `y` moving with the joint's motion subspace, with every
/// product (like [`project_force_full`]): `y` times [`motion_subspace`] at 1.
#[inline]
pub(crate) fn inertia_times_subspace_full(model: &Model, i: usize, y: &Inertia) -> Force {
    y.mul_motion(&motion_subspace(model, i, 1.0))
}

/// The momentum `Y S` of inertia `y` moving with the joint's motion subspace
/// ([`inertia_times_subspace_full`]): `(a × h, I a)` revolute, `(m a, h × a)` prismatic. About (along)
/// `±e_k` the cross products and `I a` are entries of `h` and `I` with a sign: the same values
/// without the products by zero, so (like [`project_force`]) a non-finite entry of `y` that is
/// not read does not reach the result.
#[inline]
pub(crate) fn inertia_times_subspace(model: &Model, i: usize, y: &Inertia) -> Force {
    let a = &model.axes[i];
    let Some((k, ci, cj)) = coordinate_axis(a) else {
        return inertia_times_subspace_full(model, i, y);
    };
    let s = a[k];
    let h = &y.first_moment;
    // e_k × h: `(−h_j, h_i, 0)` in the cyclic order (i, j, k).
    let mut ek_h = Vector3::zeros();
    ek_h[ci] = -h[cj] * s;
    ek_h[cj] = h[ci] * s;
    match model.kinds[i] {
        JointKind::Revolute => Force {
            linear: ek_h,
            angular: y.rotational.column(k) * s,
        },
        JointKind::Prismatic => {
            let mut linear = Vector3::zeros();
            linear[k] = y.mass * s;
            Force {
                linear,
                angular: -ek_h,
            }
        }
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

/// `f · 0` added to `acc`: `acc` stays zero while every force added is finite and becomes NaN
/// at the first non-finite component (one multiply-add per component, no branch).
#[inline]
pub(crate) fn add_non_finite(acc: &mut Force, f: &Force) {
    acc.linear += f.linear * 0.0;
    acc.angular += f.angular * 0.0;
}

/// Whether an accumulator of [`add_non_finite`] saw only finite forces.
#[inline]
pub(crate) fn saw_only_finite(acc: &Force) -> bool {
    acc.linear.sum() + acc.angular.sum() == 0.0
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

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Matrix3;

    /// The coordinate-axis forms of `Y S` and `Sᵀ f` are the general products' values (equal
    /// as numbers; only the sign of an exact zero may differ), for revolute and prismatic
    /// joints about `±x`, `±y`, `±z`; an oblique axis takes the general product itself.
    #[test]
    fn coordinate_axis_forms_equal_the_general_products() {
        let mut model = crate::puma560().generic();
        let y = Inertia::from_com(
            3.7,
            Vector3::new(0.11, -0.23, 0.31),
            Matrix3::new(0.5, 0.02, -0.03, 0.02, 0.4, 0.05, -0.03, 0.05, 0.3),
        );
        let f = Force {
            linear: Vector3::new(1.3, -2.9, 0.7),
            angular: Vector3::new(-0.4, 0.9, 2.2),
        };
        let mut axes: Vec<Vector3<f64>> = Vec::new();
        for k in 0..3 {
            for s in [1.0, -1.0] {
                let mut a = Vector3::zeros();
                a[k] = s;
                axes.push(a);
            }
        }
        axes.push(Vector3::new(0.36, -0.48, 0.8));
        for kind in [JointKind::Revolute, JointKind::Prismatic] {
            for a in &axes {
                model.kinds[0] = kind;
                model.axes[0] = *a;
                let general = inertia_times_subspace_full(&model, 0, &y);
                let fast = inertia_times_subspace(&model, 0, &y);
                assert_eq!(fast.linear, general.linear, "{kind:?} about {a:?}");
                assert_eq!(fast.angular, general.angular, "{kind:?} about {a:?}");
                let v = match kind {
                    JointKind::Revolute => f.angular,
                    JointKind::Prismatic => f.linear,
                };
                assert_eq!(
                    project_force(&model, 0, &f),
                    a.dot(&v),
                    "{kind:?} about {a:?}"
                );
                assert_eq!(
                    project_force_full(&model, 0, &f),
                    a.dot(&v),
                    "{kind:?} about {a:?}"
                );
            }
        }
    }
}
