//! The sunlit surface models against what is known independently of lunacam's code: the flat
//! Lommel–Seeliger disk at phase 0, the far-field disk-integrated phase functions in closed
//! form, lunar-Lambert's two limits, and the honesty of the quadrature's error estimates where
//! the terminator meets the limb (μ₀ = μ = 0).

use lunacam::camera::regime::{Regime, SphereView};
use lunacam::camera::{Rect, Weighting};
use lunacam::config::parse_plan;
use lunacam::integrate::footprint::Footprint;
use lunacam::integrate::gauss_kronrod::{integrate, Tolerance};
use lunacam::integrate::raycast::{grid_pixel_value, iterated_pixel_value};
use lunacam::pipeline::sequence::{run_frames, FrameRecord};
use lunacam::scene::surface::Surface;
use lunacam::scene::Sun;
use std::f64::consts::PI;
use std::path::Path;
use std::sync::atomic::AtomicBool;

const E: f64 = 1361.0;

fn sun(g: f64) -> glam::DVec3 {
    Sun {
        irradiance_w_m2: E,
        phase_angle_deg: g,
    }
    .direction()
}

/// The sunlit lecture scene (50 mm lens, 10 µm pixels, from 1 km above the surface to far
/// beyond the falloff) with the given surface lines.
fn sunlit_plan(surface: &str, phase_deg: f64, frames: u32) -> lunacam::config::Plan {
    let text = format!(
        r#"
name = "t"
[body]
radius_m = 1737.4e3
[surface]
{surface}
[sun]
irradiance_w_m2 = {E}
phase_angle_deg = {phase_deg}
[camera]
focal_length_m = 0.05
pixel_pitch_m = 1.0e-5
[trajectory]
kind = "linear"
start_distance_m = 1.7384e6
speed_m_s = 2400.0
[frames]
count = {frames}
start_s = 1.0
end_s = 1.0e9
"#
    );
    parse_plan(&text, Path::new("t.toml")).expect("valid plan")
}

fn frames_of(plan: &lunacam::config::Plan) -> Vec<FrameRecord> {
    let mut v = Vec::new();
    run_frames::<anyhow::Error>(plan, &AtomicBool::new(false), |r| {
        v.push(*r);
        Ok(())
    })
    .unwrap();
    v
}

/// Lambert's disk-integrated phase function relative to g = 0 (given).
fn phi_lambert(g: f64) -> f64 {
    (g.sin() + (PI - g) * g.cos()) / PI
}

/// Lommel–Seeliger's: 1 − sin(g/2)·tan(g/2)·ln cot(g/4) (derived in docs/photometry.md; the
/// same form as Fairbairn 2005, JRASC 99, 92, and Muinonen & Lumme 2015, A&A 584, A23).
fn phi_lommel_seeliger(g: f64) -> f64 {
    if g == 0.0 {
        return 1.0;
    }
    1.0 - (g / 2.0).sin() * (g / 2.0).tan() * (1.0 / (g / 4.0).tan()).ln()
}

/// The sphere's flux at phase g over E·R², per unit albedo: the geometric albedo factor times
/// the normalised phase function (lunar-Lambert mixes the two, weighted by its terms' p/A).
fn far_field_flux(name: &str, g: f64) -> f64 {
    let beta = (-g.to_degrees() / 60.0).exp();
    match name {
        "lambertian" => 2.0 / 3.0 * phi_lambert(g),
        "lommel-seeliger" => phi_lommel_seeliger(g) / 8.0,
        "lunar-lambert" => {
            beta * phi_lommel_seeliger(g) + 2.0 / 3.0 * (1.0 - beta) * phi_lambert(g)
        }
        _ => unreachable!(),
    }
}

/// The whole body's irradiance at the camera, as every frame computes it (the footprint
/// module's own test ties it to the quadrature of a square around the disk).
fn body(surface: &Surface, g: f64, d: f64, tol: f64) -> (f64, f64, bool) {
    let view = SphereView::new(1.0, d);
    let fp = Footprint {
        view,
        rect: Rect::centred(1e-3),
        weighting: Weighting::Irradiance,
        surface,
        sun: Some(sun(g)),
    };
    let e = fp.disk_integral(tol);
    (e.value, e.error, e.converged)
}

#[test]
fn far_field_disk_integrated_phase_functions_match_their_closed_forms() {
    // Body irradiance × d²/(E R²) at d = 1e7 R and 2e7 R, Richardson-extrapolated to d → ∞:
    // the finite-distance correction is O(R/d) (seen in the raw values: 1e-7 … 1.5e-5), the
    // extrapolation leaves O((R/d)²). Measured: ≤ 6e-14 relative up to g = 150°, 8e-13 at
    // 170° (where the first-order term is 30× larger); held to 1e-12 and 5e-12. This passes
    // through the terminator–limb point for every g ≠ 0, where Lommel–Seeliger's μ₀/(μ₀+μ) is
    // 0/0.
    let (d1, d2) = (1e7, 2e7);
    for name in Surface::SUNLIT_NAMES {
        for &g_deg in &[0.0, 10.0, 30.0, 60.0, 90.0, 120.0, 150.0, 170.0] {
            let s = Surface::sunlit(name, 1.0, E, g_deg).unwrap();
            let (b1, e1, c1) = body(&s, g_deg, d1, 1e-13);
            let (b2, e2, c2) = body(&s, g_deg, d2, 1e-13);
            assert!(c1 && c2, "{name} g={g_deg}: not converged");
            let f1 = b1 * d1 * d1 / E;
            let f2 = b2 * d2 * d2 / E;
            let extrapolated = 2.0 * f2 - f1;
            let expected = far_field_flux(name, g_deg.to_radians());
            let rel = (extrapolated / expected - 1.0).abs();
            let allowed = if g_deg > 160.0 { 5e-12 } else { 1e-12 };
            assert!(
                rel <= allowed,
                "{name} g={g_deg}: {extrapolated:.15e} vs closed form {expected:.15e} ({rel:.1e})"
            );
            // the raw value's error estimates are far below the comparison
            assert!(e1 <= 1e-12 * b1 && e2 <= 1e-12 * b2, "{name} g={g_deg}");
        }
    }
}

#[test]
fn lambert_centre_pixel_at_half_phase_tends_to_one_over_pi_of_full_phase() {
    // PHYSICS.md: value(90°)/value(0°) → 1/π as d → ∞ (the pixel holds the whole sphere).
    let u = 1e-4;
    let view = SphereView::new(1.0, 1e7);
    let lam = Surface::sunlit("lambertian", 0.12, E, 0.0).unwrap();
    let px = |g| {
        Footprint {
            view,
            rect: Rect::centred(u),
            weighting: Weighting::Irradiance,
            surface: &lam,
            sun: Some(sun(g)),
        }
        .pixel_value(1e-12)
        .value
    };
    let ratio = px(90.0) / px(0.0);
    assert!((ratio * PI - 1.0).abs() < 3e-7, "{ratio} vs 1/π");
}

/// The mean over the pixel [−u, u]² (irradiance weighting) of the local Lommel–Seeliger excess
/// at phase 0, δ = L/L₀ − 1 = tan(ψ − θ/2)·tan(θ/2): θ the ray's angle from the axis, ψ the
/// emission angle at its hit point (sin ψ = sin θ / sin α). Nested adaptive quadrature in the
/// image-plane coordinates: no ray casting, no reflectance law, no polar footprint geometry.
fn lommel_seeliger_parallax(view: &SphereView, u: f64) -> f64 {
    let tol = Tolerance {
        rel: 1e-13,
        abs: 0.0,
        max_panels: 200,
    };
    let delta = |x: f64, y: f64| {
        let r2 = x * x + y * y;
        let theta = r2.sqrt().atan();
        let s = (theta.sin() / view.sin_alpha).min(1.0);
        let psi = s.asin();
        let w = 1.0 / ((1.0 + r2) * (1.0 + r2));
        w * (psi - 0.5 * theta).tan() * (0.5 * theta).tan()
    };
    let quadrant = integrate(
        |x| integrate(|y| delta(x, y), &[0.0, u], tol).value,
        &[0.0, u],
        tol,
    )
    .value;
    4.0 * quadrant / Weighting::Irradiance.centre_pixel_integral(u)
}

#[test]
fn lommel_seeliger_plateau_at_phase_0_is_flat_but_for_a_parallax_term() {
    // With the sun exactly behind a camera at infinity μ₀ = μ and L = A E/(8π) everywhere: a
    // flat disk. At a finite distance the sun direction (from the body's centre) and the view
    // direction differ by the ray's angle θ, so μ₀ ≥ μ and each point is brighter by
    // δ = tan(ψ − θ/2)·tan(θ/2) ≥ 0; over the pixel ⟨δ⟩ ≈ u²(2/sin α − 1)/6, i.e. 1.7e-9 one km
    // above the surface and ~1e-5 at the end of the plateau for this camera. The run's plateau
    // must equal A E/(8π)·(1 + ⟨δ⟩) to 1e-10, and the Lambertian plateau must droop instead.
    let plan = sunlit_plan("model = \"lommel-seeliger\"\nalbedo = 0.96", 0.0, 200);
    let l0 = 0.96 * E / (8.0 * PI);
    let u = plan.camera.half_pitch();
    let mut checked = 0;
    let mut worst: f64 = 0.0;
    for r in frames_of(&plan)
        .iter()
        .filter(|r| r.regime == Regime::Plateau)
    {
        let view = SphereView::new(plan.radius_m, r.distance_m);
        let delta = lommel_seeliger_parallax(&view, u);
        let v = r.pixel.value / l0;
        assert!(
            v >= 1.0 - 1e-12,
            "d={}: {v} below the flat value",
            r.distance_m
        );
        let dev = (v - (1.0 + delta)).abs();
        worst = worst.max(dev);
        assert!(
            dev <= 1e-10,
            "d={}: pixel/L₀ − 1 = {:.6e}, parallax {delta:.6e}",
            r.distance_m,
            v - 1.0
        );
        // leading order, where the footprint is small against the disk
        let psi_max = (std::f64::consts::SQRT_2 * u / view.sin_alpha).asin();
        if psi_max < 0.05 {
            let lead = u * u * (2.0 / view.sin_alpha - 1.0) / 6.0;
            assert!((delta / lead - 1.0).abs() < 0.01, "{delta} vs {lead}");
        }
        checked += 1;
    }
    assert!(checked > 100, "{checked} plateau frames");
    eprintln!(
        "Lommel–Seeliger plateau: {checked} frames equal A·E/(8π)·(1 + parallax) to {worst:.1e}"
    );

    // The Lambertian plateau of the same run droops toward 2/3 (the disk-averaged value).
    let lam = sunlit_plan("model = \"lambertian\"\nalbedo = 0.12", 0.0, 200);
    let plateau: Vec<f64> = frames_of(&lam)
        .iter()
        .filter(|r| r.regime == Regime::Plateau)
        .map(|r| r.pixel.value)
        .collect();
    let droop = plateau[plateau.len() - 1] / plateau[0];
    assert!(droop < 0.85, "Lambertian plateau ratio {droop}");
}

#[test]
fn lunar_lambert_reduces_to_lambert_at_beta_0_and_to_lommel_seeliger_at_beta_1() {
    // Pixel values and whole-body irradiance over every regime and several phases. β = 1 is
    // Lommel–Seeliger with 8 times the albedo (McEwen's normalisation: p = A, not A/8).
    let a = 0.1;
    for &g in &[0.0, 45.0, 90.0, 135.0] {
        let lam = Surface::sunlit("lambertian", a, E, g).unwrap();
        let ls = Surface::sunlit("lommel-seeliger", 8.0 * a, E, g).unwrap();
        for (beta, twin) in [(0.0, lam), (1.0, ls)] {
            let ll = Surface::LunarLambert {
                albedo: a,
                irradiance_w_m2: E,
                beta,
            };
            for &k in &[50.0, 1.3, 0.5] {
                let u = 1e-4;
                let rho: f64 = k * u;
                let view = SphereView::new(1.0, (1.0 + 1.0 / (rho * rho)).sqrt());
                let px = |s: &Surface| {
                    Footprint {
                        view,
                        rect: Rect::centred(u),
                        weighting: Weighting::Irradiance,
                        surface: s,
                        sun: Some(sun(g)),
                    }
                    .pixel_value(1e-11)
                    .value
                };
                let (p_ll, p_twin) = (px(&ll), px(&twin));
                assert!(
                    (p_ll - p_twin).abs() <= 1e-13 * p_twin.abs().max(1e-300),
                    "g={g} β={beta} k={k}: {p_ll} vs {p_twin}"
                );
                let d = 1.0 / view.sin_alpha;
                let (b_ll, _, _) = body(&ll, g, d, 1e-11);
                let (b_twin, _, _) = body(&twin, g, d, 1e-11);
                assert!(
                    (b_ll - b_twin).abs() <= 1e-13 * b_twin,
                    "g={g} β={beta}: body {b_ll} vs {b_twin}"
                );
            }
        }
    }
}

#[test]
fn error_estimates_are_honest_where_the_terminator_meets_the_limb() {
    // Lommel–Seeliger's μ₀/(μ₀+μ) is 0/0 where the terminator meets the limb. For pixels that
    // hold that point (transition and falloff at g ≠ 0) and for the whole disk: the value at a
    // loose tolerance must lie within its own error estimate of a tight one, and both must
    // agree with brute-force ray casting (600² rays over the pixel: the limb and terminator
    // steps limit it to ~3e-4 of the scale, more when the disk spans fewer rays, k < 1) and
    // the iterated Gauss–Legendre reference.
    for name in ["lommel-seeliger", "lunar-lambert"] {
        for &g in &[30.0, 90.0, 150.0] {
            let s = Surface::sunlit(name, 0.5, E, g).unwrap();
            // u = 0.3: a wide pixel, where the three weightings differ by ~10 %
            for &(u, k) in &[
                (1e-3, 1.25),
                (1e-3, 0.6),
                (1e-3, 0.2),
                (0.3, 1.25),
                (0.3, 0.6),
            ] {
                let rho: f64 = k * u;
                let view = SphereView::new(1.0, (1.0 + 1.0 / (rho * rho)).sqrt());
                for w in Weighting::ALL {
                    let fp = Footprint {
                        view,
                        rect: Rect::centred(u),
                        weighting: w,
                        surface: &s,
                        sun: Some(sun(g)),
                    };
                    let loose = fp.pixel_value(1e-6);
                    let tight = fp.pixel_value(1e-13);
                    assert!(
                        loose.converged && tight.converged,
                        "{name} g={g} k={k} {w:?}"
                    );
                    let diff = (loose.value - tight.value).abs();
                    assert!(
                        diff <= loose.error.max(1e-15 * tight.value),
                        "{name} g={g} k={k} {w:?}: |{} − {}| = {diff:.2e} > estimate {:.2e}",
                        loose.value,
                        tight.value,
                        loose.error
                    );
                    let scale = s.max_radiance() * lunacam::integrate::exact::coverage(w, u, &view);
                    let grid = grid_pixel_value(&view, &fp.rect, w, &s, fp.sun, 600);
                    assert!(
                        (grid - tight.value).abs() <= 3e-4 * scale / k.min(1.0),
                        "{name} g={g} k={k} {w:?}: adaptive {} vs grid {grid}",
                        tight.value
                    );
                    let (gl, gl_half) =
                        (iterated_pixel_value(&fp, 64), iterated_pixel_value(&fp, 32));
                    assert!(
                        (gl - tight.value).abs() <= 4.0 * (gl - gl_half).abs() + 1e-9 * scale,
                        "{name} g={g} k={k} {w:?}: adaptive {} vs iterated {gl} (n/2: {gl_half})",
                        tight.value
                    );
                }
                let d = 1.0 / view.sin_alpha;
                let (lo, lo_err, c1) = body(&s, g, d, 1e-6);
                let (hi, _, c2) = body(&s, g, d, 1e-13);
                assert!(c1 && c2);
                assert!(
                    (lo - hi).abs() <= lo_err.max(1e-15 * hi),
                    "{name} g={g} k={k}: body {lo} vs {hi} (estimate {lo_err:.1e})"
                );
            }
        }
    }
}
