//! Sampling integrators of the pixel footprint — what a general renderer does: cast rays
//! through points of the pixel, shade each hit, average. Built on [`super::sampling`], with
//! the stable ray–sphere intersection of [`crate::scene::sphere`].

use super::footprint::{Footprint, PixelValue};
use super::method::Sampler;
use super::sampling::estimate_mean;
use crate::scene::sphere::intersect_normal;
use glam::DVec3;

/// (L/L_max)·W at image point (x, y) (f = 1), by ray casting; 0 off the disk and on the
/// night side. The law's shape L/L_max (never L itself) keeps the product of order W: L·W
/// underflows into the subnormals for L₀ = 1e-300 and a wide pixel (W ~ 1e-13 at its corners),
/// and 1/L_max overflows for a subnormal scale.
#[inline]
pub fn weighted_radiance(fp: &Footprint, camera: DVec3, sun: DVec3, x: f64, y: f64) -> f64 {
    let dir = DVec3::new(x, y, -1.0).normalize();
    match intersect_normal(camera, dir, 1.0) {
        None => 0.0,
        Some(n) => {
            let mu0 = n.dot(sun);
            if fp.surface.is_sunlit() && mu0 <= 0.0 {
                return 0.0;
            }
            fp.weighting.weight(x * x + y * y) * fp.surface.relative_radiance(mu0, -n.dot(dir))
        }
    }
}

/// The pixel value by sampler `kind` with `samples` rays.
pub fn sampled_value(
    fp: &Footprint,
    kind: Sampler,
    samples: u64,
    replicas: u32,
    seed: u64,
) -> PixelValue {
    let camera = DVec3::new(0.0, 0.0, 1.0 / fp.view.sin_alpha);
    let sun = fp.sun.unwrap_or(DVec3::Z);
    let r = fp.rect;
    let rect = r;
    let l_max = fp.surface.max_radiance();
    if l_max == 0.0 {
        return PixelValue::exact(0.0); // albedo 0: and L/L_max would be 0/0
    }
    let f = |x: f64, y: f64| weighted_radiance(fp, camera, sun, x, y);
    let e = estimate_mean(&f, rect, kind, samples, replicas, seed);
    // L_max × mean of (L/L_max)·W over the rectangle × area / ∫ W dA
    let scale = (r.x1 - r.x0) * (r.y1 - r.y0) / fp.weighting.rect_integral(&r);
    PixelValue {
        value: l_max * (e.mean * scale),
        error: l_max * (e.std_error * scale),
        evaluations: e.samples,
        converged: true,
    }
}
