//! The paper's claims on the committed scenario (`scenarios/paper.toml`), asserted as they
//! are measured (README, "The paper's experiment"), the stiffness sweep, and the scenario's
//! gains against their stated rule.

use fvsc_sim::reproduce::Options;
use fvsc_sim::scenario::{PAPER_CONTROLLERS, PD, PROPOSED};
use fvsc_sim::{reproduce, ScenarioSpec};

#[test]
fn the_paper_claims_on_the_committed_scenario() {
    let spec = ScenarioSpec::paper();
    let report = reproduce(&spec, &Options::default()).unwrap();
    for case in ["paper_fig", "paper_fig_noise", "paper_fig_noise_power"] {
        let cells = &report.scenarios[case].cells;
        let (pd, prop, sign) = (&cells[PD], &cells[PROPOSED], &cells["pd_smc"]);
        let noisy = case != "paper_fig";
        for j in 0..3 {
            let (p, q, s) = (&pd.joints[j], &prop.joints[j], &sign.joints[j]);
            // Holds: the proposed controller overshoots by at most 1 %, crest and trough.
            let (crest, trough) = (
                q.crest_overshoot_pct.unwrap(),
                q.trough_overshoot_pct.unwrap(),
            );
            assert!(
                crest <= 1.0 && trough <= 1.0,
                "{case} joint {j}: proposed {crest} / {trough}"
            );
            // Holds: PD x SMC's sgn(S) chatters, the proposed law does not.
            let ratio = if noisy { 5.0 } else { 10.0 };
            assert!(
                s.chattering >= ratio * q.chattering,
                "{case} joint {j}: PD x SMC chattering {} vs {}",
                s.chattering,
                q.chattering
            );
            // Holds: the proposed controller tracks several times better than PD.
            assert!(
                p.rms_error >= 3.0 * q.rms_error,
                "{case} joint {j}: PD RMS {} vs proposed {}",
                p.rms_error,
                q.rms_error
            );
            // Does not hold: PD does not overshoot the crests (the paper: 8 %, 22 % under
            // noise); with Kp = lambda Kv it lags, and its crest overshoot stays under 1 %.
            let pc = p.crest_overshoot_pct.unwrap();
            assert!(pc < 1.0, "{case} joint {j}: PD crest {pc}");
        }
        // Where PD's error is: joint 2 sags below the troughs (gravity), a positive bias.
        let p = &pd.joints[1];
        assert!(p.crest_overshoot_pct.unwrap() < 0.05, "{case}: {p:?}");
        assert!(p.trough_overshoot_pct.unwrap() > 1.5, "{case}: {p:?}");
        assert!(p.bias > 0.005, "{case}: {p:?}");
    }
    // Sec. III's regulation: the proposed controller reaches the set-point without overshoot
    // beyond 1 % and without the PD's gravity offset on joint 2.
    for case in ["regulation", "regulation_noise"] {
        let cells = &report.scenarios[case].cells;
        for j in 0..3 {
            let q = &cells[PROPOSED].joints[j];
            assert!(q.overshoot_pct <= 1.0, "{case} joint {j}: {q:?}");
            assert!(q.settling_time.unwrap() < 1.0, "{case} joint {j}: {q:?}");
            assert!(q.steady_state_error.abs() < 1e-3, "{case} joint {j}: {q:?}");
        }
        let p = &cells[PD].joints[1];
        assert!(p.steady_state_error > 5e-3, "{case}: PD {p:?}");
    }
    assert_eq!(
        spec.controllers
            .keys()
            .map(|k| k.as_str())
            .collect::<Vec<_>>(),
        PAPER_CONTROLLERS
    );
}

#[test]
fn the_papers_8_and_22_percent_look_like_the_sag_of_a_softer_pd() {
    // The PD-stiffness sweep: natural frequency x1, x1/2, x1/4 at damping ratio 1.
    let spec = fvsc_sim::reproduce::stiffness_sweep(
        &ScenarioSpec::paper(),
        &[PD, PROPOSED],
        &fvsc_sim::scenario::STIFFNESS_CASES,
    )
    .unwrap();
    let report = reproduce(&spec, &Options::default()).unwrap();
    for case in fvsc_sim::scenario::STIFFNESS_CASES {
        let cells = &report.scenarios[case].cells;
        let trough = |name: &str| cells[name].joints[1].trough_overshoot_pct.unwrap();
        let crest = |name: &str, j: usize| cells[name].joints[j].crest_overshoot_pct.unwrap();
        // A PD at half and a quarter of the natural frequency sags ~8 % and ~27 % below the
        // troughs on joint 2, while its crest overshoot stays small on every joint.
        assert!((5.0..12.0).contains(&trough("pd_half_w")), "{case}");
        assert!((18.0..35.0).contains(&trough("pd_quarter_w")), "{case}");
        for name in ["pd", "pd_half_w", "pd_quarter_w"] {
            for j in 0..3 {
                assert!(crest(name, j) < 1.5, "{case} {name} joint {j}");
            }
        }
        // The proposed compensator removes most of the sag at every stiffness.
        for (p, q) in [
            ("pd_half_w", "pd_fvsc_half_w"),
            ("pd_quarter_w", "pd_fvsc_quarter_w"),
        ] {
            assert!(
                trough(q) < 0.5 * trough(p),
                "{case}: {q} {} vs {p} {}",
                trough(q),
                trough(p)
            );
        }
    }
}

#[test]
fn the_paper_scenario_gains_follow_their_stated_rule() {
    // Kp = M_jj w^2, Kv = 2 M_jj w (w = 30 rad/s, damping ratio 1, M at q = 0 of the plant,
    // armature included), lambda = w / 2, and gamma = Kp for the laws adapting on S.
    let spec = ScenarioSpec::paper();
    let s = spec.build().unwrap();
    let mut data = puma_dyn::Data::new(&s.plant);
    let m = puma_dyn::crba(&s.plant, &mut data, &[0.0; 3]).unwrap();
    let w = 30.0;
    let close = |a: f64, b: f64| (a - b).abs() <= 5e-4 * b.abs() + 0.01;
    for (name, law) in &spec.controllers {
        if name == "computed_torque" {
            continue;
        }
        for j in 0..3 {
            if let Some(kp) = &law.kp {
                assert!(
                    close(kp.resolve(3, "").unwrap()[j], m[(j, j)] * w * w),
                    "{name} kp[{j}]"
                );
            }
            if let Some(kv) = &law.kv {
                assert!(
                    close(kv.resolve(3, "").unwrap()[j], 2.0 * m[(j, j)] * w),
                    "{name} kv[{j}]"
                );
            }
            if let Some(l) = &law.lambda {
                assert_eq!(l.resolve(3, "").unwrap()[j], w / 2.0, "{name} lambda");
            }
            if let (Some(g), Some(kp), false) = (
                &law.gamma,
                &law.kp,
                law.structure == Some(fvsc_core::control::pd_fvsc::Structure::Serial),
            ) {
                let g = g.resolve(3, "").unwrap()[j];
                assert!(
                    g == 0.0 || g == kp.resolve(3, "").unwrap()[j],
                    "{name} gamma"
                );
            }
        }
    }
}
