//! Articulated Body Algorithm: forward dynamics q̈ = FD(q, q̇, τ) in O(n).

use nalgebra::{DVector, Vector6};

use crate::algorithm::aba_batch::{bad_pivot, subtract_friction};
use crate::algorithm::kinematics::joint_placements;
use crate::algorithm::{check_args, check_result, motion_subspace};
use crate::data::Data;
use crate::error::{Error, Result};
use crate::model::{JointKind, Model};
use crate::spatial::{Force, Motion};

fn subspace6(model: &Model, i: usize) -> Vector6<f64> {
    let a = model.axes[i];
    match model.kinds[i] {
        JointKind::Revolute => Vector6::new(0.0, 0.0, 0.0, a.x, a.y, a.z),
        JointKind::Prismatic => Vector6::new(a.x, a.y, a.z, 0.0, 0.0, 0.0),
    }
}

fn force6(f: &Force) -> Vector6<f64> {
    Vector6::new(
        f.linear.x,
        f.linear.y,
        f.linear.z,
        f.angular.x,
        f.angular.y,
        f.angular.z,
    )
}

fn force_from6(v: &Vector6<f64>) -> Force {
    Force {
        linear: v.fixed_rows::<3>(0).into(),
        angular: v.fixed_rows::<3>(3).into(),
    }
}

/// Forward dynamics by the Articulated Body Algorithm: `q̈ = M⁻¹(τ − N(q, q̇))`.
///
/// Arguments: `q`, `qd` (= q̇), `tau`, each of length `model.nv()` and finite. Includes the
/// actuator terms (armature adds to each joint's articulated inertia, friction is subtracted
/// from `tau`), consistent with [`crate::rnea`]: `aba(q, qd, rnea(q, qd, qdd)) == qdd`. Result in
/// `data.qdd`. Fails with [`Error::SingularMassMatrix`] when a joint's articulated inertia is
/// not positive.
///
/// Runs the model's generated kernel when it has one ([`Model::kernel`]), else its plant
/// kernel ([`Model::plant_kernel`]: the PUMA 560 with any payload, link masses or
/// armatures); then its bits equal one lane of [`crate::aba_batch`] and
/// [`crate::aba_batch_each`] on the same model. Without either, the nalgebra passes here
/// (faster one state at a time than the lane-generic passes), which equal
/// [`crate::aba_batch`] row by row to a few ulps.
pub fn aba<'a>(
    model: &Model,
    data: &'a mut Data,
    q: &[f64],
    qd: &[f64],
    tau: &[f64],
) -> Result<&'a DVector<f64>> {
    check_args(model, data, &[("q", q), ("qd", qd), ("tau", tau)])?;
    let n = model.nv();
    if let Some(fd) = model.fd() {
        subtract_friction(model, qd, tau, &mut data.scratch_a);
        let pivots = &mut data.scratch_b;
        fd.one(q, qd, &data.scratch_a, data.qdd.as_mut_slice(), pivots);
        if let Some((pivot, value)) = bad_pivot(&data.scratch_b) {
            return Err(Error::SingularMassMatrix { pivot, value });
        }
        check_result("qdd", data.qdd.as_slice(), n)?;
        return Ok(&data.qdd);
    }
    joint_placements(model, data, q);
    let n = model.nv();
    for i in 0..n {
        let li = &data.li_m_i[i];
        let sv = motion_subspace(model, i, qd[i]);
        let vi = match model.parents[i] {
            Some(p) => li.act_inv_motion(&data.v[p]) + sv,
            None => sv,
        };
        data.v[i] = vi;
        data.c_bias[i] = vi.cross_motion(&sv);
        let inertia = &model.inertias[i];
        data.ia[i] = inertia.matrix();
        data.pa[i] = force6(&vi.cross_force(&inertia.mul_motion(&vi)));
    }
    for i in (0..n).rev() {
        let s = subspace6(model, i);
        let u_vec = data.ia[i] * s;
        let d = s.dot(&u_vec) + model.actuators[i].armature;
        if !(d > 0.0 && d.is_finite()) {
            return Err(Error::SingularMassMatrix { pivot: i, value: d });
        }
        let d_inv = 1.0 / d;
        let u = tau[i] - model.actuators[i].friction(qd[i]) - s.dot(&data.pa[i]);
        data.u_vec[i] = u_vec;
        data.d_inv[i] = d_inv;
        data.u_scalar[i] = u;
        if let Some(p) = model.parents[i] {
            let ia = data.ia[i] - u_vec * u_vec.transpose() * d_inv;
            let pa = data.pa[i] + ia * data.c_bias[i].to_vector() + u_vec * (u * d_inv);
            let ia_p = data.li_m_i[i].transform_inertia_matrix(&ia);
            data.ia[p] += ia_p;
            let fp = data.li_m_i[i].act_force(&force_from6(&pa));
            data.pa[p] += force6(&fp);
        }
    }
    let a0 = Motion {
        linear: -model.gravity,
        angular: nalgebra::Vector3::zeros(),
    };
    for i in 0..n {
        let li = &data.li_m_i[i];
        let ap = match model.parents[i] {
            Some(p) => li.act_inv_motion(&data.a[p]),
            None => li.act_inv_motion(&a0),
        } + data.c_bias[i];
        let qdd = (data.u_scalar[i] - data.u_vec[i].dot(&ap.to_vector())) * data.d_inv[i];
        data.qdd[i] = qdd;
        data.a[i] = ap + motion_subspace(model, i, qdd);
    }
    check_result("qdd", data.qdd.as_slice(), model.nv())?;
    Ok(&data.qdd)
}
