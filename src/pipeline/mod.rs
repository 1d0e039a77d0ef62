//! The per-frame pipeline: [`sequence`] walks the frames (time → distance → centre-pixel
//! value), [`check`] verifies the curve as it streams, [`render`] computes full frames,
//! [`sensor`] turns the centre pixel's value into what the camera records.

pub mod boundaries;
pub mod check;
pub mod describe;
pub mod distance_table;
pub mod evaluator;
pub mod render;
pub mod sensor;
pub mod sequence;
