//! Criterion bench: 10 s of the 6-DOF PUMA 560 (with motor inertia and friction) under the
//! proposed PD + fuzzy VSC (additive, 7 terms per joint) at 1 kHz control, RK4, one plant step
//! per control period.

use criterion::{criterion_group, criterion_main, Criterion};
use fvsc::reference::Reference;
use fvsc::sim::{Integrator, Simulation};
use fvsc_core::control::adaptive::{AdaptationLaw, AdaptiveFuzzy};
use fvsc_core::control::pd_fvsc::{PdFvsc, Structure};
use std::hint::black_box;

fn sim(c: &mut Criterion) {
    let plant = puma_dyn::puma560();
    let reference = Reference::Sine {
        amplitude: vec![0.5, 0.4, 0.4, 0.3, 0.3, 0.3],
        frequency: vec![0.2; 6],
        phase: vec![0.0; 6],
        offset: vec![0.0, -0.6, 0.4, 0.0, 0.3, 0.0],
    };
    let est = AdaptiveFuzzy::<f64, 6, 7>::new(
        [0.5; 6],
        [4000.0, 8000.0, 3000.0, 50.0, 50.0, 50.0],
        [[0.0; 7]; 6],
        AdaptationLaw::projected(200.0),
    )
    .unwrap();
    let proto = PdFvsc::new(
        [900.0, 1600.0, 700.0, 50.0, 50.0, 30.0],
        [60.0, 90.0, 40.0, 5.0, 5.0, 3.0],
        [15.0; 6],
        [0.0; 6],
        [1.0; 6],
        [300.0, 400.0, 200.0, 50.0, 50.0, 50.0],
        Structure::Additive,
        est,
    )
    .unwrap();
    let mut group = c.benchmark_group("sim");
    group.sample_size(10);
    group.bench_function("puma560_6dof_10s_1khz_rk4_pd_fvsc", |b| {
        b.iter(|| {
            let mut ctrl = proto;
            let mut s = Simulation {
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
            black_box(s.run::<6>(&mut ctrl, None).map(|r| r.t.len()))
        })
    });
    let pd = fvsc_core::control::pd::Pd::new(
        [900.0, 1600.0, 700.0, 50.0, 50.0, 30.0],
        [60.0, 90.0, 40.0, 5.0, 5.0, 3.0],
        [f64::INFINITY; 6],
    )
    .unwrap();
    group.bench_function("puma560_6dof_10s_1khz_rk4_pd", |b| {
        b.iter(|| {
            let mut ctrl = pd;
            let mut s = Simulation {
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
            black_box(s.run::<6>(&mut ctrl, None).map(|r| r.t.len()))
        })
    });
    group.finish();
}

criterion_group!(benches, sim);
criterion_main!(benches);
