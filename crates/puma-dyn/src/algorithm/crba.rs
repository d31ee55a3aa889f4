//! Composite Rigid Body Algorithm: the joint-space mass matrix M(q).

use nalgebra::DMatrix;

use crate::algorithm::kinematics::joint_placements;
use crate::algorithm::{check_args, check_result, motion_subspace, project_force};
use crate::data::Data;
use crate::error::Result;
use crate::model::Model;

/// CRBA over the kinematics already in `data.li_m_i`; writes the full symmetric matrix.
pub(crate) fn crba_passes(model: &Model, data: &mut Data) {
    let n = model.nv();
    data.ycrb.copy_from_slice(&model.inertias);
    // Entries of joints on different branches of a tree stay zero.
    if !model.is_chain() {
        data.m.fill(0.0);
    }
    for i in (0..n).rev() {
        let mut f = data.ycrb[i].mul_motion(&motion_subspace(model, i, 1.0));
        data.m[(i, i)] = project_force(model, i, &f) + model.actuators[i].armature;
        let mut j = i;
        while let Some(p) = model.parents[j] {
            f = data.li_m_i[j].act_force(&f);
            j = p;
            let mji = project_force(model, j, &f);
            data.m[(j, i)] = mji;
            data.m[(i, j)] = mji;
        }
        if let Some(p) = model.parents[i] {
            let y = data.ycrb[i].transformed(&data.li_m_i[i]);
            data.ycrb[p] += y;
        }
    }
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
