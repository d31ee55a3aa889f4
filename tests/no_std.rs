//! fvsc-core's default build links neither std nor alloc: a `#![no_std]` staticlib with its own
//! panic handler (tests/no_std_probe) must build against it.

use std::process::{Command, Output};

/// `cargo build` of the probe crate at `manifest`, in a target directory of its own.
fn build_probe(manifest: &str) -> Output {
    let root = env!("CARGO_MANIFEST_DIR");
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    Command::new(cargo)
        .args(["build", "--quiet", "--manifest-path", manifest])
        .env("CARGO_TARGET_DIR", format!("{root}/target/no_std_probe"))
        .output()
        .expect("cargo runs")
}

#[test]
fn default_build_is_no_std() {
    let root = env!("CARGO_MANIFEST_DIR");
    let out = build_probe(&format!("{root}/tests/no_std_probe/Cargo.toml"));
    assert!(
        out.status.success(),
        "the no_std probe failed to build:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn the_probe_really_detects_std() {
    // The same probe with fvsc-core's `std` feature on must fail, or the test above proves nothing.
    let root = env!("CARGO_MANIFEST_DIR");
    let dir = format!("{root}/target/no_std_probe_negative");
    std::fs::create_dir_all(format!("{dir}/src")).unwrap();
    let manifest = std::fs::read_to_string(format!("{root}/tests/no_std_probe/Cargo.toml"))
        .unwrap()
        .replace(
            "path = \"../../crates/fvsc-core\" }",
            &format!("path = \"{root}/crates/fvsc-core\", features = [\"std\"] }}"),
        );
    assert!(manifest.contains("features = [\"std\"]"));
    std::fs::write(format!("{dir}/Cargo.toml"), manifest).unwrap();
    let lib = std::fs::read_to_string(format!("{root}/tests/no_std_probe/src/lib.rs")).unwrap();
    std::fs::write(format!("{dir}/src/lib.rs"), lib).unwrap();
    let out = build_probe(&format!("{dir}/Cargo.toml"));
    assert!(
        !out.status.success(),
        "a probe that links std built anyway: the check is blind"
    );
}
