//! Hostile input at the experiment layer: the noise is constant-time at any time, laws save
//! and restore their whole state, overflowing laws are errors, a cancelled run stops.
// The platform's libm as an independent oracle and for test signals (clippy.toml forbids it in
// the crates, whose results must be the same bits on every machine).
#![allow(clippy::disallowed_methods)]

use std::sync::atomic::AtomicBool;

use fvsc_core::control::{Controller, Sample};
use fvsc_sim::disturbance::BandLimitedWhiteNoise;
use fvsc_sim::scenario::PAPER_CONTROLLERS;
use fvsc_sim::{Reference, ScenarioSpec, SimError, Simulation};

#[test]
fn noise_draws_depend_on_seed_and_interval_only() {
    let mut a = BandLimitedWhiteNoise::with_std(&[1.0, 2.0], 1e-300, 5).unwrap();
    let v: Vec<Vec<f64>> = [0.0, 0.5, 1.0, 1e300]
        .iter()
        .map(|t| a.value(*t).to_vec())
        .collect();
    assert!(v.iter().flatten().all(|x| x.is_finite()));
    let mut b = BandLimitedWhiteNoise::with_std(&[1.0, 2.0], 0.01, 5).unwrap();
    let forward: Vec<f64> = (0..50)
        .map(|k| b.value(k as f64 * 0.01 + 0.005)[0])
        .collect();
    let backward: Vec<f64> = (0..50)
        .rev()
        .map(|k| b.value(k as f64 * 0.01 + 0.005)[0])
        .collect();
    assert_eq!(forward, backward.into_iter().rev().collect::<Vec<_>>());
    assert!(BandLimitedWhiteNoise::new(vec![1e308], 1e-10, 0)
        .unwrap_err()
        .to_string()
        .contains("overflows"));
}

#[test]
fn every_paper_law_continues_exactly_from_a_saved_state() {
    let spec = ScenarioSpec::paper();
    let s = spec.build().unwrap();
    for name in PAPER_CONTROLLERS {
        let mut a = s.law(name).unwrap();
        let x = |k: usize| -> [Vec<f64>; 5] {
            std::array::from_fn(|i| (0..3).map(|j| (0.1 * (k + i + j) as f64).sin()).collect())
        };
        for k in 0..50 {
            let v = x(k);
            a.step([&v[0], &v[1], &v[2], &v[3], &v[4]], 1e-3).unwrap();
        }
        let mut b = s.law(name).unwrap();
        b.set_state(&a.state()).unwrap();
        assert_eq!(b.parameters(), a.parameters(), "{name}");
        assert_eq!(b.terms(), a.terms(), "{name}");
        for k in 50..100 {
            let v = x(k);
            let ta = a.step([&v[0], &v[1], &v[2], &v[3], &v[4]], 1e-3).unwrap();
            let tb = b.step([&v[0], &v[1], &v[2], &v[3], &v[4]], 1e-3).unwrap();
            assert_eq!(ta, tb, "{name} step {k}");
        }
        assert!(b.set_state(&[0.0; 3]).is_err());
    }
}

#[test]
fn overflowing_gains_are_errors_not_infinite_torques() {
    let mut pd =
        fvsc_core::control::pd::Pd::new([1e308; 3], [1e308; 3], [f64::INFINITY; 3]).unwrap();
    let s = Sample {
        q: [2.0; 3],
        qd: [0.0; 3],
        q_des: [0.0; 3],
        qd_des: [0.0; 3],
        qdd_des: [0.0; 3],
    };
    assert!(matches!(
        pd.step(&s, 1e-3, None),
        Err(fvsc_core::Error::NonFinite { index: 0, .. })
    ));
    // With a limit too: an overflow is never clamped into a plausible torque.
    let mut pd = fvsc_core::control::pd::Pd::new([1e308; 3], [1e308; 3], [300.0; 3]).unwrap();
    assert!(pd.step(&s, 1e-3, None).is_err());
}

#[test]
fn a_set_cancellation_flag_stops_the_run() {
    let plant = puma_dyn::puma560_three_dof([0.0; 3], false).unwrap();
    let reference = Reference::sine(&[0.1; 3], &[0.5; 3], &[0.0; 3], &[0.0; 3]).unwrap();
    let flag = AtomicBool::new(true);
    let sim = Simulation::new(&plant, &reference, 1e4, 1e-3).cancel(Some(&flag));
    let mut pd = fvsc_core::control::pd::Pd::new([10.0; 3], [1.0; 3], [f64::INFINITY; 3]).unwrap();
    assert!(matches!(
        sim.run::<3>(&mut pd, None),
        Err(SimError::Cancelled { t }) if t == 0.0
    ));
}
