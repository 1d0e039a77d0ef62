//! Ray–sphere intersection in the stable form of Ray Tracing Gems (ch. 7), used by the
//! sampling integrators, the brute-force references and the full frames.

use glam::DVec3;

/// The near hit of the ray `origin + t·dir` (|dir| = 1) with the sphere of `radius` at the
/// origin: returns the outward unit normal at the hit, or None on a miss.
///
/// Δ = R² − |f − (f·w)w|² instead of b² − 4ac: the textbook discriminant subtracts two numbers
/// of size d² and loses the sphere entirely at d/R ≳ 1e8; this one subtracts nothing large.
/// The near root is c/q with q = −(b + sign(b)·√Δ) (no cancellation), and the hit point is
/// re-projected onto the sphere by normalising. For an origin outside the sphere facing it,
/// each component of the hit point is taken from `perp − √Δ·w` (the foot of the
/// perpendicular from the centre, stepped back along the ray) or from `origin + t·w`,
/// whichever has the smaller rounding-error bound: the first alone leaves an absolute error
/// ε in the tangential components (all of them, relatively, for a camera a hair above the
/// surface), the second alone an absolute error d·ε along the axis.
#[inline]
pub fn intersect_normal(origin: DVec3, dir: DVec3, radius: f64) -> Option<DVec3> {
    let f = origin;
    let b = f.dot(dir);
    // f − (f·w)w as w × (f × w): the cross products keep every component's relative accuracy
    // (the subtraction form leaves an absolute error d·ε in the axial component).
    let perp = dir.cross(f.cross(dir));
    let delta = radius * radius - perp.length_squared();
    if delta < 0.0 {
        return None;
    }
    let c = (f.length() - radius) * (f.length() + radius);
    if c > 0.0 && b < 0.0 {
        // Two forms of the hit point, each exact where the other is not, chosen per
        // component by its rounding-error bound:
        // - `origin + t·w` with the stable near root t = c/(−b + √Δ): each component's
        //   error is ε·(|origin_i| + |t·w_i|), tiny across the axis for an on-axis camera a
        //   hair above the surface (t ≈ d − R), but ε·d along it for a distant camera;
        // - `perp − √Δ·w`: error ε·(|perp_i| + √Δ·|w_i|), right along the axis at any
        //   distance, but across it the difference of D·cos θ and √Δ, both ≈ 1 near the
        //   surface (1e-4 relative error in n_x at d = R(1 + 1e-12): a sunlit pixel at
        //   phase 90° measures exactly n_x).
        let sd = delta.sqrt();
        let t = c / (sd - b);
        let near = origin + dir * t;
        let far = perp - dir * sd;
        let pick = |o: f64, w: f64, p: f64, a: f64, b: f64| {
            if o.abs() + (t * w).abs() <= p.abs() + sd * w.abs() {
                a
            } else {
                b
            }
        };
        let hit = DVec3::new(
            pick(origin.x, dir.x, perp.x, near.x, far.x),
            pick(origin.y, dir.y, perp.y, near.y, far.y),
            pick(origin.z, dir.z, perp.z, near.z, far.z),
        );
        return Some(hit.normalize());
    }
    let q = -(b + b.signum() * delta.sqrt());
    let (t0, t1) = (c / q, q);
    let t = if t0 > 0.0 && (t0 <= t1 || t1 <= 0.0) {
        t0
    } else if t1 > 0.0 {
        t1
    } else {
        return None;
    };
    let p = origin + dir * t;
    Some(p.normalize())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_the_sphere_a_billion_radii_away() {
        // The textbook discriminant b² − (c) for d = 1e9·R is 1e18 − (1e18 − 1): all lost.
        for &d in &[10.0, 1e8, 1e9, 1e15] {
            let origin = DVec3::new(0.0, 0.0, d);
            let off = 0.5 / d; // aim at half a radius off centre
            let dir = DVec3::new(off, 0.0, -1.0).normalize();
            let n = intersect_normal(origin, dir, 1.0).expect("hit");
            // impact parameter b = d·sin θ = sin ψ; the normal sits at colatitude γ = ψ − θ
            let theta = off.atan();
            let psi = (d * theta.sin()).asin();
            let expected = (psi - theta).sin();
            assert!((n.x - expected).abs() < 1e-9, "d={d}: {n:?} vs {expected}");
            assert!(n.z > 0.0);
        }
    }

    #[test]
    fn the_normal_keeps_its_tangential_digits_a_hair_above_the_surface() {
        // Regression (stress group "phase"): from d = R(1 + 1e-12) the hit point's x is
        // t·w_x with t ≈ 1e-12; formed as perp − √Δ·w it was the difference of two numbers
        // of size ~1 (D cos θ and √Δ), leaving ~1e-4 relative error in n_x — what a sunlit
        // pixel at phase 90° measures. Reference: sin γ = sin(ψ − θ) in double-double.
        use crate::numeric::dd::DD;
        for &dm1 in &[1e-12, 1e-6, 1e-3] {
            let d = 1.0 + dm1;
            let origin = DVec3::new(0.0, 0.0, d);
            for &x in &[1e-9, 1e-4, 0.3] {
                let dir = DVec3::new(x, 0.0, -1.0).normalize();
                let Some(n) = intersect_normal(origin, dir, 1.0) else {
                    continue;
                };
                let tan_t = DD::from_f64(x);
                let q = (DD::ONE + tan_t.sqr()).sqrt();
                let (sin_t, cos_t) = (tan_t / q, DD::ONE / q);
                let sin_p = DD::from_f64(d) * sin_t;
                let cos_p = ((DD::ONE - sin_p) * (DD::ONE + sin_p)).sqrt();
                let sin_g = (sin_p * cos_t - cos_p * sin_t).to_f64();
                assert!(
                    (n.x / sin_g - 1.0).abs() < 1e-13,
                    "d = 1 + {dm1:e}, x = {x:e}: n_x = {:e}, sin γ = {sin_g:e}",
                    n.x
                );
            }
        }
    }

    #[test]
    fn misses_just_outside_the_limb() {
        let d = 1e6;
        let origin = DVec3::new(0.0, 0.0, d);
        let sin_a = 1.0 / d;
        let tan_a = sin_a / (1.0 - sin_a * sin_a).sqrt();
        let dir = DVec3::new(tan_a * (1.0 + 1e-9), 0.0, -1.0).normalize();
        assert!(intersect_normal(origin, dir, 1.0).is_none());
        let dir = DVec3::new(tan_a * (1.0 - 1e-9), 0.0, -1.0).normalize();
        assert!(intersect_normal(origin, dir, 1.0).is_some());
    }
}
