//! Control laws against values worked out by hand (each term's contribution and saturation).
// The platform's libm as an independent oracle and for test signals (clippy.toml forbids it in
// the crates, whose results must be the same bits on every machine).
#![allow(clippy::disallowed_methods)]
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    clippy::indexing_slicing
)]

use fvsc_core::control::pd::{ComputedTorque, Pd};
use fvsc_core::control::sliding::{SlidingMode, Surface, Switching};
use fvsc_core::control::{Controller, ModelTerms, Sample};
use fvsc_core::{Error, Result};

const INF: f64 = f64::INFINITY;

/// A 2-joint model with constant, hand-chosen terms.
struct Fixed;
impl ModelTerms<f64, 2> for Fixed {
    fn mass_matrix(&mut self, _: &[f64; 2], out: &mut [[f64; 2]; 2]) -> Result<()> {
        *out = [[2.0, 0.5], [0.5, 1.0]];
        Ok(())
    }
    fn nonlinear_effects(&mut self, _: &[f64; 2], qd: &[f64; 2], out: &mut [f64; 2]) -> Result<()> {
        *out = [3.0 + 0.1 * qd[0], -1.0];
        Ok(())
    }
    fn gravity(&mut self, _: &[f64; 2], out: &mut [f64; 2]) -> Result<()> {
        *out = [3.0, -1.0];
        Ok(())
    }
}

fn sample() -> Sample<f64, 2> {
    // e = q_d - q = (0.1, -0.2), ė = (0.5, 0.3)
    Sample {
        q: [0.9, 0.7],
        qd: [0.0, -0.1],
        q_des: [1.0, 0.5],
        qd_des: [0.5, 0.2],
        qdd_des: [1.0, -2.0],
    }
}

#[test]
fn pd_is_kp_e_plus_kv_edot() {
    let mut pd = Pd::new([100.0, 50.0], [10.0, 5.0], [INF, INF]).unwrap();
    let t = *pd.step(&sample(), 1e-3, None).unwrap();
    assert!((t.pd[0] - (100.0 * 0.1 + 10.0 * 0.5)).abs() < 1e-12);
    assert!((t.pd[1] - (50.0 * -0.2 + 5.0 * 0.3)).abs() < 1e-12);
    assert_eq!(t.torque, t.pd);
    assert!(!t.saturated);
    let mut sat = Pd::new([100.0, 50.0], [10.0, 5.0], [12.0, 5.0]).unwrap();
    let t = *sat.step(&sample(), 1e-3, None).unwrap();
    assert_eq!(t.torque, [12.0, -5.0]);
    assert!(t.saturated);
}

#[test]
fn pd_gravity_adds_the_model_gravity() {
    let mut pd = Pd::new([100.0, 50.0], [10.0, 5.0], [INF, INF])
        .unwrap()
        .with_gravity_compensation();
    assert!(matches!(
        pd.step(&sample(), 1e-3, None),
        Err(Error::NotReady { .. })
    ));
    let t = *pd.step(&sample(), 1e-3, Some(&mut Fixed)).unwrap();
    assert_eq!(t.model, [3.0, -1.0]);
    assert!((t.torque[0] - (15.0 + 3.0)).abs() < 1e-12);
    assert!((t.torque[1] - (-8.5 - 1.0)).abs() < 1e-12);
}

#[test]
fn computed_torque_by_hand() {
    let mut ct = ComputedTorque::new([25.0, 16.0], [10.0, 8.0], [INF, INF]).unwrap();
    let t = *ct.step(&sample(), 1e-3, Some(&mut Fixed)).unwrap();
    // fb = Kp e + Kv ė = (2.5 + 5, -3.2 + 2.4) = (7.5, -0.8)
    // pd = M fb = (2*7.5 + 0.5*-0.8, 0.5*7.5 + 1*-0.8) = (14.6, 2.95)
    // model = M q̈_d + N = (2*1 + 0.5*-2 + 3.0, 0.5*1 + 1*-2 - 1) = (4.0, -2.5)
    assert!(
        (t.pd[0] - 14.6).abs() < 1e-12 && (t.pd[1] - 2.95).abs() < 1e-12,
        "{:?}",
        t.pd
    );
    assert!(
        (t.model[0] - 4.0).abs() < 1e-12 && (t.model[1] + 2.5).abs() < 1e-12,
        "{:?}",
        t.model
    );
    assert!((t.torque[0] - 18.6).abs() < 1e-12 && (t.torque[1] - 0.45).abs() < 1e-12);
}

#[test]
fn sliding_mode_by_hand() {
    // S = ė + λe = (0.5 + 5*0.1, 0.3 + 5*-0.2) = (1.0, -0.7)
    let lam = [5.0, 5.0];
    let mut sign = SlidingMode::new(
        lam,
        [20.0, 10.0],
        [0.5, 0.5],
        [INF, INF],
        Surface::Pd,
        Switching::Sign,
        false,
    )
    .unwrap();
    let t = *sign.step(&sample(), 1e-3, None).unwrap();
    assert_eq!(t.switching, [20.0, -10.0]);
    assert_eq!(t.model, [0.0, 0.0]);
    assert!(
        (sign.sliding_variable()[0] - 1.0).abs() < 1e-12
            && (sign.sliding_variable()[1] + 0.7).abs() < 1e-12
    );
    let mut sat = SlidingMode::new(
        lam,
        [20.0, 10.0],
        [2.0, 2.0],
        [INF, INF],
        Surface::Pd,
        Switching::Saturation,
        false,
    )
    .unwrap();
    let t = *sat.step(&sample(), 1e-3, None).unwrap();
    assert!((t.switching[0] - 10.0).abs() < 1e-12 && (t.switching[1] + 3.5).abs() < 1e-12);
    let mut tanh = SlidingMode::new(
        lam,
        [20.0, 10.0],
        [2.0, 2.0],
        [INF, INF],
        Surface::Pd,
        Switching::Tanh,
        false,
    )
    .unwrap();
    let t = *tanh.step(&sample(), 1e-3, None).unwrap();
    assert!(
        (t.switching[0] - 20.0 * 0.5f64.tanh()).abs() < 1e-12
            && (t.switching[1] - 10.0 * (-0.35f64).tanh()).abs() < 1e-12
    );
    // Equivalent part: M (q̈_d + λ ė) + N = M (1 + 2.5, -2 + 1.5) + N
    //   = (2*3.5 + 0.5*-0.5 + 3.0, 0.5*3.5 - 0.5 - 1) = (9.75, 0.25)
    let mut eq = SlidingMode::new(
        lam,
        [20.0, 10.0],
        [0.5, 0.5],
        [INF, INF],
        Surface::Pd,
        Switching::Sign,
        true,
    )
    .unwrap();
    assert!(matches!(
        eq.step(&sample(), 1e-3, None),
        Err(Error::NotReady { .. })
    ));
    let t = *eq.step(&sample(), 1e-3, Some(&mut Fixed)).unwrap();
    assert!(
        (t.model[0] - 9.75).abs() < 1e-12 && (t.model[1] - 0.25).abs() < 1e-12,
        "{:?}",
        t.model
    );
}

#[test]
fn integral_surface_accumulates_and_resets() {
    let lam = [4.0, 4.0];
    let mut smc = SlidingMode::new(
        lam,
        [1.0, 1.0],
        [1.0, 1.0],
        [INF, INF],
        Surface::Integral,
        Switching::Saturation,
        false,
    )
    .unwrap();
    let dt = 0.01;
    for _ in 0..10 {
        smc.step(&sample(), dt, None).unwrap();
    }
    // ∫e = 10 dt e = 0.1 e; S = ė + λe + (λ/2)² ∫e = 0.5 + 0.4 + 4 * 0.01 = 0.94 for joint 0
    assert!(
        (smc.sliding_variable()[0] - 0.94).abs() < 1e-12,
        "{:?}",
        smc.sliding_variable()
    );
    smc.reset();
    smc.step(&sample(), dt, None).unwrap();
    assert!((smc.sliding_variable()[0] - (0.9 + 4.0 * 0.001)).abs() < 1e-12);
}

#[test]
fn bad_inputs_and_parameters_are_errors() {
    assert!(matches!(
        Pd::new([-1.0, 1.0], [1.0, 1.0], [INF, INF]),
        Err(Error::BadParameter { what: "kp", .. })
    ));
    assert!(matches!(
        Pd::new([1.0, 1.0], [f64::NAN, 1.0], [INF, INF]),
        Err(Error::BadParameter { what: "kv", .. })
    ));
    assert!(matches!(
        Pd::new([1.0, 1.0], [1.0, 1.0], [0.0, INF]),
        Err(Error::BadParameter {
            what: "torque limit",
            ..
        })
    ));
    assert!(matches!(
        SlidingMode::new(
            [1.0; 2],
            [1.0; 2],
            [0.0; 2],
            [INF; 2],
            Surface::Pd,
            Switching::Saturation,
            false
        ),
        Err(Error::BadParameter { what: "phi", .. })
    ));
    let mut pd = Pd::new([1.0, 1.0], [1.0, 1.0], [INF, INF]).unwrap();
    let mut s = sample();
    s.qd[1] = f64::NAN;
    assert!(matches!(
        pd.step(&s, 1e-3, None),
        Err(Error::NonFinite {
            what: "qd",
            index: 1,
            ..
        })
    ));
    assert!(matches!(
        pd.step(&sample(), 0.0, None),
        Err(Error::BadParameter { what: "dt", .. })
    ));
}

#[test]
fn fuzzy_sliding_mode_pushes_with_the_sign_of_s() {
    use fvsc_core::control::fuzzy_sliding::FuzzySlidingMode;
    use fvsc_core::fuzzy::OperatorSet;
    let mut f = FuzzySlidingMode::new(
        [5.0, 5.0],
        [10.0, 10.0],
        [1.0, 1.0],
        [10.0, 10.0],
        [INF, INF],
        OperatorSet::MaxMin,
        false,
    )
    .unwrap();
    // S = (1.0, -0.7), Ṡ = 0 on the first step: saturated positive / PM-ish negative.
    let t = *f.step(&sample(), 1e-3, None).unwrap();
    assert!(
        t.switching[0] > 5.0 && t.switching[1] < -3.0,
        "{:?}",
        t.switching
    );
    // S = 0 and Ṡ = 0 fire only Z -> Z: zero torque.
    let at_rest = Sample {
        q: [0.0; 2],
        qd: [0.0; 2],
        q_des: [0.0; 2],
        qd_des: [0.0; 2],
        qdd_des: [0.0; 2],
    };
    f.reset();
    let t = *f.step(&at_rest, 1e-3, None).unwrap();
    assert!(
        t.switching.iter().all(|x| x.abs() < 1e-12),
        "{:?}",
        t.switching
    );
    // With the model, the equivalent part is the SMC's.
    let mut g = FuzzySlidingMode::new(
        [5.0, 5.0],
        [10.0, 10.0],
        [1.0, 1.0],
        [10.0, 10.0],
        [INF, INF],
        OperatorSet::MaxMin,
        true,
    )
    .unwrap();
    let t = *g.step(&sample(), 1e-3, Some(&mut Fixed)).unwrap();
    assert!((t.model[0] - 9.75).abs() < 1e-12 && (t.model[1] - 0.25).abs() < 1e-12);
}
