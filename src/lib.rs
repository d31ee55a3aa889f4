//! fvsc: robust control of rigid robot arms.
//!
//! The root package ties the workspace together: [`dynamics`] is `puma-dyn` (rigid-body
//! dynamics from URDF, the built-in PUMA 560) and [`core`] is `fvsc-core` (the no_std fuzzy
//! engine and control laws). The simulator and the `fvsc` command line grow here.

pub use fvsc_core as core;
pub use puma_dyn as dynamics;
