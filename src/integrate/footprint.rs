//! Deterministic adaptive quadrature of a pixel's footprint on a sunlit (or any) sphere.
//!
//! The integral ∫_{pixel ∩ disk} L W dA is taken in polar coordinates about the image centre,
//! (φ, ψ), where φ is the azimuth on the image plane and ψ the emission angle at the hit
//! point (cos ψ = μ = n·v), related to the ray's angle θ from the axis by
//! sin θ = sin α · sin ψ. In ψ the limb is the fixed endpoint ψ = π/2 and μ = cos ψ is smooth
//! there: the square-root singularity of μ (and of μ₀) at the limb disappears, so Gauss–Kronrod
//! converges geometrically instead of bisecting toward the limb forever. The Jacobians are
//!
//! - irradiance:  W dA = sin²α · sin ψ · cos ψ dψ dφ
//! - solid angle: W dA = sin²α · sin ψ · cos ψ / cos θ dψ dφ
//! - film area:     dA = sin²α · sin ψ · cos ψ / cos⁴θ dψ dφ
//!
//! with cos²θ = cos²α + sin²α·cos²ψ (an identity with no cancellation). Above ψ = π/4 the
//! inner integral is taken in χ = π/2 − ψ (dχ = −dψ), so that near the limb (χ = 0)
//! cos ψ = sin χ keeps its relative digits, as sin ψ does below.
//!
//! For fixed φ the hit point lies at colatitude γ = ψ − θ from the sub-camera point, toward
//! azimuth φ, so μ₀ = sin γ·(s_x cos φ + s_y sin φ) + cos γ·s_z. The terminator's position
//! along the ray follows in closed form, and only the lit piece is integrated.
//!
//! The outer integrand F(φ) is smooth except where the region's shape changes; those azimuths
//! are found in closed form and passed as breakpoints: the rectangle's corners, the limb
//! crossing the rectangle's edges, the terminator crossing the edges (the intersection of two
//! planes with the sphere), and the terminator meeting the limb.

use crate::camera::regime::SphereView;
use crate::camera::{Rect, Weighting};
use crate::integrate::gauss_kronrod::{integrate, integrate_with_error, Estimate, Tolerance};
use crate::scene::surface::Surface;
use glam::DVec3;
use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};

/// One footprint integral: what is looked at and how.
#[derive(Debug, Clone, Copy)]
pub struct Footprint<'a> {
    /// The sphere as seen from the camera.
    pub view: SphereView,
    /// The pixel on the image plane, f = 1.
    pub rect: Rect,
    /// How the footprint is weighted over the pixel.
    pub weighting: Weighting,
    /// The surface's radiance model.
    pub surface: &'a Surface,
    /// Unit vector toward the sun in the camera frame (+z toward the camera); None when the
    /// surface is self-luminous.
    pub sun: Option<DVec3>,
}

/// A pixel value with its error estimate and cost.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PixelValue {
    /// Pixel value (weighted mean radiance) [W m⁻² sr⁻¹].
    pub value: f64,
    /// Estimated absolute error of `value`.
    pub error: f64,
    /// Radiance evaluations spent (0 for closed forms and empty pixels).
    pub evaluations: u64,
    /// Whether the integrator met its tolerance.
    pub converged: bool,
}

impl PixelValue {
    /// A closed-form value: no error, no evaluations, converged.
    pub fn exact(value: f64) -> PixelValue {
        PixelValue {
            value,
            error: 0.0,
            evaluations: 0,
            converged: true,
        }
    }
}

/// An emission angle ψ held as both ψ and χ = π/2 − ψ, each from its own atan2, so that
/// either keeps its relative digits: ψ near the image centre (a footprint a hair above the
/// surface has ψ ~ 1e-9), χ near the limb (a thin crescent at g = 179.999° lies wholly at
/// χ ~ 1e-5, where ψ ≈ π/2 resolves cos ψ only to 2e-16 absolute: 1e-12 relative error;
/// stress group "phase").
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Emission {
    pub(super) psi: f64,
    pub(super) chi: f64,
    /// tan(ψ/2) and tan(χ/2), the fixed rules' inner variables (`integrand_half_tan`), from
    /// (sin ψ, cos ψ) without a trigonometric call: s/(r + c) and c/(r + s), r = √(s² + c²).
    pub(super) u_psi: f64,
    pub(super) u_chi: f64,
}

/// tan(π/8) = √2 − 1: where the ψ and χ pieces meet (ψ = χ = π/4) in u = tan(x/2).
pub(super) const TAN_PI_8: f64 = std::f64::consts::SQRT_2 - 1.0;

impl Emission {
    const LIMB: Emission = Emission {
        psi: FRAC_PI_2,
        chi: 0.0,
        u_psi: 1.0,
        u_chi: 0.0,
    };

    /// From (sin ψ, cos ψ), or any positive multiples of them. The smaller of ψ and χ is
    /// taken by atan2 and the other as π/2 minus it: the larger (≥ π/4) keeps its relative
    /// digits so (one rounding of π/2), and each is used only where it is the precise one
    /// (`less`, `emission_pieces`); one atan2 instead of two (they were a fifth of a sunlit
    /// frame's time).
    pub(super) fn new(sin_psi: f64, cos_psi: f64) -> Emission {
        // √(s² + c²) (hypot was a tenth of a sunlit frame's time); hypot only where the
        // squares could underflow (s² + c² = sin²α for the radii of `psi_of_r`)
        let ss = sin_psi * sin_psi + cos_psi * cos_psi;
        let r = if ss > 1e-280 {
            ss.sqrt()
        } else {
            sin_psi.hypot(cos_psi)
        };
        let (u_psi, u_chi) = (sin_psi / (r + cos_psi), cos_psi / (r + sin_psi));
        if sin_psi <= cos_psi {
            let psi = sin_psi.atan2(cos_psi);
            Emission {
                psi,
                chi: FRAC_PI_2 - psi,
                u_psi,
                u_chi,
            }
        } else {
            let chi = cos_psi.atan2(sin_psi);
            Emission {
                psi: FRAC_PI_2 - chi,
                chi,
                u_psi,
                u_chi,
            }
        }
    }

    /// ψ order, compared in whichever form is the more precise.
    pub(super) fn less(self, o: Emission) -> bool {
        if self.psi < FRAC_PI_4 || o.psi < FRAC_PI_4 {
            self.psi < o.psi
        } else {
            self.chi > o.chi
        }
    }

    fn min(self, o: Emission) -> Emission {
        if o.less(self) {
            o
        } else {
            self
        }
    }

    fn max(self, o: Emission) -> Emission {
        if self.less(o) {
            o
        } else {
            self
        }
    }
}

/// Geometry along one azimuth: the ψ range inside the rectangle and the disk that is lit.
pub(super) struct Ray {
    /// The ψ interval to integrate, if any.
    pub(super) piece: Option<(Emission, Emission)>,
    /// s_x cos φ + s_y sin φ (the sun's component along the azimuth).
    pub(super) b: f64,
}

/// The lit ψ interval [a, b] as at most two pieces, (lo, hi, in χ): ψ below π/4 is
/// integrated in ψ, above it in χ = π/2 − ψ (see `Emission`), each where it keeps its digits.
pub(super) fn emission_pieces(a: Emission, b: Emission) -> impl Iterator<Item = (f64, f64, bool)> {
    let below = (a.psi < FRAC_PI_4).then(|| (a.psi, b.psi.min(FRAC_PI_4), false));
    let above = (b.psi > FRAC_PI_4).then(|| (b.chi, a.chi.min(FRAC_PI_4), true));
    below.into_iter().chain(above)
}

/// As [`emission_pieces`], each piece's ends in u = tan(x/2) (the fixed rules' variable).
pub(super) fn emission_pieces_u(
    a: Emission,
    b: Emission,
) -> impl Iterator<Item = (f64, f64, bool)> {
    let below = (a.psi < FRAC_PI_4).then(|| (a.u_psi, b.u_psi.min(TAN_PI_8), false));
    let above = (b.psi > FRAC_PI_4).then(|| (b.u_chi, a.u_chi.min(TAN_PI_8), true));
    below.into_iter().chain(above)
}

impl<'a> Footprint<'a> {
    pub(super) fn rho(&self) -> f64 {
        self.view.tan_alpha
    }

    /// ψ at image radius r ≤ ρ: sin ψ = sin θ / sin α with sin θ = r/√(1+r²), and
    /// cos ψ = √((ρ−r)(ρ+r) / ((1+r²)(1+ρ²))) / sin α (no cancellation near the limb).
    pub(super) fn psi_of_r(&self, r: f64) -> Emission {
        let rho = self.rho();
        if r >= rho {
            return Emission::LIMB;
        }
        let q = 1.0 + r * r;
        // both over the common factor 1/sin α
        let sin_psi = r / q.sqrt();
        let cos_psi = ((rho - r) * (rho + r) / (q * (1.0 + rho * rho))).sqrt();
        Emission::new(sin_psi, cos_psi)
    }

    /// Image-plane radii [r_in, r_out] where the ray of azimuth φ is inside the rectangle
    /// (slab clipping), or None.
    pub(super) fn clip(&self, phi: f64) -> Option<(f64, f64)> {
        let (s, c) = phi.sin_cos();
        let mut lo = 0.0f64;
        let mut hi = f64::INFINITY;
        for (d, a, b) in [
            (c, self.rect.x0, self.rect.x1),
            (s, self.rect.y0, self.rect.y1),
        ] {
            if d == 0.0 {
                if a > 0.0 || b < 0.0 {
                    return None;
                }
            } else {
                let (t1, t2) = (a / d, b / d);
                let (t1, t2) = if t1 < t2 { (t1, t2) } else { (t2, t1) };
                lo = lo.max(t1);
                hi = hi.min(t2);
            }
        }
        (hi > lo).then_some((lo, hi))
    }

    pub(super) fn ray(&self, phi: f64) -> Ray {
        let mut ray = Ray {
            piece: None,
            b: 0.0,
        };
        let Some((r_in, r_out)) = self.clip(phi) else {
            return ray;
        };
        let rho = self.rho();
        if r_in >= rho {
            return ray;
        }
        let psi_a = self.psi_of_r(r_in);
        let psi_b = self.psi_of_r(r_out.min(rho));
        if !psi_a.less(psi_b) {
            return ray;
        }
        let Some(s) = self.sun.filter(|_| self.surface.is_sunlit()) else {
            ray.piece = Some((psi_a, psi_b));
            return ray;
        };
        let (sp, cp) = phi.sin_cos();
        let b = s.x * cp + s.y * sp;
        ray.b = b;
        // μ₀(γ) = b sin γ + s_z cos γ; its zero γ_t in [0, π) and which side is lit. γ_t is
        // carried as η_t = π/2 − γ_t (atan2(−b, s_z) or atan2(b, −s_z)): near the limb
        // (γ_max = π/2 − α) the terminator's distance from it, η_t − α, is then a difference
        // of two small accurate angles, not of two angles ≈ π/2 (which cost 1e-12 relative
        // on the thin crescent at g = 179.999°, d/R = 1e12; stress group "phase").
        let alpha = self.view.angular_radius_rad();
        let (eta_t, lit_below) = if s.z >= 0.0 {
            ((-b).atan2(s.z), true)
        } else {
            (b.atan2(-s.z), false)
        };
        let visible = eta_t > alpha; // γ_t < γ_max
        let psi_t = if visible {
            // tan ψ = sin γ/(cos γ − sin α) = cos η/(sin η − sin α), the denominator as
            // 2·cos((η + α)/2)·sin((η − α)/2)
            let den = 2.0 * (0.5 * (eta_t + alpha)).cos() * (0.5 * (eta_t - alpha)).sin();
            Emission::new(eta_t.cos(), den)
        } else {
            Emission::LIMB
        };
        let (lo, hi) = if lit_below {
            (psi_a, psi_b.min(psi_t))
        } else {
            (psi_a.max(psi_t), psi_b)
        };
        // A terminator beyond the limb with the near side dark: nothing lit on this ray.
        let lit = lit_below || visible;
        if lit && lo.less(hi) {
            ray.piece = Some((lo, hi));
        }
        ray
    }

    /// The integrand in ψ along azimuth φ (given sin ψ and cos ψ), scaled to be of order one: L(μ₀, μ)/L_max times
    /// the Jacobian of the weighting divided by sin²α. The scales are put back once, in
    /// [`Footprint::pixel_value`]: L·sin²α itself underflows into the subnormals (losing
    /// digits) for L₀ = 1e-300 and a 1e-9 pixel, and L/cos⁴θ overflows for L₀ = 1e300 and
    /// a pixel 90° wide (stress table, group "radiance").
    #[inline]
    fn integrand(&self, sin_psi: f64, cos_psi: f64, b: f64, sz: f64) -> f64 {
        let sa = self.view.sin_alpha;
        let ca = self.view.cos_alpha;
        let cos_psi = cos_psi.max(0.0);
        let sin_theta = sa * sin_psi;
        let cos_theta = (ca * ca + sa * sa * cos_psi * cos_psi).sqrt();
        let radiance = if self.surface.is_sunlit() {
            // γ = ψ − θ. sin γ = sin ψ cos θ − cos ψ sin θ cancels when the camera is a hair
            // above the surface (γ ≈ θ·(d − R)/R ≪ ψ: 6 digits lost at d/R = 1 + 1e-6, 12 at
            // 1 + 1e-12; stress group "phase", g = 90°). With sin θ = sin α sin ψ and
            // cos²θ − sin²α cos²ψ = cos²α it is sin ψ·cos²α/(cos θ + sin α cos ψ): no
            // subtraction. cos γ = cos ψ cos θ + sin ψ sin θ adds positive terms.
            let sin_gamma = sin_psi * (ca * ca) / (cos_theta + sa * cos_psi);
            let cos_gamma = cos_psi * cos_theta + sin_psi * sin_theta;
            let mu0 = b * sin_gamma + sz * cos_gamma;
            self.surface.relative_radiance(mu0, cos_psi)
        } else {
            self.surface.relative_radiance(1.0, cos_psi)
        };
        let jac = sin_psi * cos_psi;
        let jac = match self.weighting {
            Weighting::Irradiance => jac,
            Weighting::SolidAngle => jac / cos_theta,
            Weighting::FilmArea => {
                let c2 = cos_theta * cos_theta;
                jac / (c2 * c2)
            }
        };
        radiance * jac
    }

    /// (μ₀, μ) at x = ψ (`in_chi` false) or x = χ = π/2 − ψ (`in_chi` true) along an azimuth
    /// with sun component `b` (as `integrand`; for the fixed rules' grading near the limb).
    pub(super) fn mu_pair_at(&self, x: f64, in_chi: bool, b: f64, sz: f64) -> (f64, f64) {
        let (s, c) = x.sin_cos();
        let (sin_psi, cos_psi) = if in_chi { (c, s) } else { (s, c) };
        let sa = self.view.sin_alpha;
        let ca = self.view.cos_alpha;
        let cos_psi = cos_psi.max(0.0);
        let cos_theta = (ca * ca + sa * sa * cos_psi * cos_psi).sqrt();
        let sin_gamma = sin_psi * (ca * ca) / (cos_theta + sa * cos_psi);
        let cos_gamma = cos_psi * cos_theta + sin_psi * sa * sin_psi;
        (b * sin_gamma + sz * cos_gamma, cos_psi)
    }

    /// Azimuths at which F(φ) has a kink, within [lo, hi].
    ///
    /// For a rectangle that contains the whole disk (`whole_disk`) only the terminator
    /// meeting the limb can be one: the corners and edges lie outside the outline, and no
    /// point of the sphere images onto an edge.
    pub(super) fn breakpoints(&self, lo: f64, hi: f64, whole_disk: bool) -> Vec<f64> {
        let r = &self.rect;
        let rho = self.rho();
        let mut pts = vec![lo, hi];
        let mut push = |p: f64| {
            // bring p into [lo, hi] modulo 2π
            for k in [-2.0, 0.0, 2.0] {
                let q = p + k * PI;
                if q > lo && q < hi {
                    pts.push(q);
                }
            }
        };
        for (x, y) in [(r.x0, r.y0), (r.x1, r.y0), (r.x1, r.y1), (r.x0, r.y1)] {
            if !whole_disk && (x != 0.0 || y != 0.0) {
                push(y.atan2(x));
            }
        }
        // the limb crossing the edges
        for (e, a, b, vertical) in [
            (r.x0, r.y0, r.y1, true),
            (r.x1, r.y0, r.y1, true),
            (r.y0, r.x0, r.x1, false),
            (r.y1, r.x0, r.x1, false),
        ] {
            if e.abs() < rho {
                let w = ((rho - e.abs()) * (rho + e.abs())).sqrt();
                for t in [-w, w] {
                    if t >= a && t <= b {
                        push(if vertical { t.atan2(e) } else { e.atan2(t) });
                    }
                }
            }
        }
        if let Some(s) = self.sun.filter(|_| self.surface.is_sunlit()) {
            self.terminator_breakpoints(s, &mut push);
        }
        pts.sort_by(f64::total_cmp);
        pts.dedup_by(|a, b| (*a - *b).abs() <= 4.0 * f64::EPSILON * (1.0 + b.abs()));
        pts
    }

    /// Every image point (x, y) where the visible terminator (the great circle s·X = 0)
    /// crosses an edge of the rectangle, ends included. Unit sphere, camera at (0, 0, D),
    /// D = 1/sin α; a point X on the sphere images to (X_x, X_y)/(D − X_z).
    pub(super) fn terminator_edge_crossings(&self, s: DVec3, found: &mut impl FnMut(f64, f64)) {
        let sa = self.view.sin_alpha;
        let d = 1.0 / sa;
        let r = &self.rect;
        // edges x = e: X_x + e X_z = e D;  edges y = e: X_y + e X_z = e D
        for (e, a, b, vertical) in [
            (r.x0, r.y0, r.y1, true),
            (r.x1, r.y0, r.y1, true),
            (r.y0, r.x0, r.x1, false),
            (r.y1, r.x0, r.x1, false),
        ] {
            let n1 = if vertical {
                DVec3::new(1.0, 0.0, e)
            } else {
                DVec3::new(0.0, 1.0, e)
            };
            let c1 = e * d;
            let u = n1.cross(s);
            let uu = u.length_squared();
            if uu < 1e-300 {
                continue;
            }
            let p0 = (n1 * s.length_squared() - s * n1.dot(s)) * (c1 / uu);
            let disc = 1.0 - p0.length_squared();
            if disc < 0.0 {
                continue;
            }
            let lam = disc.sqrt() / uu.sqrt();
            for x in [p0 + u * lam, p0 - u * lam] {
                if x.z <= sa {
                    continue; // on the far side of the limb
                }
                let den = d - x.z;
                let (ix, iy) = (x.x / den, x.y / den);
                let t = if vertical { iy } else { ix };
                if t >= a && t <= b {
                    found(ix, iy);
                }
            }
        }
    }

    /// Where the terminator (the great circle s·X = 0) crosses the rectangle's edges and
    /// meets the limb. Unit sphere, camera at (0, 0, D), D = 1/sin α; a point X on the sphere
    /// images to (X_x, X_y)/(D − X_z).
    fn terminator_breakpoints(&self, s: DVec3, push: &mut impl FnMut(f64)) {
        let sa = self.view.sin_alpha;
        let ca = self.view.cos_alpha;
        self.terminator_edge_crossings(s, &mut |ix, iy| push(iy.atan2(ix)));
        // terminator meets the limb: cos α (s_x cos φ + s_y sin φ) = −s_z sin α
        let (aa, bb, cc) = (s.x * ca, s.y * ca, -s.z * sa);
        let m = aa.hypot(bb);
        if m > 0.0 && cc.abs() <= m {
            let base = bb.atan2(aa);
            let off = (cc / m).acos();
            push(base + off);
            push(base - off);
        }
    }

    /// The azimuth range to integrate and the multiplicity from symmetry.
    pub(super) fn azimuth_range(&self) -> (f64, f64, f64) {
        let r = &self.rect;
        let sun_y0 = self.sun.is_none_or(|s| s.y == 0.0) || !self.surface.is_sunlit();
        let radial = self.sun.is_none_or(|s| s.x == 0.0 && s.y == 0.0) || !self.surface.is_sunlit();
        if r.contains_origin() {
            if r.is_centred() && radial {
                return (0.0, FRAC_PI_4, 8.0); // 8-fold symmetry of the square
            }
            if r.y0 == -r.y1 && sun_y0 {
                return (0.0, PI, 2.0); // mirror symmetry y → −y
            }
            return (-PI, PI, 1.0);
        }
        // the rectangle seen from the origin spans less than π: corner angles about its centre
        let cphi = (0.5 * (r.y0 + r.y1)).atan2(0.5 * (r.x0 + r.x1));
        let mut lo = f64::INFINITY;
        let mut hi = f64::NEG_INFINITY;
        for (x, y) in [(r.x0, r.y0), (r.x1, r.y0), (r.x1, r.y1), (r.x0, r.y1)] {
            let mut d = y.atan2(x) - cphi;
            if d > PI {
                d -= 2.0 * PI;
            } else if d < -PI {
                d += 2.0 * PI;
            }
            lo = lo.min(d);
            hi = hi.max(d);
        }
        (cphi + lo, cphi + hi, 1.0)
    }

    /// ∫_{pixel ∩ disk} L W dA (f = 1) to relative tolerance `rel_tol`. For values near the
    /// ends of the f64 range prefer [`Footprint::pixel_value`], which never forms this
    /// product of scales.
    pub fn integral(&self, rel_tol: f64) -> Estimate {
        let scale = self.surface.max_radiance();
        if scale == 0.0 {
            return Estimate {
                converged: true,
                ..Estimate::default()
            };
        }
        let e = self.scaled_integral(rel_tol, false);
        let k = scale * self.view.sin_alpha * self.view.sin_alpha;
        Estimate {
            value: e.value * k,
            error: e.error * k,
            ..e
        }
    }

    /// The integrand at x = ψ (`in_chi` false) or x = χ = π/2 − ψ (`in_chi` true).
    #[inline]
    pub(super) fn integrand_at(&self, x: f64, in_chi: bool, b: f64, sz: f64) -> f64 {
        let (s, c) = x.sin_cos();
        if in_chi {
            self.integrand(c, s, b, sz)
        } else {
            self.integrand(s, c, b, sz)
        }
    }

    /// The integrand in u = tan(x/2), x = ψ (`in_chi` false) or x = χ (`in_chi` true), times
    /// dx/du = 2/(1 + u²): sin x = 2u/(1 + u²) and cos x = (1 − u²)/(1 + u²) need no
    /// trigonometric call (the fixed rules' inner variable; x ≤ π/4, so u ≤ tan(π/8) and
    /// neither form cancels). The map's poles u = ±i lie far from [0, tan(π/8)] (Bernstein
    /// parameter ≈ 9.8 for the whole range), so the rule's convergence is kept.
    #[inline]
    pub(super) fn integrand_half_tan(&self, u: f64, in_chi: bool, b: f64, sz: f64) -> f64 {
        let den = 1.0 / (1.0 + u * u);
        let (s, c) = (2.0 * u * den, (1.0 - u * u) * den);
        let f = if in_chi {
            self.integrand(c, s, b, sz)
        } else {
            self.integrand(s, c, b, sz)
        };
        f * (2.0 * den)
    }

    /// The inner integral along one azimuth: ∫ (L/scale)(W dA/dψ dφ)/sin²α dψ over the lit part
    /// of the ray, ψ below π/4 in ψ and above it in χ = π/2 − ψ (see `Emission`). Returns
    /// (value, error, evaluations, converged).
    pub(super) fn ray_integral(&self, ray: &Ray, sz: f64, tol: Tolerance) -> (f64, f64, u64, bool) {
        let Some((a, b)) = ray.piece else {
            return (0.0, 0.0, 0, true);
        };
        let (mut value, mut error, mut evals, mut converged) = (0.0, 0.0, 0u64, true);
        for (lo, hi, in_chi) in emission_pieces(a, b) {
            // Laws with μ in the denominator (Lommel–Seeliger, lunar-Lambert) change on the
            // scale χ ~ μ₀ ~ sin α at the limb: a layer far narrower than the first
            // Gauss–Kronrod panel from afar, which both rules miss alike (7e-10 of the whole
            // disk at d/R = 5e4 with an estimate of 1e-17; issue #12's body-irradiance check).
            // Breakpoints graded from sin α/4 toward the limb.
            let mut pts = vec![lo, hi];
            if in_chi && lo == 0.0 && self.surface.is_sunlit() && self.surface.depends_on_mu() {
                let mut h = 0.25 * self.view.sin_alpha;
                while h < hi {
                    pts.push(h);
                    h *= 2.0;
                }
                pts.sort_by(f64::total_cmp);
            }
            let e = integrate(|x: f64| self.integrand_at(x, in_chi, ray.b, sz), &pts, tol);
            evals += e.evaluations;
            converged &= e.converged;
            value += e.value;
            error += e.error;
        }
        // The tolerance is the ray's, not each piece's: a sliver piece (the lit interval ends
        // a hair beyond ψ = π/4, so the χ piece is ~1e-9 wide at the terminator, where
        // L ∝ μ₀ is all rounding) cannot meet a relative tolerance of its own, but its
        // error is counted in `error`; the ray has converged when the sum meets the tolerance
        // (issue #12: frame 1,176,957 of sunlit-frames with 3,000,000 frames).
        let converged = converged || error <= tol.rel * value.abs() + tol.abs;
        (value, error, evals, converged)
    }

    /// ∫_{pixel ∩ disk} (L/scale) W dA / sin²α: every factor of order one.
    pub(super) fn scaled_integral(&self, rel_tol: f64, whole_disk: bool) -> Estimate {
        let (lo, hi, mult) = self.azimuth_range();
        let breaks = self.breakpoints(lo, hi, whole_disk);
        let inner_tol = Tolerance {
            rel: (0.1 * rel_tol).max(2.0 * f64::EPSILON),
            abs: 0.0,
            max_panels: 100,
        };
        let mut inner_evals = 0u64;
        let mut all_inner_converged = true;
        let sz = self.sun.map_or(1.0, |s| s.z);
        let outer = integrate_with_error(
            |phi| {
                let ray = self.ray(phi);
                let (v, e, n, c) = self.ray_integral(&ray, sz, inner_tol);
                inner_evals += n;
                all_inner_converged &= c;
                (v, e)
            },
            &breaks,
            Tolerance {
                rel: rel_tol,
                abs: 0.0,
                max_panels: 400,
            },
        );
        Estimate {
            value: outer.value * mult,
            error: outer.error * mult,
            evaluations: inner_evals,
            converged: outer.converged && all_inner_converged,
        }
    }

    /// ∫_{pixel ∩ disk} L W dA (f = 1) by one fixed tensor Gauss–Legendre rule (`nodes`,
    /// `weights` on [−1, 1]) on each azimuth panel between the breakpoints of
    /// [`Self::integral`] and on each ray's lit ψ interval (split at π/4 into ψ and χ = π/2 − ψ
    /// as the adaptive rule does). Every panel is smooth there (the limb is a fixed endpoint
    /// in ψ, the terminator an endpoint of the lit piece) but for a √ at a panel end where the
    /// limb meets an edge, which a cubic change of variable in φ removes; so the rule
    /// converges fast with the number of nodes, and two rules compared give an error estimate
    /// at a fraction of the nested adaptive cost (the full frames do this).
    /// Returns the integral and the radiance evaluations.
    pub fn fixed_rule_integral(&self, nodes: &[f64], weights: &[f64]) -> (f64, u64) {
        let scale = self.surface.max_radiance();
        if scale == 0.0 {
            return (0.0, 0);
        }
        let (lo, hi, mult) = self.azimuth_range();
        let breaks = self.breakpoints(lo, hi, false);
        let sz = self.sun.map_or(1.0, |s| s.z);
        let mut total = 0.0;
        let mut evaluations = 0u64;
        // one fixed rule over [x0, x1] of f(sin ψ, cos ψ) given the variable's (sin, cos) map
        let rule = |x0: f64, x1: f64, f: &dyn Fn(f64) -> f64| {
            let (c, h) = (0.5 * (x0 + x1), 0.5 * (x1 - x0));
            nodes
                .iter()
                .zip(weights)
                .map(|(y, w)| w * f(c + h * y))
                .sum::<f64>()
                * h
        };
        for w in breaks.windows(2) {
            let (c, h) = (0.5 * (w[0] + w[1]), 0.5 * (w[1] - w[0]));
            let mut panel = 0.0;
            for (t, wt) in nodes.iter().zip(weights) {
                // φ = c + h·t(3 − t²)/2: dφ/dt vanishes at both panel ends, which turns the
                // √ behaviour of F(φ) where the limb meets an edge into an analytic one
                let xi = 0.5 * t * (3.0 - t * t);
                let wi = wt * 1.5 * (1.0 - t * t);
                let ray = self.ray(c + h * xi);
                let Some((a, b)) = ray.piece else {
                    continue;
                };
                let mut inner = 0.0;
                for (lo, hi, in_chi) in emission_pieces(a, b) {
                    inner += rule(lo, hi, &|x: f64| self.integrand_at(x, in_chi, ray.b, sz));
                    evaluations += nodes.len() as u64;
                }
                panel += wi * inner;
            }
            total += panel * h;
        }
        let k = scale * self.view.sin_alpha * self.view.sin_alpha;
        (total * mult * k, evaluations)
    }

    /// The pixel value: the integral divided by ∫_pixel W dA, with the cases that need no
    /// quadrature left out (pixel off the disk: 0, no rays; uniform surface wholly on the
    /// disk: L₀), and a sunlit pixel wholly on the disk's day side by the interior rule in
    /// image-plane coordinates (`integrate::footprint_interior`).
    pub fn pixel_value(&self, rel_tol: f64) -> PixelValue {
        let (r_min, r_max) = self.rect.radius_range();
        let rho = self.rho();
        if r_min >= rho {
            return PixelValue::exact(0.0);
        }
        if r_max <= rho {
            if let Some(l0) = self.surface.uniform_radiance() {
                return PixelValue::exact(l0);
            }
        }
        // a sunlit pixel wholly on the disk and on the day side: the interior rule in (x, y)
        // (integrate::footprint_interior), else the polar path with its evaluations counted
        // (a ratio law on the centred pixel goes to the arcs path of `quadrature_value`: one
        // 1-D integral beats the interior rule's tensor there)
        let spent = if self.arcs_take_pixel() {
            0
        } else {
            match self.interior_value(rel_tol) {
                Ok(p) => return p,
                Err(spent) => spent,
            }
        };
        let mut p = self.quadrature_value(rel_tol);
        p.evaluations += spent;
        p
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::integrate::exact::coverage;
    use crate::scene::Sun;

    fn view_for(k: f64, u: f64) -> SphereView {
        let rho: f64 = k * u;
        SphereView::new(1.0, (1.0 + 1.0 / (rho * rho)).sqrt())
    }

    #[test]
    fn quadrature_of_a_uniform_sphere_matches_the_closed_forms() {
        // Tolerance: the requested 1e-11 relative, and the error estimate must cover the truth.
        let surface = Surface::Uniform {
            radiance_w_m2_sr: 1.0,
        };
        for w in Weighting::ALL {
            for &u in &[1e-7, 1e-2, 0.5, 2.0] {
                for &k in &[0.3, 0.999, 1.0001, 1.2, 1.41, 1.4143, 5.0] {
                    let fp = Footprint {
                        view: view_for(k, u),
                        rect: Rect::centred(u),
                        weighting: w,
                        surface: &surface,
                        sun: None,
                    };
                    let q = fp.pixel_value(1e-11);
                    let e = coverage(w, u, &fp.view);
                    let err = (q.value - e).abs();
                    assert!(err <= 1e-11 * e, "{w:?} u={u} k={k}: {} vs {e}", q.value);
                    assert!(
                        err <= q.error.max(4.0 * f64::EPSILON * e),
                        "{w:?} u={u} k={k}: err {err} > estimate {}",
                        q.error
                    );
                }
            }
        }
    }

    #[test]
    fn extreme_radiance_scales_neither_underflow_nor_overflow() {
        // Regressions (stress group "radiance"): L₀ = 1e-300 on a 1e-9 pixel made L·sin²α ~
        // 1e-318, a subnormal with 5 digits (2.9e-6 relative error); L₀ = 1e300 on a pixel
        // 90° wide made L/cos⁴θ overflow to ∞ and the value NaN. The value is linear in L₀.
        for w in Weighting::ALL {
            for &(u, k) in &[(1e-9, 1.2), (2.0, 1.2), (1e3, 0.7)] {
                let view = view_for(k, u);
                let unit = Surface::Uniform {
                    radiance_w_m2_sr: 1.0,
                };
                let value = |s: &Surface| {
                    Footprint {
                        view,
                        rect: Rect::centred(u),
                        weighting: w,
                        surface: s,
                        sun: None,
                    }
                    .pixel_value(1e-12)
                    .value
                };
                let one = value(&unit);
                for l0 in [1e-300, 1e300] {
                    let s = Surface::Uniform {
                        radiance_w_m2_sr: l0,
                    };
                    let v = value(&s);
                    assert!(
                        (v / (l0 * one) - 1.0).abs() < 1e-14,
                        "{w:?} u={u} L0={l0:e}: {v:e} vs {:e}",
                        l0 * one
                    );
                }
            }
        }
    }

    #[test]
    fn a_tiny_footprint_at_half_phase_keeps_its_digits_near_the_surface() {
        // Regression (stress group "phase"): at g = 90° the value is the mean of μ₀ =
        // sin γ·cos φ ~ 1e-21 over a 1e-9 pixel; sin γ = sin ψ cos θ − cos ψ sin θ lost
        // 12 digits at d/R = 1 + 1e-12. Far-field check of the same formula: with the
        // footprint tiny, sin γ ≈ (d − R)·tan θ, so value ≈ (A E/π)·(d−R)/R·⟨x⁺⟩ with
        // ⟨x⁺⟩ = u/4 the mean of max(0, x) over [−u, u]² (irradiance weighting ≈ 1 here).
        let surface = Surface::Lambertian {
            albedo: 1.0,
            irradiance_w_m2: PI,
        };
        let sun = Sun {
            irradiance_w_m2: PI,
            phase_angle_deg: 90.0,
        }
        .direction();
        let u = 1e-9;
        for &h in &[1e-12, 1e-6] {
            let d = 1.0 + h;
            let dm1 = d - 1.0; // exact (Sterbenz); not 1e-12: 1 + 1e-12 rounds
            let fp = Footprint {
                view: SphereView::new(1.0, d),
                rect: Rect::centred(u),
                weighting: Weighting::Irradiance,
                surface: &surface,
                sun: Some(sun),
            };
            let v = fp.pixel_value(1e-12).value;
            let approx = dm1 * u / 4.0;
            // the approximation's own error is O(d − R) + O(u²)
            assert!(
                (v / approx - 1.0).abs() < 4.0 * dm1 + 1e-13,
                "d = 1 + {dm1:e}: {v:e} vs {approx:e}"
            );
        }
    }

    #[test]
    fn a_thin_crescent_at_the_limb_keeps_its_digits() {
        // Regression (stress group "phase"): at g = 179.999° and d/R ≥ 1e8 the lit part is a
        // crescent ~1e-5 wide at the limb, where ψ ≈ π/2 resolves cos ψ only to 2e-16
        // absolute and the terminator's γ_t ≈ π/2 likewise (1.6e-12 relative error before
        // the χ = π/2 − ψ and η_t = π/2 − γ_t forms). Reference: the 1-D surface integral in
        // double-double (integrate::dd_reference).
        use crate::integrate::dd_reference::{
            pixel_weight, sunlit_whole_disk, RefView, RefWeighting,
        };
        use crate::numeric::dd::DD;
        let surface = Surface::Lambertian {
            albedo: 1.0,
            irradiance_w_m2: PI,
        };
        let g = 179.999;
        let sun = Sun {
            irradiance_w_m2: PI,
            phase_angle_deg: g,
        }
        .direction();
        for &d in &[1e8, 1e12] {
            let u = 0.5;
            let fp = Footprint {
                view: SphereView::new(1.0, d),
                rect: Rect::centred(u),
                weighting: Weighting::Irradiance,
                surface: &surface,
                sun: Some(sun),
            };
            let v = fp.pixel_value(1e-12).value;
            let rv = RefView::new(1.0, d);
            let want = (sunlit_whole_disk(RefWeighting::Irradiance, &rv, Some(g), 24)
                / pixel_weight(RefWeighting::Irradiance, DD::from_f64(u)))
            .to_f64();
            assert!((v / want - 1.0).abs() < 1e-13, "d={d:e}: {v:e} vs {want:e}");
        }
    }

    #[test]
    fn the_whole_disk_integral_equals_the_footprint_of_a_square_around_the_disk() {
        // disk_integral drops the square's corners from the breakpoints and, with the sun on
        // the axis, integrates one azimuth: the same integral as the footprint quadrature of
        // a containing square (irradiance weighting), to the tolerance.
        for name in Surface::SUNLIT_NAMES {
            for &g in &[0.0, 30.0, 90.0, 150.0, 180.0] {
                let surface = Surface::sunlit(name, 0.3, 1000.0, g).unwrap();
                let sun = Sun {
                    irradiance_w_m2: 1000.0,
                    phase_angle_deg: g,
                }
                .direction();
                for &d in &[1.001, 3.0, 1e3, 1e8] {
                    let view = SphereView::new(1.0, d);
                    let fp = Footprint {
                        view,
                        rect: Rect::centred(2.0 * view.tan_alpha),
                        weighting: Weighting::Irradiance,
                        surface: &surface,
                        sun: Some(sun),
                    };
                    let a = fp.integral(1e-12);
                    let b = Footprint {
                        rect: Rect::centred(1e-3),
                        weighting: Weighting::FilmArea,
                        ..fp
                    }
                    .disk_integral(1e-12);
                    assert!(a.converged && b.converged, "{name} g={g} d={d}");
                    assert!(
                        (a.value - b.value).abs() <= 1e-11 * a.value.abs().max(1e-300),
                        "{name} g={g} d={d}: {} vs {}",
                        a.value,
                        b.value
                    );
                }
            }
        }
    }

    #[test]
    fn sunlit_quadrature_ignores_symmetry_shortcuts_consistently() {
        // The same sunlit pixel integrated over the full circle (an off-centre copy of the rect
        // disables the symmetry) and with the mirror symmetry must agree.
        let surface = Surface::Lambertian {
            albedo: 0.5,
            irradiance_w_m2: 1000.0,
        };
        for &g in &[0.0, 30.0, 90.0, 150.0] {
            let sun = Sun {
                irradiance_w_m2: 1000.0,
                phase_angle_deg: g,
            }
            .direction();
            let u = 0.01;
            let view = view_for(1.2, u);
            let a = Footprint {
                view,
                rect: Rect::centred(u),
                weighting: Weighting::Irradiance,
                surface: &surface,
                sun: Some(sun),
            };
            let mut r = Rect::centred(u);
            r.y0 *= 1.0 + 1e-15; // breaks the exact symmetry test, not the geometry
            let b = Footprint { rect: r, ..a };
            let va = a.integral(1e-12).value;
            let vb = b.integral(1e-12).value;
            assert!((va - vb).abs() <= 1e-11 * va.abs(), "g={g}: {va} vs {vb}");
        }
    }
}

#[cfg(test)]
mod brute_force {
    use super::*;
    use crate::integrate::raycast::grid_pixel_value;
    use crate::scene::Sun;

    #[test]
    fn uniform_closed_forms_match_brute_force_ray_casting() {
        // The closed forms of integrate::exact against a 1200×1200 midpoint grid of rays (no
        // shared code: ray–sphere intersection and the weight W at each ray). The limb cuts
        // the grid's cells: the grid is good to ~1e-4 of the pixel value, so 3e-4 is allowed.
        let surface = Surface::Uniform {
            radiance_w_m2_sr: 1.0,
        };
        for w in Weighting::ALL {
            for &(u, k) in &[(1e-3, 1.2), (1e-3, 0.6), (0.4, 1.3), (0.4, 0.5), (2.0, 1.1)] {
                let rho: f64 = k * u;
                let view = SphereView::new(1.0, (1.0 + 1.0 / (rho * rho)).sqrt());
                let exact = crate::integrate::exact::coverage(w, u, &view);
                let b = grid_pixel_value(&view, &Rect::centred(u), w, &surface, None, 1200);
                assert!(
                    (exact - b).abs() <= 3e-4 * exact,
                    "{w:?} u={u} k={k}: closed form {exact} vs grid {b}"
                );
            }
        }
    }

    #[test]
    fn sunlit_lambertian_matches_brute_force_ray_casting() {
        // 1200×1200 midpoint rays: the limb and terminator discontinuities limit the grid to
        // ~1e-4 relative; the adaptive value (1e-10) must agree within 3e-4.
        let surface = Surface::Lambertian {
            albedo: 0.12,
            irradiance_w_m2: 1361.0,
        };
        for w in Weighting::ALL {
            for &g in &[0.0, 60.0, 90.0, 150.0] {
                for &(u, k) in &[(1e-3, 3.0), (1e-3, 1.25), (0.3, 0.6), (1e-3, 0.4)] {
                    let rho: f64 = k * u;
                    let view = SphereView::new(1.0, (1.0 + 1.0 / (rho * rho)).sqrt());
                    let sun = Sun {
                        irradiance_w_m2: 1361.0,
                        phase_angle_deg: g,
                    }
                    .direction();
                    let fp = Footprint {
                        view,
                        rect: Rect::centred(u),
                        weighting: w,
                        surface: &surface,
                        sun: Some(sun),
                    };
                    let q = fp.pixel_value(1e-10);
                    let b = grid_pixel_value(&view, &fp.rect, w, &surface, Some(sun), 1200);
                    let scale =
                        surface.max_radiance() * crate::integrate::exact::coverage(w, u, &view);
                    assert!(
                        (q.value - b).abs() <= 3e-4 * scale,
                        "{w:?} g={g} u={u} k={k}: adaptive {} vs grid {b}",
                        q.value
                    );
                    assert!(
                        q.converged && q.error <= 1e-9 * scale.max(q.value),
                        "{w:?} g={g}: error {}",
                        q.error
                    );
                }
            }
        }
    }
}
