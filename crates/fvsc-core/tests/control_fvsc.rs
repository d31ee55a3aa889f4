//! The adaptive fuzzy estimator and the PD + fuzzy VSC compensator: hand-worked steps and
//! closed loops on small plants written here.
// The platform's libm as an independent oracle and for test signals (clippy.toml forbids it in
// the crates, whose results must be the same bits on every machine).
#![allow(clippy::disallowed_methods)]
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    clippy::indexing_slicing
)]

use fvsc_core::control::adaptive::{AdaptationLaw, AdaptiveFuzzy};
use fvsc_core::control::pd_fvsc::{PdFvsc, Structure};
use fvsc_core::control::sliding::{SlidingMode, Surface, Switching};
use fvsc_core::control::{Controller, ModelTerms, Sample};
use fvsc_core::Result;

const INF: f64 = f64::INFINITY;
const THETA0: [f64; 7] = [-3.0, -2.0, -1.0, 0.0, 1.0, 2.0, 3.0];

fn one(q: f64, qd: f64) -> Sample<f64, 1> {
    Sample {
        q: [q],
        qd: [qd],
        q_des: [0.0],
        qd_des: [0.0],
        qdd_des: [0.0],
    }
}

#[test]
fn additive_step_by_hand() {
    let est =
        AdaptiveFuzzy::<f64, 1, 7>::new([1.0], [2.0], [THETA0], AdaptationLaw::projected(10.0))
            .unwrap();
    let mut c = PdFvsc::new(
        [100.0],
        [10.0],
        [5.0],
        [0.0],
        [1.0],
        [INF],
        Structure::Additive,
        est,
    )
    .unwrap();
    // e = -q = 0.1, ė = -q̇ = 0.05, S = 0.05 + 5*0.1 = 0.55 -> ζ = 0.35 PS + 0.65 PM.
    let t = *c.step(&one(-0.1, -0.05), 0.01, None).unwrap();
    assert!((c.sliding_variable()[0] - 0.55).abs() < 1e-12);
    assert!((t.pd[0] - 10.5).abs() < 1e-12);
    assert!((t.switching[0] - 1.65).abs() < 1e-12, "{}", t.switching[0]);
    assert!((t.torque[0] - 12.15).abs() < 1e-12);
    let th = c.estimator().theta()[0];
    assert!((th[4] - (1.0 + 0.01 * 2.0 * 0.55 * 0.35)).abs() < 1e-12);
    assert!((th[5] - (2.0 + 0.01 * 2.0 * 0.55 * 0.65)).abs() < 1e-12);
    assert_eq!(th[3], 0.0);
    c.reset();
    assert_eq!(c.estimator().theta()[0], THETA0);
}

#[test]
fn serial_step_by_hand() {
    let est =
        AdaptiveFuzzy::<f64, 1, 7>::new([1.0], [2.0], [[1.0; 7]], AdaptationLaw::projected(10.0))
            .unwrap();
    let c = PdFvsc::new(
        [100.0],
        [10.0],
        [5.0],
        [4.0],
        [1.0],
        [INF],
        Structure::Serial,
        est,
    )
    .unwrap();
    // The serial law adds τ_eq by default: without model terms it refuses to step.
    assert!(c.clone().step(&one(-0.1, -0.05), 0.01, None).is_err());
    let mut c = c.with_equivalent(false);
    let t = *c.step(&one(-0.1, -0.05), 0.01, None).unwrap();
    assert!((t.pd[0] - 10.5).abs() < 1e-12, "f̂ = 1 starts as plain PD");
    assert!((t.switching[0] - 4.0 * 0.55).abs() < 1e-12);
    assert_eq!(t.model[0], 0.0, "model-free");
    let th = c.estimator().theta()[0];
    assert!((th[5] - (1.0 + 0.01 * 2.0 * 0.55 * 10.5 * 0.65)).abs() < 1e-12);
    // sgn switching: no boundary layer, K whatever |S|.
    let mut c = c.with_switching(Switching::Sign);
    c.reset();
    let t = *c.step(&one(-0.1, -0.05), 0.01, None).unwrap();
    assert!((t.switching[0] - 4.0).abs() < 1e-12);
}

#[test]
fn projection_dead_zone_and_leakage() {
    let mut p =
        AdaptiveFuzzy::<f64, 1, 7>::new([1.0], [1000.0], [[0.0; 7]], AdaptationLaw::projected(0.5))
            .unwrap();
    for _ in 0..100 {
        p.adapt(&[0.9], &[1.0], 0.01);
    }
    assert!(p.theta()[0].iter().all(|t| (-0.5..=0.5).contains(t)));
    assert_eq!(p.theta()[0][6], 0.5);
    let law = AdaptationLaw {
        projection: None,
        sigma: 0.0,
        dead_zone: 0.2,
    };
    let mut d = AdaptiveFuzzy::<f64, 1, 7>::new([1.0], [10.0], [[0.0; 7]], law).unwrap();
    d.adapt(&[0.1], &[1.0], 0.01);
    assert_eq!(d.theta()[0], [0.0; 7]);
    let law = AdaptationLaw {
        projection: None,
        sigma: 1.0,
        dead_zone: 0.0,
    };
    // σ-modification leaks toward θ(0) (here 1), not toward 0.
    let mut l = AdaptiveFuzzy::<f64, 1, 7>::new([1.0], [1.0], [[1.0; 7]], law).unwrap();
    l.adapt(&[0.0], &[1.0], 0.1);
    assert_eq!(l.theta()[0], [1.0; 7]);
    l.set_theta(&[[2.0; 7]]).unwrap();
    l.adapt(&[0.0], &[1.0], 0.1);
    assert!(
        l.theta()[0].iter().all(|t| (t - 1.9).abs() < 1e-12),
        "{:?}",
        l.theta()
    );
    assert!(AdaptiveFuzzy::<f64, 1, 7>::new(
        [1.0],
        [1.0],
        [[2.0; 7]],
        AdaptationLaw::projected(1.0)
    )
    .is_err());
}

/// 1-DOF arm `J q̈ = τ + d(t)`, semi-implicit Euler.
struct Arm {
    j: f64,
    q: f64,
    qd: f64,
}

impl Arm {
    fn step(&mut self, tau: f64, d: f64, dt: f64) {
        self.qd += dt * (tau + d) / self.j;
        self.q += dt * self.qd;
    }
}

/// Exact model terms of the 1-DOF arm (inertia only).
struct ArmModel(f64);
impl ModelTerms<f64, 1> for ArmModel {
    fn mass_matrix(&mut self, _: &[f64; 1], out: &mut [[f64; 1]; 1]) -> Result<()> {
        out[0][0] = self.0;
        Ok(())
    }
    fn nonlinear_effects(&mut self, _: &[f64; 1], _: &[f64; 1], out: &mut [f64; 1]) -> Result<()> {
        out[0] = 0.0;
        Ok(())
    }
    fn gravity(&mut self, _: &[f64; 1], out: &mut [f64; 1]) -> Result<()> {
        out[0] = 0.0;
        Ok(())
    }
}

#[test]
fn sliding_variable_reaches_the_boundary_layer_in_the_predicted_time() {
    // Eqs. 10–14: with τ = τ_eq + K sat(S/φ) and |d| ≤ D, outside the layer Ṡ·sgn(S) ≤ −(K − D)/J,
    // so |S| reaches φ within (|S(0)| − φ) / η, η = (K − D)/J.
    let (j, k, dmax, phi, lam) = (2.0, 10.0, 3.0, 0.05, 4.0);
    let mut smc = SlidingMode::new(
        [lam],
        [k],
        [phi],
        [INF],
        Surface::Pd,
        Switching::Saturation,
        true,
    )
    .unwrap();
    let mut arm = Arm { j, q: 1.0, qd: 0.0 };
    let dt = 1e-4;
    let s0 = (0.0 - arm.qd) + lam * (0.0 - arm.q);
    let bound = (s0.abs() - phi) / ((k - dmax) / j);
    let mut t = 0.0;
    let mut reached = None;
    while t < 3.0 * bound {
        let tau = smc
            .step(&one(arm.q, arm.qd), dt, Some(&mut ArmModel(j)))
            .unwrap()
            .torque[0];
        if reached.is_none() && smc.sliding_variable()[0].abs() <= phi {
            reached = Some(t);
        }
        arm.step(tau, dmax * (7.0 * t).sin(), dt);
        t += dt;
    }
    let reached = reached.expect("never reached the boundary layer");
    assert!(
        reached <= bound + 2.0 * dt,
        "reached at {reached}, predicted bound {bound}"
    );
    assert!(
        reached > 0.5 * bound,
        "suspiciously fast: {reached} vs {bound}"
    );
}

#[test]
fn lyapunov_function_is_non_increasing_outside_the_boundary_layer() {
    // J q̈ = τ + d with a constant unknown d: the ideal compensation is θ* = −d on every term
    // (Σζ = 1). With Kv = Jλ + Kp/λ, eq. 57's V = ½JS² + ϕᵀϕ/(2γ) has V̇ = −(Kp/λ)S² ≤ 0.
    let (j, lam, kp, d, gamma) = (1.0, 5.0, 50.0, 2.0, 20.0);
    let kv = j * lam + kp / lam;
    let est =
        AdaptiveFuzzy::<f64, 1, 7>::new([0.5], [gamma], [[0.0; 7]], AdaptationLaw::projected(10.0))
            .unwrap();
    let mut c = PdFvsc::new(
        [kp],
        [kv],
        [lam],
        [0.0],
        [1.0],
        [INF],
        Structure::Additive,
        est,
    )
    .unwrap();
    let mut arm = Arm {
        j,
        q: 0.4,
        qd: -0.3,
    };
    let dt = 1e-4;
    let theta_star = [[-d; 7]];
    let mut prev: Option<f64> = None;
    let mut checked = 0;
    for _ in 0..50_000 {
        let sample = one(arm.q, arm.qd);
        let s = (0.0 - arm.qd) + lam * (0.0 - arm.q);
        let v = 0.5 * j * s * s + c.estimator().parameter_energy(&theta_star);
        if let Some(p) = prev {
            if s.abs() > 1e-3 {
                assert!(
                    v <= p * (1.0 + 1e-6) + 1e-12,
                    "V rose from {p} to {v} at S = {s}"
                );
                checked += 1;
            }
        }
        prev = Some(v);
        let tau = c.step(&sample, dt, None).unwrap().torque[0];
        arm.step(tau, d, dt);
    }
    assert!(checked > 1000, "{checked}");
    assert!(arm.q.abs() < 1e-2, "did not converge: q = {}", arm.q);
}

fn noisy_run(law: AdaptationLaw<f64>, steps: usize) -> (f64, bool) {
    let est = AdaptiveFuzzy::<f64, 1, 7>::new([0.05], [200.0], [[0.0; 7]], law).unwrap();
    let mut c = PdFvsc::new(
        [20.0],
        [5.0],
        [4.0],
        [0.0],
        [1.0],
        [INF],
        Structure::Additive,
        est,
    )
    .unwrap();
    let mut arm = Arm {
        j: 1.0,
        q: 0.0,
        qd: 0.0,
    };
    let mut rng = 0x2545F4914F6CDD1Du64;
    let mut noise = || {
        rng ^= rng << 13;
        rng ^= rng >> 7;
        rng ^= rng << 17;
        ((rng >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    };
    let (lo, hi) = law.projection.unwrap_or((f64::NEG_INFINITY, f64::INFINITY));
    let mut inside = true;
    let mut worst = 0.0f64;
    for _ in 0..steps {
        let sample = one(arm.q + 0.01 * noise(), arm.qd + 0.1 * noise());
        let tau = c.step(&sample, 1e-3, None).unwrap().torque[0];
        arm.step(tau, 0.0, 1e-3);
        for t in c.estimator().theta()[0] {
            worst = worst.max(t.abs());
            inside &= (lo..=hi).contains(&t);
        }
    }
    (worst, inside)
}

#[test]
fn projection_holds_theta_in_bounds_where_the_pure_gradient_drifts() {
    let steps = 1_000_000;
    let (worst_projected, inside) = noisy_run(AdaptationLaw::projected(2.0), steps);
    assert!(inside && worst_projected <= 2.0, "{worst_projected}");
    let (worst_pure, _) = noisy_run(AdaptationLaw::pure_gradient(), steps);
    assert!(
        worst_pure > 2.0,
        "the pure gradient law should drift past the bound, reached {worst_pure}"
    );
    eprintln!("max |theta|: projected {worst_projected}, pure gradient {worst_pure}");
}

/// A 2-DOF arm under the additive PD + fuzzy VSC, in the scalar type `R`: rows are
/// `[q0, q1, e0, e1]` at 1 kHz over 10 s.
fn two_dof_loop<R: fvsc_core::Real>() -> Vec<[f64; 4]> {
    // Two decoupled-by-construction joints with cross-coupling torque, plant in the same type.
    let r = |x: f64| R::lit(x);
    let est = AdaptiveFuzzy::<R, 2, 7>::new(
        [r(0.5), r(0.5)],
        [r(5.0), r(5.0)],
        [[R::zero(); 7]; 2],
        AdaptationLaw::projected(r(20.0)),
    )
    .unwrap();
    let mut c = PdFvsc::new(
        [r(80.0), r(60.0)],
        [r(12.0), r(10.0)],
        [r(6.0), r(6.0)],
        [R::zero(); 2],
        [R::one(); 2],
        [r(200.0), r(200.0)],
        Structure::Additive,
        est,
    )
    .unwrap();
    let (mut q, mut qd) = ([R::zero(); 2], [R::zero(); 2]);
    let dt = r(1e-3);
    let mut out = Vec::new();
    for k in 0..10_000 {
        let t = r(k as f64 * 1e-3);
        let qdes = [r(0.5) * t.sin(), r(0.3) * (r(2.0) * t).cos()];
        let qddes = [r(0.5) * t.cos(), r(-0.6) * (r(2.0) * t).sin()];
        let qdddes = [r(-0.5) * t.sin(), r(-1.2) * (r(2.0) * t).cos()];
        let s = Sample {
            q,
            qd,
            q_des: qdes,
            qd_des: qddes,
            qdd_des: qdddes,
        };
        let tau = c.step(&s, dt, None).unwrap().torque;
        let acc = [
            (tau[0] - r(0.4) * qd[1] - r(3.0) * q[0].sin()) / r(1.5),
            (tau[1] + r(0.2) * qd[0] - r(1.0)) / r(0.8),
        ];
        for i in 0..2 {
            qd[i] = qd[i] + dt * acc[i];
            q[i] = q[i] + dt * qd[i];
        }
        out.push([
            q[0].to_f64_lossless(),
            q[1].to_f64_lossless(),
            (qdes[0] - q[0]).to_f64_lossless(),
            (qdes[1] - q[1]).to_f64_lossless(),
        ]);
    }
    out
}

#[test]
fn f32_and_f64_closed_loops_agree() {
    let a = two_dof_loop::<f64>();
    let b = two_dof_loop::<f32>();
    let scale = a
        .iter()
        .flat_map(|r| [r[0], r[1]])
        .fold(0.0f64, |m, x| m.max(x.abs()));
    let worst = a
        .iter()
        .zip(&b)
        .flat_map(|(x, y)| [(x[0] - y[0]).abs(), (x[1] - y[1]).abs()])
        .fold(0.0, f64::max);
    assert!(worst <= 1e-4 * scale, "worst {worst:e} vs scale {scale}");
}

#[test]
fn sparse_one_pass_update_equals_the_basis_function_form() {
    for law in [
        AdaptationLaw::projected(1.5),
        AdaptationLaw::pure_gradient(),
        AdaptationLaw {
            projection: Some((-1.0, 2.0)),
            sigma: 0.3,
            dead_zone: 0.01,
        },
    ] {
        let theta0 = [[0.3, -0.2, 0.1, 0.0, 0.5, -0.4, 0.2], [0.0; 7]];
        let mut fast =
            AdaptiveFuzzy::<f64, 2, 7>::new([0.5, 2.0], [3.0, 7.0], theta0, law).unwrap();
        let mut slow = fast;
        for k in 0..400 {
            let x = -1.3 + 0.0065 * k as f64;
            let s = [x, -2.5 * x];
            let r = [1.0, 0.5 + x];
            let want = slow.estimate(&s);
            slow.adapt(&s, &r, 0.01);
            let got = fast.estimate_and_adapt(&s, &r, 0.01).unwrap();
            for j in 0..2 {
                assert!(
                    (got[j] - want[j]).abs() < 1e-12,
                    "{law:?} estimate at {s:?}"
                );
                let z = slow.regressor(j, s[j]);
                assert!((z.iter().sum::<f64>() - 1.0).abs() < 1e-12);
                for (a, b) in fast.theta()[j].iter().zip(&slow.theta()[j]) {
                    assert!((a - b).abs() < 1e-12, "{law:?} theta at {s:?}: {a} vs {b}");
                }
            }
        }
    }
}

#[test]
fn two_dof_arm_tracks_under_a_bounded_disturbance() {
    let run = two_dof_loop::<f64>();
    let late = &run[5000..];
    let worst = late
        .iter()
        .flat_map(|r| [r[2].abs(), r[3].abs()])
        .fold(0.0, f64::max);
    let early = run[..200]
        .iter()
        .flat_map(|r| [r[2].abs(), r[3].abs()])
        .fold(0.0, f64::max);
    assert!(worst < 0.02, "tracking error after 5 s: {worst}");
    assert!(worst < early, "the error must shrink ({early} -> {worst})");
}

mod adaptive_sliding {
    use super::*;
    use fvsc_core::control::adaptive_sliding::AdaptiveFuzzySlidingMode;

    fn est(gamma: f64) -> AdaptiveFuzzy<f64, 1, 7> {
        AdaptiveFuzzy::new([0.5], [gamma], [THETA0], AdaptationLaw::projected(50.0)).unwrap()
    }

    #[test]
    fn model_free_form_equals_the_additive_compensator_without_pd() {
        let mut a = AdaptiveFuzzySlidingMode::new([5.0], [INF], est(3.0), false).unwrap();
        let mut p = PdFvsc::new(
            [0.0],
            [0.0],
            [5.0],
            [0.0],
            [1.0],
            [INF],
            Structure::Additive,
            est(3.0),
        )
        .unwrap();
        for k in 0..200 {
            let x = 0.3 * (k as f64 * 0.05).sin();
            let s = one(x, -0.5 * x);
            let ta = *a.step(&s, 1e-3, None).unwrap();
            let tp = *p.step(&s, 1e-3, None).unwrap();
            assert_eq!(ta.torque, tp.torque);
            assert_eq!(ta.switching, tp.switching);
        }
        assert_eq!(a.parameters(), p.parameters());
        a.reset();
        assert_eq!(a.estimator().theta()[0], THETA0);
    }

    #[test]
    fn equivalent_part_is_the_nominal_inverse_dynamics() {
        // J = 2: e = 0.1, ė = 0.05, q̈_d = 1 -> τ_eq = 2 (1 + 5·0.05) = 2.5.
        let mut a = AdaptiveFuzzySlidingMode::new([5.0], [INF], est(0.0), true).unwrap();
        let mut s = one(-0.1, -0.05);
        s.qdd_des = [1.0];
        let t = *a.step(&s, 1e-3, Some(&mut ArmModel(2.0))).unwrap();
        assert!((t.model[0] - 2.5).abs() < 1e-12, "{}", t.model[0]);
        assert_eq!(t.pd[0], 0.0);
        assert!((t.torque[0] - t.model[0] - t.switching[0]).abs() < 1e-12);
        assert!(a.step(&s, 1e-3, None).is_err(), "needs the model");
    }

    #[test]
    fn learns_an_unknown_constant_load_and_converges() {
        // J q̈ = τ + d, d unknown: the estimate must learn −d (plus its switching shape).
        let (j, d) = (1.5, 4.0);
        let e0 =
            AdaptiveFuzzy::new([0.2], [200.0], [[0.0; 7]], AdaptationLaw::projected(50.0)).unwrap();
        let mut c = AdaptiveFuzzySlidingMode::new([6.0], [INF], e0, true).unwrap();
        let mut arm = Arm { j, q: 0.3, qd: 0.0 };
        let dt = 1e-4;
        for _ in 0..100_000 {
            let tau = c
                .step(&one(arm.q, arm.qd), dt, Some(&mut ArmModel(j)))
                .unwrap()
                .torque[0];
            arm.step(tau, d, dt);
        }
        assert!(arm.q.abs() < 5e-3, "q = {}", arm.q);
        let k = c.estimator().estimate(&[0.0])[0];
        assert!((k + d).abs() < 0.5, "estimate at S = 0 is {k}, load {d}");
    }
}

/// The serial law `τ = K·sw(S) + f̂(S)·(Kp e + Kv ė)` with `Kp = λKv` on `J q̈ = τ + d`, regulating
/// to 0 under a disturbance of `d_first` for 10 s and `d_second` for the next 10 s; returns the
/// effective gain `f̂ = θᵀζ(S)` and θ at every millisecond.
fn serial_history(sigma: f64, d_first: f64, d_second: f64) -> (Vec<f64>, Vec<[f64; 7]>) {
    let (j, lam, kv) = (1.0, 5.0, 10.0);
    let law = AdaptationLaw {
        projection: Some((-10.0, 10.0)),
        sigma,
        dead_zone: 0.0,
    };
    let est = AdaptiveFuzzy::<f64, 1, 7>::new([1.0], [2.0], [[1.0; 7]], law).unwrap();
    let mut c = PdFvsc::new(
        [lam * kv],
        [kv],
        [lam],
        [0.0],
        [1.0],
        [INF],
        Structure::Serial,
        est,
    )
    .unwrap()
    .with_equivalent(false);
    let mut arm = Arm { j, q: 0.0, qd: 0.0 };
    let dt = 1e-3;
    let (mut gain, mut theta) = (Vec::with_capacity(20_000), Vec::with_capacity(20_000));
    for k in 0..20_000 {
        let d = if k < 10_000 { d_first } else { d_second };
        let tau = c.step(&one(arm.q, arm.qd), dt, None).unwrap().torque[0];
        gain.push(c.estimator().estimate(c.sliding_variable())[0]);
        theta.push(c.estimator().theta()[0]);
        arm.step(tau, d, dt);
    }
    (gain, theta)
}

#[test]
fn serial_adaptation_with_sigma_moves_both_ways_and_settles_where_the_disturbance_sets_it() {
    let (g, _) = serial_history(2.5, 5.0, 1.0);
    let (first, second) = (g[9_999], g[19_999]);
    // Up under the large disturbance, back down when it shrinks: θ moves both ways.
    assert!(first > 1.3, "{first}");
    assert!(second < first - 0.3, "{second} vs {first}");
    assert!(second > 1.0 - 1e-9, "{second}");
    // Settled (no drift over each phase's last 2 s) and well inside the bound of 10.
    for end in [9_999, 19_999] {
        let drift = (g[end] - g[end - 2_000]).abs();
        assert!(drift < 1e-3, "drift {drift} before step {end}");
        assert!(g[end] < 5.0);
    }
    // The settled value is set by the disturbance: the analytic equilibrium of
    // θ − 1 = Kv S²/σ with S = λd/(θ Kp) is θ ≈ 1.47 (d = 5) and ≈ 1.04 (d = 1).
    assert!((first - 1.466).abs() < 0.05, "{first}");
    assert!((second - 1.04).abs() < 0.03, "{second}");
    let (other, _) = serial_history(2.5, 2.0, 2.0);
    assert!(
        (other[19_999] - first).abs() > 0.2,
        "{} vs {first}",
        other[19_999]
    );
}

#[test]
fn serial_gradient_law_without_sigma_only_ratchets_up() {
    // With Kp = λKv, S·u_PD = Kv S² ≥ 0: the pure gradient law never decreases θ.
    let (_, theta) = serial_history(0.0, 5.0, 1.0);
    for w in theta.windows(2) {
        assert!(w[0].iter().zip(&w[1]).all(|(a, b)| b >= a), "{w:?}");
    }
    // It keeps growing while any error remains (toward the bound, however slowly) and ends
    // far above where the σ-modified law settles under the same disturbance (≈ 1.47).
    let peak = |row: &[f64; 7]| row.iter().fold(0.0f64, |m, t| m.max(*t));
    assert!(peak(&theta[19_999]) > peak(&theta[9_999]));
    assert!(peak(&theta[19_999]) > 3.0, "{:?}", theta[19_999]);
}

#[test]
fn eq54_fuzzy_parts_learn_an_unknown_position_and_velocity_dependent_load() {
    use fvsc_core::control::decomposed::FuzzyDecomposed;
    // J q̈ = τ − (3 sin q + 0.8 q̇): the load F¹(q, q̇) has to learn, tracking 0.5 sin(2π·0.2 t).
    let (j, lam, kv) = (1.0, 5.0, 10.0);
    let run = |gamma: f64| {
        let mut c = FuzzyDecomposed::<f64, 1>::new(
            [lam * kv],
            [kv],
            [lam],
            [gamma],
            [0.6, 0.7, 2.0, 2.0],
            100.0,
            0.0,
            [INF],
            false,
        )
        .unwrap();
        let mut arm = Arm { j, q: 0.0, qd: 0.0 };
        let (dt, w) = (1e-3, 2.0 * std::f64::consts::PI * 0.2);
        let mut sq = 0.0;
        for k in 0..30_000 {
            let t = k as f64 * dt;
            let s = Sample {
                q: [arm.q],
                qd: [arm.qd],
                q_des: [0.5 * (w * t).sin()],
                qd_des: [0.5 * w * (w * t).cos()],
                qdd_des: [-0.5 * w * w * (w * t).sin()],
            };
            let tau = c.step(&s, dt, None).unwrap().torque[0];
            if k >= 20_000 {
                sq += (s.q_des[0] - arm.q).powi(2);
            }
            arm.step(tau, -(3.0 * arm.q.sin() + 0.8 * arm.qd), dt);
        }
        // The state round-trips through save/load.
        let mut buf = vec![0.0; c.state_len()];
        c.save_state(&mut buf).unwrap();
        let mut d = c;
        d.reset();
        d.load_state(&buf).unwrap();
        assert_eq!(d.theta(), c.theta());
        (sq / 10_000.0).sqrt()
    };
    let (pd, fuzzy) = (run(0.0), run(50.0));
    assert!(fuzzy < pd / 3.0, "eq. 54 RMS {fuzzy} vs PD {pd}");
}
