//! The fixed-rule footprint path (`Footprint::pixel_value`, `Footprint::disk_integral`: the
//! Gauss–Legendre ladder of `integrate::footprint_fixed`) against the nested adaptive
//! Gauss–Kronrod path it replaced (`Footprint::integral`), across the weightings, the sunlit
//! laws, phase 0–180°, d/R from 1 + 1e-9 to 1e12 and pixels from 1e-9 rad to ~27° half-width.
//!
//! For every case: (1) the new value agrees with the adaptive one at the same tolerance 1e-12
//! within the two error estimates and within 1e-12 relative; (2) against the adaptive value at
//! 1e-14 (the truth here), the new error estimate covers the new value's true error.

use lunacam::camera::regime::SphereView;
use lunacam::camera::{Rect, Weighting};
use lunacam::integrate::footprint::Footprint;
use lunacam::scene::surface::Surface;
use lunacam::scene::Sun;

const TOL: f64 = 1e-12;

fn sun(g: f64) -> glam::DVec3 {
    Sun {
        irradiance_w_m2: 1361.0,
        phase_angle_deg: g,
    }
    .direction()
}

/// d/R at which the disk's image radius ρ is k times the pixel half-width u (f = 1).
fn distance_at(k: f64, u: f64) -> f64 {
    let rho = k * u;
    (1.0 + 1.0 / (rho * rho)).sqrt()
}

/// The centred pixel of half-width u with the disk at ρ = k·u, irradiance weighting.
fn transition_footprint(surface: &Surface, g: f64, k: f64, u: f64) -> Footprint<'_> {
    Footprint {
        view: SphereView::new(1.0, distance_at(k, u)),
        rect: Rect::centred(u),
        weighting: Weighting::Irradiance,
        surface,
        sun: Some(sun(g)),
    }
}

/// (d/R, u = a/f) pairs: every regime, near the surface and far away, tiny and huge pixels.
fn geometries() -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    for &u in &[1e-9, 1e-4, 1e-2, 0.5] {
        // ρ/u = k: deep plateau, plateau edge, transition, falloff edge, deep falloff
        for &k in &[50.0, 1.5, 1.3, 1.05, 0.9, 0.2] {
            out.push((distance_at(k, u), u));
        }
    }
    // near the surface and very far
    out.push((1.0 + 1e-9, 1e-9));
    out.push((1.0 + 1e-9, 1e-2));
    out.push((1.0 + 1e-6, 0.5));
    out.push((1e12, 1e-9));
    out.push((1e8, 1e-4));
    out
}

/// Worst |new − adaptive(1e-12)|/|value| and worst (true error)/(estimate) over the cases.
fn compare(surface_of: &dyn Fn(f64) -> Surface, phases: &[f64], weightings: &[Weighting]) {
    let (mut worst_rel, mut worst_ratio) = (0.0f64, 0.0f64);
    for &w in weightings {
        for &g in phases {
            let surface = surface_of(g);
            for (d, u) in geometries() {
                let fp = Footprint {
                    view: SphereView::new(1.0, d),
                    rect: Rect::centred(u),
                    weighting: w,
                    surface: &surface,
                    sun: Some(sun(g)),
                };
                let case = format!("{} {w:?} g={g} d={d:e} u={u:e}", surface.name());
                let new = fp.pixel_value(TOL);
                assert!(new.converged, "{case}: not converged");
                // the adaptive path as a pixel value: ∫ L W dA / ∫ W dA
                let norm = w.rect_integral(&fp.rect);
                let old = fp.integral(TOL);
                let truth = fp.integral(1e-14);
                let (old_v, old_e) = (old.value / norm, old.error / norm);
                let truth_v = truth.value / norm;
                let scale = new.value.abs().max(old_v.abs());
                if scale == 0.0 {
                    assert_eq!(new.value, 0.0, "{case}");
                    continue;
                }
                let floor = 8.0 * f64::EPSILON * scale;
                let diff = (new.value - old_v).abs();
                assert!(
                    diff <= new.error.max(old_e) + floor,
                    "{case}: |new − old| = {diff:e} > estimates {:e}, {old_e:e}",
                    new.error
                );
                assert!(
                    diff <= TOL * scale + floor,
                    "{case}: new {:e} vs old {old_v:e}: {:e} relative",
                    new.value,
                    diff / scale
                );
                // the truth's own error (its estimate) is allowed on top
                let true_err = (new.value - truth_v).abs();
                let allowed = new.error + truth.error / norm + floor;
                assert!(
                    true_err <= allowed,
                    "{case}: true error {true_err:e} > estimate {:e}",
                    new.error
                );
                worst_rel = worst_rel.max(diff / scale);
                worst_ratio = worst_ratio.max(true_err / allowed);
            }
        }
    }
    println!("worst |new − old|/value {worst_rel:.2e}; worst true error / (estimate + reference error + 8ε) {worst_ratio:.2e}");
}

/// The centred pixel of `fp` by `pixel_value` against the adaptive path at 1e-14: within 1e-12
/// relative and within the error estimate (the reference's own error allowed on top). Returns
/// the relative error.
fn pixel_matches_the_truth(fp: &Footprint, case: &str) -> f64 {
    let norm = fp.weighting.rect_integral(&fp.rect);
    let new = fp.pixel_value(TOL);
    let truth = fp.integral(1e-14);
    let tv = truth.value / norm;
    assert!(new.converged, "{case}");
    let err = (new.value - tv).abs();
    let floor = 8.0 * f64::EPSILON * tv.abs();
    assert!(err <= TOL * tv.abs() + floor, "{case}: {err:e}");
    assert!(
        err <= new.error + truth.error / norm + floor,
        "{case}: true error {err:e} > estimate {:e}",
        new.error
    );
    err / tv.abs().max(1e-300)
}

/// The whole disk of `fp` by `disk_integral` against the adaptive integral over a square
/// around the disk at 1e-14, as [`pixel_matches_the_truth`].
fn disk_matches_the_truth(fp: &Footprint, case: &str) -> f64 {
    let disk = fp.disk_integral(TOL);
    let dt = Footprint {
        rect: Rect::centred(2.0 * fp.view.tan_alpha),
        weighting: Weighting::Irradiance,
        ..*fp
    }
    .integral(1e-14);
    let err = (disk.value - dt.value).abs();
    let floor = 8.0 * f64::EPSILON * dt.value.abs();
    assert!(err <= TOL * dt.value.abs() + floor, "{case} disk: {err:e}");
    assert!(
        err <= disk.error + dt.error + floor,
        "{case} disk: true error {err:e} > estimate {:e}",
        disk.error
    );
    err / dt.value.abs().max(1e-300)
}

#[test]
fn lambert_fixed_rules_match_the_adaptive_path() {
    let lambert = |_g: f64| Surface::Lambertian {
        albedo: 0.12,
        irradiance_w_m2: 1361.0,
    };
    compare(
        &lambert,
        &[0.0, 30.0, 60.0, 90.0, 120.0, 150.0, 179.999, 180.0],
        &Weighting::ALL,
    );
}

#[test]
fn lommel_seeliger_and_lunar_lambert_fixed_rules_match_the_adaptive_path() {
    for name in ["lommel-seeliger", "lunar-lambert"] {
        let law = |g: f64| Surface::sunlit(name, 0.12, 1361.0, g).unwrap();
        compare(&law, &[0.0, 30.0, 90.0, 150.0], &[Weighting::Irradiance]);
    }
}

#[test]
fn whole_disk_fixed_rules_match_the_adaptive_path() {
    // disk_integral (fixed rules) against the adaptive integral over a square around the disk
    // at 1e-14: the error estimate covers the truth, and the value is within 1e-12.
    for name in Surface::SUNLIT_NAMES {
        for &g in &[0.0, 30.0, 90.0, 150.0, 179.999] {
            let surface = Surface::sunlit(name, 0.12, 1361.0, g).unwrap();
            for &d in &[1.0 + 1e-9, 1.001, 3.0, 85.0, 1e4, 1e12] {
                let view = SphereView::new(1.0, d);
                let fp = Footprint {
                    view,
                    rect: Rect::centred(1e-3),
                    weighting: Weighting::FilmArea,
                    surface: &surface,
                    sun: Some(sun(g)),
                };
                let new = fp.disk_integral(TOL);
                let truth = Footprint {
                    rect: Rect::centred(2.0 * view.tan_alpha),
                    weighting: Weighting::Irradiance,
                    ..fp
                }
                .integral(1e-14);
                let case = format!("{name} g={g} d={d:e}");
                assert!(new.converged, "{case}");
                let err = (new.value - truth.value).abs();
                let floor = 8.0 * f64::EPSILON * truth.value.abs();
                assert!(
                    err <= new.error + truth.error + floor,
                    "{case}: true error {err:e} > estimate {:e}",
                    new.error
                );
                assert!(err <= TOL * truth.value.abs() + floor, "{case}: {err:e}");
            }
        }
    }
}

#[test]
fn lambert_closed_form_radial_integral_matches_the_adaptive_path_across_the_transition() {
    // The closed-form radial integral (integrate::footprint_lambert: Lambert, irradiance
    // weighting, centred pixel and whole disk) on a dense sweep of the transition window and
    // its neighbours, phases 0–90° (its domain: s_z ≥ 0) and just beyond (where it hands
    // over), against the adaptive path at 1e-14: the value within 1e-12 relative and the
    // error estimate covering the true error.
    let surface = Surface::Lambertian {
        albedo: 0.12,
        irradiance_w_m2: 1361.0,
    };
    let mut worst = (0.0f64, 0.0f64);
    for &u in &[1e-4, 1e-2, 0.1] {
        for &g in &[0.0, 0.3, 30.0, 60.0, 84.0, 84.3, 89.999, 90.0, 95.0] {
            for i in 0..=10 {
                // ρ/u from 0.95 (falloff) through the transition (1 … √2) to 1.6 (plateau)
                let k = 0.95 + (1.6 - 0.95) * i as f64 / 10.0;
                let fp = transition_footprint(&surface, g, k, u);
                let case = format!("g={g} u={u:e} ρ/u={k}");
                worst.0 = worst.0.max(pixel_matches_the_truth(&fp, &case));
                worst.1 = worst.1.max(disk_matches_the_truth(&fp, &case));
            }
        }
    }
    println!(
        "worst relative error: pixel {:.2e}, disk {:.2e}",
        worst.0, worst.1
    );
}

#[test]
fn ratio_law_azimuth_closed_form_matches_the_adaptive_path_across_the_transition() {
    // The azimuth integral in closed form (integrate::footprint_arcs: Lommel–Seeliger and
    // lunar-Lambert, irradiance weighting, centred pixel and whole disk) across the transition
    // window and its neighbours, phases 30° and 120°, against the adaptive polar path
    // (φ outer, ψ inner) at 1e-14: the value within 1e-12 relative and the error estimate
    // covering the true error. The adaptive reference at 1e-14 costs seconds per case for
    // these laws, so this sweep is small; the broad one (3 laws, every weighting, d/R 1.001 …
    // 4.4e5, g = 0 … 178°, four sun azimuths, 5,257 cases against the adaptive path at 1e-13)
    // is the unit test `arcs_match_the_adaptive_polar_quadrature` of `footprint_arcs`.
    let mut worst = (0.0f64, 0.0f64);
    for name in ["lommel-seeliger", "lunar-lambert"] {
        for &g in &[30.0, 120.0] {
            let surface = Surface::sunlit(name, 0.12, 1361.0, g).unwrap();
            for &u in &[1e-2, 0.1] {
                for i in 0..=4 {
                    let k = 0.95 + (1.6 - 0.95) * i as f64 / 4.0;
                    let fp = transition_footprint(&surface, g, k, u);
                    let case = format!("{name} g={g} u={u:e} ρ/u={k}");
                    worst.0 = worst.0.max(pixel_matches_the_truth(&fp, &case));
                    worst.1 = worst.1.max(disk_matches_the_truth(&fp, &case));
                }
            }
        }
    }
    println!(
        "worst relative error: pixel {:.2e}, disk {:.2e}",
        worst.0, worst.1
    );
}
