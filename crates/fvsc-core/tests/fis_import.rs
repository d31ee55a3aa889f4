//! MATLAB `.fis` import: five files written from MATLAB's documented format load and evaluate
//! equal to the same systems built in code; malformed files give line-numbered errors; corrupted
//! `.fis` and FCL text with comments and keywords inserted anywhere never panic.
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

fn grid(n: usize, lo: f64, hi: f64) -> Vec<f64> {
    (0..n)
        .map(|k| lo + (hi - lo) * k as f64 / (n - 1) as f64)
        .collect()
}

#[test]
fn fsmc49_equals_the_library_table_under_every_mamdani_defuzzifier() {
    let text = read("fsmc49.fis");
    for (name, d) in [
        ("centroid", Defuzzifier::Centroid(Integration::Exact)),
        ("bisector", Defuzzifier::Bisector(Integration::Exact)),
        ("mom", Defuzzifier::MeanOfMaximum(Integration::Exact)),
        ("som", Defuzzifier::SmallestOfMaximum(Integration::Exact)),
        ("lom", Defuzzifier::LargestOfMaximum(Integration::Exact)),
    ] {
        let t = text.replace("DefuzzMethod='centroid'", &format!("DefuzzMethod='{name}'"));
        let mut loaded = Engine::<f64, 2, 1, 7, 49>::from_fis(&t, Integration::Exact).unwrap();
        let mut built = library::fsmc49::<f64>(OperatorSet::MaxMin, d, NoFire::Report).unwrap();
        assert_eq!(loaded.rules(), built.rules());
        for s in grid(9, -1.0, 1.0) {
            for ds in grid(7, -1.0, 1.0) {
                assert_eq!(
                    loaded.process(&[s, ds]),
                    built.process(&[s, ds]),
                    "{name} at ({s}, {ds})"
                );
            }
        }
    }
}

#[test]
fn tipper_equals_code() {
    let mut loaded =
        Engine::<f64, 2, 1, 3, 3>::from_fis(&read("tipper.fis"), Integration::Grid(101)).unwrap();
    let service = InputVariable::new(0.0, 10.0)
        .unwrap()
        .term(Term::gaussian(0.0, 1.5).unwrap())
        .unwrap()
        .term(Term::gaussian(5.0, 1.5).unwrap())
        .unwrap()
        .term(Term::gaussian(10.0, 1.5).unwrap())
        .unwrap();
    let food = InputVariable::new(0.0, 10.0)
        .unwrap()
        .term(Term::trapezoid(0.0, 0.0, 1.0, 3.0).unwrap())
        .unwrap()
        .term(Term::trapezoid(7.0, 9.0, 10.0, 10.0).unwrap())
        .unwrap();
    let tip = OutputVariable::new(
        0.0,
        30.0,
        Aggregation::SNorm(SNorm::Maximum),
        Defuzzifier::Centroid(Integration::Grid(101)),
        NoFire::Report,
    )
    .unwrap()
    .term(Term::triangle(0.0, 5.0, 10.0).unwrap())
    .unwrap()
    .term(Term::triangle(10.0, 15.0, 20.0).unwrap())
    .unwrap()
    .term(Term::triangle(20.0, 25.0, 30.0).unwrap())
    .unwrap();
    let mut built = Engine::<f64, 2, 1, 3, 3>::new(
        EngineKind::Mamdani,
        Operators::default(),
        [service, food],
        [tip],
    )
    .unwrap();
    built.add_rule(Rule::and([0, 0], [0]).or()).unwrap();
    built
        .add_rule(
            Rule::new()
                .when(0, Clause::Is(1))
                .unwrap()
                .then(0, 1)
                .unwrap(),
        )
        .unwrap();
    built.add_rule(Rule::and([2, 1], [2]).or()).unwrap();
    for s in grid(11, 0.0, 10.0) {
        for f in grid(11, 0.0, 10.0) {
            let a = loaded.process(&[s, f]).unwrap();
            assert_eq!(a, built.process(&[s, f]).unwrap());
            assert!((0.0..=30.0).contains(&a[0]));
        }
    }
    // The textbook answer at service 5, food 5: only "good -> average" fires, so 15.
    let [t] = loaded.process(&[5.0, 5.0]).unwrap();
    assert!((t - 15.0).abs() < 1e-9, "{t}");
}

#[test]
fn sugeno_files_equal_code() {
    let mut zero =
        Engine::<f64, 2, 1, 4, 4>::from_fis(&read("sugeno0.fis"), Integration::Exact).unwrap();
    let x_in = InputVariable::new(-2.0, 2.0)
        .unwrap()
        .term(Term::bell(-2.0, 1.5, 2.0).unwrap())
        .unwrap()
        .term(Term::bell(2.0, 1.5, 2.0).unwrap())
        .unwrap();
    let y_in = InputVariable::new(-2.0, 2.0)
        .unwrap()
        .term(Term::gaussian_product(-2.0, 0.5, -0.5, 0.8).unwrap())
        .unwrap()
        .term(Term::gaussian_product(0.5, 0.8, 2.0, 0.5).unwrap())
        .unwrap();
    let mut z = OutputVariable::new(
        -3.0,
        3.0,
        Aggregation::SNorm(SNorm::UnboundedSum),
        Defuzzifier::WeightedAverage,
        NoFire::Report,
    )
    .unwrap();
    for c in [-2.0, -0.5, 0.5, 2.0] {
        z = z.term(Term::constant(c).unwrap()).unwrap();
    }
    let ops = Operators {
        conjunction: TNorm::AlgebraicProduct,
        implication: Implication::TNorm(TNorm::AlgebraicProduct),
        ..Operators::default()
    };
    let mut built =
        Engine::<f64, 2, 1, 4, 4>::new(EngineKind::Sugeno, ops, [x_in, y_in], [z]).unwrap();
    for (k, (i, j)) in [(0, 0), (0, 1), (1, 0), (1, 1)].into_iter().enumerate() {
        built.add_rule(Rule::and([i, j], [k as u8])).unwrap();
    }
    for x in grid(9, -2.0, 2.0) {
        for y in grid(9, -2.0, 2.0) {
            assert_eq!(zero.process(&[x, y]), built.process(&[x, y]));
        }
    }

    let mut first =
        Engine::<f64, 2, 1, 2, 3>::from_fis(&read("sugeno1.fis"), Integration::Exact).unwrap();
    let x_in = InputVariable::new(0.0, 1.0)
        .unwrap()
        .term(Term::sigmoid(0.5, -12.0).unwrap())
        .unwrap()
        .term(Term::sigmoid(0.5, 12.0).unwrap())
        .unwrap();
    let y_in = InputVariable::new(0.0, 1.0)
        .unwrap()
        .term(Term::sigmoid_difference(0.2, 10.0, 0.8, 10.0).unwrap())
        .unwrap()
        .term(Term::trapezoid(0.0, 0.0, 0.1, 0.3).unwrap())
        .unwrap();
    let z = OutputVariable::new(
        -5.0,
        5.0,
        Aggregation::SNorm(SNorm::UnboundedSum),
        Defuzzifier::WeightedSum,
        NoFire::Report,
    )
    .unwrap()
    .term(Term::linear(&[1.0, -2.0, 0.5]).unwrap())
    .unwrap()
    .term(Term::linear(&[-0.5, 1.5, -1.0]).unwrap())
    .unwrap();
    let ops = Operators {
        disjunction: SNorm::AlgebraicSum,
        implication: Implication::TNorm(TNorm::AlgebraicProduct),
        ..Operators::default()
    };
    let mut built =
        Engine::<f64, 2, 1, 2, 3>::new(EngineKind::Sugeno, ops, [x_in, y_in], [z]).unwrap();
    built
        .add_rule(
            Rule::new()
                .when(0, Clause::Is(0))
                .unwrap()
                .when(1, Clause::IsNot(1))
                .unwrap()
                .then(0, 0)
                .unwrap()
                .weight(0.5),
        )
        .unwrap();
    built.add_rule(Rule::and([1, 0], [1]).or()).unwrap();
    built
        .add_rule(
            Rule::new()
                .when(1, Clause::Is(1))
                .unwrap()
                .then(0, 0)
                .unwrap()
                .weight(0.8),
        )
        .unwrap();
    for x in grid(11, 0.0, 1.0) {
        for y in grid(11, 0.0, 1.0) {
            assert_eq!(first.process(&[x, y]), built.process(&[x, y]));
        }
    }
}

#[test]
fn mamdani_methods_file_equals_code() {
    let mut loaded =
        Engine::<f64, 1, 2, 3, 3>::from_fis(&read("mamdani_methods.fis"), Integration::Grid(201))
            .unwrap();
    let e = InputVariable::new(-1.0, 1.0)
        .unwrap()
        .term(Term::trapezoid(-1.0, -1.0, -0.5, 0.0).unwrap())
        .unwrap()
        .term(Term::triangle(-0.5, 0.0, 0.5).unwrap())
        .unwrap()
        .term(Term::trapezoid(0.0, 0.5, 1.0, 1.0).unwrap())
        .unwrap();
    let agg = Aggregation::SNorm(SNorm::AlgebraicSum);
    let d = Defuzzifier::Bisector(Integration::Grid(201));
    let mut u = OutputVariable::new(-1.0, 1.0, agg, d, NoFire::Report).unwrap();
    for (a, b, c) in [(-1.0, -0.5, 0.0), (-0.5, 0.0, 0.5), (0.0, 0.5, 1.0)] {
        u = u.term(Term::triangle(a, b, c).unwrap()).unwrap();
    }
    let v = OutputVariable::new(0.0, 1.0, agg, d, NoFire::Report)
        .unwrap()
        .term(Term::trapezoid(0.0, 0.0, 0.2, 0.6).unwrap())
        .unwrap()
        .term(Term::trapezoid(0.4, 0.8, 1.0, 1.0).unwrap())
        .unwrap();
    let ops = Operators {
        conjunction: TNorm::AlgebraicProduct,
        disjunction: SNorm::AlgebraicSum,
        implication: Implication::TNorm(TNorm::AlgebraicProduct),
        activation: Activation::General,
    };
    let mut built = Engine::<f64, 1, 2, 3, 3>::new(EngineKind::Mamdani, ops, [e], [u, v]).unwrap();
    built.add_rule(Rule::and([0], [2, 0])).unwrap();
    built
        .add_rule(
            Rule::new()
                .when(0, Clause::Is(1))
                .unwrap()
                .then(0, 1)
                .unwrap()
                .weight(0.7),
        )
        .unwrap();
    built.add_rule(Rule::and([2], [0, 1])).unwrap();
    for x in grid(41, -1.0, 1.0) {
        let a = loaded.process(&[x]);
        assert_eq!(a, built.process(&[x]), "at {x}");
    }
}

fn fis_line(text: &str) -> usize {
    match Engine::<f64, 2, 1, 7, 49>::from_fis(text, Integration::Exact) {
        Err(Error::Fis { line, reason }) => {
            assert!(!reason.is_empty());
            line
        }
        other => panic!("expected a .fis error, got {:?}", other.map(|_| ())),
    }
}

#[test]
fn malformed_fis_gives_line_numbered_errors() {
    let good = read("fsmc49.fis");
    let lines: Vec<&str> = good.lines().collect();
    let line_of = |needle: &str| lines.iter().position(|l| l.starts_with(needle)).unwrap() + 1;
    let cases: Vec<(String, usize)> = vec![
        (
            good.replace("MF3='NS':'trimf'", "MF3='NS':'blobmf'"),
            line_of("MF3='NS'"),
        ),
        (
            good.replacen(
                "'trimf',[-1.0 -0.6666666666666667 -0.3333333333333334]",
                "'trimf',[1 2]",
                1,
            ),
            line_of("MF2='NM'"),
        ),
        (
            good.replace("Type='mamdani'", "Type='tsukamoto'"),
            line_of("Type="),
        ),
        (
            good.replace("AndMethod='min'", "AndMethod='avg'"),
            line_of("AndMethod"),
        ),
        (
            good.replace("DefuzzMethod='centroid'", "DefuzzMethod='cog'"),
            line_of("DefuzzMethod"),
        ),
        (
            good.replace("1 1, 7 (1) : 1", "1 1, 7 (1) : 3"),
            line_of("1 1, 7 (1)"),
        ),
        (
            good.replace("1 1, 7 (1) : 1", "1 x, 7 (1) : 1"),
            line_of("1 1, 7 (1)"),
        ),
        (
            good.replace("1 1, 7 (1) : 1", "1 9, 7 (1) : 1"),
            line_of("1 1, 7 (1)"),
        ),
        (
            good.replace("1 1, 7 (1) : 1", "1 1 1, 7 (1) : 1"),
            line_of("1 1, 7 (1)"),
        ),
        (
            good.replacen("Range=[-1 1]", "Range=[1 -1]", 1),
            line_of("[Input1]"),
        ),
        (
            good.replacen("Range=[-1 1]", "Range=[-1]", 1),
            line_of("Range="),
        ),
        (good.replace("[Input2]", "[Input3]"), line_of("[Input2]")),
        (good.replace("NumMFs=7\n", "NumMFs 7\n"), line_of("NumMFs")),
    ];
    for (k, (text, want)) in cases.iter().enumerate() {
        assert_ne!(*text, good, "case {k} did not change the file");
        assert_eq!(fis_line(text), *want, "case {k}");
    }
    // Capacity: a 7-term file into a 5-term engine names the first term that does not fit.
    match Engine::<f64, 2, 1, 5, 49>::from_fis(&good, Integration::Exact) {
        Err(Error::Fis { line, .. }) => assert_eq!(line, line_of("MF6=")),
        other => panic!("{:?}", other.map(|_| ())),
    }
    assert!(matches!(
        Engine::<f64, 3, 1, 7, 49>::from_fis(&good, Integration::Exact),
        Err(Error::Fis { .. })
    ));
}

#[test]
fn dimensions_count_the_variable_sections() {
    let text = "[System]\nType='mamdani'\n[Input1]\n[Input2]\n[Output1]\n[Rules]\n";
    assert_eq!(fvsc_core::fuzzy::fis::dimensions(text), (2, 1));
    assert_eq!(
        fvsc_core::fuzzy::fis::dimensions("[InputX]\n[Output]"),
        (0, 0)
    );
}

/// Corrupted `.fis` text (bytes flipped, lines dropped or repeated) never panics: it loads and
/// evaluates, or it is an error.
mod corrupted {
    use super::*;
    use proptest::prelude::*;

    fn read(name: &str) -> String {
        std::fs::read_to_string(common::root().join("tests/fixtures/fis").join(name)).unwrap()
    }

    fn exercise(text: &str) {
        if let Ok(mut e) = Engine::<f64, 2, 1, 7, 49>::from_fis(text, Integration::Exact) {
            let _ = e.process(&[0.3, -0.2]);
        }
        if let Ok(mut e) = Engine::<f64, 2, 1, 7, 49>::from_fis(text, Integration::Grid(33)) {
            let _ = e.process(&[0.3, -0.2]);
        }
        let _ = fvsc_core::fuzzy::fis::dimensions(text);
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 300, ..ProptestConfig::default() })]

        #[test]
        fn corrupted_fis_never_panics(
            which in 0usize..4,
            edits in proptest::collection::vec((any::<usize>(), any::<u8>()), 0..6),
            drop in proptest::option::of(any::<usize>()),
            dup in proptest::option::of(any::<usize>()),
        ) {
            let name = ["fsmc49.fis", "tipper.fis", "sugeno0.fis", "mamdani_methods.fis"][which];
            let mut lines: Vec<String> = read(name).lines().map(String::from).collect();
            if let Some(d) = drop {
                let k = d % lines.len();
                lines.remove(k);
            }
            if let Some(d) = dup {
                let k = d % lines.len();
                let l = lines[k].clone();
                lines.insert(k, l);
            }
            let mut bytes = lines.join("\n").into_bytes();
            for (at, b) in edits {
                let k = at % bytes.len();
                bytes[k] = b;
            }
            exercise(&String::from_utf8_lossy(&bytes));
        }

        #[test]
        fn random_fis_text_never_panics(text in "(\\[System\\]|\\[Input1\\]|\\[Output1\\]|\\[Rules\\]|Name=|NumInputs=2|MF1='a':'trimf',\\[0 1 2\\]|Range=\\[0 1\\]|1 1, 1 \\(1\\) : 1|\n|[ -~]{0,8}){0,40}") {
            exercise(&text);
        }
    }
}

/// FCL text with comments, directives and block keywords inserted anywhere (issue 24): it
/// loads or it is an error, never a panic; and a block comment put between two lines, or after
/// a line's text, changes nothing.
mod fcl_comments {
    use super::*;
    use proptest::prelude::*;

    fn tipper_fcl() -> String {
        let text =
            std::fs::read_to_string(common::root().join("tests/fixtures/fis/tipper.fis")).unwrap();
        System::from_fis(&text, Integration::Midpoint(100))
            .unwrap()
            .to_fcl()
            .unwrap()
    }

    const PIECES: [&str; 14] = [
        "(*",
        "*)",
        "(* x *)",
        "//",
        "#",
        "// fvsc: activation threshold 0.5",
        "// fvsc: nonsense",
        "END_VAR",
        "END_FUZZIFY",
        "FUZZIFY service",
        "RULE 9 : if",
        "then",
        "\n",
        ";",
    ];

    proptest! {
        #![proptest_config(ProptestConfig { cases: 300, ..ProptestConfig::default() })]

        #[test]
        fn fcl_with_inserted_comments_and_keywords_never_panics(
            inserts in proptest::collection::vec((any::<usize>(), 0usize..PIECES.len()), 1..8),
        ) {
            let mut text = tipper_fcl();
            for (at, k) in inserts {
                let mut i = at % (text.len() + 1);
                while !text.is_char_boundary(i) {
                    i -= 1;
                }
                text.insert_str(i, PIECES[k]);
            }
            if let Ok(s) = System::from_fcl(&text, Integration::Midpoint(100)) {
                if let Ok(mut e) = s.engine::<f64, 2, 1, 7, 49>() {
                    let _ = e.process(&[5.0, 5.0]);
                }
            }
        }

        #[test]
        fn block_comments_between_lines_change_nothing(
            at in any::<usize>(),
            body in "[ -)+-~]{0,40}",
            trailing in any::<bool>(),
        ) {
            let text = tipper_fcl();
            let reference = System::from_fcl(&text, Integration::Midpoint(100)).unwrap();
            let mut lines: Vec<String> = text.lines().map(String::from).collect();
            let k = at % lines.len();
            let comment = format!("(* {} *)", body.replace("*)", ""));
            if trailing {
                lines[k].push_str(&format!(" {comment}"));
            } else {
                lines.insert(k, comment);
            }
            let commented = System::from_fcl(&lines.join("\n"), Integration::Midpoint(100)).unwrap();
            // Same engine: names, terms, rules and operators (source lines may shift).
            prop_assert_eq!(commented.to_fcl().unwrap(), reference.to_fcl().unwrap());
        }
    }
}
