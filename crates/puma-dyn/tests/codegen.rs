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
use puma_dyn::codegen::{built_in_models, built_in_plants, generate, generate_plant};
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
    for (file, label, model) in built_in_plants() {
        let committed = std::fs::read_to_string(dir.join(file)).unwrap();
        if committed != generate_plant(&model, label, "crate") {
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

/// The PUMA 560 with other plants: payloads (off-centre, with inertia), link masses,
/// armatures, friction, rigid; each `(label, model)`.
fn other_pumas() -> Vec<(&'static str, Model)> {
    let puma = puma560();
    let payload = |m: &Model, mass: f64, com: [f64; 3]| {
        m.with_payload(
            mass,
            nalgebra::Vector3::from(com),
            nalgebra::Matrix3::new(2e-3, 1e-4, 0.0, 1e-4, 3e-3, -2e-4, 0.0, -2e-4, 1e-3),
        )
        .unwrap()
    };
    vec![
        ("payload 2.5 kg", payload(&puma, 2.5, [0.0; 3])),
        (
            "payload 4 kg off-centre",
            payload(&puma, 4.0, [0.05, -0.02, 0.1]),
        ),
        (
            "link masses",
            puma.with_scaled_bodies(&[1.2, 0.8, 1.1, 0.9, 1.3, 0.7])
                .unwrap(),
        ),
        (
            "armature and friction",
            puma.with_scaled_actuators(0.6, 1.4).unwrap(),
        ),
        (
            "rigid, payload",
            payload(&puma560_rigid(), 1.0, [0.0, 0.0, 0.05]),
        ),
    ]
}

/// The same for the PUMA 560 with its wrist locked (the paper's arm).
fn other_three_dof_pumas() -> Vec<(&'static str, Model)> {
    let three = puma560_three_dof([0.0; 3], true).unwrap();
    let payload = three
        .with_payload(
            3.0,
            nalgebra::Vector3::new(0.0, 0.01, 0.04),
            nalgebra::Matrix3::zeros(),
        )
        .unwrap();
    vec![
        ("3 DOF, payload 3 kg", payload),
        (
            "3 DOF, link masses",
            three.with_scaled_bodies(&[1.1, 0.9, 1.2]).unwrap(),
        ),
        (
            "3 DOF, armature",
            three.with_scaled_actuators(1.0, 0.5).unwrap(),
        ),
    ]
}

#[test]
fn other_pumas_run_the_plant_kernel_which_equals_the_generic_forward_dynamics() {
    let six = other_pumas().into_iter().map(|(n, m)| (n, m, "puma560"));
    let three = (other_three_dof_pumas().into_iter()).map(|(n, m)| (n, m, "puma560_three_dof"));
    for (name, model, kernel) in six.chain(three) {
        assert!(model.kernel().is_none(), "{name}: no exact kernel");
        assert_eq!(model.plant_kernel().map(|k| k.name), Some(kernel), "{name}");
        let generic = model.generic();
        assert!(generic.plant_kernel().is_none() && generic.kernel().is_none());
        let n = model.nv();
        let (mut ds, mut dg) = (Data::new(&model), Data::new(&generic));
        let mut seed = 41;
        let mut worst = 0.0f64;
        for _ in 0..200 {
            let q: Vec<f64> = (0..n).map(|_| lcg(&mut seed) * 4.0).collect();
            let v: Vec<f64> = (0..n).map(|_| lcg(&mut seed) * 3.0).collect();
            let tau: Vec<f64> = (0..n).map(|_| lcg(&mut seed) * 30.0).collect();
            let a = aba(&model, &mut ds, &q, &v, &tau).unwrap();
            let b = aba(&generic, &mut dg, &q, &v, &tau).unwrap();
            let scale = 1.0 + b.amax();
            for (x, y) in a.iter().zip(b.iter()) {
                worst = worst.max((x - y).abs() / scale);
            }
        }
        println!("{name}: worst |plant kernel - generic| / (1 + max) = {worst:.2e}");
        assert!(worst < 1e-12, "{name}: {worst:e}");
    }
    // The wrist locked at other angles moves only the last body's inertia: the same plant
    // kernel. Another structure has none: another arm, other gravity.
    let wrist = puma560_three_dof([0.1, -0.4, 0.3], true).unwrap();
    assert!(wrist.kernel().is_none());
    assert_eq!(
        wrist.plant_kernel().map(|k| k.name),
        Some("puma560_three_dof")
    );
    let ur5 = model_from_urdf_file(common::root().join("tests/fixtures/urdf/ur5.urdf")).unwrap();
    assert!(ur5.kernel().is_none() && ur5.plant_kernel().is_none());
    let mut g = puma560();
    g.set_gravity(nalgebra::Vector3::new(0.0, 0.0, -9.0))
        .unwrap();
    assert!(g.kernel().is_none() && g.plant_kernel().is_none());
    // A model with its own kernel runs that one.
    assert!(puma560().plant_kernel().is_none());
}

#[test]
fn plants_that_differ_share_lanes_with_the_bits_of_aba_row_by_row() {
    plants_in_lanes(other_pumas().into_iter().map(|(_, m)| m).collect());
    plants_in_lanes(
        other_three_dof_pumas()
            .into_iter()
            .map(|(_, m)| m)
            .collect(),
    );
}

#[test]
fn aba_lanes_equals_aba_lane_by_lane_on_every_isa_and_fails_as_it_does() {
    let pumas: Vec<Model> = other_pumas().into_iter().map(|(_, m)| m).collect();
    let n = pumas[0].nv();
    let generic = pumas[0].generic();
    let exact = puma560();
    let sets: [(&str, Vec<&Model>); 4] = [
        (
            "plants that differ",
            (0..LANES).map(|l| &pumas[l % pumas.len()]).collect(),
        ),
        ("one plant", vec![&pumas[1]; LANES]),
        ("the generic passes", vec![&generic; LANES]),
        (
            "mixed code",
            (0..LANES)
                .map(|l| [&exact, &pumas[0], &generic][l % 3])
                .collect(),
        ),
    ];
    let mut seed = 21;
    let mut gen = |s: f64| -> Vec<f64> { (0..LANES * n).map(|_| lcg(&mut seed) * s).collect() };
    let (q, v, tau) = (gen(3.0), gen(2.0), gen(30.0));
    // Row `l` of the stacked rows is lane `l`.
    let in_lanes = |x: &[f64]| -> Vec<Lanes> {
        (0..n)
            .map(|i| Lanes(std::array::from_fn(|l| x[l * n + i])))
            .collect()
    };
    let (ql, vl, tl) = (in_lanes(&q), in_lanes(&v), in_lanes(&tau));
    for (isa, label) in [
        (Isa::Portable, "portable"),
        (Isa::Avx2, "avx2"),
        (Isa::Avx512, "avx512"),
    ] {
        let Some(mut batch) = AbaBatchData::with_isa(&pumas[0], isa) else {
            continue;
        };
        for (what, models) in &sets {
            let mut qdd = vec![Lanes([f64::NAN; LANES]); n];
            aba_lanes(models, &mut batch, &ql, &vl, &tl, &mut qdd).unwrap();
            assert_eq!(
                Lanes::flat(&qdd).to_vec(),
                Lanes::flat(&in_lanes(&aba_row_by_row(models, &q, &v, &tau))).to_vec(),
                "{label}: {what}"
            );
        }
        // A lane that fails: the lanes' error is that lane's own `aba` error.
        let models = &sets[0].1;
        let mut bad = ql.clone();
        bad[2].0[5] = f64::NAN;
        let mut qdd = vec![Lanes::default(); n];
        let got = aba_lanes(models, &mut batch, &bad, &vl, &tl, &mut qdd).unwrap_err();
        let mut data = Data::new(models[5]);
        let s = 5 * n..6 * n;
        let mut q5 = q[s.clone()].to_vec();
        q5[2] = f64::NAN;
        let want = aba(models[5], &mut data, &q5, &v[s.clone()], &tau[s]).unwrap_err();
        assert_eq!(got.to_string(), want.to_string(), "{label}");
        // Sizes are checked: one model per lane, one joint count, `nv` entries each.
        assert!(matches!(
            aba_lanes(&models[..3], &mut batch, &ql, &vl, &tl, &mut qdd),
            Err(Error::SizeMismatch {
                expected: LANES,
                got: 3,
                ..
            })
        ));
        assert!(matches!(
            aba_lanes(models, &mut batch, &ql[..2], &vl, &tl, &mut qdd),
            Err(Error::SizeMismatch {
                what: "q",
                got: 2,
                ..
            })
        ));
        assert!(matches!(
            aba_lane(models[0], &mut batch, LANES, &ql, &vl, &tl, &mut qdd),
            Err(Error::SizeMismatch { got: LANES, .. })
        ));
        let three = puma560_three_dof([0.0; 3], true).unwrap();
        let mut wrong = models.clone();
        wrong[4] = &three;
        assert!(matches!(
            aba_lanes(&wrong, &mut batch, &ql, &vl, &tl, &mut qdd),
            Err(Error::SizeMismatch { got: 3, .. })
        ));
    }
}

/// `aba` on row r of `q`, `v`, `tau` with `models[r]`, the rows stacked.
fn aba_row_by_row(models: &[&Model], q: &[f64], v: &[f64], tau: &[f64]) -> Vec<f64> {
    let n = models[0].nv();
    let mut data = Data::new(models[0]);
    let mut out = vec![0.0; models.len() * n];
    for (r, model) in models.iter().enumerate() {
        let s = r * n..(r + 1) * n;
        let one = aba(
            model,
            &mut data,
            &q[s.clone()],
            &v[s.clone()],
            &tau[s.clone()],
        );
        out[s].copy_from_slice(one.unwrap().as_slice());
    }
    out
}

fn plants_in_lanes(pumas: Vec<Model>) {
    let (n, rows) = (pumas[0].nv(), 3 * LANES + 3);
    // Rows cycle through the plants, so every lane group holds several.
    let models: Vec<&Model> = (0..rows).map(|r| &pumas[(r * 7) % pumas.len()]).collect();
    let mut seed = 8;
    let gen =
        |seed: &mut u64, s: f64| -> Vec<f64> { (0..rows * n).map(|_| lcg(seed) * s).collect() };
    let (q, v, tau) = (
        gen(&mut seed, 3.0),
        gen(&mut seed, 2.0),
        gen(&mut seed, 30.0),
    );
    let alone = aba_row_by_row(&models, &q, &v, &tau);
    let mut ran = Vec::new();
    for (isa, label) in [
        (Isa::Portable, "portable"),
        (Isa::Avx2, "avx2"),
        (Isa::Avx512, "avx512"),
    ] {
        let Some(mut batch) = AbaBatchData::with_isa(models[0], isa) else {
            continue;
        };
        for count in [rows, LANES, 3, 1] {
            let m = count * n;
            let mut qdd = vec![f64::NAN; m];
            aba_batch_each(
                &models[..count],
                &mut batch,
                &q[..m],
                &v[..m],
                &tau[..m],
                &mut qdd,
            )
            .unwrap();
            assert_eq!(qdd, alone[..m], "{label}: {count} rows");
        }
        // One plant in every row: `aba_batch` runs its plant kernel too.
        let same: Vec<&Model> = vec![models[1]; rows];
        let mut each = vec![0.0; rows * n];
        aba_batch_each(&same, &mut batch, &q, &v, &tau, &mut each).unwrap();
        let mut one = vec![0.0; rows * n];
        aba_batch(models[1], &mut batch, &q, &v, &tau, &mut one).unwrap();
        assert_eq!(each, one, "{label}");
        ran.push(label);
    }
    println!(
        "aba_batch_each on {} plants: {ran:?} equal aba row by row",
        pumas.len()
    );
    // Models that run different code (the exact kernel, a plant kernel, the generic passes)
    // go one row at a time, with the same bits as `aba`.
    let exact = if n == 6 {
        puma560()
    } else {
        puma560_three_dof([0.0; 3], true).unwrap()
    };
    let generic = pumas[0].generic();
    let mixed: Vec<&Model> = vec![&exact, &pumas[0], &generic, &pumas[2]];
    let m = mixed.len() * n;
    let mut qdd = vec![0.0; m];
    let mut batch = AbaBatchData::new(&exact);
    aba_batch_each(&mixed, &mut batch, &q[..m], &v[..m], &tau[..m], &mut qdd).unwrap();
    assert_eq!(
        qdd,
        aba_row_by_row(&mixed, &q[..m], &v[..m], &tau[..m]),
        "mixed rows"
    );
    // Sizes are checked: one model per row, one joint count.
    let mut out = vec![0.0; 2 * n];
    assert!(matches!(
        aba_batch_each(
            &mixed[..1],
            &mut batch,
            &q[..2 * n],
            &v[..2 * n],
            &tau[..2 * n],
            &mut out
        ),
        Err(Error::SizeMismatch {
            what: "models (one per row)",
            expected: 2,
            got: 1
        })
    ));
    let other = if n == 6 {
        puma560_three_dof([0.0; 3], true).unwrap()
    } else {
        puma560()
    };
    assert!(matches!(
        aba_batch_each(
            &[&exact, &other],
            &mut batch,
            &q[..2 * n],
            &v[..2 * n],
            &tau[..2 * n],
            &mut out
        ),
        Err(Error::SizeMismatch { .. })
    ));
    assert!(matches!(
        aba_batch_each(&[], &mut batch, &q[..n], &v[..n], &tau[..n], &mut out[..n]),
        Err(Error::SizeMismatch {
            what: "models (one per row)",
            expected: 1,
            got: 0
        })
    ));
    aba_batch_each(&[], &mut batch, &[], &[], &[], &mut []).unwrap();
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
    assert_eq!(payload.plant_kernel().map(|k| k.name), Some("puma560"));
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
