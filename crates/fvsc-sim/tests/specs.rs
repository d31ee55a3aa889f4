//! Specifications and recorders: one law factory (TOML, JSON and typed specs build the same
//! law), errors that name the field path, the recorders keep the full trace's metrics, and the
//! nominal-model glue.

use fvsc_core::control::{Controller, Sample};
use fvsc_sim::law::LawKind;
use fvsc_sim::reproduce::Options;
use fvsc_sim::scenario::{PAPER_CASES, PAPER_CONTROLLERS};
use fvsc_sim::{
    reproduce, LawSpec, NominalModel, PerJoint, Record, ScenarioSpec, SimError, PAPER_TOML,
};

fn lcg(state: &mut u64) -> f64 {
    *state = state
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    (*state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
}

#[test]
fn every_law_built_from_toml_and_from_json_steps_bit_identically() {
    let spec = ScenarioSpec::paper();
    let model = puma_dyn::puma560_three_dof([0.0; 3], false).unwrap();
    let toml_doc: toml::Table = PAPER_TOML.parse().unwrap();
    for name in PAPER_CONTROLLERS {
        let from_toml = &spec.controllers[name];
        // The same table through another format (what a Python dict or a JSON file gives).
        let json = serde_json::to_string(&toml_doc["controllers"][name]).unwrap();
        let from_json: LawSpec = fvsc_sim::spec::from_json(&json).unwrap();
        let normalised: LawSpec = fvsc_sim::spec::from_json(
            &serde_json::to_string(&from_toml.normalised("").unwrap()).unwrap(),
        )
        .unwrap();
        let mut laws = [from_toml, &from_json, &normalised].map(|s| s.build::<3>("").unwrap());
        let mut terms = [0, 1, 2].map(|_| NominalModel::<3>::new(model.clone()).unwrap());
        let mut seed = 11u64;
        for k in 0..1000 {
            let mut v = || std::array::from_fn::<f64, 3, _>(|_| lcg(&mut seed));
            let s = Sample {
                q: v(),
                qd: v(),
                q_des: v(),
                qd_des: v(),
                qdd_des: v(),
            };
            let taus: Vec<[f64; 3]> = laws
                .iter_mut()
                .zip(terms.iter_mut())
                .map(|(l, m)| l.step(&s, 1e-3, Some(m)).unwrap().torque)
                .collect();
            assert_eq!(taus[0], taus[1], "{name} step {k}: TOML vs JSON");
            assert_eq!(taus[0], taus[2], "{name} step {k}: TOML vs normalised");
        }
    }
}

#[test]
fn spec_errors_name_the_field_path() {
    let cases = [
        (
            r#"law = "pd_fvsc"
kp = 1.0
kv = 1.0
lambda = 15.0
gamma = [4000.0, 8000.0, -1.0]"#,
            "gamma[2]: must be finite and >= 0, got -1",
        ),
        ("law = \"pd\"\nkp = 1.0", "kv: law pd needs this parameter"),
        (
            "law = \"pd\"\nkp = 1.0\nkv = 1.0\ngamma = 2.0",
            "gamma: not a parameter of law pd",
        ),
        ("law = \"pid\"\nkp = 1.0", "law: unknown variant `pid`"),
        (
            "law = \"pd\"\nkp = \"stiff\"\nkv = 1.0",
            "kp: invalid type: string \"stiff\", expected a number or a list of numbers",
        ),
        (
            "law = \"pd\"\nkp = [1.0, 2.0]\nkv = [1.0, 2.0, 3.0]",
            "kp has 2 values but controllers.x.kv has 3",
        ),
        (
            "law = \"sliding_mode\"\nlambda = 1.0\nk = 1.0\nswitching = \"sigmoid\"",
            "switching: unknown variant `sigmoid`",
        ),
        (
            "law = \"pd_fvsc\"\nkp = 1.0\nkv = 1.0\nlambda = 1.0\ngamma = 1.0\nn_terms = 4",
            "n_terms: must be one of 3, 5, 7, 9, 11, got 4",
        ),
        (
            "law = \"pd\"\nkp = 1.0\nkv = 1.0\ntorque_limit = 0.0",
            "torque_limit: must be > 0, got 0",
        ),
    ];
    for (text, want) in cases {
        let err = fvsc_sim::spec::from_toml::<LawSpec>(text)
            .and_then(|s| s.normalised("controllers.x.").map(|_| ()))
            .map_err(|e| e.within("").to_string());
        let err = err.expect_err(text);
        assert!(err.contains(want), "{text:?}: {err}");
    }
    // Inside a scenario: the full path.
    let bad = PAPER_TOML.replace(
        "gamma = [3565.0, 4011.0, 844.8]\nestimator_phi = 0.3\nn_terms = 7",
        "gamma = [3565.0, 4011.0, -1.0]\nestimator_phi = 0.3\nn_terms = 7",
    );
    assert_ne!(bad, PAPER_TOML);
    let err = ScenarioSpec::from_toml(&bad)
        .unwrap()
        .build()
        .err()
        .unwrap()
        .to_string();
    assert_eq!(
        err,
        "controllers.pd_fvsc.gamma[2]: must be finite and >= 0, got -1"
    );
    let bad = PAPER_TOML.replace("duration = 10.0", "duration = \"long\"");
    let err = ScenarioSpec::from_toml(&bad).err().unwrap();
    assert!(
        err.located()
            .to_string()
            .starts_with("duration: invalid type: string"),
        "{err}"
    );
    // Where it is: the value on line 19, column 12 of paper.toml.
    assert!(
        err.to_string().starts_with("line 19, column 12: duration"),
        "{err}"
    );
    let bad = PAPER_TOML.replace("calibrate_with = \"pd\"", "calibrate_with = \"pid\"");
    let err = ScenarioSpec::from_toml(&bad)
        .unwrap()
        .build()
        .err()
        .unwrap()
        .to_string();
    assert!(
        err.contains("cases.paper_fig_noise.noise.calibrate_with: no controller named \"pid\""),
        "{err}"
    );
    let bad = PAPER_TOML.replace("joint6 = 0.0", "joint9 = 0.0");
    assert!(matches!(
        ScenarioSpec::from_toml(&bad).unwrap().build(),
        Err(SimError::Dynamics { .. })
    ));
}

#[test]
fn typed_specs_equal_the_file() {
    let spec = ScenarioSpec::paper();
    let mut pd = LawSpec::new(LawKind::Pd);
    pd.kp = Some(PerJoint::Each(vec![3565.0, 4011.0, 844.8]));
    pd.kv = Some(PerJoint::Each(vec![237.67, 267.4, 56.32]));
    pd.torque_limit = Some(PerJoint::Each(vec![300.0, 400.0, 200.0]));
    assert_eq!(
        pd.normalised("").unwrap(),
        spec.controllers["pd"].normalised("").unwrap()
    );
    assert_eq!(spec.case_names(), PAPER_CASES);
}

#[test]
fn metrics_only_and_decimated_runs_keep_the_full_trace_metrics() {
    let mut spec = ScenarioSpec::paper();
    spec.duration = 3.0;
    let s = spec.build().unwrap();
    for case in PAPER_CASES {
        let std = s.noise_std(case, "pd", None).unwrap();
        for name in PAPER_CONTROLLERS {
            let run = |r| s.run(case, name, 0, std.as_deref(), r, None).unwrap();
            let (all, every, none) = (
                run(Record::All),
                run(Record::Every(7)),
                run(Record::MetricsOnly),
            );
            assert_eq!(all.trace.rows(), 3001);
            assert_eq!(every.trace.rows(), 3000 / 7 + 1);
            assert!(none.trace.is_empty() && none.steps == 3001);
            // The online metrics of the full run equal the metrics computed from its trace.
            let tr = &all.trace;
            for j in 0..3 {
                let offline = fvsc_sim::metrics::joint_metrics(
                    &tr.t,
                    &tr.column(&tr.q, j),
                    &tr.column(&tr.q_des, j),
                    &tr.column(&tr.tau, j),
                    all.control_dt,
                    s.reference_of(case).step_targets().map(|t| t[j]),
                    &spec.metrics,
                )
                .unwrap();
                assert_eq!(offline, all.metrics[j], "{case} {name} joint {j}");
                for other in [&every, &none] {
                    let m = &other.metrics[j];
                    assert_eq!(m.high_frequency_share, None);
                    let mut want = all.metrics[j].clone();
                    want.high_frequency_share = None;
                    assert_eq!(*m, want, "{case} {name} joint {j}");
                }
            }
        }
    }
}

#[test]
fn reproduce_keeps_the_traces_asked_for_and_reports_seed_statistics() {
    let mut spec = ScenarioSpec::paper();
    spec.duration = 1.0;
    let report = reproduce(
        &spec,
        &Options {
            seeds: 3,
            traces: vec![("paper_fig".into(), "pd".into())],
            ..Options::default()
        },
    )
    .unwrap();
    assert_eq!(report.traces.len(), 1);
    assert_eq!(report.traces[0].2.trace.rows(), 1001);
    let study = &report.seed_studies["paper_fig_noise"];
    assert_eq!(study.cells["pd"].len(), 3);
    // Seed 0 of the study is the table's run.
    assert_eq!(
        study.cells["pd"][0],
        report.scenarios["paper_fig_noise"].cells["pd"]
    );
    assert_ne!(study.cells["pd"][1], study.cells["pd"][0]);
    let text = report.to_string();
    for metric in [
        "rms_error",
        "crest_overshoot_pct",
        "trough_overshoot_pct",
        "bias",
        "chattering",
        "peak_torque",
    ] {
        assert!(
            text.contains(&format!(
                "paper_fig_noise over 3 seeds: {metric} mean ± std, per joint"
            )),
            "{metric}"
        );
    }
    // The full-trace-only share is not in a metrics-only study.
    assert!(!text.contains("high_frequency_share"));
    assert!(!text.ends_with('\n'));
}

#[test]
fn controller_model_serves_the_control_laws_and_keeps_the_dynamics_error() {
    use fvsc_core::control::pd::ComputedTorque;
    use fvsc_core::control::ModelTerms;
    let model = puma_dyn::puma560_three_dof([0.0; 3], true).unwrap();
    assert!(NominalModel::<6>::new(model.clone()).is_err());
    let mut terms = NominalModel::<3>::new(model.clone()).unwrap();
    let mut ct = ComputedTorque::new([0.0; 3], [0.0; 3], [f64::INFINITY; 3]).unwrap();
    let s = Sample {
        q: [0.1, -0.5, 0.3],
        qd: [0.2, 0.1, -0.3],
        q_des: [0.1, -0.5, 0.3],
        qd_des: [0.2, 0.1, -0.3],
        qdd_des: [1.0, -2.0, 0.5],
    };
    // With zero gains and zero error, computed torque is inverse dynamics of the reference.
    let tau = ct.step(&s, 1e-3, Some(&mut terms)).unwrap().torque;
    let mut data = puma_dyn::Data::new(&model);
    let want = puma_dyn::rnea(&model, &mut data, &s.q, &s.qd, &s.qdd_des).unwrap();
    for j in 0..3 {
        assert!((tau[j] - want[j]).abs() < 1e-12, "{tau:?} vs {want}");
    }
    // A failed model term keeps puma-dyn's error for the simulator to report.
    let mut g = [0.0; 3];
    assert!(terms
        .nonlinear_effects(&[0.0; 3], &[1e200; 3], &mut g)
        .is_err());
    assert!(matches!(
        terms.take_error(),
        Some(puma_dyn::Error::NonFinite { .. })
    ));
    assert!(terms.take_error().is_none());
}
