//! What can go wrong in a processor-in-the-loop run.

use std::time::Duration;

use fvsc_link::ErrorCode;

/// A failed PIL run. Every link failure names the control step it happened at.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PilError {
    /// The firmware image does not exist or is not a file.
    #[error("firmware: {path} is not a file (build it: cd firmware && cargo build --release)")]
    NoFirmware {
        /// The path given.
        path: String,
    },
    /// QEMU could not be started.
    #[error("cannot start {qemu}: {source} (apt-get install qemu-system-arm)")]
    Spawn {
        /// The QEMU executable.
        qemu: String,
        /// Why.
        #[source]
        source: std::io::Error,
    },
    /// QEMU never connected to the host's socket, or exited early.
    #[error("QEMU did not connect within {timeout:?}: {detail}")]
    NoConnection {
        /// How long the host waited.
        timeout: Duration,
        /// QEMU's status and standard error, if it exited.
        detail: String,
    },
    /// The board did not answer a frame in time.
    #[error("at step {step}: the board did not answer within {timeout:?}")]
    Timeout {
        /// The control step (0-based; the configuration counts as step 0).
        step: u64,
        /// The per-frame timeout.
        timeout: Duration,
    },
    /// The board refused a frame.
    #[error("at step {step}: {} (board error {code:?})", code.describe())]
    Board {
        /// The step the board reported.
        step: u64,
        /// Its code.
        code: ErrorCode,
    },
    /// A reply whose CRC does not match, or that is malformed.
    #[error("at step {step}: the board's reply is corrupted ({what})")]
    Corrupted {
        /// The control step.
        step: u64,
        /// What was wrong.
        what: &'static str,
    },
    /// A reply for another step.
    #[error("at step {step}: the board answered for step {got}")]
    WrongStep {
        /// The step sent.
        step: u64,
        /// The step in the reply.
        got: u64,
    },
    /// Reading or writing the link failed (QEMU exited, the socket closed).
    #[error("at step {step}: the link failed: {source}")]
    Link {
        /// The control step.
        step: u64,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
    /// The law cannot run on the board.
    #[error("{field}: {reason}")]
    Law {
        /// The offending field.
        field: String,
        /// Why.
        reason: String,
    },
    /// The simulation failed (a PIL failure inside it is returned as itself, not as this).
    #[error(transparent)]
    Sim(#[from] fvsc_sim::SimError),
}

impl PilError {
    /// The control step of a link failure (`None` for set-up and spec errors).
    pub fn step(&self) -> Option<u64> {
        match self {
            Self::Timeout { step, .. }
            | Self::Board { step, .. }
            | Self::Corrupted { step, .. }
            | Self::WrongStep { step, .. }
            | Self::Link { step, .. } => Some(*step),
            _ => None,
        }
    }
}
