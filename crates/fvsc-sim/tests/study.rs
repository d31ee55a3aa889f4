//! Studies: numbering, determinism under any split, failed runs as rows, errors with paths.

use fvsc_sim::study::{point_seed, run_study, StudySpec};

fn study(extra: &str) -> StudySpec {
    let text = format!(
        "base = \"paper\"\ncases = [\"paper_fig_noise\"]\ncontrollers = [\"pd\", \"pd_fvsc\"]\n\
         runs = 4\nseed = 9\nsampling = \"lhs\"\n{extra}"
    );
    let mut s = StudySpec::from_toml(&text, None).unwrap();
    s.scenario.duration = 0.5;
    s
}

#[test]
fn any_subset_of_runs_equals_the_same_rows_of_the_whole_study() {
    let s = study(
        "[[factors]]\npath = \"plant.payload.mass\"\nuniform = [0.0, 5.0]\n\
         [[factors]]\npath = \"plant.mass_scale\"\nvalues = [0.9, 1.1]\n",
    );
    assert_eq!(s.size(), (8, 16));
    let all = run_study(&s, None, None, None).unwrap();
    assert_eq!(
        all.iter().map(|r| r.run).collect::<Vec<_>>(),
        (0..16).collect::<Vec<_>>()
    );
    assert!(all
        .iter()
        .all(|r| r.error.is_none() && r.metrics.len() == 3));
    let some = run_study(&s, Some(&[13, 2, 7]), None, None).unwrap();
    for r in &some {
        assert_eq!(*r, all[r.run]);
    }
    assert_eq!(some.iter().map(|r| r.run).collect::<Vec<_>>(), [13, 2, 7]);
    // The grid is slowest-first, the sampled values a Latin hypercube over the 4 samples.
    let mass: Vec<f64> = (0..4)
        .map(|p| all[2 * p].values[0].as_f64().unwrap())
        .collect();
    let mut strata: Vec<usize> = mass.iter().map(|m| (m / 5.0 * 4.0) as usize).collect();
    strata.sort_unstable();
    assert_eq!(strata, [0, 1, 2, 3]);
    assert_eq!(all[0].values[1], 0.9);
    assert_eq!(all[8].values[1], 1.1);
    // Controllers of a point face the same noise; points differ.
    assert_eq!(all[0].seed_offset, all[1].seed_offset);
    assert_eq!(all[0].seed_offset, point_seed(9, 0));
    assert_ne!(all[0].seed_offset, all[2].seed_offset);
}

#[test]
fn a_run_that_fails_is_a_row_with_its_error() {
    let s = study("[[factors]]\npath = \"plant.mass_scale\"\nvalues = [1.0, -1.0]\n");
    let rows = run_study(&s, None, None, None).unwrap();
    assert_eq!(rows.len(), 16);
    for r in &rows {
        if r.point >= 4 {
            assert_eq!(
                r.error.as_deref(),
                Some("plant.mass_scale: must be finite and > 0, got -1")
            );
            assert!(r.metrics.is_empty());
        } else {
            assert!(r.error.is_none());
        }
    }
}

#[test]
fn invalid_studies_name_the_field() {
    let err = |extra: &str| {
        let text = format!("base = \"paper\"\n{extra}");
        StudySpec::from_toml(&text, None)
            .and_then(|s| s.validate())
            .unwrap_err()
            .to_string()
    };
    assert!(err("[[factors]]\npath = \"plant.wheels\"\nvalues = [1]\n").contains("plant"));
    assert_eq!(
        err("[[factors]]\npath = \"plant.mass_scale\"\nlog_uniform = [0.0, 1.0]\n"),
        "factors[0].log_uniform: needs lo > 0, got 0"
    );
    assert!(err("controllers = [\"pid\"]\n").contains("no controller named \"pid\""));
    assert!(err("runs = 0\n").starts_with("runs"));
    assert!(err(
        "[[factors]]\npath = \"plant.mass_scale\"\nvalues = [[1.0, 1.0, 1.0, 1.0, 1.0]]\n"
    )
    .contains("plant.mass_scale (one number, or one per link)"));
    assert!(err("runs = 100000000\n").contains("cap"));
    assert!(err(
        "[[factors]]\npath = \"plant.mass_scale\"\nvalues = [1.0]\nuniform = [0.0, 1.0]\n"
    )
    .contains("exactly one"));
}

#[test]
fn per_link_mass_scales_change_the_plant_only() {
    let mut s = study(
        "[[factors]]\npath = \"plant.mass_scale\"\n\
         values = [1.0, [1.0, 1.0, 1.5, 1.0, 1.0, 1.0], [1.0, 1.0, 1.0, 1.0, 1.0, 1.0]]\n",
    );
    s.cases = vec!["paper_fig".into()]; // noise-free: points differ only by their factors
    let rows = run_study(&s, None, None, None).unwrap();
    assert!(rows.iter().all(|r| r.error.is_none()));
    // Sample 0 of grid points 0, 1, 2 is runs 0, 8, 16 (4 samples × 2 controllers per point).
    let rms = |i: usize| rows[i].metrics[1].rms_error;
    assert_ne!(rms(0), rms(8), "a heavier link 3 changes the tracking");
    assert_eq!(rms(16), rms(0), "six ones equal one");
    // The nominal model the controllers get stays the unscaled rigid arm.
    let (_, spec) = s.point_spec(4).unwrap();
    let built = spec.build().unwrap();
    let unscaled = StudySpec::from_toml("base = \"paper\"\n", None)
        .unwrap()
        .scenario
        .build()
        .unwrap();
    assert_eq!(built.model.inertias(), unscaled.model.inertias());
    assert_ne!(built.plant.inertias(), unscaled.plant.inertias());
}

#[test]
fn a_study_can_keep_decimated_traces_with_the_same_metrics() {
    let plain = study("");
    let mut traced = plain.clone();
    traced.trace_every = Some(100);
    let (a, b) = (
        run_study(&plain, Some(&[0, 5]), None, None).unwrap(),
        run_study(&traced, Some(&[0, 5]), None, None).unwrap(),
    );
    for (x, y) in a.iter().zip(&b) {
        assert_eq!(x.metrics, y.metrics);
        assert!(x.trace.is_none());
        let t = y.trace.as_ref().unwrap();
        assert_eq!(t.rows(), 6); // 0.5 s at 1 kHz, every 100th instant
        assert_eq!(t.t[5], 0.5);
    }
    traced.trace_every = Some(0);
    assert!(traced
        .validate()
        .unwrap_err()
        .to_string()
        .starts_with("trace_every"));
}

#[test]
fn a_study_reads_its_base_typed_from_every_format() {
    // `base` names the built-in scenario or a file beside the study file.
    let dir = std::env::temp_dir().join(format!("fvsc-base-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let paper = StudySpec::from_toml("base = \"paper\"\n", None).unwrap();
    std::fs::write(dir.join("mine.toml"), fvsc_sim::scenario::PAPER_TOML).unwrap();
    let beside = StudySpec::from_toml("base = \"mine.toml\"\n", Some(&dir)).unwrap();
    assert_eq!(beside.scenario, paper.scenario);
    // ... and a missing one is an error naming the file.
    let missing = StudySpec::from_toml("base = \"nope.toml\"\n", Some(&dir)).unwrap_err();
    assert!(missing.to_string().contains("nope.toml"), "{missing}");
    std::fs::remove_dir_all(&dir).unwrap();
    // A base and a [scenario] table at once is an error.
    let both = StudySpec::from_json(r#"{"base": "paper", "scenario": {}}"#).unwrap_err();
    assert!(both.to_string().contains("scenario"), "{both}");
    // A field inside the inline scenario keeps its path.
    let mut doc = serde_json::to_value(&paper).unwrap();
    doc["scenario"]["duration"] = serde_json::json!("long");
    let e = StudySpec::from_json(&doc.to_string()).unwrap_err();
    assert!(e.to_string().starts_with("scenario.duration"), "{e}");
    // Grid values must be finite (TOML has nan and inf literals).
    let e = StudySpec::from_toml(
        "base = \"paper\"\n[[factors]]\npath = \"plant.mass_scale\"\nvalues = [1.0, nan]\n",
        None,
    )
    .unwrap_err();
    assert!(
        e.to_string()
            .contains("factors[0].values[1]: must be finite"),
        "{e}"
    );
}
