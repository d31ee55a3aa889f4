//! Criterion benches of puma-dyn on the PUMA 560: the 6-DOF arm (rigid, as Pinocchio sees the
//! URDF) and the paper's 3-DOF plant (wrist locked), each with its generated kernel and with the
//! generic algorithms (`_generic`). Inputs are seeded; the timed closure
//! cycles through 256 precomputed states. `_payloads`: the actuated arms with a payload per
//! state, on their plant kernels.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use puma_dyn::{nalgebra, Data, Model};
use std::hint::black_box;

const STATES: usize = 256;

fn states(n: usize, seed: u64) -> Vec<Vec<f64>> {
    let mut s = seed;
    (0..STATES)
        .map(|_| {
            (0..n)
                .map(|_| {
                    s = s
                        .wrapping_mul(6364136223846793005)
                        .wrapping_add(1442695040888963407);
                    ((s >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
                })
                .collect()
        })
        .collect()
}

fn bench_model(c: &mut Criterion, label: &str, model: &Model) {
    let n = model.nv();
    let (q, v, a) = (states(n, 1), states(n, 2), states(n, 3));
    let mut data = Data::new(model);
    let mut group = c.benchmark_group(label);
    let mut k = 0usize;
    let mut next = || {
        k = (k + 1) % STATES;
        k
    };
    group.bench_function(BenchmarkId::new("rnea", n), |b| {
        b.iter(|| {
            let i = next();
            black_box(puma_dyn::rnea(model, &mut data, &q[i], &v[i], &a[i]).is_ok())
        })
    });
    group.bench_function(BenchmarkId::new("crba", n), |b| {
        b.iter(|| black_box(puma_dyn::crba(model, &mut data, &q[next()]).is_ok()))
    });
    group.bench_function(BenchmarkId::new("aba", n), |b| {
        b.iter(|| {
            let i = next();
            black_box(puma_dyn::aba(model, &mut data, &q[i], &v[i], &a[i]).is_ok())
        })
    });
    group.bench_function(BenchmarkId::new("forward_dynamics", n), |b| {
        b.iter(|| {
            let i = next();
            black_box(puma_dyn::forward_dynamics(model, &mut data, &q[i], &v[i], &a[i]).is_ok())
        })
    });
    group.bench_function(BenchmarkId::new("gravity", n), |b| {
        b.iter(|| black_box(puma_dyn::gravity(model, &mut data, &q[next()]).is_ok()))
    });
    group.bench_function(BenchmarkId::new("forward_kinematics", n), |b| {
        b.iter(|| black_box(puma_dyn::forward_kinematics(model, &mut data, &q[next()]).is_ok()))
    });
    group.bench_function(BenchmarkId::new("jacobian", n), |b| {
        b.iter(|| black_box(puma_dyn::jacobian(model, &mut data, &q[next()]).is_ok()))
    });
    group.bench_function(BenchmarkId::new("coriolis_matrix", n), |b| {
        b.iter(|| {
            let i = next();
            black_box(puma_dyn::coriolis_matrix(model, &mut data, &q[i], &v[i]).is_ok())
        })
    });
    // All 256 states in one call, eight per SIMD group; criterion reports the time per call.
    let flat = |x: &[Vec<f64>]| x.concat();
    let (qf, vf, af) = (flat(&q), flat(&v), flat(&a));
    let mut tau = vec![0.0; STATES * n];
    let mut batch = puma_dyn::RneaBatchData::new(model);
    group.bench_function(BenchmarkId::new("rnea_batch_256", n), |b| {
        b.iter(|| {
            black_box(puma_dyn::rnea_batch(model, &mut batch, &qf, &vf, &af, &mut tau).is_ok())
        })
    });
    let mut qdd = vec![0.0; STATES * n];
    let mut abatch = puma_dyn::AbaBatchData::new(model);
    group.bench_function(BenchmarkId::new("aba_batch_256", n), |b| {
        b.iter(|| {
            black_box(puma_dyn::aba_batch(model, &mut abatch, &qf, &vf, &af, &mut qdd).is_ok())
        })
    });
    group.finish();
}

/// Plants that differ (a payload per state, as in a Monte Carlo): `aba` on one of them with its
/// plant kernel and generic, and 256 states on eight plants through `aba_batch_each`.
fn bench_plants(c: &mut Criterion, label: &str, base: &Model) {
    let plants: Vec<Model> = (0..8)
        .map(|k| {
            let com = nalgebra::Vector3::new(0.0, 0.0, 0.05);
            let inertia = nalgebra::Matrix3::zeros();
            base.with_payload(0.5 + 0.6 * k as f64, com, inertia)
                .expect("valid payload")
        })
        .collect();
    assert!(plants.iter().all(|p| p.plant_kernel().is_some()));
    let n = base.nv();
    let (q, v, a) = (states(n, 1), states(n, 2), states(n, 3));
    let mut group = c.benchmark_group(label);
    for (name, model) in [
        ("aba", plants[3].clone()),
        ("aba_generic", plants[3].generic()),
    ] {
        let mut data = Data::new(&model);
        let mut k = 0;
        group.bench_function(BenchmarkId::new(name, n), |b| {
            b.iter(|| {
                k = (k + 1) % STATES;
                black_box(puma_dyn::aba(&model, &mut data, &q[k], &v[k], &a[k]).is_ok())
            })
        });
    }
    let rows: Vec<&Model> = (0..STATES).map(|r| &plants[r % 8]).collect();
    let (qf, vf, af) = (q.concat(), v.concat(), a.concat());
    let mut qdd = vec![0.0; STATES * n];
    let mut batch = puma_dyn::AbaBatchData::new(base);
    group.bench_function(BenchmarkId::new("aba_batch_each_256", n), |b| {
        b.iter(|| {
            let r = puma_dyn::aba_batch_each(&rows, &mut batch, &qf, &vf, &af, &mut qdd);
            black_box(r.is_ok())
        })
    });
    group.finish();
}

fn dynamics(c: &mut Criterion) {
    // The built-in models carry their generated kernels (rnea, crba, aba, aba_batch use
    // them); `.generic()` times the generic algorithms on the same parameters.
    let full = puma_dyn::puma560_rigid();
    let reduced = puma_dyn::puma560_three_dof([0.0; 3], false).expect("valid lock");
    assert!(full.kernel().is_some() && reduced.kernel().is_some());
    bench_model(c, "puma560_6dof", &full);
    bench_model(c, "puma560_3dof", &reduced);
    bench_model(c, "puma560_6dof_generic", &full.generic());
    bench_model(c, "puma560_3dof_generic", &reduced.generic());
    // The actuated arm, whose kernel has lanes (AVX-512, AVX2, NEON: the simulators' plant).
    let actuated = puma_dyn::puma560();
    bench_model(c, "puma560_6dof_actuated", &actuated);
    // The actuated arms with a payload per state: their plant kernels.
    bench_plants(c, "puma560_6dof_payloads", &actuated);
    let paper = puma_dyn::puma560_three_dof([0.0; 3], true).expect("valid lock");
    bench_plants(c, "puma560_3dof_payloads", &paper);
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(50).warm_up_time(std::time::Duration::from_millis(500)).measurement_time(std::time::Duration::from_secs(2));
    targets = dynamics
}
criterion_main!(benches);
