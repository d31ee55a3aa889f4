#![no_std]
#![doc = include_str!("../README.md")]
#![deny(missing_docs)]
#![cfg_attr(
    test,
    allow(clippy::indexing_slicing, clippy::unwrap_used, clippy::panic)
)]

#[cfg(test)]
extern crate std;

pub mod board;
pub mod frame;

pub use board::{
    BoardLaw, Config, FuzzySmcJoint, LawConfig, PdFvscJoint, SampleIn, TorqueFault, MAX_JOINTS,
};
pub use frame::{crc32, Decoder, ErrorCode, Event, Kind, Reader, Writer, MAX_FRAME};
