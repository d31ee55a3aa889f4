//! Issue 24 at the experiment layer: study specs, run files and output paths are untrusted
//! input. Each test names the row of the table it covers.

use fvsc_sim::run_file::{from_columns, run_scenario, scenario_provenance, RunSummary};
use fvsc_sim::{Record, ScenarioSpec, SimError, StudySpec};
use serde_json::{json, Value};

fn study(factors: Value) -> StudySpec {
    StudySpec::from_json(&json!({"base": "paper", "runs": 1, "factors": factors}).to_string())
        .unwrap()
}

/// Row 1: a factor path of 10^5 segments nested the document that deep (a stack overflow).
#[test]
fn deep_factor_paths_are_typed_errors() {
    for n in [17usize, 50_000, 100_000] {
        let path = format!("plant{}", ".a".repeat(n - 1));
        let e = study(json!([{"path": path, "values": [1.0]}]))
            .validate()
            .unwrap_err();
        assert!(
            matches!(&e, SimError::Spec { path, .. } if path == "factors[0].path"),
            "{e}"
        );
        assert!(e.to_string().contains("segments"), "{e}");
    }
    let long = format!("plant.{}", "x".repeat(2000));
    assert!(study(json!([{"path": long, "values": [1.0]}]))
        .validate()
        .is_err());
    // The deepest real field still works.
    study(json!([{"path": "cases.paper_fig_real.hardware.delay", "values": [1, 2]}]))
        .validate()
        .unwrap();
}

/// Row 18: the grid's size product wrapped (2e20 points accepted as 32; a 2^64 grid as 0).
#[test]
fn grid_sizes_that_overflow_are_refused() {
    let grid = |sizes: &[usize]| {
        let factors: Vec<Value> = sizes
            .iter()
            .map(|&n| {
                json!({"path": "plant.friction_scale",
                       "values": (0..n).map(|k| 1.0 + k as f64 * 1e-6).collect::<Vec<_>>()})
            })
            .collect();
        study(Value::Array(factors))
    };
    for sizes in [
        &[27067usize, 13121, 12251, 6316, 7384][..],
        &[65536, 65536, 65536, 65536][..],
    ] {
        let s = grid(sizes);
        let (points, runs) = s.size();
        assert_eq!(points, usize::MAX, "{sizes:?}");
        assert_eq!(runs, usize::MAX);
        let e = s.validate().unwrap_err().to_string();
        assert!(e.contains("2^64 runs or more"), "{e}");
    }
}

/// A CSV line split on commas outside quotes.
fn csv_split(line: &str) -> Vec<String> {
    let (mut out, mut cur, mut quoted, mut chars) =
        (Vec::new(), String::new(), false, line.chars().peekable());
    while let Some(c) = chars.next() {
        match (c, quoted) {
            ('"', true) if chars.peek() == Some(&'"') => {
                cur.push('"');
                chars.next();
            }
            ('"', _) => quoted = !quoted,
            (',', false) => out.push(std::mem::take(&mut cur)),
            _ => cur.push(c),
        }
    }
    out.push(cur);
    out
}

/// Row 19: a case or controller name with a comma was written unquoted.
#[test]
fn study_csv_quotes_names_with_commas() {
    let mut spec = ScenarioSpec::paper();
    spec.duration = 0.02;
    let law = spec.controllers.shift_remove("pd").unwrap();
    spec.controllers.clear();
    spec.controllers.insert("pd, \"tuned\"".into(), law);
    let case = spec.cases.shift_remove("paper_fig").unwrap();
    spec.cases.clear();
    spec.cases.insert("a,b".into(), case);
    let doc = json!({"scenario": spec, "runs": 1,
                     "factors": [{"path": "plant.friction_scale", "values": [1.0, 1.5]}]});
    let s = StudySpec::from_json(&doc.to_string()).unwrap();
    s.validate().unwrap();
    let rows = fvsc_sim::run_study(&s, None, None, None).unwrap();
    let text = fvsc_sim::study::to_csv(&s, &rows);
    let lines: Vec<&str> = text.lines().collect();
    let header = csv_split(lines[0]);
    assert_eq!(lines.len(), 3);
    for line in &lines[1..] {
        let fields = csv_split(line);
        assert_eq!(fields.len(), header.len(), "{line}");
        assert_eq!(fields[2], "a,b");
        assert_eq!(fields[3], "pd, \"tuned\"");
    }
}

fn small_run() -> (ScenarioSpec, fvsc_sim::SimResult, RunSummary) {
    let mut spec = ScenarioSpec::paper();
    spec.duration = 0.05;
    let prov = scenario_provenance(&spec, "paper_fig", "pd", 0, Record::All).unwrap();
    let (r, summary) = run_scenario(&prov, None).unwrap();
    (spec, r, summary)
}

fn rebuild(summary: RunSummary, r: &fvsc_sim::SimResult) -> fvsc_sim::Result<fvsc_sim::SimResult> {
    let cols = fvsc_sim::run_file::columns(&r.trace);
    let mut get = |name: &str| cols.iter().find(|(n, _)| n == name).map(|(_, c)| c.clone());
    from_columns(summary, &mut get)
}

/// Rows 2 and 16: a summary with fewer step targets than joints panicked later; row counts and
/// joint counts that disagree with the file were accepted.
#[test]
fn run_file_summaries_are_checked_against_the_columns() {
    let (_, r, summary) = small_run();
    assert_eq!(rebuild(summary.clone(), &r).unwrap().trace, r.trace);
    let mut bad = Vec::new();
    let mut s = summary.clone();
    s.step = Some(vec![(0.0, 1.0)]);
    bad.push(("step", s));
    let mut s = summary.clone();
    s.steps = 501;
    bad.push(("rows", s));
    let mut s = summary.clone();
    s.steps = 10;
    s.full = false;
    bad.push(("rows", s));
    let mut s = summary.clone();
    s.dof = 0;
    bad.push(("dof", s));
    let mut s = summary.clone();
    s.metrics.truncate(2);
    bad.push(("metrics", s));
    let mut s = summary.clone();
    s.control_dt = f64::NAN;
    bad.push(("control_dt", s));
    let mut s = summary.clone();
    s.n_parameters = usize::MAX;
    bad.push(("n_parameters", s));
    for (what, s) in bad {
        let e = rebuild(s, &r).unwrap_err().to_string();
        assert!(e.contains(what), "{what}: {e}");
    }
    // Instants that do not start at 0 and increase.
    let cols = fvsc_sim::run_file::columns(&r.trace);
    let mut get = |name: &str| {
        cols.iter().find(|(n, _)| n == name).map(|(n, c)| {
            let mut c = c.clone();
            if n == "t" {
                c[3] = c[1];
            }
            c
        })
    };
    let e = from_columns(summary, &mut get).unwrap_err().to_string();
    assert!(e.contains("column t, row 3"), "{e}");
}

fn urdf_spec(path: &std::path::Path) -> ScenarioSpec {
    let mut spec = ScenarioSpec::paper();
    spec.duration = 0.05;
    spec.plant.robot = None;
    spec.plant.urdf = Some(path.display().to_string());
    spec
}

/// Rows 5, 6 and 7: a rerun read the file at the recorded path (edited: another run; missing:
/// a temporary file written through planted symlinks; a FIFO: a hang).
#[test]
fn reruns_use_the_embedded_urdf_and_touch_no_file() {
    let dir = std::env::temp_dir().join(format!("fvsc-untrusted-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("arm.urdf");
    let original = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../puma-dyn/data/puma560.urdf"
    ))
    .unwrap();
    std::fs::write(&path, &original).unwrap();
    let spec = urdf_spec(&path);
    let prov = scenario_provenance(&spec, "paper_fig", "pd_fvsc", 0, Record::All).unwrap();
    let (first, _) = run_scenario(&prov, None).unwrap();
    let rerun = |prov: &Value| run_scenario(prov, None).map(|(r, _)| r.trace);

    // Edited in place: the rerun is still the recorded run.
    let edited = original.replacen("<mass value=\"", "<mass value=\"1", 1);
    assert_ne!(edited, original);
    std::fs::write(&path, &edited).unwrap();
    let fresh = match urdf_spec(&path).build() {
        Ok(s) => s
            .run("paper_fig", "pd_fvsc", 0, None, Record::All, None)
            .unwrap(),
        Err(e) => panic!("{e}"),
    };
    assert_ne!(fresh.trace, first.trace, "the edit changes the arm");
    assert_eq!(rerun(&prov).unwrap(), first.trace);
    // Replaced by a FIFO (opening it would block) or a directory.
    std::fs::remove_file(&path).unwrap();
    let made = std::process::Command::new("mkfifo").arg(&path).status();
    if made.map(|s| s.success()).unwrap_or(false) {
        assert_eq!(rerun(&prov).unwrap(), first.trace);
        std::fs::remove_file(&path).unwrap();
    }
    // Gone: nothing is written anywhere (no temporary copy in the temp dir).
    let tmp_before: Vec<_> = std::fs::read_dir(std::env::temp_dir())
        .unwrap()
        .filter_map(|e| e.ok().map(|e| e.file_name()))
        .filter(|n| n.to_string_lossy().starts_with("fvsc-rerun-"))
        .collect();
    assert_eq!(rerun(&prov).unwrap(), first.trace);
    let tmp_after: Vec<_> = std::fs::read_dir(std::env::temp_dir())
        .unwrap()
        .filter_map(|e| e.ok().map(|e| e.file_name()))
        .filter(|n| n.to_string_lossy().starts_with("fvsc-rerun-"))
        .collect();
    assert_eq!(tmp_before, tmp_after);
    // A provenance naming a device or a system file, without embedded text: a typed error
    // naming what is missing, and the named file is never opened.
    for target in ["/dev/zero", "/etc/passwd", "/proc/self/environ"] {
        let mut p = prov.clone();
        p["scenario"]["plant"]["urdf"] = json!(target);
        p["robot"] = json!({"path": target});
        let e = rerun(&p).unwrap_err().to_string();
        assert!(e.contains("robot.urdf") && e.contains("embed"), "{e}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Row 7 for scenario files the user names: a URDF path that is a FIFO or a device is refused
/// before it is opened.
#[test]
fn urdf_paths_must_be_regular_files() {
    let dir = std::env::temp_dir().join(format!("fvsc-untrusted-fifo-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let fifo = dir.join("arm.urdf");
    let made = std::process::Command::new("mkfifo").arg(&fifo).status();
    let mut targets = vec![std::path::PathBuf::from("/dev/zero"), dir.clone()];
    if made.map(|s| s.success()).unwrap_or(false) {
        targets.push(fifo);
    }
    for target in targets {
        let e = match urdf_spec(&target).build() {
            Ok(_) => panic!("{} was read", target.display()),
            Err(e) => e.to_string(),
        };
        assert!(
            e.contains("not a regular file"),
            "{}: {e}",
            target.display()
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Row 4: the metrics' finish allocated the high-frequency share's FFT infallibly, after the
/// whole run: a run too long for memory aborted at its end. The buffers are now allocated,
/// fallibly, before the first instant.
#[test]
fn metrics_buffers_too_large_are_typed_errors_up_front() {
    use fvsc_sim::metrics::MetricsAccumulator;
    let o = fvsc_sim::MetricsOptions::default();
    for samples in [1usize << 40, usize::MAX / 4] {
        match MetricsAccumulator::new(6, samples, 1e-3, &o, None, true) {
            Err(SimError::OutOfMemory { what, .. }) => assert!(what.contains("metrics"), "{what}"),
            Err(e) => panic!("{e}"),
            Ok(_) => panic!("{samples} samples allocated"),
        }
    }
    // Without the torque columns nothing is sized by the run's length.
    assert!(MetricsAccumulator::new(6, usize::MAX / 4, 1e-3, &o, None, false).is_ok());
}
