//! The lock-step simulator (eight runs in SIMD lanes) against the one-run simulator: every
//! controller of the paper scenario, with and without noise, gives the same trajectory bit for
//! bit (the claim is ≤ 1e-9 rad over 10 s; it holds exactly), including when one lane diverges
//! on purpose and the others go on, and when runs of different lengths share a group.

use fvsc_core::control::adaptive::{AdaptationLaw, AdaptiveFuzzy};
use fvsc_core::control::pd::Pd;
use fvsc_core::control::pd_fvsc::{PdFvsc, Structure};
use fvsc_core::control::sliding::Switching;
use fvsc_core::control::{Controller, Sample};
use fvsc_sim::dyn_law::simulate_all_on;
use fvsc_sim::lockstep::{compatible, run_lockstep_on, LockstepRun};
use fvsc_sim::scenario::PAPER_CONTROLLERS;
use fvsc_sim::{
    FnController, Integrator, NominalModel, Record, Reference, ScenarioSpec, SimError, SimResult,
    Simulation,
};
use puma_dyn::Isa;

fn max_diff(a: &SimResult, b: &SimResult) -> f64 {
    a.trace
        .q
        .iter()
        .zip(&b.trace.q)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

fn assert_same(what: &str, batch: &SimResult, alone: &SimResult) {
    assert_eq!(
        batch.trace.q.len(),
        alone.trace.q.len(),
        "{what}: trace length"
    );
    let d = max_diff(batch, alone);
    assert!(d <= 1e-9, "{what}: |q_lockstep - q_alone| = {d:e} rad");
    // In fact the same bits: every recorded column and every metric.
    assert_eq!(batch.trace, alone.trace, "{what}: trace");
    assert_eq!(batch.metrics, alone.metrics, "{what}: metrics");
    assert_eq!(batch.steps, alone.steps);
}

/// The 3-DOF arm's PD of these tests.
fn pd() -> Pd<f64, 3> {
    Pd::new(
        [900.0, 1600.0, 700.0],
        [60.0, 90.0, 40.0],
        [f64::INFINITY; 3],
    )
    .unwrap()
}

/// One lock-step run per simulation, run `k` with `controllers[k]` and no nominal model.
fn runs<'r, 's, C: fvsc_sim::SimController<3> + 'r>(
    sims: &'r [Simulation<'s>],
    controllers: &'r mut [C],
) -> Vec<LockstepRun<'r, 's, 3>> {
    (sims.iter())
        .zip(controllers.iter_mut())
        .map(|(sim, c)| LockstepRun {
            sim,
            controller: c,
            model: None,
        })
        .collect()
}

/// Runs `sims` in lock-step, each with its own `pd()`, and checks every result against the
/// same run alone; returns the lock-step results.
fn same_in_lanes_as_alone(
    what: &str,
    sims: &[Simulation<'_>],
    pd: impl Fn() -> Pd<f64, 3>,
) -> Vec<SimResult> {
    let mut ctrls: Vec<Pd<f64, 3>> = sims.iter().map(|_| pd()).collect();
    let got = run_lockstep_on::<3>(runs(sims, &mut ctrls), Isa::best());
    let mut out = Vec::new();
    for (k, (sim, got)) in sims.iter().zip(got).enumerate() {
        let (got, alone) = (got.unwrap(), sim.run::<3>(&mut pd(), None).unwrap());
        assert_same(&format!("{what} {k}"), &got, &alone);
        out.push(got);
    }
    out
}

#[test]
fn every_paper_controller_runs_the_same_in_lanes_with_and_without_noise() {
    let scenario = ScenarioSpec::paper().build().unwrap();
    for case in ["paper_fig", "paper_fig_noise"] {
        let mut jobs = Vec::new();
        for ctl in PAPER_CONTROLLERS {
            jobs.push(
                scenario
                    .prepared(case, ctl, 0, None, Record::All, None)
                    .unwrap(),
            );
        }
        // Nine runs: a full group of eight and a group of one.
        let batch = simulate_all_on(&mut jobs, Some(Isa::best()));
        for (ctl, got) in PAPER_CONTROLLERS.iter().zip(batch) {
            let alone = scenario.run(case, ctl, 0, None, Record::All, None).unwrap();
            let got = got.unwrap();
            assert_eq!(got.steps, 10_001, "{case}/{ctl}: 10 s at 1 kHz");
            assert_same(&format!("{case}/{ctl}"), &got, &alone);
        }
    }
}

#[test]
fn a_diverging_lane_drops_out_with_its_error_and_the_others_go_on() {
    let plant = puma_dyn::puma560_three_dof([0.0; 3], true).unwrap();
    let reference = Reference::sine(&[0.5; 3], &[0.2; 3], &[0.0; 3], &[0.0, -0.6, 0.4]).unwrap();
    let sim = |duration: f64| {
        Simulation::new(&plant, &reference, duration, 1e-3)
            .integrator(Integrator::Rk4 { substeps: 2 })
            .speed_limit(50.0)
    };
    let sims = [sim(2.0), sim(2.0), sim(0.7), sim(2.0)];
    // Pushes joint 2 ever harder the faster it goes: it passes the speed limit.
    let runaway = || {
        FnController::<_, 3>::new(|s: &Sample<f64, 3>, _dt: f64| {
            Ok([
                900.0 * (s.q_des[0] - s.q[0]),
                500.0 * (1.0 + s.qd[1].abs()),
                700.0 * (s.q_des[2] - s.q[2]),
            ])
        })
    };
    let (mut a, mut b, mut c, mut d) = (pd(), runaway(), pd(), pd());
    let runs = vec![
        LockstepRun {
            sim: &sims[0],
            controller: &mut a,
            model: None,
        },
        LockstepRun {
            sim: &sims[1],
            controller: &mut b,
            model: None,
        },
        LockstepRun {
            sim: &sims[2],
            controller: &mut c,
            model: None,
        },
        LockstepRun {
            sim: &sims[3],
            controller: &mut d,
            model: None,
        },
    ];
    assert!(sims.windows(2).all(|w| compatible(&w[0], &w[1])));
    let got = run_lockstep_on::<3>(runs, Isa::best());
    let (mut a, mut b, mut c, mut d) = (pd(), runaway(), pd(), pd());
    let alone = [
        sims[0].run::<3>(&mut a, None),
        sims[1].run::<3>(&mut b, None),
        sims[2].run::<3>(&mut c, None),
        sims[3].run::<3>(&mut d, None),
    ];
    match (&got[1], &alone[1]) {
        (Err(e @ SimError::Diverged { t, .. }), Err(f)) => {
            assert_eq!(e.to_string(), f.to_string());
            assert!(*t < 2.0, "diverged at {t}");
        }
        other => panic!("the runaway lane should diverge: {other:?}"),
    }
    for k in [0, 2, 3] {
        let (g, w) = (got[k].as_ref().unwrap(), alone[k].as_ref().unwrap());
        assert_same(&format!("lane {k}"), g, w);
    }
    assert_eq!(
        got[2].as_ref().unwrap().steps,
        701,
        "the short run ends on its own"
    );
}

#[test]
fn runs_that_cannot_share_lanes_still_run() {
    // Rigid: Dormand–Prince stalls on Coulomb friction at rest.
    let plant = puma_dyn::puma560_three_dof([0.0; 3], false).unwrap();
    let other = plant.with_scaled_bodies(&[1.2]).unwrap();
    let reference = Reference::sine(&[0.5; 3], &[0.2; 3], &[0.0; 3], &[0.0; 3]).unwrap();
    let rk = Simulation::new(&plant, &reference, 0.5, 1e-3);
    let dp = Simulation::new(&plant, &reference, 0.5, 1e-3).integrator(Integrator::DormandPrince {
        rtol: 1e-8,
        atol: 1e-10,
    });
    let scaled = Simulation::new(&other, &reference, 0.5, 1e-3);
    let slow = Simulation::new(&plant, &reference, 0.5, 2e-3);
    assert!(!compatible(&rk, &dp) && !compatible(&rk, &scaled) && !compatible(&rk, &slow));
    let sims = [rk, dp, scaled, slow];
    let pd = || Pd::new([900.0; 3], [60.0; 3], [f64::INFINITY; 3]).unwrap();
    same_in_lanes_as_alone("ungrouped", &sims, pd);
}

#[test]
fn runs_on_different_references_share_a_group_and_each_tracks_its_own() {
    // The lanes evaluate each distinct reference once per instant and share it: a reference
    // equal to another (a copy) shares its values, a different one does not, and when the
    // first run on a reference ends the others on it go on evaluating it.
    let plant = puma_dyn::puma560_three_dof([0.0; 3], true).unwrap();
    let a = Reference::sine(&[0.5; 3], &[0.2; 3], &[0.0; 3], &[0.0, -0.6, 0.4]).unwrap();
    let a_copy = a.clone();
    let b = Reference::sine(&[0.3; 3], &[0.5; 3], &[0.1; 3], &[0.0; 3]).unwrap();
    let sim = |reference, duration| {
        Simulation::new(&plant, reference, duration, 1e-3)
            .integrator(Integrator::Rk4 { substeps: 1 })
    };
    let sims = [
        sim(&a, 0.3),
        sim(&b, 1.0),
        sim(&a_copy, 1.0),
        sim(&b, 0.6),
        sim(&a, 1.0),
    ];
    let got = same_in_lanes_as_alone("lane", &sims, pd);
    let (ta, tb) = (&got[4].trace, &got[1].trace);
    assert_ne!(
        ta.q_des, tb.q_des,
        "two references, two desired trajectories"
    );
}

#[test]
fn runs_on_plants_that_differ_share_lanes_and_each_equals_its_run_alone() {
    // A payload Monte Carlo: the paper's arm with eight payloads and one with its link masses
    // scaled. Their plants differ, but they share the wrist-locked PUMA 560's plant kernel.
    let scenarios: Vec<_> = [0.3, 1.1, 1.9, 2.6, 3.4, 4.2, 4.9, 0.0]
        .iter()
        .enumerate()
        .map(|(k, &mass)| {
            let mut spec = ScenarioSpec::paper();
            spec.duration = 1.5;
            if k == 7 {
                spec.plant.mass_scale = fvsc_sim::spec::PerJoint::One(1.2);
            } else {
                spec.plant.payload = Some(fvsc_sim::plant::PayloadSpec {
                    mass,
                    com: [0.0, 0.01 * k as f64, 0.05],
                    inertia: [[1e-3, 0.0, 0.0], [0.0, 2e-3, 0.0], [0.0, 0.0, 1e-3]],
                });
            }
            spec.build().unwrap()
        })
        .collect();
    for ctl in ["pd", "pd_fvsc"] {
        let mut jobs: Vec<_> = (scenarios.iter())
            .map(|s| {
                s.prepared("paper_fig_noise", ctl, 2, None, Record::All, None)
                    .unwrap()
            })
            .collect();
        for (sim, _) in &jobs {
            assert!(sim.plant().kernel().is_none());
            assert!(sim.plant().plant_kernel().is_some());
            assert!(compatible(&jobs[0].0, sim), "{ctl}: the plants share lanes");
        }
        assert!(jobs[0].0.plant() != jobs[1].0.plant());
        for isa in [Isa::Portable, Isa::Avx2, Isa::Avx512] {
            if !isa.available() {
                continue;
            }
            let batch = simulate_all_on(&mut jobs, Some(isa));
            for (k, got) in batch.into_iter().enumerate() {
                let alone =
                    (scenarios[k].run("paper_fig_noise", ctl, 2, None, Record::All, None)).unwrap();
                assert_same(
                    &format!("{ctl}, plant {k}, {}", isa.name()),
                    &got.unwrap(),
                    &alone,
                );
            }
        }
    }
}

/// The paper's controller with gains, rates, bounds and leak drawn from `k` (the serial
/// reading with its equivalent control when `serial`); lane 3's rate overflows θ.
fn pd_fvsc_law(k: usize, serial: bool) -> PdFvsc<f64, 3, 7> {
    let f = 1.0 + 0.15 * k as f64;
    let gamma = match (k, serial) {
        (3, false) => [1e306; 3],
        (_, false) => [3565.0 * f, 4011.0 / f, 844.8 * f],
        (_, true) => [0.17 * f, 0.17 / f, 0.2],
    };
    let law = AdaptationLaw {
        projection: match (k % 3, serial) {
            (0, _) => None,
            (_, false) => Some((-400.0 * f, 400.0 * f)),
            (_, true) => Some((-5.0 * f, 5.0 * f)),
        },
        sigma: if serial {
            6.0 * f
        } else {
            0.5 * (k % 2) as f64
        },
        dead_zone: if k == 5 { 1e-3 } else { 0.0 },
    };
    let theta0 = if serial { [[1.0; 7]; 3] } else { [[0.0; 7]; 3] };
    let est = AdaptiveFuzzy::new([0.3 * f; 3], gamma, theta0, law).unwrap();
    let structure = if serial {
        Structure::Serial
    } else {
        Structure::Additive
    };
    PdFvsc::new(
        [3565.0 * f, 4011.0, 844.8 / f],
        [237.67, 267.4 * f, 56.32],
        [15.0 * f; 3],
        [6.0 / f, 13.0, 4.0 * f],
        [0.3; 3],
        [300.0, 400.0 * f, 200.0],
        structure,
        est,
    )
    .unwrap()
    .with_switching(if serial {
        Switching::Saturation
    } else {
        Switching::Sign
    })
}

#[test]
fn the_paper_controllers_in_lanes_each_equal_their_run_alone() {
    // Eight PD + fuzzy VSC laws whose parameters all differ step as lanes (the additive law
    // model-free, the serial one with its equivalent control from its own nominal model),
    // with measurement noise, every instant recorded (θ included), runs of two lengths and
    // one law whose adaptation overflows: each run equals its run alone, error and final
    // law state included.
    let plant = puma_dyn::puma560_three_dof([0.0; 3], true).unwrap();
    let reference = Reference::sine(&[0.5; 3], &[0.2; 3], &[0.0; 3], &[0.0, -0.6, 0.4]).unwrap();
    // Metrics only, the law's state goes back to it when its run ends; recording every
    // instant, before each instant too (the trace reads θ).
    for (serial, record) in [
        (false, Record::All),
        (true, Record::All),
        (false, Record::MetricsOnly),
        (true, Record::MetricsOnly),
    ] {
        let sims: Vec<Simulation<'_>> = (0..8)
            .map(|k| {
                Simulation::new(&plant, &reference, if k == 6 { 0.4 } else { 1.0 }, 1e-3)
                    .integrator(Integrator::Rk4 { substeps: 1 })
                    .record(record)
                    .measurement_noise(Some(fvsc_sim::MeasurementNoise {
                        std_q: vec![1e-4; 3],
                        std_qd: vec![1e-3; 3],
                        seed: k as u64,
                    }))
            })
            .collect();
        let mut laws: Vec<_> = (0..8).map(|k| pd_fvsc_law(k, serial)).collect();
        let mut models: Vec<_> = (0..8)
            .map(|_| NominalModel::<3>::new(plant.clone()).unwrap())
            .collect();
        let runs = (sims.iter().zip(laws.iter_mut()).zip(models.iter_mut()))
            .map(|((sim, law), model)| LockstepRun {
                sim,
                controller: law,
                model: serial.then_some(model),
            })
            .collect();
        let got = run_lockstep_on::<3>(runs, Isa::best());
        for (k, (sim, got)) in sims.iter().zip(got).enumerate() {
            let what = format!("serial {serial}, {record:?}, lane {k}");
            let mut law = pd_fvsc_law(k, serial);
            let mut model = NominalModel::<3>::new(plant.clone()).unwrap();
            let alone = sim.run::<3>(&mut law, serial.then_some(&mut model));
            match (got, alone) {
                (Ok(got), Ok(alone)) => assert_same(&what, &got, &alone),
                (Err(got), Err(alone)) => {
                    assert!(k == 3 && !serial, "{what}: {alone}");
                    assert!(matches!(alone, SimError::Controller { .. }), "{alone}");
                    assert_eq!(got.to_string(), alone.to_string(), "{what}");
                }
                (got, alone) => panic!("{what}: {got:?} against {alone:?}"),
            }
            if k != 3 || serial {
                // The law holds the state its run alone leaves.
                assert_eq!(laws[k].parameters(), law.parameters(), "{what}: θ");
                assert_eq!(laws[k].sliding_variable(), law.sliding_variable(), "{what}");
            }
        }
    }
}

#[test]
fn metrics_in_lock_step_equal_each_runs_own_whatever_its_options() {
    // Runs in one group whose metrics differ in their windows and kinds: runs with different
    // transients (the windowed metrics start at different instants), lengths (the
    // last 10 % starts at different instants), references (a step has step metrics) and
    // record modes (a recorded run keeps its torque columns), under laws
    // in lanes and laws that are not, with noise that makes every lane's signals differ: each
    // run's metrics are its run alone's, bit for bit.
    use fvsc_sim::MetricsOptions;
    let plant = puma_dyn::puma560_three_dof([0.0; 3], true).unwrap();
    let sine = Reference::sine(&[0.5; 3], &[0.2; 3], &[0.0; 3], &[0.0, -0.6, 0.4]).unwrap();
    // (Mirrored, so that some joints' torques peak negative.)
    let mirrored = Reference::sine(&[0.5; 3], &[0.3; 3], &[1.0; 3], &[0.0, 0.6, -0.4]).unwrap();
    let step = Reference::Step {
        initial: vec![0.0, -0.6, 0.4],
        target: vec![0.3, -0.2, 0.1],
        time: 0.1,
    };
    let sims: Vec<Simulation<'_>> = (0..8)
        .map(|k| {
            let reference = match k {
                5 => &step,
                1 | 4 | 7 => &mirrored,
                _ => &sine,
            };
            let duration = [1.0, 0.7, 1.0, 0.35, 1.0, 0.8, 1.0, 0.5][k];
            Simulation::new(&plant, reference, duration, 1e-3)
                .integrator(Integrator::Rk4 { substeps: 1 })
                .record(if k == 2 {
                    Record::All
                } else {
                    Record::MetricsOnly
                })
                .metrics(MetricsOptions {
                    transient: [0.0, 0.25, 0.1, 0.0, 0.6, 0.2, 2.0, 0.05][k],
                    ..MetricsOptions::default()
                })
                .measurement_noise(Some(fvsc_sim::MeasurementNoise {
                    std_q: vec![1e-4; 3],
                    std_qd: vec![1e-3; 3],
                    seed: k as u64,
                }))
        })
        .collect();
    // PD laws (no lane form: the group steps them one by one).
    let got = same_in_lanes_as_alone("pd, metrics in lock-step", &sims, pd);
    assert!(
        got[5].metrics[0].settling_time.is_some(),
        "the step run's step metrics"
    );
    assert!(
        got[2].metrics[0].high_frequency_share.is_some(),
        "the recorded run's"
    );
    assert!(got[0].metrics[0].high_frequency_share.is_none());
    // PD + fuzzy VSC laws in lanes.
    let mut laws: Vec<_> = (0..8).map(|k| pd_fvsc_law(k, false)).collect();
    let got = run_lockstep_on::<3>(runs(&sims, &mut laws), Isa::best());
    for (k, (sim, got)) in sims.iter().zip(got).enumerate() {
        let alone = sim.run::<3>(&mut pd_fvsc_law(k, false), None);
        match (got, alone) {
            (Ok(got), Ok(alone)) => assert_same(&format!("pd_fvsc, lane {k}"), &got, &alone),
            (Err(got), Err(alone)) => assert_eq!(got.to_string(), alone.to_string()),
            (got, alone) => panic!("lane {k}: {got:?} against {alone:?}"),
        }
    }
}

#[test]
fn a_lane_whose_dynamics_fail_inside_a_step_drops_out_and_the_others_go_on() {
    let plant = puma_dyn::puma560_three_dof([0.0; 3], true).unwrap();
    let reference = Reference::sine(&[0.5; 3], &[0.2; 3], &[0.0; 3], &[0.0, -0.6, 0.4]).unwrap();
    let sims: Vec<Simulation<'_>> = (0..4)
        .map(|_| {
            Simulation::new(&plant, &reference, 1.0, 1e-3)
                .integrator(Integrator::Rk4 { substeps: 2 })
        })
        .collect();
    // From 0.3 s a torque so large that a stage point of the next step overflows: the
    // forward dynamics fail inside the step, after its first stage.
    let kick = |lane: usize| {
        let mut instant = 0usize;
        FnController::<_, 3>::new(move |s: &Sample<f64, 3>, _dt: f64| {
            instant += 1;
            let huge = if lane == 1 && instant > 300 {
                1e300
            } else {
                0.0
            };
            Ok([
                900.0 * (s.q_des[0] - s.q[0]),
                1600.0 * (s.q_des[1] - s.q[1]) + huge,
                700.0 * (s.q_des[2] - s.q[2]),
            ])
        })
    };
    for isa in [Isa::best(), Isa::Portable] {
        let mut ctrls: Vec<_> = (0..4).map(kick).collect();
        let got = run_lockstep_on::<3>(runs(&sims, &mut ctrls), isa);
        for (k, (sim, got)) in sims.iter().zip(&got).enumerate() {
            let alone = sim.run::<3>(&mut kick(k), None);
            match (got, &alone) {
                (Ok(g), Ok(w)) => assert_same(&format!("{isa:?} lane {k}"), g, w),
                (Err(e), Err(f)) => {
                    assert_eq!(k, 1, "{isa:?}: only lane 1 fails: {e}");
                    assert_eq!(e.to_string(), f.to_string(), "{isa:?}");
                    assert!(
                        matches!(e, SimError::Dynamics { .. }),
                        "{isa:?}: the dynamics fail, not the state check: {e}"
                    );
                }
                other => panic!("{isa:?} lane {k}: {other:?}"),
            }
        }
        assert!(got[1].is_err(), "{isa:?}: lane 1 fails");
    }
}
