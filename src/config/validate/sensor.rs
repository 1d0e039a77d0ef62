//! `[sensor]`: what the camera records (docs/sensor.md). Optional: absent, nothing changes.

use super::Ctx;
use crate::camera::sensor::{Exposure, Psf, SensorPlan};
use crate::camera::{Camera, Weighting};
use crate::config::raw::RawSensor;
use crate::error::ConfigError;
use crate::trajectory::TrajectoryPlan;

/// `[sensor]`: every key with its unit and range; keys that the chosen options do not use are
/// refused; the sensor needs the irradiance weighting.
pub(super) fn sensor(
    ctx: &Ctx,
    raw: Option<&RawSensor>,
    camera: &Camera,
    trajectory: &TrajectoryPlan,
) -> Result<Option<SensorPlan>, ConfigError> {
    let Some(s) = raw else { return Ok(None) };
    if camera.weighting != Weighting::Irradiance {
        return Err(ctx.err(
            "camera.weighting",
            format!(
                "`[sensor]` needs weighting = \"irradiance\": only the irradiance-weighted pixel value times the pixel's projected solid angle is the power that reaches the pixel (P = τ·A·G_pix·L̄); `{}` averages radiance another way, which no detector measures. Set camera.weighting = \"irradiance\" or remove [sensor]",
                camera.weighting.as_str()
            ),
        ));
    }
    let f_number = ctx.in_range(
        "sensor.f_number",
        s.f_number,
        0.5,
        1000.0,
        "the focal length over the aperture diameter",
    )?;
    let transmission = ctx.positive("sensor.transmission", s.transmission, "a fraction")?;
    if transmission > 1.0 {
        return Err(ctx.err(
            "sensor.transmission",
            format!("must lie in (0, 1] (a fraction of the light); got {transmission}"),
        ));
    }
    let qe = ctx.positive(
        "sensor.quantum_efficiency",
        s.quantum_efficiency,
        "electrons per photon",
    )?;
    if qe > 1.0 {
        return Err(ctx.err(
            "sensor.quantum_efficiency",
            format!("must lie in (0, 1] (electrons per photon); got {qe}"),
        ));
    }
    let wavelength_m = ctx.in_range(
        "sensor.wavelength_m",
        s.wavelength_m,
        1e-7,
        1e-4,
        "metres: 1e-7 (UV) to 1e-4 (far IR); 550e-9 is green",
    )?;
    let exposure = match s.exposure.as_deref() {
        None => {
            let by = "a fixed exposure (exposure_s); they belong to exposure = \"auto\"";
            ctx.unused("sensor.auto_target", s.auto_target.is_some(), by)?;
            ctx.unused("sensor.min_exposure_s", s.min_exposure_s.is_some(), by)?;
            ctx.unused("sensor.max_exposure_s", s.max_exposure_s.is_some(), by)?;
            let t = ctx.required("sensor.exposure_s", s.exposure_s, "give the exposure time in seconds, e.g. exposure_s = 1e-3, or exposure = \"auto\" with auto_target, min_exposure_s and max_exposure_s")?;
            let t = ctx.in_range("sensor.exposure_s", t, 1e-12, 1e6, "seconds")?;
            if t <= 0.0 {
                return Err(ctx.err("sensor.exposure_s", "must be greater than zero"));
            }
            Exposure::Fixed { exposure_s: t }
        }
        Some("auto") => {
            ctx.unused("sensor.exposure_s", s.exposure_s.is_some(), "exposure = \"auto\" (the exposure is chosen per frame; bound it with min_exposure_s and max_exposure_s)")?;
            let why = "exposure = \"auto\" needs auto_target (fraction of the full well), min_exposure_s and max_exposure_s";
            let target = ctx.required("sensor.auto_target", s.auto_target, why)?;
            let target = ctx.positive("sensor.auto_target", target, "a fraction of the full well")?;
            if target > 1.0 {
                return Err(ctx.err("sensor.auto_target", format!("must lie in (0, 1] (a fraction of the full well); got {target}")));
            }
            let lo = ctx.required("sensor.min_exposure_s", s.min_exposure_s, why)?;
            let lo = ctx.in_range("sensor.min_exposure_s", lo, 1e-12, 1e6, "seconds")?;
            let hi = ctx.required("sensor.max_exposure_s", s.max_exposure_s, why)?;
            let hi = ctx.in_range("sensor.max_exposure_s", hi, 1e-12, 1e6, "seconds")?;
            if hi < lo {
                return Err(ctx.err("sensor.max_exposure_s", format!("must be at least min_exposure_s = {lo} s; got {hi}")));
            }
            Exposure::Auto {
                target,
                min_exposure_s: lo,
                max_exposure_s: hi,
            }
        }
        Some(other) => {
            return Err(ctx.err(
                "sensor.exposure",
                format!("unknown exposure mode {other:?}; allowed: \"auto\" (or leave it out and give exposure_s)"),
            ))
        }
    };
    let full_well_e = ctx.in_range("sensor.full_well_e", s.full_well_e, 1.0, 1e9, "electrons")?;
    let read_noise_e = ctx.in_range(
        "sensor.read_noise_e",
        s.read_noise_e,
        0.0,
        1e6,
        "electrons rms",
    )?;
    let dark_current_e_s = ctx.in_range(
        "sensor.dark_current_e_s",
        s.dark_current_e_s,
        0.0,
        1e12,
        "electrons per second",
    )?;
    let gain = ctx.positive("sensor.gain_e_per_dn", s.gain_e_per_dn, "electrons per DN")?;
    let gain = ctx.in_range("sensor.gain_e_per_dn", gain, 0.0, 1e9, "electrons per DN")?;
    if !(1..=32).contains(&s.adc_bits) {
        return Err(ctx.err(
            "sensor.adc_bits",
            format!(
                "must be an integer from 1 to 32 (bits of the ADC); got {}",
                s.adc_bits
            ),
        ));
    }
    let adc_bits = s.adc_bits as u32;
    let full_scale = (1u64 << adc_bits) - 1;
    if s.bias_dn < 0 || s.bias_dn as u64 > full_scale {
        return Err(ctx.err(
            "sensor.bias_dn",
            format!("must be an integer from 0 to the ADC's full scale 2^{adc_bits} − 1 = {full_scale} (DN); got {}", s.bias_dn),
        ));
    }
    let seed = match s.seed {
        None => 0,
        Some(v) if v >= 0 => v as u64,
        Some(v) => return Err(ctx.err("sensor.seed", format!("must be an integer ≥ 0; got {v}"))),
    };
    let noise = s.noise.unwrap_or(true);
    if !noise {
        ctx.unused(
            "sensor.seed",
            s.seed.is_some(),
            "noise = false (expected values only: nothing is drawn)",
        )?;
    }
    let psf = match s.psf.as_deref().unwrap_or("none") {
        "none" => {
            ctx.unused(
                "sensor.psf_sigma_px",
                s.psf_sigma_px.is_some(),
                "psf = \"none\"",
            )?;
            Psf::None
        }
        "gaussian" => {
            let sigma = ctx.required("sensor.psf_sigma_px", s.psf_sigma_px, "psf = \"gaussian\" needs its standard deviation in pixels, e.g. psf_sigma_px = 0.7")?;
            Psf::Gaussian {
                sigma_px: ctx.in_range("sensor.psf_sigma_px", sigma, 0.05, 100.0, "pixels")?,
            }
        }
        "airy" => {
            ctx.unused(
                "sensor.psf_sigma_px",
                s.psf_sigma_px.is_some(),
                "psf = \"airy\" (its size follows from f_number and wavelength_m)",
            )?;
            Psf::Airy
        }
        other => {
            return Err(ctx.err(
                "sensor.psf",
                format!("unknown PSF {other:?}; allowed: \"none\", \"gaussian\", \"airy\""),
            ))
        }
    };
    let motion_blur = s.motion_blur.unwrap_or(false);
    if motion_blur && !matches!(trajectory, TrajectoryPlan::Linear { .. }) {
        return Err(ctx.err(
            "sensor.motion_blur",
            "motion blur needs a `linear` trajectory (the exposure window is integrated along d(t) = start + speed·t); set motion_blur = false for a ballistic one",
        ));
    }
    Ok(Some(SensorPlan {
        f_number,
        transmission,
        quantum_efficiency: qe,
        wavelength_m,
        exposure,
        full_well_e,
        read_noise_e,
        dark_current_e_s,
        gain_e_per_dn: gain,
        bias_dn: s.bias_dn as u32,
        adc_bits,
        noise,
        seed,
        psf,
        motion_blur,
    }))
}
