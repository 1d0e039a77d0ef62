//! The pinhole camera and its pixels: rectangles on the image plane in units of the focal
//! length.

use super::Weighting;
use serde::Serialize;

/// An axis-aligned rectangle on the image plane, in units of the focal length.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rect {
    /// Left edge (x0 ≤ x1).
    pub x0: f64,
    /// Right edge.
    pub x1: f64,
    /// Bottom edge (y0 ≤ y1).
    pub y0: f64,
    /// Top edge.
    pub y1: f64,
}

impl Rect {
    /// The rectangle [x0, x1] × [y0, y1].
    pub const fn new(x0: f64, x1: f64, y0: f64, y1: f64) -> Self {
        Rect { x0, x1, y0, y1 }
    }

    /// The centre pixel [−u, u]².
    pub fn centred(u: f64) -> Rect {
        Rect {
            x0: -u,
            x1: u,
            y0: -u,
            y1: u,
        }
    }

    /// Whether the optical axis (the origin) lies in the closed rectangle.
    pub fn contains_origin(&self) -> bool {
        self.x0 <= 0.0 && self.x1 >= 0.0 && self.y0 <= 0.0 && self.y1 >= 0.0
    }

    /// Whether the rectangle is a square centred on the axis, as [`Rect::centred`] builds it.
    pub fn is_centred(&self) -> bool {
        self.x0 == -self.x1 && self.y0 == -self.y1 && self.x1 == self.y1
    }

    /// Smallest and largest distance from the axis (the origin) to a point of the rectangle.
    pub fn radius_range(&self) -> (f64, f64) {
        let cx = if self.x0 > 0.0 {
            self.x0
        } else if self.x1 < 0.0 {
            -self.x1
        } else {
            0.0
        };
        let cy = if self.y0 > 0.0 {
            self.y0
        } else if self.y1 < 0.0 {
            -self.y1
        } else {
            0.0
        };
        let fx = self.x0.abs().max(self.x1.abs());
        let fy = self.y0.abs().max(self.y1.abs());
        (cx.hypot(cy), fx.hypot(fy))
    }
}

/// The camera of a run: focal length, pixel pitch, resolution and weighting.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Camera {
    /// Focal length f \[m\].
    pub focal_length_m: f64,
    /// Pixel pitch: the side of a square pixel \[m\].
    pub pixel_pitch_m: f64,
    /// Image size in pixels, [width, height].
    pub resolution: [u32; 2],
    /// How a pixel weights the radiance over its area.
    pub weighting: Weighting,
}

impl Camera {
    /// u = a/f, the centre pixel's half pitch in units of the focal length.
    pub fn half_pitch(&self) -> f64 {
        0.5 * self.pixel_pitch_m / self.focal_length_m
    }

    /// The image-plane rectangle of pixel (i, j), counted from the top-left, f = 1.
    /// Column i grows with +x, row j grows with −y; the centre pixel is the centred square.
    pub fn pixel_rect(&self, i: u32, j: u32) -> Rect {
        let u = self.half_pitch();
        let ci = i as f64 - ((self.resolution[0] - 1) / 2) as f64;
        let cj = ((self.resolution[1] - 1) / 2) as f64 - j as f64;
        Rect {
            x0: (2.0 * ci - 1.0) * u,
            x1: (2.0 * ci + 1.0) * u,
            y0: (2.0 * cj - 1.0) * u,
            y1: (2.0 * cj + 1.0) * u,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Tensor Gauss–Legendre by composite midpoint: a brute-force second route to ∫ W dA.
    fn brute(w: Weighting, rect: &Rect, n: usize) -> f64 {
        let hx = (rect.x1 - rect.x0) / n as f64;
        let hy = (rect.y1 - rect.y0) / n as f64;
        let mut s = 0.0;
        for i in 0..n {
            for j in 0..n {
                let x = rect.x0 + (i as f64 + 0.5) * hx;
                let y = rect.y0 + (j as f64 + 0.5) * hy;
                s += w.weight(x * x + y * y);
            }
        }
        s * hx * hy
    }

    #[test]
    fn pixel_integrals_match_a_midpoint_sum() {
        // Midpoint error is O(h²): with n = 2000 on these smooth W, 1e-7 relative.
        for w in Weighting::ALL {
            for &u in &[1e-3, 0.1, 0.5, 2.0] {
                let r = Rect::centred(u);
                let exact = w.centre_pixel_integral(u);
                let b = brute(w, &r, 2000);
                assert!(
                    (b / exact - 1.0).abs() < 1e-7,
                    "{w:?} u={u}: {b} vs {exact}"
                );
            }
            let off = Rect {
                x0: 0.3,
                x1: 0.7,
                y0: -0.2,
                y1: 0.1,
            };
            let b = brute(w, &off, 2000);
            assert!(
                (b / w.rect_integral(&off) - 1.0).abs() < 1e-7,
                "{w:?} off-axis"
            );
        }
    }

    #[test]
    fn centre_pixel_rect_is_the_centred_square() {
        let cam = Camera {
            focal_length_m: 0.05,
            pixel_pitch_m: 1e-5,
            resolution: [5, 3],
            weighting: Weighting::Irradiance,
        };
        assert_eq!(cam.pixel_rect(2, 1), Rect::centred(1e-4));
    }
}
