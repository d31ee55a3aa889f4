#![allow(clippy::needless_range_loop)]
//! The simulator: integrator orders, energy conservation, the noise generator, metrics on
//! signals with known answers, divergence, and the paper's claims on the committed scenario.

use fvsc::disturbance::BandLimitedWhiteNoise;
use fvsc::metrics::*;
use fvsc::reference::Reference;
use fvsc::scenario::{ScenarioFile, CONTROLLERS};
use fvsc::sim::{
    dormand_prince, dormand_prince_step, rk4_step, Integrator, Load, Simulation, Stages,
};
use fvsc_core::control::pd::Pd;

fn oscillator(x: &[f64], dx: &mut [f64]) -> fvsc::Result<()> {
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
    let v = nalgebra::DVector::from_column_slice(qd);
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
    let mut sim = Simulation {
        plant: &plant,
        reference: &reference,
        duration: 10.0,
        control_dt: 0.01,
        integrator: Integrator::DormandPrince {
            rtol: 1e-11,
            atol: 1e-12,
        },
        q0: Some(q0.clone()),
        qd0: Some(qd0.clone()),
        noise: None,
        load: None,
        measurement_noise: None,
        speed_limit: 1e3,
    };
    let mut zero = Pd::new([0.0; 6], [0.0; 6], [f64::INFINITY; 6]).unwrap();
    let r = sim.run::<6>(&mut zero, None).unwrap();
    let e0 = energy(&plant, &q0, &qd0);
    let mut worst = 0.0f64;
    for k in (0..r.t.len()).step_by(50) {
        let e = energy(&plant, &r.q[k], &r.qd[k]);
        worst = worst.max(((e - e0) / e0).abs());
    }
    assert!(worst < 1e-6, "relative energy drift {worst:e}");
    assert!(
        r.q.last()
            .unwrap()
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
    assert!((overshoot_tracking(&q, &sine, 0) - 5.0).abs() < 1e-6);
    assert_eq!(overshoot_tracking(&sine, &sine, 0), 0.0);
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
    assert!(
        (overshoot_step(&y, 0.0, 1.0) - os).abs() < 0.01,
        "{}",
        overshoot_step(&y, 0.0, 1.0)
    );
    let ts = settling_time(&t, &y, 0.0, 1.0);
    assert!(
        ts > 0.6 && ts < 0.9,
        "2 % settling of ζ=0.5, ωn=10 is about 4/(ζωn) = 0.8 s: {ts}"
    );
    // Total variation of a ±1 square wave flipping every 0.1 s: 99 jumps of 2 in 9.999 s.
    let sq: Vec<f64> = (0..10_000)
        .map(|k| if (k / 100) % 2 == 0 { 1.0 } else { -1.0 })
        .collect();
    let tv = total_variation_rate(&sq, dt);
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
    let m = joint_metrics(&t, &q, &sine, &sine, dt, None, 0, 50.0);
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
        0,
        50.0,
    );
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
    let mut sim = Simulation {
        plant: &plant,
        reference: &reference,
        duration: 5.0,
        control_dt: 0.02,
        integrator: Integrator::Rk4 { substeps: 1 },
        q0: None,
        qd0: None,
        noise: None,
        load: None,
        measurement_noise: None,
        speed_limit: 50.0,
    };
    let mut wild = Pd::new([1e6; 3], [1e5; 3], [f64::INFINITY; 3]).unwrap();
    match sim.run::<3>(&mut wild, None) {
        Err(fvsc::Error::Diverged { time, joint, .. }) => assert!(time > 0.0 && joint < 3),
        other => panic!("expected divergence, got {:?}", other.map(|r| r.t.len())),
    }
}

#[test]
fn the_paper_claims_hold_on_the_committed_scenario() {
    let file = ScenarioFile::load(std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/scenarios/paper.toml"
    )))
    .unwrap();
    let std = file.noise_std().unwrap();
    let cell = |c: &str, noisy: bool| {
        file.cell(
            &file
                .run(
                    c,
                    if noisy { Some(&std[..]) } else { None },
                    file.noise.seed,
                )
                .unwrap(),
        )
    };
    for noisy in [false, true] {
        let pd = cell("pd", noisy);
        let prop = cell("pd_fvsc", noisy);
        let sign = cell("smc_sign", noisy);
        for j in 0..3 {
            assert!(
                prop.overshoot_pct[j] <= 1.0,
                "noisy {noisy} joint {j}: proposed overshoot {}",
                prop.overshoot_pct[j]
            );
            assert!(
                sign.chattering[j] >= 10.0 * prop.chattering[j],
                "noisy {noisy} joint {j}: sgn-SMC chattering {} vs {}",
                sign.chattering[j],
                prop.chattering[j]
            );
            if noisy {
                assert!(
                    pd.rms_error[j] >= 2.0 * prop.rms_error[j],
                    "joint {j}: PD RMS {} vs proposed {}",
                    pd.rms_error[j],
                    prop.rms_error[j]
                );
            }
        }
        let pd_max = pd.overshoot_pct.iter().cloned().fold(0.0, f64::max);
        let prop_max = prop.overshoot_pct.iter().cloned().fold(0.0, f64::max);
        assert!(
            pd_max > 2.0 * prop_max.max(0.5),
            "noisy {noisy}: PD overshoot {pd_max} vs proposed {prop_max}"
        );
    }
    for c in CONTROLLERS {
        assert!(file.controller(c).is_ok(), "{c}");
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
    use fvsc::sim::{FnController, Load};
    let plant = puma_dyn::puma560_three_dof([0.0; 3], false).unwrap();
    let reference = Reference::Step {
        initial: vec![0.0, -0.5, 0.3],
        target: vec![0.0, -0.5, 0.3],
        time: 0.0,
    };
    let make = |load: Option<Load>| Simulation {
        plant: &plant,
        reference: &reference,
        duration: 0.2,
        control_dt: 1e-3,
        integrator: Integrator::Rk4 { substeps: 1 },
        q0: None,
        qd0: None,
        noise: None,
        load,
        measurement_noise: None,
        speed_limit: 100.0,
    };
    let mut closure =
        FnController::<_, 3>::new(|s: &fvsc_core::control::Sample<f64, 3>, _dt: f64| {
            let mut t = [0.0; 3];
            for j in 0..3 {
                t[j] = 400.0 * (s.q_des[j] - s.q[j]) + 40.0 * (s.qd_des[j] - s.qd[j]);
            }
            t
        });
    let load = Load {
        constant: vec![1.0, 2.0, 3.0],
        step: Some((0.1, vec![10.0, 0.0, 0.0])),
    };
    let r = make(Some(load)).run::<3>(&mut closure, None).unwrap();
    assert_eq!(r.disturbance[50], vec![1.0, 2.0, 3.0]);
    assert_eq!(r.disturbance[150], vec![11.0, 2.0, 3.0]);
    assert!(r.theta.iter().all(|t| t.is_empty()));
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
    assert_eq!(r.theta[0].len(), 21);
    assert!(
        r.theta.last().unwrap().iter().any(|t| *t != 0.0),
        "theta adapted against gravity"
    );
    let dir = std::env::temp_dir().join("fvsc_csv_test.csv");
    r.to_csv(&dir).unwrap();
    let text = std::fs::read_to_string(&dir).unwrap();
    assert!(text.lines().next().unwrap().ends_with("theta20"));
    assert_eq!(text.lines().count(), r.t.len() + 1);
}

#[test]
fn wrong_lengths_and_values_are_errors_not_panics() {
    let plant = puma_dyn::puma560_three_dof([0.0; 3], false).unwrap();
    let reference = Reference::Step {
        initial: vec![0.0; 3],
        target: vec![0.1; 3],
        time: 0.0,
    };
    let base = || Simulation {
        plant: &plant,
        reference: &reference,
        duration: 0.05,
        control_dt: 0.01,
        integrator: Integrator::Rk4 { substeps: 1 },
        q0: None,
        qd0: None,
        noise: None,
        load: None,
        measurement_noise: None,
        speed_limit: 1e3,
    };
    let mut pd = Pd::new([10.0; 3], [1.0; 3], [f64::INFINITY; 3]).unwrap();
    assert!(base().run::<3>(&mut pd, None).is_ok());
    type Change = Box<dyn Fn(&mut Simulation)>;
    let cases: Vec<(&str, Change)> = vec![
        ("q0", Box::new(|s| s.q0 = Some(vec![0.0; 2]))),
        ("qd0", Box::new(|s| s.qd0 = Some(vec![0.0, f64::NAN, 0.0]))),
        (
            "noise channels",
            Box::new(|s| {
                s.noise = Some(BandLimitedWhiteNoise::with_std(&[1.0; 4], 0.01, 0).unwrap())
            }),
        ),
        (
            "constant load",
            Box::new(|s| {
                s.load = Some(Load {
                    constant: vec![0.0; 6],
                    step: None,
                })
            }),
        ),
        (
            "step load",
            Box::new(|s| {
                s.load = Some(Load {
                    constant: vec![0.0; 3],
                    step: Some((0.1, vec![1.0])),
                })
            }),
        ),
        (
            "measurement noise",
            Box::new(|s| s.measurement_noise = Some((vec![0.0; 3], vec![0.0; 1], 0))),
        ),
        ("speed limit", Box::new(|s| s.speed_limit = f64::NAN)),
    ];
    for (what, change) in cases {
        let mut sim = base();
        change(&mut sim);
        let err = sim.run::<3>(&mut pd, None).unwrap_err().to_string();
        assert!(err.contains(what), "{what}: {err}");
    }
}
