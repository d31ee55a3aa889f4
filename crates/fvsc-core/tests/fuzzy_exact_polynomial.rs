//! Exact integration of polynomial pieces: the algebraic (probabilistic) sum aggregation makes
//! the aggregated set `1 − Π(1 − ℓᵢ)` on each cell, a polynomial, which the engine integrates
//! in closed form (Bernstein form), splits by exact bisection of its cumulative polynomial and
//! maximises at cell ends (log-concavity). Checked by refinement: the midpoint rule at growing
//! resolution must converge to the exact answer, at its own order.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    clippy::indexing_slicing
)]

use fvsc_core::fuzzy::*;

type Fsmc = Engine<f64, 2, 1, 7, 49>;

/// The 49-rule table under `implication` and `aggregation`.
fn table(implication: Implication, aggregation: Aggregation, d: Defuzzifier) -> Fsmc {
    library::fsmc49_with(implication, aggregation, d, NoFire::Report).unwrap()
}

fn with(i: Integration, kind: &str) -> Defuzzifier {
    match kind {
        "centroid" => Defuzzifier::Centroid(i),
        "bisector" => Defuzzifier::Bisector(i),
        "mom" => Defuzzifier::MeanOfMaximum(i),
        "som" => Defuzzifier::SmallestOfMaximum(i),
        _ => Defuzzifier::LargestOfMaximum(i),
    }
}

/// A seeded grid of inputs inside the universe, off the terms' vertices.
fn points() -> Vec<[f64; 2]> {
    let mut out = Vec::new();
    let mut x: u64 = 0x2545_f491_4f6c_dd1d;
    for _ in 0..60 {
        let mut next = || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x >> 11) as f64 / (1u64 << 53) as f64 * 1.9 - 0.95
        };
        out.push([next(), next()]);
    }
    out
}

const SETS: [(&str, Implication, Aggregation); 2] = [
    (
        "max_algebraic_sum (min implication, probor)",
        Implication::TNorm(TNorm::Minimum),
        Aggregation::SNorm(SNorm::AlgebraicSum),
    ),
    (
        "prod_probor (product implication, probor)",
        Implication::TNorm(TNorm::AlgebraicProduct),
        Aggregation::SNorm(SNorm::AlgebraicSum),
    ),
];

/// Centroid and bisector: the midpoint rule converges to the exact answer at its order. The
/// midpoint rule is exact on every cell where the aggregate is linear and O(κΔ²) on a cell
/// holding a kink, so the centroid's error stays under 50·Δ² at every resolution (the kinks
/// move within their cells, so step-to-step ratios are not a clean 64). The bisector is checked
/// against the second-order polygon rule (`Grid`: chords of curved cells cost O(f″Δ³) each),
/// to the same bound; fuzzylite's own midpoint bisector is first order.
#[test]
fn exact_integration_of_probor_sets_is_the_limit_of_refined_midpoint_sums() {
    let mut worst = [0.0f64; 2];
    for (name, imp, agg) in SETS {
        for (k, kind) in ["centroid", "bisector"].into_iter().enumerate() {
            let mut exact = table(imp, agg, with(Integration::Exact, kind));
            exact.is_ready().unwrap();
            for n in [1000u32, 8000, 64_000] {
                let dx = 2.0 / f64::from(n);
                let rule = if kind == "centroid" {
                    Integration::Midpoint(n)
                } else {
                    Integration::Grid(n + 1)
                };
                let bound = 50.0 * dx * dx;
                let mut sampled = table(imp, agg, with(rule, kind));
                for x in points().into_iter().take(20) {
                    let [e] = exact.process(&x).unwrap();
                    let [m] = sampled.process(&x).unwrap();
                    let err = (e - m).abs();
                    assert!(
                        err <= bound,
                        "{name}/{kind} at {x:?}, {n} samples: exact {e}, midpoint {m} (err {err:e} > {bound:e})"
                    );
                    if n == 64_000 {
                        worst[k] = worst[k].max(err);
                    }
                }
            }
        }
    }
    println!(
        "worst at 64000 samples: centroid |exact − midpoint| {:e}, bisector |exact − polygon| {:e}",
        worst[0], worst[1]
    );
}

/// Maximum-based defuzzifiers: the exact maximum is the largest value anywhere, so no sample
/// exceeds the set's value at the exact smallest/largest maximum, and the samples' maximiser
/// lies within one cell of it.
#[test]
fn exact_maxima_of_probor_sets_bound_every_sample() {
    for (name, imp, agg) in SETS {
        for kind in ["som", "lom", "mom"] {
            let mut exact = table(imp, agg, with(Integration::Exact, kind));
            let mut fine = table(imp, agg, with(Integration::Midpoint(64_000), kind));
            for x in points() {
                let [e] = exact.process(&x).unwrap();
                let [f] = fine.process(&x).unwrap();
                // The plateau or peak is found to within one fine cell (2/64000), or — for mom
                // over two disjoint maxima — both rules pick the same two ends.
                assert!(
                    (e - f).abs() <= 2.0 / 64_000.0 + 1e-12,
                    "{name}/{kind} at {x:?}: exact {e}, midpoint {f}"
                );
            }
        }
    }
}

/// Einstein and Hamacher operators are rational, not polynomial: exact integration still refuses
/// them by name, and sampled integration runs them.
#[test]
fn rational_operators_are_refused_for_exact_integration_only() {
    let e = table(
        Implication::TNorm(TNorm::Minimum),
        Aggregation::SNorm(SNorm::EinsteinSum),
        Defuzzifier::Centroid(Integration::Exact),
    );
    assert!(e
        .is_ready()
        .unwrap_err()
        .to_string()
        .contains("aggregation"));
    let mut e = table(
        Implication::TNorm(TNorm::HamacherProduct),
        Aggregation::SNorm(SNorm::Maximum),
        Defuzzifier::Centroid(Integration::Midpoint(200)),
    );
    assert!(e.process(&[0.1, 0.2]).is_ok());
}
