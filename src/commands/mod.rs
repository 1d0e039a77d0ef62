//! The commands of the `lunacam` binary, one module each: parse nothing, validate through
//! [`crate::config`], run the [`crate::pipeline`], write through [`crate::output`].

pub mod bench;
pub mod compare;
pub mod convergence;
pub mod demo;
pub mod run;
pub mod stress;
