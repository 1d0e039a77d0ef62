//! CSV: the one path every table of lunacam is written by (curve.csv, compare.csv,
//! convergence.csv, stress.csv). [`Table`] streams rows of [`Cell`]s, quoting only where a
//! cell needs it (the `csv` crate's `QuoteStyle::Necessary` rules, byte for byte: a text cell
//! holding a comma, a quote, `\r` or `\n` is quoted with quotes doubled, and a record with no
//! bytes at all is written `""`); floats are written in the shortest form that reads back to
//! the same f64, in `ryu`'s format (written by `zmij`: `table::Formatted::new`). The curve's own
//! columns and rows are defined here too: the table writer in `table.rs`, the curve's columns,
//! rows and writer in `curve.rs`.
//!
//! The writer is the cost of a long run (the frames of a closed-form scene take tens of
//! nanoseconds each, a row's text about a microsecond): cells are formatted on the stack and
//! copied into one buffer, never allocated, and a column whose float is the same as on the
//! row before (a constant exposure, a saturated plateau) copies the text formatted then;
//! curve.csv's eight sensor columns, when all eight repeat, are copied as one block.

mod background;
mod curve;
mod table;

pub use background::*;
pub use curve::*;
pub use table::*;
