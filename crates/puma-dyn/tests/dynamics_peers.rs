//! puma-dyn against Pinocchio (every algorithm, three arms) and the Robotics Toolbox (PUMA 560,
//! rigid and with actuators). Fixtures: `scripts/gen_dynamics_fixtures.py`.

#[path = "../../../tests/common/mod.rs"]
mod common;

use common::*;
use puma_dyn::{
    aba, coriolis_matrix, crba, forward_kinematics, frame_jacobian, gravity, model_from_urdf_file,
    nonlinear_effects, rnea, Data, Model,
};

const PIN_TOL: f64 = 1e-10;

struct Perm {
    /// ours[perm[k]] corresponds to pinocchio's joint k
    perm: Vec<usize>,
}

impl Perm {
    fn new(model: &Model, pin_names: &[String]) -> Self {
        assert_eq!(model.nv(), pin_names.len(), "dof");
        Perm {
            perm: pin_names
                .iter()
                .map(|n| model.joint_index(n).expect("joint"))
                .collect(),
        }
    }
    /// A pinocchio-ordered vector to ours.
    fn to_ours(&self, x: &[f64]) -> Vec<f64> {
        let mut out = vec![0.0; x.len()];
        for (k, &i) in self.perm.iter().enumerate() {
            out[i] = x[k];
        }
        out
    }
    /// Our vector in pinocchio order.
    fn to_pin(&self, x: &[f64]) -> Vec<f64> {
        self.perm.iter().map(|&i| x[i]).collect()
    }
    fn mat_to_pin(&self, m: &nalgebra::DMatrix<f64>) -> Vec<f64> {
        let mut out = Vec::new();
        for &i in &self.perm {
            for &j in &self.perm {
                out.push(m[(i, j)]);
            }
        }
        out
    }
}

fn flat(m: &[Vec<f64>]) -> Vec<f64> {
    m.iter().flatten().copied().collect()
}

fn check_against_pinocchio(fixture: &str) {
    let fx = load_json(fixture);
    let model = model_from_urdf_file(root().join(fx["urdf"].as_str().unwrap()))
        .expect("urdf")
        .rigid();
    let names = strings_of(&fx["joint_names"]);
    let p = Perm::new(&model, &names);
    assert_close(
        "gravity vector",
        model.gravity().as_slice(),
        &vec_of(&fx["gravity"]),
        0.0,
    );
    let ee = model.frame_index(fx["ee_frame"].as_str().unwrap()).unwrap();
    let mut data = Data::new(&model);
    let states = fx["states"].as_array().unwrap();
    assert!(states.len() >= 100);
    let mut worst = [0.0f64; 8];
    for s in states {
        let q = p.to_ours(&vec_of(&s["q"]));
        let v = p.to_ours(&vec_of(&s["v"]));
        let a = p.to_ours(&vec_of(&s["a"]));
        let tau = p.to_ours(&vec_of(&s["tau"]));
        let r = rnea(&model, &mut data, &q, &v, &a).unwrap().clone();
        worst[0] = worst[0].max(assert_close(
            "rnea",
            &p.to_pin(r.as_slice()),
            &vec_of(&s["rnea"]),
            PIN_TOL,
        ));
        let m = crba(&model, &mut data, &q).unwrap().clone();
        worst[1] = worst[1].max(assert_close(
            "crba",
            &p.mat_to_pin(&m),
            &flat(&mat_of(&s["crba"])),
            PIN_TOL,
        ));
        let g = gravity(&model, &mut data, &q).unwrap().clone();
        worst[2] = worst[2].max(assert_close(
            "gravity",
            &p.to_pin(g.as_slice()),
            &vec_of(&s["gravity"]),
            PIN_TOL,
        ));
        let n = nonlinear_effects(&model, &mut data, &q, &v)
            .unwrap()
            .clone();
        worst[3] = worst[3].max(assert_close(
            "nle",
            &p.to_pin(n.as_slice()),
            &vec_of(&s["nle"]),
            PIN_TOL,
        ));
        let c = coriolis_matrix(&model, &mut data, &q, &v).unwrap().clone();
        worst[4] = worst[4].max(assert_close(
            "coriolis",
            &p.mat_to_pin(&c),
            &flat(&mat_of(&s["coriolis"])),
            PIN_TOL,
        ));
        let dd = aba(&model, &mut data, &q, &v, &tau).unwrap().clone();
        // Relative to the largest acceleration: random torques on the light wrist give q̈ up to
        // ~3e5 rad/s², where 1e-10 absolute is under one ulp.
        let want = vec_of(&s["aba"]);
        let scale = 1.0 + want.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        worst[5] = worst[5]
            .max(assert_close("aba", &p.to_pin(dd.as_slice()), &want, PIN_TOL * scale) / scale);
        let frames = forward_kinematics(&model, &mut data, &q).unwrap().to_vec();
        let want_frames = s["frames"].as_object().unwrap();
        assert_eq!(
            want_frames.len(),
            model.frames().len(),
            "one frame per link"
        );
        for (name, h) in want_frames {
            let k = model.frame_index(name).unwrap();
            let got = frames[k].to_homogeneous();
            let got_rows: Vec<f64> = (0..4)
                .flat_map(|i| (0..4).map(move |j| (i, j)))
                .map(|(i, j)| got[(i, j)])
                .collect();
            worst[6] = worst[6].max(assert_close(
                &format!("frame {name}"),
                &got_rows,
                &flat(&mat_of(h)),
                PIN_TOL,
            ));
        }
        let j = frame_jacobian(&model, &mut data, &q, ee).unwrap().clone();
        let want_j = mat_of(&s["jacobian"]);
        let mut got_j = Vec::new();
        for row in 0..6 {
            for &col in &p.perm {
                got_j.push(j[(row, col)]);
            }
        }
        worst[7] = worst[7].max(assert_close("jacobian", &got_j, &flat(&want_j), PIN_TOL));
    }
    eprintln!("{fixture}: worst |diff| rnea {:.1e} crba {:.1e} g {:.1e} nle {:.1e} C {:.1e} aba {:.1e} fk {:.1e} J {:.1e}",
        worst[0], worst[1], worst[2], worst[3], worst[4], worst[5], worst[6], worst[7]);
}

#[test]
fn puma560_equals_pinocchio() {
    check_against_pinocchio("tests/fixtures/dynamics/puma560.json");
}

#[test]
fn builtin_puma560_is_the_fixture_urdf() {
    let from_file = model_from_urdf_file(root().join("crates/puma-dyn/data/puma560.urdf")).unwrap();
    assert_eq!(from_file, puma_dyn::puma560_rigid());
}

#[test]
fn ur5_equals_pinocchio() {
    check_against_pinocchio("tests/fixtures/dynamics/ur5.json");
}

#[test]
fn panda_equals_pinocchio() {
    check_against_pinocchio("tests/fixtures/dynamics/panda.json");
}

fn rtb_check(model: &Model, s: &serde_json::Value, key: &str) {
    let q = vec_of(&s["q"]);
    let v = vec_of(&s["v"]);
    let a = vec_of(&s["a"]);
    let tau = vec_of(&s["tau"]);
    let want = &s[key];
    let mut data = Data::new(model);
    let tol = 1e-9;
    let what = |w: &str| format!("{key} {w}");
    assert_rel(
        &what("rne"),
        rnea(model, &mut data, &q, &v, &a).unwrap().as_slice(),
        &vec_of(&want["rne"]),
        tol,
    );
    let m = crba(model, &mut data, &q).unwrap().clone();
    let want_m = flat(&mat_of(&want["inertia"]));
    let got_m: Vec<f64> = (0..6)
        .flat_map(|i| (0..6).map(move |j| (i, j)))
        .map(|(i, j)| m[(i, j)])
        .collect();
    assert_rel(&what("inertia"), &got_m, &want_m, tol);
    assert_rel(
        &what("gravload"),
        gravity(model, &mut data, &q).unwrap().as_slice(),
        &vec_of(&want["gravload"]),
        tol,
    );
    let c = coriolis_matrix(model, &mut data, &q, &v).unwrap().clone();
    let got_c: Vec<f64> = (0..6)
        .flat_map(|i| (0..6).map(move |j| (i, j)))
        .map(|(i, j)| c[(i, j)])
        .collect();
    assert_rel(
        &what("coriolis"),
        &got_c,
        &flat(&mat_of(&want["coriolis"])),
        tol,
    );
    let acc = vec_of(&want["accel"]);
    assert_rel(
        &what("accel (aba)"),
        aba(model, &mut data, &q, &v, &tau).unwrap().as_slice(),
        &acc,
        tol,
    );
    assert_rel(
        &what("accel (cholesky)"),
        puma_dyn::forward_dynamics(model, &mut data, &q, &v, &tau)
            .unwrap()
            .as_slice(),
        &acc,
        tol,
    );
}

#[test]
fn puma560_equals_robotics_toolbox() {
    let fx = load_json("tests/fixtures/dynamics/puma560_rtb.json");
    let motors = mat_of(&fx["motors"]);
    for (j, m) in motors.iter().enumerate() {
        let (jm, g, b, tp, tn) = puma_dyn::PUMA560_MOTORS[j];
        assert_eq!(
            vec![jm, g, b, tp, tn],
            *m,
            "motor constants of joint {}",
            j + 1
        );
    }
    let full = puma_dyn::puma560();
    let rigid = puma_dyn::puma560_rigid();
    let mut data = Data::new(&full);
    for s in fx["states"].as_array().unwrap() {
        rtb_check(&full, s, "full");
        rtb_check(&rigid, s, "rigid");
        let q = vec_of(&s["q"]);
        let frames = forward_kinematics(&full, &mut data, &q).unwrap();
        let ee = frames[full.end_effector()].to_homogeneous();
        let got: Vec<f64> = (0..4)
            .flat_map(|i| (0..4).map(move |j| (i, j)))
            .map(|(i, j)| ee[(i, j)])
            .collect();
        assert_close("fkine", &got, &flat(&mat_of(&s["fkine"])), 1e-12);
        let j = puma_dyn::jacobian(&full, &mut data, &q).unwrap();
        let got: Vec<f64> = (0..6)
            .flat_map(|i| (0..6).map(move |k| (i, k)))
            .map(|(i, k)| j[(i, k)])
            .collect();
        assert_close("jacob0", &got, &flat(&mat_of(&s["jacob0"])), 1e-12);
    }
}
