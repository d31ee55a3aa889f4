//! Every malformed URDF gives its own error variant; no input makes the loader panic.

#[path = "../../../tests/common/mod.rs"]
mod common;

use common::*;
use proptest::prelude::*;
use puma_dyn::{model_from_urdf_file, model_from_urdf_str, Data, Error};

fn variant_name(e: &Error) -> String {
    let dbg = format!("{e:?}");
    dbg.split(|c: char| !c.is_alphanumeric())
        .next()
        .unwrap_or_default()
        .to_string()
}

#[test]
fn malformed_corpus_gives_specific_errors() {
    let dir = root().join("tests/fixtures/urdf_malformed");
    let expected = load_json("tests/fixtures/urdf_malformed/expected.json");
    let expected = expected.as_object().unwrap();
    assert!(expected.len() >= 20, "corpus has {} files", expected.len());
    let mut files = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().and_then(|e| e.to_str()) != Some("urdf") {
            continue;
        }
        files += 1;
        let name = path.file_name().unwrap().to_str().unwrap();
        let want = expected
            .get(name)
            .unwrap_or_else(|| panic!("{name} missing from expected.json"))
            .as_str()
            .unwrap();
        match model_from_urdf_file(&path) {
            Ok(_) => panic!("{name}: loaded, expected {want}"),
            Err(e) => {
                assert_eq!(variant_name(&e), want, "{name}: got {e}");
                assert!(!e.to_string().is_empty());
            }
        }
    }
    assert_eq!(files, expected.len());
}

#[test]
fn errors_name_the_culprit() {
    let dir = root().join("tests/fixtures/urdf_malformed");
    let msg = |f: &str| model_from_urdf_file(dir.join(f)).unwrap_err().to_string();
    assert!(
        msg("negative_mass.urdf").contains("\"l1\"") && msg("negative_mass.urdf").contains("-2")
    );
    assert!(msg("zero_axis.urdf").contains("\"j1\""));
    assert!(msg("unknown_child.urdf").contains("ghost"));
    assert!(msg("floating_joint.urdf").contains("floating"));
    assert!(msg("inf_origin.urdf").contains("origin"));
}

#[test]
fn missing_file_is_an_io_error() {
    let e = model_from_urdf_file("/nonexistent/robot.urdf").unwrap_err();
    assert!(matches!(e, Error::Io { .. }), "{e:?}");
}

#[test]
fn sizes_and_non_finite_inputs_are_rejected() {
    let model = puma_dyn::puma560();
    let mut data = Data::new(&model);
    let z = [0.0; 6];
    let e = puma_dyn::rnea(&model, &mut data, &[0.0; 5], &z, &z).unwrap_err();
    assert_eq!(
        e,
        Error::SizeMismatch {
            what: "q",
            expected: 6,
            got: 5
        }
    );
    let e = puma_dyn::aba(&model, &mut data, &z, &z, &[0.0; 7]).unwrap_err();
    assert_eq!(
        e,
        Error::SizeMismatch {
            what: "tau",
            expected: 6,
            got: 7
        }
    );
    let mut v = z;
    v[3] = f64::NAN;
    let e = puma_dyn::nonlinear_effects(&model, &mut data, &z, &v).unwrap_err();
    assert!(
        matches!(e, Error::NonFinite { ref what, .. } if what == "qd[3]"),
        "{e:?}"
    );
    let other = puma_dyn::puma560_three_dof([0.0; 3], true).unwrap();
    let mut small = Data::new(&other);
    assert!(matches!(
        puma_dyn::crba(&model, &mut small, &z),
        Err(Error::SizeMismatch { .. })
    ));
    assert!(matches!(
        puma_dyn::frame_jacobian(&model, &mut data, &z, 99),
        Err(Error::IndexOutOfRange { .. })
    ));
}

fn mutate(text: &str, edits: &[(usize, u8, u8)]) -> String {
    let mut bytes = text.as_bytes().to_vec();
    for &(pos, op, byte) in edits {
        if bytes.is_empty() {
            break;
        }
        let i = pos % bytes.len();
        match op % 4 {
            0 => bytes[i] = byte,
            1 => {
                bytes.remove(i);
            }
            2 => bytes.insert(i, byte),
            _ => bytes.truncate(i),
        }
    }
    String::from_utf8_lossy(&bytes).into_owned()
}

fn exercise(text: &str) {
    if let Ok(model) = model_from_urdf_str(text) {
        let mut data = Data::new(&model);
        let q = vec![0.3; model.nv()];
        let _ = puma_dyn::rnea(&model, &mut data, &q, &q, &q);
        let _ = puma_dyn::aba(&model, &mut data, &q, &q, &q);
        let _ = puma_dyn::forward_dynamics(&model, &mut data, &q, &q, &q);
        let _ = puma_dyn::coriolis_matrix(&model, &mut data, &q, &q);
        let _ = puma_dyn::jacobian(&model, &mut data, &q);
    }
}

const ARM: &str = r#"<robot name="arm">
  <link name="base"/>
  <link name="l1"><inertial><origin xyz="0 0 0.1" rpy="0.1 0 0"/><mass value="2"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.05"/></inertial></link>
  <link name="l2"><inertial><origin xyz="0.2 0 0"/><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/></inertial></link>
  <link name="tip"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><origin xyz="0 0 0.3"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="50" velocity="2"/><dynamics damping="0.1" friction="0.2"/></joint>
  <joint name="j2" type="prismatic"><parent link="l1"/><child link="l2"/><origin xyz="0 0 0.2" rpy="1.57 0 0"/><axis xyz="1 0 0"/><limit lower="0" upper="0.5" effort="100" velocity="1"/></joint>
  <joint name="fix" type="fixed"><parent link="l2"/><child link="tip"/><origin xyz="0.3 0 0"/></joint>
</robot>"#;

proptest! {
    #![proptest_config(ProptestConfig { cases: 400, ..ProptestConfig::default() })]

    #[test]
    fn corrupted_urdf_never_panics(edits in proptest::collection::vec((any::<usize>(), any::<u8>(), any::<u8>()), 1..8), which in 0usize..2) {
        let base = if which == 0 { ARM } else { puma_dyn::PUMA560_URDF };
        exercise(&mutate(base, &edits));
    }

    #[test]
    fn random_text_never_panics(text in "\\PC{0,200}") {
        exercise(&text);
    }

    /// Markup soup: tags, comments, CDATA, quotes and the dropped elements in any order and
    /// nesting, inside a robot (the pre-pass and the parser must never panic or overflow).
    #[test]
    fn markup_soup_never_panics(parts in proptest::collection::vec(prop_oneof![
        Just("<link name=\"a\">"), Just("</link>"), Just("<visual>"), Just("</visual>"),
        Just("<collision/>"), Just("<material name='m'><texture/>"), Just("</material>"),
        Just("<!-- <visual> -->"), Just("<![CDATA[</robot>]]>"), Just("<x a=\">\">"), Just("</x>"),
        Just("<?pi ?>"), Just("<"), Just(">"), Just("\""), Just("text"),
    ], 0..60), depth in 0usize..400) {
        let text = format!("<robot name=\"r\">{}{}{}</robot>", "<x>".repeat(depth), parts.concat(), "</x>".repeat(depth));
        exercise(&text);
    }

    #[test]
    fn random_numbers_in_valid_structure_never_panic(
        xyz in proptest::array::uniform3(prop_oneof![any::<f64>(), -10.0f64..10.0]),
        mass in prop_oneof![any::<f64>(), 0.0f64..10.0],
        inertia in proptest::array::uniform6(prop_oneof![any::<f64>(), -1.0f64..1.0]),
        axis in proptest::array::uniform3(prop_oneof![any::<f64>(), -1.0f64..1.0]),
    ) {
        let text = format!(
            r#"<robot name="r"><link name="base"/><link name="l1"><inertial><origin xyz="{} {} {}"/><mass value="{mass}"/><inertia ixx="{}" ixy="{}" ixz="{}" iyy="{}" iyz="{}" izz="{}"/></inertial></link>
            <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="{} {} {}"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>"#,
            xyz[0], xyz[1], xyz[2], inertia[0], inertia[1], inertia[2], inertia[3], inertia[4], inertia[5], axis[0], axis[1], axis[2]);
        exercise(&text);
    }
}

#[test]
fn nesting_is_bounded_and_visual_oddities_are_skipped() {
    let deep = format!(
        "<robot name=\"r\"><link name=\"a\">{}{}</link></robot>",
        "<x>".repeat(20_000),
        "</x>".repeat(20_000)
    );
    let err = model_from_urdf_str(&deep).unwrap_err().to_string();
    assert!(err.contains("nested deeper than 256"), "{err}");
    let odd = ARM.replace(
        "</robot>",
        "<material name=\"m\"><texture/></material><gazebo><plugin/></gazebo></robot>",
    );
    assert_eq!(
        model_from_urdf_str(&odd).unwrap(),
        model_from_urdf_str(ARM).unwrap()
    );
}

#[test]
fn arm_sample_loads() {
    let m = model_from_urdf_str(ARM).unwrap();
    assert_eq!(m.nv(), 2);
    assert_eq!(m.joint_names(), ["j1", "j2"]);
    assert_eq!(m.actuators()[0].viscous, 0.1);
    assert_eq!(m.actuators()[0].coulomb_negative, -0.2);
    assert_eq!(m.limits()[1].upper, 0.5);
    assert_eq!(m.frames()[m.end_effector()].name, "tip");
}

#[test]
fn a_derived_model_whose_inertia_overflows_is_an_error_not_a_model_that_cannot_be_rebuilt() {
    use puma_dyn::nalgebra::{Matrix3, Vector3};
    // A 1e308 kg payload on the locked arm: the link's inertia about its centre of mass
    // overflows. An error naming the link, as rebuilding the model from its parts gives.
    let locked = puma_dyn::puma560()
        .locked(&[(0, 0.1), (4, 0.1), (5, 0.1)])
        .unwrap();
    let e = locked
        .with_payload(1e308, Vector3::zeros(), Matrix3::identity() * 1e-3)
        .unwrap_err();
    assert!(matches!(e, Error::NonFinite { .. }), "{e}");
    // An ordinary payload still loads.
    let loaded = locked
        .with_payload(2.0, Vector3::zeros(), Matrix3::identity() * 1e-3)
        .unwrap();
    assert_eq!(loaded.nv(), 3);
}
