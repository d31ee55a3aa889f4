//! Errors of the simulator and the command line.

/// What can go wrong setting up or running a simulation.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A bad configuration value (scenario file, builder argument).
    #[error("configuration: {0}")]
    Config(String),
    /// The run diverged: a non-finite state or a joint speed beyond the limit.
    #[error("simulation diverged at t = {time} s, joint {joint}: {reason} (value {value})")]
    Diverged {
        /// Simulation time.
        time: f64,
        /// Joint index.
        joint: usize,
        /// Why.
        reason: &'static str,
        /// The offending value.
        value: f64,
    },
    /// The dynamics failed.
    #[error("dynamics: {0}")]
    Dynamics(#[from] puma_dyn::Error),
    /// The controller failed.
    #[error("controller: {0}")]
    Controller(fvsc_core::Error),
    /// Reading or writing a file.
    #[error("{path}: {reason}")]
    Io {
        /// The file.
        path: String,
        /// What the OS said.
        reason: String,
    },
}

impl From<fvsc_core::Error> for Error {
    fn from(e: fvsc_core::Error) -> Self {
        Error::Controller(e)
    }
}

/// `Result` with this crate's [`Error`].
pub type Result<T> = std::result::Result<T, Error>;
