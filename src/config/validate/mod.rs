//! Raw TOML → validated [`Plan`]. Each check names the key and the allowed values.

mod camera;
mod frames;
mod integrator;
mod outputs;
mod photometry;
mod preflight;
mod sensor;
mod shape;
mod sun;
mod surface;
mod toml_error;
mod trajectory;

use super::locate::Locator;
use super::plan::Plan;
use super::raw::RawConfig;
use crate::error::ConfigError;
use std::path::Path;

/// Largest frame count accepted (streamed; about a minute of closed-form frames).
pub const MAX_FRAMES: u64 = 100_000_000;
/// Largest number of pixel values a run renders into frames (kept frames × pixels per frame):
/// about 8 GB of EXR and several minutes of work.
pub const MAX_FRAME_PIXELS: u64 = 500_000_000;
/// Largest number of rays a run with a sampling integrator may spend on its frames.
const MAX_FRAME_RAYS: f64 = 1e12;
/// Largest distance (body radius, camera distance) lunacam accepts, in metres: squares of
/// distances and their products with radiances stay finite.
pub const MAX_DISTANCE_M: f64 = 1e100;
/// Largest radiance or irradiance lunacam accepts (W m⁻² sr⁻¹ or W m⁻²): every derived
/// quantity (whole-body irradiance π·L, luminance K·L, illuminance K·π·L, K ≤ 683) stays
/// finite with a margin of 1e8.
pub const MAX_RADIANCE: f64 = 1e300;
/// Largest surface radiance an EXR frame (32-bit float) holds without turning into inf.
pub const MAX_EXR_RADIANCE: f64 = 1e38;

/// Read and validate a configuration file.
pub fn load_plan(path: &Path) -> Result<Plan, ConfigError> {
    parse_plan(&super::read::read_config(path)?, path)
}

struct Ctx<'a> {
    file: &'a Path,
    loc: Locator,
}

impl Ctx<'_> {
    fn err(&self, key: &str, message: impl Into<String>) -> ConfigError {
        ConfigError {
            file: self.file.to_path_buf(),
            line: self.loc.line(key),
            key: key.to_string(),
            message: message.into(),
        }
    }

    /// A finite number strictly above zero.
    fn positive(&self, key: &str, v: f64, unit: &str) -> Result<f64, ConfigError> {
        if !v.is_finite() || v <= 0.0 {
            return Err(self.err(
                key,
                format!(
                    "must be a finite number greater than zero (in {unit}); got {}",
                    num(v)
                ),
            ));
        }
        Ok(v)
    }

    /// A finite number strictly above zero and at most `max`.
    fn positive_at_most(
        &self,
        key: &str,
        v: f64,
        max: f64,
        unit: &str,
    ) -> Result<f64, ConfigError> {
        let v = self.positive(key, v, unit)?;
        if v > max {
            return Err(self.err(
                key,
                format!(
                    "must be a finite number greater than zero and at most {} (in {unit}); got {}",
                    num(max),
                    num(v)
                ),
            ));
        }
        Ok(v)
    }

    fn finite(&self, key: &str, v: f64, unit: &str) -> Result<f64, ConfigError> {
        if !v.is_finite() {
            return Err(self.err(
                key,
                format!("must be a finite number (in {unit}); got {}", num(v)),
            ));
        }
        Ok(v)
    }

    fn in_range(
        &self,
        key: &str,
        v: f64,
        lo: f64,
        hi: f64,
        unit: &str,
    ) -> Result<f64, ConfigError> {
        if !v.is_finite() || v < lo || v > hi {
            return Err(self.err(
                key,
                format!(
                    "must lie in [{}, {}] ({unit}); got {}",
                    num(lo),
                    num(hi),
                    num(v)
                ),
            ));
        }
        Ok(v)
    }

    fn unused(&self, key: &str, present: bool, by: &str) -> Result<(), ConfigError> {
        if present {
            let leaf = key.rsplit('.').next().unwrap_or(key);
            return Err(self.err(key, format!("`{leaf}` is not used by {by}; remove it")));
        }
        Ok(())
    }

    fn required<T>(&self, key: &str, v: Option<T>, why: &str) -> Result<T, ConfigError> {
        v.ok_or_else(|| self.err(key, format!("is missing; {why}")))
    }
}

/// Validate TOML text (`file` is used in messages only), and check that every frame keeps
/// the camera outside the body.
pub fn parse_plan(text: &str, file: &Path) -> Result<Plan, ConfigError> {
    let ctx = Ctx {
        file,
        loc: Locator::new(text),
    };
    shape::check(&ctx, text)?;
    let raw: RawConfig = toml::from_str(text).map_err(|e| toml_error::config_error(&ctx, &e))?;
    let name = plain_name(&ctx, &raw.name)?;
    let radius_m =
        ctx.positive_at_most("body.radius_m", raw.body.radius_m, MAX_DISTANCE_M, "metres")?;
    let (surface, sun) = surface::surface_and_sun(&ctx, &raw.surface, raw.sun.as_ref())?;
    let photometry = photometry::photometry(&ctx, raw.photometry.as_ref(), &surface)?;
    let camera = camera::camera(&ctx, &raw.camera)?;
    let trajectory = trajectory::trajectory(&ctx, &raw.trajectory, radius_m)?;
    let frames = frames::frames(&ctx, &raw.frames, radius_m, &trajectory)?;
    let integrator = integrator::integrator(&ctx, raw.integrator.as_ref(), &surface)?;
    integrator::curve_ray_budget(&ctx, frames.count, &integrator)?;
    let outputs = outputs::outputs(
        &ctx,
        raw.outputs.as_ref(),
        &camera,
        &frames,
        &surface,
        &integrator,
        raw.sensor.is_some(),
    )?;
    let sensor = sensor::sensor(&ctx, raw.sensor.as_ref(), &camera, &trajectory)?;
    let plan = Plan {
        name,
        source: file.to_path_buf(),
        source_text: text.to_string(),
        radius_m,
        surface,
        sun,
        camera,
        trajectory,
        frames,
        integrator,
        photometry,
        outputs,
        sensor,
    };
    preflight::every_frame_outside(&ctx, &plan)?;
    Ok(plan)
}

/// `name`: a plain folder name.
fn plain_name(ctx: &Ctx, name: &str) -> Result<String, ConfigError> {
    // name: a plain folder name
    if name.is_empty()
        || name.len() > 100
        || name == "."
        || name == ".."
        || !name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || "-_.".contains(c))
    {
        return Err(ctx.err(
            "name",
            format!(
                "must be a plain folder name of 1 to 100 letters, digits, '-', '_' or '.' (no '/', no '..'); got {:?}",
                name
            ),
        ));
    }
    Ok(name.to_string())
}

/// A number as a person writes it: 1e-15 rather than 0.000000000000001.
pub(crate) fn num(v: f64) -> String {
    if v != 0.0 && v.is_finite() && (v.abs() < 1e-3 || v.abs() >= 1e7) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

/// Line of a dotted key in the plan's configuration text.
pub fn line_of(plan: &Plan, key: &str) -> Option<usize> {
    Locator::new(&plan.source_text).line(key)
}
