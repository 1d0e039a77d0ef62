//! Brute-force pixel values by ray casting on a midpoint grid: the independent (slow) route
//! used by checks and tests. No part of the footprint quadrature is shared.

use crate::camera::regime::SphereView;
use crate::camera::{Rect, Weighting};
use crate::numeric::sum::compensated_sum;
use crate::scene::sphere::intersect_normal;
use crate::scene::surface::Surface;
use glam::DVec3;

/// Pixel value from an n×n midpoint grid of rays (unit sphere, camera at (0,0,1/sin α), f = 1).
pub fn grid_pixel_value(
    view: &SphereView,
    rect: &Rect,
    weighting: Weighting,
    surface: &Surface,
    sun: Option<DVec3>,
    n: usize,
) -> f64 {
    let camera = DVec3::new(0.0, 0.0, 1.0 / view.sin_alpha);
    let hx = (rect.x1 - rect.x0) / n as f64;
    let hy = (rect.y1 - rect.y0) / n as f64;
    let s = sun.unwrap_or(DVec3::Z);
    let mut rows = Vec::with_capacity(n);
    let mut wsum = Vec::with_capacity(n);
    for i in 0..n {
        let x = rect.x0 + (i as f64 + 0.5) * hx;
        let mut row = 0.0;
        let mut wr = 0.0;
        for j in 0..n {
            let y = rect.y0 + (j as f64 + 0.5) * hy;
            let w = weighting.weight(x * x + y * y);
            wr += w;
            let dir = DVec3::new(x, y, -1.0).normalize();
            if let Some(nrm) = intersect_normal(camera, dir, 1.0) {
                let mu = -nrm.dot(dir);
                let mu0 = nrm.dot(s);
                if !surface.is_sunlit() || mu0 > 0.0 {
                    row += w * surface.relative_radiance(mu0, mu);
                }
            }
        }
        rows.push(row);
        wsum.push(wr);
    }
    // the law's scale is applied once, after the sums: L·W itself would underflow or
    // overflow for radiance scales near the ends of the f64 range
    surface.max_radiance() * (compensated_sum(rows.into_iter()) / compensated_sum(wsum.into_iter()))
}

/// Pixel value by iterated Gauss–Legendre in Cartesian coordinates with ray casting: outer
/// x = ρ·sin β, inner y = c(x)·sin η on the chord |y| ≤ c(x) = √(ρ² − x²), so that the
/// square-root behaviour at the limb is smooth in (β, η); the outer range is split where the
/// limb crosses the pixel's horizontal edges. n nodes per panel in each direction.
///
/// A second route independent of the footprint quadrature (no polar coordinates, no ψ, no
/// azimuth breakpoints, no adaptivity). The terminator is not split: where it crosses the
/// pixel the rule converges algebraically, and the n vs n/2 difference says by how much.
pub fn iterated_pixel_value(fp: &crate::integrate::footprint::Footprint, n: usize) -> f64 {
    let (gx, gw) = crate::numeric::gauss_legendre::gauss_legendre(n);
    let view = fp.view;
    let rect = fp.rect;
    let rho = view.tan_alpha;
    let camera = DVec3::new(0.0, 0.0, 1.0 / view.sin_alpha);
    let s = fp.sun.unwrap_or(DVec3::Z);
    let xa = rect.x0.max(-rho);
    let xb = rect.x1.min(rho);
    if xb <= xa {
        return 0.0;
    }
    let mut cuts = vec![xa, xb];
    for y in [rect.y0, rect.y1] {
        if y.abs() < rho {
            let c = ((rho - y.abs()) * (rho + y.abs())).sqrt();
            for x in [-c, c] {
                if x > xa && x < xb {
                    cuts.push(x);
                }
            }
        }
    }
    cuts.sort_by(f64::total_cmp);
    let beta = |x: f64| (x / rho).clamp(-1.0, 1.0).asin();
    let mut panels = Vec::new();
    for w in cuts.windows(2) {
        let (b0, b1) = (beta(w[0]), beta(w[1]));
        let (bc, bh) = (0.5 * (b0 + b1), 0.5 * (b1 - b0));
        let mut outer = Vec::with_capacity(n);
        for i in 0..n {
            let b = bc + bh * gx[i];
            let (sb, cb) = b.sin_cos();
            let x = rho * sb;
            let c = rho * cb; // half chord
            let ya = rect.y0.max(-c);
            let yb = rect.y1.min(c);
            if yb <= ya {
                outer.push(0.0);
                continue;
            }
            let eta = |y: f64| (y / c).clamp(-1.0, 1.0).asin();
            let (e0, e1) = (eta(ya), eta(yb));
            let (ec, eh) = (0.5 * (e0 + e1), 0.5 * (e1 - e0));
            let mut inner = 0.0;
            for j in 0..n {
                let e = ec + eh * gx[j];
                let (se, ce) = e.sin_cos();
                let y = c * se;
                let dir = DVec3::new(x, y, -1.0).normalize();
                if let Some(nrm) = intersect_normal(camera, dir, 1.0) {
                    let mu0 = nrm.dot(s);
                    if !fp.surface.is_sunlit() || mu0 > 0.0 {
                        let lw = fp.weighting.weight(x * x + y * y)
                            * fp.surface.relative_radiance(mu0, -nrm.dot(dir));
                        inner += gw[j] * lw * c * ce;
                    }
                }
            }
            outer.push(gw[i] * inner * eh * rho * cb);
        }
        panels.push(compensated_sum(outer.into_iter()) * bh);
    }
    fp.surface.max_radiance()
        * (compensated_sum(panels.into_iter()) / fp.weighting.rect_integral(&rect))
}
