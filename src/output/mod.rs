//! Output: pure serialisers, one module a format ([`csv`], [`exr`], [`png`], [`plot`]), and the
//! one place that touches the file system, [`dir::OutputDir`]. [`frame_sink`] renders the kept
//! frames of a run as the records stream by and hands their bytes to the output folder.

pub mod csv;
pub mod dir;
pub mod exr;
pub mod file;
pub mod frame_sink;
pub mod plot;
pub mod png;

pub use dir::{OutputDir, OutputLocationError, RESUME_FILE};

/// File name of frame `i` with extension `ext`: frame_000123.exr.
pub fn frame_file_name(i: u64, ext: &str) -> String {
    format!("frame_{i:06}.{ext}")
}
