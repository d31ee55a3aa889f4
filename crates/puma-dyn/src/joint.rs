//! The joint types and their motion: a joint's kind, and its transform at a position.

use nalgebra::{Matrix3, Vector3};

use crate::lanes::sin_cos;
use crate::spatial::{rotation_axis_angle, Se3};

/// How a one-degree-of-freedom joint moves.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum JointKind {
    /// Rotation about the joint axis (URDF `revolute` and `continuous`).
    Revolute,
    /// Translation along the joint axis (URDF `prismatic`).
    Prismatic,
}

/// The transform of a joint at position `q`: rotation about, or translation along, `axis`.
#[inline]
pub(crate) fn joint_transform(kind: JointKind, axis: &Vector3<f64>, q: f64) -> Se3 {
    match kind {
        JointKind::Revolute => Se3::new(rotation_axis_angle(axis, q), Vector3::zeros()),
        JointKind::Prismatic => Se3::new(Matrix3::identity(), axis * q),
    }
}

/// `placement * joint_transform(kind, axis, q)`, with the common case of a revolute joint about
/// a coordinate axis done on two columns only (12 multiplications instead of 27 plus Rodrigues).
#[inline]
pub(crate) fn placed_joint_transform(
    placement: &Se3,
    kind: JointKind,
    axis: &Vector3<f64>,
    q: f64,
) -> Se3 {
    if kind == JointKind::Revolute {
        // Axis exactly ±e_k (the normalised axis of URDF's "0 0 1" is exact): columns (i, j)
        // of the rotation turn in their plane.
        let (k, i, j) = if axis.z.abs() == 1.0 {
            (2, 0, 1)
        } else if axis.x.abs() == 1.0 {
            (0, 1, 2)
        } else if axis.y.abs() == 1.0 {
            (1, 2, 0)
        } else {
            return placement.compose(&joint_transform(kind, axis, q));
        };
        let (s, c) = sin_cos(q * axis[k]);
        let r = placement.rotation.as_slice();
        let mut rot = placement.rotation;
        let out = rot.as_mut_slice();
        for row in 0..3 {
            let (ri, rj) = (r[3 * i + row], r[3 * j + row]);
            out[3 * i + row] = ri * c + rj * s;
            out[3 * j + row] = rj * c - ri * s;
        }
        return Se3::new(rot, placement.translation);
    }
    placement.compose(&joint_transform(kind, axis, q))
}
