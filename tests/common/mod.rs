//! Helpers shared by the integration tests: fixture loading and comparisons.
#![allow(dead_code)]

use std::path::PathBuf;

use serde_json::Value;

pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

pub fn load_json(rel: &str) -> Value {
    let path = root().join(rel);
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

pub fn vec_of(v: &Value) -> Vec<f64> {
    v.as_array()
        .expect("array")
        .iter()
        .map(|x| x.as_f64().expect("number"))
        .collect()
}

pub fn mat_of(v: &Value) -> Vec<Vec<f64>> {
    v.as_array().expect("array").iter().map(vec_of).collect()
}

pub fn strings_of(v: &Value) -> Vec<String> {
    v.as_array()
        .expect("array")
        .iter()
        .map(|x| x.as_str().expect("string").to_string())
        .collect()
}

/// Max absolute difference, asserting it is below `tol`.
pub fn assert_close(what: &str, got: &[f64], want: &[f64], tol: f64) -> f64 {
    assert_eq!(got.len(), want.len(), "{what}: length");
    let mut worst = 0.0f64;
    for (i, (g, w)) in got.iter().zip(want).enumerate() {
        let d = (g - w).abs();
        assert!(
            d <= tol,
            "{what}[{i}]: got {g}, want {w} (|diff| {d:e} > {tol:e})"
        );
        worst = worst.max(d);
    }
    worst
}

/// Relative comparison: |g − w| ≤ tol·max(1, |w|), i.e. relative for large values.
pub fn assert_rel(what: &str, got: &[f64], want: &[f64], tol: f64) {
    assert_eq!(got.len(), want.len(), "{what}: length");
    for (i, (g, w)) in got.iter().zip(want).enumerate() {
        let d = (g - w).abs();
        assert!(
            d <= tol * w.abs().max(1.0),
            "{what}[{i}]: got {g}, want {w} (|diff| {d:e})"
        );
    }
}

/// A seeded uniform number in [-1, 1) (a 64-bit LCG).
pub fn lcg(seed: &mut u64) -> f64 {
    *seed = seed
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    ((*seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
}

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
