//! The fvsc-core fuzzy engine against pyfuzzylite and scikit-fuzzy on the same systems.
//! Fixtures: `scripts/gen_fuzzy_fixtures.py`.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    clippy::indexing_slicing
)]

#[path = "../../../tests/common/mod.rs"]
mod common;

use common::*;
use fvsc_core::fuzzy::*;
use serde_json::Value;

type Fsmc = Engine<f64, 2, 1, 7, 49>;

const NAMES: [&str; 6] = [
    "MaxMin",
    "SumMin",
    "MaxBoundedProduct",
    "MaxDrasticProduct",
    "MaxBoundedSum",
    "MaxAlgebraicSum",
];

fn operator_set(name: &str) -> OperatorSet {
    match name {
        "MaxMin" => OperatorSet::MaxMin,
        "SumMin" => OperatorSet::SumMin,
        "MaxBoundedProduct" => OperatorSet::MaxBoundedProduct,
        "MaxDrasticProduct" => OperatorSet::MaxDrasticProduct,
        "MaxBoundedSum" => OperatorSet::MaxBoundedSum,
        "MaxAlgebraicSum" => OperatorSet::MaxAlgebraicSum,
        "MinMax" => OperatorSet::MinMax,
        _ => unreachable!(),
    }
}

fn defuzzifier(name: &str, i: Integration) -> Defuzzifier {
    match name {
        "centroid" => Defuzzifier::Centroid(i),
        "bisector" => Defuzzifier::Bisector(i),
        "mom" => Defuzzifier::MeanOfMaximum(i),
        "som" => Defuzzifier::SmallestOfMaximum(i),
        "lom" => Defuzzifier::LargestOfMaximum(i),
        _ => unreachable!(),
    }
}

/// The 49-rule fuzzy sliding-mode table, built in code; the fixture's table and terms must be
/// the library's.
fn fsmc(fx: &Value, set: OperatorSet, d: Defuzzifier) -> Fsmc {
    let table = &fx["rule_table"];
    for i in 0..7u8 {
        for j in 0..7u8 {
            assert_eq!(
                table[i as usize][j as usize].as_u64().unwrap() as u8,
                library::fsmc_consequent(i, j)
            );
        }
    }
    let peaks = vec_of(&fx["peaks"]);
    let h = fx["half_width"].as_f64().unwrap();
    for (t, p) in library::seven_triangles::<f64>().unwrap().iter().zip(peaks) {
        assert_eq!(*t, Term::triangle(p - h, p, p + h).unwrap());
    }
    library::fsmc49(set, d, NoFire::Report).unwrap()
}

fn run(e: &mut Fsmc, x: [f64; 2]) -> Option<f64> {
    match e.process(&x) {
        Ok([y]) => Some(y),
        Err(fvsc_core::Error::NoRuleFired { .. }) => None,
        Err(other) => panic!("{other}"),
    }
}

fn inputs(fx: &Value) -> Vec<[f64; 2]> {
    mat_of(&fx["inputs"])
        .into_iter()
        .map(|p| [p[0], p[1]])
        .collect()
}

fn opt(v: &Value) -> Option<f64> {
    v.as_f64()
}

#[test]
fn midpoint_mode_equals_fuzzylite() {
    let fx = load_json("tests/fixtures/fuzzy/fsmc49.json");
    let res = fx["resolution"].as_u64().unwrap() as u32;
    let mut compared = 0;
    let mut empty = 0;
    for name in NAMES {
        for d in ["centroid", "bisector", "mom", "som", "lom"] {
            let want = fx["fuzzylite"][format!("{name}/{d}")].as_array().unwrap();
            let mut e = fsmc(
                &fx,
                operator_set(name),
                defuzzifier(d, Integration::Midpoint(res)),
            );
            for (x, w) in inputs(&fx).iter().zip(want) {
                let got = run(&mut e, *x);
                match (got, opt(w)) {
                    (Some(g), Some(w)) => {
                        assert!(
                            (g - w).abs() <= 1e-9,
                            "{name}/{d} at {x:?}: ours {g}, fuzzylite {w}"
                        );
                        compared += 1;
                    }
                    (None, None) => {}
                    // fuzzylite's maximum-based defuzzifiers return a point even for a set that
                    // is zero at every sample; we report "nothing fired" instead.
                    (None, Some(_)) if ["mom", "som", "lom"].contains(&d) => empty += 1,
                    (g, w) => panic!("{name}/{d} at {x:?}: ours {g:?}, fuzzylite {w:?}"),
                }
            }
        }
    }
    assert!(compared > 2000, "{compared}");
    eprintln!("midpoint vs fuzzylite: {compared} equal, {empty} empty sets where fuzzylite still returns a point");
}

#[test]
fn grid_mode_equals_scikit_fuzzy() {
    let fx = load_json("tests/fixtures/fuzzy/fsmc49.json");
    let grid = fx["grid"].as_u64().unwrap() as u32;
    let mut compared = 0;
    for (key, want) in fx["skfuzzy_grid"].as_object().unwrap() {
        let (name, d) = key.split_once('/').unwrap();
        let mut e = fsmc(
            &fx,
            operator_set(name),
            defuzzifier(d, Integration::Grid(grid)),
        );
        for (x, w) in inputs(&fx).iter().zip(want.as_array().unwrap()) {
            match (run(&mut e, *x), opt(w)) {
                (Some(g), Some(w)) => {
                    assert!(
                        (g - w).abs() <= 1e-9,
                        "{key} at {x:?}: ours {g}, skfuzzy {w}"
                    );
                    compared += 1;
                }
                (None, None) => {}
                (g, w) => panic!("{key} at {x:?}: ours {g:?}, skfuzzy {w:?}"),
            }
        }
    }
    assert!(compared > 1500, "{compared}");
}

/// Exact centroid and bisector against the peers' sampled answers.
///
/// Bound: a sampled rule is exact on every cell where the aggregated set is linear, so its
/// error comes only from the cells holding one of the set's kinks: O(κ Δ²) per kink for the
/// midpoint and trapezoid rules, κ the slope change (≤ 2·3 here: triangles of half-width 1/3).
/// With at most ~30 kinks inside the universe that is ≤ 30·6·Δ²/8 ≈ 22 Δ² of area; dividing by
/// the smallest areas met (~0.05) gives the 500·Δ² used below (2e-3 at fuzzylite's Δ = 0.002,
/// 5e-2 at scikit-fuzzy's Δ = 0.01). fuzzylite's bisector is a two-sided sweep that stops
/// inside a cell and interpolates between the two sweep points: first order, so its bound is
/// one cell, Δ. Convergence is checked too: at 64× fuzzylite's resolution our midpoint
/// centroid (and our polygon-rule bisector) must be 20× closer to the exact one (the per-kink constant moves with
/// the kinks' positions in their cells, so step-to-step ratios are not a clean 16).
#[test]
fn exact_centroid_and_bisector_agree_with_the_peers_within_discretisation() {
    let fx = load_json("tests/fixtures/fuzzy/fsmc49.json");
    let res = fx["resolution"].as_u64().unwrap() as u32;
    let dx_fl = 2.0 / res as f64;
    let mut worst: f64 = 0.0;
    for name in [
        "MaxMin",
        "SumMin",
        "MaxBoundedProduct",
        "MaxBoundedSum",
        "MaxAlgebraicSum",
    ] {
        for d in ["centroid", "bisector"] {
            let want = fx["fuzzylite"][format!("{name}/{d}")].as_array().unwrap();
            let mut exact = fsmc(&fx, operator_set(name), defuzzifier(d, Integration::Exact));
            // Refinement: midpoint for the centroid; for the bisector the second-order polygon rule.
            let fine_rule = if d == "bisector" {
                Integration::Grid(64 * res + 1)
            } else {
                Integration::Midpoint(64 * res)
            };
            let mut fine = fsmc(&fx, operator_set(name), defuzzifier(d, fine_rule));
            for (k, (x, w)) in inputs(&fx).iter().zip(want).enumerate() {
                let (Some(g), Some(w)) = (run(&mut exact, *x), opt(w)) else {
                    continue;
                };
                let err = (g - w).abs();
                worst = worst.max(err);
                let bound = if d == "bisector" {
                    dx_fl
                } else {
                    500.0 * dx_fl * dx_fl
                };
                assert!(
                    err <= bound,
                    "{name}/{d} at {x:?}: exact {g}, fuzzylite {w}"
                );
                if k % 10 == 0 {
                    let f = run(&mut fine, *x).unwrap();
                    assert!(
                        (g - f).abs() <= err / 20.0 + 1e-10,
                        "{name}/{d} at {x:?}: refining did not converge ({err:e} -> {:e})",
                        (g - f).abs()
                    );
                }
            }
        }
    }
    // Min-Max has no pyfuzzylite counterpart: exact against scikit-fuzzy's grid answer.
    let dx_grid = 2.0 / (fx["grid"].as_u64().unwrap() as f64 - 1.0);
    for d in ["centroid", "bisector"] {
        let mut exact = fsmc(&fx, OperatorSet::MinMax, defuzzifier(d, Integration::Exact));
        for (x, w) in inputs(&fx).iter().zip(
            fx["skfuzzy_grid"][format!("MinMax/{d}")]
                .as_array()
                .unwrap(),
        ) {
            let (Some(g), Some(w)) = (run(&mut exact, *x), opt(w)) else {
                continue;
            };
            assert!(
                (g - w).abs() <= 500.0 * dx_grid * dx_grid,
                "MinMax/{d} at {x:?}: exact {g}, skfuzzy grid {w}"
            );
        }
    }
    let sk = &fx["skfuzzy_ctrl"];
    let dx_sk = 2.0 / (fx["grid"].as_u64().unwrap() as f64 - 1.0);
    for d in ["centroid", "bisector"] {
        let mut exact = fsmc(&fx, OperatorSet::MaxMin, defuzzifier(d, Integration::Exact));
        for (x, w) in inputs(&fx)
            .iter()
            .zip(sk[format!("MaxMin/{d}")].as_array().unwrap())
        {
            let x = [x[0].clamp(-1.0, 1.0), x[1].clamp(-1.0, 1.0)];
            let (Some(g), Some(w)) = (run(&mut exact, x), opt(w)) else {
                continue;
            };
            assert!(
                (g - w).abs() <= 500.0 * dx_sk * dx_sk,
                "skfuzzy ctrl {d} at {x:?}: exact {g}, skfuzzy {w}"
            );
        }
    }
    eprintln!("worst |exact - fuzzylite(midpoint {res})| = {worst:e}");
}

/// Exact smallest/largest/mean of maximum against scikit-fuzzy's grid samples: within one
/// sample wherever the maximum is unique up to a near-tie. With max aggregation every case
/// must agree; with sum aggregations two separated maxima can differ by less than the grid
/// resolves, so a sample picks the other one: those are counted and reported.
#[test]
fn exact_maxima_agree_with_the_peers_within_a_sample() {
    let fx = load_json("tests/fixtures/fuzzy/fsmc49.json");
    let dx = 2.0 / (fx["grid"].as_u64().unwrap() as f64 - 1.0);
    for name in ["MaxMin", "SumMin", "MaxBoundedProduct", "MaxBoundedSum"] {
        let mut ties = 0;
        for d in ["som", "lom", "mom"] {
            let want = fx["skfuzzy_grid"][format!("{name}/{d}")]
                .as_array()
                .unwrap();
            let mut exact = fsmc(&fx, operator_set(name), defuzzifier(d, Integration::Exact));
            for (x, w) in inputs(&fx).iter().zip(want) {
                let (Some(g), Some(w)) = (run(&mut exact, *x), opt(w)) else {
                    continue;
                };
                if (g - w).abs() > dx {
                    assert!(
                        !name.starts_with("Max"),
                        "{name}/{d} at {x:?}: exact {g}, skfuzzy grid {w}"
                    );
                    ties += 1;
                }
            }
        }
        eprintln!("{name}: {ties} near-tie maxima resolved differently by the grid");
    }
}

#[test]
fn sugeno_equals_fuzzylite() {
    let fx = load_json("tests/fixtures/fuzzy/sugeno.json");
    let g = mat_of(&fx["gauss"]);
    let consts = mat_of(&fx["constants"]);
    let lin = fx["linear"].as_array().unwrap();
    for order in [0, 1] {
        for d in ["WeightedAverage", "WeightedSum"] {
            let mut input = InputVariable::<f64, 9>::new(-2.0, 2.0).unwrap();
            for t in &g {
                input = input.term(Term::gaussian(t[0], t[1]).unwrap()).unwrap();
            }
            let defuzz = if d == "WeightedSum" {
                Defuzzifier::WeightedSum
            } else {
                Defuzzifier::WeightedAverage
            };
            let mut output = OutputVariable::new(
                -5.0,
                5.0,
                Aggregation::SNorm(SNorm::Maximum),
                defuzz,
                NoFire::Report,
            )
            .unwrap();
            for i in 0..3 {
                for j in 0..3 {
                    let term = if order == 0 {
                        Term::constant(consts[i][j])
                    } else {
                        Term::linear(&vec_of(&lin[i][j]))
                    };
                    output = output.term(term.unwrap()).unwrap();
                }
            }
            let mut e = Engine::<f64, 2, 1, 9, 9>::new(
                EngineKind::Sugeno,
                Operators::default(),
                [input, input],
                [output],
            )
            .unwrap();
            for i in 0..3u8 {
                for j in 0..3u8 {
                    e.add_rule(Rule::and([i, j], [3 * i + j])).unwrap();
                }
            }
            let want = vec_of(&fx["fuzzylite"][format!("order{order}/{d}")]);
            for (x, w) in mat_of(&fx["inputs"]).iter().zip(want) {
                let [y] = e.process(&[x[0], x[1]]).unwrap();
                assert!(
                    (y - w).abs() <= 1e-12,
                    "order {order} {d} at {x:?}: {y} vs {w}"
                );
            }
        }
    }
}

#[test]
fn fuzzy_basis_equals_fuzzylite_and_scikit_fuzzy() {
    let fx = load_json("tests/fixtures/fuzzy/fbf.json");
    let g = mat_of(&fx["gauss"]);
    let theta: [f64; 9] = vec_of(&fx["theta"]).try_into().unwrap();
    let terms: [[Term<f64>; 2]; 9] = core::array::from_fn(|l| {
        let (i, j) = (l / 3, l % 3);
        [
            Term::gaussian(g[i][0], g[i][1]).unwrap(),
            Term::gaussian(g[j][0], g[j][1]).unwrap(),
        ]
    });
    let basis = FuzzyBasis::<f64, 2, 9>::new(terms).unwrap();
    let fl = vec_of(&fx["fuzzylite"]);
    let sk = vec_of(&fx["skfuzzy"]);
    let eps = mat_of(&fx["basis"]);
    for (k, x) in mat_of(&fx["inputs"]).iter().enumerate() {
        let y = basis.evaluate(&theta, &[x[0], x[1]]).unwrap();
        assert!(
            (y - fl[k]).abs() <= 1e-12 && (y - sk[k]).abs() <= 1e-12,
            "{y} vs {} / {}",
            fl[k],
            sk[k]
        );
        let mut e = [0.0; 9];
        basis.basis(&[x[0], x[1]], &mut e);
        assert_close("basis", &e, &eps[k], 1e-14);
        assert!((e.iter().sum::<f64>() - 1.0).abs() < 1e-14);
    }
}

#[test]
fn peers_disagree_on_mean_of_maximum() {
    // fuzzylite's MeanOfMaximum averages the first plateau only; scikit-fuzzy (and MATLAB)
    // average every maximising point. Count where that changes the answer by more than a sample.
    let fx = load_json("tests/fixtures/fuzzy/fsmc49.json");
    let fl = fx["fuzzylite"]["MaxMin/mom"].as_array().unwrap();
    let sk = fx["skfuzzy_grid"]["MaxMin/mom"].as_array().unwrap();
    let differ = fl
        .iter()
        .zip(sk)
        .filter(|(a, b)| match (a.as_f64(), b.as_f64()) {
            (Some(a), Some(b)) => (a - b).abs() > 0.02,
            _ => false,
        })
        .count();
    eprintln!(
        "MaxMin/mom: fuzzylite and scikit-fuzzy differ by > 0.02 at {differ} of {} inputs",
        fl.len()
    );
}
