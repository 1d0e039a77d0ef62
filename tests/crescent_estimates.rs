//! The Lommel–Seeliger whole disk's error estimates bound the true error, both the product's
//! (`Footprint::disk_integral`) and the body-irradiance check's reference
//! (`pipeline::check::reference::body_irradiance`), where they did not (bugs A and B):
//!
//! - A thin lit crescent (g = 150°…178°, the terminator just inside the limb): the value goes
//!   as the crescent's width w to the 5/2, so an ε of the sun's direction or of the angular
//!   radius (their f64 rounding) moves it by ~5ε/(2w) relative, 1e-14…1e-10, while every
//!   quadrature rule agrees to 1e-16; both estimates now carry that term.
//! - g = 90°, where the terminator is the line x = 0 and meets the limb at (0, ±ρ): the
//!   reference's 20- and 30-node rules agreed to 3e-13 while both were 4e-13 off (the layer
//!   of μ₀/(μ₀ + μ) at the limb, as wide as μ₀ and so ∝ |x| next to that corner, was not
//!   graded); the reference now grades toward the corner and into the layer.
//!
//! The references are the whole disk's irradiance ∫ L cos θ dω for the f64 inputs exactly
//! (R = 1737.4e3 m, the f64 distance d, the phase g in degrees; albedo 0.12, E = 1361 W m⁻²,
//! L = (0.12·1361/(4π))·μ₀/(μ₀ + μ)), computed with mpmath at 30 and 40 digits (the same to 22) by nested
//! tanh-sinh quadrature over the visible cap in colatitude t about the sub-camera point and
//! azimuth p, the t range split at the terminator's tangency tan t = |cos g/sin g| (the
//! script /work/bugs/ls_disk2.py of the bug report, with D = d/R formed from the f64 d;
//! stable from 20 to 35 digits), and printed to 22 digits.

use lunacam::camera::regime::SphereView;
use lunacam::camera::{Rect, Weighting};
use lunacam::integrate::footprint::Footprint;
use lunacam::pipeline::check::reference::body_irradiance;
use lunacam::scene::{Sun, Surface};

const R: f64 = 1737.4e3;

/// (phase [°], distance [m], mpmath's whole-disk irradiance [W m⁻²], whether the product's
/// estimate must also meet the tolerance 1e-12 there).
#[allow(clippy::excessive_precision)] // mpmath's digits, kept as printed
const CASES: [(f64, f64, f64, bool); 7] = [
    // bug A: frame 16 of ph_150_plateau (true error 3.4e-19, estimate was 4.7e-20)
    (150.0, 3549625.831675607, 1.931951324531367263607e-5, true),
    // frame 15 there: the crescent 1.2e-3 rad wide (sensitivity 2e3 per radian)
    (150.0, 3481734.151937181, 5.540125188550449034882e-8, true),
    (160.0, 5212200.0, 5.249240648133755590621e-6, true),
    (170.0, 10305446.472536162, 4.245680555844614975565e-7, true),
    // 2e-4 rad wide: the estimate was 21× too small (now 5.6e-13 relative)
    (175.0, 19994232.681205884, 9.27596009618469601189e-11, true),
    // 3e-6 rad: ill-conditioned beyond the tolerance (1.9e-12 relative true error)
    (178.0, 49787931.17883221, 4.853987270470051143516e-16, false),
    // bug B: frame 48 of ph_90_plateau (the reference was 4.3e-13 off, its estimate 3.3e-13)
    (90.0, 6585148.546857985, 0.4809556425038487264082, true),
];

fn sun(g: f64) -> glam::DVec3 {
    Sun {
        irradiance_w_m2: 1361.0,
        phase_angle_deg: g,
    }
    .direction()
}

#[test]
fn the_whole_disk_estimate_bounds_the_true_error_of_a_thin_crescent() {
    for (g, d, want, within_tolerance) in CASES {
        let surface = Surface::sunlit("lommel-seeliger", 0.12, 1361.0, g).unwrap();
        let fp = Footprint {
            view: SphereView::new(R, d),
            rect: Rect::centred(1e-2),
            weighting: Weighting::Irradiance,
            surface: &surface,
            sun: Some(sun(g)),
        };
        let e = fp.disk_integral(1e-12);
        let err = (e.value - want).abs();
        assert!(
            err <= e.error,
            "g={g} d={d}: true error {err:e} > estimate {:e} (value {:e})",
            e.error,
            e.value
        );
        if within_tolerance {
            assert!(
                e.converged && e.error <= 1e-12 * e.value,
                "g={g} d={d}: estimate {:e} relative, converged {}",
                e.error / e.value,
                e.converged
            );
        } else {
            // the geometry's rounding alone exceeds the tolerance: not reported as met
            assert!(
                !e.converged,
                "g={g} d={d}: {:e} relative",
                e.error / e.value
            );
        }
    }
}

#[test]
fn the_body_references_estimate_bounds_its_true_error() {
    for (g, d, want, within_tolerance) in CASES {
        let surface = Surface::sunlit("lommel-seeliger", 0.12, 1361.0, g).unwrap();
        let r = body_irradiance(SphereView::new(R, d), &surface, Some(sun(g)));
        let err = (r.value - want).abs();
        assert!(
            err <= r.error,
            "g={g} d={d}: true error {err:e} > estimate {:e} (value {:e})",
            r.error,
            r.value
        );
        if within_tolerance && g == 90.0 {
            // far below the 1e-11 bias the body-irradiance check is to catch
            assert!(r.error <= 1e-14 * want, "g={g} d={d}: {:e}", r.error / want);
        }
    }
}
