//! `rnea_batch` (eight states per SIMD group) equals `rnea` row by row to a few ulps on every
//! joint kind and axis, and a state's torques do not depend on where it sits in the batch; its
//! polynomial `sin_cos` is within an ulp of libm's; bad input is an error naming the row.
// The platform's libm as an independent oracle and for test signals (clippy.toml forbids it in
// the crates, whose results must be the same bits on every machine).
#![allow(clippy::disallowed_methods)]

mod arms;
#[path = "../../../tests/common/mod.rs"]
mod common;

use common::lcg;
use puma_dyn::algorithm::rnea_batch::{sin_cos, LANES};
use puma_dyn::*;

fn models() -> Vec<(&'static str, Model)> {
    arms::arms_and_odd()
}

#[test]
fn batches_equal_rows_to_a_few_ulps_and_do_not_depend_on_position() {
    let mut seed = 7;
    for (name, model) in models() {
        let n = model.nv();
        let mut data = Data::new(&model);
        let mut batch = RneaBatchData::new(&model);
        let mut worst = 0.0f64;
        for rows in [0, 1, LANES - 1, LANES, LANES + 1, 3 * LANES + 5] {
            let mut gen = |scale: f64| -> Vec<f64> {
                (0..rows * n).map(|_| lcg(&mut seed) * scale).collect()
            };
            // Angles up to ±40 rad and some beyond the polynomial's reach (libm then); prismatic
            // offsets up to ±1 m.
            let mut q = gen(40.0);
            for (k, x) in q.iter_mut().enumerate() {
                if model.kinds()[k % n] == JointKind::Prismatic {
                    *x /= 40.0;
                }
            }
            if rows > 2 {
                q[n] = 3.0e7;
                q[2 * n] = -1.0e9;
            }
            let (v, a) = (gen(3.0), gen(10.0));
            let mut tau = vec![f64::NAN; rows * n];
            rnea_batch(&model, &mut batch, &q, &v, &a, &mut tau).unwrap();
            for k in 0..rows {
                let s = k * n..(k + 1) * n;
                let one = rnea(
                    &model,
                    &mut data,
                    &q[s.clone()],
                    &v[s.clone()],
                    &a[s.clone()],
                )
                .unwrap();
                let scale = 1.0 + one.amax();
                for (x, y) in one.iter().zip(&tau[s]) {
                    worst = worst.max((x - y).abs() / (f64::EPSILON * scale));
                }
            }
            // Shifted by three rows (other lanes, other groups): the same bits.
            let pad = |x: &[f64]| [vec![0.5; 3 * n], x.to_vec()].concat();
            let mut shifted = vec![0.0; (rows + 3) * n];
            rnea_batch(
                &model,
                &mut batch,
                &pad(&q),
                &pad(&v),
                &pad(&a),
                &mut shifted,
            )
            .unwrap();
            assert_eq!(&shifted[3 * n..], &tau[..], "{name}: {rows} rows shifted");
        }
        println!("{name}: worst |batch - rnea| = {worst:.1} ulp of 1 + max|tau|");
        assert!(worst <= 16.0, "{name}: {worst} ulp");
    }
}

#[test]
fn rnea_is_m_qdd_plus_nle_on_off_axis_and_prismatic_joints() {
    // The passes against CRBA and the nonlinear effects, which build the joint placements
    // their own way (nalgebra, libm, Rodrigues from `rotation_axis_angle`).
    let mut seed = 11;
    for (name, model) in models() {
        let n = model.nv();
        let mut data = Data::new(&model);
        for _ in 0..50 {
            let q: Vec<f64> = (0..n).map(|_| lcg(&mut seed) * 3.0).collect();
            let v: Vec<f64> = (0..n).map(|_| lcg(&mut seed) * 2.0).collect();
            let a: Vec<f64> = (0..n).map(|_| lcg(&mut seed) * 5.0).collect();
            let tau = rnea(&model, &mut data, &q, &v, &a).unwrap().clone();
            let nle = nonlinear_effects(&model, &mut data, &q, &v)
                .unwrap()
                .clone();
            let m = crba(&model, &mut data, &q).unwrap().clone();
            let want = &m * nalgebra::DVector::from_column_slice(&a) + nle;
            let err = (&tau - &want).amax() / (1.0 + want.amax());
            assert!(err < 1e-13, "{name}: {err:e}");
        }
    }
}

#[test]
fn sin_cos_is_within_an_ulp_of_libm() {
    let mut seed = 5;
    let mut worst = 0.0f64;
    let mut check = |x: f64| {
        let (s, c) = sin_cos(x);
        let (ls, lc) = x.sin_cos();
        // Absolute error in units of 2^-53 (|sin|, |cos| ≤ 1), and relative for tiny sines.
        let e = ((s - ls).abs().max((c - lc).abs())) / f64::EPSILON * 2.0;
        let rel = if ls.abs() < 1e-3 {
            (s - ls).abs() / ls.abs().max(f64::MIN_POSITIVE) / f64::EPSILON
        } else {
            0.0
        };
        worst = worst.max(e).max(rel);
    };
    for _ in 0..200_000 {
        check(lcg(&mut seed) * 50.0);
        check(lcg(&mut seed) * 1e5);
    }
    for k in -2000..=2000 {
        let x = k as f64 * core::f64::consts::FRAC_PI_4;
        check(x);
        check(f64::from_bits(x.to_bits() + 1));
    }
    for x in [
        0.0,
        -0.0,
        1e-300,
        1e5,
        -1e5,
        100_000.000_000_01,
        1e22,
        -3e300,
    ] {
        check(x);
    }
    println!("sin_cos: worst error {worst} ulp");
    assert!(worst <= 2.0, "worst error {worst} ulp");
}

#[test]
fn bad_batches_are_errors_naming_the_row() {
    let model = puma560();
    let mut batch = RneaBatchData::new(&model);
    let z = vec![0.0; 18];
    let mut tau = vec![0.0; 18];
    assert!(matches!(
        rnea_batch(&model, &mut batch, &z[..12], &z, &z, &mut tau),
        Err(Error::SizeMismatch {
            what: "q",
            expected: 18,
            got: 12
        })
    ));
    let mut q = z.clone();
    q[13] = f64::NAN;
    match rnea_batch(&model, &mut batch, &q, &z, &z, &mut tau) {
        Err(Error::NonFinite { what, .. }) => assert_eq!(what, "q[2, 1]"),
        other => panic!("{other:?}"),
    }
    let huge = vec![1e200; 18];
    match rnea_batch(&model, &mut batch, &z, &huge, &z, &mut tau) {
        Err(Error::NonFinite { what, .. }) => assert!(what.contains("overflow"), "{what}"),
        other => panic!("{other:?}"),
    }
    let other = RneaBatchData::new(&puma560_three_dof([0.0; 3], true).unwrap());
    let mut other = other;
    assert!(matches!(
        rnea_batch(&model, &mut other, &z, &z, &z, &mut tau),
        Err(Error::SizeMismatch { .. })
    ));
}

#[test]
fn every_instruction_set_computes_the_same_bits() {
    use puma_dyn::Isa;
    let mut seed = 13;
    for (name, model) in models() {
        let n = model.nv();
        let rows = 5 * LANES + 3;
        let mut gen =
            |scale: f64| -> Vec<f64> { (0..rows * n).map(|_| lcg(&mut seed) * scale).collect() };
        let (q, v, a) = (gen(4.0), gen(3.0), gen(10.0));
        let run = |isa: Isa| {
            let mut data = RneaBatchData::with_isa(&model, isa)?;
            assert_eq!(data.isa(), isa);
            let mut tau = vec![0.0; rows * n];
            rnea_batch(&model, &mut data, &q, &v, &a, &mut tau).unwrap();
            Some(tau)
        };
        let portable = run(Isa::Portable).expect("always available");
        let mut ran = vec!["portable"];
        for (isa, label) in [(Isa::Avx2, "avx2"), (Isa::Avx512, "avx512")] {
            if let Some(tau) = run(isa) {
                assert_eq!(tau, portable, "{name}: {label} differs from portable");
                ran.push(label);
            }
        }
        assert_eq!(RneaBatchData::new(&model).isa(), Isa::best());
        println!("{name}: {ran:?} agree");
    }
}
