//! The one error type of fvsc-core.

/// What went wrong building or evaluating a fuzzy system or a controller.
///
/// Every variant carries the offending values; `Display` names them.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum Error {
    /// A term's parameters are invalid (unordered vertices, non-positive width, NaN, ...).
    BadTerm {
        /// Which term kind.
        kind: &'static str,
        /// What is wrong.
        reason: &'static str,
        /// The first offending parameter value.
        value: f64,
    },
    /// A universe `[min, max]` with `min >= max`, a non-finite bound or a width `max − min`
    /// that overflows.
    BadRange {
        /// Lower bound.
        min: f64,
        /// Upper bound.
        max: f64,
    },
    /// A fixed capacity is full.
    Capacity {
        /// What was being added.
        what: &'static str,
        /// The capacity.
        capacity: usize,
    },
    /// An index (input, output, term) that does not exist.
    BadIndex {
        /// Which kind of index.
        what: &'static str,
        /// The index.
        index: usize,
        /// How many there are.
        len: usize,
    },
    /// A NaN or infinite input.
    NonFinite {
        /// Which input.
        what: &'static str,
        /// Its index.
        index: usize,
        /// The value.
        value: f64,
    },
    /// The system is not ready to process (see `Engine::is_ready`).
    NotReady {
        /// Why.
        reason: &'static str,
    },
    /// No rule fired for this output and its policy is to report it.
    NoRuleFired {
        /// The output.
        output: usize,
    },
    /// A parameter out of its domain (resolution 0, negative gain, threshold outside [0, 1]...).
    BadParameter {
        /// Which parameter.
        what: &'static str,
        /// Its value.
        value: f64,
    },
    /// A MATLAB `.fis` file that cannot be read (1-based line number; 0 for the file as a whole).
    Fis {
        /// The line.
        line: usize,
        /// What is wrong.
        reason: &'static str,
    },
    /// An FCL (IEC 61131-7) text that cannot be read (1-based line number; 0 for the text as a
    /// whole).
    Fcl {
        /// The line.
        line: usize,
        /// What is wrong.
        reason: &'static str,
    },
    /// A text rule that cannot be parsed (`word`: 1-based position of the offending word).
    BadRule {
        /// Which word.
        word: usize,
        /// What is wrong.
        reason: &'static str,
    },
    /// An input slice of the wrong length.
    SizeMismatch {
        /// Which argument.
        what: &'static str,
        /// Expected length.
        expected: usize,
        /// Given length.
        got: usize,
    },
}

impl core::fmt::Display for Error {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match *self {
            Error::BadTerm {
                kind,
                reason,
                value,
            } => write!(f, "invalid {kind} term: {reason} (value {value})"),
            Error::BadRange { min, max } => {
                write!(
                    f,
                    "invalid range [{min}, {max}]: need finite min < max and a finite width max - min"
                )
            }
            Error::Capacity { what, capacity } => {
                write!(f, "cannot add {what}: capacity {capacity} is full")
            }
            Error::BadIndex { what, index, len } => {
                write!(f, "{what} index {index} out of range (have {len})")
            }
            Error::NonFinite { what, index, value } => {
                write!(f, "{what}[{index}] is not finite: {value}")
            }
            Error::NotReady { reason } => write!(f, "engine not ready: {reason}"),
            Error::NoRuleFired { output } => write!(f, "no rule fired for output {output}"),
            Error::BadParameter { what, value } => write!(f, "invalid {what}: {value}"),
            Error::BadRule { word, reason } => write!(f, "rule word {word}: {reason}"),
            Error::Fis { line, reason } => write!(f, ".fis line {line}: {reason}"),
            Error::Fcl { line, reason } => write!(f, "FCL line {line}: {reason}"),
            Error::SizeMismatch {
                what,
                expected,
                got,
            } => write!(f, "{what} has length {got}, expected {expected}"),
        }
    }
}

#[cfg(feature = "std")]
impl std::error::Error for Error {}

/// `Result` with this crate's [`Error`].
pub type Result<T> = core::result::Result<T, Error>;
