//! Property tests over random scenes: distances from a hair above the surface to 1e15 radii,
//! pixels from 1e-9 to 2e3 focal lengths, any phase, every weighting.
//!
//! - every value is finite and ≥ 0 (closed form, adaptive quadrature, ray-cast grid);
//! - the uniform curve does not increase with distance;
//! - no jump across the regime boundaries;
//! - (R, d) → k·(R, d) and (f, a) → k'·(f, a) leave the value unchanged to 1e-12;
//! - `exact`, `adaptive` and a fine `grid` agree within their stated tolerances.
//!
//! Case counts are modest (64–128 per property) to keep the suite fast; failures print the
//! seed-independent minimal scene.

use lunacam::camera::regime::{falloff_start_distance, plateau_end_distance, SphereView};
use lunacam::camera::{Camera, Rect, Weighting};
use lunacam::integrate::exact::coverage;
use lunacam::integrate::footprint::{Footprint, PixelValue};
use lunacam::integrate::method::Sampler;
use lunacam::integrate::sampled::sampled_value;
use lunacam::scene::surface::Surface;
use lunacam::scene::Sun;
use proptest::prelude::*;

/// d/R from 1 + 1e-12 to 1e15, log-distributed in (d/R − 1) near the surface and in d/R
/// beyond.
fn distance_ratio() -> impl Strategy<Value = f64> {
    prop_oneof![
        (-12.0f64..0.0).prop_map(|x| 1.0 + 10f64.powf(x)),
        (0.3f64..15.0).prop_map(|y| 10f64.powf(y)),
    ]
}

/// u = a/f from 1e-9 to 2e3.
fn half_pitch() -> impl Strategy<Value = f64> {
    (-9.0f64..3.3).prop_map(|x| 10f64.powf(x))
}

fn phase() -> impl Strategy<Value = f64> {
    prop_oneof![Just(0.0), Just(90.0), Just(180.0), 0.0f64..180.0]
}

fn weighting() -> impl Strategy<Value = Weighting> {
    prop_oneof![
        Just(Weighting::Irradiance),
        Just(Weighting::FilmArea),
        Just(Weighting::SolidAngle)
    ]
}

const UNIT: Surface = Surface::Uniform {
    radiance_w_m2_sr: 1.0,
};
const LAMBERT: Surface = Surface::Lambertian {
    albedo: 0.12,
    irradiance_w_m2: 1361.0,
};

fn footprint<'a>(
    view: SphereView,
    u: f64,
    w: Weighting,
    surface: &'a Surface,
    g: Option<f64>,
) -> Footprint<'a> {
    Footprint {
        view,
        rect: Rect::centred(u),
        weighting: w,
        surface,
        sun: g.map(|g| {
            Sun {
                irradiance_w_m2: 1361.0,
                phase_angle_deg: g,
            }
            .direction()
        }),
    }
}

fn adaptive(
    view: SphereView,
    u: f64,
    w: Weighting,
    surface: &Surface,
    g: Option<f64>,
) -> PixelValue {
    footprint(view, u, w, surface, g).pixel_value(1e-10)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 128, ..ProptestConfig::default() })]

    #[test]
    fn every_value_is_finite_and_non_negative(
        k in distance_ratio(), u in half_pitch(), g in phase(), w in weighting()
    ) {
        let view = SphereView::new(1.0, k);
        let c = coverage(w, u, &view);
        prop_assert!(c.is_finite() && (0.0..=1.0).contains(&c), "coverage {c}");
        for (s, g) in [(&UNIT, None), (&LAMBERT, Some(g))] {
            let p = adaptive(view, u, w, s, g);
            prop_assert!(p.value.is_finite() && p.value >= 0.0, "adaptive {p:?}");
            prop_assert!(p.error.is_finite() && p.error >= 0.0, "adaptive {p:?}");
            let q = sampled_value(&footprint(view, u, w, s, g), Sampler::Grid, 1024, 1, 0);
            prop_assert!(q.value.is_finite() && q.value >= 0.0, "grid {q:?}");
        }
    }

    #[test]
    fn the_uniform_curve_does_not_increase_with_distance(
        k1 in distance_ratio(), k2 in distance_ratio(), u in half_pitch(), w in weighting()
    ) {
        let (near, far) = if k1 <= k2 { (k1, k2) } else { (k2, k1) };
        let cn = coverage(w, u, &SphereView::new(1.0, near));
        let cf = coverage(w, u, &SphereView::new(1.0, far));
        // a few roundings apart when the two distances are nearly equal
        prop_assert!(cf <= cn * (1.0 + 8.0 * f64::EPSILON), "d {near} → {cn}, d {far} → {cf}");
        let an = adaptive(SphereView::new(1.0, near), u, w, &UNIT, None).value;
        let af = adaptive(SphereView::new(1.0, far), u, w, &UNIT, None).value;
        prop_assert!(af <= an * (1.0 + 2e-10), "adaptive: d {near} → {an}, d {far} → {af}");
    }

    #[test]
    fn values_are_continuous_across_the_regime_boundaries(
        u in half_pitch(), w in weighting(), g in phase(), corner in any::<bool>()
    ) {
        // the boundary distance, and 1e-10 of the height above the surface either side
        let d = if corner { plateau_end_distance(1.0, u) } else { falloff_start_distance(1.0, u) };
        let h = d - 1.0;
        let (lo, hi) = (1.0 + h * (1.0 - 1e-10), 1.0 + h * (1.0 + 1e-10));
        let (vlo, vhi) = (SphereView::new(1.0, lo), SphereView::new(1.0, hi));
        let (a, b) = (coverage(w, u, &vlo), coverage(w, u, &vhi));
        // the slope d(ln value)/d(ln h) is at most 2 on either side (1/d² in the falloff),
        // and the two heights differ by 2e-10: a change ≤ 4e-10, more only for a jump
        prop_assert!((a - b).abs() <= 5e-10 * a, "closed form: {a} | {b}");
        let (a, b) = (adaptive(vlo, u, w, &UNIT, None).value, adaptive(vhi, u, w, &UNIT, None).value);
        prop_assert!((a - b).abs() <= 7e-10 * a, "adaptive: {a} | {b}");
        let (a, b) = (
            adaptive(vlo, u, w, &LAMBERT, Some(g)).value,
            adaptive(vhi, u, w, &LAMBERT, Some(g)).value,
        );
        prop_assert!((a - b).abs() <= 7e-10 * LAMBERT.max_radiance(), "sunlit g={g}: {a} | {b}");
    }

    #[test]
    fn scaling_the_body_and_the_camera_leaves_the_value_unchanged(
        k in distance_ratio(), u in half_pitch(), g in phase(), w in weighting(),
        ek in -6i32..6, mk in 1.0f64..2.0, ef in -6i32..6, mf in 1.0f64..2.0,
    ) {
        // The scaled inputs are rounded: d − R then carries a relative error ε·d/(d − R),
        // which is physics for a sunlit footprint a hair above the surface (its size is
        // proportional to d − R). There the factor for the body is a power of two (exact).
        let kb = if k < 1.001 { 2f64.powi(ek) } else { 2f64.powi(ek) * mk };
        let kc = 2f64.powi(ef) * mf;
        let f = 0.05;
        let cam = |s: f64| Camera {
            focal_length_m: s * f,
            pixel_pitch_m: s * (2.0 * u * f),
            resolution: [1, 1],
            weighting: w,
        };
        let (u1, u2) = (cam(1.0).half_pitch(), cam(kc).half_pitch());
        let v1 = SphereView::new(1.0, k);
        let v2 = SphereView::new(kb, kb * k);
        let (a, b) = (coverage(w, u1, &v1), coverage(w, u2, &v2));
        prop_assert!((a - b).abs() <= 1e-12 * a, "closed form: {a} vs {b}");
        let (a, b) = (
            adaptive(v1, u1, w, &LAMBERT, Some(g)).value,
            adaptive(v2, u2, w, &LAMBERT, Some(g)).value,
        );
        prop_assert!((a - b).abs() <= 1e-12 * a.max(1e-300), "sunlit g={g}: {a} vs {b}");
    }
}

/// The midpoint grid's error bound for an n×n grid on [−u, u]², relative to the weighted
/// coverage: the cells cut by a discontinuity (the limb, and for a sunlit surface the kink
/// of the terminator) number at most 2ℓ/h + 4 for a curve of length ℓ inside the pixel,
/// h = 2u/n, each off by at most h²·W_max·L_max; the smooth part is O(h²). Relative to the
/// covered weight ≥ W_min·(covered area).
fn grid_bound(u: f64, view: &SphereView, w: Weighting, n: usize, sunlit: bool) -> f64 {
    let rho = view.tan_alpha;
    let h = 2.0 * u / n as f64;
    let limb = 2.0 * std::f64::consts::PI * rho.min(2.0 * u);
    let terminator = if sunlit { 8.0 * u } else { 0.0 };
    let cut_cells = 2.0 * (limb + terminator) / h + 8.0;
    let covered = (std::f64::consts::PI * rho * rho).min(4.0 * u * u);
    let corner = 1.0 + 2.0 * u * u;
    let w_ratio = match w {
        Weighting::Irradiance => corner * corner,
        Weighting::SolidAngle => corner * corner.sqrt(),
        Weighting::FilmArea => 1.0,
    };
    cut_cells * h * h * w_ratio / covered + 10.0 * (h / u.min(rho)).powi(2)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    #[test]
    fn exact_adaptive_and_a_fine_grid_agree_within_their_tolerances(
        k_rho in 0.3f64..4.0, u in (-6.0f64..0.3).prop_map(|x| 10f64.powf(x)),
        g in phase(), w in weighting(),
    ) {
        // distances where the disk is resolved by the grid: ρ from 0.3·u to 4·u
        let rho = k_rho * u;
        let view = SphereView::new(1.0, (1.0 + 1.0 / (rho * rho)).sqrt());
        let n = 256;
        // uniform: closed form vs adaptive (requested 1e-10, or its error estimate)
        let exact = coverage(w, u, &view);
        let q = adaptive(view, u, w, &UNIT, None);
        prop_assert!((q.value - exact).abs() <= (1e-10 * exact).max(q.error), "{q:?} vs {exact}");
        let grid = sampled_value(&footprint(view, u, w, &UNIT, None), Sampler::Grid, (n * n) as u64, 1, 0);
        let tol = grid_bound(u, &view, w, n, false);
        prop_assert!((grid.value - exact).abs() <= tol * exact, "grid {} vs {exact}: tol {tol:e}", grid.value);
        // sunlit: adaptive vs grid, relative to L_max·coverage
        let q = adaptive(view, u, w, &LAMBERT, Some(g));
        let grid = sampled_value(&footprint(view, u, w, &LAMBERT, Some(g)), Sampler::Grid, (n * n) as u64, 1, 0);
        let tol = grid_bound(u, &view, w, n, true);
        let scale = LAMBERT.max_radiance() * exact;
        prop_assert!((grid.value - q.value).abs() <= tol * scale, "g={g}: grid {} vs adaptive {}: tol {tol:e}", grid.value, q.value);
    }
}
