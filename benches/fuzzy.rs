//! Criterion benches of the fuzzy engine: one crisp evaluation of the 49-rule Mamdani
//! fuzzy sliding-mode table (exact centroid, and fuzzylite's midpoint rule at 100 samples),
//! of a 9-rule zero-order Sugeno system, and of Gaussian fuzzy basis functions.

use criterion::{criterion_group, criterion_main, Criterion};
use fvsc_core::fuzzy::*;
use std::hint::black_box;

fn inputs(n: usize) -> Vec<[f64; 2]> {
    let mut s = 7u64;
    (0..n)
        .map(|_| {
            let mut r = || {
                s = s
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                ((s >> 11) as f64 / (1u64 << 53) as f64) * 2.2 - 1.1
            };
            [r(), r()]
        })
        .collect()
}

fn sugeno() -> Engine<f64, 2, 1, 9, 9> {
    let g = [(-1.0, 0.4), (0.0, 0.4), (1.0, 0.4)];
    let mut input = InputVariable::new(-2.0, 2.0).unwrap();
    for (m, s) in g {
        input = input.term(Term::gaussian(m, s).unwrap()).unwrap();
    }
    let mut output = OutputVariable::new(
        -5.0,
        5.0,
        Aggregation::SNorm(SNorm::Maximum),
        Defuzzifier::WeightedAverage,
        NoFire::Default(0.0),
    )
    .unwrap();
    for k in 0..9 {
        output = output
            .term(Term::constant(-1.0 + 0.25 * k as f64).unwrap())
            .unwrap();
    }
    let mut e = Engine::new(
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
    e
}

fn fuzzy(c: &mut Criterion) {
    let xs = inputs(256);
    let mut k = 0usize;
    let mut next = move || {
        k = (k + 1) % 256;
        k
    };
    let mut group = c.benchmark_group("fuzzy");
    let mut exact = library::fsmc49::<f64>(
        OperatorSet::MaxMin,
        Defuzzifier::Centroid(Integration::Exact),
        NoFire::Default(0.0),
    )
    .unwrap();
    group.bench_function("mamdani49_exact_centroid", |b| {
        b.iter(|| black_box(exact.process(&xs[next()])))
    });
    let mut exact_b = library::fsmc49::<f64>(
        OperatorSet::MaxMin,
        Defuzzifier::Bisector(Integration::Exact),
        NoFire::Default(0.0),
    )
    .unwrap();
    group.bench_function("mamdani49_exact_bisector", |b| {
        b.iter(|| black_box(exact_b.process(&xs[next()])))
    });
    let mut exact32 = library::fsmc49::<f32>(
        OperatorSet::MaxMin,
        Defuzzifier::Centroid(Integration::Exact),
        NoFire::Default(0.0),
    )
    .unwrap();
    let xs32: Vec<[f32; 2]> = xs.iter().map(|x| [x[0] as f32, x[1] as f32]).collect();
    group.bench_function("mamdani49_exact_centroid_f32", |b| {
        b.iter(|| black_box(exact32.process(&xs32[next()])))
    });
    // The polynomial-piece sets: probor aggregation under min and product implication.
    let mut probor = library::fsmc49::<f64>(
        OperatorSet::MaxAlgebraicSum,
        Defuzzifier::Centroid(Integration::Exact),
        NoFire::Default(0.0),
    )
    .unwrap();
    group.bench_function("mamdani49_max_algebraic_sum_exact_centroid", |b| {
        b.iter(|| black_box(probor.process(&xs[next()])))
    });
    let mut probor_b = library::fsmc49::<f64>(
        OperatorSet::MaxAlgebraicSum,
        Defuzzifier::Bisector(Integration::Exact),
        NoFire::Default(0.0),
    )
    .unwrap();
    group.bench_function("mamdani49_max_algebraic_sum_exact_bisector", |b| {
        b.iter(|| black_box(probor_b.process(&xs[next()])))
    });
    // MATLAB's prod / probor.
    let mut prod_probor = library::fsmc49_with::<f64>(
        Implication::TNorm(TNorm::AlgebraicProduct),
        Aggregation::SNorm(SNorm::AlgebraicSum),
        Defuzzifier::Centroid(Integration::Exact),
        NoFire::Default(0.0),
    )
    .unwrap();
    group.bench_function("mamdani49_prod_probor_exact_centroid", |b| {
        b.iter(|| black_box(prod_probor.process(&xs[next()])))
    });
    let mut mid = library::fsmc49::<f64>(
        OperatorSet::MaxMin,
        Defuzzifier::Centroid(Integration::Midpoint(100)),
        NoFire::Default(0.0),
    )
    .unwrap();
    group.bench_function("mamdani49_midpoint100_centroid", |b| {
        b.iter(|| black_box(mid.process(&xs[next()])))
    });
    let mut sug = sugeno();
    group.bench_function("sugeno9_weighted_average", |b| {
        b.iter(|| black_box(sug.process(&xs[next()])))
    });
    let g = [(-1.0, 0.4), (0.0, 0.4), (1.0, 0.4)];
    let terms: [[Term<f64>; 2]; 9] = core::array::from_fn(|l| {
        [
            Term::gaussian(g[l / 3].0, g[l / 3].1).unwrap(),
            Term::gaussian(g[l % 3].0, g[l % 3].1).unwrap(),
        ]
    });
    let fbf = FuzzyBasis::<f64, 2, 9>::new(terms).unwrap();
    let theta = [0.1, -0.2, 0.3, -0.4, 0.5, -0.6, 0.7, -0.8, 0.9];
    group.bench_function("fbf_gaussian_2in_9rules", |b| {
        b.iter(|| black_box(fbf.evaluate(&theta, &xs[next()])))
    });
    let siso = FuzzyBasis::<f64, 1, 7>::triangular_partition(-1.0, 1.0).unwrap();
    let theta7 = [0.1, -0.2, 0.3, -0.4, 0.5, -0.6, 0.7];
    group.bench_function("fbf_triangular_1in_7rules", |b| {
        b.iter(|| black_box(siso.evaluate(&theta7, &[xs[next()][0]])))
    });
    group.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(50).warm_up_time(std::time::Duration::from_millis(500)).measurement_time(std::time::Duration::from_secs(2));
    targets = fuzzy
}
criterion_main!(benches);
