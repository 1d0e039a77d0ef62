//! How a pixel weights the radiance over its area: irradiance (cos⁴θ), film area, solid angle.

use super::Rect;
use serde::{Deserialize, Serialize};

/// How a pixel turns radiance over its area into one value: value = ∫ L W dA / ∫ W dA.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default, Hash)]
#[serde(rename_all = "kebab-case")]
pub enum Weighting {
    /// W = cos⁴θ/f²: what a physical sensor integrates; equals the projected solid angle.
    #[default]
    Irradiance,
    /// W = 1: the box filter of pbrt and Mitsuba (mean radiance over film area).
    FilmArea,
    /// W = cos³θ/f²: mean radiance over the pixel's solid angle.
    SolidAngle,
}

impl Weighting {
    /// Every weighting, in declaration order.
    pub const ALL: [Weighting; 3] = [
        Weighting::Irradiance,
        Weighting::FilmArea,
        Weighting::SolidAngle,
    ];
    /// The configuration names, quoted and comma-separated, for error messages.
    pub const NAMES: &'static str = "\"irradiance\", \"film-area\", \"solid-angle\"";

    /// The configuration name: `"irradiance"`, `"film-area"` or `"solid-angle"`.
    pub fn as_str(self) -> &'static str {
        match self {
            Weighting::Irradiance => "irradiance",
            Weighting::FilmArea => "film-area",
            Weighting::SolidAngle => "solid-angle",
        }
    }

    /// W at image-plane radius² `r2` (f = 1).
    pub fn weight(self, r2: f64) -> f64 {
        let q = 1.0 + r2;
        match self {
            Weighting::Irradiance => 1.0 / (q * q),
            Weighting::FilmArea => 1.0,
            Weighting::SolidAngle => 1.0 / (q * q.sqrt()),
        }
    }

    /// ∫ W dA over the quadrant rectangle [0, x] × [0, y] (x, y ≥ 0, f = 1), closed forms:
    /// - irradiance: ½·[x/√(1+x²)·atan(y/√(1+x²)) + y/√(1+y²)·atan(x/√(1+y²))]
    /// - film-area: x·y
    /// - solid-angle: atan(x·y/√(1 + x² + y²))
    ///
    /// The function is odd in x and in y, so any rectangle follows by inclusion–exclusion.
    fn quadrant_integral(self, x: f64, y: f64) -> f64 {
        let sign = x.signum() * y.signum();
        let (x, y) = (x.abs(), y.abs());
        if x == 0.0 || y == 0.0 {
            return 0.0;
        }
        let v = match self {
            Weighting::Irradiance => {
                let sx = x.hypot(1.0);
                let sy = y.hypot(1.0);
                0.5 * (x / sx * (y / sx).atan() + y / sy * (x / sy).atan())
            }
            Weighting::FilmArea => x * y,
            Weighting::SolidAngle => (x * y / (1.0 + x * x + y * y).sqrt()).atan(),
        };
        sign * v
    }

    /// ∫ W dA over the centred square [−u, u]² (f = 1): G_pix = 4(u/s)·atan(u/s), s = √(u²+1)
    /// for irradiance; 4u² for film area; 4·atan(u²/√(2u² + 1)) for solid angle.
    pub fn centre_pixel_integral(self, u: f64) -> f64 {
        4.0 * self.quadrant_integral(u, u)
    }

    /// ∫ W dA over an arbitrary axis-aligned rectangle (f = 1), by inclusion–exclusion of the
    /// quadrant integrals. Exact for rectangles containing the axis; for a small rectangle far
    /// off axis the four terms cancel and lose relative digits (about ε·(r/size)²).
    pub fn rect_integral(self, rect: &Rect) -> f64 {
        self.quadrant_integral(rect.x1, rect.y1)
            - self.quadrant_integral(rect.x0, rect.y1)
            - self.quadrant_integral(rect.x1, rect.y0)
            + self.quadrant_integral(rect.x0, rect.y0)
    }
}
