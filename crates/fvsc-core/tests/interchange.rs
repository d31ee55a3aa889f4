//! Fuzzy interchange: fvsc → `.fis` → fvsc and fvsc → FCL → fvsc give the same system (names
//! included) and engines that evaluate identically, on every `tests/fixtures/fis` system and on
//! the 49-rule table under the paper's seven operator sets; malformed FCL gives line-numbered
//! errors and corrupted FCL never panics. (The fuzzylite 6 command-line tool and pyfuzzylite
//! cross-checks are in `tests/python/test_interchange.py`.)
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    clippy::indexing_slicing
)]

#[path = "../../../tests/common/mod.rs"]
mod common;

use fvsc_core::fuzzy::*;
use fvsc_core::Error;

fn read(name: &str) -> String {
    std::fs::read_to_string(common::root().join("tests/fixtures/fis").join(name)).unwrap()
}

/// A system with its line numbers and source format forgotten, for comparing content.
fn content(mut s: System) -> System {
    s.format = None;
    for v in s
        .inputs
        .iter_mut()
        .chain(s.outputs.iter_mut().map(|o| &mut o.variable))
    {
        v.line = 0;
        for t in &mut v.terms {
            t.line = 0;
        }
    }
    for r in &mut s.rules {
        r.line = 0;
    }
    s
}

/// Inputs spread over each universe (ends included, plus interior points off the grid).
fn grid(s: &System, n: usize) -> Vec<Vec<f64>> {
    let axes: Vec<Vec<f64>> = s
        .inputs
        .iter()
        .map(|v| {
            (0..n)
                .map(|k| v.min + (v.max - v.min) * (k as f64 + 0.37 * (k % 2) as f64) / (n as f64))
                .chain([v.max])
                .collect()
        })
        .collect();
    let mut out = vec![vec![]];
    for axis in axes {
        out = out
            .into_iter()
            .flat_map(|p| {
                axis.iter().map(move |x| {
                    let mut q = p.clone();
                    q.push(*x);
                    q
                })
            })
            .collect();
    }
    out
}

fn outputs<const NI: usize, const NO: usize, const T: usize, const NR: usize>(
    e: &mut Engine<f64, NI, NO, T, NR>,
    points: &[Vec<f64>],
) -> Vec<Option<[f64; NO]>> {
    points
        .iter()
        .map(|p| {
            let x: [f64; NI] = p.clone().try_into().unwrap();
            match e.process(&x) {
                Ok(y) => Some(y),
                Err(Error::NoRuleFired { .. }) => None,
                Err(other) => panic!("{other}"),
            }
        })
        .collect()
}

/// Both round trips of `system` in an `<NI, NO, T, NR>` engine: same system, same numbers.
fn round_trips<const NI: usize, const NO: usize, const T: usize, const NR: usize>(
    system: &System,
    integration: Integration,
) {
    let fis = system.to_fis().unwrap();
    let fcl = system.to_fcl().unwrap();
    let from_fis = System::from_fis(&fis, integration).unwrap();
    let from_fcl = System::from_fcl(&fcl, integration).unwrap();
    assert_eq!(
        content(from_fis.clone()),
        content(system.clone()),
        "{}: .fis\n{fis}",
        system.name
    );
    assert_eq!(
        content(from_fcl.clone()),
        content(system.clone()),
        "{}: FCL\n{fcl}",
        system.name
    );
    let points = grid(system, 23);
    let mut original: Engine<f64, NI, NO, T, NR> = system.engine().unwrap();
    let want = outputs(&mut original, &points);
    for (what, back) in [(".fis", from_fis), ("FCL", from_fcl)] {
        let mut e: Engine<f64, NI, NO, T, NR> = back.engine().unwrap();
        let got = outputs(&mut e, &points);
        for (k, (g, w)) in got.iter().zip(&want).enumerate() {
            let same = match (g, w) {
                (Some(g), Some(w)) => g.iter().zip(w).all(|(a, b)| a.to_bits() == b.to_bits()),
                (None, None) => true,
                _ => false,
            };
            assert!(
                same,
                "{} via {what} at {:?}: {g:?} vs {w:?}",
                system.name, points[k]
            );
        }
    }
    // Writing again gives the same text: the formats are canonical.
    assert_eq!(
        System::from_fis(&fis, integration)
            .unwrap()
            .to_fis()
            .unwrap(),
        fis
    );
    assert_eq!(
        System::from_fcl(&fcl, integration)
            .unwrap()
            .to_fcl()
            .unwrap(),
        fcl
    );
}

#[test]
fn every_fixture_survives_both_round_trips() {
    let load = |name: &str, i| System::from_fis(&read(name), i).unwrap();
    round_trips::<2, 1, 3, 3>(
        &load("tipper.fis", Integration::Grid(101)),
        Integration::Grid(101),
    );
    round_trips::<2, 1, 7, 49>(&load("fsmc49.fis", Integration::Exact), Integration::Exact);
    round_trips::<2, 1, 4, 4>(&load("sugeno0.fis", Integration::Exact), Integration::Exact);
    round_trips::<2, 1, 2, 3>(&load("sugeno1.fis", Integration::Exact), Integration::Exact);
    let methods = load("mamdani_methods.fis", Integration::Midpoint(500));
    round_trips::<1, 2, 3, 3>(&methods, Integration::Midpoint(500));
    // Names are kept: the tipper's variables and terms by their own names.
    let tipper = load("tipper.fis", Integration::Grid(101));
    assert_eq!(tipper.name, "tipper");
    assert_eq!(tipper.inputs[0].name, "service");
    assert_eq!(tipper.inputs[1].terms[1].name, "delicious");
    assert_eq!(
        tipper.rule_text(&tipper.rules[0]),
        "if service is poor or food is rancid then tip is cheap"
    );
}

#[test]
fn the_49_rule_table_survives_both_round_trips_under_all_seven_operator_sets() {
    let labels = library::LABELS;
    let names: [(&str, &[&str]); 2] = [("s", &labels), ("ds", &labels)];
    for set in OperatorSet::ALL {
        for (d, integration) in [
            (
                Defuzzifier::Centroid(Integration::Exact),
                Integration::Exact,
            ),
            (
                Defuzzifier::Bisector(Integration::Midpoint(1000)),
                Integration::Midpoint(1000),
            ),
            (
                Defuzzifier::MeanOfMaximum(Integration::Grid(201)),
                Integration::Grid(201),
            ),
        ] {
            let engine = library::fsmc49::<f64>(set, d, NoFire::Default(0.0)).unwrap();
            let system = engine
                .describe("fsmc49", Some(&names), Some(&[("u", &labels)]))
                .unwrap();
            round_trips::<2, 1, 7, 49>(&system, integration);
        }
    }
}

#[test]
fn threshold_activation_and_no_fire_policies_travel() {
    let mut s = System::from_fis(&read("tipper.fis"), Integration::Exact).unwrap();
    s.operators.activation = Activation::Threshold(0.25);
    s.outputs[0].no_fire = NoFire::HoldPrevious(7.5);
    round_trips::<2, 1, 3, 3>(&s, Integration::Exact);
    assert!(s
        .to_fis()
        .unwrap()
        .contains("% fvsc: activation threshold 0.25"));
    assert!(s.to_fcl().unwrap().contains("DEFAULT := 7.5 | NC;"));
}

#[test]
fn names_that_cannot_be_written_are_refused() {
    let mut s = System::from_fis(&read("tipper.fis"), Integration::Exact).unwrap();
    s.inputs[0].terms[0].name = "very poor".into();
    let e = s.to_fcl().unwrap_err().to_string();
    assert!(e.contains("term name"), "{e}");
    s.inputs[0].terms[0].name = "good".into();
    let e = s.to_fis().unwrap_err().to_string();
    assert!(e.contains("share a name"), "{e}");
    s.inputs[0].terms[0].name = "poor".into();
    s.name = "my tipper".into();
    let e = s.to_fis().unwrap_err().to_string();
    assert!(e.contains("system name"), "{e}");
}

/// The standard's point lists and jFuzzyLogic's term names read as the same terms.
#[test]
fn standard_points_and_other_dialects_read() {
    let fcl = "FUNCTION_BLOCK demo (* a comment *)\n\
               VAR_INPUT\n  x : REAL;\nEND_VAR\n\
               VAR_OUTPUT\n  y : REAL;\nEND_VAR\n\
               FUZZIFY x\n  RANGE := (0 .. 10);\n  TERM low := (0, 1) (5, 0);\n\
               TERM mid := (2, 0) (5, 1) (8, 0);\n  TERM high := trape 5 8 10 10;\nEND_FUZZIFY\n\
               DEFUZZIFY y\n  RANGE := (0 .. 1);\n  TERM a := Triangle 0 0.25 0.5;\n\
               TERM b := (0.5, 0) (0.75, 1) (1, 0);\n  METHOD : COG;\n  DEFAULT := 0.5;\nEND_DEFUZZIFY\n\
               RULEBLOCK rules\n  AND : MIN;\n  ACCU : MAX;\n\
               RULE 1 : IF x IS low THEN y IS a;\n  RULE 2 : IF x IS high THEN y IS b WITH 0.5;\n\
               END_RULEBLOCK\nEND_FUNCTION_BLOCK\n";
    let s = System::from_fcl(fcl, Integration::Exact).unwrap();
    assert_eq!(
        s.inputs[0].terms[0].term,
        Term::trapezoid(f64::NEG_INFINITY, f64::NEG_INFINITY, 0.0, 5.0).unwrap()
    );
    assert_eq!(
        s.inputs[0].terms[1].term,
        Term::triangle(2.0, 5.0, 8.0).unwrap()
    );
    assert_eq!(s.rules[1].weight, 0.5);
    assert_eq!(s.outputs[0].no_fire, NoFire::Default(0.5));
    let mut e: Engine<f64, 1, 1, 3, 2> = s.engine().unwrap();
    let [y] = e.process(&[9.0]).unwrap();
    assert!((y - 0.75).abs() < 1e-12, "{y}");
}

fn fcl_line(text: &str) -> usize {
    match System::from_fcl(text, Integration::Exact) {
        Err(Error::Fcl { line, reason }) => {
            assert!(!reason.is_empty());
            line
        }
        other => panic!("expected an FCL error, got {other:?}\n{text}"),
    }
}

#[test]
fn malformed_fcl_gives_line_numbered_errors() {
    let good = read("tipper.fis");
    let good = System::from_fis(&good, Integration::Exact)
        .unwrap()
        .to_fcl()
        .unwrap();
    let lines: Vec<&str> = good.lines().collect();
    let line_of = |needle: &str| lines.iter().position(|l| l.contains(needle)).unwrap() + 1;
    let cases = [
        (
            good.replace("TERM poor := Gaussian", "TERM poor := Gausian"),
            line_of("TERM poor"),
        ),
        (
            good.replace("Triangle 0.0 5.0 10.0", "Triangle 0.0 5.0"),
            line_of("TERM cheap"),
        ),
        (
            good.replace("Triangle 0.0 5.0 10.0", "Triangle 0.0 5.0 x"),
            line_of("TERM cheap"),
        ),
        (
            good.replace("RANGE := (0.0 .. 10.0);", "RANGE := (0.0 10.0);"),
            line_of("RANGE := (0.0 .. 10.0)"),
        ),
        (
            good.replace("METHOD : COG;", "METHOD : CENTER;"),
            line_of("METHOD"),
        ),
        (good.replace("ACCU : MAX;", "ACCU : SUMX;"), line_of("ACCU")),
        (good.replace("AND : MIN;", "AND : MINX;"), line_of("AND :")),
        (
            good.replace("then tip is cheap", "then tip is free"),
            line_of("RULE 1"),
        ),
        (
            good.replace("if service is poor", "if servis is poor"),
            line_of("RULE 1"),
        ),
        (good.replace("RULE 2 : if", "RULE 2 if"), line_of("RULE 2")),
        (
            good.replace("  food: REAL;", "  food: INT;"),
            line_of("food: REAL"),
        ),
        (
            good.replace("END_FUZZIFY\n\nFUZZIFY food", "\nFUZZIFY food"),
            line_of("FUZZIFY food") - 1,
        ),
        (
            good.replace("FUZZIFY food", "FUZZIFY drink"),
            line_of("FUZZIFY food"),
        ),
        (
            good.replace("DEFAULT := nan;", "DEFAULT := nan | NO;"),
            line_of("DEFAULT"),
        ),
        (
            good.replace("END_FUNCTION_BLOCK", "END_FUNCTION_BLOCK\nRULE"),
            line_of("END_FUNCTION_BLOCK") + 1,
        ),
    ];
    for (k, (text, want)) in cases.iter().enumerate() {
        assert_ne!(text, &good, "case {k} did not change the text");
        assert_eq!(fcl_line(text), *want, "case {k}");
    }
    // A declared variable without its block; a block left open at the end.
    let t = good.replace("  food: REAL;\n", "  food: REAL;\n  drink: REAL;\n");
    assert_eq!(fcl_line(&t), line_of("food: REAL") + 1);
    let t = good.replace("END_RULEBLOCK\n", "");
    let end = t.lines().position(|l| l == "END_FUNCTION_BLOCK").unwrap() + 1;
    assert_eq!(fcl_line(&t), end);
    let t = good.replace("END_RULEBLOCK\n\nEND_FUNCTION_BLOCK\n", "");
    assert_eq!(fcl_line(&t), line_of("RULEBLOCK"));
}

/// Corrupted FCL (bytes flipped, lines dropped or repeated) never panics.
#[test]
fn corrupted_fcl_never_panics() {
    let base = System::from_fis(&read("fsmc49.fis"), Integration::Exact)
        .unwrap()
        .to_fcl()
        .unwrap();
    let mut x: u64 = 0x9e37_79b9_7f4a_7c15;
    let mut next = || {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        x
    };
    for _ in 0..400 {
        let mut lines: Vec<String> = base.lines().map(String::from).collect();
        let k = next() as usize % lines.len();
        match next() % 3 {
            0 => {
                lines.remove(k);
            }
            1 => {
                let l = lines[k].clone();
                lines.insert(k, l);
            }
            _ => {}
        }
        let mut bytes = lines.join("\n").into_bytes();
        for _ in 0..(next() % 4) {
            let i = next() as usize % bytes.len();
            bytes[i] = (next() % 128) as u8;
        }
        let text = String::from_utf8_lossy(&bytes);
        if let Ok(s) = System::from_fcl(&text, Integration::Exact) {
            if let Ok(mut e) = s.engine::<f64, 2, 1, 7, 49>() {
                let _ = e.process(&[0.1, -0.2]);
            }
            let _ = s.to_fcl();
            let _ = s.to_fis();
        }
    }
}

#[test]
fn every_operator_name_reads_back_to_itself_in_every_vocabulary() {
    use fvsc_core::fuzzy::names::{self, Vocabulary};
    use fvsc_core::fuzzy::Integration;
    for v in [Vocabulary::Fvsc, Vocabulary::Fis, Vocabulary::Fcl] {
        for (t, _) in names::TNORMS {
            assert_eq!(
                names::tnorm(v, names::tnorm_name(v, t)),
                Some(t),
                "{v:?} {t:?}"
            );
        }
        for (s, _) in names::SNORMS {
            assert_eq!(
                names::snorm(v, names::snorm_name(v, s)),
                Some(s),
                "{v:?} {s:?}"
            );
        }
        for (make, _) in names::DEFUZZIFIERS {
            let d = make(Integration::Grid(101));
            let name = names::defuzzifier_name(v, d);
            assert_eq!(
                names::defuzzifier(v, name, Integration::Grid(101)),
                Some(d),
                "{v:?} {name}"
            );
        }
    }
    // FCL reads any case and fuzzylite's long names; .fis and fvsc names are exact.
    assert_eq!(
        names::tnorm(Vocabulary::Fcl, "algebraicproduct"),
        names::tnorm(Vocabulary::Fis, "prod")
    );
    assert_eq!(names::tnorm(Vocabulary::Fis, "PROD"), None);
    assert_eq!(names::snorm(Vocabulary::Fvsc, "probor"), None);
}

#[test]
fn a_builder_reads_every_vocabulary_s_names_without_ambiguity() {
    use fvsc_core::fuzzy::names;
    use fvsc_core::fuzzy::Integration;
    // Every spelling any reader accepts names the same operator when read as any vocabulary's.
    for (t, n) in names::TNORMS {
        for w in [n.fvsc, n.fis, n.fcl, n.alias] {
            assert_eq!(names::tnorm_any(w), Some(t), "{w}");
        }
    }
    for (s, n) in names::SNORMS {
        for w in [n.fvsc, n.fis, n.fcl, n.alias] {
            assert_eq!(names::snorm_any(w), Some(s), "{w}");
        }
    }
    for (make, n) in names::DEFUZZIFIERS {
        let d = make(Integration::Exact);
        for w in [n.fvsc, n.fis, n.fcl, n.alias] {
            assert_eq!(
                names::defuzzifier_any(w, Integration::Exact),
                Some(d),
                "{w}"
            );
        }
    }
    assert_eq!(names::tnorm_any("mn"), None);
    let listed = names::listed_any(&names::TNORMS);
    assert!(
        listed.starts_with("minimum (min, MIN, Minimum), algebraic_product (prod, PROD, "),
        "{listed}"
    );
}
