//! Every frame must put the camera outside the body: checked along the trajectory itself,
//! before any work or output, so that a [`Plan`] that exists can be run.

use super::Ctx;
use crate::config::plan::{FrameRange, Plan};
use crate::error::ConfigError;
use crate::trajectory::ballistic::BallisticError;
use crate::trajectory::{Trajectory, TrajectoryError};

/// Names the first offending frame and its time.
pub(super) fn every_frame_outside(ctx: &Ctx, plan: &Plan) -> Result<(), ConfigError> {
    let key = match plan.frames.range {
        FrameRange::Time { .. } => "frames.end_s",
        FrameRange::Distance { .. } => "frames.to_distance_m",
    };
    let err = |message: String| ctx.err(key, message);
    let mut traj =
        Trajectory::new(&plan.trajectory, plan.radius_m).map_err(|e| err(format!("{e}")))?;
    // linear: distance is monotone in time, so the endpoints decide; find the first frame
    // by bisection on the frame index. Ballistic: the integrator knows the impact time.
    let inside = |traj: &mut Trajectory, i: u64| -> Result<Option<(f64, f64)>, String> {
        match plan.frames.position(traj, i) {
            Ok((t, d)) if d.is_nan() || d <= plan.radius_m || !d.is_finite() => Ok(Some((t, d))),
            Ok(_) => Ok(None),
            Err(TrajectoryError::Ballistic(BallisticError::Impact { impact_time_s })) => {
                Ok(Some((plan.frames.value(i), impact_time_s)))
            }
            Err(e) => Err(format!("{e}")),
        }
    };
    let n = plan.frames.count;
    match &traj {
        Trajectory::Linear { .. } => {
            let last = inside(&mut traj, n - 1).map_err(err)?;
            let first = inside(&mut traj, 0).map_err(err)?;
            if first.is_none() && last.is_none() {
                return Ok(());
            }
            // find the first inside frame (monotone predicate along the frames)
            let (mut lo, mut hi) = (0u64, n - 1);
            if first.is_none() {
                while hi - lo > 1 {
                    let mid = lo + (hi - lo) / 2;
                    if inside(&mut traj, mid).map_err(err)?.is_some() {
                        hi = mid;
                    } else {
                        lo = mid;
                    }
                }
            } else {
                hi = 0;
            }
            let (t, d) = plan
                .frames
                .position(&mut traj, hi)
                .map_err(|e| err(format!("{e}")))?;
            Err(err(format!(
                "frame {hi} (t = {t} s) puts the camera {d} m from the centre, at or inside the body (radius {} m); every frame must keep the camera outside: end the frames earlier or change the trajectory",
                plan.radius_m
            )))
        }
        Trajectory::Ballistic(_) => {
            // walk the frames in order (the integrator streams; a few hundred steps in all)
            let stop = plan.trajectory.stops_at_impact();
            for i in 0..n {
                match inside(&mut traj, i).map_err(err)? {
                    None => {}
                    // the sequence will end before frame i (run_frames)
                    Some(_) if stop && i > 0 => return Ok(()),
                    Some((t, impact)) if stop => {
                        return Err(err(format!(
                            "the first frame (t = {t} s) already comes after the camera reaches the surface at t = {impact} s: no frame is left to compute; start the frames before t = {impact} s"
                        )))
                    }
                    Some((t, impact)) => {
                        return Err(err(format!(
                            "frame {i} (t = {t} s) comes after the camera reaches the surface at t = {impact} s: the ballistic start falls back onto the body; end the frames before t = {impact} s, start faster, or set `stop_at_impact = true` in [trajectory] to end the sequence there"
                        )))
                    }
                }
            }
            Ok(())
        }
    }
}
