//! The TOML document as written, before validation. Every table refuses unknown keys.
//! Enumerations are kept as strings here so that validation can list the allowed values.

use serde::Deserialize;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawConfig {
    pub name: String,
    pub body: RawBody,
    pub surface: RawSurface,
    pub sun: Option<RawSun>,
    pub camera: RawCamera,
    pub trajectory: RawTrajectory,
    pub frames: RawFrames,
    pub integrator: Option<RawIntegrator>,
    pub photometry: Option<RawPhotometry>,
    pub outputs: Option<RawOutputs>,
    pub sensor: Option<RawSensor>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawBody {
    pub radius_m: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawSurface {
    pub model: String,
    pub radiance_w_m2_sr: Option<f64>,
    pub albedo: Option<f64>,
    pub geometric_albedo: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawSun {
    pub irradiance_w_m2: f64,
    pub phase_angle_deg: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawCamera {
    pub focal_length_m: f64,
    pub pixel_pitch_m: f64,
    pub resolution: Option<Vec<i64>>,
    pub weighting: Option<String>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawTrajectory {
    pub kind: String,
    pub start_distance_m: f64,
    pub speed_m_s: f64,
    pub gm_m3_s2: Option<f64>,
    pub tolerance: Option<f64>,
    pub stop_at_impact: Option<bool>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawFrames {
    pub count: i64,
    pub spacing: Option<String>,
    pub start_s: Option<f64>,
    pub end_s: Option<f64>,
    pub from_distance_m: Option<f64>,
    pub to_distance_m: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawIntegrator {
    pub method: Option<String>,
    pub tolerance: Option<f64>,
    pub samples: Option<i64>,
    pub replicas: Option<i64>,
    pub seed: Option<i64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawPhotometry {
    pub enabled: bool,
    pub spectrum: Option<String>,
    pub luminous_efficacy_lm_w: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawOutputs {
    pub frames: Option<Vec<String>>,
    pub every: Option<i64>,
    pub exposure_w_m2_sr: Option<f64>,
    pub png_exposure: Option<String>,
    pub caption: Option<bool>,
    pub x_axis: Option<String>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawSensor {
    pub f_number: f64,
    pub transmission: f64,
    pub quantum_efficiency: f64,
    pub wavelength_m: f64,
    pub exposure_s: Option<f64>,
    pub exposure: Option<String>,
    pub auto_target: Option<f64>,
    pub min_exposure_s: Option<f64>,
    pub max_exposure_s: Option<f64>,
    pub full_well_e: f64,
    pub read_noise_e: f64,
    pub dark_current_e_s: f64,
    pub gain_e_per_dn: f64,
    pub bias_dn: i64,
    pub adc_bits: i64,
    pub noise: Option<bool>,
    pub seed: Option<i64>,
    pub psf: Option<String>,
    pub psf_sigma_px: Option<f64>,
    pub motion_blur: Option<bool>,
}
