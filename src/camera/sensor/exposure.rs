//! Auto exposure, and the distances where the centre pixel saturates or sinks into the noise.

use super::{Exposure, SensorPlan};
use serde::Serialize;

/// The exposure of a frame whose centre pixel collects photo-electrons at `signal_rate_e_s`
/// [e⁻/s]: the fixed exposure, or t = target·FW/(rate + I_d) clamped to [t_min, t_max].
pub fn exposure_s(sensor: &SensorPlan, signal_rate_e_s: f64) -> f64 {
    match sensor.exposure {
        Exposure::Fixed { exposure_s } => exposure_s,
        Exposure::Auto {
            target,
            min_exposure_s,
            max_exposure_s,
        } => {
            let rate = signal_rate_e_s + sensor.dark_current_e_s;
            if rate <= 0.0 {
                return max_exposure_s;
            }
            (target * sensor.full_well_e / rate).clamp(min_exposure_s, max_exposure_s)
        }
    }
}

/// Photo-electrons S_k at which SNR = k: S/√(S + V) = k with V = D + σ_r² + g²/12, the
/// positive root of S² − k²S − k²V = 0, S_k = (k² + √(k⁴ + 4k²V))/2.
pub fn signal_for_snr(k: f64, floor_var_e2: f64) -> f64 {
    let k2 = k * k;
    0.5 * (k2 + (k2 * k2 + 4.0 * k2 * floor_var_e2).sqrt())
}

/// For S ∝ 1/d² (a uniform Moon in the falloff, fixed exposure), the distance where the signal
/// is `s_target`, from a reference (d_ref, S_ref): d = d_ref·√(S_ref/S_target).
pub fn inverse_square_distance(d_ref: f64, s_ref: f64, s_target: f64) -> f64 {
    d_ref * (s_ref / s_target).sqrt()
}

/// Where along a monotone curve x ↦ g(x) a condition changes: the x in [lo, hi] with
/// g(x) = 0 by bisection in ln x (g(lo) and g(hi) of opposite signs), to relative width
/// `rel_tol`. None without a sign change.
pub fn bisect_log<G: FnMut(f64) -> f64>(mut g: G, lo: f64, hi: f64, rel_tol: f64) -> Option<f64> {
    let (mut a, mut b) = (lo.ln(), hi.ln());
    let (ga, gb) = (g(lo), g(hi));
    if ga == 0.0 {
        return Some(lo);
    }
    if gb == 0.0 {
        return Some(hi);
    }
    if ga.signum() == gb.signum() || !ga.is_finite() || !gb.is_finite() {
        return None;
    }
    let sa = ga.signum();
    for _ in 0..200 {
        if b - a <= rel_tol {
            break;
        }
        let m = 0.5 * (a + b);
        let gm = g(m.exp());
        if gm == 0.0 {
            return Some(m.exp());
        }
        if gm.signum() == sa {
            a = m;
        } else {
            b = m;
        }
    }
    Some((0.5 * (a + b)).exp())
}

/// The distances that bound what the camera can record, for run.json.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Limits {
    /// Where S + D reaches the full well (receding: saturated closer than this) \[m\].
    pub saturation_distance_m: Option<f64>,
    /// Where SNR = 10 \[m\].
    pub snr10_distance_m: Option<f64>,
    /// Where SNR = 1 \[m\].
    pub snr1_distance_m: Option<f64>,
    /// "closed-form" (uniform falloff, fixed exposure) or "root-finding".
    pub method: &'static str,
}

/// Limits for a signal S(d) ∝ 1/d² beyond `falloff_start_m` (fixed exposure, uniform Moon):
/// closed forms from one reference point in the falloff. A distance that the closed form puts
/// inside the plateau or transition is not a falloff distance: it is returned as None and the
/// caller root-finds it ([`limits_by_root_finding`]).
pub fn limits_inverse_square(
    sensor: &SensorPlan,
    exposure_s: f64,
    d_ref: f64,
    s_ref: f64,
    falloff_start_m: f64,
) -> Limits {
    let dark = sensor.dark_current_e_s * exposure_s;
    let v = sensor.noise_floor_var_e2(dark);
    let in_falloff = |d: f64| if d >= falloff_start_m { Some(d) } else { None };
    let sat = sensor.full_well_e - dark;
    Limits {
        saturation_distance_m: if sat > 0.0 {
            in_falloff(inverse_square_distance(d_ref, s_ref, sat))
        } else {
            None
        },
        snr10_distance_m: in_falloff(inverse_square_distance(
            d_ref,
            s_ref,
            signal_for_snr(10.0, v),
        )),
        snr1_distance_m: in_falloff(inverse_square_distance(
            d_ref,
            s_ref,
            signal_for_snr(1.0, v),
        )),
        method: "closed-form",
    }
}

/// Limits by bisection in ln d over [d_lo, d_hi] of a closure d ↦ (S, D) (expected photo- and
/// dark electrons at distance d, with whatever exposure, PSF and blur the run uses), to 1e-12
/// relative in d. Assumes S + D and SNR fall monotonically with d.
pub fn limits_by_root_finding<F: FnMut(f64) -> (f64, f64)>(
    sensor: &SensorPlan,
    mut electrons_at: F,
    d_lo: f64,
    d_hi: f64,
) -> Limits {
    let fw = sensor.full_well_e;
    let snr = |d: f64, k: f64, e: &mut F| {
        let (s, dark) = e(d);
        s / (s + sensor.noise_floor_var_e2(dark)).sqrt() - k
    };
    let sat = bisect_log(
        |d| {
            let (s, dark) = electrons_at(d);
            s + dark - fw
        },
        d_lo,
        d_hi,
        1e-12,
    );
    let s10 = bisect_log(|d| snr(d, 10.0, &mut electrons_at), d_lo, d_hi, 1e-12);
    let s1 = bisect_log(|d| snr(d, 1.0, &mut electrons_at), d_lo, d_hi, 1e-12);
    Limits {
        saturation_distance_m: sat,
        snr10_distance_m: s10,
        snr1_distance_m: s1,
        method: "root-finding",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn snr_threshold_solves_its_quadratic() {
        for &(k, v) in &[(1.0, 25.0), (10.0, 25.34), (10.0, 0.0), (3.0, 1e6)] {
            let s = signal_for_snr(k, v);
            assert!((s / (s + v).sqrt() / k - 1.0).abs() < 1e-14);
        }
    }

    #[test]
    fn closed_form_and_root_finding_agree_in_the_falloff() {
        let sensor = SensorPlan::example();
        let t = 1e-3;
        let (d_ref, s_ref) = (1e8, 5e4);
        let closed = limits_inverse_square(&sensor, t, d_ref, s_ref, 1e7);
        let found = limits_by_root_finding(
            &sensor,
            |d| {
                (
                    s_ref * (d_ref / d) * (d_ref / d),
                    sensor.dark_current_e_s * t,
                )
            },
            1e7,
            1e12,
        );
        for (a, b) in [
            (closed.saturation_distance_m, found.saturation_distance_m),
            (closed.snr10_distance_m, found.snr10_distance_m),
            (closed.snr1_distance_m, found.snr1_distance_m),
        ] {
            let (a, b) = (a.unwrap(), b.unwrap());
            assert!((a / b - 1.0).abs() < 1e-12, "{a} vs {b}");
        }
    }

    #[test]
    fn auto_exposure_targets_the_well_and_clamps() {
        let sensor = SensorPlan {
            exposure: Exposure::Auto {
                target: 0.5,
                min_exposure_s: 1e-5,
                max_exposure_s: 0.1,
            },
            ..SensorPlan::example()
        };
        let t = exposure_s(&sensor, 1e6 - 10.0);
        assert!((t - 0.5 * 20000.0 / 1e6).abs() < 1e-18);
        assert_eq!(exposure_s(&sensor, 1e12), 1e-5);
        assert_eq!(exposure_s(&sensor, 1.0), 0.1);
    }
}
