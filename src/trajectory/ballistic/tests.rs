//! The flight against closed forms (escape, bound and fall-back orbits), the impact time,
//! the dense output and the streaming contract.

use super::*;

const GM: f64 = 4.9028e12;
const R0: f64 = 1.7384e6;
const SURFACE: f64 = 1.7374e6;
const RTOL: f64 = 1e-12;
const ATOL_M: f64 = 1e-6;

fn v_esc() -> f64 {
    escape_speed_m_s(GM, R0)
}

fn params(speed: f64) -> BallisticParams {
    BallisticParams {
        gm_m3_s2: GM,
        start_distance_m: R0,
        speed_m_s: speed,
        surface_radius_m: SURFACE,
        rtol: RTOL,
        atol_m: ATOL_M,
    }
}

/// `n` times log-spaced over [a, b].
fn log_times(a: f64, b: f64, n: usize) -> Vec<f64> {
    let (la, lb) = (a.ln(), b.ln());
    (0..n)
        .map(|i| (la + (lb - la) * i as f64 / (n - 1) as f64).exp())
        .collect()
}

/// Energy v²/2 − GM/r in units of GM/r₀.
fn energy(s: &RadialState) -> f64 {
    (0.5 * s.speed_m_s * s.speed_m_s - GM / s.distance_m) / (GM / R0)
}

/// Safeguarded Newton for an increasing function on [lo, hi] with f(lo) ≤ 0 ≤ f(hi).
fn solve_increasing(f: impl Fn(f64) -> (f64, f64), mut lo: f64, mut hi: f64) -> f64 {
    let mut x = 0.5 * (lo + hi);
    for _ in 0..200 {
        let (fx, dfx) = f(x);
        if fx > 0.0 {
            hi = x;
        } else {
            lo = x;
        }
        let mut next = x - fx / dfx;
        if !(next > lo && next < hi) {
            next = 0.5 * (lo + hi);
        }
        if (next - x).abs() <= 1e-17 * x.abs() || next == x {
            return next;
        }
        x = next;
    }
    x
}

/// Closed-form radial Kepler distance at time t from (R0, v0) (independent of the module's
/// own closed form: solves Kepler's equation).
fn kepler_distance(v0: f64, t: f64) -> f64 {
    let k = v0 * v0 * R0 / GM;
    if (k - 2.0).abs() < 1e-12 {
        let u = R0 * R0.sqrt() + v0.signum() * 1.5 * (2.0 * GM).sqrt() * t;
        u.cbrt().powi(2)
    } else if k < 2.0 {
        let a = R0 / (2.0 - k);
        let mut eta0 = (v0 * (R0 / GM).sqrt() * (2.0 - k).sqrt()).atan2(k - 1.0);
        if eta0 < 0.0 {
            eta0 += std::f64::consts::TAU;
        }
        let m = eta0 - eta0.sin() + t * (GM / (a * a * a)).sqrt();
        let eta = solve_increasing(
            |e| (e - e.sin() - m, 1.0 - e.cos()),
            0.0,
            std::f64::consts::TAU,
        );
        let s = (0.5 * eta).sin();
        2.0 * a * s * s
    } else {
        let a = R0 / (k - 2.0);
        let eta0 = (v0 * (R0 / GM).sqrt() * (k - 2.0).sqrt()).asinh();
        let n = eta0.sinh() - eta0 + t * (GM / (a * a * a)).sqrt();
        let mut hi: f64 = 1.0;
        while hi.sinh() - hi < n.abs() {
            hi *= 2.0;
        }
        let eta = solve_increasing(|e| (e.sinh() - e - n, e.cosh() - 1.0), -hi, hi);
        let s = (0.5 * eta).sinh();
        2.0 * a * s * s
    }
}

/// Measured for the escape case at rtol = 1e-12, atol = 1e-6 m, 1000 frames to 1e10 s:
/// 15 accepted steps, 0 rejected, 92 function evaluations (the parabola is a straight line
/// in (U, Q), so the controller grows the step 10× per step; the same run in (r, v) needs
/// 964 steps and still misses 1e-10). The bound leaves 2× headroom.
const ESCAPE_STEP_BOUND: u64 = 30;

#[test]
fn escape_speed_matches_parabolic_closed_form() {
    let mut b = Ballistic::new(params(v_esc())).unwrap();
    let mut worst: f64 = 0.0;
    for t in log_times(1e-3, 1e10, 1000) {
        let s = b.state_at(t).unwrap();
        let exact = escape_distance_exact(R0, GM, t);
        worst = worst.max((s.distance_m / exact - 1.0).abs());
    }
    let st = b.stats();
    eprintln!("escape: worst rel err {worst:e}, stats {st:?}");
    assert!(worst <= 1e-10, "worst {worst:e}");
}

#[test]
fn escape_step_count_is_bounded() {
    let mut b = Ballistic::new(params(v_esc())).unwrap();
    for t in log_times(1e-3, 1e10, 1000) {
        b.state_at(t).unwrap();
    }
    let st = b.stats();
    assert!(
        st.accepted_steps + st.rejected_steps <= ESCAPE_STEP_BOUND,
        "{st:?}"
    );
}

/// Max |E − E₀|/(GM/r₀) and max relative distance error against Kepler over `times`.
fn energy_and_kepler(v0: f64, times: &[f64]) -> (f64, f64, BallisticStats) {
    let mut b = Ballistic::new(params(v0)).unwrap();
    let e0 = energy(&b.state_at(0.0).unwrap());
    let (mut de, mut dr): (f64, f64) = (0.0, 0.0);
    for &t in times {
        let s = b.state_at(t).unwrap();
        de = de.max((energy(&s) - e0).abs());
        dr = dr.max((s.distance_m / kepler_distance(v0, t) - 1.0).abs());
    }
    (de, dr, b.stats())
}

#[test]
fn hyperbolic_conserves_energy_and_follows_kepler() {
    let v0 = 1.5 * v_esc();
    let (de, dr, st) = energy_and_kepler(v0, &log_times(1e-3, 1e10, 1000));
    eprintln!("hyperbolic: energy {de:e}, kepler {dr:e}, {st:?}");
    assert!(de <= 1e-10, "energy drift {de:e}");
    assert!(dr <= 1e-9, "distance error {dr:e}");
}

#[test]
fn elliptic_conserves_energy_up_and_down() {
    let v0 = 0.8 * v_esc();
    let t_imp = Ballistic::predicted_impact_time_s(&params(v0)).unwrap();
    // Log-spaced on the way up, then linear through apogee down to just before impact.
    let mut times = log_times(1e-3, 0.1 * t_imp, 300);
    times.extend((1..=1000).map(|i| 0.1 * t_imp + 0.8999 * t_imp * i as f64 / 1000.0));
    let (de, dr, st) = energy_and_kepler(v0, &times);
    eprintln!("elliptic: energy {de:e}, kepler {dr:e}, {st:?}");
    assert!(de <= 1e-10, "energy drift {de:e}");
    assert!(dr <= 1e-9, "distance error {dr:e}");
    // The samples really went over the top and back down.
    let mut b = Ballistic::new(params(v0)).unwrap();
    assert!(b.state_at(0.3 * t_imp).unwrap().speed_m_s > 0.0);
    assert!(b.state_at(0.9 * t_imp).unwrap().speed_m_s < 0.0);
}

/// Impact time by integration, compared with the closed form; also checks the closed
/// form against the independent Kepler solver, Err(Impact) after it, and that no
/// returned distance is below the surface.
fn check_impact(v0: f64, start: f64) -> f64 {
    let mut p = params(v0);
    p.start_distance_m = start;
    let predicted = Ballistic::predicted_impact_time_s(&p).expect("falls back");
    let mut b = Ballistic::new(p).unwrap();
    // Sample densely up to 1.1 × the impact time.
    let mut hit = None;
    for i in 1..=20_000 {
        let t = 1.1 * predicted * f64::from(i) / 20_000.0;
        match b.state_at(t) {
            Ok(s) => {
                assert!(s.distance_m >= SURFACE, "below surface at {t}: {s:?}");
                assert!(hit.is_none());
            }
            Err(BallisticError::Impact { impact_time_s }) => {
                assert!(t > impact_time_s);
                hit = Some(impact_time_s);
            }
            Err(e) => panic!("{e}"),
        }
    }
    let t_hit = hit.expect("impact reported");
    assert_eq!(b.impact_time_s(), Some(t_hit));
    // At the impact time itself the state exists and sits on the surface.
    let mut b2 = Ballistic::new(p).unwrap();
    let at = b2.state_at(t_hit).unwrap();
    // Up to the rounding of t (4 ulp) times the impact speed.
    let slack = 1e-12 * SURFACE + 4.0 * f64::EPSILON * t_hit * at.speed_m_s.abs();
    assert!(at.distance_m - SURFACE <= slack, "{at:?}");
    let rel = (t_hit / predicted - 1.0).abs();
    if start == R0 {
        // Kepler's equation is ill-conditioned near η = 2π (the helper loses ~1e-12 for
        // 0.99·v_esc); the quadrature test checks the closed form to 1e-14.
        let r_pred = kepler_distance(v0, predicted);
        assert!(
            (r_pred / SURFACE - 1.0).abs() < 1e-11,
            "closed forms disagree: {r_pred}"
        );
    }
    eprintln!("impact v0 = {v0:.3} m/s from {start} m: t = {t_hit} s, predicted {predicted} s, rel {rel:e}");
    assert!(rel <= 1e-9, "impact time {t_hit} vs {predicted}: {rel:e}");
    rel
}

#[test]
fn sub_escape_start_impacts_at_kepler_fall_time() {
    for f in [0.8, 0.3, 0.99] {
        check_impact(f * v_esc(), R0);
    }
    // Launched from the surface itself.
    check_impact(0.8 * v_esc(), SURFACE);
}

#[test]
fn inward_starts() {
    // Bound, exactly parabolic and hyperbolic inward starts.
    for v0 in [-100.0, -v_esc(), -1.5 * v_esc()] {
        check_impact(v0, R0);
    }
    // From far away: k slightly below / above 2 and falling, a long fall.
    check_impact(-0.999_999 * escape_speed_m_s(GM, 1e8), 1e8);
    check_impact(-1.000_001 * escape_speed_m_s(GM, 1e8), 1e8);
    // Inward at escape speed follows r^{3/2} = r0^{3/2} − (3/2)√(2GM)·t.
    let mut b = Ballistic::new(params(-v_esc())).unwrap();
    for i in 1..=100 {
        let t = 0.004 * f64::from(i);
        let s = b.state_at(t).unwrap();
        let u = R0 * R0.sqrt() - 1.5 * (2.0 * GM).sqrt() * t;
        let exact = u.cbrt().powi(2);
        assert!(
            (s.distance_m / exact - 1.0).abs() < 1e-13,
            "{t}: {s:?} vs {exact}"
        );
    }
}

/// The closed-form impact time against t = ∫ dr/|v(r)| by tanh-sinh quadrature at
/// 40 digits (mpmath 1.3; split at apogee for upward starts), for the exact f64 inputs;
/// the references are those values rounded to f64.
#[test]
fn predicted_impact_time_matches_quadrature() {
    let cases: [(f64, f64, f64); 13] = [
        (1899.9939448155992, R0, 9538.342197886228), // 0.8 v_esc
        (712.4977293058496, R0, 997.8399517905344),  // 0.3 v_esc
        (2351.2425067093036, R0, 818157.849040055),  // 0.99 v_esc
        (0.0, R0, 35.107586896682285),
        (-100.0, R0, 9.298396675292928),
        (-2374.992431019499, R0, 0.42099341570525917), // −v_esc
        (-3562.4886465292484, R0, 0.2806847030642396), // −1.5 v_esc
        (-2134.7531244073143, SURFACE + 1.0, 0.0004684381581936342), // 1 m fall
        (-3000.0, SURFACE + 10.0, 0.003333330325549182),
        (-1980.4645919581596, 1e7, 3745.6003556490496), // −2 v_esc(1e7 m)
        (-5000.0, 1e9, 199448.34835848675),
        (-313.1392599341354, 1e8, 212410.35545180377), // −1.000001 v_esc
        (-313.13863365624184, 1e8, 212410.6109192817), // −0.999999 v_esc
    ];
    assert_eq!(cases[0].0, 0.8 * v_esc());
    assert_eq!(cases[5].0, -v_esc());
    for (v0, start, reference) in cases {
        let mut p = params(v0);
        p.start_distance_m = start;
        let t = Ballistic::predicted_impact_time_s(&p).unwrap();
        let rel = (t / reference - 1.0).abs();
        assert!(rel < 1e-14, "v0 {v0}: {t} vs {reference} ({rel:e})");
    }
}

#[test]
fn zero_speed_is_a_straight_fall() {
    check_impact(0.0, R0);
    check_impact(0.0, 1e9);
    // Free fall: r decreases from the start, speed negative, and matches Kepler.
    let mut b = Ballistic::new(params(0.0)).unwrap();
    for i in 1..=30 {
        let t = f64::from(i);
        let s = b.state_at(t).unwrap();
        assert!(s.speed_m_s < 0.0 && s.distance_m < R0);
        assert!((s.distance_m / kepler_distance(0.0, t) - 1.0).abs() < 1e-13);
    }
    // Near the start, r ≈ r0 − g t²/2.
    let mut b = Ballistic::new(params(0.0)).unwrap();
    let s = b.state_at(1e-3).unwrap();
    let g = GM / (R0 * R0);
    assert!((R0 - s.distance_m - 0.5 * g * 1e-6).abs() < 1e-9, "{s:?}");
}

#[test]
fn time_zero_returns_the_start_state_exactly() {
    for v0 in [0.0, 123.456, -987.6, v_esc(), 1.5 * v_esc()] {
        let mut b = Ballistic::new(params(v0)).unwrap();
        for _ in 0..3 {
            let s = b.state_at(0.0).unwrap();
            assert_eq!(
                s,
                RadialState {
                    distance_m: R0,
                    speed_m_s: v0
                }
            );
        }
    }
}

#[test]
fn equal_times_repeat_and_decreasing_times_fail() {
    let mut b = Ballistic::new(params(1.2 * v_esc())).unwrap();
    let a = b.state_at(1000.0).unwrap();
    let steps = b.stats().accepted_steps;
    assert_eq!(b.state_at(1000.0).unwrap(), a);
    assert_eq!(b.state_at(1000.0).unwrap(), a);
    assert_eq!(b.stats().accepted_steps, steps);
    assert_eq!(
        b.state_at(999.0),
        Err(BallisticError::TimeNotMonotone {
            previous_s: 1000.0,
            requested_s: 999.0
        })
    );
    assert!(b.state_at(0.0).unwrap_err().to_string().contains("before"));
    // The failed calls do not disturb the stream.
    assert_eq!(b.state_at(1000.0).unwrap(), a);
    assert!(b.state_at(1e6).unwrap().distance_m > a.distance_m);
    for t in [-1.0, f64::NAN, f64::INFINITY] {
        assert!(matches!(
            b.state_at(t),
            Err(BallisticError::InvalidTime { .. })
        ));
    }
    // The same times from a fresh evaluator give the same states (no dependence on the
    // request pattern: steps are chosen by the controller alone).
    let mut c = Ballistic::new(params(1.2 * v_esc())).unwrap();
    for t in log_times(1e-3, 999.0, 50) {
        c.state_at(t).unwrap();
    }
    assert_eq!(c.state_at(1000.0).unwrap(), a);
}

#[test]
fn impact_message_and_surface_start() {
    let mut p = params(-1.0);
    p.start_distance_m = SURFACE;
    let mut b = Ballistic::new(p).unwrap();
    assert_eq!(b.impact_time_s(), Some(0.0));
    assert_eq!(Ballistic::predicted_impact_time_s(&p), Some(0.0));
    assert_eq!(b.state_at(0.0).unwrap().distance_m, SURFACE);
    let e = b.state_at(1.0).unwrap_err();
    assert_eq!(e, BallisticError::Impact { impact_time_s: 0.0 });
    assert_eq!(e.to_string(), "the camera reaches the surface at t = 0 s");
    // Outward at or above escape speed never comes back.
    assert_eq!(Ballistic::predicted_impact_time_s(&params(v_esc())), None);
    assert_eq!(
        Ballistic::predicted_impact_time_s(&params(2.0 * v_esc())),
        None
    );
}

#[test]
fn invalid_parameters_are_rejected() {
    type Mutator = fn(&mut BallisticParams);
    let cases: [(&str, Mutator); 9] = [
        ("gm_m3_s2", |p| p.gm_m3_s2 = 0.0),
        ("gm_m3_s2", |p| p.gm_m3_s2 = f64::NAN),
        ("start_distance_m", |p| p.start_distance_m = 1.0e6),
        ("surface_radius_m", |p| p.surface_radius_m = 0.0),
        ("speed_m_s", |p| p.speed_m_s = f64::INFINITY),
        ("rtol", |p| p.rtol = 1e-16),
        ("rtol", |p| p.rtol = 0.5),
        ("atol_m", |p| p.atol_m = -1.0),
        ("atol_m", |p| p.atol_m = f64::NAN),
    ];
    for (name, f) in cases {
        let mut p = params(100.0);
        f(&mut p);
        match Ballistic::new(p) {
            Err(BallisticError::InvalidParameter { name: n, .. }) => assert_eq!(n, name),
            other => panic!("{name}: {other:?}"),
        }
        assert_eq!(Ballistic::predicted_impact_time_s(&p), None);
    }
}

/// The dense output against the 5th-order solution integrated to the same time with a
/// tight tolerance, inside the steps of a loose-tolerance run.
#[test]
fn dense_output_matches_exact_integration() {
    for (v0, rtol) in [
        (0.8 * v_esc(), 1e-8),
        (1.5 * v_esc(), 1e-8),
        (0.8 * v_esc(), 1e-6),
    ] {
        let mut p = params(v0);
        p.rtol = rtol;
        let t_imp = Ballistic::predicted_impact_time_s(&p).unwrap_or(f64::INFINITY);
        let mut b = Ballistic::new(p).unwrap();
        let mut worst: f64 = 0.0;
        let mut n = 0;
        while b.stats().accepted_steps < 40 {
            b.step(f64::INFINITY).unwrap();
            let seg = b.segment.unwrap();
            for theta in [0.2, 0.5, 0.7] {
                let t = (seg.tau0 + theta * seg.h) * b.t_scale_s;
                if t >= t_imp {
                    continue;
                }
                let interp = b.physical(&seg.eval(theta), t).unwrap();
                let mut tight = p;
                tight.rtol = 1e-13;
                let exact = Ballistic::new(tight)
                    .unwrap()
                    .integrate_exactly_to(t)
                    .unwrap();
                assert!((exact.distance_m / kepler_distance(v0, t) - 1.0).abs() < 1e-11);
                let scale = exact.distance_m;
                let err = (interp.distance_m - exact.distance_m).abs() / scale;
                worst = worst.max(err);
                n += 1;
            }
            if b.impact_time_s().is_some() {
                break;
            }
        }
        eprintln!("dense v0 = {v0:.1}, rtol {rtol:e}: {n} points, worst rel {worst:e}");
        assert!(worst <= 10.0 * rtol, "{worst:e}");
    }
}

/// Harmonic oscillator y'' = −y as a first-order system: exact solution (cos, −sin).
fn oscillator(y: &Y) -> Y {
    [y[1], -y[0]]
}

/// Error of the interpolant of one step of size h from (1, 0) at fraction θ.
fn dense_local_error(h: f64, theta: f64) -> f64 {
    let y0 = [1.0, 0.0];
    let (y1, k) = dopri_attempt(oscillator, &y0, &oscillator(&y0), h);
    let seg = Segment::new(0.0, h, &y0, &y1, &k);
    assert_eq!(seg.eval(0.0), y0);
    let end = seg.eval(1.0);
    assert!((end[0] - y1[0]).abs() < 1e-15 && (end[1] - y1[1]).abs() < 1e-15);
    let y = seg.eval(theta);
    let t = theta * h;
    (y[0] - t.cos()).hypot(y[1] + t.sin())
}

/// Shampine's continuous extension is of order 4: local error ∝ h⁵, a ratio of 32 per
/// halving of h at any θ. Wrong d1…d7 would leave the cubic Hermite part (ratio 16) or
/// worse; the step's own 5th-order solution gives 64 at θ = 1.
#[test]
fn dense_output_has_the_right_order() {
    for theta in [0.3, 0.5, 0.8, 1.0] {
        let errs: Vec<f64> = [0.4, 0.2, 0.1, 0.05]
            .iter()
            .map(|&h| dense_local_error(h, theta))
            .collect();
        let ratios: Vec<f64> = errs.windows(2).map(|w| w[0] / w[1]).collect();
        eprintln!("dense local errors at theta = {theta}: {errs:?}, ratios {ratios:?}");
        let last = ratios[ratios.len() - 1];
        let expected = if theta == 1.0 { 64.0 } else { 32.0 };
        assert!(
            (last / expected - 1.0).abs() < 0.1,
            "theta {theta}: {ratios:?}"
        );
    }
}

/// A million log-spaced frames cost no more steps than a thousand.
#[test]
fn million_frames_stream() {
    let v0 = 1.5 * v_esc();
    let mut few = Ballistic::new(params(v0)).unwrap();
    for t in log_times(1e-3, 1e10, 1000) {
        few.state_at(t).unwrap();
    }
    let mut many = Ballistic::new(params(v0)).unwrap();
    let mut last = R0;
    for t in log_times(1e-3, 1e10, 1_000_000) {
        let s = many.state_at(t).unwrap();
        assert!(s.distance_m >= last);
        last = s.distance_m;
    }
    eprintln!("hyperbolic 1e6 frames: {:?}", many.stats());
    assert_eq!(many.stats().accepted_steps, few.stats().accepted_steps);
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(64))]
    /// Random starts: energy conserved, distance never below the surface, impacts where
    /// the closed form says.
    #[test]
    fn random_starts(f in -2.0f64..2.0, alt_log in 0.0f64..7.0) {
        let start = SURFACE + 10f64.powf(alt_log);
        let v0 = f * escape_speed_m_s(GM, start);
        let mut p = params(v0);
        p.start_distance_m = start;
        let predicted = Ballistic::predicted_impact_time_s(&p);
        let mut b = Ballistic::new(p).unwrap();
        let e = |s: &RadialState| 0.5 * s.speed_m_s * s.speed_m_s - GM / s.distance_m;
        let e0 = e(&b.state_at(0.0).unwrap());
        let mut impact = None;
        for t in log_times(1e-3, 1e10, 400) {
            match b.state_at(t) {
                Ok(s) => {
                    proptest::prop_assert!(s.distance_m >= SURFACE);
                    proptest::prop_assert!((e(&s) - e0).abs() <= 1e-10 * GM / start);
                }
                Err(BallisticError::Impact { impact_time_s }) => {
                    impact = Some(impact_time_s);
                    break;
                }
                Err(other) => return Err(proptest::test_runner::TestCaseError::fail(other.to_string())),
            }
        }
        match (predicted, impact) {
            (Some(tp), Some(ti)) => proptest::prop_assert!((ti / tp - 1.0).abs() <= 1e-9, "{} {}", ti, tp),
            (Some(tp), None) => proptest::prop_assert!(tp > 1e10),
            (None, Some(ti)) => proptest::prop_assert!(false, "unpredicted impact at {}", ti),
            (None, None) => {}
        }
    }
}
