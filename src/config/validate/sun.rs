//! `[sun]`: irradiance and phase angle of the light on a sunlit surface.

use super::Ctx;
use crate::config::raw::RawSun;
use crate::error::ConfigError;
use crate::scene::Sun;

/// The sun of a sunlit surface law (`by` names the law that needs it).
pub(super) fn sun(ctx: &Ctx, raw: Option<&RawSun>, by: &str) -> Result<Sun, ConfigError> {
    // a missing table has no line of its own: point at the model that needs it
    let sun = raw.ok_or_else(|| ConfigError {
        line: ctx.loc.line("surface.model"),
        ..ctx.err(
            "sun",
            format!("is missing; {by} is lit by the sun: add a [sun] table with irradiance_w_m2 and phase_angle_deg"),
        )
    })?;
    let e = ctx.positive("sun.irradiance_w_m2", sun.irradiance_w_m2, "W m⁻²")?;
    let g = ctx.in_range(
        "sun.phase_angle_deg",
        sun.phase_angle_deg,
        0.0,
        180.0,
        "degrees",
    )?;
    Ok(Sun {
        irradiance_w_m2: e,
        phase_angle_deg: g,
    })
}
