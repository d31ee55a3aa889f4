//! The preallocated workspace that the algorithms write into.

use nalgebra::{DMatrix, DVector, Matrix6, Matrix6xX, Vector6};

use crate::model::Model;
use crate::spatial::{Force, Inertia, Motion, Se3};

/// Every buffer an algorithm needs, sized once for a [`Model`]; no algorithm allocates after
/// [`Data::new`]. Results stay readable after each call.
#[derive(Clone, Debug)]
pub struct Data {
    /// Joint placements relative to the parent joint (`liMi`), from the last kinematics pass.
    pub li_m_i: Vec<Se3>,
    /// Joint placements in the world (`oMi`).
    pub o_m_i: Vec<Se3>,
    /// Frame placements in the world (`oMf`), after [`crate::forward_kinematics`].
    pub o_m_f: Vec<Se3>,
    /// Body spatial velocities, in the joint frames.
    pub v: Vec<Motion>,
    /// Body spatial accelerations (including the gravity offset), in the joint frames.
    pub a: Vec<Motion>,
    /// Body forces (RNEA), in the joint frames.
    pub f: Vec<Force>,
    /// Composite inertias (CRBA).
    pub ycrb: Vec<Inertia>,
    /// Joint torques from [`crate::rnea`].
    pub tau: DVector<f64>,
    /// Gravity torques from [`crate::gravity`].
    pub g: DVector<f64>,
    /// Nonlinear effects from [`crate::nonlinear_effects`].
    pub nle: DVector<f64>,
    /// Joint accelerations from [`crate::aba`] or [`crate::forward_dynamics`].
    pub qdd: DVector<f64>,
    /// Joint-space mass matrix from [`crate::crba`] (full, symmetric).
    pub m: DMatrix<f64>,
    /// Coriolis matrix from [`crate::coriolis_matrix`].
    pub c: DMatrix<f64>,
    /// Cholesky factor `L` (lower) of `M` from [`crate::forward_dynamics`].
    pub chol: DMatrix<f64>,
    /// End-effector (or frame) Jacobian from [`crate::frame_jacobian`], `[linear; angular]`.
    pub jacobian: Matrix6xX<f64>,
    // ABA workspace.
    pub(crate) ia: Vec<Matrix6<f64>>,
    pub(crate) pa: Vec<Vector6<f64>>,
    pub(crate) u_vec: Vec<Vector6<f64>>,
    pub(crate) d_inv: Vec<f64>,
    pub(crate) u_scalar: Vec<f64>,
    pub(crate) c_bias: Vec<Motion>,
    // Scratch vectors.
    pub(crate) scratch_a: Vec<f64>,
    pub(crate) scratch_b: Vec<f64>,
    pub(crate) scratch_c: Vec<f64>,
    pub(crate) scratch_d: Vec<f64>,
}

impl Data {
    /// A workspace for `model`.
    pub fn new(model: &Model) -> Self {
        let n = model.nv();
        let nf = model.frames().len();
        Self {
            li_m_i: vec![Se3::identity(); n],
            o_m_i: vec![Se3::identity(); n],
            o_m_f: vec![Se3::identity(); nf],
            v: vec![Motion::zero(); n],
            a: vec![Motion::zero(); n],
            f: vec![Force::zero(); n],
            ycrb: vec![Inertia::zero(); n],
            tau: DVector::zeros(n),
            g: DVector::zeros(n),
            nle: DVector::zeros(n),
            qdd: DVector::zeros(n),
            m: DMatrix::zeros(n, n),
            c: DMatrix::zeros(n, n),
            chol: DMatrix::zeros(n, n),
            jacobian: Matrix6xX::zeros(n),
            ia: vec![Matrix6::zeros(); n],
            pa: vec![Vector6::zeros(); n],
            u_vec: vec![Vector6::zeros(); n],
            d_inv: vec![0.0; n],
            u_scalar: vec![0.0; n],
            c_bias: vec![Motion::zero(); n],
            scratch_a: vec![0.0; n],
            scratch_b: vec![0.0; n],
            scratch_c: vec![0.0; n],
            scratch_d: vec![0.0; n],
        }
    }

    /// Number of DOF this workspace was made for.
    pub fn nv(&self) -> usize {
        self.tau.len()
    }
}
