//! The optics' point-spread function: kernels, the energy-conserving frame convolution, the
//! centre-pixel stencil, and the exact smoothed pixel weight for a Gaussian PSF.
//!
//! Units: pixel coordinates, the centre pixel is [−½, ½]². What a PSF moves is power (signal
//! electrons), never radiance: each source pixel's electrons are spread over its neighbours by
//! the pixel-to-pixel coupling c(m, n) = ∫∫ tri(u)·tri(v)·PSF(m + u, n + v) du dv, the PSF
//! convolved with the pixel box twice (tri(u) = max(0, 1 − |u|)): the fraction of a uniformly
//! lit pixel's light that lands in a pixel (m, n) away.
//!
//! **Light falling off the sensor is lost**, as on a real detector: the convolution keeps only
//! what lands on the frame and reports the rest ([`Convolved::off_sensor`]), so
//! Σ out + off_sensor = Σ in. Light that would scatter in from beyond the frame is not there
//! either (nothing outside the frame is rendered): pixels within the kernel radius of the edge
//! are biased low when the scene extends past the frame (the plateau), not otherwise.

use super::special::{bessel_j, erf, gl_rule, normal_cdf, normal_pdf};
use std::f64::consts::{PI, SQRT_2};

/// A square kernel of pixel-to-pixel couplings, radius r: (2r + 1)² weights, row-major from
/// (−r, −r), summing to 1 (renormalised after truncation).
#[derive(Debug, Clone, PartialEq)]
pub struct Kernel {
    /// Radius r \[pixels\]: the kernel spans −r..=r on each axis.
    pub radius: usize,
    /// The (2r + 1)² weights, row-major from (−r, −r).
    pub weights: Vec<f64>,
    /// The PSF energy beyond the kernel before renormalisation.
    pub truncated_energy: f64,
}

impl Kernel {
    /// Side length 2r + 1 \[pixels\].
    fn side(&self) -> usize {
        2 * self.radius + 1
    }

    /// c(m, n), |m|, |n| ≤ r.
    pub fn at(&self, m: i64, n: i64) -> f64 {
        let r = self.radius as i64;
        if m.abs() > r || n.abs() > r {
            return 0.0;
        }
        self.weights[((n + r) as usize) * self.side() + (m + r) as usize]
    }

    /// The identity (no PSF).
    pub fn delta() -> Kernel {
        Kernel {
            radius: 0,
            weights: vec![1.0],
            truncated_energy: 0.0,
        }
    }

    /// The separable Gaussian kernel of σ pixels, truncated where the 2-D energy outside is
    /// below `tol` (at least 1 pixel), renormalised.
    pub fn gaussian(sigma_px: f64, tol: f64) -> Kernel {
        let mut c = vec![gaussian_coupling_1d(0, sigma_px)];
        let mut tail = 1.0 - c[0];
        let mut m = 0;
        // 2-D energy outside the square ≈ 2·(1-D tail) for small tails.
        while m < 1 || 2.0 * tail > tol {
            m += 1;
            let cm = gaussian_coupling_1d(m, sigma_px);
            c.push(cm);
            tail -= 2.0 * cm;
            if m > 10_000 {
                break;
            }
        }
        let r = m as usize;
        let side = 2 * r + 1;
        let one_d: Vec<f64> = (0..side)
            .map(|i| c[(i as i64 - r as i64).unsigned_abs() as usize])
            .collect();
        let mut w = Vec::with_capacity(side * side);
        for &cy in &one_d {
            for &cx in &one_d {
                w.push(cx * cy);
            }
        }
        let s1: f64 = one_d.iter().sum();
        let sum = s1 * s1;
        for v in &mut w {
            *v /= sum;
        }
        Kernel {
            radius: r,
            weights: w,
            truncated_energy: (1.0 - sum).max(0.0),
        }
    }

    /// The Airy kernel for a circular aperture at f-number N and wavelength λ with pixel pitch
    /// p: PSF(r) = [2J₁(x)/x]²·π/(4b²) per pixel², x = πr/b, b = λN/p, r in pixels (first dark
    /// ring at r = 1.22·b). Each coupling is integrated by Gauss–Legendre on the four quadrants
    /// of its cell (the triangle weight has its kink on the cell's centre lines), with enough
    /// points for the rings crossing a cell. The energy beyond radius R is J₀² + J₁² at x = πR/b;
    /// the kernel stops where that is below `tol` or at `max_radius` pixels, whichever is
    /// smaller, and is renormalised: the Airy tail falls only as 1/r, so at tight tolerances the
    /// cap decides and `truncated_energy` says how much was dropped.
    pub fn airy(
        f_number: f64,
        wavelength_m: f64,
        pixel_pitch_m: f64,
        tol: f64,
        max_radius: usize,
    ) -> Kernel {
        let b = wavelength_m * f_number / pixel_pitch_m;
        let mut r = 1usize;
        while r < max_radius {
            let x = PI * r as f64 / b;
            let outside = bessel_j(0, x).powi(2) + bessel_j(1, x).powi(2);
            if outside < tol {
                break;
            }
            r += 1;
        }
        let side = 2 * r + 1;
        let ri = r as i64;
        // 20 Gauss points per panel, panels no wider than the ring period b.
        let (gx, gw) = gl_rule(20);
        let psf = |x: f64, y: f64| {
            let rr = (x * x + y * y).sqrt();
            let z = PI * rr / b;
            let a = if z < 1e-8 {
                1.0 - z * z / 8.0
            } else {
                2.0 * bessel_j(1, z) / z
            };
            a * a * PI / (4.0 * b * b)
        };
        // Quadrature of tri(u)tri(v)·PSF(m+u, n+v) on [−1,1]², in four quadrants; within a
        // quadrant, `sub` panels per axis so that each spans at most one ring period.
        let sub = ((1.0 / b).ceil() as usize).clamp(1, 64);
        let cell = |m: i64, n: i64| -> f64 {
            let mut s = 0.0;
            for qx in [-1.0, 1.0] {
                for qy in [-1.0, 1.0] {
                    for px in 0..sub {
                        for py in 0..sub {
                            let (ax, bx) = (px as f64 / sub as f64, (px + 1) as f64 / sub as f64);
                            let (ay, by) = (py as f64 / sub as f64, (py + 1) as f64 / sub as f64);
                            let (cx, hx) = (0.5 * (ax + bx), 0.5 * (bx - ax));
                            let (cy, hy) = (0.5 * (ay + by), 0.5 * (by - ay));
                            for (xi, wi) in gx.iter().zip(gw) {
                                let u = cx + hx * xi; // in [0, 1]
                                for (yj, wj) in gx.iter().zip(gw) {
                                    let v = cy + hy * yj;
                                    s += wi
                                        * wj
                                        * hx
                                        * hy
                                        * (1.0 - u)
                                        * (1.0 - v)
                                        * psf(m as f64 + qx * u, n as f64 + qy * v);
                                }
                            }
                        }
                    }
                }
            }
            s
        };
        // 8-fold symmetry: compute 0 ≤ n ≤ m ≤ r only.
        let mut w = vec![0.0; side * side];
        for m in 0..=ri {
            for n in 0..=m {
                let c = cell(m, n);
                for (a, bb) in [(m, n), (n, m)] {
                    for (sa, sb) in [(1, 1), (-1, 1), (1, -1), (-1, -1)] {
                        let (i, j) = ((sa * a + ri) as usize, (sb * bb + ri) as usize);
                        w[j * side + i] = c;
                    }
                }
            }
        }
        let sum: f64 = w.iter().sum();
        for v in &mut w {
            *v /= sum;
        }
        Kernel {
            radius: r,
            weights: w,
            truncated_energy: (1.0 - sum).max(0.0),
        }
    }
}

/// The fraction of a point source's power at the centre pixel's centre that the pixel
/// collects through the Airy pattern (b = λN/p pixels): ∫_{[−½,½]²} PSF, by Gauss–Legendre on
/// ring-sized panels of one quadrant (the pattern is symmetric).
pub fn airy_centre_fraction(f_number: f64, wavelength_m: f64, pixel_pitch_m: f64) -> f64 {
    let b = wavelength_m * f_number / pixel_pitch_m;
    let (gx, gw) = gl_rule(20);
    let sub = ((0.5 / b).ceil() as usize).clamp(1, 256);
    let h = 0.5 / sub as f64;
    let mut s = 0.0;
    for px in 0..sub {
        for py in 0..sub {
            let (cx, cy) = ((px as f64 + 0.5) * h, (py as f64 + 0.5) * h);
            for (xi, wi) in gx.iter().zip(gw) {
                let x = cx + 0.5 * h * xi;
                for (yj, wj) in gx.iter().zip(gw) {
                    let y = cy + 0.5 * h * yj;
                    let z = PI * (x * x + y * y).sqrt() / b;
                    let a = if z < 1e-8 {
                        1.0 - z * z / 8.0
                    } else {
                        2.0 * bessel_j(1, z) / z
                    };
                    s += wi * wj * 0.25 * h * h * a * a * PI / (4.0 * b * b);
                }
            }
        }
    }
    4.0 * s
}

/// h(z) = zΦ(z) + φ(z), the second antiderivative of φ; for z ≥ 0 returned as h(−z) = φ(z) −
/// z·Q(z) (= h(z) − z) so that the tails keep their digits.
fn h_neg(z: f64) -> f64 {
    // h(−z) for z ≥ 0
    normal_pdf(z) - z * normal_cdf(-z)
}

/// The 1-D pixel-to-pixel coupling of a Gaussian of σ pixels, m pixels away:
/// c(m) = ∫ tri(u)·g(m + u) du = σ·[h((m+1)/σ) − 2h(m/σ) + h((m−1)/σ)], written for m ≥ 1 with
/// h(−·) (the linear parts of h cancel exactly in the second difference) and for m = 0 as
/// 1 + 2σ·[h(−1/σ) − φ(0)].
pub fn gaussian_coupling_1d(m: i64, sigma: f64) -> f64 {
    let m = m.unsigned_abs() as f64;
    if m == 0.0 {
        return 1.0 + 2.0 * sigma * (h_neg(1.0 / sigma) - normal_pdf(0.0));
    }
    sigma * (h_neg((m + 1.0) / sigma) - 2.0 * h_neg(m / sigma) + h_neg((m - 1.0) / sigma))
}

/// The smoothed pixel weight of the centre pixel for a Gaussian PSF of σ pixels: the fraction
/// of a point source's power at (x, y) \[pixels\] that the centre pixel collects,
/// w(x, y) = ¼[erf((½ − x)/(σ√2)) + erf((½ + x)/(σ√2))]·[same in y].
pub fn gaussian_pixel_weight(x: f64, y: f64, sigma: f64) -> f64 {
    let s = sigma * SQRT_2;
    let wx = 0.5 * (erf((0.5 - x) / s) + erf((0.5 + x) / s));
    let wy = 0.5 * (erf((0.5 - y) / s) + erf((0.5 + y) / s));
    wx * wy
}

/// The exact centre-pixel fraction for a uniform disk of radius `rho` pixels centred at
/// (x0, y0), Gaussian PSF: (1/πρ²)∫_disk w dA, by Gauss–Legendre in polar coordinates about
/// the disk's centre (w is analytic, so the rule converges spectrally): `n` radial × 2n
/// angular panels' worth of 40-point rules is far past convergence for ρ ≲ σ.
pub fn gaussian_disk_fraction(x0: f64, y0: f64, rho: f64, sigma: f64) -> f64 {
    let (gx, gw) = gl_rule(40);
    let mut s = 0.0;
    for (ri, rw) in gx.iter().zip(gw) {
        let r = 0.5 * rho * (1.0 + ri);
        let mut ang = 0.0;
        for (ti, tw) in gx.iter().zip(gw) {
            let t = PI * (1.0 + ti);
            ang += tw * PI * gaussian_pixel_weight(x0 + r * t.cos(), y0 + r * t.sin(), sigma);
        }
        s += rw * 0.5 * rho * r * ang;
    }
    s / (PI * rho * rho)
}

/// A frame after the PSF, and the power that left it.
#[derive(Debug, Clone, PartialEq)]
pub struct Convolved {
    /// The convolved frame, row-major as the input.
    pub values: Vec<f64>,
    /// Σ in − Σ out: the power the PSF spread beyond the frame's edges.
    pub off_sensor: f64,
}

/// Convolve a `width`×`height` frame of power (row-major) with the kernel:
/// out(i, j) = Σ c(i − i', j − j')·in(i', j'), keeping what lands on the frame.
/// `off_sensor` is computed per source pixel as in·(1 − Σ of its couplings that land on the
/// frame), independently of the output sum.
pub fn convolve_frame(width: usize, height: usize, power: &[f64], kernel: &Kernel) -> Convolved {
    assert_eq!(power.len(), width * height);
    let r = kernel.radius as i64;
    let (w, h) = (width as i64, height as i64);
    let mut out = vec![0.0; width * height];
    let mut off = 0.0;
    for j in 0..h {
        for i in 0..w {
            let p = power[(j * w + i) as usize];
            if p == 0.0 {
                continue;
            }
            let mut landed = 0.0;
            for n in -r..=r {
                let jj = j + n;
                if jj < 0 || jj >= h {
                    continue;
                }
                for m in -r..=r {
                    let ii = i + m;
                    if ii < 0 || ii >= w {
                        continue;
                    }
                    let c = kernel.at(m, n);
                    out[(jj * w + ii) as usize] += c * p;
                    landed += c;
                }
            }
            off += p * (1.0 - landed);
        }
    }
    Convolved {
        values: out,
        off_sensor: off,
    }
}

/// The centre pixel's power after the PSF from its neighbours' power: Σ c(m, n)·P(m, n), with
/// `power_at(m, n)` the power of the pixel m columns right and n rows up of the centre. Exact
/// when the radiance is constant inside each pixel; [`gaussian_disk_fraction`] is the exact
/// form for a small uniform Moon.
pub fn centre_stencil<P: FnMut(i64, i64) -> f64>(kernel: &Kernel, mut power_at: P) -> f64 {
    let r = kernel.radius as i64;
    let mut s = 0.0;
    for n in -r..=r {
        for m in -r..=r {
            let c = kernel.at(m, n);
            if c != 0.0 {
                s += c * power_at(m, n);
            }
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gaussian_couplings_sum_to_one_and_match_quadrature() {
        for &s in &[0.3, 0.7, 2.0] {
            let total: f64 = (-60..=60).map(|m| gaussian_coupling_1d(m, s)).sum();
            assert!((total - 1.0).abs() < 1e-14, "σ={s}: {total}");
            // c(m) = ∫_{-1}^{1} (1−|u|) g(m+u) du by Gauss–Legendre on each half.
            for m in 0..4 {
                let (x, w) = gl_rule(40);
                let mut q = 0.0;
                for (xi, wi) in x.iter().zip(w) {
                    for sgn in [-1.0, 1.0] {
                        let u = 0.5 * (1.0 + xi) * sgn;
                        let z = (m as f64 + u) / s;
                        q += 0.5 * wi * (1.0 - u.abs()) * normal_pdf(z) / s;
                    }
                }
                let c = gaussian_coupling_1d(m, s);
                assert!((c - q).abs() < 1e-13, "σ={s} m={m}: {c} vs {q}");
            }
        }
    }

    #[test]
    fn airy_kernel_is_normalised_and_symmetric() {
        let k = Kernel::airy(2.8, 550e-9, 10e-6, 1e-3, 3);
        let sum: f64 = k.weights.iter().sum();
        assert!((sum - 1.0).abs() < 1e-14);
        assert_eq!(k.at(1, 2), k.at(-2, 1));
        assert_eq!(
            k.radius, 3,
            "the 1/r tail: 1e-3 needs ~10 px, the cap holds it at 3"
        );
        // Before renormalising, the 7×7 kernel held 1 − (energy beyond) of the PSF: between the
        // encircled energy outside r = 3.5 px (square ⊃ disk) and outside r = 3·√2·…, roughly
        // 2b/(π²r) ≈ 0.01.
        assert!(
            k.truncated_energy > 1e-3 && k.truncated_energy < 2e-2,
            "{}",
            k.truncated_energy
        );
        assert!(k.at(0, 0) > 0.7 && k.at(0, 0) < 0.95, "{}", k.at(0, 0));
    }

    #[test]
    fn airy_centre_fraction_is_bounded_by_the_encircled_energy() {
        // The box [−½, ½]² holds the disk of radius ½ and lies inside the disk of radius √½:
        // EE(½) ≤ fraction ≤ EE(√½), EE(r) = 1 − J₀²(x) − J₁²(x), x = πr/b.
        let (n, l, p) = (2.8, 550e-9, 10e-6);
        let b = l * n / p;
        let ee = |r: f64| {
            let x = PI * r / b;
            1.0 - bessel_j(0, x).powi(2) - bessel_j(1, x).powi(2)
        };
        let f = airy_centre_fraction(n, l, p);
        assert!(
            ee(0.5) <= f && f <= ee(0.5f64.sqrt()),
            "{} ≤ {f} ≤ {}",
            ee(0.5),
            ee(0.5f64.sqrt())
        );
    }
}
