//! Criterion bench: 10 s of the 6-DOF PUMA 560 (with motor inertia and friction) under the
//! proposed PD + fuzzy VSC (additive, 7 terms per joint) at 1 kHz control, RK4, one plant step
//! per control period: one run on the generated model (the default for the built-in arm) and
//! on the generic algorithms, and eight runs in lock-step (SIMD lanes) on each instruction set
//! against the same eight one after the other.

use criterion::{criterion_group, criterion_main, Criterion};
use fvsc_sim::lockstep::{run_lockstep_on, LockstepRun};
use fvsc_sim::{Integrator, Record, Simulation};
use puma_dyn::Isa;
use std::hint::black_box;

fn sim(c: &mut Criterion) {
    let plant = puma_dyn::puma560();
    let generic = plant.generic();
    let reference = fvsc_sim::scenario::puma560_sine();
    let proto = fvsc_core::control::presets::puma560_pd_fvsc::<f64>().unwrap();
    let sim = |plant| {
        Simulation::new(plant, &reference, 10.0, 1e-3)
            .integrator(Integrator::Rk4 { substeps: 1 })
            .speed_limit(100.0)
    };
    let mut group = c.benchmark_group("sim");
    group.sample_size(10);
    group.bench_function("puma560_6dof_10s_1khz_rk4_pd_fvsc", |b| {
        b.iter(|| {
            let mut ctrl = proto;
            black_box(sim(&plant).run::<6>(&mut ctrl, None).map(|r| r.steps))
        })
    });
    group.bench_function("puma560_6dof_10s_1khz_rk4_pd_fvsc_generic", |b| {
        b.iter(|| {
            let mut ctrl = proto;
            black_box(sim(&generic).run::<6>(&mut ctrl, None).map(|r| r.steps))
        })
    });
    group.bench_function("puma560_6dof_10s_1khz_rk4_pd_fvsc_metrics_only", |b| {
        b.iter(|| {
            let mut ctrl = proto;
            let s = sim(&plant).record(Record::MetricsOnly);
            black_box(s.run::<6>(&mut ctrl, None).map(|r| r.steps))
        })
    });
    let (kp, kv) = fvsc_core::control::presets::PUMA560_PD;
    let pd = fvsc_core::control::pd::Pd::new(kp, kv, [f64::INFINITY; 6]).unwrap();
    group.bench_function("puma560_6dof_10s_1khz_rk4_pd", |b| {
        b.iter(|| {
            let mut ctrl = pd;
            black_box(sim(&plant).run::<6>(&mut ctrl, None).map(|r| r.steps))
        })
    });
    // Eight runs (metrics only, as a study keeps them), one after the other and in lanes.
    let eight: Vec<Simulation> = (0..8)
        .map(|_| sim(&plant).record(Record::MetricsOnly))
        .collect();
    group.bench_function("x8_one_by_one", |b| {
        b.iter(|| {
            for s in &eight {
                let mut ctrl = proto;
                black_box(s.run::<6>(&mut ctrl, None).map(|r| r.steps)).ok();
            }
        })
    });
    for (isa, label) in [
        (Isa::Avx512, "x8_lockstep_avx512"),
        (Isa::Avx2, "x8_lockstep_avx2"),
        (Isa::Portable, "x8_lockstep_portable"),
    ] {
        if !isa.available() {
            continue;
        }
        group.bench_function(label, |b| {
            b.iter(|| {
                let mut ctrls = [proto; 8];
                let runs = eight
                    .iter()
                    .zip(ctrls.iter_mut())
                    .map(|(sim, c)| LockstepRun {
                        sim,
                        controller: c,
                        model: None,
                    })
                    .collect();
                black_box(run_lockstep_on::<6>(runs, isa).len())
            })
        });
    }
    group.finish();
}

criterion_group!(benches, sim);
criterion_main!(benches);
