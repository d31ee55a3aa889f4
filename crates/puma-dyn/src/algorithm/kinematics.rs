//! Forward kinematics: every joint frame and every link frame in the world.

use crate::algorithm::{check_args, check_result};
use crate::data::Data;
use crate::error::Result;
use crate::joint::{placed_rotation, revolute_angle};
use crate::lanes::{Lanes, Real, LANES};
use crate::model::{placed_joint_transform, JointKind, Model};
use crate::spatial::Se3;

/// Joint placements `liMi` for configuration `q` (unchecked): all that the dynamics
/// algorithms need, since they work in the joint frames. The sines and cosines of up to
/// [`LANES`] joints come from one lane `sin_cos` (the same bits as one at a time, with the
/// latency of one).
#[inline]
pub(crate) fn joint_placements(model: &Model, data: &mut Data, q: &[f64]) {
    let n = model.nv();
    for start in (0..n).step_by(LANES) {
        let joints = start..(start + LANES).min(n);
        let mut angles = Lanes::splat(0.0);
        for (x, i) in angles.0.iter_mut().zip(joints.clone()) {
            if model.kinds[i] == JointKind::Revolute {
                *x = revolute_angle(&model.axes[i], q[i]);
            }
        }
        let (s, c) = crate::simd::sin_cos_best(angles);
        for (l, i) in joints.enumerate() {
            let placement = &model.placements[i];
            data.li_m_i[i] = match model.kinds[i] {
                JointKind::Revolute => placed_rotation(placement, &model.axes[i], (s.0[l], c.0[l])),
                kind => placed_joint_transform(placement, kind, &model.axes[i], q[i]),
            };
        }
    }
}

/// `liMi` and the world placements `oMi` for configuration `q` (unchecked).
#[inline]
pub(crate) fn joint_world_placements(model: &Model, data: &mut Data, q: &[f64]) {
    joint_placements(model, data, q);
    for i in 0..model.nv() {
        data.o_m_i[i] = match model.parents[i] {
            Some(p) => data.o_m_i[p].compose(&data.li_m_i[i]),
            None => data.li_m_i[i],
        };
    }
}

/// Forward kinematics: fills `data.li_m_i`, `data.o_m_i` (every joint frame) and `data.o_m_f`
/// (every frame: one per URDF link) for `q` (length `model.nv()`), and returns the frame
/// placements.
pub fn forward_kinematics<'a>(model: &Model, data: &'a mut Data, q: &[f64]) -> Result<&'a [Se3]> {
    check_args(model, data, &[("q", q)])?;
    joint_world_placements(model, data, q);
    update_frames(model, data);
    for f in &data.o_m_f {
        check_result("frame placement", f.translation.as_slice(), 3)?;
        check_result("frame rotation", f.rotation.as_slice(), 3)?;
    }
    Ok(&data.o_m_f)
}

pub(crate) fn update_frames(model: &Model, data: &mut Data) {
    for (k, f) in model.frames.iter().enumerate() {
        data.o_m_f[k] = match f.parent {
            Some(j) => data.o_m_i[j].compose(&f.placement),
            None => f.placement,
        };
    }
}

/// The world placement of the end-effector frame at `q` (length `model.nv()`).
pub fn end_effector_placement(model: &Model, data: &mut Data, q: &[f64]) -> Result<Se3> {
    let frames = forward_kinematics(model, data, q)?;
    Ok(frames[model.end_effector()])
}
