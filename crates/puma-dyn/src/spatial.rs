//! Spatial algebra: rigid transforms, motion and force vectors, rigid-body inertias.
//!
//! Conventions follow Pinocchio: a spatial vector is `[linear; angular]`; an [`Se3`] `aMb`
//! maps coordinates of frame `b` into frame `a` (`p_a = R p_b + t`).

use crate::lanes::sin_cos;
use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};

/// A rigid transform `aMb`: rotation `rotation` and translation `translation` of frame `b`
/// expressed in frame `a`.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Se3 {
    /// Rotation of `b` in `a` (columns are `b`'s axes in `a`).
    pub rotation: Matrix3<f64>,
    /// Origin of `b` in `a`.
    pub translation: Vector3<f64>,
}

impl Default for Se3 {
    fn default() -> Self {
        Self::identity()
    }
}

impl Se3 {
    /// The identity transform.
    pub fn identity() -> Self {
        Self {
            rotation: Matrix3::identity(),
            translation: Vector3::zeros(),
        }
    }

    /// A transform from a rotation and a translation.
    pub fn new(rotation: Matrix3<f64>, translation: Vector3<f64>) -> Self {
        Self {
            rotation,
            translation,
        }
    }

    /// The URDF `<origin xyz rpy>` transform: `R = Rz(yaw) Ry(pitch) Rx(roll)`.
    pub fn from_xyz_rpy(xyz: [f64; 3], rpy: [f64; 3]) -> Self {
        Self {
            rotation: rotation_rpy(rpy),
            translation: Vector3::from(xyz),
        }
    }

    /// `self * other` (`aMb * bMc = aMc`).
    #[inline]
    pub fn compose(&self, other: &Se3) -> Se3 {
        Se3 {
            rotation: self.rotation * other.rotation,
            translation: self.rotation * other.translation + self.translation,
        }
    }

    /// The inverse transform `bMa`.
    #[inline]
    pub fn inverse(&self) -> Se3 {
        let rt = self.rotation.transpose();
        Se3 {
            rotation: rt,
            translation: -(rt * self.translation),
        }
    }

    /// Transforms a point of frame `b` into frame `a`.
    #[inline]
    pub fn act_point(&self, p: &Vector3<f64>) -> Vector3<f64> {
        self.rotation * p + self.translation
    }

    /// Motion vector given in `a`, expressed in `b` (`bXa v`).
    #[inline]
    pub fn act_inv_motion(&self, m: &Motion) -> Motion {
        let rt = self.rotation.transpose();
        Motion {
            linear: rt * (m.linear - self.translation.cross(&m.angular)),
            angular: rt * m.angular,
        }
    }

    /// Motion vector given in `b`, expressed in `a` (`aXb v`).
    #[inline]
    pub fn act_motion(&self, m: &Motion) -> Motion {
        let angular = self.rotation * m.angular;
        Motion {
            linear: self.rotation * m.linear + self.translation.cross(&angular),
            angular,
        }
    }

    /// Force given in `b`, expressed in `a` (`aXb* f`).
    #[inline]
    pub fn act_force(&self, f: &Force) -> Force {
        let linear = self.rotation * f.linear;
        Force {
            linear,
            angular: self.rotation * f.angular + self.translation.cross(&linear),
        }
    }

    /// The 6×6 motion transform `aXb` (acting on `[linear; angular]`).
    pub fn motion_matrix(&self) -> Matrix6<f64> {
        let mut x = Matrix6::zeros();
        let r = self.rotation;
        let pr = skew(&self.translation) * r;
        x.fixed_view_mut::<3, 3>(0, 0).copy_from(&r);
        x.fixed_view_mut::<3, 3>(0, 3).copy_from(&pr);
        x.fixed_view_mut::<3, 3>(3, 3).copy_from(&r);
        x
    }

    /// `aXb* I bXa` for a 6×6 symmetric (articulated) inertia `I` given in frame `b`: the same
    /// inertia expressed in frame `a`. Done on 3×3 blocks (9 block products, not 2 full 6×6).
    #[inline]
    pub fn transform_inertia_matrix(&self, ia: &Matrix6<f64>) -> Matrix6<f64> {
        let r = &self.rotation;
        let rt = r.transpose();
        let a: Matrix3<f64> = ia.fixed_view::<3, 3>(0, 0).into_owned();
        let b: Matrix3<f64> = ia.fixed_view::<3, 3>(0, 3).into_owned();
        let c: Matrix3<f64> = ia.fixed_view::<3, 3>(3, 3).into_owned();
        let a1 = r * a * rt;
        let b1 = r * b * rt;
        let c1 = r * c * rt;
        let p = skew(&self.translation);
        let ap = a1 * p;
        let pb = p * b1;
        let tr = b1 - ap;
        let br = c1 + pb + pb.transpose() - p * ap;
        let mut out = Matrix6::zeros();
        out.fixed_view_mut::<3, 3>(0, 0).copy_from(&a1);
        out.fixed_view_mut::<3, 3>(0, 3).copy_from(&tr);
        out.fixed_view_mut::<3, 3>(3, 0).copy_from(&tr.transpose());
        out.fixed_view_mut::<3, 3>(3, 3).copy_from(&br);
        out
    }

    /// The 4×4 homogeneous matrix.
    pub fn to_homogeneous(&self) -> nalgebra::Matrix4<f64> {
        let mut h = nalgebra::Matrix4::identity();
        h.fixed_view_mut::<3, 3>(0, 0).copy_from(&self.rotation);
        h.fixed_view_mut::<3, 1>(0, 3).copy_from(&self.translation);
        h
    }
}

/// `R = Rz(y) Ry(p) Rx(r)`, the URDF roll-pitch-yaw convention.
pub fn rotation_rpy(rpy: [f64; 3]) -> Matrix3<f64> {
    let (sr, cr) = sin_cos(rpy[0]);
    let (sp, cp) = sin_cos(rpy[1]);
    let (sy, cy) = sin_cos(rpy[2]);
    Matrix3::new(
        cy * cp,
        cy * sp * sr - sy * cr,
        cy * sp * cr + sy * sr,
        sy * cp,
        sy * sp * sr + cy * cr,
        sy * sp * cr - cy * sr,
        -sp,
        cp * sr,
        cp * cr,
    )
}

/// Rotation by `angle` about the unit vector `axis` (Rodrigues).
#[inline]
pub fn rotation_axis_angle(axis: &Vector3<f64>, angle: f64) -> Matrix3<f64> {
    rotation_axis_sin_cos(axis, sin_cos(angle))
}

/// [`rotation_axis_angle`] from the angle's sine and cosine.
#[inline]
pub(crate) fn rotation_axis_sin_cos(axis: &Vector3<f64>, (s, c): (f64, f64)) -> Matrix3<f64> {
    let t = 1.0 - c;
    let (x, y, z) = (axis.x, axis.y, axis.z);
    Matrix3::new(
        t * x * x + c,
        t * x * y - s * z,
        t * x * z + s * y,
        t * x * y + s * z,
        t * y * y + c,
        t * y * z - s * x,
        t * x * z - s * y,
        t * y * z + s * x,
        t * z * z + c,
    )
}

/// The cross-product matrix `[v]×`.
#[inline]
pub fn skew(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

/// A spatial motion vector (twist, spatial acceleration): `[linear; angular]`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Motion {
    /// Linear part (velocity of the frame origin, for a twist).
    pub linear: Vector3<f64>,
    /// Angular part.
    pub angular: Vector3<f64>,
}

impl Motion {
    /// The zero motion.
    pub fn zero() -> Self {
        Self::default()
    }
    /// `self × m` (motion cross product).
    #[inline]
    pub fn cross_motion(&self, m: &Motion) -> Motion {
        Motion {
            linear: self.angular.cross(&m.linear) + self.linear.cross(&m.angular),
            angular: self.angular.cross(&m.angular),
        }
    }
    /// `self ×* f` (force cross product).
    #[inline]
    pub fn cross_force(&self, f: &Force) -> Force {
        Force {
            linear: self.angular.cross(&f.linear),
            angular: self.angular.cross(&f.angular) + self.linear.cross(&f.linear),
        }
    }
    /// `[linear; angular]` as a 6-vector.
    pub fn to_vector(&self) -> Vector6<f64> {
        Vector6::new(
            self.linear.x,
            self.linear.y,
            self.linear.z,
            self.angular.x,
            self.angular.y,
            self.angular.z,
        )
    }
    /// From a 6-vector `[linear; angular]`.
    pub fn from_vector(v: &Vector6<f64>) -> Self {
        Self {
            linear: Vector3::new(v[0], v[1], v[2]),
            angular: Vector3::new(v[3], v[4], v[5]),
        }
    }
}

impl core::ops::Add for Motion {
    type Output = Motion;
    #[inline]
    fn add(self, o: Motion) -> Motion {
        Motion {
            linear: self.linear + o.linear,
            angular: self.angular + o.angular,
        }
    }
}

impl core::ops::Mul<f64> for Motion {
    type Output = Motion;
    #[inline]
    fn mul(self, s: f64) -> Motion {
        Motion {
            linear: self.linear * s,
            angular: self.angular * s,
        }
    }
}

/// A spatial force (wrench): `[linear (force); angular (moment)]`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Force {
    /// Force.
    pub linear: Vector3<f64>,
    /// Moment about the frame origin.
    pub angular: Vector3<f64>,
}

impl Force {
    /// The zero force.
    pub fn zero() -> Self {
        Self::default()
    }
    /// The power pairing `m · f`.
    #[inline]
    pub fn dot(&self, m: &Motion) -> f64 {
        self.linear.dot(&m.linear) + self.angular.dot(&m.angular)
    }
}

impl core::ops::Add for Force {
    type Output = Force;
    #[inline]
    fn add(self, o: Force) -> Force {
        Force {
            linear: self.linear + o.linear,
            angular: self.angular + o.angular,
        }
    }
}

impl core::ops::AddAssign for Force {
    #[inline]
    fn add_assign(&mut self, o: Force) {
        self.linear += o.linear;
        self.angular += o.angular;
    }
}

/// A rigid-body (or composite) spatial inertia about a frame's origin, stored linearly as mass
/// `m`, first moment `h = m c` and rotational inertia `i_o` about the origin, so that bodies of
/// zero mass and sums of bodies need no division.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Inertia {
    /// Mass (kg).
    pub mass: f64,
    /// First moment of mass `m c` (kg m).
    pub first_moment: Vector3<f64>,
    /// Rotational inertia about the frame origin (kg m²).
    pub rotational: Matrix3<f64>,
}

impl Default for Inertia {
    fn default() -> Self {
        Self::zero()
    }
}

impl Inertia {
    /// No mass.
    pub fn zero() -> Self {
        Self {
            mass: 0.0,
            first_moment: Vector3::zeros(),
            rotational: Matrix3::zeros(),
        }
    }

    /// From mass, centre of mass `com` and rotational inertia `i_com` about the centre of mass,
    /// all in the same frame.
    pub fn from_com(mass: f64, com: Vector3<f64>, i_com: Matrix3<f64>) -> Self {
        let sc = skew(&com);
        Self {
            mass,
            first_moment: com * mass,
            rotational: i_com - sc * sc * mass,
        }
    }

    /// Centre of mass (the origin when the mass is zero).
    pub fn com(&self) -> Vector3<f64> {
        if self.mass > 0.0 {
            self.first_moment / self.mass
        } else {
            Vector3::zeros()
        }
    }

    /// Rotational inertia about the centre of mass.
    pub fn rotational_about_com(&self) -> Matrix3<f64> {
        if self.mass > 0.0 {
            let sh = skew(&self.first_moment);
            self.rotational + sh * sh / self.mass
        } else {
            self.rotational
        }
    }

    /// This inertia, given in frame `b`, expressed in frame `a` where `m = aMb`.
    ///
    /// With `h_r = R h`: `I_a = R I_b Rᵀ − (p h_rᵀ + h_r pᵀ − 2(p·h_r)𝟙) − m(p pᵀ − |p|²𝟙)`
    /// (the parallel-axis shift written with `[a]×[b]× = b aᵀ − (a·b)𝟙`).
    #[inline]
    pub fn transformed(&self, m: &Se3) -> Inertia {
        let r = &m.rotation;
        let p = &m.translation;
        let mass = self.mass;
        let h = r * self.first_moment;
        let rir = r * self.rotational * r.transpose();
        let (px, py, pz) = (p.x, p.y, p.z);
        let (hx, hy, hz) = (h.x, h.y, h.z);
        let diag = 2.0 * (px * hx + py * hy + pz * hz) + mass * (px * px + py * py + pz * pz);
        let xx = rir[(0, 0)] - 2.0 * px * hx - mass * px * px + diag;
        let yy = rir[(1, 1)] - 2.0 * py * hy - mass * py * py + diag;
        let zz = rir[(2, 2)] - 2.0 * pz * hz - mass * pz * pz + diag;
        let xy = rir[(0, 1)] - px * hy - hx * py - mass * px * py;
        let xz = rir[(0, 2)] - px * hz - hx * pz - mass * px * pz;
        let yz = rir[(1, 2)] - py * hz - hy * pz - mass * py * pz;
        Inertia {
            mass,
            first_moment: h + p * mass,
            rotational: Matrix3::new(xx, xy, xz, xy, yy, yz, xz, yz, zz),
        }
    }

    /// The momentum `I v`.
    #[inline]
    pub fn mul_motion(&self, v: &Motion) -> Force {
        let linear = v.linear * self.mass + v.angular.cross(&self.first_moment);
        Force {
            linear,
            angular: self.rotational * v.angular + self.first_moment.cross(&v.linear),
        }
    }

    /// The 6×6 matrix acting on `[linear; angular]`.
    pub fn matrix(&self) -> Matrix6<f64> {
        let mut m = Matrix6::zeros();
        let sh = skew(&self.first_moment);
        m.fixed_view_mut::<3, 3>(0, 0)
            .copy_from(&(Matrix3::identity() * self.mass));
        m.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-sh));
        m.fixed_view_mut::<3, 3>(3, 0).copy_from(&sh);
        m.fixed_view_mut::<3, 3>(3, 3).copy_from(&self.rotational);
        m
    }
}

impl core::ops::Add for Inertia {
    type Output = Inertia;
    fn add(self, o: Inertia) -> Inertia {
        Inertia {
            mass: self.mass + o.mass,
            first_moment: self.first_moment + o.first_moment,
            rotational: self.rotational + o.rotational,
        }
    }
}

impl core::ops::AddAssign for Inertia {
    fn add_assign(&mut self, o: Inertia) {
        self.mass += o.mass;
        self.first_moment += o.first_moment;
        self.rotational += o.rotational;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample_se3() -> Se3 {
        Se3::from_xyz_rpy([0.3, -0.2, 0.5], [0.4, -1.1, 2.0])
    }

    #[test]
    fn motion_matrix_matches_action() {
        let m = sample_se3();
        let v = Motion {
            linear: Vector3::new(1.0, 2.0, -0.5),
            angular: Vector3::new(-0.3, 0.7, 0.2),
        };
        let a = m.act_motion(&v).to_vector();
        let b = m.motion_matrix() * v.to_vector();
        assert!((a - b).norm() < 1e-14);
        let back = m.act_inv_motion(&m.act_motion(&v));
        assert!((back.to_vector() - v.to_vector()).norm() < 1e-14);
    }

    #[test]
    fn inertia_transform_matches_congruence() {
        let m = sample_se3();
        let i = Inertia::from_com(
            2.5,
            Vector3::new(0.1, -0.05, 0.2),
            Matrix3::new(0.3, 0.01, 0.02, 0.01, 0.2, -0.03, 0.02, -0.03, 0.25),
        );
        // I_a = aXb^{-T} I_b bXa
        let xinv = m.inverse().motion_matrix();
        let expected = xinv.transpose() * i.matrix() * xinv;
        assert!((i.transformed(&m).matrix() - expected).norm() < 1e-13);
        let v = Motion {
            linear: Vector3::new(1.0, 2.0, -0.5),
            angular: Vector3::new(-0.3, 0.7, 0.2),
        };
        let f = i.mul_motion(&v);
        let fv = i.matrix() * v.to_vector();
        assert!(
            (Vector6::new(
                f.linear.x,
                f.linear.y,
                f.linear.z,
                f.angular.x,
                f.angular.y,
                f.angular.z
            ) - fv)
                .norm()
                < 1e-14
        );
        assert!(
            (i.rotational_about_com()
                - Matrix3::new(0.3, 0.01, 0.02, 0.01, 0.2, -0.03, 0.02, -0.03, 0.25))
            .norm()
                < 1e-14
        );
    }

    #[test]
    fn block_inertia_transform_matches_matrices() {
        let m = sample_se3();
        let i = Inertia::from_com(
            2.5,
            Vector3::new(0.1, -0.05, 0.2),
            Matrix3::new(0.3, 0.01, 0.02, 0.01, 0.2, -0.03, 0.02, -0.03, 0.25),
        );
        let s = Vector6::new(0.1, 0.2, 0.3, 0.4, 0.5, 0.6);
        // An articulated inertia: rigid minus a rank-one update.
        let ia = i.matrix() - s * s.transpose() * 0.3;
        let x = m.inverse().motion_matrix();
        let want = x.transpose() * ia * x;
        assert!((m.transform_inertia_matrix(&ia) - want).norm() < 1e-13);
    }

    #[test]
    fn rodrigues_matches_rpy() {
        let r = rotation_axis_angle(&Vector3::z(), 0.7);
        assert!((r - rotation_rpy([0.0, 0.0, 0.7])).norm() < 1e-15);
        let r = rotation_axis_angle(&Vector3::x(), -0.4);
        assert!((r - rotation_rpy([-0.4, 0.0, 0.0])).norm() < 1e-15);
    }
}
