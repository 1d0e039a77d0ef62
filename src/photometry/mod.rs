//! Photometry: from radiance to luminance. The light a grey surface reflects has the spectrum of
//! its source, so luminance = K·radiance with the source's luminous efficacy
//! K = 683 lm/W · ∫V(λ)·S(λ) dλ / ∫S(λ) dλ, where V is the CIE 1924 photopic luminous efficiency
//! function and S the source's spectral irradiance (or radiance).
//!
//! The tables are compiled in (`data/`, sources and checks in `data/SOURCES.md`) and parsed only
//! when a plan enables photometry. Integrals are trapezoid rules: the solar spectrum is
//! interpolated linearly onto V's 1 nm grid for ∫V·S, and ∫S runs over the whole table
//! (119.5 nm – 1 mm).

use serde::Serialize;

/// The maximum luminous efficacy, at 540 THz (555 nm): 1 cd = 1/683 W sr⁻¹ there [lm/W].
pub const KM_LM_PER_W: f64 = 683.0;

/// Temperature of the blackbody fallback: the Sun's effective temperature (IAU 2015 B3) \[K\].
pub const SUN_EFFECTIVE_TEMPERATURE_K: f64 = 5772.0;

const VLAMBDA_CSV: &str = include_str!("data/cie1924_photopic_vlambda.csv");
const SOLAR_AM0_CSV: &str = include_str!("data/solar_am0.csv");

/// The spectrum the light has.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Spectrum {
    /// ASTM E-490-00a air-mass-zero solar spectral irradiance (the shipped table).
    AstmE490,
    /// A 5772 K Planck blackbody: the documented fallback.
    #[serde(rename = "blackbody-5772k")]
    Blackbody5772K,
}

impl Spectrum {
    /// The configuration names, quoted and described, for error messages.
    pub const NAMES: &'static str = "\"astm-e490\" (ASTM E-490 AM0 solar spectrum, the default), \"blackbody-5772k\" (fallback)";

    /// The spectrum named `s` in the configuration (`"astm-e490"`, `"blackbody-5772k"`).
    pub fn parse(s: &str) -> Option<Spectrum> {
        match s {
            "astm-e490" => Some(Spectrum::AstmE490),
            "blackbody-5772k" => Some(Spectrum::Blackbody5772K),
            _ => None,
        }
    }

    /// The configuration name; [`Spectrum::parse`] inverts it.
    pub fn as_str(self) -> &'static str {
        match self {
            Spectrum::AstmE490 => "astm-e490",
            Spectrum::Blackbody5772K => "blackbody-5772k",
        }
    }

    /// One line naming the spectrum and the V(λ) curve, for reports.
    pub fn description(self) -> &'static str {
        match self {
            Spectrum::AstmE490 => "ASTM E-490-00a AM0 solar spectrum × CIE 1924 V(λ)",
            Spectrum::Blackbody5772K => "5772 K blackbody × CIE 1924 V(λ) (fallback)",
        }
    }

    /// K = 683 · ∫V·S / ∫S [lm/W].
    pub fn luminous_efficacy(self) -> Efficacy {
        match self {
            Spectrum::AstmE490 => solar_efficacy(),
            Spectrum::Blackbody5772K => blackbody_efficacy(SUN_EFFECTIVE_TEMPERATURE_K),
        }
    }
}

/// Photometry of a run: the efficacy that turns W into lm, and where it came from.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PhotometryPlan {
    /// The light's spectrum; None when the efficacy was given directly (a `uniform` emitter).
    pub spectrum: Option<Spectrum>,
    /// K [lm/W]: luminance [cd m⁻²] = K · radiance [W m⁻² sr⁻¹], illuminance \[lx\] = K ·
    /// irradiance [W m⁻²].
    pub luminous_efficacy_lm_w: f64,
}

impl PhotometryPlan {
    /// Parses the tables and integrates (done once, at plan time).
    pub fn for_spectrum(spectrum: Spectrum) -> PhotometryPlan {
        PhotometryPlan {
            spectrum: Some(spectrum),
            luminous_efficacy_lm_w: spectrum.luminous_efficacy().lm_per_w,
        }
    }

    /// Where the efficacy came from, for reports.
    pub fn description(&self) -> String {
        match self.spectrum {
            Some(s) => s.description().to_string(),
            None => "luminous efficacy given in the configuration".to_string(),
        }
    }
}

/// A luminous efficacy with the integrals it came from.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Efficacy {
    /// K [lm/W].
    pub lm_per_w: f64,
    /// ∫V·S dλ over 360–830 nm, in the table's units (W m⁻² for the solar table).
    pub v_weighted_integral: f64,
    /// ∫S dλ over the whole spectrum, same units.
    pub total_integral: f64,
}

/// A tabulated function of wavelength \[nm\].
#[derive(Debug, Clone)]
pub struct Table {
    /// Wavelengths, strictly increasing \[nm\].
    pub wavelength_nm: Vec<f64>,
    /// The function's value at each wavelength (≥ 0), in the table's units.
    pub value: Vec<f64>,
}

impl Table {
    /// Parse a two-column CSV with one header line; wavelengths strictly increasing, values ≥ 0.
    ///
    /// # Panics
    /// On a malformed table: the shipped tables are fixed data checked by the tests.
    fn parse(text: &str, what: &str) -> Table {
        let mut wavelength_nm = Vec::new();
        let mut value = Vec::new();
        for (i, line) in text.lines().enumerate().skip(1) {
            let mut cols = line.split(',');
            let mut num = || -> f64 {
                cols.next()
                    .and_then(|c| c.trim().parse().ok())
                    .unwrap_or_else(|| panic!("{what}: line {} is not two numbers", i + 1))
            };
            let (l, v) = (num(), num());
            assert!(
                wavelength_nm.last().is_none_or(|&p| l > p) && v >= 0.0,
                "{what}: line {} out of order or negative",
                i + 1
            );
            wavelength_nm.push(l);
            value.push(v);
        }
        Table {
            wavelength_nm,
            value,
        }
    }

    /// Linear interpolation; 0 outside the table.
    pub fn at(&self, l: f64) -> f64 {
        let w = &self.wavelength_nm;
        if w.is_empty() || l < w[0] || l > w[w.len() - 1] {
            return 0.0;
        }
        let j = w.partition_point(|&x| x <= l);
        if j == w.len() {
            return self.value[w.len() - 1];
        }
        let i = j - 1;
        let t = (l - w[i]) / (w[j] - w[i]);
        self.value[i] + t * (self.value[j] - self.value[i])
    }

    /// Trapezoid ∫ over the table's own grid.
    pub fn integral(&self) -> f64 {
        trapezoid(&self.wavelength_nm, |i| self.value[i])
    }
}

fn trapezoid(x: &[f64], f: impl Fn(usize) -> f64) -> f64 {
    (1..x.len())
        .map(|i| 0.5 * (x[i] - x[i - 1]) * (f(i) + f(i - 1)))
        .sum()
}

/// CIE 1924 photopic V(λ), 360–830 nm in 1 nm steps, V(555 nm) = 1.
pub fn vlambda() -> Table {
    Table::parse(VLAMBDA_CSV, "cie1924_photopic_vlambda.csv")
}

/// ASTM E-490-00a AM0 solar spectral irradiance at 1 AU [W m⁻² nm⁻¹].
pub fn solar_am0() -> Table {
    Table::parse(SOLAR_AM0_CSV, "solar_am0.csv")
}

/// ∫V·S dλ on V's grid with S given as a function of λ \[nm\].
fn v_weighted(v: &Table, s: impl Fn(f64) -> f64) -> f64 {
    trapezoid(&v.wavelength_nm, |i| v.value[i] * s(v.wavelength_nm[i]))
}

/// The luminous efficacy of sunlight from the shipped AM0 table.
pub fn solar_efficacy() -> Efficacy {
    let v = vlambda();
    let sun = solar_am0();
    let ve = v_weighted(&v, |l| sun.at(l));
    let total = sun.integral();
    Efficacy {
        lm_per_w: KM_LM_PER_W * ve / total,
        v_weighted_integral: ve,
        total_integral: total,
    }
}

/// Planck's spectral radiance B_λ(T) [W m⁻² sr⁻¹ nm⁻¹] at λ \[nm\] (exact SI h, c, k).
pub fn planck_w_m2_sr_nm(lambda_nm: f64, t_k: f64) -> f64 {
    const H: f64 = 6.626_070_15e-34;
    const C: f64 = 299_792_458.0;
    const K: f64 = 1.380_649e-23;
    let l = lambda_nm * 1e-9;
    let x = H * C / (l * K * t_k);
    2.0 * H * C * C / l.powi(5) / x.exp_m1() * 1e-9
}

/// ∫B_λ dλ = σT⁴/π [W m⁻² sr⁻¹], with σ = 2π⁵k⁴/(15h³c²) from the exact SI constants.
pub fn planck_total_w_m2_sr(t_k: f64) -> f64 {
    const H: f64 = 6.626_070_15e-34;
    const C: f64 = 299_792_458.0;
    const K: f64 = 1.380_649e-23;
    let pi = std::f64::consts::PI;
    let sigma = 2.0 * pi.powi(5) * K.powi(4) / (15.0 * H.powi(3) * C * C);
    sigma * t_k.powi(4) / pi
}

/// The luminous efficacy of a blackbody at `t_k`.
pub fn blackbody_efficacy(t_k: f64) -> Efficacy {
    let v = vlambda();
    let vb = v_weighted(&v, |l| planck_w_m2_sr_nm(l, t_k));
    let total = planck_total_w_m2_sr(t_k);
    Efficacy {
        lm_per_w: KM_LM_PER_W * vb / total,
        v_weighted_integral: vb,
        total_integral: total,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_shipped_tables_are_whole_and_v_peaks_at_555_nm() {
        // Row counts and spans as stated in data/SOURCES.md.
        let v = vlambda();
        assert_eq!(v.wavelength_nm.len(), 471);
        assert_eq!((v.wavelength_nm[0], v.wavelength_nm[470]), (360.0, 830.0));
        let imax = (0..471).max_by(|&a, &b| v.value[a].total_cmp(&v.value[b]));
        assert_eq!(imax.map(|i| v.wavelength_nm[i]), Some(555.0));
        assert_eq!(v.at(555.0), 1.0);
        // ∫V dλ, trapezoid: 106.856915 nm (SOURCES.md, independent Python)
        assert!((v.integral() - 106.856915).abs() < 5e-7, "{}", v.integral());
        let s = solar_am0();
        assert_eq!(s.wavelength_nm.len(), 1697);
        assert_eq!(s.wavelength_nm[0], 119.5);
        assert_eq!(s.wavelength_nm[1696], 1.0e6);
    }

    #[test]
    fn solar_integrals_and_efficacy_match_the_independent_values_in_sources_md() {
        // SOURCES.md (stdlib Python, same method A): ∫E = 1366.09 W/m² (NREL states 1366.1),
        // ∫V·E = 195.195 W/m², K = 97.591 lm/W, 683·∫V·E = 1.3332e5 lx.
        let k = solar_efficacy();
        assert!(
            (k.total_integral - 1366.09).abs() < 0.005,
            "{}",
            k.total_integral
        );
        assert!(
            (k.v_weighted_integral - 195.195).abs() < 0.0005,
            "{}",
            k.v_weighted_integral
        );
        assert!((k.lm_per_w - 97.591).abs() < 0.0005, "{}", k.lm_per_w);
        let lux = KM_LM_PER_W * k.v_weighted_integral;
        assert!((lux / 1.3332e5 - 1.0).abs() < 1e-4, "{lux}");
    }

    #[test]
    fn the_blackbody_fallback_gives_about_92_lm_per_w() {
        // ∫B_λ over 10 nm – 1 mm by the trapezoid rule on a fine log grid equals σT⁴/π: the
        // Planck function and the constants agree.
        let t = SUN_EFFECTIVE_TEMPERATURE_K;
        let n = 200_000;
        let (a, b): (f64, f64) = (10.0, 1.0e6);
        let x: Vec<f64> = (0..=n)
            .map(|i| (a.ln() + (b.ln() - a.ln()) * i as f64 / n as f64).exp())
            .collect();
        let num = trapezoid(&x, |i| planck_w_m2_sr_nm(x[i], t));
        assert!((num / planck_total_w_m2_sr(t) - 1.0).abs() < 1e-6);
        // SOURCES.md: 92.03 lm/W (independent Python); the brief expects 92–93.
        let k = blackbody_efficacy(t);
        assert!((k.lm_per_w - 92.03).abs() < 0.01, "{}", k.lm_per_w);
        assert_eq!(
            Spectrum::Blackbody5772K.luminous_efficacy(),
            blackbody_efficacy(5772.0)
        );
    }

    #[test]
    fn grey_reflected_sunlight_has_the_solar_efficacy() {
        // A grey Lambertian point lit by the AM0 spectrum scaled to E = 1361 W m⁻²: its spectral
        // radiance is L_λ = A/π·μ₀·E_λ·(1361/∫E), its luminance 683·∫V·L_λ dλ. That is K·L with
        // L = A/π·μ₀·1361 W m⁻² sr⁻¹ and K the solar efficacy: the same spectrum, rescaled.
        let (a, mu0, e) = (0.12, 0.8, 1361.0);
        let sun = solar_am0();
        let scale = e / sun.integral();
        let v = vlambda();
        let l_lambda = |l: f64| a / std::f64::consts::PI * mu0 * sun.at(l) * scale;
        let luminance = KM_LM_PER_W * v_weighted(&v, l_lambda);
        let radiance = a / std::f64::consts::PI * mu0 * e;
        let k = solar_efficacy().lm_per_w;
        assert!((luminance / (k * radiance) - 1.0).abs() < 1e-13);
        // the reflected spectrum integrates back to the radiance
        let back = trapezoid(&sun.wavelength_nm, |i| l_lambda(sun.wavelength_nm[i]));
        assert!((back / radiance - 1.0).abs() < 1e-13);
    }

    #[test]
    fn interpolation_is_linear_and_zero_outside() {
        let s = solar_am0();
        let (l0, l1) = (s.wavelength_nm[300], s.wavelength_nm[301]);
        let mid = s.at(0.5 * (l0 + l1));
        assert!((mid - 0.5 * (s.value[300] + s.value[301])).abs() < 1e-15);
        assert_eq!(s.at(100.0), 0.0);
        assert_eq!(s.at(2.0e6), 0.0);
        assert_eq!(s.at(1.0e6), s.value[1696]);
    }
}
