//! The two f32 controllers a PIL comparison needs, both `fvsc_sim` [`SimController`]s: the
//! board over the link ([`PilController`]) and the same law stepped on the host
//! ([`HostF32`]). Both round the sample to f32 the same way ([`sample_in`]).

use fvsc_core::control::{ModelTerms, Sample, Terms};
use fvsc_link::{BoardLaw, Config, SampleIn, MAX_JOINTS};
use fvsc_sim::sim::{SimController, StepError};

use crate::error::PilError;
use crate::link::{Board, PilOptions};

/// `s` rounded to f32 (round to nearest), with its step counter.
pub fn sample_in<const N: usize>(s: &Sample<f64, N>, step: u32) -> SampleIn {
    let mut out = SampleIn {
        step,
        ..SampleIn::default()
    };
    for j in 0..N.min(MAX_JOINTS) {
        out.q[j] = s.q[j] as f32;
        out.qd[j] = s.qd[j] as f32;
        out.q_des[j] = s.q_des[j] as f32;
        out.qd_des[j] = s.qd_des[j] as f32;
        out.qdd_des[j] = s.qdd_des[j] as f32;
    }
    out
}

fn terms<const N: usize>(tau: &[f32; MAX_JOINTS]) -> Terms<f64, N> {
    let mut t = Terms::default();
    for ((out, part), x) in t.torque.iter_mut().zip(t.switching.iter_mut()).zip(tau) {
        *out = f64::from(*x);
        *part = *out;
    }
    t
}

/// The terms of one step's torques `tau`, the step counter `*step` advanced (an error leaves
/// it, and ends the run).
fn advance<const N: usize>(
    tau: Result<[f32; MAX_JOINTS], PilError>,
    step: &mut u32,
) -> Result<Terms<f64, N>, StepError> {
    let tau = tau.map_err(|e| StepError::Callback(Box::new(e)))?;
    *step = step.wrapping_add(1);
    Ok(terms(&tau))
}

/// The controller on the board: each step is one frame to QEMU and one back. The torques are
/// the board's (recorded as the `switching` part too: the board reports only the sum);
/// `parameters()` is empty (θ lives on the board). Dropping it stops QEMU.
pub struct PilController<const N: usize> {
    board: Option<Board>,
    step: u32,
    reconfigure: bool,
}

impl<const N: usize> PilController<N> {
    /// Starts the board with `config` (for `N` joints).
    pub fn start(config: &Config, opts: &PilOptions) -> Result<Self, PilError> {
        if config.n != N {
            return Err(PilError::Law {
                field: "n".into(),
                reason: format!("the configuration has {} joints, the plant {N}", config.n),
            });
        }
        Ok(Self {
            board: Some(Board::start(config, opts)?),
            step: 0,
            reconfigure: false,
        })
    }

    /// The board, while it runs.
    pub fn board(&self) -> Option<&Board> {
        self.board.as_ref()
    }

    /// Ends the run (the board exits).
    pub fn stop(mut self) {
        if let Some(b) = self.board.take() {
            b.stop();
        }
    }

    fn exchange(&mut self, s: &SampleIn) -> Result<[f32; MAX_JOINTS], PilError> {
        let board = self.board.as_mut().ok_or(PilError::Law {
            field: "board".into(),
            reason: "stopped".into(),
        })?;
        if self.reconfigure {
            board.configure()?;
            self.reconfigure = false;
        }
        board.step(s)
    }
}

impl<const N: usize> SimController<N> for PilController<N> {
    fn step(
        &mut self,
        sample: &Sample<f64, N>,
        _dt: f64,
        _model: Option<&mut dyn ModelTerms<f64, N>>,
    ) -> Result<Terms<f64, N>, StepError> {
        let s = sample_in(sample, self.step);
        let tau = self.exchange(&s);
        advance(tau, &mut self.step)
    }

    fn reset(&mut self) {
        if self.step != 0 {
            self.reconfigure = true;
            self.step = 0;
        }
    }

    fn parameters(&self) -> &[f64] {
        &[]
    }
}

/// The same f32 law on the host: [`BoardLaw`] built from the same [`Config`].
pub struct HostF32<const N: usize> {
    config: Config,
    law: BoardLaw,
    step: u32,
}

impl<const N: usize> HostF32<N> {
    /// Builds `config`'s law.
    pub fn new(config: &Config) -> Result<Self, PilError> {
        let law = BoardLaw::new(config).map_err(|code| PilError::Law {
            field: "law".into(),
            reason: code.describe().into(),
        })?;
        Ok(Self {
            config: *config,
            law,
            step: 0,
        })
    }
}

impl<const N: usize> SimController<N> for HostF32<N> {
    fn step(
        &mut self,
        sample: &Sample<f64, N>,
        _dt: f64,
        _model: Option<&mut dyn ModelTerms<f64, N>>,
    ) -> Result<Terms<f64, N>, StepError> {
        let s = sample_in(sample, self.step);
        let tau = self
            .law
            .step(&s, self.config.dt)
            .map_err(|code| PilError::Board {
                step: u64::from(s.step),
                code,
            });
        advance(tau, &mut self.step)
    }

    fn reset(&mut self) {
        if let Ok(law) = BoardLaw::new(&self.config) {
            self.law = law;
        }
        self.step = 0;
    }

    fn parameters(&self) -> &[f64] {
        &[]
    }
}
