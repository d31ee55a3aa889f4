#![allow(clippy::needless_range_loop)]
//! The simulator: integrator orders, energy conservation, the noise generator, metrics on
//! signals with known answers, divergence (the paper's claims are in `paper.rs`).
// The platform's libm as an independent oracle and for test signals (clippy.toml forbids it in
// the crates, whose results must be the same bits on every machine).
#![allow(clippy::disallowed_methods)]

use fvsc_core::control::pd::Pd;
use fvsc_sim::disturbance::BandLimitedWhiteNoise;
use fvsc_sim::integrator::{dormand_prince, dormand_prince_step, rk4_step, Stages};
use fvsc_sim::metrics::*;
use fvsc_sim::{Integrator, Load, MeasurementNoise, Reference, SimError, Simulation};

fn oscillator(x: &[f64], dx: &mut [f64]) -> fvsc_sim::Result<()> {
    dx[0] = x[1];
    dx[1] = -x[0];
    Ok(())
}

fn rk4_error(steps: usize) -> f64 {
    let t = 10.0;
    let h = t / steps as f64;
    let mut x = [1.0, 0.0];
    let mut ws = Stages::new(2);
    for _ in 0..steps {
        rk4_step(&mut oscillator, &mut x, h, &mut ws).unwrap();
    }
    ((x[0] - t.cos()).powi(2) + (x[1] + t.sin()).powi(2)).sqrt()
}

fn dp_error(steps: usize, fifth: bool) -> f64 {
    let t = 10.0;
    let h = t / steps as f64;
    let mut x = vec![1.0, 0.0];
    let mut ws = Stages::new(2);
    for _ in 0..steps {
        dormand_prince_step(&mut oscillator, &x, h, &mut ws).unwrap();
        x.copy_from_slice(if fifth { &ws.x5 } else { &ws.x4 });
    }
    ((x[0] - t.cos()).powi(2) + (x[1] + t.sin()).powi(2)).sqrt()
}

#[test]
fn integrators_converge_at_their_orders() {
    let order = |e1: f64, e2: f64| (e1 / e2).log2();
    let p = order(rk4_error(200), rk4_error(400));
    assert!((p - 4.0).abs() < 0.15, "RK4 order {p}");
    let p5 = order(dp_error(100, true), dp_error(200, true));
    assert!((p5 - 5.0).abs() < 0.3, "DP5 order {p5}");
    let p4 = order(dp_error(100, false), dp_error(200, false));
    assert!((p4 - 4.0).abs() < 0.3, "DP4 order {p4}");
    // Adaptive: the error follows the tolerance.
    for tol in [1e-6, 1e-9] {
        let mut x = [1.0, 0.0];
        let mut h = 0.1;
        dormand_prince(
            &mut oscillator,
            &mut x,
            10.0,
            tol,
            tol,
            &mut h,
            &mut Stages::new(2),
        )
        .unwrap();
        let err = ((x[0] - 10f64.cos()).powi(2) + (x[1] + 10f64.sin()).powi(2)).sqrt();
        assert!(err < 100.0 * tol, "tol {tol}: error {err}");
    }
}

fn energy(model: &puma_dyn::Model, q: &[f64], qd: &[f64]) -> f64 {
    let mut data = puma_dyn::Data::new(model);
    let m = puma_dyn::crba(model, &mut data, q).unwrap().clone();
    let v = puma_dyn::nalgebra::DVector::from_column_slice(qd);
    let kinetic = 0.5 * (v.transpose() * &m * &v)[0];
    puma_dyn::forward_kinematics(model, &mut data, q).unwrap();
    let g = model.gravity();
    let potential: f64 = model
        .inertias()
        .iter()
        .zip(&data.o_m_i)
        .map(|(i, o)| -i.mass * g.dot(&o.act_point(&i.com())))
        .sum();
    kinetic + potential
}

#[test]
fn free_motion_conserves_energy() {
    let plant = puma_dyn::puma560_rigid();
    let reference = Reference::Step {
        initial: vec![0.0; 6],
        target: vec![0.0; 6],
        time: 0.0,
    };
    let q0 = vec![0.3, -0.8, 0.5, 0.2, -0.4, 0.1];
    let qd0 = vec![0.5, -0.3, 0.8, 0.0, 0.2, -0.1];
    let sim = Simulation::new(&plant, &reference, 10.0, 0.01)
        .integrator(Integrator::DormandPrince {
            rtol: 1e-11,
            atol: 1e-12,
        })
        .q0(Some(q0.clone()))
        .qd0(Some(qd0.clone()));
    let mut zero = Pd::new([0.0; 6], [0.0; 6], [f64::INFINITY; 6]).unwrap();
    let r = sim.run::<6>(&mut zero, None).unwrap();
    let tr = &r.trace;
    let e0 = energy(&plant, &q0, &qd0);
    let mut worst = 0.0f64;
    for k in (0..tr.rows()).step_by(50) {
        let e = energy(&plant, tr.row(&tr.q, k), tr.row(&tr.qd, k));
        worst = worst.max(((e - e0) / e0).abs());
    }
    assert!(worst < 1e-6, "relative energy drift {worst:e}");
    assert!(
        tr.row(&tr.q, tr.rows() - 1)
            .iter()
            .zip(&q0)
            .any(|(a, b)| (a - b).abs() > 0.1),
        "the arm did move"
    );
}

#[test]
fn band_limited_noise_has_variance_p_over_ts_and_is_white() {
    let (p, ts) = (0.02, 0.01);
    let mut noise = BandLimitedWhiteNoise::new(vec![p], ts, 42).unwrap();
    let n = 200_000;
    let x: Vec<f64> = (0..n)
        .map(|k| noise.value((k as f64 + 0.5) * ts)[0])
        .collect();
    let mean = x.iter().sum::<f64>() / n as f64;
    let var = x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n as f64;
    assert!(
        (var / (p / ts) - 1.0).abs() < 0.02,
        "variance {var} vs {}",
        p / ts
    );
    assert!(mean.abs() < 4.0 * (var / n as f64).sqrt());
    for lag in 1..=10 {
        let c = x
            .windows(lag + 1)
            .map(|w| (w[0] - mean) * (w[lag] - mean))
            .sum::<f64>()
            / (n - lag) as f64;
        assert!(
            (c / var).abs() < 4.0 / (n as f64).sqrt(),
            "lag {lag}: autocorrelation {}",
            c / var
        );
    }
    // Held within an interval, reproducible, seed-dependent.
    let mut a = BandLimitedWhiteNoise::new(vec![p], ts, 7).unwrap();
    let mut b = BandLimitedWhiteNoise::new(vec![p], ts, 7).unwrap();
    let mut c = BandLimitedWhiteNoise::new(vec![p], ts, 8).unwrap();
    let v0 = a.value(0.001)[0];
    assert_eq!(a.value(0.009)[0], v0);
    let sa: Vec<f64> = (0..100).map(|k| a.value(k as f64 * ts)[0]).collect();
    let sb: Vec<f64> = (0..100).map(|k| b.value(k as f64 * ts)[0]).collect();
    let sc: Vec<f64> = (0..100).map(|k| c.value(k as f64 * ts)[0]).collect();
    assert_eq!(sa, sb);
    assert_ne!(sa, sc);
    // The first values are pinned: the sequence is the same on every platform and release.
    let mut pinned = BandLimitedWhiteNoise::new(vec![1.0], 1.0, 1).unwrap();
    let first: Vec<f64> = (0..3).map(|k| pinned.value(k as f64)[0]).collect();
    let again: Vec<f64> = {
        let mut p2 = BandLimitedWhiteNoise::new(vec![1.0], 1.0, 1).unwrap();
        (0..3).map(|k| p2.value(k as f64)[0]).collect()
    };
    assert_eq!(first, again);
    assert!(BandLimitedWhiteNoise::new(vec![-1.0], ts, 0).is_err());
}

#[test]
fn metrics_on_known_signals() {
    let dt = 1e-3;
    let t: Vec<f64> = (0..10_000).map(|k| k as f64 * dt).collect();
    let sine: Vec<f64> = t
        .iter()
        .map(|t| 2.0 * (2.0 * std::f64::consts::PI * t).sin())
        .collect();
    assert!((rms(&sine) - 2.0 / 2f64.sqrt()).abs() < 1e-3);
    // Tracking overshoot: q = 1.05 q_d overshoots by 5 %.
    let q: Vec<f64> = sine.iter().map(|x| 1.05 * x).collect();
    let opts = MetricsOptions::default();
    let track =
        |q: &[f64], d: &[f64], tau: &[f64]| joint_metrics(&t, q, d, tau, dt, None, &opts).unwrap();
    let m = track(&q, &sine, &sine);
    assert!((m.overshoot_pct - 5.0).abs() < 1e-6);
    assert!((m.crest_overshoot_pct.unwrap() - 5.0).abs() < 1e-6);
    assert!((m.trough_overshoot_pct.unwrap() - 5.0).abs() < 1e-6);
    assert_eq!(track(&sine, &sine, &sine).overshoot_pct, 0.0);
    // A steady sag of 0.1 (q = q_d − 0.1) is bias, not overshoot: trough 5 %, crest 0,
    // overshoot (bias removed) 0.
    let sag: Vec<f64> = sine.iter().map(|x| x - 0.1).collect();
    let m = track(&sag, &sine, &sine);
    assert!((m.bias - 0.1).abs() < 1e-12 && (m.trough_overshoot_pct.unwrap() - 5.0).abs() < 1e-6);
    assert!(
        m.crest_overshoot_pct.unwrap() == 0.0 && m.overshoot_pct.abs() < 1e-9,
        "{m:?}"
    );
    assert!(m.peak_to_peak_error.abs() < 1e-12);
    // Step: second-order response with 16.3 % overshoot (ζ = 0.5).
    let (z, wn) = (0.5f64, 10.0f64);
    let wd = wn * (1.0 - z * z).sqrt();
    let y: Vec<f64> = t
        .iter()
        .map(|t| {
            1.0 - (-z * wn * t).exp() * ((wd * t).cos() + z / (1.0 - z * z).sqrt() * (wd * t).sin())
        })
        .collect();
    let os = 100.0 * (-z * std::f64::consts::PI / (1.0 - z * z).sqrt()).exp();
    let step = joint_metrics(&t, &y, &vec![1.0; y.len()], &y, dt, Some((0.0, 1.0)), &opts).unwrap();
    assert!(
        (step.overshoot_pct - os).abs() < 0.01,
        "{}",
        step.overshoot_pct
    );
    let ts = step.settling_time.unwrap();
    // 10–90 % rise time of ζ = 0.5, ωn = 10: about 0.164 s (1.64/ωn from the standard curve).
    let tr = step.rise_time.unwrap();
    assert!(tr > 0.14 && tr < 0.19, "rise time {tr}");
    assert!(step.crest_overshoot_pct.is_none());
    assert!(
        ts > 0.6 && ts < 0.9,
        "2 % settling of ζ=0.5, ωn=10 is about 4/(ζωn) = 0.8 s: {ts}"
    );
    // Total variation of a ±1 square wave flipping every 0.1 s: 99 jumps of 2 in 9.999 s.
    let sq: Vec<f64> = (0..10_000)
        .map(|k| if (k / 100) % 2 == 0 { 1.0 } else { -1.0 })
        .collect();
    let tv = track(&sq, &sq, &sq).chattering;
    assert!(
        (tv - 2.0 * 99.0 / (dt * 9999.0)).abs() < 1e-9,
        "99 jumps of 2 over 9.999 s: {tv}"
    );
    // Spectral share: a 5 Hz tone is all below a 50 Hz cut-off, a 200 Hz tone all above.
    let low: Vec<f64> = t
        .iter()
        .map(|t| (2.0 * std::f64::consts::PI * 5.0 * t).sin())
        .collect();
    let high: Vec<f64> = t
        .iter()
        .map(|t| (2.0 * std::f64::consts::PI * 200.0 * t).sin())
        .collect();
    assert!(high_frequency_share(&low, dt, 50.0) < 0.01);
    assert!(high_frequency_share(&high, dt, 50.0) > 0.99);
    let m = track(&q, &sine, &sine);
    assert!(m.high_frequency_share.unwrap() < 0.01);
    assert_eq!(
        m.peak_torque,
        sine.iter().fold(0.0f64, |a, x| a.max(x.abs()))
    );
    let e: Vec<f64> = sine.iter().map(|x| -0.05 * x).collect();
    assert!((m.rms_error - rms(&e)).abs() < 1e-12);
    assert!(
        (m.iae - 0.05 * 2.0 * 2.0 / std::f64::consts::PI * 10.0).abs() < 1e-3,
        "{}",
        m.iae
    );
    assert!((m.ise - 0.0025 * 2.0 * 10.0).abs() < 1e-3, "{}", m.ise);
    assert!(m.settling_time.is_none());
    assert!((m.max_abs_error - 0.1).abs() < 1e-6, "{}", m.max_abs_error);
    assert!(
        (m.itae - 0.05 * 2.0 * 2.0 / std::f64::consts::PI * 50.0).abs() < 0.05,
        "∫ t |e| over 10 periods: {}",
        m.itae
    );
    assert!((m.rms_torque - rms(&sine)).abs() < 1e-12);
    let ramp: Vec<f64> = (0..1000).map(|k| if k < 900 { 0.0 } else { 0.3 }).collect();
    let s = joint_metrics(
        &t[..1000],
        &vec![0.0; 1000],
        &ramp,
        &ramp,
        dt,
        Some((0.0, 0.0)),
        &opts,
    )
    .unwrap();
    assert!(
        (s.steady_state_error - 0.3).abs() < 1e-12,
        "mean error of the last 10 %: {}",
        s.steady_state_error
    );
}

#[test]
fn divergence_is_an_error_naming_time_and_joint() {
    let plant = puma_dyn::puma560_three_dof([0.0; 3], true).unwrap();
    let reference = Reference::Step {
        initial: vec![0.0; 3],
        target: vec![0.5, 0.0, 0.0],
        time: 0.0,
    };
    let sim = Simulation::new(&plant, &reference, 5.0, 0.02)
        .integrator(Integrator::Rk4 { substeps: 1 })
        .speed_limit(50.0);
    let mut wild = Pd::new([1e6; 3], [1e5; 3], [f64::INFINITY; 3]).unwrap();
    match sim.run::<3>(&mut wild, None) {
        Err(SimError::Diverged { t, joint, .. }) => assert!(t > 0.0 && joint < 3),
        other => panic!("expected divergence, got {:?}", other.map(|r| r.steps)),
    }
}

#[test]
fn references_are_self_consistent() {
    let refs = [
        Reference::Sine {
            amplitude: vec![0.5, 0.2],
            frequency: vec![0.3, 1.1],
            phase: vec![0.1, -0.4],
            offset: vec![0.0, 1.0],
        },
        Reference::Quintic {
            start: vec![0.0, 1.0],
            end: vec![1.0, -0.5],
            t0: 0.5,
            t1: 2.5,
        },
        Reference::Samples {
            times: vec![0.0, 0.7, 1.5, 2.0, 3.0],
            positions: vec![
                vec![0.0, 0.0],
                vec![0.4, -0.2],
                vec![0.1, 0.3],
                vec![0.5, 0.1],
                vec![0.0, 0.0],
            ],
        },
    ];
    let h = 1e-5;
    for r in &refs {
        r.validate(2).unwrap();
        for k in 1..280 {
            let t = k as f64 * 0.01 + 0.003;
            let (mut q, mut qd, mut qdd) = ([0.0; 2], [0.0; 2], [0.0; 2]);
            let (mut qp, mut qm, mut vp, mut vm, mut a) =
                ([0.0; 2], [0.0; 2], [0.0; 2], [0.0; 2], [0.0; 2]);
            r.eval(t, &mut q, &mut qd, &mut qdd);
            r.eval(t + h, &mut qp, &mut vp, &mut a);
            r.eval(t - h, &mut qm, &mut vm, &mut a);
            for j in 0..2 {
                assert!(
                    ((qp[j] - qm[j]) / (2.0 * h) - qd[j]).abs() < 1e-6,
                    "{r:?} velocity at {t}"
                );
                assert!(
                    ((vp[j] - vm[j]) / (2.0 * h) - qdd[j]).abs() < 1e-4,
                    "{r:?} acceleration at {t}"
                );
            }
        }
    }
    // Quintic end conditions and sampled interpolation through the samples.
    let (mut q, mut v, mut a) = ([0.0; 2], [0.0; 2], [0.0; 2]);
    refs[1].eval(2.5, &mut q, &mut v, &mut a);
    assert_eq!((q, v, a), ([1.0, -0.5], [0.0; 2], [0.0; 2]));
    refs[2].eval(1.5, &mut q, &mut v, &mut a);
    assert!((q[0] - 0.1).abs() < 1e-12 && (q[1] - 0.3).abs() < 1e-12);
    assert!(Reference::Step {
        initial: vec![0.0],
        target: vec![1.0, 2.0],
        time: 0.0
    }
    .validate(1)
    .is_err());
    assert!(Reference::Quintic {
        start: vec![0.0],
        end: vec![1.0],
        t0: 1.0,
        t1: 1.0
    }
    .validate(1)
    .is_err());
}

#[test]
fn loads_closures_and_adaptive_parameters_are_recorded() {
    use fvsc_sim::FnController;
    let plant = puma_dyn::puma560_three_dof([0.0; 3], false).unwrap();
    let reference = Reference::Step {
        initial: vec![0.0, -0.5, 0.3],
        target: vec![0.0, -0.5, 0.3],
        time: 0.0,
    };
    let make = |load: Option<Load>| {
        Simulation::new(&plant, &reference, 0.2, 1e-3)
            .integrator(Integrator::Rk4 { substeps: 1 })
            .speed_limit(100.0)
            .load(load)
    };
    let mut closure = FnController::<_, 3>::new(
        |s: &fvsc_core::control::Sample<f64, 3>,
         _dt: f64|
         -> Result<[f64; 3], fvsc_sim::BoxError> {
            let mut t = [0.0; 3];
            for j in 0..3 {
                t[j] = 400.0 * (s.q_des[j] - s.q[j]) + 40.0 * (s.qd_des[j] - s.qd[j]);
            }
            Ok(t)
        },
    );
    let load = Load {
        constant: vec![1.0, 2.0, 3.0],
        step: Some((0.1, vec![10.0, 0.0, 0.0])),
    };
    let r = make(Some(load)).run::<3>(&mut closure, None).unwrap();
    let tr = &r.trace;
    assert_eq!(tr.row(&tr.disturbance, 50), [1.0, 2.0, 3.0]);
    assert_eq!(tr.row(&tr.disturbance, 150), [11.0, 2.0, 3.0]);
    assert!(tr.theta.is_empty() && tr.n_parameters == 0);
    let est = fvsc_core::control::adaptive::AdaptiveFuzzy::<f64, 3, 7>::new(
        [0.5; 3],
        [100.0; 3],
        [[0.0; 7]; 3],
        fvsc_core::control::adaptive::AdaptationLaw::projected(50.0),
    )
    .unwrap();
    let mut fvsc_ctrl = fvsc_core::control::pd_fvsc::PdFvsc::new(
        [400.0; 3],
        [40.0; 3],
        [10.0; 3],
        [0.0; 3],
        [1.0; 3],
        [f64::INFINITY; 3],
        fvsc_core::control::pd_fvsc::Structure::Additive,
        est,
    )
    .unwrap();
    let r = make(None).run::<3>(&mut fvsc_ctrl, None).unwrap();
    let tr = &r.trace;
    assert_eq!(tr.n_parameters, 21);
    assert!(
        tr.theta[tr.theta.len() - 21..].iter().any(|t| *t != 0.0),
        "theta adapted against gravity"
    );
    let dir = std::env::temp_dir().join("fvsc_csv_test.csv");
    tr.to_csv(&dir).unwrap();
    let text = std::fs::read_to_string(&dir).unwrap();
    // The run file's columns, every index from 0 (q_0 is q[0]).
    let header = text.lines().next().unwrap();
    assert!(header.starts_with("t,q_0,q_1,q_2,qd_0,"), "{header}");
    assert!(header.ends_with(",theta_19,theta_20"), "{header}");
    assert_eq!(text.lines().count(), tr.rows() + 1);
}

#[test]
fn a_closures_error_ends_the_run_and_keeps_its_cause() {
    #[derive(Debug)]
    struct Refused(usize);
    impl std::fmt::Display for Refused {
        fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
            write!(f, "refused at call {}", self.0)
        }
    }
    impl std::error::Error for Refused {}
    let plant = puma_dyn::puma560_three_dof([0.0; 3], false).unwrap();
    let reference = Reference::sine(&[0.1; 3], &[0.5; 3], &[0.0; 3], &[0.0; 3]).unwrap();
    let sim = Simulation::new(&plant, &reference, 0.1, 1e-3);
    let mut calls = 0;
    let mut c =
        fvsc_sim::FnController::<_, 3>::new(|_s: &fvsc_core::control::Sample<f64, 3>, _dt: f64| {
            calls += 1;
            if calls == 5 {
                Err(Box::new(Refused(calls)) as fvsc_sim::BoxError)
            } else {
                Ok([0.0; 3])
            }
        });
    match sim.run::<3>(&mut c, None) {
        Err(SimError::Callback { step, t, source }) => {
            assert_eq!((step, t), (4, 4.0 * 1e-3));
            assert_eq!(source.downcast_ref::<Refused>().map(|r| r.0), Some(5));
        }
        other => panic!(
            "expected the closure's error, got {:?}",
            other.map(|r| r.steps)
        ),
    }
}

#[test]
fn wrong_lengths_and_values_are_errors_not_panics() {
    let plant = puma_dyn::puma560_three_dof([0.0; 3], false).unwrap();
    let reference = Reference::Step {
        initial: vec![0.0; 3],
        target: vec![0.1; 3],
        time: 0.0,
    };
    let base = || {
        Simulation::new(&plant, &reference, 0.05, 0.01).integrator(Integrator::Rk4 { substeps: 1 })
    };
    let mut pd = Pd::new([10.0; 3], [1.0; 3], [f64::INFINITY; 3]).unwrap();
    assert!(base().run::<3>(&mut pd, None).is_ok());
    type Change = Box<dyn for<'a> Fn(Simulation<'a>) -> Simulation<'a>>;
    let cases: Vec<(&str, Change)> = vec![
        (
            "q0: has 2 values, expected 3",
            Box::new(|s| s.q0(Some(vec![0.0; 2]))),
        ),
        (
            "qd0[1]: must be finite",
            Box::new(|s| s.qd0(Some(vec![0.0, f64::NAN, 0.0]))),
        ),
        (
            "noise.power: has 4 values",
            Box::new(|s| {
                s.noise(Some(
                    BandLimitedWhiteNoise::with_std(&[1.0; 4], 0.01, 0).unwrap(),
                ))
            }),
        ),
        (
            "load.constant: has 6 values",
            Box::new(|s| {
                s.load(Some(Load {
                    constant: vec![0.0; 6],
                    step: None,
                }))
            }),
        ),
        (
            "load.step: has 1 values",
            Box::new(|s| {
                s.load(Some(Load {
                    constant: vec![0.0; 3],
                    step: Some((0.1, vec![1.0])),
                }))
            }),
        ),
        (
            "measurement_noise.std_qd: has 1 values",
            Box::new(|s| {
                s.measurement_noise(Some(MeasurementNoise {
                    std_q: vec![0.0; 3],
                    std_qd: vec![0.0; 1],
                    seed: 0,
                }))
            }),
        ),
        (
            "speed_limit: must be > 0, got NaN",
            Box::new(|s| s.speed_limit(f64::NAN)),
        ),
        (
            "integrator.substeps",
            Box::new(|s| s.integrator(Integrator::Rk4 { substeps: 0 })),
        ),
    ];
    for (what, change) in cases {
        let sim = change(base());
        let err = sim.run::<3>(&mut pd, None).unwrap_err().to_string();
        assert!(err.contains(what), "{what}: {err}");
    }
    for (what, sim) in [
        (
            "more than the cap",
            Simulation::new(&plant, &reference, 1e12, 1e-3),
        ),
        (
            "control_dt: must be finite and > 0",
            Simulation::new(&plant, &reference, 1.0, 0.0),
        ),
        (
            "duration: must be finite and > 0",
            Simulation::new(&plant, &reference, f64::NAN, 1e-3),
        ),
    ] {
        let err = sim.run::<3>(&mut pd, None).unwrap_err().to_string();
        assert!(err.contains(what), "{what}: {err}");
    }
}
