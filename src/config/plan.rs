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

/// How the frames' values are spread over their range.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Spacing {
    /// Equal steps.
    Linear,
    /// Equal ratios (geometric); both endpoints must be positive.
    Log,
}

/// What the frames are spaced in: time along the trajectory, or camera distance.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "by", rename_all = "lowercase")]
pub enum FrameRange {
    /// Frames at times from `start_s` to `end_s`.
    Time {
        /// Time of the first frame \[s\].
        start_s: f64,
        /// Time of the last frame \[s\].
        end_s: f64,
    },
    /// Frames at camera distances (centre of the body to pinhole) from `from_m` to `to_m`.
    Distance {
        /// Distance of the first frame \[m\].
        from_m: f64,
        /// Distance of the last frame \[m\].
        to_m: f64,
    },
}

/// When the frames are taken: `count` values spread over a range.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FrameSchedule {
    /// Number of frames (≥ 1).
    pub count: u64,
    /// Linear or logarithmic spacing.
    pub spacing: Spacing,
    /// The range in time or distance; its endpoints are the first and last frame.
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
    /// The run's name (`name` in the configuration).
    pub name: String,
    /// Path of the configuration file.
    #[serde(skip)]
    pub source: PathBuf,
    /// The configuration text as read (kept for error locations and run.json).
    #[serde(skip)]
    pub source_text: String,
    /// Radius R of the body \[m\].
    pub radius_m: f64,
    /// How the surface emits or reflects.
    pub surface: Surface,
    /// The Sun, for a sunlit surface; `None` for a uniform emitter.
    pub sun: Option<Sun>,
    /// The camera.
    pub camera: Camera,
    /// How the camera moves away from the body.
    pub trajectory: TrajectoryPlan,
    /// When the frames are taken.
    pub frames: FrameSchedule,
    /// Which integrator computes the pixel, and its tolerances.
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
    /// Tone-mapped 8-bit sRGB view, with the exposure of `outputs.png_exposure` (with
    /// `[sensor]`: the sensor's DN).
    Png,
}

impl FrameFormat {
    /// The file extension, without the dot: `"exr"` or `"png"`.
    pub fn extension(self) -> &'static str {
        match self {
            FrameFormat::Exr => "exr",
            FrameFormat::Png => "png",
        }
    }
}

/// How the grey levels of a PNG frame are chosen (`outputs.png_exposure`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum PngExposure {
    /// Per frame: the frame's brightest pixel is white (the default without `[sensor]`).
    Auto,
    /// One radiance, `outputs.exposure_w_m2_sr`, is white in every frame.
    Fixed,
    /// With `[sensor]`: the DN the sensor recorded with its own exposure,
    /// grey = (DN − bias)/(2^bits − 1 − bias).
    Dn,
}

impl PngExposure {
    /// The key's value as written in a config.
    pub fn as_str(self) -> &'static str {
        match self {
            PngExposure::Auto => "auto",
            PngExposure::Fixed => "fixed",
            PngExposure::Dn => "dn",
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
    /// Radiance drawn as white in the PNG frames with `png_exposure = "fixed"`
    /// [W m⁻² sr⁻¹].
    pub exposure_w_m2_sr: f64,
    /// How each PNG frame's exposure is chosen (None without PNG frames).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub png_exposure: Option<PngExposure>,
    /// A caption strip under each PNG frame: t, d/R, regime and the exposure (in run.json
    /// only when on, so runs without it keep their run.json).
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub caption: bool,
    /// The x axis of curve.png's distance panel (in run.json only when not `auto`, so runs
    /// without the key keep their run.json).
    #[serde(skip_serializing_if = "XAxis::is_auto")]
    pub x_axis: XAxis,
}

/// `outputs.x_axis`: what curve.png's distance panel is drawn against.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum XAxis {
    /// Altitude where the nearest frame is within [`XAxis::NEAR_SURFACE`]·R of the surface,
    /// else distance.
    #[default]
    Auto,
    /// The distance to the body's centre in body radii, d/R (log).
    Distance,
    /// The altitude above the surface, d − R (log).
    Altitude,
}

impl XAxis {
    /// `auto` draws altitude when the nearest frame is at most this fraction of R above
    /// the surface (there, log d/R crowds the near-surface frames into a vertical spike).
    pub const NEAR_SURFACE: f64 = 0.1;

    /// The names accepted in the config, in order.
    pub const NAMES: [&'static str; 3] = ["auto", "distance", "altitude"];

    /// From its config name.
    pub fn from_name(s: &str) -> Option<XAxis> {
        match s {
            "auto" => Some(XAxis::Auto),
            "distance" => Some(XAxis::Distance),
            "altitude" => Some(XAxis::Altitude),
            _ => None,
        }
    }

    /// Whether this is the default, `auto`.
    pub fn is_auto(&self) -> bool {
        *self == XAxis::Auto
    }

    /// Whether the panel is drawn against altitude, for frames whose nearest distance to
    /// the centre is `nearest_m` on a body of radius `radius_m` (`auto` decides by it).
    pub fn altitude(self, nearest_m: f64, radius_m: f64) -> bool {
        match self {
            XAxis::Distance => false,
            XAxis::Altitude => true,
            // d − R is exact here (Sterbenz: R ≤ d ≤ 2R), so the test does not round
            XAxis::Auto => nearest_m - radius_m <= Self::NEAR_SURFACE * radius_m,
        }
    }
}

impl OutputsPlan {
    /// Whether any frame format is asked for.
    pub fn renders_frames(&self) -> bool {
        !self.frames.is_empty()
    }

    /// Whether frames are written in format `f`.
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
