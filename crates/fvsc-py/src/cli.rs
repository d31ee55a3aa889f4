//! `fvsc` and `python -m fvsc`: the command line (`fvsc_cli::main_with`, the same code as the
//! `fvsc` binary) run in this process, off the GIL, stopped by Ctrl-C.

use std::ffi::OsString;

use pyo3::prelude::*;

use crate::interrupt::interruptible;

/// Runs the command line on `argv` (`argv[0]` is the program name its usage lines show) and
/// returns its exit code; `python` is the interpreter that runs the parts written in Python
/// (`compare`'s search, `reproduce --plot`). Ctrl-C stops the run at its next control instant
/// and raises `KeyboardInterrupt`.
#[pyfunction]
#[pyo3(signature = (argv, python = None))]
pub fn _cli(py: Python<'_>, argv: Vec<OsString>, python: Option<OsString>) -> PyResult<i32> {
    interruptible(py, |cancel| {
        fvsc_cli::main_with(
            argv,
            &fvsc_cli::Context {
                python,
                cancel: Some(cancel),
            },
        )
    })
}

/// The command line's plain progress line (`120/640 runs, 85.2 runs/s, elapsed 1.4 s, ETA
/// 6.1 s`): `done` of `total` items called `unit` after `elapsed` seconds.
#[pyfunction]
pub fn _progress_line(done: u64, total: u64, unit: &str, elapsed: f64) -> String {
    fvsc_cli::progress_line(done, total, unit, elapsed)
}

/// The instruction set the batched dynamics and the lock-step lanes use in this process:
/// `FVSC_ISA`'s (`portable`, `avx2`, `avx512`) or the fastest this CPU has. Raises
/// `FvscError` when `FVSC_ISA` names none, or one this CPU lacks.
#[pyfunction]
pub fn _isa() -> PyResult<&'static str> {
    puma_dyn::Isa::from_env()
        .map(puma_dyn::Isa::name)
        .map_err(crate::errors::dynamics)
}
