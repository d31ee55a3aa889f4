//! The realistic loop (`fvsc_sim::hardware`), element by element against closed-form
//! responses, then composed as Simulink composes the blocks, then in the paper's cases.
//!
//! The plant of the element tests is one revolute joint about a vertical axis (no gravity
//! torque, no friction): `I q̈ = τ`, so positions under a held torque are polynomials that RK4
//! integrates exactly (up to rounding).
// The platform's libm as an independent oracle and for test signals (clippy.toml forbids it in
// the crates, whose results must be the same bits on every machine).
#![allow(clippy::disallowed_methods)]

use std::cell::RefCell;

use fvsc_core::control::Sample;
use fvsc_sim::hardware::{low_pass_pole, quantize, rate_limit, HardwareSpec};
use fvsc_sim::scenario::REAL_CASES;
use fvsc_sim::{
    BoxError, FnController, Hardware, Integrator, PerJoint, Record, Reference, ScenarioSpec,
    SimError, Simulation,
};
use puma_dyn::nalgebra::{Matrix3, Vector3};
use puma_dyn::{Actuator, Inertia, JointKind, JointLimits, JointSpec, Model, ModelBuilder, Se3};

const I: f64 = 2.0; // kg m², about the joint axis
const T: f64 = 1e-3; // control period (s)

fn turntable() -> Model {
    let mut b = ModelBuilder::new("turntable");
    b.add_joint(JointSpec {
        name: "j".into(),
        parent: None,
        placement: Se3::identity(),
        kind: JointKind::Revolute,
        axis: Vector3::z(),
        inertia: Inertia::from_com(1.0, Vector3::zeros(), Matrix3::from_diagonal_element(I)),
        body_name: "l".into(),
        limits: JointLimits::default(),
        actuator: Actuator::default(),
    })
    .unwrap();
    b.build()
}

fn hold() -> Reference {
    Reference::Step {
        initial: vec![0.0],
        target: vec![0.0],
        time: 0.0,
    }
}

/// Runs `torque(k, sample)` open loop for `steps` periods; returns the true `q, q̇` at every
/// instant and the samples the controller saw.
fn open_loop(
    hw: Option<Hardware>,
    steps: usize,
    qd0: f64,
    substeps: usize,
    torque: impl Fn(usize, &Sample<f64, 1>) -> f64,
) -> (Vec<f64>, Vec<f64>, Vec<Sample<f64, 1>>) {
    let plant = turntable();
    let reference = hold();
    let seen = RefCell::new(Vec::new());
    let sim = Simulation::new(&plant, &reference, steps as f64 * T, T)
        .integrator(Integrator::Rk4 { substeps })
        .q0(Some(vec![0.0]))
        .qd0(Some(vec![qd0]))
        .hardware(hw);
    let mut c = FnController::<_, 1>::new(|s: &Sample<f64, 1>, _dt: f64| {
        let k = seen.borrow().len();
        seen.borrow_mut().push(*s);
        Ok::<_, BoxError>([torque(k, s)])
    });
    let run = sim.run::<1>(&mut c, None).unwrap();
    (run.trace.q.clone(), run.trace.qd.clone(), seen.into_inner())
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * (1.0 + b.abs())
}

#[test]
fn the_quantizer_is_a_staircase_of_the_encoder_quantum() {
    // Simulink's Quantizer: Δ round(u/Δ), half away from zero.
    assert_eq!(quantize(0.24, 0.1), 0.2);
    assert_eq!(quantize(0.25, 0.1), 0.30000000000000004);
    assert_eq!(quantize(-0.25, 0.1), -0.30000000000000004);
    assert_eq!(quantize(-0.04, 0.1), -0.0);
    // Through the loop: under a constant torque q = τ t²/(2I), seen as its staircase.
    let counts = 2000.0;
    let hw = HardwareSpec {
        encoder_counts: Some(PerJoint::One(counts)),
        ..Default::default()
    }
    .build(1, "")
    .unwrap();
    let delta = std::f64::consts::TAU / counts;
    let (q, qd, seen) = open_loop(Some(hw), 400, 0.0, 1, |_, _| 1.0);
    let mut levels = 0;
    for k in 0..seen.len() {
        let exact = 1.0 * (k as f64 * T).powi(2) / (2.0 * I);
        assert!(close(q[k], exact, 1e-12), "k {k}: {} vs {exact}", q[k]);
        assert_eq!(seen[k].q[0], quantize(q[k], delta), "k {k}");
        let steps = seen[k].q[0] / delta;
        assert!((steps - steps.round()).abs() < 1e-9, "not on the staircase");
        assert!((seen[k].q[0] - q[k]).abs() <= delta / 2.0 + 1e-15);
        // Without a velocity estimate the laws get the true q̇.
        assert_eq!(seen[k].qd[0], qd[k]);
        if k > 0 && seen[k].q[0] != seen[k - 1].q[0] {
            levels += 1;
        }
    }
    // q(0.4 s) = 0.04 rad = 12.7 quanta: the staircase climbs a dozen steps.
    assert_eq!(levels, 13);
}

#[test]
fn the_velocity_estimate_is_the_filtered_backward_difference() {
    // At constant speed c: raw difference = c from the second sample on, so the first-order
    // low-pass gives v_k = c (1 − a^k), a = exp(−2π f_c T).
    let c = 0.7;
    let fc = 50.0;
    let hw = HardwareSpec {
        velocity_cutoff_hz: Some(fc),
        ..Default::default()
    }
    .build(1, "")
    .unwrap();
    let (_, _, seen) = open_loop(Some(hw), 200, c, 1, |_, _| 0.0);
    let a = low_pass_pole(fc, T);
    assert!(close(a, (-std::f64::consts::TAU * 0.05).exp(), 1e-15));
    for (k, s) in seen.iter().enumerate() {
        let v = c * (1.0 - a.powi(k as i32));
        assert!((s.qd[0] - v).abs() < 1e-11, "k {k}: {} vs {v}", s.qd[0]);
    }
    // The estimate never reads the true q̇ (0.7 from the start).
    assert_eq!(seen[0].qd[0], 0.0);
}

#[test]
fn a_delay_shifts_the_applied_torque_by_whole_periods() {
    let f = |k: usize| (0.37 * k as f64).sin() + 0.5;
    for d in [1usize, 3] {
        let hw = HardwareSpec {
            delay: d,
            ..Default::default()
        }
        .build(1, "")
        .unwrap();
        let (q_delayed, qd_delayed, _) = open_loop(Some(hw), 300, 0.0, 2, |k, _| f(k));
        // The same plant under the torque sequence shifted by hand (Unit Delay: 0 first).
        let (q_shifted, qd_shifted, _) =
            open_loop(None, 300, 0.0, 2, |k, _| if k < d { 0.0 } else { f(k - d) });
        assert_eq!(q_delayed, q_shifted, "delay {d}");
        assert_eq!(qd_delayed, qd_shifted, "delay {d}");
        // And not the undelayed run.
        let (q_now, _, _) = open_loop(None, 300, 0.0, 2, |k, _| f(k));
        assert_ne!(q_delayed, q_now);
    }
}

#[test]
fn the_torque_loop_is_a_first_order_step_response() {
    // u = 1 from t = 0 through 1/(s/ω + 1): τ(t) = 1 − e^{−ωt}, so
    // q(t) = (t²/2 − t/ω + (1 − e^{−ωt})/ω²)/I.
    let fb = 40.0;
    let w = std::f64::consts::TAU * fb;
    let hw = HardwareSpec {
        actuator_bandwidth_hz: Some(PerJoint::One(fb)),
        ..Default::default()
    }
    .build(1, "")
    .unwrap();
    let (q, qd, _) = open_loop(Some(hw), 200, 0.0, 20, |_, _| 1.0);
    for (k, (q, qd)) in q.iter().zip(&qd).enumerate() {
        let t = k as f64 * T;
        let e = (-w * t).exp();
        let q_exact = (t * t / 2.0 - t / w + (1.0 - e) / (w * w)) / I;
        let qd_exact = (t - (1.0 - e) / w) / I;
        assert!((q - q_exact).abs() < 1e-12, "k {k}: {q} vs {q_exact}");
        assert!((qd - qd_exact).abs() < 1e-10, "k {k}: {qd} vs {qd_exact}");
    }
    // A torque loop too fast for the plant step is refused, naming the field.
    let hw = HardwareSpec {
        actuator_bandwidth_hz: Some(PerJoint::One(5000.0)),
        ..Default::default()
    }
    .build(1, "")
    .unwrap();
    let plant = turntable();
    let reference = hold();
    let sim = Simulation::new(&plant, &reference, 0.01, T)
        .integrator(Integrator::Rk4 { substeps: 2 })
        .hardware(Some(hw));
    let mut c = FnController::<_, 1>::new(|_: &Sample<f64, 1>, _: f64| Ok::<_, BoxError>([0.0]));
    match sim.run::<1>(&mut c, None) {
        Err(SimError::BadValue { path: what, .. }) => {
            assert!(what.contains("actuator_bandwidth_hz"), "{what}")
        }
        other => panic!("{:?}", other.map(|_| ())),
    }
}

/// `q` at each instant under the held torques `u` (`I q̈ = u_k` over period k), exactly.
fn double_integrator(u: &[f64]) -> Vec<f64> {
    let (mut q, mut v) = (0.0, 0.0);
    let mut out = vec![0.0];
    for &u in u {
        q += v * T + u * T * T / (2.0 * I);
        v += u * T / I;
        out.push(q);
    }
    out
}

#[test]
fn saturation_and_rate_limit_follow_simulink() {
    assert_eq!(rate_limit(0.0, 10.0, 1000.0, T), 1.0);
    assert_eq!(rate_limit(5.0, 4.5, 1000.0, T), 4.5);
    assert_eq!(rate_limit(5.0, -10.0, 1000.0, T), 4.0);
    // A step of 10 through a saturation at 4 then a 1000 N m/s rate limit: a ramp of 1 N m
    // per period from 0, flat at 4 — then the command flips to −10 and the ramp goes down at
    // once (the saturation comes first: nothing is wound up behind it).
    let hw = HardwareSpec {
        torque_limit: Some(PerJoint::One(4.0)),
        torque_rate_limit: Some(PerJoint::One(1000.0)),
        ..Default::default()
    }
    .build(1, "")
    .unwrap();
    let cmd = |k: usize| if k < 10 { 10.0 } else { -10.0 };
    let (q, _, _) = open_loop(Some(hw), 30, 0.0, 1, |k, _| cmd(k));
    let mut applied = Vec::new();
    let mut y: f64 = 0.0;
    for k in 0..30 {
        let u = cmd(k).clamp(-4.0, 4.0);
        y += (u - y).clamp(-1.0, 1.0);
        applied.push(y);
    }
    assert_eq!(
        &applied[..12],
        &[1.0, 2.0, 3.0, 4.0, 4.0, 4.0, 4.0, 4.0, 4.0, 4.0, 3.0, 2.0]
    );
    for (k, (a, b)) in q.iter().zip(double_integrator(&applied)).enumerate() {
        assert!((a - b).abs() < 1e-15, "k {k}: {a} vs {b}");
    }
}

#[test]
fn the_chain_composes_in_simulinks_order() {
    // Every element on: noise-free encoder, estimate, delay 2, saturation, rate limit, torque
    // loop. The law sees the quantized position and the estimate; the plant gets the delayed,
    // saturated, rate-limited command through the lag. Checked against the same chain
    // written out here at the instants, with the lag integrated in closed form.
    let (counts, fc, d, lim, rate, fb) = (4096.0, 80.0, 2usize, 3.0, 2000.0, 30.0);
    let hw = HardwareSpec {
        encoder_counts: Some(PerJoint::One(counts)),
        velocity_cutoff_hz: Some(fc),
        delay: d,
        actuator_bandwidth_hz: Some(PerJoint::One(fb)),
        torque_limit: Some(PerJoint::One(lim)),
        torque_rate_limit: Some(PerJoint::One(rate)),
    }
    .build(1, "")
    .unwrap();
    let law = |s: &Sample<f64, 1>| 400.0 * (0.05 - s.q[0]) - 30.0 * s.qd[0];
    let (q, qd, seen) = open_loop(Some(hw), 300, 0.0, 40, |_, s| law(s));
    let delta = std::f64::consts::TAU / counts;
    let a = low_pass_pole(fc, T);
    let w = std::f64::consts::TAU * fb;
    let (mut qm_prev, mut v, mut y, mut tau_a) = (0.0, 0.0, 0.0, 0.0);
    let mut queue = std::collections::VecDeque::from(vec![0.0; d]);
    let (mut qx, mut vx) = (0.0f64, 0.0f64);
    for k in 0..seen.len() {
        // The true state agrees with the closed-form integration so far.
        assert!((q[k] - qx).abs() < 1e-9, "k {k}: q {} vs {qx}", q[k]);
        assert!((qd[k] - vx).abs() < 1e-7, "k {k}: qd {} vs {vx}", qd[k]);
        let qm = quantize(q[k], delta);
        if k == 0 {
            qm_prev = qm;
        }
        v = a * v + (1.0 - a) * (qm - qm_prev) / T;
        qm_prev = qm;
        assert_eq!(seen[k].q[0], qm, "k {k}");
        assert!((seen[k].qd[0] - v).abs() < 1e-9, "k {k}");
        queue.push_back(law(&seen[k]));
        let u = queue.pop_front().unwrap().clamp(-lim, lim);
        y += (u - y).clamp(-rate * T, rate * T);
        // Over the period the lag goes τ(s) = y + (τ0 − y) e^{−ωs}; integrate I q̈ = τ.
        let c = tau_a - y;
        let e = (-w * T).exp();
        qx += vx * T + (y * T * T / 2.0 + c * (T / w - (1.0 - e) / (w * w))) / I;
        vx += (y * T + c * (1.0 - e) / w) / I;
        tau_a = y + c * e;
    }
}

#[test]
fn an_empty_hardware_table_is_the_ideal_loop_bit_for_bit() {
    let mut spec = ScenarioSpec::paper();
    spec.cases.get_mut("paper_fig_noise").unwrap().hardware = Some(HardwareSpec::default());
    let with = spec.build().unwrap();
    let ideal = ScenarioSpec::paper().build().unwrap();
    for ctl in ["pd", "pd_fvsc"] {
        let a = with
            .run("paper_fig_noise", ctl, 0, None, Record::All, None)
            .unwrap();
        let b = ideal
            .run("paper_fig_noise", ctl, 0, None, Record::All, None)
            .unwrap();
        assert_eq!(a.trace.q, b.trace.q);
        assert_eq!(a.metrics, b.metrics);
    }
}

#[test]
fn the_realistic_cases_run_and_lanes_give_the_one_run_bits() {
    let scenario = ScenarioSpec::paper().build().unwrap();
    for case in REAL_CASES {
        let c = scenario.case(case).unwrap();
        let hw = c.hardware.as_ref().expect("a realistic case has hardware");
        assert!(hw.encoder_counts.is_some() && hw.velocity_cutoff_hz.is_some());
        assert_eq!(hw.delay, 1);
        let mut jobs = Vec::new();
        let mut alone = Vec::new();
        for ctl in ["pd", "pd_fvsc", "pd_smc"] {
            jobs.push(
                scenario
                    .prepared(case, ctl, 0, None, Record::MetricsOnly, None)
                    .unwrap(),
            );
            alone.push(
                scenario
                    .run(case, ctl, 0, None, Record::MetricsOnly, None)
                    .unwrap(),
            );
        }
        let all = fvsc_sim::dyn_law::simulate_all_on(&mut jobs, Some(puma_dyn::Isa::Portable));
        for (a, b) in all.into_iter().zip(alone) {
            assert_eq!(a.unwrap().metrics, b.metrics, "{case}");
        }
    }
    // The same loop without the torque lag shares lanes and keeps the one-run bits.
    let mut spec = ScenarioSpec::paper();
    for c in spec.cases.values_mut() {
        if let Some(h) = c.hardware.as_mut() {
            h.actuator_bandwidth_hz = None;
        }
    }
    let scenario = spec.build().unwrap();
    let mut jobs: Vec<_> = ["pd", "pd_fvsc", "pd_fvsc_serial"]
        .iter()
        .map(|ctl| {
            scenario
                .prepared("paper_fig_real", ctl, 0, None, Record::All, None)
                .unwrap()
        })
        .collect();
    let all = fvsc_sim::dyn_law::simulate_all_on(&mut jobs, Some(puma_dyn::Isa::Portable));
    for (ctl, a) in ["pd", "pd_fvsc", "pd_fvsc_serial"].iter().zip(all) {
        let b = scenario
            .run("paper_fig_real", ctl, 0, None, Record::All, None)
            .unwrap();
        let a = a.unwrap();
        assert_eq!(a.trace.q, b.trace.q, "{ctl}");
        assert_eq!(a.metrics, b.metrics, "{ctl}");
    }
}

#[test]
fn bad_hardware_is_a_typed_error_naming_the_field() {
    let bad = |toml: &str| -> String {
        let text = format!("{}\n[cases.bad.hardware]\n{toml}\n", fvsc_sim::PAPER_TOML);
        match ScenarioSpec::from_toml(&text).and_then(|s| s.build().map(|_| ())) {
            Err(e) => e.to_string(),
            Ok(()) => panic!("{toml} accepted"),
        }
    };
    assert!(bad("encoder_counts = 0.0").contains("cases.bad.hardware.encoder_counts"));
    assert!(bad("encoder_counts = [1.0, 2.0]").contains("encoder_counts"));
    assert!(bad("velocity_cutoff_hz = -1.0").contains("velocity_cutoff_hz"));
    assert!(bad("delay = 100000").contains("delay"));
    assert!(bad("torque_rate_limit = inf").contains("torque_rate_limit"));
    assert!(bad("actuator_bandwidth_hz = 2000.0").contains("actuator_bandwidth_hz"));
    assert!(bad("encoder = 3").contains("encoder"));
}

#[test]
fn settled_metrics_cover_the_window_after_the_transient() {
    let scenario = ScenarioSpec::paper().build().unwrap();
    let transient = scenario.spec.metrics.transient;
    for case in ["paper_fig", "paper_fig_noise_real"] {
        let r = scenario
            .run(case, "pd_fvsc", 0, None, Record::All, None)
            .unwrap();
        let n = 3;
        let skip = (transient / r.control_dt).round() as usize;
        let rows = r.trace.rows();
        for j in 0..n {
            let e: Vec<f64> = (skip..rows).map(|k| r.trace.error[k * n + j]).collect();
            let rms = (e.iter().map(|e| e * e).sum::<f64>() / e.len() as f64).sqrt();
            let m = &r.metrics[j];
            assert!(close(m.rms_error_settled, rms, 1e-12), "{case} {j}");
            let tau: Vec<f64> = (skip..rows).map(|k| r.trace.tau[k * n + j]).collect();
            let tv: f64 = tau.windows(2).map(|w| (w[1] - w[0]).abs()).sum();
            let chat = tv / (r.control_dt * (tau.len() - 1) as f64);
            assert!(close(m.chattering_settled, chat, 1e-12), "{case} {j}");
            // The whole-run values include the start-up.
            let all: Vec<f64> = (0..rows).map(|k| r.trace.error[k * n + j]).collect();
            let rms_all = (all.iter().map(|e| e * e).sum::<f64>() / all.len() as f64).sqrt();
            assert!(close(m.rms_error, rms_all, 1e-12));
        }
    }
}
