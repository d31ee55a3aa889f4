//! fvsc: robust control of rigid robot arms.
//!
//! The root package ties the workspace together — [`dynamics`] is `puma-dyn` (rigid-body
//! dynamics from URDF, the built-in PUMA 560), [`core`] is `fvsc-core` (the no_std fuzzy
//! engine and control laws) — and holds the closed-loop simulator ([`sim`]), references,
//! disturbances, metrics and the paper's scenarios ([`scenario`]), run by the `fvsc` binary.

// `!(x > y)` is deliberate where NaN must fail the check.
#![allow(clippy::neg_cmp_op_on_partial_ord)]
// Index loops mirror the numerical methods' textbook form (stage s, component i).
#![allow(clippy::needless_range_loop)]

pub mod disturbance;
mod error;
pub mod metrics;
pub mod reference;
pub mod scenario;
pub mod sim;

pub use error::{Error, Result};
pub use fvsc_core as core;
pub use puma_dyn as dynamics;
