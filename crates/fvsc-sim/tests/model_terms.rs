//! The model terms the laws get: eq. 41's friction and eq. 60's `V̂(q, q̇)q̇_r`, checked against
//! puma-dyn's own algorithms (the Christoffel Coriolis matrix, the actuator table).

use fvsc_core::control::adaptive::{AdaptationLaw, AdaptiveFuzzy};
use fvsc_core::control::adaptive_sliding::{AdaptiveFuzzySlidingMode, EquivalentForm};
use fvsc_core::control::pd::Pd;
use fvsc_core::control::{Controller, Sample};
use fvsc_sim::NominalModel;
use puma_dyn::{coriolis_matrix, crba, gravity, Data};

fn arm() -> puma_dyn::Model {
    puma_dyn::puma560()
        .locked(&[(3, 0.0), (4, 0.0), (5, 0.0)])
        .unwrap()
}

fn sample() -> Sample<f64, 3> {
    Sample {
        q: [0.3, -0.7, 0.9],
        qd: [0.8, -0.4, 1.3],
        q_des: [0.25, -0.5, 1.0],
        qd_des: [0.6, 0.1, 1.0],
        qdd_des: [-1.0, 2.0, 0.5],
    }
}

#[test]
fn eq41_compensates_gravity_and_friction() {
    let model = arm();
    let s = sample();
    let mut terms = NominalModel::<3>::new(model.clone()).unwrap();
    let mut pd = Pd::new([0.0; 3], [0.0; 3], [f64::INFINITY; 3])
        .unwrap()
        .with_gravity_compensation();
    let t = *pd.step(&s, 1e-3, Some(&mut terms)).unwrap();
    let mut data = Data::new(&model);
    let g = gravity(&model, &mut data, &s.q).unwrap().clone();
    for j in 0..3 {
        let f = model.actuators()[j].friction(s.qd[j]);
        assert!(f.abs() > 1.0, "the arm has friction on joint {j}");
        assert!((t.model[j] - (g[j] + f)).abs() < 1e-12, "joint {j}");
    }
    // A rigid model has none: eq. 41 is then gravity alone.
    let mut rigid = NominalModel::<3>::new(model.rigid()).unwrap();
    let t = *pd.step(&s, 1e-3, Some(&mut rigid)).unwrap();
    for j in 0..3 {
        assert!((t.model[j] - g[j]).abs() < 1e-12);
    }
}

#[test]
fn eq60_model_part_is_m_qdd_r_plus_coriolis_times_qd_r_plus_g_plus_lambda_s() {
    let model = arm();
    let s = sample();
    let lambda = [15.0, 10.0, 5.0];
    for m in [model.clone(), model.rigid()] {
        let est = AdaptiveFuzzy::<f64, 3, 7>::new(
            [1.0; 3],
            [0.0; 3],
            [[0.0; 7]; 3],
            AdaptationLaw::pure_gradient(),
        )
        .unwrap();
        let mut law = AdaptiveFuzzySlidingMode::new(lambda, [f64::INFINITY; 3], est, true)
            .unwrap()
            .with_form(EquivalentForm::Eq60);
        let mut terms = NominalModel::<3>::new(m.clone()).unwrap();
        let t = *law.step(&s, 1e-3, Some(&mut terms)).unwrap();
        let mut data = Data::new(&m);
        let mass = crba(&m, &mut data, &s.q).unwrap().clone();
        let c = coriolis_matrix(&m, &mut data, &s.q, &s.qd).unwrap().clone();
        let g = gravity(&m, &mut data, &s.q).unwrap().clone();
        let e: Vec<f64> = (0..3).map(|j| s.q_des[j] - s.q[j]).collect();
        let ed: Vec<f64> = (0..3).map(|j| s.qd_des[j] - s.qd[j]).collect();
        let qd_r: Vec<f64> = (0..3).map(|j| s.qd_des[j] + lambda[j] * e[j]).collect();
        let qdd_r: Vec<f64> = (0..3).map(|j| s.qdd_des[j] + lambda[j] * ed[j]).collect();
        for i in 0..3 {
            let sv = ed[i] + lambda[i] * e[i];
            let mut want = g[i] + m.actuators()[i].friction(s.qd[i]) + lambda[i] * sv;
            for k in 0..3 {
                want += mass[(i, k)] * qdd_r[k] + c[(i, k)] * qd_r[k];
            }
            assert!(
                (t.model[i] - want).abs() < 1e-9 * (1.0 + want.abs()),
                "joint {i}: {} vs {want}",
                t.model[i]
            );
        }
    }
}
