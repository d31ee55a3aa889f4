#![doc = include_str!("../README.md")]
#![deny(missing_docs)]

pub mod controller;
pub mod error;
pub mod link;
pub mod run;
pub mod spec;

pub use controller::{sample_in, HostF32, PilController};
pub use error::PilError;
pub use fvsc_link::{Config, TorqueFault};
pub use link::{Board, LinkFault, PilOptions, Ready};
pub use run::{run_case, PilRun, Target};
pub use spec::board_config;
