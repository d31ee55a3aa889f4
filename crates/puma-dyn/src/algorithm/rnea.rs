//! Recursive Newton-Euler: inverse dynamics τ(q, q̇, q̈), gravity g(q), nonlinear effects.

use nalgebra::DVector;

use crate::algorithm::kinematics::joint_placements;
use crate::algorithm::{
    add_non_finite, check_args, check_result, motion_subspace, project_force, project_force_full,
    saw_only_finite,
};
use crate::data::Data;
use crate::error::Result;
use crate::model::Model;
use crate::spatial::{Force, Motion};

/// The rigid-body RNEA passes over the kinematics already in `data.li_m_i`, writing the joint
/// torques into `data.tau`. `qd` and `qdd` of `None` are zero; `with_gravity` adds `-g` as the
/// base acceleration.
pub(crate) fn rnea_passes(
    model: &Model,
    data: &mut Data,
    qd: Option<&[f64]>,
    qdd: Option<&[f64]>,
    with_gravity: bool,
) {
    let n = model.nv();
    let a0 = Motion {
        linear: if with_gravity {
            -model.gravity
        } else {
            nalgebra::Vector3::zeros()
        },
        angular: nalgebra::Vector3::zeros(),
    };
    for i in 0..n {
        let li = &data.li_m_i[i];
        let (vp, ap) = match model.parents[i] {
            Some(p) => (li.act_inv_motion(&data.v[p]), li.act_inv_motion(&data.a[p])),
            None => (Motion::zero(), li.act_inv_motion(&a0)),
        };
        let (vi, ai) = match qd {
            Some(qd) => {
                let sv = motion_subspace(model, i, qd[i]);
                let vi = vp + sv;
                let mut ai = ap + vi.cross_motion(&sv);
                if let Some(qdd) = qdd {
                    ai = ai + motion_subspace(model, i, qdd[i]);
                }
                (vi, ai)
            }
            None => {
                let ai = match qdd {
                    Some(qdd) => ap + motion_subspace(model, i, qdd[i]),
                    None => ap,
                };
                (vp, ai)
            }
        };
        let inertia = &model.inertias[i];
        let mut f = inertia.mul_motion(&ai);
        if qd.is_some() {
            f += vi.cross_force(&inertia.mul_motion(&vi));
        }
        data.v[i] = vi;
        data.a[i] = ai;
        data.f[i] = f;
    }
    // `Sᵀ f` read off a coordinate axis leaves out the components that are not read, but every
    // body's force, with its velocity and acceleration, reaches its root's with every product:
    // if a root's force overflowed, the torques are taken again with every product, so that they
    // have the non-finite entries that the check of the result names.
    let mut roots = Force::zero();
    for i in (0..n).rev() {
        data.tau[i] = project_force(model, i, &data.f[i]);
        match model.parents[i] {
            Some(p) => {
                let fp = data.li_m_i[i].act_force(&data.f[i]);
                data.f[p] += fp;
            }
            None => add_non_finite(&mut roots, &data.f[i]),
        }
    }
    if !saw_only_finite(&roots) {
        for i in 0..n {
            data.tau[i] = project_force_full(model, i, &data.f[i]);
        }
    }
}

/// Inverse dynamics `τ = M(q)q̈ + C(q,q̇)q̇ + g(q) + τ_act(q̇, q̈)`.
///
/// Arguments: `q`, `qd` (= q̇), `qdd` (= q̈), each of length `model.nv()` and finite.
/// Includes the actuator terms (armature·q̈ + viscous·q̇ + Coulomb(q̇)); use
/// [`Model::rigid`] for the rigid body alone. Result in `data.tau`. For many states at once,
/// [`crate::rnea_batch`] is about four times faster per state.
pub fn rnea<'a>(
    model: &Model,
    data: &'a mut Data,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
) -> Result<&'a DVector<f64>> {
    check_args(model, data, &[("q", q), ("qd", qd), ("qdd", qdd)])?;
    if let Some(k) = model.kernel() {
        // Armature inside the kernel, friction here (it branches on q̇).
        (k.rnea)(q, qd, qdd, data.tau.as_mut_slice(), &mut []);
        for (i, act) in model.actuators.iter().enumerate() {
            data.tau[i] += act.friction(qd[i]);
        }
    } else {
        joint_placements(model, data, q);
        rnea_passes(model, data, Some(qd), Some(qdd), true);
        for (i, act) in model.actuators.iter().enumerate() {
            data.tau[i] += act.armature * qdd[i] + act.friction(qd[i]);
        }
    }
    check_result("tau", data.tau.as_slice(), model.nv())?;
    Ok(&data.tau)
}

/// Generalized gravity `g(q)` (length `model.nv()`), rigid body only (no actuator term acts
/// at rest). Result in `data.g`. Like [`rnea`], [`nonlinear_effects`], [`crate::crba`] and
/// [`crate::aba`], it runs the model's generated kernel when it has one ([`Model::kernel`]).
pub fn gravity<'a>(model: &Model, data: &'a mut Data, q: &[f64]) -> Result<&'a DVector<f64>> {
    check_args(model, data, &[("q", q)])?;
    if let Some(k) = model.kernel() {
        data.scratch_c.fill(0.0);
        let zero = &data.scratch_c;
        (k.rnea)(q, zero, zero, data.g.as_mut_slice(), &mut []);
    } else {
        joint_placements(model, data, q);
        rnea_passes(model, data, None, None, true);
        data.g.copy_from(&data.tau);
    }
    check_result("gravity", data.g.as_slice(), model.nv())?;
    Ok(&data.g)
}

/// Nonlinear effects `N(q, q̇) = C(q,q̇)q̇ + g(q) + friction(q̇)` — the paper's `N` of eq. 1,
/// i.e. `rnea(q, q̇, 0)`. Includes viscous and Coulomb friction (not armature, which needs q̈).
/// Result in `data.nle`.
pub fn nonlinear_effects<'a>(
    model: &Model,
    data: &'a mut Data,
    q: &[f64],
    qd: &[f64],
) -> Result<&'a DVector<f64>> {
    check_args(model, data, &[("q", q), ("qd", qd)])?;
    if let Some(k) = model.kernel() {
        data.scratch_c.fill(0.0);
        (k.rnea)(q, qd, &data.scratch_c, data.nle.as_mut_slice(), &mut []);
        for (i, act) in model.actuators.iter().enumerate() {
            data.nle[i] += act.friction(qd[i]);
        }
        check_result("nonlinear effects", data.nle.as_slice(), model.nv())?;
        return Ok(&data.nle);
    }
    joint_placements(model, data, q);
    rnea_passes(model, data, Some(qd), None, true);
    for (i, act) in model.actuators.iter().enumerate() {
        data.tau[i] += act.friction(qd[i]);
    }
    data.nle.copy_from(&data.tau);
    check_result("nonlinear effects", data.nle.as_slice(), model.nv())?;
    Ok(&data.nle)
}
