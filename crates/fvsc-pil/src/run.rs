//! A scenario case with its controller on the board (or the same f32 law on the host).

use std::sync::atomic::AtomicBool;

use fvsc_link::TorqueFault;
use fvsc_sim::scenario::Scenario;
use fvsc_sim::{Record, SimError, SimResult};

use crate::controller::{HostF32, PilController};
use crate::error::PilError;
use crate::link::{PilOptions, Ready};
use crate::spec::board_config;

/// Where the f32 controller runs.
#[derive(Clone, Debug, PartialEq)]
pub enum Target {
    /// On the emulated board, through the link.
    Board(PilOptions),
    /// On the host, the same law and the same f32 arithmetic.
    HostF32,
}

/// A PIL (or host f32) run: the simulation's result, and the board's report.
#[derive(Clone, Debug)]
pub struct PilRun {
    /// The closed loop's result (as `fvsc_sim` records it).
    pub result: SimResult,
    /// What the board reported (`None` on the host).
    pub ready: Option<Ready>,
}

/// Runs `controller` of `scenario` in `case` (its disturbances, realistic loop and noise as in
/// any run) with the controller on `target`; the plant, the reference and the recorder are
/// the host's, in f64. A link failure is returned as itself ([`PilError::step`] names the
/// step); `cancel` stops the run between steps.
pub fn run_case(
    scenario: &Scenario,
    case: &str,
    controller: &str,
    target: &Target,
    record: Record,
    cancel: Option<&AtomicBool>,
) -> Result<PilRun, PilError> {
    let spec = scenario
        .spec
        .controllers
        .get(controller)
        .ok_or_else(|| PilError::Law {
            field: "controller".into(),
            reason: format!(
                "no controller named {controller:?} (the scenario has {})",
                scenario
                    .spec
                    .controllers
                    .keys()
                    .cloned()
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        })?;
    let (sim, _) = scenario.prepared(case, controller, 0, None, record, cancel)?;
    let n = scenario.plant.nv();
    let fault: Option<TorqueFault> = match target {
        Target::Board(o) => o.fault,
        Target::HostF32 => None,
    };
    let config = board_config(
        spec,
        n,
        scenario.spec.control_dt,
        fault,
        &format!("controllers.{controller}."),
    )?;
    macro_rules! on {
        ($n:literal) => {{
            match target {
                Target::Board(opts) => {
                    let mut c = PilController::<$n>::start(&config, opts)?;
                    let ready = c.board().map(|b| b.ready);
                    let out = sim.run::<$n>(&mut c, None);
                    c.stop();
                    PilRun {
                        result: unwrap(out)?,
                        ready,
                    }
                }
                Target::HostF32 => {
                    let mut c = HostF32::<$n>::new(&config)?;
                    PilRun {
                        result: unwrap(sim.run::<$n>(&mut c, None))?,
                        ready: None,
                    }
                }
            }
        }};
    }
    Ok(match n {
        1 => on!(1),
        2 => on!(2),
        3 => on!(3),
        4 => on!(4),
        5 => on!(5),
        6 => on!(6),
        _ => {
            return Err(PilError::Law {
                field: "plant".into(),
                reason: format!(
                    "the board runs 1 to {} joints, not {n}",
                    fvsc_link::MAX_JOINTS
                ),
            })
        }
    })
}

/// A PIL failure inside the simulation as itself; anything else as [`PilError::Sim`].
fn unwrap(r: fvsc_sim::Result<SimResult>) -> Result<SimResult, PilError> {
    r.map_err(|e| match e {
        SimError::Callback { source, step, t } => match source.downcast::<PilError>() {
            Ok(p) => *p,
            Err(source) => PilError::Sim(SimError::Callback { step, t, source }),
        },
        other => PilError::Sim(other),
    })
}
