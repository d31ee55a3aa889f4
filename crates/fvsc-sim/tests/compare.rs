//! The comparison format (`fvsc_sim::compare::CompareSpec`): defaults, the committed file, and
//! a typed error naming the field for every bad value.

use fvsc_sim::compare::{Budget, CompareSpec, Objective, Sampler};

fn spec(extra: &str) -> fvsc_sim::Result<CompareSpec> {
    let s = CompareSpec::from_toml(
        &format!("base = \"paper\"\ncontrollers = [\"pd\", \"pd_fvsc\"]\n{extra}"),
        None,
    )?;
    s.validate()?;
    Ok(s)
}

fn error(extra: &str) -> String {
    match spec(extra) {
        Err(e) => e.to_string(),
        Ok(_) => panic!("{extra:?} accepted"),
    }
}

#[test]
fn defaults_and_the_committed_file() {
    let s = spec("").unwrap();
    assert_eq!(s.case, "paper_fig_noise");
    assert_eq!((s.trials, s.seeds, s.held_out, s.seed), (200, 4, 4, 0));
    assert_eq!(s.sampler, Sampler::Tpe);
    assert_eq!(s.objective, Objective::One("rms_error".into()));
    assert!(s.budget.is_none() && s.constraints.is_none());
    let paths: Vec<_> = s.robustness.iter().map(|f| f.path.as_str()).collect();
    assert_eq!(
        paths,
        [
            "plant.payload.mass",
            "plant.mass_scale",
            "plant.friction_scale"
        ]
    );
    let s = spec(
        "budget = \"pd_fvsc\"\nobjective = [\"rms_error\", \"chattering\"]\nsampler = \"nsga2\"",
    )
    .unwrap();
    assert_eq!(s.budget, Some(Budget::Controller("pd_fvsc".into())));
    assert_eq!(s.objective.metrics(), ["rms_error", "chattering"]);
    let s = spec("budget = [1000.0, 2000.0, 500.0]").unwrap();
    assert!(matches!(s.budget, Some(Budget::Chattering(_))));
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
    let text = std::fs::read_to_string(dir.join("compare.toml")).unwrap();
    let file = CompareSpec::from_toml(&text, Some(&dir)).unwrap();
    file.validate().unwrap();
    assert_eq!(file.case, "paper_fig_noise_real");
    // The canonical JSON reads back to the same spec.
    let json = serde_json::to_string(&file).unwrap();
    assert_eq!(CompareSpec::from_json(&json).unwrap(), file);
}

#[test]
fn bad_values_name_their_field() {
    for (extra, field) in [
        ("case = \"nope\"", "case"),
        ("budget = \"nope\"", "budget"),
        ("budget = -1.0", "budget"),
        ("budget = [1.0, 2.0]", "budget"),
        ("objective = \"rms_eror\"", "objective[0]"),
        ("objective = []", "objective"),
        ("constraints = { crest = 1.0 }", "constraints.crest"),
        (
            "constraints = { chattering = nan }",
            "constraints.chattering",
        ),
        ("trials = 0", "trials"),
        ("seeds = 0", "seeds"),
        ("held_out = 100000", "held_out"),
        ("sampler = \"cmaes\"", "sampler"),
        ("trials = 1.5", "trials"),
        (
            "robustness = [{ path = \"controllers.pd.kp\", uniform = [1.0, 2.0] }]",
            "robustness[0].path",
        ),
        (
            "robustness = [{ path = \"plant.payload.mass\", uniform = [2.0, 1.0] }]",
            "robustness",
        ),
        ("colour = 3", "colour"),
    ] {
        let e = error(extra);
        assert!(e.contains(field), "{extra}: {e}");
    }
    let e = CompareSpec::from_toml("base = \"paper\"\ncontrollers = [\"pd\", \"nope\"]", None)
        .unwrap()
        .validate()
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("controllers[1]") && e.contains("\"pd_fvsc\""),
        "{e}"
    );
    let e = CompareSpec::from_toml("base = \"paper\"\ncontrollers = []", None)
        .unwrap()
        .validate()
        .unwrap_err()
        .to_string();
    assert!(e.contains("controllers"), "{e}");
}

#[test]
fn joint_inertia_is_the_mass_matrix_diagonal_at_the_start() {
    let spec = fvsc_sim::ScenarioSpec::paper();
    let m = fvsc_sim::compare::joint_inertia(&spec, "paper_fig").unwrap();
    // The scenario's PD rule: Kp = M_jj ω² with ω = 30 (paper.toml's comment gives M_jj).
    for (m, want) in m.iter().zip([3.961, 4.457, 0.939]) {
        assert!((m - want).abs() < 5e-4, "{m} vs {want}");
    }
}
