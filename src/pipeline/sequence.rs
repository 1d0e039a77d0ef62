//! The per-frame driver: frame times → camera distances → centre-pixel values, streamed in
//! order to a sink. Frames are computed in parallel chunks and handed over in frame order, so
//! the output is identical whatever the thread count; memory stays bounded for any count.

pub use super::evaluator::PixelEvaluator;
use crate::camera::regime::Regime;
use crate::config::Plan;
use crate::integrate::footprint::PixelValue;
use crate::trajectory::{Trajectory, TrajectoryError};
use rayon::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};

/// One frame of the curve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrameRecord {
    /// Index of the frame in the sequence.
    pub frame: u64,
    /// Time along the trajectory \[s\] (0 for a distance range the trajectory never reaches).
    pub time_s: f64,
    /// Distance from the body's centre to the pinhole \[m\].
    pub distance_m: f64,
    /// Angular radius α of the body seen from the pinhole \[rad\].
    pub angular_radius_rad: f64,
    /// The centre pixel's regime.
    pub regime: Regime,
    /// The centre pixel's value: weighted mean radiance [W m⁻² sr⁻¹], error and cost.
    pub pixel: PixelValue,
    /// The closed form of the pixel value [W m⁻² sr⁻¹], where the scene has one.
    pub exact: Option<f64>,
    /// What the whole body delivers at the camera: irradiance from the full disk [W m⁻²]
    /// (`value`), with its error estimate and cost; independent of the pixel.
    pub body_irradiance: PixelValue,
    /// What the sensor recorded (only with `[sensor]`).
    pub sensor: Option<crate::pipeline::sensor::SensorRecord>,
}

/// Frames per parallel chunk.
const CHUNK: u64 = 2048;

/// Statistics of a finished sequence.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct SequenceStats {
    /// Frames handed to the sink.
    pub frames: u64,
    /// Radiance evaluations spent on those frames (pixel and body irradiance).
    pub evaluations: u64,
    /// Whether the run was cancelled before its last frame.
    pub interrupted: bool,
    /// The trajectory integrator's work and error (ballistic only).
    pub trajectory: Option<crate::trajectory::ballistic::BallisticStats>,
    /// With `stop_at_impact`: the time the camera reached the surface, after which no frame
    /// was computed.
    pub stopped_at_impact_s: Option<f64>,
}

/// Compute every frame and give each, in order, to `sink`. Stops early (and says so) when
/// `cancel` or the process-wide [`crate::cancel`] flag is set: within a frame's worth of
/// integrator panels, not at the end of a chunk.
pub fn run_frames<E: From<TrajectoryError>>(
    plan: &Plan,
    cancel: &AtomicBool,
    sink: impl FnMut(&FrameRecord) -> Result<(), E>,
) -> Result<SequenceStats, E> {
    run_frames_from(plan, 0, cancel, sink)
}

/// As [`run_frames`], starting at frame `first` (a resumed run).
pub fn run_frames_from<E: From<TrajectoryError>>(
    plan: &Plan,
    first: u64,
    cancel: &AtomicBool,
    mut sink: impl FnMut(&FrameRecord) -> Result<(), E>,
) -> Result<SequenceStats, E> {
    let eval = PixelEvaluator::new(plan);
    let sensor = crate::pipeline::sensor::SensorEvaluator::new(plan);
    let mut traj = Trajectory::new(&plan.trajectory, plan.radius_m)?;
    let mut stats = SequenceStats::default();
    let n = plan.frames.count;
    let u = plan.camera.half_pitch();
    let mut start = first;
    let mut positions = Vec::with_capacity(CHUNK as usize);
    let stop = plan.trajectory.stops_at_impact();
    while start < n && stats.stopped_at_impact_s.is_none() {
        if cancel.load(Ordering::Relaxed) || crate::cancel::requested() {
            stats.interrupted = true;
            break;
        }
        let end = (start + CHUNK).min(n);
        positions.clear();
        for i in start..end {
            match plan.frames.position(&mut traj, i) {
                Ok((_, d)) if stop && d <= plan.radius_m => {
                    stats.stopped_at_impact_s = Some(traj_impact(&traj).unwrap_or(f64::NAN));
                    break;
                }
                Ok(p) => positions.push((i, p)),
                Err(TrajectoryError::Ballistic(
                    crate::trajectory::ballistic::BallisticError::Impact { impact_time_s },
                )) if stop => {
                    stats.stopped_at_impact_s = Some(impact_time_s);
                    break;
                }
                Err(e) => return Err(e.into()),
            }
        }
        // A frame is computed only while no stop is requested, and kept only if none was
        // requested when it was done (the integrators cut their work short once it is): the
        // frames handed on are a prefix of the sequence, each computed in full.
        let stopped = || cancel.load(Ordering::Relaxed) || crate::cancel::requested();
        let records: Vec<Option<FrameRecord>> = positions
            .par_iter()
            .map(|&(i, (t, d))| {
                if stopped() {
                    return None;
                }
                let view = eval.view(d);
                let (mut pixel, mut body_irradiance) = eval.pixel_and_body(&view);
                crate::fault::frame(i, &mut pixel, &mut body_irradiance);
                let r = FrameRecord {
                    frame: i,
                    time_s: t,
                    distance_m: d,
                    angular_radius_rad: view.angular_radius_rad(),
                    regime: Regime::classify(view.tan_alpha, u),
                    pixel,
                    exact: eval.exact(&view),
                    body_irradiance,
                    sensor: sensor
                        .as_ref()
                        .map(|s| s.record(&eval, i, t, d, pixel.value)),
                };
                (!stopped()).then_some(r)
            })
            .collect();
        for r in &records {
            let Some(r) = r else {
                stats.interrupted = true;
                break;
            };
            stats.evaluations += r.pixel.evaluations + r.body_irradiance.evaluations;
            stats.frames += 1;
            sink(r)?;
        }
        if stats.interrupted {
            break;
        }
        start = end;
    }
    stats.evaluations += eval.table_evaluations();
    stats.trajectory = traj.stats();
    Ok(stats)
}

/// The impact time the integrator found, if it has.
fn traj_impact(traj: &Trajectory) -> Option<f64> {
    match traj {
        Trajectory::Ballistic(b) => b.impact_time_s(),
        Trajectory::Linear { .. } => None,
    }
}
