#![no_std]
#![doc = include_str!("../README.md")]
#![warn(missing_docs)]

#[cfg(feature = "std")]
extern crate std;

pub mod control;
mod error;
pub mod fuzzy;
mod real;

pub use error::{Error, Result};
pub use real::Real;
