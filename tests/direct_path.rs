//! The frame-by-frame ("direct") path against 40-digit mpmath references where its error
//! estimates did not bound its true error (review of session 6):
//!
//! - Lambert's whole disk a hair above the surface (d/R − 1 = 1e-6 … 1.2e-5): 0.3–4.2e-12
//!   relative off, 20–60× its estimate (cos θ's branch points at sin χ = ±i·cot α, within
//!   cot α of the limb, fooled QUADPACK's error estimate;
//!   `footprint_arcs_grading::grade_toward_limb`);
//!   the `body-irradiance` check of an outbound run failed on its first frame for that reason
//!   (the value was wrong, the check's reference right: 1.3e-16 off mpmath);
//! - the Lambertian centre pixel at g = 89.999° and 90.001° (a/f = 1e-4, d/R = 252): 2.3e-13
//!   and 2.4e-13 relative off, just above estimates made of rounding bounds alone (the
//!   terminator's tangency ψ* and its mirror branch point −ψ*;
//!   `footprint_arcs_grading::grade_from_tangency`);
//! - Lommel–Seeliger's whole disk where the terminator touches the limb (g a hair above the
//!   angular radius α; review of session 7: g = 60°, d = 1.1561 R): 4.4e-12 relative off,
//!   3.6× its estimate, and up to 430× in a sweep (the branch point of the circles lit all
//!   round, χ*/2 or more beyond the tangency χ*; `footprint_arcs_grading::grade_lit_side`);
//!   the run's `body-irradiance` check failed at tolerance 1e-11; and the same far out
//!   (α ≈ 1°, d = 1e8 m), on the polar path: up to 1.7e-11 off, 6.7× its estimate (the
//!   pole μ₀ + μ = 0 a hair beyond the Duffy corner where the terminator grazes the limb;
//!   `Prepared::duffy` in src/integrate/footprint_fixed.rs).
//!
//! References: tests/mpmath/direct_path.py (prints every literal below; the whole disk by a
//! surface integral over the visible cap with Lambert's azimuth integral in closed form,
//! checked against an image-plane quadrature with its own ray–sphere intersection to 1e-27;
//! the pixel by an image-plane quadrature split at the terminator and the limb). Inputs are
//! the f64 values exactly; R = 1737.4e3 m, albedo 0.12, E = 1361 W m⁻².

use lunacam::camera::regime::SphereView;
use lunacam::camera::{Rect, Weighting};
use lunacam::config::parse_plan;
use lunacam::integrate::footprint::Footprint;
use lunacam::pipeline::check::Checker;
use lunacam::pipeline::sequence::{run_frames, FrameRecord};
use lunacam::scene::{Sun, Surface};
use std::path::Path;
use std::sync::atomic::AtomicBool;

const R: f64 = 1737.4e3;

/// (law, phase [°], distance [m], mpmath's whole-disk irradiance [W m⁻²]).
#[allow(clippy::excessive_precision)] // mpmath's digits, kept as printed
const BODY: [(&str, f64, f64, f64); 10] = [
    // frame 0 of the outbound runs s4_out_lin_0.0 / _60.0 (d/R − 1 = 1e-6): was 2.8e-13 off
    (
        "lambertian",
        0.0,
        1737401.7373999998,
        163.3196733594277212130097,
    ),
    (
        "lambertian",
        60.0,
        1737401.7373999998,
        81.65983667971386060650485,
    ),
    // frames 1, 3, 4, 5 of s5_near_0.0: were 1.5e-12, 4.2e-12, 4.2e-12, 3.5e-12 off
    (
        "lambertian",
        0.0,
        1737404.4967093233,
        163.3191545925575827001618,
    ),
    (
        "lambertian",
        0.0,
        1737413.142680237,
        163.3175290862528903511184,
    ),
    (
        "lambertian",
        0.0,
        1737417.4656818288,
        163.3167163245597916388626,
    ),
    (
        "lambertian",
        0.0,
        1737421.7886941766,
        163.3159035576030695477079,
    ),
    // s5_near_45.0
    (
        "lambertian",
        45.0,
        1737413.142680237,
        115.4829323035206333904287,
    ),
    (
        "lambertian",
        45.0,
        1737417.4656818288,
        115.4823575942159546314084,
    ),
    // the ratio laws' limb panel resolved this already: kept as a guard
    (
        "lommel-seeliger",
        0.0,
        1737404.4967093233,
        25.05747152855318342447321,
    ),
    (
        "lommel-seeliger",
        45.0,
        1737417.4656818288,
        21.75541878373665911917599,
    ),
];

/// Lommel–Seeliger's whole disk where the terminator touches the limb: (phase [°], distance
/// [m], mpmath's irradiance [W m⁻²]). From `python3 tests/mpmath/direct_path.py ls` (the sun
/// as `Sun::direction` builds it, 45 digits working precision).
#[allow(clippy::excessive_precision)] // mpmath's digits, kept as printed
const LS_TANGENT: [(f64, f64, f64); 3] = [
    // the session-7 repro (direct_body_ls60_f84): was 4.4e-12 off, 3.6× its estimate
    (
        60.0,
        2008643.9812425086,
        13.44178044628026771070349013879068156757,
    ),
    // the worst two of the sweep g = α + 1e-4° … 3°, d/R = 1.0001 … 58: were 430× and 8.9×
    (
        74.94502246566508,
        1.8e6,
        11.53613186827236746434448190007496960076,
    ),
    (
        30.046769268770866,
        3.47e6,
        5.557219951387234741151741955934897284066,
    ),
];

/// The same far out (α ≈ 1° and below), where the limb's largest μ₀ is below 0.05 and the arcs
/// path declines the disk (`MIN_LIMB_MU0`): the polar path's fixed rules take it, and their
/// Duffy rule at the corner where the terminator meets the limb (at a grazing angle) is graded
/// toward the ratio law's pole. (phase [°], distance [m], mpmath's irradiance [W m⁻²]) from
/// the same command; g is lunacam's α in degrees plus 0.001°, 0.003° and 0.001°.
#[allow(clippy::excessive_precision)] // mpmath's digits, kept as printed
const LS_TANGENT_FAR: [(f64, f64, f64); 3] = [
    // the open defect of docs/numerics.md: were 1.30e-12 off at tolerance 1e-11 (6.3× the
    // estimate) and 1.74e-11 at 1e-10 (6.7×)
    (
        0.9965069608153241,
        1e8,
        0.006227995497927622211367160496711327193933,
    ),
    (
        0.9985069608153241,
        1e8,
        0.006227988036126447891454775188185821614876,
    ),
    // the worst of the sweep g = α + 1e-4° … 3°, d = 1e7 … 1e9 m: was 3.9e-12 off, 7.8×
    (
        0.10054573740684834,
        1e9,
        6.169435367740203537530108276212093496946e-5,
    ),
];

/// The centre pixel at the first of those frames, reaching the corner (the same Duffy rule):
/// (phase [°], distance [m], half-width a/f = 1.1·ρ and 0.9995·ρ, mpmath's value
/// [W m⁻² sr⁻¹]), from the same command. Were 1.3e-12 relative off at tolerance 1e-11 (6.3×
/// the estimate; 1.1·ρ) and 5.3e-14 at 1e-12 (1.9×; 0.9995·ρ).
#[allow(clippy::excessive_precision)] // mpmath's digits, kept as printed
const LS_TANGENT_FAR_PIXEL: [(f64, f64, f64, f64); 2] = [
    (
        0.9965069608153241,
        1e8,
        0.019114285097373424,
        4.26367100284373722816219462713,
    ),
    (
        0.9965069608153241,
        1e8,
        0.017367934504386125,
        5.16358811480790683251043227137,
    ),
];

/// Lommel–Seeliger's whole disk at g = 179.9° (configs/half-moon.toml with the law and the
/// phase changed; frames 250, 253, 265, 302, 349): (distance [m], mpmath's irradiance
/// [W m⁻²]), from the same command. The run's `body-irradiance` check fails on 36 of its 400
/// frames at tolerance 1e-12, by its reference's fault: the values below are within 2e-15 of
/// mpmath, the reference 4e-14 … 3e-13 off with |I₃₀ − I₂₀| 2–7× smaller (docs/numerics.md).
#[allow(clippy::excessive_precision)] // mpmath's digits, kept as printed
const LS_CRESCENT: [(f64, f64); 5] = [
    (
        1047202167.3667054,
        1.489626817047079436584020965040028849517e-14,
    ),
    (
        1223476616.4888034,
        3.030234998681435660861064260796851107505e-13,
    ),
    (
        2280268923.026198,
        1.40691634194999167611693343410880815916e-12,
    ),
    (
        15570042883.492418,
        1.09084203186642267161792138632076951312e-13,
    ),
    (
        178811692969.4938,
        9.646885206433915270882049266214388547425e-16,
    ),
];

/// The centre pixel (u = 1e-4) of frames 302 (transition) and 349 (falloff) of that run:
/// (distance [m], mpmath's value [W m⁻² sr⁻¹]), from the same command (the falloff one is
/// the whole disk over ∫W of the pixel to all 24 digits printed). The check's reference is
/// 2.9e-14 and 2.4e-14 off there, 1.9× and 3.5× its estimate.
#[allow(clippy::excessive_precision)] // mpmath's digits, kept as printed
const LS_CRESCENT_PIXEL: [(f64, f64); 2] = [
    (15570042883.492418, 1.11106801284491186398028482073e-6),
    (178811692969.4938, 2.41172133376476258658163104093e-8),
];

/// (phase [°], distance [m], the pixel's half-width u on the image plane (f = 1), mpmath's centre-pixel value [W m⁻² sr⁻¹], irradiance weighting).
#[allow(clippy::excessive_precision)] // mpmath's digits, kept as printed
const PIXEL: [(f64, f64, f64, f64); 2] = [
    // frame 320 of s1_lambertian_89.999 / _90.001 (plateau): were 2.3e-13 / 2.4e-13 off
    (89.999, 437623317.3790146, 1e-4, 0.3265178258462632431801413),
    (90.001, 437623317.3790146, 1e-4, 0.3256106829083792668587508),
];

fn sun(g: f64) -> glam::DVec3 {
    Sun {
        irradiance_w_m2: 1361.0,
        phase_angle_deg: g,
    }
    .direction()
}

/// The centred pixel of half-width `u` (irradiance weighting) at distance `d` and phase `g`.
fn footprint(surface: &Surface, g: f64, d: f64, u: f64) -> Footprint<'_> {
    Footprint {
        view: SphereView::new(R, d),
        rect: Rect::centred(u),
        weighting: Weighting::Irradiance,
        surface,
        sun: Some(sun(g)),
    }
}

#[test]
fn the_whole_disk_a_hair_above_the_surface_is_within_its_estimate_of_mpmath() {
    for (law, g, d, want) in BODY {
        let surface = Surface::sunlit(law, 0.12, 1361.0, g).unwrap();
        let e = footprint(&surface, g, d, 1e-4).disk_integral(1e-12);
        let err = (e.value - want).abs();
        assert!(
            e.converged && err <= e.error,
            "{law} g={g} d/R−1={:e}: true error {:e} > estimate {:e} (relative)",
            d / R - 1.0,
            err / want,
            e.error / want
        );
        // the value itself, not only its estimate (was up to 4.2e-12)
        assert!(err <= 2e-15 * want, "{law} g={g} d={d}: {:e}", err / want);
    }
}

#[test]
fn the_lambertian_pixel_next_to_half_phase_is_within_its_estimate_of_mpmath() {
    for (g, d, u, want) in PIXEL {
        let surface = Surface::sunlit("lambertian", 0.12, 1361.0, g).unwrap();
        let p = footprint(&surface, g, d, u).pixel_value(1e-12);
        let err = (p.value - want).abs();
        assert!(
            p.converged && err <= p.error,
            "g={g}: true error {:e} > estimate {:e} (relative)",
            err / want,
            p.error / want
        );
        assert!(err <= 1e-14 * want, "g={g}: {:e}", err / want);
    }
}

#[test]
fn the_lommel_seeliger_disk_with_the_terminator_at_the_limb_is_within_its_estimate_of_mpmath() {
    for (g, d, want) in LS_TANGENT.into_iter().chain(LS_TANGENT_FAR) {
        let surface = Surface::sunlit("lommel-seeliger", 0.12, 1361.0, g).unwrap();
        for tol in [1e-10, 1e-11, 1e-12, 1e-13] {
            let e = footprint(&surface, g, d, 1e-4).disk_integral(tol);
            let err = (e.value - want).abs();
            assert!(
                e.converged && err <= e.error,
                "g={g} d={d} tol {tol:e}: true error {:e} > estimate {:e} (relative)",
                err / want,
                e.error / want
            );
            assert!(
                err <= 1e-14 * want,
                "g={g} d={d} tol {tol:e}: {:e}",
                err / want
            );
        }
    }
}

#[test]
fn the_lommel_seeliger_pixel_at_the_grazing_corner_is_within_its_estimate_of_mpmath() {
    for (g, d, u, want) in LS_TANGENT_FAR_PIXEL {
        let surface = Surface::sunlit("lommel-seeliger", 0.12, 1361.0, g).unwrap();
        for tol in [1e-10, 1e-11, 1e-12, 1e-13] {
            let p = footprint(&surface, g, d, u).pixel_value(tol);
            let err = (p.value - want).abs();
            assert!(
                p.converged && err <= p.error,
                "u={u} tol {tol:e}: true error {:e} > estimate {:e} (relative)",
                err / want,
                p.error / want
            );
            assert!(err <= 1e-14 * want, "u={u} tol {tol:e}: {:e}", err / want);
        }
    }
}

#[test]
fn the_lommel_seeliger_crescent_at_179_9_is_within_its_estimate_of_mpmath() {
    // a guard: these values were right before the gradings of this round too (the check's
    // reference is what misses there)
    let g = 179.9;
    let surface = Surface::sunlit("lommel-seeliger", 0.12, 1361.0, g).unwrap();
    for tol in [1e-10, 1e-12] {
        for (d, want) in LS_CRESCENT {
            let e = footprint(&surface, g, d, 1e-4).disk_integral(tol);
            let err = (e.value - want).abs();
            assert!(
                e.converged && err <= e.error,
                "d={d} tol {tol:e}: true error {:e} > estimate {:e} (relative)",
                err / want,
                e.error / want
            );
        }
        for (d, want) in LS_CRESCENT_PIXEL {
            let p = footprint(&surface, g, d, 1e-4).pixel_value(tol);
            let err = (p.value - want).abs();
            assert!(
                p.converged && err <= p.error,
                "pixel d={d} tol {tol:e}: true error {:e} > estimate {:e} (relative)",
                err / want,
                p.error / want
            );
        }
    }
}

#[test]
fn the_body_check_passes_the_lommel_seeliger_repro_and_still_catches_1e_11() {
    // /work/bugs/session7/repro/direct_body_ls60_f84_tol1e-1{1,2}.toml: one frame
    for tol in [1e-11, 1e-12] {
        let plan = sunlit_plan(
            "lommel-seeliger",
            60.0,
            1e-4,
            tol,
            2008643.9792338647,
            "count = 1\nspacing = \"log\"\nfrom_distance_m = 2008643.9812425086\nto_distance_m = 2028730.4210549337",
        );
        let frames = run(&plan);
        let checker = Checker::new(&plan);
        let (_, body) = checker.verify_frame(&frames[0]);
        let body = body.expect("a sunlit surface has a body pair");
        assert!(!body.failed(), "tol {tol:e}: {body:?}");
        let mut biased = frames[0];
        biased.body_irradiance.value *= 1.0 + 1e-11;
        let (_, b) = checker.verify_frame(&biased);
        assert!(b.unwrap().failed(), "tol {tol:e}: a 1e-11 bias not caught");
    }
}

/// The outbound linear-time run of the review (s4_out_lin_G: from 1 + 1e-6 R at 2.4 km/s, 0 …
/// 1e8 s), shortened to 40 frames: below the tables' 512, so every frame is direct.
fn outbound_frames(g: f64) -> (lunacam::config::Plan, Vec<FrameRecord>) {
    let plan = lambert_plan(
        g,
        1737401.7373999998,
        "count = 40\nspacing = \"linear\"\nstart_s = 0.0\nend_s = 1.0e8",
    );
    let frames = run(&plan);
    (plan, frames)
}

/// Every frame of `plan`, computed frame by frame.
fn run(plan: &lunacam::config::Plan) -> Vec<FrameRecord> {
    let mut frames = Vec::new();
    run_frames::<anyhow::Error>(plan, &AtomicBool::new(false), |r| {
        frames.push(*r);
        Ok(())
    })
    .unwrap();
    frames
}

#[test]
fn the_body_check_passes_an_outbound_run_and_still_catches_1e_11() {
    for g in [0.0, 60.0] {
        let (plan, frames) = outbound_frames(g);
        let checker = Checker::new(&plan);
        let fault = lunacam::fault::Faults::parse("body-bias=1e-11").unwrap();
        for r in &frames {
            let (_, body) = checker.verify_frame(r);
            let body = body.expect("a sunlit surface has a body pair");
            assert!(
                !body.failed(),
                "g={g} frame {} (d = {:e}): {body:?}",
                r.frame,
                r.distance_m
            );
            let mut biased = *r;
            fault.apply_frame(r.frame, &mut biased.pixel, &mut biased.body_irradiance);
            let (_, b) = checker.verify_frame(&biased);
            let b = b.unwrap();
            assert!(
                b.failed() && (b.value - b.reference).abs() > 2.0 * b.allowance,
                "g={g} frame {}: a 1e-11 bias not caught with margin: {b:?}",
                r.frame
            );
        }
    }
}

/// The review's s1_lambertian_179.9 (a/f = 1e-4, 2000 frames log-spaced from 1 + 1e-7 R to
/// 1e15 R), frame by frame (below the tables' tolerance floor it would not matter: the slope
/// is the physics').
fn crescent_plan() -> lunacam::config::Plan {
    lambert_plan(
        179.9,
        1737400.0868699998,
        "count = 2000\nspacing = \"log\"\nfrom_distance_m = 1737400.17374\nto_distance_m = 1.7374e+21",
    )
}

/// The reviews' Lambertian Moon (albedo 0.12, a/f = 2e-4, irradiance weighting, tolerance
/// 1e-12) at phase `g`, on a straight line out from `start_m` at 2.4 km/s, with `frames` as
/// the [frames] table's keys.
fn lambert_plan(g: f64, start_m: f64, frames: &str) -> lunacam::config::Plan {
    sunlit_plan("lambertian", g, 1e-5, 1e-12, start_m, frames)
}

/// A sunlit Moon of law `model` (albedo 0.12, E = 1361 W m⁻², f = 0.05 m, pixel pitch
/// `pitch_m`, irradiance weighting, the adaptive integrator at `tol`) at phase `g`, on a
/// straight line out from `start_m` at 2.4 km/s, with `frames` as the [frames] table's keys.
fn sunlit_plan(
    model: &str,
    g: f64,
    pitch_m: f64,
    tol: f64,
    start_m: f64,
    frames: &str,
) -> lunacam::config::Plan {
    let text = format!(
        r#"name = "t"
[body]
radius_m = 1737400.0
[surface]
model = "{model}"
albedo = 0.12
[sun]
irradiance_w_m2 = 1361.0
phase_angle_deg = {g:?}
[camera]
focal_length_m = 0.05
pixel_pitch_m = {pitch_m:?}
weighting = "irradiance"
[trajectory]
kind = "linear"
start_distance_m = {start_m:?}
speed_m_s = 2400.0
[frames]
{frames}
[integrator]
method = "adaptive"
tolerance = {tol:?}
"#
    );
    parse_plan(&text, Path::new("t.toml")).expect("valid plan")
}

/// The `falloff-slope` check on the run's own frames, each pixel value times (d/d₀)^`bend`
/// (a fault bending the 1/d² law).
fn slope_check(plan: &lunacam::config::Plan, bend: f64) -> lunacam::pipeline::check::CheckResult {
    let mut checker = Checker::new(plan);
    let d0 = 1.7374e6;
    run_frames::<anyhow::Error>(plan, &AtomicBool::new(false), |r| {
        let mut r = *r;
        r.pixel.value *= (r.distance_m / d0).powf(bend);
        checker.observe(&r);
        Ok(())
    })
    .unwrap();
    checker
        .finish()
        .into_iter()
        .find(|c| c.name == "falloff-slope")
        .expect("the check runs")
}

#[test]
fn the_falloff_slope_of_a_thin_crescent_is_the_physics_and_a_bent_law_still_fails() {
    // A lit crescent of width β − α (β = π − g = 1.745e-3 rad) flattens the far falloff:
    // mpmath's whole-disk integral (tests/mpmath/direct_path.py, `lambert_surface`) at
    // d = 1.758e11 m gives the local slope −1.97998, and over the run's 1332 far frames from
    // 1.788e11 m the least-squares slope −1.99979442622032, where the run's own values give
    // −1.99979442623308: the values are right, and the departure 2.06e-4 exceeds the old
    // allowance 20·R/d = 1.98e-4 (the check's physics, not the values, was wrong).
    let plan = crescent_plan();
    let c = slope_check(&plan, 0.0);
    assert!(c.passed, "{c:?}");
    let departure = (c.measured + 2.0).abs();
    assert!(
        departure > 1.9e-4 && c.tolerance < 1.5 * departure,
        "the allowance must stay close to the physics: {c:?}"
    );
    // a law bent in the exponent by half the crescent's own departure (toward it) or by a
    // little more than the allowance (away from it) still fails
    for bend in [1e-4, -5e-4] {
        let bent = slope_check(&plan, bend);
        assert!(!bent.passed, "bend {bend}: {bent:?}");
    }
}
