//! Processor-in-the-loop runs on the emulated Cortex-M4F (QEMU mps2-an386): the loop closed
//! through the board equals the host's f32 loop bit for bit, a torque fault on the board
//! changes the loop, and lost or corrupted frames are typed errors naming the step. Needs
//! `qemu-system-arm` and the thumbv7em-none-eabihf target (the test command installs both);
//! it fails, never skips, when they are missing.

use std::path::PathBuf;
use std::process::Command;
use std::sync::OnceLock;

use fvsc_link::ErrorCode;
use fvsc_pil::{run_case, LinkFault, PilError, PilOptions, Target, TorqueFault};
use fvsc_sim::scenario::{Scenario, ScenarioSpec};
use fvsc_sim::Record;

const FW: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../firmware");

/// Builds the firmware (`fuzzy_smc`: with the fuzzy SMC) and returns its ELF.
fn firmware(fuzzy_smc: bool) -> PathBuf {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let mut build = Command::new(cargo);
    build
        .current_dir(FW)
        .args(["build", "--release", "--quiet"]);
    let dir = if fuzzy_smc {
        build.args([
            "--features",
            "fuzzy_smc",
            "--target-dir",
            "target/fuzzy_smc",
        ]);
        "target/fuzzy_smc"
    } else {
        "target"
    };
    for v in [
        "CARGO_TARGET_DIR",
        "RUSTFLAGS",
        "CARGO_ENCODED_RUSTFLAGS",
        "CARGO_BUILD_TARGET",
    ] {
        build.env_remove(v);
    }
    let out = build.output().expect("cargo runs");
    assert!(
        out.status.success(),
        "firmware build failed:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    PathBuf::from(format!(
        "{FW}/{dir}/thumbv7em-none-eabihf/release/fvsc-firmware"
    ))
}

fn small() -> &'static PathBuf {
    static F: OnceLock<PathBuf> = OnceLock::new();
    F.get_or_init(|| firmware(false))
}

fn full() -> &'static PathBuf {
    static F: OnceLock<PathBuf> = OnceLock::new();
    F.get_or_init(|| firmware(true))
}

/// The paper's scenario, `duration` long, with a model-free fuzzy SMC added as `fsmc`.
fn scenario(duration: f64) -> Scenario {
    let mut text =
        fvsc_sim::PAPER_TOML.replace("duration = 10.0", &format!("duration = {duration}"));
    text.push_str(
        "\n[controllers.fsmc]\nlaw = \"fuzzy_sliding_mode\"\nlambda = 15.0\nk = [150.0, 250.0, 60.0]\n\
         phi_s = 0.05\nphi_ds = 2.0\nequivalent = false\ntorque_limit = [300.0, 400.0, 200.0]\n",
    );
    ScenarioSpec::from_toml(&text).unwrap().build().unwrap()
}

fn board(fw: &PathBuf) -> PilOptions {
    PilOptions::new(fw)
}

/// `controller` in `paper_fig` of `s` on `target`, every instant recorded.
fn run(s: &Scenario, controller: &str, target: Target) -> Result<fvsc_pil::PilRun, PilError> {
    run_case(s, "paper_fig", controller, &target, Record::All, None)
}

#[test]
fn the_loop_through_the_board_equals_the_host_f32_loop_bit_for_bit_and_stays_near_f64() {
    let s = scenario(1.0);
    let pil = run(&s, "pd_fvsc", Target::Board(board(small()))).unwrap();
    let host = run(&s, "pd_fvsc", Target::HostF32).unwrap();
    let (a, b) = (&pil.result.trace, &host.result.trace);
    assert_eq!(a.q.len(), 3 * 1001);
    for (name, x, y) in [
        ("q", &a.q, &b.q),
        ("qd", &a.qd, &b.qd),
        ("tau", &a.tau, &b.tau),
    ] {
        let bits = |v: &Vec<f64>| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert!(
            bits(x) == bits(y),
            "{name} differs between the board and the host f32 loop"
        );
    }
    let ready = pil.ready.unwrap();
    assert_eq!((ready.n, ready.law), (3, fvsc_link::board::LAW_PD_FVSC));
    // The f64 law on the host: the f32 controller stays within 2e-5 rad of it.
    let f64run = s
        .run("paper_fig", "pd_fvsc", 0, None, Record::All, None)
        .unwrap();
    let worst =
        a.q.iter()
            .zip(&f64run.trace.q)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max);
    assert!(worst < 2e-5, "f32 vs f64 loop: {worst:e} rad");
    assert!(worst > 0.0, "f32 and f64 cannot agree to the bit");
}

#[test]
fn a_torque_fault_on_the_board_changes_the_loop_from_its_step_on() {
    let s = scenario(0.5);
    let mut opts = board(small());
    opts.fault = Some(TorqueFault {
        step: 200,
        joint: 1,
        delta: 5.0,
    });
    let faulty = run(&s, "pd_fvsc", Target::Board(opts)).unwrap();
    let host = run(&s, "pd_fvsc", Target::HostF32).unwrap();
    let (a, b) = (&faulty.result.trace, &host.result.trace);
    // Rows up to the fault's step are identical (row k holds the state before torque k acts
    // on it, plus torque k); from there the applied torque and then the motion differ.
    assert_eq!(a.tau[..3 * 200], b.tau[..3 * 200]);
    assert_eq!(a.q[..3 * 201], b.q[..3 * 201]);
    let jump = a.tau[3 * 200 + 1] - b.tau[3 * 200 + 1];
    assert!(
        (jump - 5.0).abs() < 1e-3,
        "the board's torque at the fault's step: {jump} N m off"
    );
    let moved =
        a.q.iter()
            .zip(&b.q)
            .skip(3 * 202)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max);
    assert!(moved > 1e-6, "the fault did not reach the plant: {moved:e}");
}

#[test]
fn lost_and_corrupted_frames_are_typed_errors_naming_the_step() {
    let s = scenario(0.2);
    for (fault, code, step) in [
        (LinkFault::Drop { step: 50 }, ErrorCode::Lost, 50),
        (LinkFault::Corrupt { step: 70 }, ErrorCode::BadCrc, 70),
    ] {
        let mut opts = board(small());
        opts.link_fault = Some(fault);
        let err = run(&s, "pd_fvsc", Target::Board(opts)).unwrap_err();
        match &err {
            PilError::Board { step: at, code: c } => assert_eq!((*at, *c), (step, code), "{err}"),
            other => panic!("{fault:?}: {other}"),
        }
        assert_eq!(err.step(), Some(step));
        assert!(
            err.to_string().contains(&format!("at step {step}")),
            "{err}"
        );
    }
}

#[test]
fn the_fuzzy_smc_runs_on_the_full_firmware_and_the_small_one_refuses_it() {
    let s = scenario(0.5);
    let pil = run(&s, "fsmc", Target::Board(board(full()))).unwrap();
    let host = run(&s, "fsmc", Target::HostF32).unwrap();
    assert!(
        pil.result.trace.q == host.result.trace.q && pil.result.trace.tau == host.result.trace.tau
    );
    assert_eq!(pil.ready.unwrap().law, fvsc_link::board::LAW_FUZZY_SMC);
    // The proposed controller on the full firmware too: both laws are selectable over the link.
    let pd = run(&s, "pd_fvsc", Target::Board(board(full()))).unwrap();
    let pd_host = run(&s, "pd_fvsc", Target::HostF32).unwrap();
    assert!(pd.result.trace.q == pd_host.result.trace.q);
    let err = run(&s, "fsmc", Target::Board(board(small()))).unwrap_err();
    assert!(
        matches!(
            err,
            PilError::Board {
                code: ErrorCode::UnsupportedLaw,
                step: 0
            }
        ),
        "{err}"
    );
}

#[test]
fn laws_the_board_cannot_run_and_missing_tools_are_typed_errors() {
    let s = scenario(0.1);
    let err = run(&s, "pd_gravity", Target::HostF32).unwrap_err();
    assert!(
        matches!(&err, PilError::Law { field, .. } if field == "controllers.pd_gravity.law"),
        "{err}"
    );
    let err = run(&s, "pd_fvsc_serial", Target::HostF32).unwrap_err();
    assert!(
        matches!(&err, PilError::Law { field, .. } if field == "controllers.pd_fvsc_serial.equivalent"),
        "{err}"
    );
    let err = run(&s, "nope", Target::HostF32).unwrap_err();
    assert!(err.to_string().contains("nope"), "{err}");
    let err = run(
        &s,
        "pd_fvsc",
        Target::Board(board(&PathBuf::from("/nonexistent.elf"))),
    )
    .unwrap_err();
    assert!(matches!(err, PilError::NoFirmware { .. }), "{err}");
    let mut opts = board(small());
    opts.qemu = "true".into(); // exits at once, never connects
    let err = run(&s, "pd_fvsc", Target::Board(opts)).unwrap_err();
    assert!(matches!(err, PilError::NoConnection { .. }), "{err}");
    let mut opts = board(small());
    opts.qemu = "/nonexistent/qemu".into();
    let err = run(&s, "pd_fvsc", Target::Board(opts)).unwrap_err();
    assert!(matches!(err, PilError::Spawn { .. }), "{err}");
}
