//! `fvsc.pil`: a scenario case with its controller on the emulated Cortex-M4F (fvsc-pil).

use std::path::PathBuf;
use std::time::Duration;

use fvsc_sim::{Record, SimError};
use pyo3::prelude::*;

use crate::errors;
use crate::simulation::PySimResult;

/// Runs `controller` in `case` of `scenario` (TOML text; `None`: the paper's) for `duration`
/// s (`None`: the scenario's), on the board (`on = "board"`: QEMU `qemu` on `firmware`, at
/// most `timeout` s per reply) or as the same f32 law on the host (`on = "host_f32"`). The
/// GIL is released; Ctrl-C stops the run between steps (and QEMU with it).
#[pyfunction]
#[pyo3(signature = (scenario, case, controller, on, firmware, qemu, timeout, duration, scenario_file = None))]
#[allow(clippy::too_many_arguments)]
pub fn _pil(
    py: Python<'_>,
    scenario: Option<&str>,
    case: &str,
    controller: &str,
    on: &str,
    firmware: Option<PathBuf>,
    qemu: &str,
    timeout: f64,
    duration: Option<f64>,
    scenario_file: Option<&str>,
) -> PyResult<PySimResult> {
    let mut spec = crate::pyserde::scenario(scenario, scenario_file)?;
    if let Some(d) = duration {
        spec.duration = d;
    }
    if !(timeout.is_finite() && timeout > 0.0 && timeout <= 3600.0) {
        return Err(errors::sim(SimError::bad(
            "timeout",
            "must be in (0, 3600] s",
            timeout,
        )));
    }
    let target = match on {
        "host_f32" => fvsc_pil::Target::HostF32,
        "board" => {
            let Some(firmware) = firmware else {
                return Err(errors::sim(SimError::spec(
                    "firmware",
                    "the board needs a firmware image (firmware/target/thumbv7em-none-eabihf/release/fvsc-firmware)",
                )));
            };
            let mut o = fvsc_pil::PilOptions::new(firmware);
            o.qemu = qemu.to_string();
            o.timeout = Duration::from_secs_f64(timeout);
            fvsc_pil::Target::Board(o)
        }
        other => {
            return Err(errors::sim(SimError::BadChoice {
                path: "on".into(),
                allowed: "board, host_f32",
                got: other.to_string(),
            }))
        }
    };
    let s = spec.build().map_err(errors::sim)?;
    let metrics = s.spec.metrics;
    let run = crate::interrupt::interruptible(py, |cancel| {
        fvsc_pil::run_case(&s, case, controller, &target, Record::All, Some(cancel))
    })?
    .map_err(errors::pil)?;
    Ok(PySimResult::new(
        run.result,
        Record::All,
        metrics,
        Some(s.reference_of(case)),
    ))
}
