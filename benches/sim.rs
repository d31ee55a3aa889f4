//! Criterion bench: 10 s of the 6-DOF PUMA 560 (with motor inertia and friction) under the
//! proposed PD + fuzzy VSC (additive, 7 terms per joint) at 1 kHz control, RK4, one plant step
//! per control period.

use criterion::{criterion_group, criterion_main, Criterion};
use fvsc_sim::{Integrator, Record, Simulation};
use std::hint::black_box;

fn sim(c: &mut Criterion) {
    let plant = puma_dyn::puma560();
    let reference = fvsc_sim::scenario::puma560_sine();
    let proto = fvsc_core::control::presets::puma560_pd_fvsc::<f64>().unwrap();
    let sim = || {
        Simulation::new(&plant, &reference, 10.0, 1e-3)
            .integrator(Integrator::Rk4 { substeps: 1 })
            .speed_limit(100.0)
    };
    let mut group = c.benchmark_group("sim");
    group.sample_size(10);
    group.bench_function("puma560_6dof_10s_1khz_rk4_pd_fvsc", |b| {
        b.iter(|| {
            let mut ctrl = proto;
            black_box(sim().run::<6>(&mut ctrl, None).map(|r| r.steps))
        })
    });
    group.bench_function("puma560_6dof_10s_1khz_rk4_pd_fvsc_metrics_only", |b| {
        b.iter(|| {
            let mut ctrl = proto;
            let s = sim().record(Record::MetricsOnly);
            black_box(s.run::<6>(&mut ctrl, None).map(|r| r.steps))
        })
    });
    let (kp, kv) = fvsc_core::control::presets::PUMA560_PD;
    let pd = fvsc_core::control::pd::Pd::new(kp, kv, [f64::INFINITY; 6]).unwrap();
    group.bench_function("puma560_6dof_10s_1khz_rk4_pd", |b| {
        b.iter(|| {
            let mut ctrl = pd;
            black_box(sim().run::<6>(&mut ctrl, None).map(|r| r.steps))
        })
    });
    group.finish();
}

criterion_group!(benches, sim);
criterion_main!(benches);
