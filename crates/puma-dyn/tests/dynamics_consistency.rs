//! The algorithms checked against each other (no peer needed).

mod arms;
#[path = "../../../tests/common/mod.rs"]
mod common;

use common::lcg;
use nalgebra::{DMatrix, Matrix3, Vector3};
use puma_dyn::*;

fn random_vec(seed: &mut u64, n: usize, scale: f64) -> Vec<f64> {
    (0..n).map(|_| lcg(seed) * scale).collect()
}

fn models() -> Vec<(&'static str, Model)> {
    let mut arms = arms::arms();
    arms.push((
        "puma560_3dof",
        puma560_three_dof([0.1, -0.2, 0.3], true).unwrap(),
    ));
    arms
}

fn max_abs(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

#[test]
fn mass_matrix_columns_are_rnea_of_unit_accelerations() {
    let mut seed = 1;
    for (name, model) in models() {
        let n = model.nv();
        let mut data = Data::new(&model);
        for _ in 0..20 {
            let q = random_vec(&mut seed, n, 3.0);
            let g = gravity(&model, &mut data, &q).unwrap().clone();
            let m = crba(&model, &mut data, &q).unwrap().clone();
            for i in 0..n {
                let mut e = vec![0.0; n];
                e[i] = 1.0;
                let col = rnea(&model, &mut data, &q, &vec![0.0; n], &e)
                    .unwrap()
                    .clone()
                    - &g;
                let err = max_abs(col.as_slice(), m.column(i).as_slice());
                assert!(err < 1e-12, "{name}: column {i} differs by {err:e}");
            }
            assert!(
                (m.clone() - m.transpose()).abs().max() == 0.0,
                "{name}: M not symmetric"
            );
        }
    }
}

#[test]
fn aba_inverts_rnea_and_equals_cholesky() {
    let mut seed = 2;
    for (name, model) in models() {
        let n = model.nv();
        let mut data = Data::new(&model);
        for _ in 0..50 {
            let q = random_vec(&mut seed, n, 3.0);
            let v = random_vec(&mut seed, n, 2.0);
            let a = random_vec(&mut seed, n, 2.0);
            let tau = rnea(&model, &mut data, &q, &v, &a).unwrap().clone();
            let back = aba(&model, &mut data, &q, &v, tau.as_slice())
                .unwrap()
                .clone();
            let err = max_abs(back.as_slice(), &a);
            assert!(
                err < 1e-8 * (1.0 + a.iter().fold(0.0f64, |m, x| m.max(x.abs()))),
                "{name}: aba(rnea(a)) - a = {err:e}"
            );
            let chol = forward_dynamics(&model, &mut data, &q, &v, tau.as_slice())
                .unwrap()
                .clone();
            let err = max_abs(chol.as_slice(), back.as_slice());
            assert!(err < 1e-8, "{name}: cholesky vs aba {err:e}");
        }
    }
}

#[test]
fn nle_is_coriolis_times_velocity_plus_gravity() {
    let mut seed = 3;
    for (name, model) in models() {
        let model = model.rigid();
        let n = model.nv();
        let mut data = Data::new(&model);
        for _ in 0..20 {
            let q = random_vec(&mut seed, n, 3.0);
            let v = random_vec(&mut seed, n, 2.0);
            let nle = nonlinear_effects(&model, &mut data, &q, &v)
                .unwrap()
                .clone();
            let g = gravity(&model, &mut data, &q).unwrap().clone();
            let zero = rnea(&model, &mut data, &q, &vec![0.0; n], &vec![0.0; n])
                .unwrap()
                .clone();
            assert!(
                max_abs(zero.as_slice(), g.as_slice()) < 1e-14,
                "{name}: gravity != rnea(q,0,0)"
            );
            let c = coriolis_matrix(&model, &mut data, &q, &v).unwrap().clone();
            let cv = &c * nalgebra::DVector::from_column_slice(&v) + &g;
            assert!(
                max_abs(cv.as_slice(), nle.as_slice()) < 1e-12,
                "{name}: C v + g != nle"
            );
        }
    }
}

#[test]
fn mdot_minus_two_c_is_skew_symmetric() {
    let mut seed = 4;
    for (name, model) in models() {
        let n = model.nv();
        let mut data = Data::new(&model);
        for _ in 0..10 {
            let q = random_vec(&mut seed, n, 3.0);
            let v = random_vec(&mut seed, n, 2.0);
            let h = 1e-6;
            let qp: Vec<f64> = q.iter().zip(&v).map(|(q, v)| q + h * v).collect();
            let qm: Vec<f64> = q.iter().zip(&v).map(|(q, v)| q - h * v).collect();
            let mp = crba(&model, &mut data, &qp).unwrap().clone();
            let mm = crba(&model, &mut data, &qm).unwrap().clone();
            let mdot: DMatrix<f64> = (mp - mm) / (2.0 * h);
            let c = coriolis_matrix(&model, &mut data, &q, &v).unwrap().clone();
            let s = &mdot - &c * 2.0;
            let asym = (&s + s.transpose()).abs().max();
            assert!(asym < 1e-6, "{name}: (Mdot - 2C) + transpose = {asym:e}");
            // And Mdot = C + Cᵀ, the Christoffel identity.
            let err = (&mdot - (&c + c.transpose())).abs().max();
            assert!(err < 1e-6, "{name}: Mdot - (C + Cᵀ) = {err:e}");
        }
    }
}

#[test]
fn reduced_puma_equals_full_puma_with_wrist_held() {
    let wrist = [0.4, -0.7, 1.1];
    for actuators in [false, true] {
        let full = if actuators {
            puma560()
        } else {
            puma560_rigid()
        };
        let reduced = puma560_three_dof(wrist, actuators).unwrap();
        assert_eq!(reduced.nv(), 3);
        assert_eq!(reduced.joint_names(), ["joint1", "joint2", "joint3"]);
        let mut df = Data::new(&full);
        let mut dr = Data::new(&reduced);
        let mut seed = 5;
        for _ in 0..30 {
            let q3 = random_vec(&mut seed, 3, 3.0);
            let v3 = random_vec(&mut seed, 3, 2.0);
            let a3 = random_vec(&mut seed, 3, 2.0);
            let q6 = [q3[0], q3[1], q3[2], wrist[0], wrist[1], wrist[2]];
            let v6 = [v3[0], v3[1], v3[2], 0.0, 0.0, 0.0];
            let a6 = [a3[0], a3[1], a3[2], 0.0, 0.0, 0.0];
            let tf = rnea(&full, &mut df, &q6, &v6, &a6).unwrap().clone();
            let tr = rnea(&reduced, &mut dr, &q3, &v3, &a3).unwrap().clone();
            assert!(max_abs(&tf.as_slice()[..3], tr.as_slice()) < 1e-12);
            let mf = crba(&full, &mut df, &q6).unwrap().clone();
            let mr = crba(&reduced, &mut dr, &q3).unwrap().clone();
            assert!((mf.view((0, 0), (3, 3)) - &mr).abs().max() < 1e-12);
            let gf = gravity(&full, &mut df, &q6).unwrap().clone();
            let gr = gravity(&reduced, &mut dr, &q3).unwrap().clone();
            assert!(max_abs(&gf.as_slice()[..3], gr.as_slice()) < 1e-12);
            // Forward dynamics of the held system: M33 q̈ = τ − N3.
            let tau3 = random_vec(&mut seed, 3, 20.0);
            let nf = nonlinear_effects(&full, &mut df, &q6, &v6).unwrap().clone();
            let rhs = nalgebra::DVector::from_iterator(3, (0..3).map(|i| tau3[i] - nf[i]));
            let want = mf
                .view((0, 0), (3, 3))
                .into_owned()
                .cholesky()
                .unwrap()
                .solve(&rhs);
            let got = aba(&reduced, &mut dr, &q3, &v3, &tau3).unwrap().clone();
            assert!(max_abs(got.as_slice(), want.as_slice()) < 1e-9);
            let ef = forward_kinematics(&full, &mut df, &q6).unwrap()[full.end_effector()];
            let er = forward_kinematics(&reduced, &mut dr, &q3).unwrap()[reduced.end_effector()];
            assert!((ef.to_homogeneous() - er.to_homogeneous()).abs().max() < 1e-14);
            let jf = jacobian(&full, &mut df, &q6).unwrap().clone();
            let jr = jacobian(&reduced, &mut dr, &q3).unwrap().clone();
            assert!((jf.columns(0, 3) - &jr).abs().max() < 1e-14);
        }
    }
}

#[test]
fn payload_equals_an_extra_urdf_link() {
    let (mass, com, inertia) = (
        2.5,
        Vector3::new(0.01, -0.02, 0.05),
        Matrix3::new(0.01, 0.001, 0.0, 0.001, 0.02, 0.0, 0.0, 0.0, 0.015),
    );
    let loaded = puma560_rigid().with_payload(mass, com, inertia).unwrap();
    let urdf = PUMA560_URDF.replace(
        "</robot>",
        r#"<joint name="payload_joint" type="fixed"><parent link="ee_link"/><child link="payload"/></joint>
  <link name="payload"><inertial><origin xyz="0.01 -0.02 0.05"/><mass value="2.5"/><inertia ixx="0.01" ixy="0.001" ixz="0" iyy="0.02" iyz="0" izz="0.015"/></inertial></link>
</robot>"#,
    );
    let reference = model_from_urdf_str(&urdf).unwrap();
    let (mut d1, mut d2) = (Data::new(&loaded), Data::new(&reference));
    let mut seed = 6;
    for _ in 0..20 {
        let q = random_vec(&mut seed, 6, 3.0);
        let v = random_vec(&mut seed, 6, 2.0);
        let a = random_vec(&mut seed, 6, 2.0);
        let t1 = rnea(&loaded, &mut d1, &q, &v, &a).unwrap().clone();
        let t2 = rnea(&reference, &mut d2, &q, &v, &a).unwrap().clone();
        assert!(max_abs(t1.as_slice(), t2.as_slice()) < 1e-12);
    }
    let mut d0 = Data::new(&puma560_rigid());
    let q = [0.0, 0.3, -0.2, 0.0, 0.4, 0.0];
    let g0 = gravity(&puma560_rigid(), &mut d0, &q).unwrap().clone();
    let g1 = gravity(&loaded, &mut d1, &q).unwrap().clone();
    assert!(
        (g1[1] - g0[1]).abs() > 1.0,
        "a 2.5 kg payload must load the shoulder"
    );
    assert!(matches!(
        puma560_rigid().with_payload(-1.0, com, inertia),
        Err(Error::BadMass { .. })
    ));
}

#[test]
fn physical_consistency_reports_puma_links_1_and_3() {
    // Link 1: m = 0 with a single moment (0.35) about its axis. Link 3: moments 0.066, 0.086,
    // 0.0125 — 0.066 + 0.0125 < 0.086, so the published values violate the triangle inequality too.
    let issues = puma560().physical_consistency();
    let bodies: Vec<&str> = issues.iter().map(|i| i.body.as_str()).collect();
    assert_eq!(bodies, ["link1", "link3"], "{issues:?}");
    assert!(
        (issues[1].principal_moments[0] - 0.0125).abs() < 1e-12
            && (issues[1].principal_moments[2] - 0.086).abs() < 1e-12
    );
    assert!(
        model_from_urdf_file(common::root().join("tests/fixtures/urdf/ur5.urdf"))
            .unwrap()
            .physical_consistency()
            .is_empty()
    );
}

#[test]
fn actuator_terms_follow_the_toolbox_convention() {
    let model = puma560();
    let rigid = puma560_rigid();
    let (mut d, mut dr) = (Data::new(&model), Data::new(&rigid));
    let q = [0.2; 6];
    let v = [0.5, -0.5, 0.0, 1.0, -1.0, 0.0];
    let a = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0];
    let full = rnea(&model, &mut d, &q, &v, &a).unwrap().clone();
    let bare = rnea(&rigid, &mut dr, &q, &v, &a).unwrap().clone();
    for j in 0..6 {
        let (jm, g, b, tp, tn) = PUMA560_MOTORS[j];
        let coulomb = if v[j] > 0.0 {
            g.abs() * tp
        } else if v[j] < 0.0 {
            g.abs() * tn
        } else {
            0.0
        };
        let want = g * g * jm * a[j] + g * g * b * v[j] + coulomb;
        assert!((full[j] - bare[j] - want).abs() < 1e-12, "joint {j}");
    }
    let g_full = gravity(&model, &mut d, &q).unwrap().clone();
    let g_bare = gravity(&rigid, &mut dr, &q).unwrap().clone();
    assert_eq!(g_full, g_bare);
}

#[test]
fn locking_rejects_bad_requests() {
    let m = puma560();
    assert!(matches!(
        m.locked(&[(9, 0.0)]),
        Err(Error::IndexOutOfRange { .. })
    ));
    assert!(matches!(
        m.locked(&[(1, f64::NAN)]),
        Err(Error::NonFinite { .. })
    ));
    assert!(matches!(
        m.locked_by_name(&[("nope", 0.0)]),
        Err(Error::UnknownJoint { .. })
    ));
    let all = m
        .locked(&(0..6).map(|j| (j, 0.1)).collect::<Vec<_>>())
        .unwrap();
    assert_eq!(all.nv(), 0);
    let mut d = Data::new(&all);
    assert_eq!(rnea(&all, &mut d, &[], &[], &[]).unwrap().len(), 0);
}

/// `r` is the overflow error of the result that `what` begins to name, with its non-finite value.
fn overflow(r: Result<()>, what: &str) {
    match r {
        Err(Error::NonFinite { what: w, value }) => {
            assert!(w.starts_with(what) && w.contains("overflow"), "{w}");
            assert!(!value.is_finite());
        }
        other => panic!("{what}: {other:?}"),
    }
}

#[test]
fn overflowing_arguments_are_errors_not_infinities() {
    let m = puma560();
    let mut d = Data::new(&m);
    let q = [0.1; 6];
    let huge = [1e200; 6];
    overflow(rnea(&m, &mut d, &q, &huge, &[0.0; 6]).map(|_| ()), "tau[");
    overflow(
        nonlinear_effects(&m, &mut d, &q, &huge).map(|_| ()),
        "nonlinear effects[",
    );
    // C is linear in q̇ (computed on a scaled q̇): finite where C q̇, quadratic, overflows.
    assert!(coriolis_matrix(&m, &mut d, &q, &huge)
        .unwrap()
        .iter()
        .all(|x| x.is_finite()));
    overflow(
        coriolis_matrix(&m, &mut d, &q, &[1e308; 6]).map(|_| ()),
        "coriolis matrix[",
    );
    overflow(aba(&m, &mut d, &q, &huge, &[0.0; 6]).map(|_| ()), "qdd[");
    overflow(
        forward_dynamics(&m, &mut d, &q, &huge, &[0.0; 6]).map(|_| ()),
        "qdd[",
    );
    // Large but representable results are still results.
    assert!(rnea(&m, &mut d, &q, &[1e100; 6], &[1e100; 6]).is_ok());
}

#[test]
fn an_overflow_inside_the_generic_passes_is_an_error_even_where_no_entry_reads_it() {
    // A lever of 1e308 m on UR5's shoulder-lift joint overflows forces and composite inertias
    // in components that `Y S` and `Sᵀ f` about a coordinate axis do not read: the passes must
    // still report it (as they did when every product by zero carried it into the result).
    let text =
        std::fs::read_to_string(common::root().join("tests/fixtures/urdf/ur5.urdf")).unwrap();
    let lever = r#"xyz="0.0 0.13585 0.0""#;
    assert!(text.contains(lever));
    let m = model_from_urdf_str(&text.replacen(lever, r#"xyz="1e308 0 0""#, 1)).unwrap();
    assert!(m.kernel().is_none());
    let mut d = Data::new(&m);
    let q = [0.3; 6];
    overflow(crba(&m, &mut d, &q).map(|_| ()), "mass matrix[");
    overflow(gravity(&m, &mut d, &q).map(|_| ()), "gravity[");
    overflow(rnea(&m, &mut d, &q, &q, &q).map(|_| ()), "tau[");
    overflow(
        nonlinear_effects(&m, &mut d, &q, &q).map(|_| ()),
        "nonlinear effects[",
    );
    assert!(aba(&m, &mut d, &q, &q, &q).is_err());
    assert!(forward_dynamics(&m, &mut d, &q, &q, &q).is_err());

    // Two joints about z, the second 1e154 m up the axis, the inner link with 1e308 kg m² about
    // each axis: the composite inertia about x and y at the root overflows (1e308 + m·1e308),
    // and no entry of M reads those. M is refused all the same: the arm's inertia overflowed.
    let tall = r#"<robot name="tall"><link name="base"/>
      <link name="l1"><inertial><origin xyz="0.1 0 0"/><mass value="2"/>
        <inertia ixx="1e308" ixy="0" ixz="0" iyy="1e308" iyz="0" izz="1e308"/></inertial></link>
      <link name="l2"><inertial><origin xyz="0.2 0 0"/><mass value="1.5"/>
        <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.012" iyz="0" izz="0.011"/></inertial></link>
      <joint name="j1" type="continuous"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/></joint>
      <joint name="j2" type="continuous"><parent link="l1"/><child link="l2"/>
        <origin xyz="0 0 1e154"/><axis xyz="0 0 1"/></joint></robot>"#;
    let m = model_from_urdf_str(tall).unwrap();
    let mut d = Data::new(&m);
    overflow(crba(&m, &mut d, &[0.3, -0.2]).map(|_| ()), "mass matrix[");
}

#[test]
fn coriolis_matrix_is_linear_in_the_velocity_even_when_huge() {
    // C(q, s q̇) = s C(q, q̇): the polarisation used to cancel every digit at |q̇| ≈ 1e15.
    let m = puma560();
    let mut d = Data::new(&m);
    let q = [0.3, -0.5, 0.2, 0.1, -0.4, 0.6];
    let v = [0.7, -0.2, 0.5, 0.9, -0.3, 0.4];
    let unit = coriolis_matrix(&m, &mut d, &q, &v).unwrap().clone();
    for s in [1e3, 1e15, 1e100] {
        let big: Vec<f64> = v.iter().map(|x| x * s).collect();
        let c = coriolis_matrix(&m, &mut d, &q, &big).unwrap();
        for (a, b) in c.iter().zip(unit.iter()) {
            assert!(
                (a / s - b).abs() <= 1e-12 * (1.0 + b.abs()),
                "s = {s}: {a} vs {}",
                b * s
            );
        }
    }
}
