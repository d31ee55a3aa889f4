//! The one error type of the experiment layer: every variant carries the offending values, and
//! errors from below (dynamics, control laws, user callbacks, parsers) keep their cause.

use std::fmt;

/// A boxed error from user code (a closure controller, a Python callable).
pub type BoxError = Box<dyn std::error::Error + Send + Sync + 'static>;

/// What can go wrong specifying, building or running a simulation.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SimError {
    /// A specification that does not parse: unknown field, wrong type, missing value.
    #[error("{}{message}", field_prefix(path))]
    Spec {
        /// Field path (`controllers.pd_fvsc.gamma[2]`), `.` for the whole document.
        path: String,
        /// What the parser said.
        message: String,
    },
    /// A value outside its domain.
    #[error("{path}: {rule}, got {value}")]
    BadValue {
        /// Field path.
        path: String,
        /// The rule it breaks (`must be > 0`).
        rule: &'static str,
        /// The offending value.
        value: f64,
    },
    /// A choice that is not one of the allowed words or numbers.
    #[error("{path}: must be one of {allowed}, got {got}")]
    BadChoice {
        /// Field path.
        path: String,
        /// The allowed values.
        allowed: &'static str,
        /// What was given.
        got: String,
    },
    /// A list of the wrong length.
    #[error("{what}: has {got} values, expected {expected}")]
    SizeMismatch {
        /// Field path or argument name.
        what: String,
        /// Expected length (or joint count).
        expected: usize,
        /// Given length.
        got: usize,
    },
    /// Two per-joint lists of different lengths where the joint count is not yet known (which
    /// one is wrong depends on the arm, so both are named).
    #[error(
        "{first} has {first_len} values but {second} has {second_len} (per-joint values: one per \
         joint, or one for every joint)"
    )]
    LengthsDisagree {
        /// The first list's field path.
        first: String,
        /// Its length.
        first_len: usize,
        /// The other list's field path.
        second: String,
        /// Its length.
        second_len: usize,
    },
    /// The run diverged: a non-finite state or a joint speed beyond the limit.
    #[error("simulation diverged at t = {t} s, joint {joint}: {reason} (value {value})")]
    Diverged {
        /// Simulation time (s).
        t: f64,
        /// Joint index.
        joint: usize,
        /// Why.
        reason: &'static str,
        /// The offending value.
        value: f64,
    },
    /// The dynamics failed (the plant, or the controller's nominal model).
    #[error("dynamics: {source}")]
    Dynamics {
        /// puma-dyn's error.
        #[from]
        source: puma_dyn::Error,
    },
    /// The control law failed at step `step` (time `t`).
    #[error("controller at step {step} (t = {t} s): {source}")]
    Controller {
        /// Control instant index.
        step: usize,
        /// Its time (s).
        t: f64,
        /// fvsc-core's error.
        source: fvsc_core::Error,
    },
    /// A user controller (closure, Python callable) failed at step `step`.
    #[error("controller callback at step {step} (t = {t} s): {source}")]
    Callback {
        /// Control instant index.
        step: usize,
        /// Its time (s).
        t: f64,
        /// The callback's own error (downcast it to recover, e.g., a Python exception).
        source: BoxError,
    },
    /// A building block failed outside a run (a law's constructor, a fuzzy system).
    #[error("{path}: {source}")]
    Core {
        /// Field path of the part being built.
        path: String,
        /// fvsc-core's error.
        source: fvsc_core::Error,
    },
    /// A buffer whose size the caller chose could not be allocated.
    #[error("{what}: cannot allocate {bytes} bytes")]
    OutOfMemory {
        /// What it was for.
        what: String,
        /// Its size.
        bytes: f64,
    },
    /// The run was cancelled through its cancellation flag.
    #[error("cancelled at t = {t} s")]
    Cancelled {
        /// Simulation time reached (s).
        t: f64,
    },
    /// A run longer than the step cap.
    #[error("{what}: {steps} steps is more than the cap of {cap}")]
    TooLong {
        /// What was asked for.
        what: String,
        /// Steps it would take.
        steps: f64,
        /// The cap ([`crate::MAX_STEPS`]).
        cap: u64,
    },
    /// An error in a specification's text, where it is: the file (when read from one) and the
    /// 1-based line and column of the offending key or value (a syntax, type or unknown-field
    /// error of a TOML file), printed `file:line:column: error` as compilers do.
    #[error("{}{source}", location(file.as_deref(), *line, *column))]
    At {
        /// The file, if the text came from one.
        file: Option<String>,
        /// Line, from 1.
        line: usize,
        /// Column in characters, from 1.
        column: usize,
        /// The error itself (its field path and message).
        source: Box<SimError>,
    },
    /// Reading or writing a file.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// What the OS said.
        source: std::io::Error,
    },
}

/// `path: `, or nothing for the whole document (`.`).
fn field_prefix(path: &str) -> String {
    if path == "." || path.is_empty() {
        String::new()
    } else {
        format!("{path}: ")
    }
}

fn location(file: Option<&str>, line: usize, column: usize) -> String {
    match file {
        Some(f) => format!("{f}:{line}:{column}: "),
        None => format!("line {line}, column {column}: "),
    }
}

impl SimError {
    /// The error itself, without its location ([`SimError::At`]'s source, else `self`).
    pub fn located(&self) -> &SimError {
        match self {
            SimError::At { source, .. } => source.located(),
            e => e,
        }
    }
    /// This error as found in `file` (the file of an [`SimError::At`] read from text).
    pub fn in_file(self, file: &std::path::Path) -> Self {
        match self {
            SimError::At {
                file: None,
                line,
                column,
                source,
            } => SimError::At {
                file: Some(file.display().to_string()),
                line,
                column,
                source,
            },
            e => e,
        }
    }
    /// `BadValue` at `path`.
    pub fn bad(path: impl fmt::Display, rule: &'static str, value: f64) -> Self {
        SimError::BadValue {
            path: path.to_string(),
            rule,
            value,
        }
    }
    /// `Spec` at `path`.
    pub fn spec(path: impl fmt::Display, message: impl fmt::Display) -> Self {
        SimError::Spec {
            path: path.to_string(),
            message: message.to_string(),
        }
    }
    /// This error with `prefix.` put before its field path (for specs nested in others).
    pub fn within(self, prefix: &str) -> Self {
        let join = |p: String| {
            if prefix.is_empty() {
                p
            } else if p == "." || p.is_empty() {
                prefix.to_string()
            } else if p.starts_with('[') {
                format!("{prefix}{p}")
            } else {
                format!("{prefix}.{p}")
            }
        };
        match self {
            SimError::Spec { path, message } => SimError::Spec {
                path: join(path),
                message,
            },
            SimError::BadValue { path, rule, value } => SimError::BadValue {
                path: join(path),
                rule,
                value,
            },
            SimError::BadChoice { path, allowed, got } => SimError::BadChoice {
                path: join(path),
                allowed,
                got,
            },
            SimError::SizeMismatch {
                what,
                expected,
                got,
            } => SimError::SizeMismatch {
                what: join(what),
                expected,
                got,
            },
            SimError::Core { path, source } => SimError::Core {
                path: join(path),
                source,
            },
            SimError::LengthsDisagree {
                first,
                first_len,
                second,
                second_len,
            } => SimError::LengthsDisagree {
                first: join(first),
                first_len,
                second: join(second),
                second_len,
            },
            SimError::At {
                file,
                line,
                column,
                source,
            } => SimError::At {
                file,
                line,
                column,
                source: Box::new(source.within(prefix)),
            },
            e => e,
        }
    }
}

/// Why a law's step failed, as the error to report: the nominal model's dynamics error when
/// the law failed because its model did (`model_error`), else `otherwise` (the law's own).
pub(crate) fn law_failure(
    model_error: Option<puma_dyn::Error>,
    otherwise: impl FnOnce() -> SimError,
) -> SimError {
    match model_error {
        Some(source) => SimError::Dynamics { source },
        None => otherwise(),
    }
}

/// `Result` with [`SimError`].
pub type Result<T> = std::result::Result<T, SimError>;
