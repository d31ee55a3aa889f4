#![doc = include_str!("../README.md")]
#![warn(missing_docs)]
// Index loops mirror the algorithms' textbook form (joint i, parent λ(i)).
#![allow(clippy::needless_range_loop)]

mod actuator;
pub mod algorithm;
mod builder;
pub mod codegen;
mod data;
mod error;
pub mod generated;
mod joint;
mod kernel;
mod lanes;
mod model;
mod plant_params;
mod puma560;
mod reduce;
mod simd;
pub mod spatial;
mod urdf;
mod xml;

pub use algorithm::aba::aba;
pub use algorithm::aba_batch::{aba_batch, aba_batch_each, AbaBatchData};
pub use algorithm::aba_lanes::{aba_lane, aba_lanes};
pub use algorithm::cholesky::forward_dynamics;
pub use algorithm::coriolis::coriolis_matrix;
pub use algorithm::crba::crba;
pub use algorithm::jacobian::{frame_jacobian, jacobian};
pub use algorithm::kinematics::{end_effector_placement, forward_kinematics};
pub use algorithm::rnea::{gravity, nonlinear_effects, rnea};
pub use algorithm::rnea_batch::{rnea_batch, RneaBatchData};
pub use data::Data;
pub use error::{Error, Result};
pub use lanes::{sin_cos, Isa, Lanes, ISA_ENV, LANES};
pub use model::{
    Actuator, ConsistencyIssue, Frame, JointKind, JointLimits, JointSpec, Model, ModelBuilder,
};
pub use nalgebra;
pub use puma560::{puma560, puma560_rigid, puma560_three_dof, PUMA560_MOTORS, PUMA560_URDF};
pub use spatial::{Force, Inertia, Motion, Se3};
pub use urdf::{
    model_from_urdf_file, model_from_urdf_str, read_urdf_text, MAX_URDF_BYTES,
    WELDED_INERTIA_TOLERANCE,
};
