//! What the camera records: from the pixel's radiance to digital numbers.
//!
//! The chain, for a pixel of projected solid angle G_pix \[sr\] whose value with the irradiance
//! weighting is L̄ [W m⁻² sr⁻¹] (SENSOR.md, docs/sensor.md):
//!
//! 1. optics: aperture D = f/N \[m\], power P = τ·π(D/2)²·G_pix·L̄ \[W\];
//! 2. photo-electrons S = P·t·QE·λ/(hc) [e⁻], dark electrons D = I_d·t [e⁻] ([`electrons`]);
//! 3. a sample: N ~ Poisson(S + D) exactly, clipped at the full well, plus Gaussian read
//!    noise, DN = ⌊x/g⌋ + bias clipped to [0, 2^bits − 1] ([`noise`], [`poisson`], [`normal`],
//!    [`rng`]);
//! 4. around it: auto exposure and the distances where the signal saturates or sinks into
//!    the noise ([`exposure`]), the mean over the exposure along the trajectory ([`blur`]),
//!    and the optics' point-spread function ([`psf`]).
//!
//! This module is a lower layer: it knows the camera and plain numbers, never the config, the
//! pipeline or the output.

pub mod blur;
pub mod electrons;
pub mod exposure;
pub mod noise;
pub mod normal;
pub mod poisson;
pub mod psf;
pub mod rng;
pub mod special;

pub use electrons::{Expected, ExposureConstants, PLANCK_J_S, SPEED_OF_LIGHT_M_S};

use serde::Serialize;

/// How the exposure time is chosen.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "mode", rename_all = "lowercase")]
pub enum Exposure {
    /// The same exposure for every frame.
    Fixed {
        /// Exposure time \[s\].
        exposure_s: f64,
    },
    /// Per frame, t = target·FW / (expected electron rate of the centre pixel), clamped to
    /// [min_s, max_s].
    Auto {
        /// Target fraction of the full well for the centre pixel's expected electrons.
        target: f64,
        /// Shortest allowed exposure \[s\].
        min_exposure_s: f64,
        /// Longest allowed exposure \[s\].
        max_exposure_s: f64,
    },
}

/// The optics' point-spread function.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum Psf {
    /// No PSF: each pixel keeps its own signal.
    None,
    /// A circular Gaussian of standard deviation `sigma_px` pixels.
    Gaussian {
        /// Standard deviation \[pixels\].
        sigma_px: f64,
    },
    /// The diffraction pattern of the circular aperture, [2J₁(x)/x]², x = πr/(λN).
    Airy,
}

/// A validated sensor (the `[sensor]` table): every field in SI units or counts.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SensorPlan {
    /// Focal ratio N = f/D of the optics.
    pub f_number: f64,
    /// Optical transmission (fraction, 0–1).
    pub transmission: f64,
    /// Quantum efficiency: photo-electrons per photon (0–1).
    pub quantum_efficiency: f64,
    /// Wavelength of the photons \[m\] (photon energy and Airy PSF).
    pub wavelength_m: f64,
    /// How the exposure time is chosen.
    pub exposure: Exposure,
    /// Full-well capacity \[e⁻\].
    pub full_well_e: f64,
    /// Read noise σ_r \[e⁻\] (RMS).
    pub read_noise_e: f64,
    /// Dark current [e⁻ s⁻¹].
    pub dark_current_e_s: f64,
    /// Conversion gain [e⁻ per DN].
    pub gain_e_per_dn: f64,
    /// Offset added to every pixel \[DN\].
    pub bias_dn: u32,
    /// ADC resolution \[bits\]: DN are clamped to 2^bits − 1.
    pub adc_bits: u32,
    /// Whether shot and read noise are drawn (false: the noise-free quantised value).
    pub noise: bool,
    /// Seed of the counter-based noise streams.
    pub seed: u64,
    /// The optics' point-spread function.
    pub psf: Psf,
    /// Whether the signal is averaged over the camera's motion during the exposure.
    pub motion_blur: bool,
}

impl SensorPlan {
    /// The largest DN the ADC writes, 2^bits − 1.
    pub fn full_scale_dn(&self) -> f64 {
        ((1u64 << self.adc_bits) - 1) as f64
    }

    /// Aperture diameter D = f/N \[m\].
    pub fn aperture_diameter_m(&self, focal_length_m: f64) -> f64 {
        focal_length_m / self.f_number
    }

    /// Photo-electrons per second per unit pixel value for a pixel of projected solid angle
    /// `g_pix` \[sr\]: τ·π(D/2)²·G_pix·QE·λ/(hc) [e⁻ s⁻¹ per W m⁻² sr⁻¹].
    pub fn electrons_per_s_per_radiance(&self, focal_length_m: f64, g_pix: f64) -> f64 {
        let d = self.aperture_diameter_m(focal_length_m);
        let area = std::f64::consts::PI * 0.25 * d * d;
        self.transmission * area * g_pix * self.quantum_efficiency * self.wavelength_m
            / (PLANCK_J_S * SPEED_OF_LIGHT_M_S)
    }

    /// Variance floor of one pixel in electrons², independent of the signal: dark + read +
    /// quantisation, D + σ_r² + g²/12, for dark electrons `dark_e`.
    pub fn noise_floor_var_e2(&self, dark_e: f64) -> f64 {
        dark_e
            + self.read_noise_e * self.read_noise_e
            + self.gain_e_per_dn * self.gain_e_per_dn / 12.0
    }

    /// An example sensor (the table, fixed exposure 1 ms), for tests and docs.
    pub fn example() -> SensorPlan {
        SensorPlan {
            f_number: 2.8,
            transmission: 0.9,
            quantum_efficiency: 0.6,
            wavelength_m: 550e-9,
            exposure: Exposure::Fixed { exposure_s: 1e-3 },
            full_well_e: 20000.0,
            read_noise_e: 5.0,
            dark_current_e_s: 10.0,
            gain_e_per_dn: 2.0,
            bias_dn: 100,
            adc_bits: 12,
            noise: true,
            seed: 1,
            psf: Psf::None,
            motion_blur: false,
        }
    }
}
