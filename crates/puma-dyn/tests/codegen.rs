//! The generated kernels (`puma_dyn::codegen`): the committed files are what the generator
//! writes today (a test fails while one is stale), they equal the generic algorithms on
//! random states, and a model carries a kernel exactly when one was generated from its
//! parameters.

#[path = "../../../tests/common/mod.rs"]
mod common;

#[rustfmt::skip]
#[path = "../../../tests/fixtures/codegen/odd_arm_kernel.rs"]
mod odd_arm_kernel;

use common::lcg;
use puma_dyn::codegen::{built_in_models, generate};
use puma_dyn::*;

const ODD_KERNEL: &str = "tests/fixtures/codegen/odd_arm_kernel.rs";

fn odd_arm() -> Model {
    model_from_urdf_file(common::root().join("tests/fixtures/urdf/odd_arm.urdf")).unwrap()
}

#[test]
fn the_committed_kernels_are_not_stale() {
    let mut stale = Vec::new();
    let dir = common::root().join("crates/puma-dyn/src/generated");
    for (file, label, model, lanes) in built_in_models() {
        let committed = std::fs::read_to_string(dir.join(file)).unwrap();
        if committed != generate(&model, label, "crate", lanes) {
            stale.push(file.to_string());
        }
    }
    let odd = odd_arm();
    let committed = std::fs::read_to_string(common::root().join(ODD_KERNEL)).unwrap();
    if committed != generate(&odd, odd.name(), "puma_dyn", true) {
        stale.push(ODD_KERNEL.to_string());
    }
    assert!(
        stale.is_empty(),
        "stale generated code: {stale:?}; regenerate with `cargo run --release --bin fvsc -- \
         codegen --built-in` and `... codegen tests/fixtures/urdf/odd_arm.urdf --out {ODD_KERNEL}`"
    );
}

/// The kernel's RNEA, mass matrix and forward dynamics against the generic algorithms.
fn assert_kernel_equals_generic(name: &str, special: &Model) {
    assert!(special.kernel().is_some(), "{name}: no kernel");
    let generic = special.generic();
    assert!(generic.kernel().is_none());
    let n = special.nv();
    let (mut ds, mut dg) = (Data::new(special), Data::new(&generic));
    let mut seed = 99;
    let mut worst = 0.0f64;
    let mut rel = |a: &[f64], b: &[f64]| {
        let scale = 1.0 + b.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        for (x, y) in a.iter().zip(b) {
            worst = worst.max((x - y).abs() / scale);
        }
    };
    for _ in 0..200 {
        let q: Vec<f64> = (0..n).map(|_| lcg(&mut seed) * 4.0).collect();
        let v: Vec<f64> = (0..n).map(|_| lcg(&mut seed) * 3.0).collect();
        let a: Vec<f64> = (0..n).map(|_| lcg(&mut seed) * 10.0).collect();
        rel(
            rnea(special, &mut ds, &q, &v, &a).unwrap().as_slice(),
            rnea(&generic, &mut dg, &q, &v, &a).unwrap().as_slice(),
        );
        rel(
            crba(special, &mut ds, &q).unwrap().as_slice(),
            crba(&generic, &mut dg, &q).unwrap().as_slice(),
        );
        rel(
            aba(special, &mut ds, &q, &v, &a).unwrap().as_slice(),
            aba(&generic, &mut dg, &q, &v, &a).unwrap().as_slice(),
        );
    }
    println!("{name}: worst |kernel - generic| / (1 + max) = {worst:.2e}");
    assert!(worst < 1e-12, "{name}: {worst:e}");
}

#[test]
fn built_in_kernels_equal_the_generic_algorithms() {
    for (_, label, model, _) in built_in_models() {
        assert_kernel_equals_generic(label, &model);
    }
}

#[test]
fn a_generated_file_for_a_urdf_attaches_and_equals_the_generic_algorithms() {
    let odd = odd_arm();
    assert!(odd.kernel().is_none(), "not a built-in");
    let special = odd.with_kernel(&odd_arm_kernel::KERNEL).unwrap();
    assert_kernel_equals_generic("odd (tree, prismatic, off-axis)", &special);
    // The lane kernel (AVX-512 only) against one state at a time.
    let n = odd.nv();
    let mut seed = 5;
    let rows = 19;
    let gen =
        |seed: &mut u64, s: f64| -> Vec<f64> { (0..rows * n).map(|_| lcg(seed) * s).collect() };
    let (q, v, tau) = (
        gen(&mut seed, 2.0),
        gen(&mut seed, 2.0),
        gen(&mut seed, 5.0),
    );
    let mut qdd = vec![0.0; rows * n];
    aba_batch(
        &special,
        &mut AbaBatchData::new(&special),
        &q,
        &v,
        &tau,
        &mut qdd,
    )
    .unwrap();
    let mut data = Data::new(&special);
    for k in 0..rows {
        let s = k * n..(k + 1) * n;
        let one = aba(
            &special,
            &mut data,
            &q[s.clone()],
            &v[s.clone()],
            &tau[s.clone()],
        )
        .unwrap();
        assert_eq!(one.as_slice(), &qdd[s]);
    }
}

#[test]
fn a_model_carries_a_kernel_exactly_when_one_matches_its_parameters() {
    let puma = puma560();
    assert_eq!(puma.kernel().map(|k| k.name), Some("puma560"));
    assert_eq!(
        puma560_rigid().kernel().map(|k| k.name),
        Some("puma560_rigid")
    );
    let three = puma560_three_dof([0.0; 3], true).unwrap();
    assert_eq!(three.kernel().map(|k| k.name), Some("puma560_three_dof"));
    // Other parameters: no kernel (and equal models compare equal either way).
    assert!(puma560_three_dof([0.1, 0.0, 0.0], true)
        .unwrap()
        .kernel()
        .is_none());
    assert!(puma.with_scaled_bodies(&[1.1]).unwrap().kernel().is_none());
    assert_eq!(
        puma.with_scaled_bodies(&[1.0])
            .unwrap()
            .kernel()
            .map(|k| k.name),
        Some("puma560")
    );
    assert!(puma
        .with_scaled_actuators(1.0, 2.0)
        .unwrap()
        .kernel()
        .is_none());
    // Friction is applied outside the kernel: scaling it keeps the kernel.
    assert!(puma
        .with_scaled_actuators(0.5, 1.0)
        .unwrap()
        .kernel()
        .is_some());
    assert_eq!(puma.rigid().kernel().map(|k| k.name), Some("puma560_rigid"));
    let mut g = puma.clone();
    g.set_gravity(nalgebra::Vector3::new(0.0, 0.0, -9.0))
        .unwrap();
    assert!(g.kernel().is_none());
    let payload = puma
        .with_payload(
            2.0,
            nalgebra::Vector3::zeros(),
            nalgebra::Matrix3::identity() * 1e-3,
        )
        .unwrap();
    assert!(payload.kernel().is_none());
    assert_eq!(
        puma.generic(),
        puma,
        "the kernel is not part of a model's identity"
    );
    match puma560_rigid().with_kernel(&odd_arm_kernel::KERNEL) {
        Err(Error::KernelMismatch { kernel, model }) => {
            assert_eq!((kernel.as_str(), model.as_str()), ("odd", "puma560"));
        }
        other => panic!("{other:?}"),
    }
}
