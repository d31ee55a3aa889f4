//! Edge cases of the fuzzy engine: nothing fires, one rule fires, negative universes,
//! degenerate terms, non-finite inputs, capacities, readiness, f32.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    clippy::indexing_slicing
)]

use fvsc_core::fuzzy::*;
use fvsc_core::Error;

const H: f64 = 1.0 / 3.0;

fn partition<const T: usize>(min: f64, max: f64) -> [Term<f64>; T] {
    let step = (max - min) / (T as f64 - 1.0);
    core::array::from_fn(|k| {
        let p = min + step * k as f64;
        Term::triangle(p - step, p, p + step).unwrap()
    })
}

fn engine(
    d: Defuzzifier,
    no_fire: NoFire<f64>,
    out_min: f64,
    out_max: f64,
) -> Engine<f64, 2, 1, 7, 49> {
    let mut input = InputVariable::new(-1.0, 1.0).unwrap();
    for t in partition::<7>(-1.0, 1.0) {
        input = input.term(t).unwrap();
    }
    let mut output = OutputVariable::new(
        out_min,
        out_max,
        Aggregation::SNorm(SNorm::Maximum),
        d,
        no_fire,
    )
    .unwrap();
    for t in partition::<7>(out_min, out_max) {
        output = output.term(t).unwrap();
    }
    let mut e = Engine::new(
        EngineKind::Mamdani,
        Operators::default(),
        [input, input],
        [output],
    )
    .unwrap();
    for i in 0..7u8 {
        for j in 0..7u8 {
            let k = library::fsmc_consequent(i, j);
            e.add_rule(Rule::and([i, j], [k])).unwrap();
        }
    }
    e
}

#[test]
fn no_rule_fires_follows_the_output_policy() {
    let far = [5.0, 5.0];
    let mut report = engine(
        Defuzzifier::Centroid(Integration::Exact),
        NoFire::Report,
        -1.0,
        1.0,
    );
    assert_eq!(report.process(&far), Err(Error::NoRuleFired { output: 0 }));
    let mut default = engine(
        Defuzzifier::Centroid(Integration::Exact),
        NoFire::Default(0.25),
        -1.0,
        1.0,
    );
    assert_eq!(default.process(&far), Ok([0.25]));
    let mut hold = engine(
        Defuzzifier::Centroid(Integration::Exact),
        NoFire::HoldPrevious(-0.5),
        -1.0,
        1.0,
    );
    assert_eq!(hold.process(&far), Ok([-0.5]));
    let [y] = hold.process(&[H, 0.0]).unwrap();
    assert_eq!(hold.process(&far), Ok([y]));
    for d in [
        Defuzzifier::Bisector(Integration::Midpoint(100)),
        Defuzzifier::MeanOfMaximum(Integration::Grid(101)),
        Defuzzifier::LargestOfMaximum(Integration::Exact),
    ] {
        let mut e = engine(d, NoFire::Default(0.0), -1.0, 1.0);
        assert_eq!(e.process(&far), Ok([0.0]), "{d:?}");
    }
}

#[test]
fn a_single_active_rule_gives_its_consequent_shape() {
    // s = 1/3 (PS) and ds = 0 (Z) fire only rule (4, 3) with degree 1 -> NS, peak -1/3.
    for d in [
        Defuzzifier::Centroid(Integration::Exact),
        Defuzzifier::Bisector(Integration::Exact),
        Defuzzifier::MeanOfMaximum(Integration::Exact),
        Defuzzifier::SmallestOfMaximum(Integration::Exact),
        Defuzzifier::LargestOfMaximum(Integration::Exact),
    ] {
        let mut e = engine(d, NoFire::Report, -1.0, 1.0);
        let [y] = e.process(&[H, 0.0]).unwrap();
        assert!((y + H).abs() < 1e-14, "{d:?}: {y}");
    }
    // Half way between PS and PM on s: two rules at 0.5 each, NS and NM clipped at 0.5.
    let mut e = engine(
        Defuzzifier::Centroid(Integration::Exact),
        NoFire::Report,
        -1.0,
        1.0,
    );
    let [y] = e.process(&[0.5, 0.0]).unwrap();
    assert!(
        (y + 0.5).abs() < 1e-14,
        "symmetric pair centres at -0.5: {y}"
    );
    let mut e = engine(
        Defuzzifier::SmallestOfMaximum(Integration::Exact),
        NoFire::Report,
        -1.0,
        1.0,
    );
    let [y] = e.process(&[0.5, 0.0]).unwrap();
    // NM = tri(-1, -2/3, -1/3) clipped at 0.5 reaches 0.5 at -5/6.
    assert!((y + 5.0 / 6.0).abs() < 1e-14, "{y}");
}

#[test]
fn entirely_negative_output_universe() {
    // scikit-fuzzy issue #188: defuzzification on a universe with no positive values.
    let mut e = engine(
        Defuzzifier::Centroid(Integration::Exact),
        NoFire::Report,
        -10.0,
        -4.0,
    );
    let [y] = e.process(&[0.0, 0.0]).unwrap(); // Z -> middle term, peak -7
    assert!((y + 7.0).abs() < 1e-12, "{y}");
    let [y] = e.process(&[H, 0.0]).unwrap(); // NS -> peak -8
    assert!((y + 8.0).abs() < 1e-12, "{y}");
    let mut grid = engine(
        Defuzzifier::Centroid(Integration::Grid(601)),
        NoFire::Report,
        -10.0,
        -4.0,
    );
    let mut mid = engine(
        Defuzzifier::Bisector(Integration::Midpoint(600)),
        NoFire::Report,
        -10.0,
        -4.0,
    );
    for x in [[0.1, -0.3], [0.7, 0.2], [-0.9, 0.95]] {
        let [a] = grid.process(&x).unwrap();
        let [b] = mid.process(&x).unwrap();
        assert!(
            (-10.0..=-4.0).contains(&a) && (-10.0..=-4.0).contains(&b),
            "{a} {b}"
        );
    }
}

#[test]
fn degenerate_terms_are_rejected_when_built() {
    assert!(matches!(
        Term::triangle(1.0, 1.0, 1.0),
        Err(Error::BadTerm { .. })
    ));
    assert!(matches!(
        Term::triangle(0.0, 2.0, 1.0),
        Err(Error::BadTerm { .. })
    ));
    assert!(matches!(
        Term::triangle(0.0, f64::NAN, 1.0),
        Err(Error::BadTerm { .. })
    ));
    assert!(matches!(
        Term::trapezoid(0.0, 0.0, 0.0, 0.0),
        Err(Error::BadTerm { .. })
    ));
    assert!(matches!(
        Term::trapezoid(0.0, 2.0, 1.0, 3.0),
        Err(Error::BadTerm { .. })
    ));
    assert!(matches!(
        Term::trapezoid(f64::NEG_INFINITY, 0.0, 1.0, 2.0),
        Err(Error::BadTerm { .. })
    ));
    assert!(Term::trapezoid(f64::NEG_INFINITY, f64::NEG_INFINITY, 1.0, 2.0).is_ok());
    assert!(matches!(
        Term::gaussian(0.0, 0.0),
        Err(Error::BadTerm { .. })
    ));
    assert!(matches!(
        Term::gaussian(0.0, -1.0),
        Err(Error::BadTerm { .. })
    ));
    assert!(matches!(
        Term::gaussian_product(0.0, 1.0, 1.0, 0.0),
        Err(Error::BadTerm { .. })
    ));
    assert!(matches!(
        Term::bell(0.0, 0.0, 1.0),
        Err(Error::BadTerm { .. })
    ));
    assert!(matches!(
        Term::sigmoid(0.0, 0.0),
        Err(Error::BadTerm { .. })
    ));
    assert!(matches!(
        Term::constant(f64::INFINITY),
        Err(Error::BadTerm { .. })
    ));
    assert!(matches!(
        Term::<f64>::linear(&[]),
        Err(Error::Capacity { .. })
    ));
    assert!(matches!(
        InputVariable::<f64, 3>::new(1.0, 1.0),
        Err(Error::BadRange { .. })
    ));
    assert!(matches!(
        InputVariable::<f64, 3>::new(0.0, f64::NAN),
        Err(Error::BadRange { .. })
    ));
    let e = Term::triangle(0.0, 2.0, 1.0).unwrap_err();
    assert!(e.to_string().contains("triangle"), "{e}");
}

#[test]
fn non_finite_inputs_are_errors() {
    let mut e = engine(
        Defuzzifier::Centroid(Integration::Exact),
        NoFire::Default(0.0),
        -1.0,
        1.0,
    );
    assert!(
        matches!(e.process(&[0.0, f64::NAN]), Err(Error::NonFinite { what: "input", index: 1, value }) if value.is_nan())
    );
    assert!(matches!(
        e.process(&[f64::INFINITY, 0.0]),
        Err(Error::NonFinite { index: 0, .. })
    ));
    let basis = FuzzyBasis::<f64, 1, 7>::triangular_partition(-1.0, 1.0).unwrap();
    assert!(matches!(
        basis.evaluate(&[0.0; 7], &[f64::NAN]),
        Err(Error::NonFinite { .. })
    ));
}

#[test]
fn capacities_indices_and_readiness() {
    let mut e = engine(
        Defuzzifier::Centroid(Integration::Exact),
        NoFire::Report,
        -1.0,
        1.0,
    );
    assert!(matches!(
        e.add_rule(Rule::and([0, 0], [0])),
        Err(Error::Capacity {
            what: "rule",
            capacity: 49
        })
    ));
    let input = InputVariable::<f64, 2>::new(-1.0, 1.0)
        .unwrap()
        .term(Term::triangle(-1.0, 0.0, 1.0).unwrap())
        .unwrap();
    assert!(matches!(
        input
            .term(Term::triangle(-1.0, 0.0, 1.0).unwrap())
            .unwrap()
            .term(Term::triangle(-1.0, 0.0, 1.0).unwrap()),
        Err(Error::Capacity { .. })
    ));
    let out = OutputVariable::<f64, 2>::new(
        -1.0,
        1.0,
        Aggregation::SNorm(SNorm::Maximum),
        Defuzzifier::Centroid(Integration::Exact),
        NoFire::Report,
    )
    .unwrap()
    .term(Term::gaussian(0.0, 0.3).unwrap())
    .unwrap();
    let mut g =
        Engine::<f64, 1, 1, 2, 4>::new(EngineKind::Mamdani, Operators::default(), [input], [out])
            .unwrap();
    assert!(matches!(
        g.is_ready(),
        Err(Error::NotReady { reason: "no rules" })
    ));
    assert!(matches!(
        g.add_rule(Rule::and([3], [0])),
        Err(Error::BadIndex {
            what: "input term",
            ..
        })
    ));
    assert!(matches!(
        g.add_rule(Rule::and([0], [0]).weight(1.5)),
        Err(Error::BadParameter { .. })
    ));
    g.add_rule(Rule::and([0], [0])).unwrap();
    assert!(
        matches!(g.process(&[0.0]), Err(Error::NotReady { .. })),
        "exact needs piecewise-linear output terms"
    );
    assert!(matches!(
        OutputVariable::<f64, 2>::new(
            0.0,
            1.0,
            Aggregation::Minimum,
            Defuzzifier::Centroid(Integration::Midpoint(0)),
            NoFire::Report
        ),
        Err(Error::BadParameter { .. })
    ));
    let ops = Operators {
        activation: Activation::Threshold(1.5),
        ..Operators::default()
    };
    assert!(matches!(
        Engine::<f64, 1, 1, 2, 4>::new(EngineKind::Mamdani, ops, [input], [out]),
        Err(Error::BadParameter { .. })
    ));
}

#[test]
fn threshold_activation_drops_weak_rules() {
    let mut input = InputVariable::<f64, 7>::new(-1.0, 1.0).unwrap();
    let mut output = OutputVariable::<f64, 7>::new(
        -1.0,
        1.0,
        Aggregation::SNorm(SNorm::Maximum),
        Defuzzifier::Centroid(Integration::Exact),
        NoFire::Report,
    )
    .unwrap();
    for t in partition::<7>(-1.0, 1.0) {
        input = input.term(t).unwrap();
        output = output.term(t).unwrap();
    }
    let ops = Operators {
        activation: Activation::Threshold(0.6),
        ..Operators::default()
    };
    let mut e =
        Engine::<f64, 1, 1, 7, 7>::new(EngineKind::Mamdani, ops, [input], [output]).unwrap();
    for k in 0..7u8 {
        e.add_rule(Rule::and([k], [k])).unwrap();
    }
    // x = 0.1: Z fires at 0.7, PS at 0.3 (dropped) -> the full Z triangle, centroid 0... clipped at 0.7.
    let [y] = e.process(&[0.1]).unwrap();
    assert!(y.abs() < 1e-14, "{y}");
}

#[test]
fn f32_engine_matches_f64() {
    let mut e64 = engine(
        Defuzzifier::Centroid(Integration::Exact),
        NoFire::Report,
        -1.0,
        1.0,
    );
    let mut input = InputVariable::<f32, 7>::new(-1.0, 1.0).unwrap();
    let mut output = OutputVariable::<f32, 7>::new(
        -1.0,
        1.0,
        Aggregation::SNorm(SNorm::Maximum),
        Defuzzifier::Centroid(Integration::Exact),
        NoFire::Report,
    )
    .unwrap();
    for k in 0..7 {
        let p = -1.0 + k as f32 / 3.0;
        let t = Term::triangle(p - 1.0 / 3.0, p, p + 1.0 / 3.0).unwrap();
        input = input.term(t).unwrap();
        output = output.term(t).unwrap();
    }
    let mut e32 = Engine::<f32, 2, 1, 7, 49>::new(
        EngineKind::Mamdani,
        Operators::default(),
        [input, input],
        [output],
    )
    .unwrap();
    for r in e64.rules().to_vec() {
        e32.add_rule(Rule {
            antecedent: r.antecedent,
            connective: r.connective,
            consequent: r.consequent,
            weight: 1.0,
        })
        .unwrap();
    }
    for k in 0..50 {
        let x = [-0.95 + 0.037 * k as f64, 0.9 - 0.031 * k as f64];
        let [a] = e64.process(&x).unwrap();
        let [b] = e32.process(&[x[0] as f32, x[1] as f32]).unwrap();
        assert!((a - b as f64).abs() < 1e-5, "{x:?}: {a} vs {b}");
    }
}
