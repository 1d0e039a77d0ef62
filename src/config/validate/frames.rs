//! `[frames]`: how many frames, spaced how, over a time or a distance range.

use super::{Ctx, MAX_FRAMES};
use crate::config::plan::{FrameRange, FrameSchedule, Spacing};
use crate::config::raw::RawFrames;
use crate::error::ConfigError;
use crate::trajectory::TrajectoryPlan;

pub(super) fn frames(
    ctx: &Ctx,
    f: &RawFrames,
    radius_m: f64,
    trajectory: &TrajectoryPlan,
) -> Result<FrameSchedule, ConfigError> {
    if f.count < 1 {
        return Err(ctx.err(
            "frames.count",
            format!(
                "must be a whole number from 1 to {MAX_FRAMES}; got {}",
                f.count
            ),
        ));
    }
    if f.count as u64 > MAX_FRAMES {
        return Err(ctx.err(
            "frames.count",
            format!(
                "{} frames is more than lunacam runs ({MAX_FRAMES} at most): even at ~1e7 closed-form frames per second they would take {:.1e} s and their curve.csv about {:.1e} bytes; use fewer frames (log spacing covers many decades with a few thousand)",
                f.count,
                f.count as f64 / 1e7,
                f.count as f64 * 150.0
            ),
        ));
    }
    let spacing = match f.spacing.as_deref() {
        None | Some("log") => Spacing::Log,
        Some("linear") => Spacing::Linear,
        Some(other) => {
            return Err(ctx.err(
                "frames.spacing",
                format!("unknown spacing {other:?}; allowed: \"linear\", \"log\""),
            ))
        }
    };
    let by_time = f.start_s.is_some() || f.end_s.is_some();
    let by_distance = f.from_distance_m.is_some() || f.to_distance_m.is_some();
    let range = match (by_time, by_distance) {
        (true, true) => {
            return Err(ctx.err(
                "frames",
                "give either a time range (start_s, end_s) or a distance range (from_distance_m, to_distance_m), not both",
            ))
        }
        (false, false) => {
            return Err(ctx.err(
                "frames",
                "needs a range: start_s and end_s (seconds), or from_distance_m and to_distance_m (metres from the centre)",
            ))
        }
        (true, false) => {
            let a = ctx.required("frames.start_s", f.start_s, "a time range needs both start_s and end_s")?;
            let b = ctx.required("frames.end_s", f.end_s, "a time range needs both start_s and end_s")?;
            let a = ctx.finite("frames.start_s", a, "seconds")?;
            let b = ctx.finite("frames.end_s", b, "seconds")?;
            if a < 0.0 {
                return Err(ctx.err("frames.start_s", format!("must be ≥ 0 (time since the start of the trajectory); got {a}")));
            }
            if b < a {
                return Err(ctx.err("frames.end_s", format!("must be ≥ start_s = {a}; got {b}")));
            }
            if spacing == Spacing::Log && a <= 0.0 {
                return Err(ctx.err("frames.start_s", "log spacing needs start_s > 0 (a log scale has no zero); use spacing = \"linear\" or a start such as 1e-3"));
            }
            FrameRange::Time { start_s: a, end_s: b }
        }
        (false, true) => {
            let a = ctx.required("frames.from_distance_m", f.from_distance_m, "a distance range needs both from_distance_m and to_distance_m")?;
            let b = ctx.required("frames.to_distance_m", f.to_distance_m, "a distance range needs both from_distance_m and to_distance_m")?;
            let a = ctx.positive("frames.from_distance_m", a, "metres")?;
            let b = ctx.positive("frames.to_distance_m", b, "metres")?;
            for (k, v) in [("frames.from_distance_m", a), ("frames.to_distance_m", b)] {
                if v <= radius_m {
                    return Err(ctx.err(k, format!("{v} m is at or inside the body (radius {radius_m} m): the camera must stay outside")));
                }
            }
            match *trajectory {
                TrajectoryPlan::Linear { speed_m_s, start_distance_m } => {
                    if speed_m_s == 0.0 && (a != start_distance_m || b != start_distance_m) {
                        return Err(ctx.err("frames.from_distance_m", "a distance range needs a moving camera: trajectory.speed_m_s is 0"));
                    }
                    for (k, v) in [("frames.from_distance_m", a), ("frames.to_distance_m", b)] {
                        if speed_m_s != 0.0 && (v - start_distance_m) / speed_m_s < 0.0 {
                            return Err(ctx.err(k, format!("the trajectory reaches {v} m only before t = 0 (it starts at {start_distance_m} m moving at {speed_m_s} m/s)")));
                        }
                    }
                    let (ta, tb) = ((a - start_distance_m) / speed_m_s, (b - start_distance_m) / speed_m_s);
                    if speed_m_s != 0.0 && tb < ta {
                        return Err(ctx.err("frames.to_distance_m", "the trajectory passes to_distance_m before from_distance_m: swap them"));
                    }
                }
                TrajectoryPlan::Ballistic { .. } => {
                    return Err(ctx.err("frames.from_distance_m", "a distance range is supported for trajectory kind \"linear\"; for \"ballistic\" give start_s and end_s"));
                }
            }
            FrameRange::Distance { from_m: a, to_m: b }
        }
    };
    let frames = FrameSchedule {
        count: f.count as u64,
        spacing,
        range,
    };
    Ok(frames)
}
