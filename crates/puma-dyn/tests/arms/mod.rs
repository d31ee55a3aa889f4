//! The arms puma-dyn's tests run on (each test that needs them declares `mod common; mod arms;`).
#![allow(dead_code)]

use super::common::root;

/// The arms the dynamics tests run on: the PUMA 560 with and without actuators, UR5 and the
/// Panda (9 DOF with its prismatic fingers, a tree).
pub fn arms() -> Vec<(&'static str, puma_dyn::Model)> {
    let urdf = |name: &str| {
        puma_dyn::model_from_urdf_file(root().join("tests/fixtures/urdf").join(name)).unwrap()
    };
    vec![
        ("puma560", puma_dyn::puma560()),
        ("puma560_rigid", puma_dyn::puma560_rigid()),
        ("ur5", urdf("ur5.urdf")),
        ("panda", urdf("panda.urdf")),
    ]
}

/// [`arms`] and a 4-DOF arm with what the URDF fixtures lack (`odd_arm.urdf`): axes off the
/// coordinate axes, a negative axis, a prismatic joint off-axis, a branch (joint 3 hangs off
/// joint 1), and actuators.
pub fn arms_and_odd() -> Vec<(&'static str, puma_dyn::Model)> {
    let mut arms = arms();
    let odd = puma_dyn::model_from_urdf_file(root().join("tests/fixtures/urdf/odd_arm.urdf"));
    arms.push(("odd", odd.unwrap()));
    arms
}
