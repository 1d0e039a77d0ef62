//! The expected-value chain: photo-electrons, dark electrons, noise, SNR and the mean DN.

use super::special::min_positive;
use super::SensorPlan;
use serde::Serialize;

/// Planck's constant [J s], exact in the SI since 2019.
pub const PLANCK_J_S: f64 = 6.626_070_15e-34;
/// The speed of light [m/s], exact.
pub const SPEED_OF_LIGHT_M_S: f64 = 299_792_458.0;

/// The expected values of one pixel in one exposure.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Expected {
    /// Expected photo-electrons S [e⁻].
    pub signal_e: f64,
    /// Expected dark electrons D = I_d·t [e⁻].
    pub dark_e: f64,
    /// σ = √(S + D + σ_r² + g²/12) [e⁻].
    pub noise_e: f64,
    /// S/σ.
    pub snr: f64,
    /// min(bias + min(S + D, FW)/g, 2^bits − 1) \[DN\].
    pub dn_mean: f64,
    /// S + D ≥ FW: the electron count is clipped at the full well.
    pub saturated: bool,
    /// The exposure these refer to \[s\].
    pub exposure_s: f64,
}

/// The constants of [`Expected`] for one sensor and exposure, computed once per run with a
/// fixed exposure ([`Expected::with_constants`]): a frame's expected values are then a few
/// additions and multiplications, two divisions and a square root.
#[derive(Debug, Clone, Copy)]
pub struct ExposureConstants {
    /// The exposure \[s\].
    pub exposure_s: f64,
    /// Dark electrons D = I_d·t \[e⁻\].
    pub dark_e: f64,
    /// The signal-independent variance D + σ_r² + g²/12 \[e⁻²\]
    /// ([`SensorPlan::noise_floor_var_e2`]).
    pub floor_var_e2: f64,
    /// The bias \[DN\] as f64.
    bias_dn: f64,
    /// The ADC's full scale 2^bits − 1 \[DN\].
    full_scale_dn: f64,
}

impl ExposureConstants {
    /// The constants of `sensor` for an exposure of `exposure_s`.
    pub fn new(sensor: &SensorPlan, exposure_s: f64) -> ExposureConstants {
        let dark_e = sensor.dark_current_e_s * exposure_s;
        ExposureConstants {
            exposure_s,
            dark_e,
            floor_var_e2: sensor.noise_floor_var_e2(dark_e),
            bias_dn: sensor.bias_dn as f64,
            full_scale_dn: sensor.full_scale_dn(),
        }
    }
}

impl Expected {
    /// The expected values for `signal_e` photo-electrons in an exposure of `exposure_s`.
    ///
    /// `dn_mean` is the linear response clipped twice, at the full well and at the ADC's full
    /// scale. It is the mean of the noise-free signal, not of the quantised sample: with
    /// `floor`, E\[DN\] is about ½ DN below it once σ/g ≳ 1 ([`super::noise::quantised_moments`]
    /// gives the exact expectation).
    pub fn new(sensor: &SensorPlan, signal_e: f64, exposure_s: f64) -> Expected {
        Expected::with_constants(
            sensor,
            signal_e,
            &ExposureConstants::new(sensor, exposure_s),
        )
    }

    /// As [`Expected::new`], with the exposure's constants `c` computed once per run.
    #[inline]
    pub fn with_constants(sensor: &SensorPlan, signal_e: f64, c: &ExposureConstants) -> Expected {
        let noise_e = (signal_e + c.floor_var_e2).sqrt();
        let electrons = signal_e + c.dark_e;
        let dn = c.bias_dn + min_positive(electrons, sensor.full_well_e) / sensor.gain_e_per_dn;
        Expected {
            signal_e,
            dark_e: c.dark_e,
            noise_e,
            snr: signal_e / noise_e,
            dn_mean: min_positive(dn, c.full_scale_dn),
            saturated: electrons >= sensor.full_well_e,
            exposure_s: c.exposure_s,
        }
    }

    /// From the pixel value L̄ (irradiance weighting) of a pixel of projected solid angle
    /// `g_pix`: S = π(D/2)²·τ·G_pix·L̄·t·QE·λ/(hc).
    pub fn from_radiance(
        sensor: &SensorPlan,
        focal_length_m: f64,
        g_pix: f64,
        radiance_w_m2_sr: f64,
        exposure_s: f64,
    ) -> Expected {
        let s = sensor.electrons_per_s_per_radiance(focal_length_m, g_pix)
            * radiance_w_m2_sr
            * exposure_s;
        Expected::new(sensor, s, exposure_s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::camera::Weighting;

    #[test]
    fn signal_electrons_follow_the_photon_count_by_hand() {
        // f = 50 mm, N = 2.8: D = 17.857 mm; 10 µm pixels: G_pix ≈ (a/f)²·4 = 4e-8 sr.
        // Written out term by term, in another order than the library.
        let s = SensorPlan::example();
        let f = 0.05;
        let u = 0.5 * 10e-6 / f;
        let g = Weighting::Irradiance.centre_pixel_integral(u);
        let l = 100.0;
        let t = 1e-3;
        let photon_energy = 6.626_070_15e-34 * 299_792_458.0 / 550e-9; // J per photon
        let d = f / 2.8;
        let power = l * g * (std::f64::consts::PI * d * d / 4.0) * 0.9; // W
        let by_hand = power * t / photon_energy * 0.6;
        let e = Expected::from_radiance(&s, f, g, l, t);
        assert!(
            (e.signal_e / by_hand - 1.0).abs() < 1e-14,
            "{} vs {by_hand}",
            e.signal_e
        );
        assert_eq!(e.dark_e, 10.0 * t);
        let var = e.signal_e + e.dark_e + 25.0 + 4.0 / 12.0;
        assert!((e.noise_e / var.sqrt() - 1.0).abs() < 1e-15);
        assert!((e.snr - e.signal_e / var.sqrt()).abs() <= 1e-15 * e.snr);
    }

    #[test]
    fn dn_mean_is_the_issues_formula_where_the_adc_clips_before_the_well() {
        // Issue #13: dn_mean = min(bias + (S + D)/g, 2^bits − 1), saturated = S + D ≥ FW, the
        // electron count clipped at the full well. The code clips the electrons at FW before
        // the ADC; where bias + FW/g ≥ 2^bits − 1 (the example and both shipped cameras) the two
        // are the same number bit for bit at every signal. Where the well clips first they
        // differ above the well, and the code gives bias + FW/g.
        let lander = SensorPlan {
            full_well_e: 13500.0,
            gain_e_per_dn: 3.3,
            dark_current_e_s: 125.0,
            ..SensorPlan::example()
        };
        for sensor in [SensorPlan::example(), lander] {
            let fs = sensor.full_scale_dn();
            assert!(sensor.bias_dn as f64 + sensor.full_well_e / sensor.gain_e_per_dn >= fs);
            let mut s = 0.0;
            while s < 1e8 {
                let e = Expected::new(&sensor, s, 3e-4);
                let issue = (sensor.bias_dn as f64 + (s + e.dark_e) / sensor.gain_e_per_dn).min(fs);
                assert_eq!(e.dn_mean.to_bits(), issue.to_bits(), "S = {s}");
                assert_eq!(e.saturated, s + e.dark_e >= sensor.full_well_e, "S = {s}");
                s = s * 1.01 + 0.37;
            }
        }
        let well_first = SensorPlan {
            full_well_e: 4000.0,
            ..SensorPlan::example()
        };
        let e = Expected::new(&well_first, 6000.0, 0.0);
        let issue = (100.0 + 6000.0 / 2.0f64).min(4095.0);
        assert_eq!((e.dn_mean, issue), (100.0 + 4000.0 / 2.0, 3100.0));
        assert!(e.saturated);
    }

    #[test]
    fn saturation_and_full_scale_clip_the_mean() {
        let s = SensorPlan::example();
        let e = Expected::new(&s, 1e9, 1e-3);
        assert!(e.saturated);
        assert_eq!(e.dn_mean, 4095.0);
        let e = Expected::new(&s, 1000.0, 1e-3);
        assert!(!e.saturated);
        assert_eq!(e.dn_mean, 100.0 + (1000.0 + 0.01) / 2.0);
        // Full well below full scale: the well clips first.
        let small = SensorPlan {
            full_well_e: 4000.0,
            ..s
        };
        let e = Expected::new(&small, 1e9, 1e-3);
        assert_eq!(e.dn_mean, 100.0 + 2000.0);
        assert!(
            Expected::new(&small, 4000.0, 0.0).saturated,
            "S + D = FW is saturated"
        );
        assert!(!Expected::new(&small, 3999.5, 0.0).saturated);
    }
}
