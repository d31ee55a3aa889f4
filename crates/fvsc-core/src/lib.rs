#![no_std]
#![doc = include_str!("../README.md")]
#![warn(missing_docs)]

mod real;

pub use real::Real;
