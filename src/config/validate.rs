//! Raw TOML → validated [`Plan`]. Each check names the key and the allowed values.

use super::locate::Locator;
use super::raw::*;
use crate::camera::{Camera, Weighting};
use crate::error::ConfigError;
use crate::integrate::method::{IntegratorMethod, IntegratorPlan};
use crate::photometry::{PhotometryPlan, Spectrum};
use crate::scene::surface::Surface;
use crate::scene::Sun;
use crate::trajectory::TrajectoryPlan;
use serde::Serialize;
use std::path::{Path, PathBuf};

/// Largest frame count accepted (streamed; about a minute of closed-form frames).
pub const MAX_FRAMES: u64 = 100_000_000;
/// Largest number of pixel values a run renders into frames (kept frames × pixels per frame):
/// about 8 GB of EXR and several minutes of work.
pub const MAX_FRAME_PIXELS: u64 = 500_000_000;
/// Largest number of rays a run with a sampling integrator may spend on its frames.
const MAX_FRAME_RAYS: f64 = 1e12;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Spacing {
    Linear,
    Log,
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "by", rename_all = "lowercase")]
pub enum FrameRange {
    Time { start_s: f64, end_s: f64 },
    Distance { from_m: f64, to_m: f64 },
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FrameSchedule {
    pub count: u64,
    pub spacing: Spacing,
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
}

/// A validated run: every value known good.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Plan {
    pub name: String,
    #[serde(skip)]
    pub source: PathBuf,
    /// The configuration text as read (kept for error locations and run.json).
    #[serde(skip)]
    pub source_text: String,
    pub radius_m: f64,
    pub surface: Surface,
    pub sun: Option<Sun>,
    pub camera: Camera,
    pub trajectory: TrajectoryPlan,
    pub frames: FrameSchedule,
    pub integrator: IntegratorPlan,
    /// Luminance and illuminance next to the radiometric values (`[photometry] enabled`).
    pub photometry: Option<PhotometryPlan>,
    /// Full-frame outputs (`[outputs]`); none by default: only the centre pixel is computed.
    pub outputs: OutputsPlan,
}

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
                format!("must be a finite number greater than zero (in {unit}); got {v}"),
            ));
        }
        Ok(v)
    }

    fn finite(&self, key: &str, v: f64, unit: &str) -> Result<f64, ConfigError> {
        if !v.is_finite() {
            return Err(self.err(key, format!("must be a finite number (in {unit}); got {v}")));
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

/// Validate TOML text (`file` is used in messages only).
pub fn parse_plan(text: &str, file: &Path) -> Result<Plan, ConfigError> {
    let ctx = Ctx {
        file,
        loc: Locator::new(text),
    };
    let raw: RawConfig = toml::from_str(text).map_err(|e| {
        let line = e.span().map(|s| ctx.loc.line_of_offset(s.start));
        let msg = e.message().trim().to_string();
        let leaf = key_from_message(&msg);
        let join = |t: String, k: &str| {
            if t.is_empty() {
                k.to_string()
            } else {
                format!("{t}.{k}")
            }
        };
        let key = match e.span() {
            // the field is absent: name it inside the table the error points at
            Some(s) if msg.starts_with("missing field") => join(ctx.loc.table_at(s.start), &leaf),
            // an unknown key's span is the key itself
            Some(s) if msg.starts_with("unknown field") => {
                let t = ctx.loc.key_at(s.start).unwrap_or_default();
                let table = t
                    .rsplit_once('.')
                    .map(|(a, _)| a.to_string())
                    .unwrap_or_default();
                join(table, &leaf)
            }
            // a syntax error such as a duplicate key: name the text at the span
            Some(s) if msg.contains("duplicate") => ctx
                .loc
                .text_of(s)
                .trim()
                .trim_matches(|c| c == '[' || c == ']')
                .to_string(),
            Some(s) => ctx.loc.key_at(s.start).unwrap_or_default(),
            None => leaf,
        };
        ConfigError {
            file: file.to_path_buf(),
            line,
            key,
            message: explain_toml_error(&msg),
        }
    })?;

    // name: a plain folder name
    let name = raw.name.clone();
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

    let radius_m = ctx.positive("body.radius_m", raw.body.radius_m, "metres")?;

    // surface and sun
    let s = &raw.surface;
    let (surface, sun) = match s.model.as_str() {
        "uniform" => {
            ctx.unused("surface.albedo", s.albedo.is_some(), "surface model `uniform`")?;
            ctx.unused(
                "surface.geometric_albedo",
                s.geometric_albedo.is_some(),
                "surface model `uniform` (a self-luminous emitter)",
            )?;
            if raw.sun.is_some() {
                return Err(ctx.err(
                    "sun",
                    "a `[sun]` table is not used by surface model `uniform` (a self-luminous emitter); remove it, or choose a sunlit model such as \"lambertian\"",
                ));
            }
            let l = ctx.required(
                "surface.radiance_w_m2_sr",
                s.radiance_w_m2_sr,
                "surface model `uniform` needs its radiance in W m⁻² sr⁻¹, e.g. radiance_w_m2_sr = 100.0",
            )?;
            let l = ctx.positive("surface.radiance_w_m2_sr", l, "W m⁻² sr⁻¹")?;
            (Surface::Uniform { radiance_w_m2_sr: l }, None)
        }
        name if Surface::SUNLIT_NAMES.contains(&name) => {
            let by = format!("surface model `{name}`");
            ctx.unused(
                "surface.radiance_w_m2_sr",
                s.radiance_w_m2_sr.is_some(),
                &format!("{by} (its radiance follows from albedo and sun)"),
            )?;
            // the law's own albedo parameter, or the sphere's geometric albedo (converted)
            let factor = Surface::sunlit(name, 1.0, 1.0, 0.0)
                .and_then(|l| l.geometric_albedo_factor())
                .expect("a sunlit name");
            let albedo = match (s.albedo, s.geometric_albedo) {
                (Some(_), Some(_)) => {
                    return Err(ctx.err(
                        "surface.geometric_albedo",
                        "give either `albedo` (the law's parameter) or `geometric_albedo` (the sphere's brightness at phase 0), not both",
                    ))
                }
                (None, None) => {
                    return Err(ctx.err(
                        "surface.albedo",
                        format!("is missing; {by} needs an albedo in [0, 1], e.g. albedo = 0.12, or the sphere's geometric albedo, e.g. geometric_albedo = 0.12"),
                    ))
                }
                (Some(a), None) => ctx.in_range("surface.albedo", a, 0.0, 1.0, "dimensionless")?,
                (None, Some(p)) => {
                    let why = format!("dimensionless; {by} reaches at most {factor:.6} at albedo 1");
                    let p = ctx.in_range("surface.geometric_albedo", p, 0.0, factor, &why)?;
                    (p / factor).min(1.0)
                }
            };
            // a missing table has no line of its own: point at the model that needs it
            let sun = raw.sun.as_ref().ok_or_else(|| ConfigError {
                line: ctx.loc.line("surface.model"),
                ..ctx.err(
                    "sun",
                    format!("is missing; {by} is lit by the sun: add a [sun] table with irradiance_w_m2 and phase_angle_deg"),
                )
            })?;
            let e = ctx.positive("sun.irradiance_w_m2", sun.irradiance_w_m2, "W m⁻²")?;
            let g = ctx.in_range("sun.phase_angle_deg", sun.phase_angle_deg, 0.0, 180.0, "degrees")?;
            let surface = Surface::sunlit(name, albedo, e, g).expect("a sunlit name");
            (
                surface,
                Some(Sun {
                    irradiance_w_m2: e,
                    phase_angle_deg: g,
                }),
            )
        }
        other => {
            return Err(ctx.err(
                "surface.model",
                format!(
                    "unknown surface model {other:?}; allowed: \"uniform\" (self-luminous), {} (sunlit)",
                    Surface::SUNLIT_NAMES.map(|n| format!("{n:?}")).join(", ")
                ),
            ))
        }
    };

    let photometry = validate_photometry(&ctx, raw.photometry.as_ref(), &surface)?;

    // camera
    let c = &raw.camera;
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

    // trajectory
    let t = &raw.trajectory;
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

    // frames
    let f = &raw.frames;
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
            match trajectory {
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

    // integrator
    let raw_int = raw.integrator.as_ref();
    let method = match raw_int.and_then(|i| i.method.as_deref()) {
        None => IntegratorMethod::Auto,
        Some(m) => IntegratorMethod::parse(m).ok_or_else(|| {
            ctx.err(
                "integrator.method",
                format!("unknown method {m:?}; allowed: {}", IntegratorMethod::NAMES),
            )
        })?,
    };
    if method == IntegratorMethod::Exact && surface.uniform_radiance().is_none() {
        return Err(ctx.err(
            "integrator.method",
            format!("\"exact\" needs a closed form, which exists only for surface model \"uniform\"; surface model `{}` uses \"adaptive\" (or \"auto\")", surface.name()),
        ));
    }
    let deterministic_exact = matches!(method, IntegratorMethod::Exact)
        || (method == IntegratorMethod::Auto && surface.uniform_radiance().is_some());
    let tol_present = raw_int.and_then(|i| i.tolerance).is_some();
    let samples_present = raw_int.and_then(|i| i.samples).is_some();
    let replicas_present = raw_int.and_then(|i| i.replicas).is_some();
    let seed_present = raw_int.and_then(|i| i.seed).is_some();
    let by = format!("integrator method `{}`", method.as_str());
    if method.is_sampling() {
        ctx.unused("integrator.tolerance", tol_present, &by)?;
    } else {
        ctx.unused("integrator.samples", samples_present, &by)?;
        ctx.unused("integrator.replicas", replicas_present, &by)?;
        ctx.unused("integrator.seed", seed_present, &by)?;
        if deterministic_exact {
            ctx.unused(
                "integrator.tolerance",
                tol_present,
                &format!("{by} for a uniform surface (closed forms are exact)"),
            )?;
        }
    }
    if !method.is_random() {
        ctx.unused("integrator.replicas", replicas_present, &by)?;
        ctx.unused("integrator.seed", seed_present, &by)?;
    }
    let tolerance = ctx.in_range(
        "integrator.tolerance",
        raw_int.and_then(|i| i.tolerance).unwrap_or(1e-10),
        1e-15,
        0.1,
        "relative",
    )?;
    let samples = raw_int.and_then(|i| i.samples).unwrap_or(1 << 16);
    if method.is_sampling() && !(1..=(1i64 << 32)).contains(&samples) {
        return Err(ctx.err(
            "integrator.samples",
            format!(
                "must be a whole number from 1 to 2^32 = {} samples per pixel; got {samples}",
                1u64 << 32
            ),
        ));
    }
    let replicas = raw_int.and_then(|i| i.replicas).unwrap_or(16);
    if !(2..=1024).contains(&replicas) {
        return Err(ctx.err("integrator.replicas", format!("must be a whole number from 2 to 1024 (independent replicas give the standard error); got {replicas}")));
    }
    let seed = raw_int.and_then(|i| i.seed).unwrap_or(0);
    if seed < 0 {
        return Err(ctx.err(
            "integrator.seed",
            format!("must be a whole number ≥ 0; got {seed}"),
        ));
    }
    let integrator = IntegratorPlan {
        method,
        tolerance,
        samples: samples as u64,
        replicas: replicas as u32,
        seed: seed as u64,
    };

    let outputs = outputs_plan(
        &ctx,
        raw.outputs.as_ref(),
        &camera,
        &frames,
        &surface,
        &integrator,
    )?;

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
    };
    Ok(plan)
}

/// `[photometry]`: nothing spectral is parsed unless `enabled = true`. Sunlit surfaces reflect
/// the sun's spectrum (`spectrum`, default ASTM E-490); a self-luminous `uniform` surface has no
/// sun to take one from, so it must say which spectrum its radiance has, or give the luminous
/// efficacy directly.
fn validate_photometry(
    ctx: &Ctx,
    raw: Option<&RawPhotometry>,
    surface: &Surface,
) -> Result<Option<PhotometryPlan>, ConfigError> {
    let Some(p) = raw else { return Ok(None) };
    if !p.enabled {
        let by = "`[photometry]` with enabled = false (nothing spectral is computed)";
        ctx.unused("photometry.spectrum", p.spectrum.is_some(), by)?;
        ctx.unused(
            "photometry.luminous_efficacy_lm_w",
            p.luminous_efficacy_lm_w.is_some(),
            by,
        )?;
        return Ok(None);
    }
    let spectrum = match p.spectrum.as_deref() {
        None => None,
        Some(name) => Some(Spectrum::parse(name).ok_or_else(|| {
            ctx.err(
                "photometry.spectrum",
                format!("unknown spectrum {name:?}; allowed: {}", Spectrum::NAMES),
            )
        })?),
    };
    let efficacy = if surface.is_sunlit() {
        ctx.unused(
            "photometry.luminous_efficacy_lm_w",
            p.luminous_efficacy_lm_w.is_some(),
            &format!(
                "surface model `{}` (a grey surface reflects the sun's spectrum: choose it with `spectrum`)",
                surface.name()
            ),
        )?;
        None
    } else {
        match (spectrum, p.luminous_efficacy_lm_w) {
            (Some(_), Some(_)) => {
                return Err(ctx.err(
                    "photometry.luminous_efficacy_lm_w",
                    "give either `spectrum` or `luminous_efficacy_lm_w` for a `uniform` surface, not both",
                ))
            }
            (None, None) => {
                return Err(ctx.err(
                    "photometry",
                    "surface model `uniform` is self-luminous, so its light has no sun's spectrum to borrow: say which spectrum its radiance has, spectrum = \"astm-e490\" (sunlight) or \"blackbody-5772k\", or give its luminous efficacy, e.g. luminous_efficacy_lm_w = 683.0 (all at 555 nm); or set enabled = false",
                ))
            }
            (None, Some(k)) => {
                let k = ctx.positive("photometry.luminous_efficacy_lm_w", k, "lm/W")?;
                if k > crate::photometry::KM_LM_PER_W {
                    return Err(ctx.err(
                        "photometry.luminous_efficacy_lm_w",
                        format!("must be at most 683 lm/W, the efficacy of light at 555 nm (no spectrum does better); got {k}"),
                    ));
                }
                Some(k)
            }
            (Some(_), None) => None,
        }
    };
    Ok(Some(match efficacy {
        Some(k) => PhotometryPlan {
            spectrum: None,
            luminous_efficacy_lm_w: k,
        },
        None => PhotometryPlan::for_spectrum(spectrum.unwrap_or(Spectrum::AstmE490)),
    }))
}

/// A number as a person writes it: 1e-15 rather than 0.000000000000001.
fn num(v: f64) -> String {
    if v != 0.0 && v.is_finite() && (v.abs() < 1e-3 || v.abs() >= 1e7) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

/// serde's messages name the field in backticks; take the first one as the key.
fn key_from_message(msg: &str) -> String {
    if let Some(rest) = msg.split('`').nth(1) {
        if rest.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
            return rest.to_string();
        }
    }
    String::new()
}

fn explain_toml_error(msg: &str) -> String {
    let mut m = msg
        .replace('\n', " ")
        .replace("expected i64", "expected a whole number")
        .replace("expected f64", "expected a number")
        .replace("expected u64", "expected a whole number ≥ 0")
        .replace("expected a sequence", "expected an array such as [1, 1]");
    // serde names the raw struct: say "a table" instead
    while let Some(i) = m.find("expected struct Raw") {
        let from = i + "expected struct Raw".len();
        let end = m[from..]
            .find(|c: char| !c.is_alphanumeric())
            .map_or(m.len(), |j| from + j);
        m.replace_range(i..end, "expected a table");
    }
    if m.starts_with("unknown field") {
        m.push_str(" (lunacam refuses keys it does not use; see docs/config.md)");
    } else if m.starts_with("missing field") {
        m.push_str(" (see docs/config.md for every key, its unit and range)");
    }
    m
}

/// Line of a dotted key in the plan's configuration text.
pub fn line_of(plan: &Plan, key: &str) -> Option<usize> {
    Locator::new(&plan.source_text).line(key)
}

/// A file format for full frames.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum FrameFormat {
    /// 32-bit float OpenEXR: radiance in W m⁻² sr⁻¹ (channel `Y`).
    Exr,
    /// Tone-mapped 8-bit sRGB view, one exposure for the whole sequence.
    Png,
}

impl FrameFormat {
    pub fn extension(self) -> &'static str {
        match self {
            FrameFormat::Exr => "exr",
            FrameFormat::Png => "png",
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
    /// Radiance drawn as white in the PNG frames [W m⁻² sr⁻¹].
    pub exposure_w_m2_sr: f64,
}

impl OutputsPlan {
    pub fn renders_frames(&self) -> bool {
        !self.frames.is_empty()
    }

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

/// Validate `[outputs]`; refuse frame budgets that would take hours or fill a disk.
fn outputs_plan(
    ctx: &Ctx,
    raw: Option<&RawOutputs>,
    camera: &Camera,
    frames: &FrameSchedule,
    surface: &Surface,
    integrator: &IntegratorPlan,
) -> Result<OutputsPlan, ConfigError> {
    let default_exposure = surface.max_radiance();
    let Some(raw) = raw else {
        return Ok(OutputsPlan {
            frames: Vec::new(),
            every: 1,
            exposure_w_m2_sr: default_exposure,
        });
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
    }
    if !formats.contains(&FrameFormat::Png) {
        ctx.unused(
            "outputs.exposure_w_m2_sr",
            raw.exposure_w_m2_sr.is_some(),
            "EXR frames (they hold radiance; the exposure is for \"png\")",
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
    let plan = OutputsPlan {
        frames: formats,
        every: every as u64,
        exposure_w_m2_sr: exposure,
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
