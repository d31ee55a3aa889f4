//! Criterion benches: one step of each controller for 3 and 6 joints (model terms, where a
//! law needs them, come from a constant stand-in so that only the law is timed).
// The platform's libm as an independent oracle and for test signals (clippy.toml forbids it in
// the crates, whose results must be the same bits on every machine).
#![allow(clippy::disallowed_methods)]

use criterion::{criterion_group, criterion_main, Criterion};
use fvsc_core::control::adaptive::{AdaptationLaw, AdaptiveFuzzy};
use fvsc_core::control::fuzzy_sliding::FuzzySlidingMode;
use fvsc_core::control::pd::{ComputedTorque, Pd};
use fvsc_core::control::pd_fvsc::{PdFvsc, Structure};
use fvsc_core::control::sliding::{SlidingMode, Surface, Switching};
use fvsc_core::control::{Controller, ModelTerms, Sample};
use fvsc_core::fuzzy::OperatorSet;
use std::hint::black_box;

struct Constant;
impl<const N: usize> ModelTerms<f64, N> for Constant {
    fn mass_matrix(&mut self, _: &[f64; N], out: &mut [[f64; N]; N]) -> fvsc_core::Result<()> {
        for (i, row) in out.iter_mut().enumerate() {
            for (j, m) in row.iter_mut().enumerate() {
                *m = if i == j { 2.0 } else { 0.1 };
            }
        }
        Ok(())
    }
    fn nonlinear_effects(
        &mut self,
        _: &[f64; N],
        qd: &[f64; N],
        out: &mut [f64; N],
    ) -> fvsc_core::Result<()> {
        for (o, v) in out.iter_mut().zip(qd) {
            *o = 1.0 + 0.1 * v;
        }
        Ok(())
    }
    fn gravity(&mut self, _: &[f64; N], out: &mut [f64; N]) -> fvsc_core::Result<()> {
        *out = [1.0; N];
        Ok(())
    }
}

fn samples<const N: usize>() -> Vec<Sample<f64, N>> {
    (0..256)
        .map(|k| {
            let t = k as f64 * 0.01;
            Sample {
                q: [0.1 * t.sin(); N],
                qd: [0.2 * t.cos(); N],
                q_des: [0.3 * t.sin(); N],
                qd_des: [0.3 * t.cos(); N],
                qdd_des: [-0.3 * t.sin(); N],
            }
        })
        .collect()
}

fn bench_n<const N: usize>(c: &mut Criterion, label: &str) {
    let xs = samples::<N>();
    let inf = [f64::INFINITY; N];
    let mut group = c.benchmark_group(label);
    let mut run = |name: &str, ctrl: &mut dyn Controller<f64, N>, with_model: bool| {
        let mut k = 0usize;
        group.bench_function(name, |b| {
            b.iter(|| {
                k = (k + 1) % xs.len();
                let model: Option<&mut dyn ModelTerms<f64, N>> = if with_model {
                    Some(&mut Constant)
                } else {
                    None
                };
                black_box(ctrl.step(&xs[k], 1e-3, model).map(|t| t.torque[0]))
            })
        });
    };
    run(
        "pd",
        &mut Pd::new([100.0; N], [10.0; N], inf).unwrap(),
        false,
    );
    run(
        "pd_gravity",
        &mut Pd::new([100.0; N], [10.0; N], inf)
            .unwrap()
            .with_gravity_compensation(),
        true,
    );
    run(
        "computed_torque",
        &mut ComputedTorque::new([100.0; N], [20.0; N], inf).unwrap(),
        true,
    );
    run(
        "smc_sat_model_free",
        &mut SlidingMode::new(
            [5.0; N],
            [10.0; N],
            [0.1; N],
            inf,
            Surface::Pd,
            Switching::Saturation,
            false,
        )
        .unwrap(),
        false,
    );
    run(
        "smc_tanh_equivalent",
        &mut SlidingMode::new(
            [5.0; N],
            [10.0; N],
            [0.1; N],
            inf,
            Surface::Integral,
            Switching::Tanh,
            true,
        )
        .unwrap(),
        true,
    );
    run(
        "fuzzy_smc_49rules",
        &mut FuzzySlidingMode::new(
            [5.0; N],
            [10.0; N],
            [0.5; N],
            [5.0; N],
            inf,
            OperatorSet::MaxMin,
            false,
        )
        .unwrap(),
        false,
    );
    let est = AdaptiveFuzzy::<f64, N, 7>::new(
        [0.5; N],
        [10.0; N],
        [[0.0; 7]; N],
        AdaptationLaw::projected(50.0),
    )
    .unwrap();
    run(
        "pd_fvsc_additive_7terms",
        &mut PdFvsc::new(
            [100.0; N],
            [10.0; N],
            [5.0; N],
            [0.0; N],
            [1.0; N],
            inf,
            Structure::Additive,
            est,
        )
        .unwrap(),
        false,
    );
    let est = AdaptiveFuzzy::<f64, N, 7>::new(
        [0.5; N],
        [10.0; N],
        [[1.0; 7]; N],
        AdaptationLaw::projected(50.0),
    )
    .unwrap();
    run(
        "pd_fvsc_serial_7terms",
        &mut PdFvsc::new(
            [100.0; N],
            [10.0; N],
            [5.0; N],
            [5.0; N],
            [0.1; N],
            inf,
            Structure::Serial,
            est,
        )
        .unwrap(),
        false,
    );
    group.finish();
}

fn control(c: &mut Criterion) {
    bench_n::<3>(c, "control_3dof");
    bench_n::<6>(c, "control_6dof");
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(50).warm_up_time(std::time::Duration::from_millis(300)).measurement_time(std::time::Duration::from_secs(1));
    targets = control
}
criterion_main!(benches);
