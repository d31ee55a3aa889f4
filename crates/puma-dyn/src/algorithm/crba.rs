//! Composite Rigid Body Algorithm: the joint-space mass matrix M(q).

use nalgebra::DMatrix;

use crate::algorithm::kinematics::joint_placements;
use crate::algorithm::{
    add_non_finite, check_args, check_result, inertia_times_subspace, inertia_times_subspace_full,
    project_force, project_force_full, saw_only_finite,
};
use crate::data::Data;
use crate::error::Result;
use crate::model::Model;
use crate::spatial::{Force, Inertia};

/// CRBA over the kinematics already in `data.li_m_i`; writes the full symmetric matrix.
///
/// `Y S` and `Sᵀ f` are read off coordinate axes without their products by zero, which would
/// carry an overflow in a component that is not read into `M` as NaN. Every such component
/// still reaches the root's composite inertia or a column's force at the root, so those are
/// checked, and if one overflowed the passes run again with every product: `M` then has the
/// non-finite entries that the check of the result names.
pub(crate) fn crba_passes(model: &Model, data: &mut Data) {
    if !crba_passes_with(model, data, inertia_times_subspace, project_force) {
        crba_passes_with(model, data, inertia_times_subspace_full, project_force_full);
    }
}

/// The passes with the given `Y S` and `Sᵀ f`; whether every column's force at the root and
/// every root's composite inertia is finite.
#[inline(always)]
fn crba_passes_with(
    model: &Model,
    data: &mut Data,
    inertia_times_s: impl Fn(&Model, usize, &Inertia) -> Force,
    project: impl Fn(&Model, usize, &Force) -> f64,
) -> bool {
    let n = model.nv();
    data.ycrb.copy_from_slice(&model.inertias);
    // Entries of joints on different branches of a tree stay zero.
    if !model.is_chain() {
        data.m.fill(0.0);
    }
    let mut seen = Force::zero();
    let mut roots = 0.0;
    for i in (0..n).rev() {
        let mut f = inertia_times_s(model, i, &data.ycrb[i]);
        data.m[(i, i)] = project(model, i, &f) + model.actuators[i].armature;
        let mut j = i;
        while let Some(p) = model.parents[j] {
            f = data.li_m_i[j].act_force(&f);
            j = p;
            let mji = project(model, j, &f);
            data.m[(j, i)] = mji;
            data.m[(i, j)] = mji;
        }
        add_non_finite(&mut seen, &f);
        match model.parents[i] {
            Some(p) => {
                let y = data.ycrb[i].transformed(&data.li_m_i[i]);
                data.ycrb[p] += y;
            }
            None => {
                let y = &data.ycrb[i];
                roots += y.mass * 0.0 + y.first_moment.sum() * 0.0 + y.rotational.sum() * 0.0;
            }
        }
    }
    saw_only_finite(&seen) && roots == 0.0
}

/// Joint-space mass (inertia) matrix `M(q)`, full and symmetric, `nv × nv`.
///
/// Arguments: `q` of length `model.nv()`. Includes the actuator armature on the diagonal
/// (as the Robotics Toolbox's `inertia` and Pinocchio's `model.armature`); use
/// [`Model::rigid`] for the rigid body alone. Result in `data.m`. Runs the model's generated
/// kernel when it has one ([`Model::kernel`]).
pub fn crba<'a>(model: &Model, data: &'a mut Data, q: &[f64]) -> Result<&'a DMatrix<f64>> {
    check_args(model, data, &[("q", q)])?;
    match model.kernel() {
        // Row-major and symmetric: the same as nalgebra's column-major storage.
        Some(k) => (k.crba)(q, &[], &[], data.m.as_mut_slice(), &mut []),
        None => {
            joint_placements(model, data, q);
            crba_passes(model, data);
        }
    }
    check_result("mass matrix", data.m.as_slice(), model.nv())?;
    Ok(&data.m)
}
