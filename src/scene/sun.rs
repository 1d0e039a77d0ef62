//! The sun at infinity: its irradiance and its direction for a phase angle.

use glam::DVec3;
use serde::Serialize;

/// The sun at infinity. Its direction from the body, in the camera frame (+z points from the
/// body's centre to the camera), is s = (sin g, 0, cos g) for phase angle g.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Sun {
    /// The Sun's irradiance at the body, on a surface facing it [W m⁻²].
    pub irradiance_w_m2: f64,
    /// Phase angle g, Sun–body–camera [°]; 0 is full phase.
    pub phase_angle_deg: f64,
}

impl Sun {
    /// Unit vector toward the sun. At g = 180° the z component is exactly −1 and x exactly 0
    /// (degrees are reduced before the trigonometry, so 90° gives z = 0 exactly).
    ///
    /// The angle is reduced in degrees to the nearest of 0°, 90°, 180° before the conversion
    /// to radians (g − 90° and 180° − g are exact in f64 there): converting g itself rounds it
    /// to an absolute 2e-16 near π, a relative error 1e-11 in sin g = sin(180° − g) at
    /// g = 179.999°, where the lit crescent scales as (180° − g)³ (stress group "phase"); and
    /// likewise for cos g near 90°.
    pub fn direction(&self) -> DVec3 {
        let g = self.phase_angle_deg;
        let (s, c) = if g == 90.0 {
            (1.0, 0.0)
        } else if g == 180.0 {
            (0.0, -1.0)
        } else if (135.0..=180.0).contains(&g) {
            let (s, c) = (180.0 - g).to_radians().sin_cos();
            (s, -c)
        } else if (45.0..135.0).contains(&g) {
            // δ = g − 90° is exact (Sterbenz): cos g = −sin δ keeps its digits near 90°
            let (s, c) = (g - 90.0).to_radians().sin_cos();
            (c, -s)
        } else {
            g.to_radians().sin_cos()
        };
        DVec3::new(s, 0.0, c)
    }
}

/// The sun direction `s` turned away from the camera (+z) by h·(a + |s⊥ s_z|) rad, a its angle
/// from the nearest of 0°, 90°, 180° (from which [`Sun::direction`] computes it) and
/// |s⊥ s_z| the rounding of its components: the step of the estimates' one-sided
/// differences for the rounding of the sun's direction (`footprint_fixed`, the check's
/// reference).
pub fn turned_by_rounding(s: DVec3, h: f64) -> DVec3 {
    use std::f64::consts::{FRAC_PI_2, PI};
    let perp = s.x.hypot(s.y);
    let g = perp.atan2(s.z);
    let a = g.min((g - FRAC_PI_2).abs()).min(PI - g);
    let (st, ct) = (h * (a + perp * s.z.abs())).sin_cos();
    let e_perp = if perp > 0.0 {
        DVec3::new(s.x / perp, s.y / perp, 0.0)
    } else {
        DVec3::X
    };
    e_perp * (perp * ct + s.z * st) + DVec3::Z * (s.z * ct - perp * st)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::numeric::dd::DD;

    #[test]
    fn the_sun_direction_near_opposition_keeps_its_relative_digits() {
        // Regression (stress group "phase", g = 179.999°): g.to_radians() near π rounds to
        // 2e-16 absolute, 1e-11 relative in sin g = sin(180° − g); the crescent's value goes
        // as (180° − g)³. Reference: sin((180 − g)·π/180) in double-double.
        for g in [179.999, 179.9999999, 135.0] {
            let s = Sun {
                irradiance_w_m2: 1.0,
                phase_angle_deg: g,
            }
            .direction();
            let eps = (DD::from_f64(180.0) - DD::from_f64(g)) * DD::PI / 180.0;
            let (se, ce) = eps.sin_cos();
            assert!((s.x / se.to_f64() - 1.0).abs() < 4e-16, "g={g}: {}", s.x);
            assert!((s.z / -ce.to_f64() - 1.0).abs() < 4e-16, "g={g}: {}", s.z);
        }
        // and cos g near 90°: −sin(g − 90°)
        for g in [90.000001, 89.9999999] {
            let s = Sun {
                irradiance_w_m2: 1.0,
                phase_angle_deg: g,
            }
            .direction();
            let d = (DD::from_f64(g) - DD::from_f64(90.0)) * DD::PI / 180.0;
            let want = -d.sin_cos().0.to_f64();
            assert!((s.z / want - 1.0).abs() < 4e-16, "g={g}: {}", s.z);
        }
    }
}
