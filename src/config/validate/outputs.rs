//! `[outputs]`: which full frames to render, and the budget that keeps a run reasonable.

use super::{Ctx, MAX_FRAME_PIXELS, MAX_FRAME_RAYS};
use crate::camera::Camera;
use crate::config::plan::{FrameFormat, FrameSchedule, OutputsPlan, PngExposure, XAxis};
use crate::config::raw::RawOutputs;
use crate::error::ConfigError;
use crate::integrate::method::IntegratorPlan;
use crate::scene::surface::Surface;

/// Validate `[outputs]`; refuse frame budgets that would take hours or fill a disk. With a
/// `[sensor]` (`has_sensor`) PNG frames show its DN, and the radiance exposure keys are refused.
pub(super) fn outputs(
    ctx: &Ctx,
    raw: Option<&RawOutputs>,
    camera: &Camera,
    frames: &FrameSchedule,
    surface: &Surface,
    integrator: &IntegratorPlan,
    has_sensor: bool,
) -> Result<OutputsPlan, ConfigError> {
    let default_exposure = surface.max_radiance();
    let Some(raw) = raw else {
        return Ok(OutputsPlan {
            frames: Vec::new(),
            every: 1,
            exposure_w_m2_sr: default_exposure,
            png_exposure: None,
            caption: false,
            x_axis: XAxis::Auto,
        });
    };
    // `outputs.x_axis`: curve.png's distance axis (any run; frames or not)
    let x_axis = match raw.x_axis.as_deref() {
        None => XAxis::Auto,
        Some(name) => XAxis::from_name(name).ok_or_else(|| {
            ctx.err(
                "outputs.x_axis",
                format!(
                    "unknown x axis {name:?}; allowed: \"auto\" (altitude when the nearest frame is within {} R of the surface, else distance), \"distance\" (d/R, log), \"altitude\" (d − R, log)",
                    XAxis::NEAR_SURFACE
                ),
            )
        })?,
    };
    let mut formats = Vec::new();
    for f in raw.frames.as_deref().unwrap_or(&[]) {
        let fmt = match f.as_str() {
            "exr" => FrameFormat::Exr,
            "png" => FrameFormat::Png,
            other => {
                return Err(ctx.err(
                    "outputs.frames",
                    format!("unknown frame format {other:?}; allowed: \"exr\" (radiance, 32-bit float), \"png\" (tone-mapped view)"),
                ))
            }
        };
        if formats.contains(&fmt) {
            return Err(ctx.err("outputs.frames", format!("{f:?} is listed twice")));
        }
        formats.push(fmt);
    }
    if raw.frames.is_some() && formats.is_empty() {
        return Err(ctx.err(
            "outputs.frames",
            "lists no format; give e.g. frames = [\"exr\", \"png\"], or remove the key to compute only the centre pixel",
        ));
    }
    let by = "`[outputs]` without `frames` (no frame is rendered)";
    if formats.is_empty() {
        ctx.unused("outputs.every", raw.every.is_some(), by)?;
        ctx.unused(
            "outputs.exposure_w_m2_sr",
            raw.exposure_w_m2_sr.is_some(),
            by,
        )?;
        ctx.unused("outputs.png_exposure", raw.png_exposure.is_some(), by)?;
    }
    if !formats.contains(&FrameFormat::Png) {
        ctx.unused(
            "outputs.exposure_w_m2_sr",
            raw.exposure_w_m2_sr.is_some(),
            "EXR frames (they hold radiance; the exposure is for \"png\")",
        )?;
        ctx.unused(
            "outputs.png_exposure",
            raw.png_exposure.is_some(),
            "EXR frames (they hold radiance; the exposure is for \"png\")",
        )?;
        ctx.unused(
            "outputs.caption",
            raw.caption.is_some(),
            "frames without \"png\" (the caption strip is drawn under PNG frames)",
        )?;
    }
    let every = raw.every.unwrap_or(1);
    if every < 1 {
        return Err(ctx.err(
            "outputs.every",
            format!("must be a whole number ≥ 1 (1 keeps every frame, 10 one frame in ten); got {every}"),
        ));
    }
    let exposure = match raw.exposure_w_m2_sr {
        Some(e) => ctx.positive("outputs.exposure_w_m2_sr", e, "W m⁻² sr⁻¹")?,
        None => default_exposure,
    };
    let png_exposure = if !formats.contains(&FrameFormat::Png) {
        None
    } else if has_sensor {
        let by = "PNG frames with `[sensor]` (they show the DN the sensor recorded, with its own exposure: grey = (DN − bias)/(2^bits − 1 − bias)); remove it, or remove [sensor] for radiance frames";
        for key in ["outputs.png_exposure", "outputs.exposure_w_m2_sr"] {
            let present = match key {
                "outputs.png_exposure" => raw.png_exposure.is_some(),
                _ => raw.exposure_w_m2_sr.is_some(),
            };
            if present {
                let leaf = key.rsplit('.').next().unwrap_or(key);
                return Err(ctx.err(key, format!("`{leaf}` is not used by {by}")));
            }
        }
        Some(PngExposure::Dn)
    } else {
        Some(match raw.png_exposure.as_deref() {
            None if raw.exposure_w_m2_sr.is_some() => PngExposure::Fixed,
            None | Some("auto") => {
                if raw.exposure_w_m2_sr.is_some() {
                    return Err(ctx.err(
                        "outputs.exposure_w_m2_sr",
                        "is not used by png_exposure = \"auto\" (each frame's brightest pixel is white); remove it, or set png_exposure = \"fixed\" to draw this radiance white in every frame",
                    ));
                }
                PngExposure::Auto
            }
            Some("fixed") => PngExposure::Fixed,
            Some(other) => {
                return Err(ctx.err(
                    "outputs.png_exposure",
                    format!("unknown PNG exposure {other:?}; allowed: \"auto\" (each frame's brightest pixel is white; the default), \"fixed\" (outputs.exposure_w_m2_sr, by default the surface's largest radiance, is white in every frame)"),
                ))
            }
        })
    };
    let plan = OutputsPlan {
        frames: formats,
        every: every as u64,
        exposure_w_m2_sr: exposure,
        png_exposure,
        caption: raw.caption.unwrap_or(false),
        x_axis,
    };
    if !plan.renders_frames() {
        return Ok(plan);
    }
    let [w, h] = camera.resolution;
    if w == 1 && h == 1 {
        return Err(ctx.err(
            "outputs.frames",
            "frames are images, and camera.resolution is [1, 1]: the centre pixel alone is already curve.csv; set a resolution such as [101, 101], or remove `frames`",
        ));
    }
    if plan.frames.contains(&FrameFormat::Exr) && surface.max_radiance() > super::MAX_EXR_RADIANCE {
        return Err(ctx.err(
            "outputs.frames",
            format!(
                "EXR frames hold 32-bit floats, which end at 3.4e38: this surface's radiance reaches {} W m⁻² sr⁻¹; allowed with \"exr\": radiance (L₀, or A·E/π) at most {}; lower the radiance or irradiance, or write \"png\" only",
                super::num(surface.max_radiance()),
                super::num(super::MAX_EXR_RADIANCE)
            ),
        ));
    }
    // the budget: pixel values, bytes and (for sampling integrators) rays
    let kept = plan.kept_frames(frames.count);
    let pixels = w as u64 * h as u64;
    let values = kept.saturating_mul(pixels);
    let gigabytes = values as f64 * 10.0 / 1e9;
    let (per_pixel_s, what) = if integrator.method.is_sampling() {
        (
            integrator.samples as f64 * 3e-8,
            format!("{} rays per pixel", integrator.samples),
        )
    } else if surface.uniform_radiance().is_some() {
        (3e-8, "closed forms".to_string())
    } else {
        (4e-7, "quadrature".to_string())
    };
    let seconds = values as f64 * per_pixel_s;
    if values > MAX_FRAME_PIXELS {
        return Err(ctx.err(
            "outputs.every",
            format!(
                "{kept} kept frames × {w}×{h} pixels = {values:.3e} pixel values (about {gigabytes:.0} GB of frames and up to {seconds:.0} s of {what} on one core) is more than the {MAX_FRAME_PIXELS:.0e} lunacam renders in one run; keep fewer frames with a larger `every`, fewer frames.count, or a smaller camera.resolution"
            ),
        ));
    }
    if integrator.method.is_sampling() && values as f64 * integrator.samples as f64 > MAX_FRAME_RAYS
    {
        return Err(ctx.err(
            "outputs.every",
            format!(
                "{kept} kept frames × {w}×{h} pixels × {} rays per pixel = {:.2e} rays, up to {:.1} hours on one core; lunacam casts at most {MAX_FRAME_RAYS:.0e}: lower integrator.samples, keep fewer frames (larger `every`) or use method \"adaptive\"",
                integrator.samples,
                values as f64 * integrator.samples as f64,
                seconds / 3600.0
            ),
        ));
    }
    Ok(plan)
}
