//! `[trajectory]`: where the camera starts and how it moves (linear or ballistic).

use super::Ctx;
use crate::config::raw::RawTrajectory;
use crate::error::ConfigError;
use crate::trajectory::TrajectoryPlan;

pub(super) fn trajectory(
    ctx: &Ctx,
    t: &RawTrajectory,
    radius_m: f64,
) -> Result<TrajectoryPlan, ConfigError> {
    let start = ctx.positive(
        "trajectory.start_distance_m",
        t.start_distance_m,
        "metres, from the body's centre",
    )?;
    if start <= radius_m {
        return Err(ctx.err(
            "trajectory.start_distance_m",
            format!("the camera starts at {start} m from the centre, at or inside the body (radius {radius_m} m); it must start outside"),
        ));
    }
    let speed = ctx.finite("trajectory.speed_m_s", t.speed_m_s, "m/s")?;
    let trajectory = match t.kind.as_str() {
        "linear" => {
            ctx.unused("trajectory.gm_m3_s2", t.gm_m3_s2.is_some(), "trajectory kind `linear`")?;
            ctx.unused("trajectory.tolerance", t.tolerance.is_some(), "trajectory kind `linear`")?;
            ctx.unused("trajectory.stop_at_impact", t.stop_at_impact.is_some(), "trajectory kind `linear`")?;
            TrajectoryPlan::Linear {
                start_distance_m: start,
                speed_m_s: speed,
            }
        }
        "ballistic" => {
            let gm = ctx.positive("trajectory.gm_m3_s2", t.gm_m3_s2.unwrap_or(4.9028e12), "m³ s⁻²")?;
            let tol = ctx.in_range("trajectory.tolerance", t.tolerance.unwrap_or(1e-12), 1e-14, 1e-3, "relative")?;
            TrajectoryPlan::Ballistic {
                start_distance_m: start,
                speed_m_s: speed,
                gm_m3_s2: gm,
                tolerance: tol,
                stop_at_impact: t.stop_at_impact.unwrap_or(false),
            }
        }
        other => {
            return Err(ctx.err(
                "trajectory.kind",
                format!("unknown trajectory kind {other:?}; allowed: \"linear\" (d = start + speed·t), \"ballistic\" (radial motion under gravity)"),
            ))
        }
    };
    Ok(trajectory)
}
