//! Deliberate faults, for proving that the checks catch what they claim to (cargo feature
//! `fault-injection`, off by default). With the feature off every hook is an empty inline
//! function: the main path is unchanged and costs nothing.
//!
//! The faults are read once from the environment variable `LUNACAM_FAULT`, a comma-separated
//! list of
//!
//! - `value-bias=REL`: every centre-pixel value from the main path is multiplied by 1 + REL;
//! - `frame-bias=INDEX:REL`: only frame INDEX's value is multiplied by 1 + REL;
//! - `estimate-scale=S`: every reported error estimate (pixel and whole body) is multiplied
//!   by S;
//! - `body-bias=REL`: every whole-body irradiance is multiplied by 1 + REL;
//! - `boundary-bias=REL`: the boundary distances are multiplied by 1 + REL;
//! - `boundary-time-bias=REL`: the boundary times are multiplied by 1 + REL;
//! - `commit-abort=N`: the process aborts (as a kill: no destructor, no flush) at the N-th
//!   checkpoint of an output folder's commit (`OutputDir::commit`, 1 …
//!   [`COMMIT_CHECKPOINTS`]), for the tests of what a kill at each step leaves.
//!
//! An unknown or malformed entry aborts the program (a fault test must not pass silently
//! because its fault was misspelt).

use crate::integrate::footprint::PixelValue;

/// The faults in force.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Faults {
    /// `value-bias`: relative bias of every centre-pixel value.
    pub value_bias: f64,
    /// `frame-bias`: (frame index, relative bias) of one frame's value.
    pub frame_bias: Option<(u64, f64)>,
    /// `estimate-scale`: factor on every reported error estimate.
    pub estimate_scale: Option<f64>,
    /// `body-bias`: relative bias of every whole-body irradiance.
    pub body_bias: f64,
    /// `boundary-bias`: relative bias of the boundary distances.
    pub boundary_bias: f64,
    /// `boundary-time-bias`: relative bias of the boundary times.
    pub boundary_time_bias: f64,
    /// `commit-abort`: the commit checkpoint at which to abort.
    pub commit_abort: Option<u32>,
}

/// The number of checkpoints in `OutputDir::commit` (`commit-abort=N` takes 1 ..= this).
pub const COMMIT_CHECKPOINTS: u32 = 7;

impl Faults {
    /// Parse `LUNACAM_FAULT`'s syntax.
    pub fn parse(text: &str) -> Result<Faults, String> {
        let mut f = Faults::default();
        for item in text.split(',').map(str::trim).filter(|s| !s.is_empty()) {
            let (key, value) = item
                .split_once('=')
                .ok_or_else(|| format!("LUNACAM_FAULT: `{item}` is not KEY=VALUE"))?;
            let num = |s: &str| {
                s.trim()
                    .parse::<f64>()
                    .map_err(|_| format!("LUNACAM_FAULT: `{s}` in `{item}` is not a number"))
            };
            match key.trim() {
                "value-bias" => f.value_bias = num(value)?,
                "estimate-scale" => f.estimate_scale = Some(num(value)?),
                "body-bias" => f.body_bias = num(value)?,
                "boundary-bias" => f.boundary_bias = num(value)?,
                "boundary-time-bias" => f.boundary_time_bias = num(value)?,
                "commit-abort" => {
                    f.commit_abort = Some(
                        value
                            .trim()
                            .parse::<u32>()
                            .ok()
                            .filter(|n| (1..=COMMIT_CHECKPOINTS).contains(n))
                            .ok_or_else(|| {
                                format!(
                                    "LUNACAM_FAULT: `{item}`: the checkpoint is 1 ..= {COMMIT_CHECKPOINTS}"
                                )
                            })?,
                    )
                }
                "frame-bias" => {
                    let (i, rel) = value.split_once(':').ok_or_else(|| {
                        format!("LUNACAM_FAULT: `{item}` is not frame-bias=INDEX:REL")
                    })?;
                    let i = i
                        .trim()
                        .parse::<u64>()
                        .map_err(|_| format!("LUNACAM_FAULT: `{i}` is not a frame index"))?;
                    f.frame_bias = Some((i, num(rel)?));
                }
                other => return Err(format!("LUNACAM_FAULT: unknown fault `{other}`")),
            }
        }
        Ok(f)
    }

    /// The centre-pixel value and the whole body's irradiance of frame `frame`, as the faults
    /// make them.
    pub fn apply_frame(&self, frame: u64, pixel: &mut PixelValue, body: &mut PixelValue) {
        pixel.value *= 1.0 + self.value_bias;
        if let Some((i, rel)) = self.frame_bias {
            if i == frame {
                pixel.value *= 1.0 + rel;
            }
        }
        body.value *= 1.0 + self.body_bias;
        if let Some(s) = self.estimate_scale {
            pixel.error *= s;
            body.error *= s;
        }
    }
}

#[cfg(feature = "fault-injection")]
fn faults() -> &'static Faults {
    static FAULTS: std::sync::OnceLock<Faults> = std::sync::OnceLock::new();
    FAULTS.get_or_init(|| match std::env::var("LUNACAM_FAULT") {
        Ok(text) => Faults::parse(&text).unwrap_or_else(|e| {
            eprintln!("Error: {e}");
            std::process::exit(crate::error::exit::BAD_INPUT)
        }),
        Err(_) => Faults::default(),
    })
}

/// Hook on every computed frame (the main path's values, before anything sees them).
#[cfg(feature = "fault-injection")]
#[inline]
pub fn frame(frame: u64, pixel: &mut PixelValue, body: &mut PixelValue) {
    faults().apply_frame(frame, pixel, body);
}

/// Hook on every computed frame: nothing without the `fault-injection` feature.
#[cfg(not(feature = "fault-injection"))]
#[inline(always)]
pub fn frame(_frame: u64, _pixel: &mut PixelValue, _body: &mut PixelValue) {}

/// Hook on a boundary distance.
#[cfg(feature = "fault-injection")]
#[inline]
pub fn boundary_distance(d: f64) -> f64 {
    d * (1.0 + faults().boundary_bias)
}

/// Hook on a boundary distance: the identity without the `fault-injection` feature.
#[cfg(not(feature = "fault-injection"))]
#[inline(always)]
pub fn boundary_distance(d: f64) -> f64 {
    d
}

/// Hook on a boundary time.
#[cfg(feature = "fault-injection")]
#[inline]
pub fn boundary_time(t: f64) -> f64 {
    t * (1.0 + faults().boundary_time_bias)
}

/// Hook on a boundary time: the identity without the `fault-injection` feature.
#[cfg(not(feature = "fault-injection"))]
#[inline(always)]
pub fn boundary_time(t: f64) -> f64 {
    t
}

/// Hook at checkpoint `n` of an output folder's commit: aborts the process there under
/// `commit-abort=n`.
#[cfg(feature = "fault-injection")]
#[inline]
pub fn commit_checkpoint(n: u32) {
    if faults().commit_abort == Some(n) {
        std::process::abort();
    }
}

/// Hook at a commit checkpoint: nothing without the `fault-injection` feature.
#[cfg(not(feature = "fault-injection"))]
#[inline(always)]
pub fn commit_checkpoint(_n: u32) {}

/// Whether this build can inject faults.
pub const ENABLED: bool = cfg!(feature = "fault-injection");

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn faults_parse() {
        let f = Faults::parse("value-bias=1e-9, frame-bias=7:-2e-9,estimate-scale=1e-6").unwrap();
        assert_eq!(f.value_bias, 1e-9);
        assert_eq!(f.frame_bias, Some((7, -2e-9)));
        assert_eq!(f.estimate_scale, Some(1e-6));
        assert!(Faults::parse("value-bas=1").is_err());
        assert!(Faults::parse("frame-bias=1e-9").is_err());
        assert_eq!(Faults::parse("").unwrap(), Faults::default());
        assert_eq!(
            Faults::parse("commit-abort=3").unwrap().commit_abort,
            Some(3)
        );
        assert!(Faults::parse("commit-abort=0").is_err());
        assert!(Faults::parse("commit-abort=99").is_err());
    }
}
