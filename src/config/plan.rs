//! The validated run: every value known good. Types only; [`super::validate`] builds them.

use crate::camera::sensor::SensorPlan;
use crate::camera::Camera;
use crate::integrate::method::IntegratorPlan;
use crate::photometry::PhotometryPlan;
use crate::scene::surface::Surface;
use crate::scene::Sun;
use crate::trajectory::{Trajectory, TrajectoryError, TrajectoryPlan};
use serde::Serialize;
use std::path::PathBuf;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Spacing {
    Linear,
    Log,
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "by", rename_all = "lowercase")]
pub enum FrameRange {
    Time { start_s: f64, end_s: f64 },
    Distance { from_m: f64, to_m: f64 },
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FrameSchedule {
    pub count: u64,
    pub spacing: Spacing,
    pub range: FrameRange,
}

impl FrameSchedule {
    /// The i-th value of the range (time or distance), endpoints exact.
    pub fn value(&self, i: u64) -> f64 {
        let (a, b) = match self.range {
            FrameRange::Time { start_s, end_s } => (start_s, end_s),
            FrameRange::Distance { from_m, to_m } => (from_m, to_m),
        };
        if self.count <= 1 || i == 0 {
            return a;
        }
        if i + 1 == self.count {
            return b;
        }
        let x = i as f64 / (self.count - 1) as f64;
        match self.spacing {
            Spacing::Linear => a + (b - a) * x,
            Spacing::Log => (a.ln() + (b.ln() - a.ln()) * x).exp(),
        }
    }

    /// Frame `i`'s time and camera distance, along `traj` (a distance range has no time
    /// before the trajectory reaches it: 0).
    pub fn position(&self, traj: &mut Trajectory, i: u64) -> Result<(f64, f64), TrajectoryError> {
        let v = self.value(i);
        match self.range {
            FrameRange::Time { .. } => Ok((v, traj.distance_at(v)?)),
            FrameRange::Distance { .. } => Ok((traj.time_at_distance(v).unwrap_or(0.0), v)),
        }
    }
}

/// A validated run: every value known good.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Plan {
    pub name: String,
    #[serde(skip)]
    pub source: PathBuf,
    /// The configuration text as read (kept for error locations and run.json).
    #[serde(skip)]
    pub source_text: String,
    pub radius_m: f64,
    pub surface: Surface,
    pub sun: Option<Sun>,
    pub camera: Camera,
    pub trajectory: TrajectoryPlan,
    pub frames: FrameSchedule,
    pub integrator: IntegratorPlan,
    /// Luminance and illuminance next to the radiometric values (`[photometry] enabled`).
    pub photometry: Option<PhotometryPlan>,
    /// Full-frame outputs (`[outputs]`); none by default: only the centre pixel is computed.
    pub outputs: OutputsPlan,
    /// What the camera records (`[sensor]`); none: radiance only, and no output changes.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sensor: Option<SensorPlan>,
}

/// A file format for full frames.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum FrameFormat {
    /// 32-bit float OpenEXR: radiance in W m⁻² sr⁻¹ (channel `Y`).
    Exr,
    /// Tone-mapped 8-bit sRGB view, one exposure for the whole sequence.
    Png,
}

impl FrameFormat {
    pub fn extension(self) -> &'static str {
        match self {
            FrameFormat::Exr => "exr",
            FrameFormat::Png => "png",
        }
    }
}

/// The `[outputs]` table: which full frames to render and write.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct OutputsPlan {
    /// Formats of the frame files; empty: no frames are rendered.
    pub frames: Vec<FrameFormat>,
    /// Keep frames 0, every, 2·every, …
    pub every: u64,
    /// Radiance drawn as white in the PNG frames [W m⁻² sr⁻¹].
    pub exposure_w_m2_sr: f64,
}

impl OutputsPlan {
    pub fn renders_frames(&self) -> bool {
        !self.frames.is_empty()
    }

    pub fn wants(&self, f: FrameFormat) -> bool {
        self.frames.contains(&f)
    }

    /// Whether frame `i` of the sequence is rendered in full.
    pub fn keeps(&self, i: u64) -> bool {
        self.renders_frames() && i % self.every == 0
    }

    /// How many of `count` frames are rendered in full.
    pub fn kept_frames(&self, count: u64) -> u64 {
        if self.renders_frames() {
            count.div_ceil(self.every)
        } else {
            0
        }
    }
}
