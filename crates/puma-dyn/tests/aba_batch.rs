//! `aba_batch` (eight states per SIMD group) equals `aba` row by row: bit for bit on a model
//! with a generated kernel or plant kernel (the same kernel runs), to a few ulps without one (the lane-generic
//! passes against the nalgebra ones); `aba` equals the RNEA's inverse and the Cholesky forward
//! dynamics; a state's accelerations do not depend on where it sits in the batch or on the
//! instruction set; bad input is an error.

mod arms;
#[path = "../../../tests/common/mod.rs"]
mod common;

use common::lcg;
use puma_dyn::*;
use puma_dyn::{Isa, LANES};

fn random(seed: &mut u64, len: usize, scale: f64) -> Vec<f64> {
    (0..len).map(|_| lcg(seed) * scale).collect()
}

/// Every test arm, each both with its generated kernel (where one is built in) and without.
fn models() -> Vec<(String, Model)> {
    let mut out = Vec::new();
    for (name, model) in arms::arms_and_odd() {
        if model.kernel().is_some() {
            out.push((format!("{name} (generic)"), model.generic()));
        }
        out.push((name.to_string(), model));
    }
    // A plant kernel (the PUMA 560's structure, other inertias).
    let payload = puma560()
        .with_payload(
            3.0,
            nalgebra::Vector3::new(0.0, 0.02, 0.08),
            nalgebra::Matrix3::identity() * 2e-3,
        )
        .unwrap();
    assert!(payload.plant_kernel().is_some());
    out.push(("puma560 + payload (plant kernel)".into(), payload));
    out
}

#[test]
fn batches_equal_aba_row_by_row_and_do_not_depend_on_position() {
    let mut seed = 3;
    for (name, model) in models() {
        let n = model.nv();
        let mut data = Data::new(&model);
        let mut batch = AbaBatchData::new(&model);
        let mut worst = 0.0f64;
        for rows in [0, 1, LANES - 1, LANES, LANES + 1, 3 * LANES + 5] {
            let mut q = random(&mut seed, rows * n, 4.0);
            for (k, x) in q.iter_mut().enumerate() {
                if model.kinds()[k % n] == JointKind::Prismatic {
                    *x /= 10.0;
                }
            }
            if rows > 2 {
                q[n] = 3.0e7; // beyond the polynomial sin_cos: libm in that lane
            }
            let (v, tau) = (
                random(&mut seed, rows * n, 3.0),
                random(&mut seed, rows * n, 20.0),
            );
            let mut qdd = vec![f64::NAN; rows * n];
            aba_batch(&model, &mut batch, &q, &v, &tau, &mut qdd).unwrap();
            for k in 0..rows {
                let s = k * n..(k + 1) * n;
                let one = aba(
                    &model,
                    &mut data,
                    &q[s.clone()],
                    &v[s.clone()],
                    &tau[s.clone()],
                )
                .unwrap();
                if model.kernel().is_some() || model.plant_kernel().is_some() {
                    assert_eq!(one.as_slice(), &qdd[s], "{name}: row {k} of {rows}");
                } else {
                    let scale = 1.0 + one.amax();
                    for (x, y) in one.iter().zip(&qdd[s]) {
                        worst = worst.max((x - y).abs() / (f64::EPSILON * scale));
                    }
                }
            }
            let pad = |x: &[f64]| [vec![0.25; 3 * n], x.to_vec()].concat();
            let mut shifted = vec![0.0; (rows + 3) * n];
            aba_batch(
                &model,
                &mut batch,
                &pad(&q),
                &pad(&v),
                &pad(&tau),
                &mut shifted,
            )
            .unwrap();
            assert_eq!(&shifted[3 * n..], &qdd[..], "{name}: {rows} rows shifted");
        }
        println!("{name}: worst |batch - aba| = {worst:.1} ulp of 1 + max|qdd|");
        assert!(worst <= 16.0, "{name}: {worst} ulp");
    }
}

#[test]
fn aba_inverts_rnea_and_equals_the_cholesky_forward_dynamics() {
    let mut seed = 17;
    for (name, model) in models() {
        let n = model.nv();
        let mut data = Data::new(&model);
        let mut worst = 0.0f64;
        for _ in 0..100 {
            let q = random(&mut seed, n, 3.0);
            let v = random(&mut seed, n, 2.0);
            let a = random(&mut seed, n, 5.0);
            let tau = rnea(&model, &mut data, &q, &v, &a).unwrap().clone();
            let got = aba(&model, &mut data, &q, &v, tau.as_slice())
                .unwrap()
                .clone();
            let chol = forward_dynamics(&model, &mut data, &q, &v, tau.as_slice())
                .unwrap()
                .clone();
            for i in 0..n {
                worst = worst.max((got[i] - a[i]).abs() / (1.0 + a[i].abs()));
                worst = worst.max((got[i] - chol[i]).abs() / (1.0 + chol[i].abs()));
            }
        }
        println!("{name}: worst relative |aba - a|, |aba - cholesky| = {worst:.2e}");
        assert!(worst < 1e-9, "{name}: {worst:e}");
    }
}

#[test]
fn every_instruction_set_computes_the_same_bits() {
    let mut seed = 23;
    for (name, model) in models() {
        let n = model.nv();
        let rows = 5 * LANES + 3;
        let (q, v, tau) = (
            random(&mut seed, rows * n, 4.0),
            random(&mut seed, rows * n, 3.0),
            random(&mut seed, rows * n, 20.0),
        );
        let run = |isa: Isa| {
            let mut data = AbaBatchData::with_isa(&model, isa)?;
            assert_eq!(data.isa(), isa);
            let mut qdd = vec![0.0; rows * n];
            aba_batch(&model, &mut data, &q, &v, &tau, &mut qdd).unwrap();
            Some(qdd)
        };
        let portable = run(Isa::Portable).expect("always available");
        let mut ran = vec!["portable"];
        for (isa, label) in [(Isa::Avx2, "avx2"), (Isa::Avx512, "avx512")] {
            if let Some(qdd) = run(isa) {
                assert_eq!(qdd, portable, "{name}: {label} differs from portable");
                ran.push(label);
            }
        }
        assert_eq!(AbaBatchData::new(&model).isa(), Isa::best());
        println!("{name}: {ran:?} agree");
    }
}

#[test]
fn the_built_in_arms_have_lane_kernels_on_every_simd_instruction_set() {
    let three = |actuators| puma560_three_dof([0.0; 3], actuators).unwrap();
    for model in [puma560(), puma560_rigid(), three(true), three(false)] {
        let lanes = model.kernel().expect("built-in kernel").lanes;
        let want: &[Isa] = if cfg!(target_arch = "x86_64") {
            &[Isa::Avx512, Isa::Avx2]
        } else if cfg!(target_arch = "aarch64") {
            &[Isa::Portable] // NEON, aarch64's baseline
        } else {
            &[]
        };
        for isa in [Isa::Avx512, Isa::Avx2, Isa::Portable] {
            assert_eq!(lanes.get(isa).is_some(), want.contains(&isa), "{isa:?}");
        }
    }
}

#[test]
fn bad_batches_are_errors() {
    let model = puma560();
    let mut batch = AbaBatchData::new(&model);
    let z = vec![0.0; 18];
    let mut qdd = vec![0.0; 18];
    assert!(matches!(
        aba_batch(&model, &mut batch, &z[..12], &z, &z, &mut qdd),
        Err(Error::SizeMismatch {
            what: "q",
            expected: 18,
            got: 12
        })
    ));
    let mut v = z.clone();
    v[13] = f64::INFINITY;
    match aba_batch(&model, &mut batch, &z, &v, &z, &mut qdd) {
        Err(Error::NonFinite { what, .. }) => assert_eq!(what, "qd[2, 1]"),
        other => panic!("{other:?}"),
    }
    let huge = vec![1e200; 18];
    match aba_batch(&model, &mut batch, &z, &huge, &z, &mut qdd) {
        Err(Error::NonFinite { what, .. }) => assert!(what.contains("overflow"), "{what}"),
        other => panic!("{other:?}"),
    }
    let mut other = AbaBatchData::new(&puma560_three_dof([0.0; 3], true).unwrap());
    assert!(matches!(
        aba_batch(&model, &mut other, &z, &z, &z, &mut qdd),
        Err(Error::SizeMismatch { .. })
    ));
    // A massless end link without armature: no unique acceleration.
    let mut b = ModelBuilder::new("massless");
    b.add_joint(JointSpec {
        name: "j".into(),
        parent: None,
        placement: Se3::identity(),
        kind: JointKind::Revolute,
        axis: nalgebra::Vector3::z(),
        inertia: Inertia::zero(),
        body_name: "l".into(),
        limits: JointLimits::default(),
        actuator: Actuator::default(),
    })
    .unwrap();
    let m = b.build();
    let mut batch = AbaBatchData::new(&m);
    let mut out = [0.0; 2];
    assert!(matches!(
        aba_batch(&m, &mut batch, &[0.0; 2], &[0.0; 2], &[1.0; 2], &mut out),
        Err(Error::SingularMassMatrix { pivot: 0, .. })
    ));
}
