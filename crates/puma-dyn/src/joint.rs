//! The joint types and their motion: a joint's kind, and its transform at a position.

use nalgebra::{Matrix3, Vector3};

use crate::lanes::sin_cos;
use crate::spatial::{rotation_axis_angle, rotation_axis_sin_cos, Se3};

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
    match kind {
        JointKind::Revolute => placed_rotation(placement, axis, sin_cos(revolute_angle(axis, q))),
        JointKind::Prismatic => placement.compose(&joint_transform(kind, axis, q)),
    }
}

/// The angle whose sine and cosine [`placed_rotation`] takes: `q · a_k` about `±e_k` (so
/// that the turn is about `+e_k`), `q` about an oblique axis.
#[inline(always)]
pub(crate) fn revolute_angle(axis: &Vector3<f64>, q: f64) -> f64 {
    match coordinate_axis(axis) {
        Some((k, _, _)) => q * axis[k],
        None => q,
    }
}

/// `Some((k, i, j))` when `axis` is exactly `±e_k` (the normalised axis of URDF's "0 0 1" is
/// exact), `(i, j)` the columns that turn in their plane.
#[inline(always)]
pub(crate) fn coordinate_axis(axis: &Vector3<f64>) -> Option<(usize, usize, usize)> {
    if axis.z.abs() == 1.0 {
        Some((2, 0, 1))
    } else if axis.x.abs() == 1.0 {
        Some((0, 1, 2))
    } else if axis.y.abs() == 1.0 {
        Some((1, 2, 0))
    } else {
        None
    }
}

/// [`placed_joint_transform`] of a revolute joint, given the sine and cosine of
/// [`revolute_angle`].
#[inline(always)]
pub(crate) fn placed_rotation(placement: &Se3, axis: &Vector3<f64>, (s, c): (f64, f64)) -> Se3 {
    let Some((_, i, j)) = coordinate_axis(axis) else {
        return placement.compose(&Se3::new(
            rotation_axis_sin_cos(axis, (s, c)),
            Vector3::zeros(),
        ));
    };
    let r = placement.rotation.as_slice();
    let mut rot = placement.rotation;
    let out = rot.as_mut_slice();
    for row in 0..3 {
        let (ri, rj) = (r[3 * i + row], r[3 * j + row]);
        out[3 * i + row] = ri * c + rj * s;
        out[3 * j + row] = rj * c - ri * s;
    }
    Se3::new(rot, placement.translation)
}
