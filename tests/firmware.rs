//! The firmware example on an emulated Cortex-M4F (QEMU mps2-an386) computes bit for bit the
//! torques the host computes with the same f32 controller, and within 1e-4 of the f64 run.
//! Needs `qemu-system-arm` and the thumbv7em-none-eabihf target (the test command installs
//! both); it fails, never skips, when they are missing.
#![allow(dead_code, clippy::needless_range_loop)]

use std::process::Command;

use fvsc_core::control::{Controller, Sample};

#[path = "../firmware/src/shared.rs"]
mod shared;

#[path = "../examples/gen_firmware_inputs.rs"]
mod gen;

const FW: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/firmware");

fn host_f32() -> Vec<[u32; 6]> {
    let mut ctrl = shared::controller().expect("controller");
    let mut out = Vec::new();
    assert!(shared::run(
        &mut ctrl,
        |_, t| out.push(t.map(f32::to_bits)),
        |_| {}
    ));
    out
}

fn firmware() -> Vec<[u32; 6]> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let mut build = Command::new(cargo);
    build
        .current_dir(FW)
        .args(["build", "--release", "--quiet"]);
    for v in [
        "CARGO_TARGET_DIR",
        "RUSTFLAGS",
        "CARGO_ENCODED_RUSTFLAGS",
        "CARGO_BUILD_TARGET",
    ] {
        build.env_remove(v);
    }
    let b = build.output().expect("cargo runs");
    assert!(
        b.status.success(),
        "firmware build failed:\n{}",
        String::from_utf8_lossy(&b.stderr)
    );
    let elf = format!("{FW}/target/thumbv7em-none-eabihf/release/fvsc-firmware");
    let run = Command::new("timeout")
        .args([
            "120",
            "qemu-system-arm",
            "-cpu",
            "cortex-m4",
            "-machine",
            "mps2-an386",
            "-nographic",
            "-semihosting-config",
            "enable=on,target=native",
            "-monitor",
            "none",
            "-serial",
            "none",
            "-kernel",
            &elf,
        ])
        .output()
        .expect("qemu-system-arm must be installed (apt-get install qemu-system-arm)");
    let text = String::from_utf8_lossy(&run.stdout);
    assert!(
        run.status.success(),
        "firmware exited with {:?}:\n{text}\n{}",
        run.status,
        String::from_utf8_lossy(&run.stderr)
    );
    assert!(text.lines().any(|l| l == "DONE"), "{text}");
    text.lines()
        .filter(|l| {
            l.split_whitespace().count() == 7
                && l.chars().next().is_some_and(|c| c.is_ascii_digit())
        })
        .map(|l| {
            let w: Vec<&str> = l.split_whitespace().collect();
            std::array::from_fn(|j| u32::from_str_radix(w[j + 1], 16).expect("hex"))
        })
        .collect()
}

/// Every number in the data rows (rustfmt may re-wrap the committed file).
fn numbers(text: &str) -> Vec<f64> {
    text.lines()
        .filter_map(|l| {
            let toks: Vec<&str> = l
                .split(|c: char| c == ',' || c == '[' || c == ']' || c.is_whitespace())
                .filter(|t| !t.is_empty())
                .collect();
            let vals: Option<Vec<f64>> = toks.iter().map(|t| t.parse::<f64>().ok()).collect();
            vals.filter(|v| !v.is_empty())
        })
        .flatten()
        .collect()
}

#[test]
fn committed_inputs_are_what_the_generator_writes() {
    let committed = std::fs::read_to_string(format!("{FW}/src/inputs.rs")).unwrap();
    let fresh = gen::inputs_rs();
    assert_eq!(numbers(&fresh).len(), 2 * 6 * shared::STEPS);
    assert!(
        committed == fresh,
        "firmware/src/inputs.rs is stale: run `cargo run --release --example gen_firmware_inputs`"
    );
}

#[test]
fn firmware_is_bit_identical_to_the_host_and_close_to_f64() {
    let host = host_f32();
    let target = firmware();
    assert_eq!(target.len(), shared::STEPS);
    for (k, (h, t)) in host.iter().zip(&target).enumerate() {
        assert_eq!(h, t, "step {k}: host {h:08x?} vs firmware {t:08x?}");
    }
    // The same loop in f64 on the host.
    let mut c64 = fvsc_core::control::presets::puma560_pd_fvsc::<f64>().unwrap();
    let mut scale = 0.0f64;
    let mut worst = 0.0f64;
    for k in 0..shared::STEPS {
        let s32 = shared::sample(k);
        let up = |a: [f32; 6]| a.map(f64::from);
        let s = Sample {
            q: up(s32.q),
            qd: up(s32.qd),
            q_des: up(s32.q_des),
            qd_des: up(s32.qd_des),
            qdd_des: up(s32.qdd_des),
        };
        let t64 = c64.step(&s, f64::from(shared::DT), None).unwrap().torque;
        for j in 0..6 {
            scale = scale.max(t64[j].abs());
            worst = worst.max((t64[j] - f64::from(f32::from_bits(target[k][j]))).abs());
        }
    }
    assert!(
        worst <= 1e-4 * scale,
        "f32 firmware vs f64 host: {worst:e} against max |tau| {scale}"
    );
}
