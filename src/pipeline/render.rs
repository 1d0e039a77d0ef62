//! Full frames: every pixel of the camera's image at one distance, in physical units.
//!
//! The camera looks at the body's centre. Pixel (i, j) is the rectangle
//! [`Camera::pixel_rect`] on the image plane and its value is ∫ L W dA / ∫ W dA over that
//! rectangle with the configured weighting — the definition of PHYSICS.md, applied as it is
//! to off-axis pixels: W(r) = cos⁴θ/f² (or cos³θ, or 1) at the pixel's own r, and each ray
//! meets the sphere where it really does. Each pixel costs only what it needs:
//!
//! - wholly off the disk (its nearest point at r ≥ ρ = tan α): 0, no rays;
//! - wholly on the disk of a uniform surface: L₀, no rays;
//! - wholly on a sunlit disk and not crossed by the terminator: 0 if on the night side, else
//!   a tensor Gauss–Legendre rule on the smooth integrand, checked against the next rule of a
//!   short ladder (2 → 3 → 4 → 6 → 8 points per side) until two agree to the tolerance (the
//!   same rule integrates W, whose closed form loses digits far off axis);
//! - crossed by the limb or the terminator (or so close to the limb that the ladder cannot
//!   certify the tolerance): the footprint integral of [`crate::integrate::footprint`] in its
//!   polar coordinates (where the limb and the terminator are panel ends and the integrand is
//!   smooth), first by a ladder of fixed Gauss–Legendre rules (5 → 8 → 12 → 18 points per
//!   side and panel) until two agree to the tolerance, and only if none do by the nested
//!   adaptive Gauss–Kronrod quadrature.
//!
//! Where the terminator crosses a pixel's edges is found once per grid line (two planes
//! meeting the sphere), so the test costs O(1) per pixel.
//!
//! The centre pixel is computed by the curve's own [`PixelEvaluator::pixel`], so the image's
//! centre equals the curve's value bit for bit. Pixels are independent of each other: a frame
//! is computed in parallel over rows and is identical whatever the thread count.

use crate::camera::regime::SphereView;
use crate::camera::{Camera, Rect};
use crate::config::Plan;
use crate::integrate::footprint::{Footprint, PixelValue};
use crate::numeric::gauss_legendre::gauss_legendre;
use crate::numeric::rng::splitmix64;
use crate::pipeline::evaluator::PixelEvaluator;
use crate::scene::surface::Surface;
use glam::DVec3;
use rayon::prelude::*;
use serde::Serialize;

/// Points per side of the Gauss–Legendre ladder for smooth (interior, sunlit) pixels.
const LADDER: [usize; 5] = [2, 3, 4, 6, 8];
/// Points per side of the polar Gauss–Legendre ladder for pixels crossing the limb or the
/// terminator (per azimuth panel and per ray).
const POLAR_LADDER: [usize; 4] = [5, 8, 12, 18];

/// How a pixel's value was obtained.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum PixelClass {
    /// Wholly off the disk: 0 without rays.
    OffDisk,
    /// A closed form: L₀ on a uniform disk, or the centre pixel's closed form.
    ClosedForm,
    /// Wholly on the night side: 0 without rays.
    Dark,
    /// Smooth sunlit interior: a certified Gauss–Legendre rule.
    Smooth,
    /// Adaptive footprint quadrature (limb, terminator).
    Quadrature,
    /// A sampling integrator (`grid`, `sobol`, …).
    Sampled,
}

/// Counts of a rendered grid, by how each pixel was obtained.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct FrameStats {
    /// Pixels rendered.
    pub pixels: u64,
    /// Pixels wholly off the disk (0 without rays).
    pub off_disk: u64,
    /// Pixels given by a closed form.
    pub closed_form: u64,
    /// Pixels wholly on the night side (0 without rays).
    pub dark: u64,
    /// Smooth sunlit pixels computed by the certified Gauss–Legendre rule.
    pub smooth_rule: u64,
    /// Pixels that needed the adaptive quadrature (crossing the limb or the terminator).
    pub quadrature: u64,
    /// Pixels computed by a sampling integrator.
    pub sampled: u64,
    /// Radiance evaluations in all.
    pub evaluations: u64,
    /// Radiance evaluations spent on the quadrature pixels.
    pub quadrature_evaluations: u64,
    /// Pixels whose integrator did not reach the tolerance.
    pub unconverged: u64,
    /// Largest error estimate relative to the pixel's value (pixels with a value > 0).
    pub max_relative_error: f64,
}

impl FrameStats {
    fn add(&mut self, class: PixelClass, p: &PixelValue) {
        self.pixels += 1;
        match class {
            PixelClass::OffDisk => self.off_disk += 1,
            PixelClass::ClosedForm => self.closed_form += 1,
            PixelClass::Dark => self.dark += 1,
            PixelClass::Smooth => self.smooth_rule += 1,
            PixelClass::Quadrature => {
                self.quadrature += 1;
                self.quadrature_evaluations += p.evaluations;
            }
            PixelClass::Sampled => self.sampled += 1,
        }
        self.evaluations += p.evaluations;
        if !p.converged {
            self.unconverged += 1;
        }
        if p.value > 0.0 {
            self.max_relative_error = self.max_relative_error.max(p.error / p.value);
        }
    }

    /// Adds the counts of `o` (the largest relative error is the larger of the two).
    pub fn merge(&mut self, o: &FrameStats) {
        self.pixels += o.pixels;
        self.off_disk += o.off_disk;
        self.closed_form += o.closed_form;
        self.dark += o.dark;
        self.smooth_rule += o.smooth_rule;
        self.quadrature += o.quadrature;
        self.sampled += o.sampled;
        self.evaluations += o.evaluations;
        self.quadrature_evaluations += o.quadrature_evaluations;
        self.unconverged += o.unconverged;
        self.max_relative_error = self.max_relative_error.max(o.max_relative_error);
    }
}

/// A grid of rectangles on the image plane (f = 1): column i spans `[xs[i], xs[i+1]]`, row j
/// spans `[ys[j+1], ys[j]]` (rows from the top, y decreasing). `centre` is the cell that is the
/// camera's centre pixel, if the grid has it.
#[derive(Debug, Clone, PartialEq)]
pub struct Grid {
    /// Column edges, increasing (one more than the columns).
    pub xs: Vec<f64>,
    /// Row edges, from the top: decreasing (one more than the rows).
    pub ys: Vec<f64>,
    /// (column, row) of the camera's centre pixel, if the grid has it.
    pub centre: Option<(u32, u32)>,
}

impl Grid {
    /// The camera's whole image.
    pub fn camera(camera: &Camera) -> Grid {
        let [w, h] = camera.resolution;
        Grid::camera_window(camera, 0, 0, w, h)
    }

    /// A window of `w`×`h` camera pixels whose top-left pixel is (i0, j0).
    pub fn camera_window(camera: &Camera, i0: u32, j0: u32, w: u32, h: u32) -> Grid {
        let mut xs: Vec<f64> = (i0..i0 + w).map(|i| camera.pixel_rect(i, 0).x0).collect();
        xs.push(camera.pixel_rect(i0 + w - 1, 0).x1);
        let mut ys: Vec<f64> = (j0..j0 + h).map(|j| camera.pixel_rect(0, j).y1).collect();
        ys.push(camera.pixel_rect(0, j0 + h - 1).y0);
        let [rw, rh] = camera.resolution;
        let (ci, cj) = ((rw - 1) / 2, (rh - 1) / 2);
        let centre =
            (ci >= i0 && ci < i0 + w && cj >= j0 && cj < j0 + h).then(|| (ci - i0, cj - j0));
        Grid { xs, ys, centre }
    }

    /// `n`×`n` equal cells covering the square [−s, s]² (no centre pixel).
    pub fn square(half_side: f64, n: u32) -> Grid {
        let line = |k: u32| half_side * (2.0 * k as f64 / n as f64 - 1.0);
        Grid {
            xs: (0..=n).map(line).collect(),
            ys: (0..=n).rev().map(line).collect(),
            centre: None,
        }
    }

    /// Number of columns.
    pub fn width(&self) -> u32 {
        (self.xs.len() - 1) as u32
    }

    /// Number of rows.
    pub fn height(&self) -> u32 {
        (self.ys.len() - 1) as u32
    }

    /// The cell of column `i`, row `j` (from the top).
    ///
    /// # Panics
    /// If `i ≥ width()` or `j ≥ height()`.
    pub fn rect(&self, i: u32, j: u32) -> Rect {
        let (i, j) = (i as usize, j as usize);
        Rect {
            x0: self.xs[i],
            x1: self.xs[i + 1],
            y0: self.ys[j + 1],
            y1: self.ys[j],
        }
    }
}

/// A rendered grid: values row by row from the top-left.
#[derive(Debug, Clone)]
pub struct FrameImage {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Pixel values (weighted mean radiance) [W m⁻² sr⁻¹].
    pub radiance: Vec<f64>,
    /// Estimated absolute error of each value [W m⁻² sr⁻¹].
    pub error: Vec<f64>,
    /// Radiance evaluations spent on each pixel (0: no rays).
    pub evaluations: Vec<u32>,
    /// How the pixels were obtained, and what they cost.
    pub stats: FrameStats,
}

impl FrameImage {
    /// The value of pixel (`i`, `j`) (column, row from the top) [W m⁻² sr⁻¹].
    ///
    /// # Panics
    /// If the pixel is outside the image.
    pub fn at(&self, i: u32, j: u32) -> f64 {
        self.radiance[(j * self.width + i) as usize]
    }
}

/// Where the visible terminator crosses the grid lines: for each vertical line x = xs[k] the
/// image y of the crossings, for each horizontal line y = ys[k] the image x.
struct TerminatorCrossings {
    vertical: Vec<Vec<f64>>,
    horizontal: Vec<Vec<f64>>,
}

/// The geometry of one frame in the forms the Cartesian integrand needs (unit sphere, camera
/// at (0, 0, D), D = 1/sin α, image plane at f = 1).
#[derive(Clone, Copy)]
struct ViewGeom {
    view: SphereView,
    rho2: f64,
    d: f64,
    /// D − 1 = cos²α/((1 + sin α)·sin α), without cancellation near the surface.
    d_minus_1: f64,
    sun: DVec3,
    sunlit: bool,
}

impl ViewGeom {
    fn new(view: SphereView, sun: Option<DVec3>, surface: &Surface) -> ViewGeom {
        let (sa, ca) = (view.sin_alpha, view.cos_alpha);
        ViewGeom {
            view,
            rho2: view.tan_alpha * view.tan_alpha,
            d: 1.0 / sa,
            d_minus_1: ca * ca / ((1.0 + sa) * sa),
            sun: sun.unwrap_or(DVec3::Z),
            sunlit: surface.is_sunlit() && sun.is_some(),
        }
    }

    /// μ₀ = n·s and μ = n·v at image point (x, y) on the disk (r < ρ). With
    /// σ = √(1 − r²/ρ²) and q² = 1 + r², the hit point's normal is
    /// n = (m·x, m·y, (D·r² + σ)/q²) with m = (D − σ)/q², and μ = σ/q.
    #[inline]
    fn cosines(&self, x: f64, y: f64) -> Option<(f64, f64)> {
        let r2 = x * x + y * y;
        if r2 >= self.rho2 {
            return None;
        }
        let q2 = 1.0 + r2;
        let sigma = ((self.rho2 - r2) / self.rho2).sqrt();
        // D − σ = (D − 1) + (1 − σ), 1 − σ = (r²/ρ²)/(1 + σ)
        let m = (self.d_minus_1 + r2 / self.rho2 / (1.0 + sigma)) / q2;
        let nz = (self.d * r2 + sigma) / q2;
        let s = self.sun;
        let mu0 = m * (x * s.x + y * s.y) + nz * s.z;
        Some((mu0, sigma / q2.sqrt()))
    }

    /// L at image point (x, y) (0 off the disk and on the night side).
    #[inline]
    fn radiance(&self, surface: &Surface, x: f64, y: f64) -> f64 {
        match self.cosines(x, y) {
            None => 0.0,
            Some((mu0, mu)) => {
                if self.sunlit && mu0 <= 0.0 {
                    return 0.0;
                }
                surface.radiance(mu0, mu)
            }
        }
    }

    /// The visible points where the terminator (s·X = 0) meets the plane through the camera
    /// and the image line `a·x + b·y = e` (a, b ∈ {0, 1}): that plane is
    /// a·X_x + b·X_y + e·X_z = e·D. Returns the image coordinate along the line.
    fn terminator_on_line(&self, vertical: bool, e: f64) -> Vec<f64> {
        let s = self.sun;
        let n1 = if vertical {
            DVec3::new(1.0, 0.0, e)
        } else {
            DVec3::new(0.0, 1.0, e)
        };
        let c1 = e * self.d;
        let u = n1.cross(s);
        let uu = u.length_squared();
        let mut out = Vec::new();
        if uu < 1e-300 {
            return out;
        }
        let p0 = (n1 * s.length_squared() - s * n1.dot(s)) * (c1 / uu);
        let disc = 1.0 - p0.length_squared();
        if disc < 0.0 {
            return out;
        }
        let lam = disc.sqrt() / uu.sqrt();
        for x in [p0 + u * lam, p0 - u * lam] {
            if x.z <= self.view.sin_alpha {
                continue; // beyond the limb
            }
            let den = self.d - x.z;
            out.push(if vertical { x.y / den } else { x.x / den });
        }
        out
    }

    fn crossings(&self, grid: &Grid) -> Option<TerminatorCrossings> {
        // g = 0 and g = 180°: the terminator is the limb's far side, never seen on the disk
        if !self.sunlit || (self.sun.x == 0.0 && self.sun.y == 0.0) {
            return None;
        }
        Some(TerminatorCrossings {
            vertical: grid
                .xs
                .iter()
                .map(|&e| self.terminator_on_line(true, e))
                .collect(),
            horizontal: grid
                .ys
                .iter()
                .map(|&e| self.terminator_on_line(false, e))
                .collect(),
        })
    }
}

/// Renders grids of pixels for one plan.
pub struct FrameRenderer<'a> {
    plan: &'a Plan,
    eval: PixelEvaluator<'a>,
    rules: Vec<(Vec<f64>, Vec<f64>)>,
    polar_rules: Vec<(Vec<f64>, Vec<f64>)>,
}

impl<'a> FrameRenderer<'a> {
    /// The renderer of `plan`'s camera and scene.
    pub fn new(plan: &'a Plan) -> Self {
        FrameRenderer {
            plan,
            eval: PixelEvaluator::new(plan),
            rules: LADDER.iter().map(|&n| gauss_legendre(n)).collect(),
            polar_rules: POLAR_LADDER.iter().map(|&n| gauss_legendre(n)).collect(),
        }
    }

    /// The camera's full image at this distance.
    pub fn frame(&self, distance_m: f64) -> FrameImage {
        self.grid(distance_m, &Grid::camera(&self.plan.camera))
    }

    /// Any grid of rectangles at this distance, in parallel over rows.
    pub fn grid(&self, distance_m: f64, grid: &Grid) -> FrameImage {
        let view = self.eval.view(distance_m);
        let sun = self.plan.sun.map(|s| s.direction());
        let geom = ViewGeom::new(view, sun, &self.plan.surface);
        let crossings = geom.crossings(grid);
        let (w, h) = (grid.width(), grid.height());
        let n = (w * h) as usize;
        let mut img = FrameImage {
            width: w,
            height: h,
            radiance: vec![0.0; n],
            error: vec![0.0; n],
            evaluations: vec![0; n],
            stats: FrameStats::default(),
        };
        // each row writes its own slices; the row statistics are merged in row order
        let rows: Vec<FrameStats> = img
            .radiance
            .par_chunks_mut(w as usize)
            .zip(img.error.par_chunks_mut(w as usize))
            .zip(img.evaluations.par_chunks_mut(w as usize))
            .enumerate()
            .map(|(j, ((value, error), evals))| {
                let mut stats = FrameStats::default();
                if crate::cancel::requested() {
                    return stats; // a stop: the frame is discarded (FrameSink)
                }
                for i in 0..w {
                    let (p, class) = self.pixel(&geom, grid, crossings.as_ref(), i, j as u32);
                    stats.add(class, &p);
                    let k = i as usize;
                    value[k] = p.value;
                    error[k] = p.error;
                    evals[k] = p.evaluations.min(u32::MAX as u64) as u32;
                }
                stats
            })
            .collect();
        for r in &rows {
            img.stats.merge(r);
        }
        img
    }

    fn footprint(&self, geom: &ViewGeom, rect: Rect) -> Footprint<'a> {
        Footprint {
            rect,
            ..self.eval.footprint(geom.view)
        }
    }

    /// One pixel's value and how it was obtained.
    fn pixel(
        &self,
        geom: &ViewGeom,
        grid: &Grid,
        crossings: Option<&TerminatorCrossings>,
        i: u32,
        j: u32,
    ) -> (PixelValue, PixelClass) {
        let it = &self.plan.integrator;
        if grid.centre == Some((i, j)) {
            // the curve's own computation: the frame's centre is the curve's value
            let p = self.eval.pixel(&geom.view);
            let class = match (it.method.is_sampling(), p.evaluations) {
                (true, _) => PixelClass::Sampled,
                (false, 0) => PixelClass::ClosedForm,
                (false, _) => PixelClass::Quadrature,
            };
            return (p, class);
        }
        let rect = grid.rect(i, j);
        let (r_min, r_max) = rect.radius_range();
        if r_min >= geom.view.tan_alpha {
            return (PixelValue::exact(0.0), PixelClass::OffDisk);
        }
        let on_disk = r_max <= geom.view.tan_alpha;
        let surface = &self.plan.surface;
        if on_disk {
            if let Some(l0) = surface.uniform_radiance() {
                return (PixelValue::exact(l0), PixelClass::ClosedForm);
            }
        }
        if it.method.is_sampling() {
            // per-pixel seeds: independent streams, reproducible
            let seed = it.seed ^ splitmix64(((j as u64) << 32) | i as u64);
            let plan = crate::integrate::method::IntegratorPlan { seed, ..*it };
            let p = plan.pixel_value(&self.footprint(geom, rect), || None);
            return (p, PixelClass::Sampled);
        }
        let mut spent = 0;
        if on_disk && !crosses_terminator(crossings, grid, i, j) {
            // wholly on one side of the terminator: which one is decided at the centre
            let (cx, cy) = (0.5 * (rect.x0 + rect.x1), 0.5 * (rect.y0 + rect.y1));
            let lit = !geom.sunlit || geom.cosines(cx, cy).is_some_and(|(mu0, _)| mu0 > 0.0);
            if !lit {
                return (PixelValue::exact(0.0), PixelClass::Dark);
            }
            match self.smooth(geom, &rect, it.tolerance) {
                Ok(p) => return (p, PixelClass::Smooth),
                Err(evals) => spent = evals,
            }
        }
        // sampling methods returned above: the quadrature's tolerance
        let tol = it.tolerance;
        let fp = self.footprint(geom, rect);
        let norm = self.plan.camera.weighting.rect_integral(&rect);
        let (mut prev, e) = fp.fixed_rule_integral(&self.polar_rules[0].0, &self.polar_rules[0].1);
        spent += e;
        for (nodes, weights) in &self.polar_rules[1..] {
            let (cur, e) = fp.fixed_rule_integral(nodes, weights);
            spent += e;
            let err = (cur - prev).abs();
            if err <= tol * cur.abs() || (cur == 0.0 && prev == 0.0) {
                let p = PixelValue {
                    value: cur / norm,
                    error: err / norm,
                    evaluations: spent,
                    converged: true,
                };
                return (p, PixelClass::Quadrature);
            }
            prev = cur;
        }
        let mut p = fp.pixel_value(tol);
        p.evaluations += spent;
        (p, PixelClass::Quadrature)
    }

    /// The Gauss–Legendre ladder on a pixel with a smooth integrand: the first rule that agrees
    /// with the previous one to `tol` (relative) is kept, with that difference as its error
    /// estimate. Err(evaluations spent) when even the last pair disagrees.
    fn smooth(&self, geom: &ViewGeom, rect: &Rect, tol: f64) -> Result<PixelValue, u64> {
        let w = self.plan.camera.weighting;
        let surface = &self.plan.surface;
        let (cx, hx) = (0.5 * (rect.x0 + rect.x1), 0.5 * (rect.x1 - rect.x0));
        let (cy, hy) = (0.5 * (rect.y0 + rect.y1), 0.5 * (rect.y1 - rect.y0));
        // each rule gives ∫ L·W and ∫ W; W is smooth on the scale of the focal length, so
        // for pixels small against it the same rule integrates W to far below the tolerance
        // (checked), and the ratio needs no closed form (whose four terms cancel off axis)
        let rule = |k: usize| -> (f64, f64) {
            let (nodes, weights) = &self.rules[k];
            let (mut lw, mut ww) = (0.0, 0.0);
            for (xi, wi) in nodes.iter().zip(weights) {
                let x = cx + hx * xi;
                let (mut col_lw, mut col_w) = (0.0, 0.0);
                for (yj, wj) in nodes.iter().zip(weights) {
                    let y = cy + hy * yj;
                    let weight = w.weight(x * x + y * y);
                    col_lw += wj * weight * geom.radiance(surface, x, y);
                    col_w += wj * weight;
                }
                lw += wi * col_lw;
                ww += wi * col_w;
            }
            (lw, ww)
        };
        let mut evals = (LADDER[0] * LADDER[0]) as u64;
        let (lw, ww) = rule(0);
        let (mut prev, mut prev_w) = (lw / ww, ww);
        for (k, &n) in LADDER.iter().enumerate().skip(1) {
            let (lw, ww) = rule(k);
            evals += (n * n) as u64;
            let cur = lw / ww;
            let err = (cur - prev).abs();
            if err <= tol * cur.abs() {
                let (value, norm_err) = if (ww - prev_w).abs() <= 1e-3 * tol * ww {
                    (cur, 0.0)
                } else {
                    // a large pixel: the closed form of ∫ W
                    let norm = w.rect_integral(rect);
                    let v = lw * hx * hy / norm;
                    (v, (v - cur).abs())
                };
                return Ok(PixelValue {
                    value,
                    error: err + norm_err,
                    evaluations: evals,
                    converged: true,
                });
            }
            prev = cur;
            prev_w = ww;
        }
        Err(evals)
    }
}

/// Whether the visible terminator crosses an edge of cell (i, j).
fn crosses_terminator(c: Option<&TerminatorCrossings>, grid: &Grid, i: u32, j: u32) -> bool {
    let Some(c) = c else {
        return false;
    };
    let r = grid.rect(i, j);
    let (i, j) = (i as usize, j as usize);
    let within = |v: &[f64], a: f64, b: f64| v.iter().any(|&t| t >= a && t <= b);
    within(&c.vertical[i], r.y0, r.y1)
        || within(&c.vertical[i + 1], r.y0, r.y1)
        || within(&c.horizontal[j], r.x0, r.x1)
        || within(&c.horizontal[j + 1], r.x0, r.x1)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::camera::Weighting;
    use crate::config::parse_plan;
    use crate::integrate::raycast::grid_pixel_value;
    use crate::scene::sphere::intersect_normal;
    use std::path::Path;

    /// A small camera: 41×41 pixels of 10 µm behind 50 mm.
    fn plan(surface: &str, extra: &str) -> Plan {
        let toml = format!(
            r#"name = "t"
[body]
radius_m = 1737.4e3
{surface}
[camera]
focal_length_m = 0.05
pixel_pitch_m = 1.0e-5
resolution = [41, 41]
[trajectory]
kind = "linear"
start_distance_m = 1.7384e6
speed_m_s = 2400.0
[frames]
count = 3
start_s = 1.0
end_s = 1.0e9
{extra}
"#
        );
        parse_plan(&toml, Path::new("t.toml")).unwrap()
    }

    fn lambert(g: f64) -> String {
        format!("[surface]\nmodel = \"lambertian\"\nalbedo = 0.12\n[sun]\nirradiance_w_m2 = 1361.0\nphase_angle_deg = {g}\n")
    }

    const UNIFORM: &str = "[surface]\nmodel = \"uniform\"\nradiance_w_m2_sr = 100.0\n";

    /// Distance at which the disk's radius is `k` pixels (pitch 2u).
    fn distance_for_radius_px(plan: &Plan, k: f64) -> f64 {
        let rho = k * 2.0 * plan.camera.half_pitch();
        plan.radius_m * (1.0 + 1.0 / (rho * rho)).sqrt()
    }

    #[test]
    fn cartesian_cosines_match_ray_casting() {
        let sun = DVec3::new(0.6, 0.0, 0.8);
        let surface = Surface::Lambertian {
            albedo: 1.0,
            irradiance_w_m2: 1.0,
        };
        for &d in &[1.0001, 1.5, 30.0, 1e6] {
            let view = SphereView::new(1.0, d);
            let g = ViewGeom::new(view, Some(sun), &surface);
            for &(fx, fy) in &[(0.0, 0.0), (0.3, -0.2), (-0.7, 0.1), (0.05, 0.99)] {
                let (x, y) = (fx * view.tan_alpha, fy * view.tan_alpha);
                let dir = DVec3::new(x, y, -1.0).normalize();
                let n = intersect_normal(DVec3::new(0.0, 0.0, d), dir, 1.0).unwrap();
                let (mu0, mu) = g.cosines(x, y).unwrap();
                assert!(
                    (mu0 - n.dot(sun)).abs() < 1e-12,
                    "d={d} ({fx},{fy}): {mu0} vs {}",
                    n.dot(sun)
                );
                assert!((mu + n.dot(dir)).abs() < 1e-12, "d={d} ({fx},{fy}): μ {mu}");
            }
        }
    }

    #[test]
    fn a_pixel_wholly_on_a_uniform_disk_costs_no_evaluations() {
        let p = plan(UNIFORM, "");
        let r = FrameRenderer::new(&p);
        let d = distance_for_radius_px(&p, 12.0);
        let img = r.frame(d);
        // a pixel 5 pixels right of the centre is wholly on the disk of radius 12 pixels
        let k = (20 * 41 + 25) as usize;
        assert_eq!(img.radiance[k], 100.0);
        assert_eq!(img.evaluations[k], 0);
        // a corner pixel is off the disk: 0, no rays
        assert_eq!((img.radiance[0], img.evaluations[0]), (0.0, 0));
        // only limb pixels were integrated
        let s = img.stats;
        assert_eq!(s.pixels, 41 * 41);
        assert!(s.quadrature > 0 && s.quadrature < 150, "{s:?}");
        assert_eq!(s.smooth_rule, 0);
        assert_eq!(
            s.evaluations,
            img.evaluations.iter().map(|&e| e as u64).sum::<u64>()
        );
        // the disk's total: Σ value·∫W over the pixels equals the cap's projected solid angle
        let grid = Grid::camera(&p.camera);
        let mut total = 0.0;
        for j in 0..41 {
            for i in 0..41 {
                total +=
                    img.at(i, j) / 100.0 * Weighting::Irradiance.rect_integral(&grid.rect(i, j));
            }
        }
        let view = SphereView::new(p.radius_m, d);
        let cap = crate::integrate::exact::cap_projected_solid_angle(&view);
        assert!((total / cap - 1.0).abs() < 1e-9, "{total} vs {cap}");
    }

    #[test]
    fn off_axis_sunlit_pixels_match_brute_force_ray_casting() {
        // Lambert at g = 60°, disk radius 12 pixels: interior (smooth rule), limb and
        // terminator pixels against an 800×800 midpoint ray grid per pixel. The grid's own
        // error is ~1/n of the pixel value where a discontinuity crosses the pixel (3e-4 of
        // the peak radiance allowed, as in the footprint tests) and O(h²/δ²) on smooth pixels
        // at a distance δ from the limb (up to ~3e-7 half a pixel from it: bound 1e-6). The
        // smooth pixels are also held to the adaptive quadrature of the same rectangle at 2e-9.
        for &g in &[0.0, 60.0] {
            let p = plan(
                &lambert(g),
                "[integrator]\nmethod = \"adaptive\"\ntolerance = 1e-9",
            );
            let r = FrameRenderer::new(&p);
            let d = distance_for_radius_px(&p, 12.0);
            let img = r.frame(d);
            let view = SphereView::new(p.radius_m, d);
            let sun = p.sun.unwrap().direction();
            let grid = Grid::camera(&p.camera);
            let geom = ViewGeom::new(view, Some(sun), &p.surface);
            let cr = geom.crossings(&grid);
            let peak = p.surface.max_radiance();
            let mut seen = std::collections::HashSet::new();
            for &(i, j) in &[
                (25, 20),
                (20, 14),
                (28, 26),
                (31, 20),
                (20, 31),
                (12, 20),
                (9, 14),
                (26, 11),
                (17, 23),
            ] {
                let rect = grid.rect(i, j);
                let b = grid_pixel_value(
                    &view,
                    &rect,
                    Weighting::Irradiance,
                    &p.surface,
                    Some(sun),
                    800,
                );
                let v = img.at(i, j);
                let (_, rmax) = rect.radius_range();
                let smooth =
                    rmax <= view.tan_alpha && !crosses_terminator(cr.as_ref(), &grid, i, j);
                seen.insert(smooth);
                if smooth {
                    assert!(
                        (v - b).abs() <= 1e-6 * b.abs().max(1e-3 * peak),
                        "g={g} ({i},{j}) smooth: {v} vs grid {b}"
                    );
                    // and against the adaptive footprint quadrature of the same rectangle
                    let fp = Footprint {
                        rect,
                        ..r.eval.footprint(view)
                    };
                    let a = fp.pixel_value(1e-11).value;
                    assert!(
                        (v - a).abs() <= 2e-9 * a.abs(),
                        "g={g} ({i},{j}): {v} vs adaptive {a}"
                    );
                } else {
                    assert!(
                        (v - b).abs() <= 3e-4 * peak,
                        "g={g} ({i},{j}): {v} vs grid {b}"
                    );
                }
            }
            assert_eq!(seen.len(), 2, "both kinds of pixel were tested");
            assert_eq!(img.stats.unconverged, 0);
            if g == 60.0 {
                assert!(
                    img.stats.dark > 0 && img.stats.quadrature > 0,
                    "{:?}",
                    img.stats
                );
            }
        }
    }

    #[test]
    fn the_frame_centre_is_the_curve_value_bit_for_bit() {
        for (s, extra) in [
            (UNIFORM.to_string(), ""),
            (lambert(60.0), "[integrator]\nmethod = \"adaptive\""),
        ] {
            let p = plan(&s, extra);
            let r = FrameRenderer::new(&p);
            let eval = PixelEvaluator::new(&p);
            for k in [30.0, 3.0, 0.6, 0.2] {
                let d = distance_for_radius_px(&p, k);
                let img = r.frame(d);
                let v = eval.pixel(&eval.view(d)).value;
                assert_eq!(img.at(20, 20).to_bits(), v.to_bits(), "ρ = {k} px");
            }
        }
    }

    #[test]
    fn frames_are_identical_on_one_and_two_threads() {
        let p = plan(&lambert(60.0), "[integrator]\nmethod = \"adaptive\"");
        let r = FrameRenderer::new(&p);
        let d = distance_for_radius_px(&p, 9.0);
        let one = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap()
            .install(|| r.frame(d));
        let two = rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .unwrap()
            .install(|| r.frame(d));
        assert_eq!(one.radiance, two.radiance);
        assert_eq!(one.evaluations, two.evaluations);
        assert_eq!(one.stats, two.stats);
    }
}
