//! `[camera]`: focal length, pixel pitch, resolution and the pixel's weighting.

use super::Ctx;
use crate::camera::{Camera, Weighting};
use crate::config::raw::RawCamera;
use crate::error::ConfigError;

pub(super) fn camera(ctx: &Ctx, c: &RawCamera) -> Result<Camera, ConfigError> {
    let focal = ctx.positive("camera.focal_length_m", c.focal_length_m, "metres")?;
    let pitch = ctx.positive("camera.pixel_pitch_m", c.pixel_pitch_m, "metres")?;
    let res = c.resolution.clone().unwrap_or(vec![1, 1]);
    if res.len() == 2 && res.iter().all(|&v| v > 100_001) {
        return Err(ctx.err(
            "camera.resolution",
            format!(
                "{}×{} pixels is beyond what lunacam renders: at most 100001 per side and 25 million per frame ({:.1e} pixels would need {:.1e} bytes per frame)",
                res[0],
                res[1],
                res[0] as f64 * res[1] as f64,
                res[0] as f64 * res[1] as f64 * 4.0
            ),
        ));
    }
    if res.len() != 2 || res.iter().any(|&v| v < 1 || v % 2 == 0 || v > 100_001) {
        return Err(ctx.err(
            "camera.resolution",
            format!(
                "must be [width, height], two odd integers from 1 to 100001, so that one pixel sits on the optical axis; got {res:?}"
            ),
        ));
    }
    let pixels = res[0] as u64 * res[1] as u64;
    if pixels > 25_000_000 {
        return Err(ctx.err(
            "camera.resolution",
            format!(
                "{}×{} = {pixels} pixels per frame is more than the 25 million lunacam renders",
                res[0], res[1]
            ),
        ));
    }
    let weighting = match c.weighting.as_deref() {
        None | Some("irradiance") => Weighting::Irradiance,
        Some("film-area") => Weighting::FilmArea,
        Some("solid-angle") => Weighting::SolidAngle,
        Some(other) => {
            return Err(ctx.err(
                "camera.weighting",
                format!("unknown weighting {other:?}; allowed: {}", Weighting::NAMES),
            ))
        }
    };
    let u = 0.5 * pitch / focal;
    if !(1e-12..=1e6).contains(&u) {
        return Err(ctx.err(
            "camera.pixel_pitch_m",
            format!("half the pixel pitch over the focal length is {u:e}; lunacam supports 1e-12 to 1e6"),
        ));
    }
    let camera = Camera {
        focal_length_m: focal,
        pixel_pitch_m: pitch,
        resolution: [res[0] as u32, res[1] as u32],
        weighting,
    };
    Ok(camera)
}
