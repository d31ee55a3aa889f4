//! The geometric Jacobian of a frame, in the world frame.

use nalgebra::Matrix6xX;

use crate::algorithm::kinematics::{joint_world_placements, update_frames};
use crate::algorithm::{check_args, check_result};
use crate::data::Data;
use crate::error::{Error, Result};
use crate::model::{JointKind, Model};

/// The 6 × nv geometric Jacobian of frame `frame` in the world frame: rows `[linear; angular]`,
/// the linear rows giving the velocity of the frame's origin, both expressed in world axes
/// (Pinocchio's `LOCAL_WORLD_ALIGNED`, the Robotics Toolbox's `jacob0`).
///
/// Arguments: `q` of length `model.nv()`, `frame < model.frames().len()`. Also updates the
/// forward kinematics in `data`. Result in `data.jacobian`.
pub fn frame_jacobian<'a>(
    model: &Model,
    data: &'a mut Data,
    q: &[f64],
    frame: usize,
) -> Result<&'a Matrix6xX<f64>> {
    check_args(model, data, &[("q", q)])?;
    let nf = model.frames.len();
    if frame >= nf {
        return Err(Error::IndexOutOfRange {
            what: "frame",
            index: frame,
            len: nf,
        });
    }
    joint_world_placements(model, data, q);
    update_frames(model, data);
    data.jacobian.fill(0.0);
    let p = data.o_m_f[frame].translation;
    let mut j = model.frames[frame].parent;
    while let Some(i) = j {
        let o = &data.o_m_i[i];
        let axis = o.rotation * model.axes[i];
        let mut col = data.jacobian.column_mut(i);
        match model.kinds[i] {
            JointKind::Revolute => {
                let lin = axis.cross(&(p - o.translation));
                col.fixed_rows_mut::<3>(0).copy_from(&lin);
                col.fixed_rows_mut::<3>(3).copy_from(&axis);
            }
            JointKind::Prismatic => {
                col.fixed_rows_mut::<3>(0).copy_from(&axis);
            }
        }
        j = model.parents[i];
    }
    check_result("jacobian", data.jacobian.as_slice(), 6)?;
    Ok(&data.jacobian)
}

/// [`frame_jacobian`] of the model's end-effector frame.
pub fn jacobian<'a>(model: &Model, data: &'a mut Data, q: &[f64]) -> Result<&'a Matrix6xX<f64>> {
    frame_jacobian(model, data, q, model.end_effector())
}
