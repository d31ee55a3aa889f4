//! Criterion bench: 10 s of the 6-DOF PUMA 560 (with motor inertia and friction) under the
//! proposed PD + fuzzy VSC (additive, 7 terms per joint) at 1 kHz control, RK4, one plant step
//! per control period.

use criterion::{criterion_group, criterion_main, Criterion};
use fvsc::reference::Reference;
use fvsc::sim::{Integrator, Simulation};
use std::hint::black_box;

fn sim(c: &mut Criterion) {
    let plant = puma_dyn::puma560();
    let reference = Reference::Sine {
        amplitude: vec![0.5, 0.4, 0.4, 0.3, 0.3, 0.3],
        frequency: vec![0.2; 6],
        phase: vec![0.0; 6],
        offset: vec![0.0, -0.6, 0.4, 0.0, 0.3, 0.0],
    };
    let proto = fvsc_core::control::presets::puma560_pd_fvsc::<f64>().unwrap();
    let sim = || Simulation {
        plant: &plant,
        reference: &reference,
        duration: 10.0,
        control_dt: 1e-3,
        integrator: Integrator::Rk4 { substeps: 1 },
        q0: None,
        qd0: None,
        noise: None,
        load: None,
        measurement_noise: None,
        speed_limit: 100.0,
    };
    let mut group = c.benchmark_group("sim");
    group.sample_size(10);
    group.bench_function("puma560_6dof_10s_1khz_rk4_pd_fvsc", |b| {
        b.iter(|| {
            let mut ctrl = proto;
            let mut s = sim();
            black_box(s.run::<6>(&mut ctrl, None).map(|r| r.t.len()))
        })
    });
    let (kp, kv) = fvsc_core::control::presets::PUMA560_PD;
    let pd = fvsc_core::control::pd::Pd::new(kp, kv, [f64::INFINITY; 6]).unwrap();
    group.bench_function("puma560_6dof_10s_1khz_rk4_pd", |b| {
        b.iter(|| {
            let mut ctrl = pd;
            let mut s = sim();
            black_box(s.run::<6>(&mut ctrl, None).map(|r| r.t.len()))
        })
    });
    group.finish();
}

criterion_group!(benches, sim);
criterion_main!(benches);
