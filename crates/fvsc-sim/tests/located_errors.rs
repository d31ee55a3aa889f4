//! Errors in spec files point at the file, line and column of the offending key or value, and
//! name what would have been right.

use std::path::{Path, PathBuf};

use fvsc_sim::{ScenarioSpec, SimError, StudySpec, PAPER_TOML};

/// A fresh folder for this test's files.
fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("fvsc-located-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The 1-based line of the first line of `text` that contains `needle`.
fn line_of(text: &str, needle: &str) -> usize {
    text.lines().position(|l| l.contains(needle)).unwrap() + 1
}

fn at(e: &SimError) -> (Option<&str>, usize, usize) {
    match e {
        SimError::At {
            file, line, column, ..
        } => (file.as_deref(), *line, *column),
        other => panic!("not located: {other}"),
    }
}

#[test]
fn a_key_typo_in_a_scenario_file_is_reported_at_its_line_with_the_law_s_own_fields() {
    let d = dir("scenario");
    let text = PAPER_TOML.replacen("kv =", "kvv =", 1);
    let n = line_of(&text, "kvv =");
    let path = d.join("typo.toml");
    std::fs::write(&path, &text).unwrap();
    let e = ScenarioSpec::load(&path).unwrap_err();
    let file = path.display().to_string();
    assert_eq!(at(&e), (Some(file.as_str()), n, 1));
    assert_eq!(
        e.to_string(),
        format!(
            "{file}:{n}:1: controllers.pd.kvv: unknown field `kvv`: law pd takes `kp`, `kv`, \
             `torque_limit`"
        )
    );
}

#[test]
fn syntax_and_type_errors_carry_the_line_and_column_too() {
    let d = dir("syntax");
    let path = d.join("syntax.toml");
    std::fs::write(&path, "duration = 1.0\ncontrol_dt = 0.001\n[plant\n").unwrap();
    let e = ScenarioSpec::load(&path).unwrap_err();
    assert_eq!(at(&e).1, 3, "{e}");
    assert!(e.to_string().contains("invalid table header"), "{e}");
    assert!(!e.to_string().contains('\n'), "one line: {e:?}");

    let text = PAPER_TOML.replacen("control_dt = 0.001", "control_dt = \"fast\"", 1);
    let n = line_of(&text, "control_dt = \"fast\"");
    let e = ScenarioSpec::from_toml(&text).unwrap_err();
    assert_eq!(at(&e), (None, n, 14), "{e}");
    assert!(
        e.located()
            .to_string()
            .starts_with("control_dt: invalid type: string \"fast\""),
        "{e}"
    );
}

#[test]
fn a_key_typo_in_a_study_file_and_in_its_base_scenario_name_both_files() {
    let d = dir("study");
    let study = "# a study\nbase = \"paper\"\nruns = 2\nseed = 1\n\n[[factors]]\npath = \"plant.payload.mass\"\ndistributon = \"uniform\"\n";
    let path = d.join("study.toml");
    std::fs::write(&path, study).unwrap();
    let e = StudySpec::load(&path).unwrap_err();
    assert_eq!(
        at(&e),
        (Some(path.display().to_string().as_str()), 8, 1),
        "{e}"
    );
    assert!(e.to_string().contains("factors[0].distributon"), "{e}");

    // The base scenario's own typo: its file and line, inside the study's error.
    let base = PAPER_TOML.replacen("duration =", "durration =", 1);
    let n = line_of(&base, "durration =");
    std::fs::write(d.join("base.toml"), &base).unwrap();
    std::fs::write(&path, "runs = 1\nbase = \"base.toml\"\n").unwrap();
    let e = StudySpec::load(&path).unwrap_err().to_string();
    let base_file = d.join("base.toml").display().to_string();
    assert!(e.starts_with(&format!("{}:2:8:", path.display())), "{e}");
    assert!(e.contains(&format!("{base_file}:{n}:1: durration")), "{e}");
}

#[test]
fn an_unknown_law_field_before_the_law_is_named_lists_every_law_s_fields() {
    let e = fvsc_sim::spec::from_toml::<fvsc_sim::LawSpec>("kpp = 1\nlaw = \"pd\"\n")
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("line 1, column 1: kpp: unknown field `kpp`: not a parameter of any law"),
        "{e}"
    );
    assert!(e.contains("`estimator_phi`"), "{e}");
}

#[test]
fn lists_of_different_lengths_name_the_wrong_one_when_the_arm_is_known() {
    // 3 joints: the 2-value kp is the wrong one, not the 3-value kv.
    let text = PAPER_TOML.replacen("kp = [3565.0, 4011.0, 844.8]", "kp = [3565.0, 4011.0]", 1);
    assert_ne!(text, PAPER_TOML);
    let e = ScenarioSpec::from_toml(&text)
        .unwrap()
        .build()
        .err()
        .unwrap();
    assert!(
        e.to_string()
            .starts_with("controllers.pd.kp: has 2 values, expected 3"),
        "{e}"
    );
}

#[test]
fn unknown_cases_and_controllers_list_the_ones_there_are() {
    let s = ScenarioSpec::paper().build().unwrap();
    let e = s
        .run("nope", "pd", 0, None, fvsc_sim::Record::MetricsOnly, None)
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("cases: no case named \"nope\" (the scenario has \"paper_fig\", "),
        "{e}"
    );
    let e = s
        .run(
            "paper_fig",
            "pid",
            0,
            None,
            fvsc_sim::Record::MetricsOnly,
            None,
        )
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("no controller named \"pid\" (the scenario has \"pd\", "),
        "{e}"
    );
}

#[test]
fn a_missing_file_is_an_io_error_naming_it() {
    let e = ScenarioSpec::load(Path::new("/nonexistent/fvsc.toml")).unwrap_err();
    assert!(matches!(e, SimError::Io { .. }), "{e}");
    assert!(e.to_string().starts_with("/nonexistent/fvsc.toml: "), "{e}");
}
