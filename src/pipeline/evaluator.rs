//! The centre pixel's value at a distance: the one place a frame's pixel and whole-body values
//! are computed (the sequence, the renderer's centre, the sensor and the checks use it).

use crate::camera::regime::SphereView;
use crate::camera::Rect;
use crate::config::Plan;
use crate::integrate::exact::coverage;
use crate::integrate::footprint::{Footprint, PixelValue};
use crate::integrate::gauss_kronrod::Estimate;
use crate::pipeline::distance_table::{DistanceTable, NODE_TOLERANCE};

/// A run with at least this many frames interpolates the body irradiance across frames
/// ([`DistanceTable`]): its pieces cost about 100–300 whole-disk quadratures to build, so
/// from a few hundred frames on the table is the cheaper way, and from here on several
/// times cheaper.
pub const TABLE_MIN_FRAMES: u64 = 512;

/// The most evaluations one piece of a table may spend (≈ 20 ms): the pieces of the bench
/// scenes need 1 000–45 000.
pub const PIECE_BUDGET_MAX: u64 = 200_000;

/// The pixel table's pieces span at most this factor in α ([`DistanceTable::graded`]).
const PIXEL_GRADING: f64 = 4.0;

/// The tightest run tolerance that tables serve: their nodes run at 1/16 of it, and below
/// ~6e-14 the footprint quadrature meets its rounding floor and the nodes do not converge
/// (a run at 1e-13 spent its whole budget on tables that served no frame).
pub const TABLE_MIN_TOLERANCE: f64 = 1e-12;

/// Everything needed to evaluate the centre pixel at a distance.
pub struct PixelEvaluator<'a> {
    /// The run.
    pub plan: &'a Plan,
    sun_dir: Option<glam::DVec3>,
    /// The body irradiance over sin²α as a function of α, for runs of many frames.
    body_table: Option<DistanceTable>,
    /// The centre pixel's value as a function of α where the pixel does not contain the
    /// disk (transition and plateau), for runs of many frames by a quadrature method.
    pixel_table: Option<DistanceTable>,
}

impl<'a> PixelEvaluator<'a> {
    /// The evaluator of `plan`'s centre pixel.
    pub fn new(plan: &'a Plan) -> Self {
        let table = plan.frames.count >= TABLE_MIN_FRAMES && tables_enabled();
        Self::with_tables(plan, table)
    }

    /// The evaluator of `plan`'s centre pixel, interpolating across frames (`tables`) or not,
    /// whatever the frame count (tests and studies compare the two).
    pub fn with_tables(plan: &'a Plan, tables: bool) -> Self {
        let sun_dir = plan.sun.map(|s| s.direction());
        use crate::integrate::method::IntegratorMethod as M;
        let tol = plan.integrator.tolerance;
        let (mut body_table, mut pixel_table) = (None, None);
        // a piece may spend what half its frames would at 300 evaluations each (about the
        // most a smooth sunlit frame costs directly: 255 in the Lommel–Seeliger transition),
        // and never more than PIECE_BUDGET_MAX (a piece that needs more is left to the direct
        // path, and the first frame is not kept waiting); a segment takes at most one node
        // for two of its frames (DistanceTable::with_frames)
        let budget = (plan.frames.count / 2 * 300).min(PIECE_BUDGET_MAX);
        let range = frames_alpha_range(plan);
        let frames = FrameAlphas::of(plan);
        let counted = |t: DistanceTable| match frames {
            Some(f) => t.with_frames(Box::new(move |a, b| f.count_in(a, b)), 150),
            None => t,
        };
        let wanted = tables
            && plan.surface.uniform_radiance().is_none()
            && plan.integrator.tolerance >= TABLE_MIN_TOLERANCE;
        if let (Some(s), Some(range)) = (sun_dir.filter(|_| wanted), range) {
            // the visible cap's edge is tangent to the terminator at α* = min(g, π − g)
            let alpha_star = s.x.hypot(s.y).atan2(s.z.abs());
            body_table = Some(counted(DistanceTable::new(
                &[alpha_star],
                range,
                tol,
                budget,
            )));
            if matches!(plan.integrator.method, M::Auto | M::Adaptive) {
                let u = plan.camera.half_pitch();
                let mut breaks = pixel_events(u, s, range);
                // α* changes the pixel's region only if the limb then passes through the
                // pixel (tan α* ≤ √2·u); a pixel wholly on the disk at α* is analytic there
                if alpha_star.tan() <= std::f64::consts::SQRT_2 * u {
                    breaks.push(alpha_star);
                }
                pixel_table = Some(counted(DistanceTable::graded(
                    &breaks,
                    range,
                    tol,
                    budget,
                    PIXEL_GRADING,
                )));
            }
        }
        PixelEvaluator {
            plan,
            sun_dir,
            body_table,
            pixel_table,
        }
    }

    /// Quadrature evaluations spent building the across-frames tables so far.
    pub fn table_evaluations(&self) -> u64 {
        [&self.body_table, &self.pixel_table]
            .iter()
            .filter_map(|t| t.as_ref())
            .map(|t| t.evaluations())
            .sum()
    }

    /// The tables' segments built so far, (a, b, coefficients, evaluations) with 0
    /// coefficients where frames are computed directly: the body's, then the pixel's (for
    /// studies of the tables).
    pub fn table_segments(&self) -> [Vec<(f64, f64, usize, u64)>; 2] {
        [&self.body_table, &self.pixel_table]
            .map(|t| t.as_ref().map_or_else(Vec::new, |t| t.segments()))
    }

    /// The body seen from `distance_m` (centre to pinhole) \[m\]; must exceed the radius.
    pub fn view(&self, distance_m: f64) -> SphereView {
        SphereView::new(self.plan.radius_m, distance_m)
    }

    /// The footprint problem for the centre pixel at this view.
    pub fn footprint(&self, view: SphereView) -> Footprint<'a> {
        Footprint {
            view,
            rect: Rect::centred(self.plan.camera.half_pitch()),
            weighting: self.plan.camera.weighting,
            surface: &self.plan.surface,
            sun: self.sun_dir,
        }
    }

    /// Closed-form value where one exists.
    pub fn exact(&self, view: &SphereView) -> Option<f64> {
        let l0 = self.plan.surface.uniform_radiance()?;
        Some(
            l0 * coverage(
                self.plan.camera.weighting,
                self.plan.camera.half_pitch(),
                view,
            ),
        )
    }

    /// The full disk's irradiance at the camera, ∫_cap L cos θ dω [W m⁻²]: L₀·π·sin²α for a
    /// uniform surface; otherwise the footprint quadrature over the whole disk (irradiance
    /// weighting, whose W dA is cos θ dω), to the plan's tolerance.
    pub fn body_irradiance(&self, view: &SphereView) -> PixelValue {
        if let Some(l0) = self.plan.surface.uniform_radiance() {
            let sa = view.sin_alpha;
            return PixelValue::exact(l0 * std::f64::consts::PI * sa * sa);
        }
        if let Some(table) = &self.body_table {
            if let Some((g, err)) = table.get(view, |v| self.body_over_sin2(v)) {
                let s2 = view.sin_alpha * view.sin_alpha;
                return PixelValue {
                    value: s2 * g,
                    error: s2 * err,
                    evaluations: 0,
                    converged: true,
                };
            }
        }
        let e = self
            .footprint(*view)
            .disk_integral(self.plan.integrator.tolerance);
        PixelValue {
            value: e.value,
            error: e.error,
            evaluations: e.evaluations,
            converged: e.converged,
        }
    }

    /// The body irradiance over sin²α by the quadrature, at a sixteenth of the tolerance: the
    /// body table's nodes.
    fn body_over_sin2(&self, view: &SphereView) -> Estimate {
        let e = self
            .footprint(*view)
            .disk_integral(NODE_TOLERANCE * self.plan.integrator.tolerance);
        let s2 = view.sin_alpha * view.sin_alpha;
        Estimate {
            value: e.value / s2,
            error: e.error / s2,
            ..e
        }
    }

    /// The pixel value by the configured method (closed form, adaptive or sampling). A pixel
    /// that contains the whole disk with the irradiance weighting is the body irradiance
    /// over ∫ W dA (see [`Self::pixel_from_body`]), computed here by the same one quadrature.
    pub fn pixel(&self, view: &SphereView) -> PixelValue {
        if self.pixel_is_body(view) {
            let body = self.body_irradiance(view);
            if let Some(p) = self.pixel_from_body(view, &body) {
                return PixelValue {
                    evaluations: body.evaluations,
                    ..p
                };
            }
        }
        self.pixel_by_method(view)
    }

    /// The pixel value and the body irradiance of one frame. Where the pixel contains the
    /// whole disk (irradiance weighting, quadrature method) the pixel is derived from the
    /// body irradiance, and the one quadrature's evaluations are counted once, on the body
    /// irradiance (the pixel's are then 0). The values are those of [`Self::pixel`] and
    /// [`Self::body_irradiance`] bit for bit.
    pub fn pixel_and_body(&self, view: &SphereView) -> (PixelValue, PixelValue) {
        let body = self.body_irradiance(view);
        if self.pixel_is_body(view) {
            if let Some(p) = self.pixel_from_body(view, &body) {
                return (p, body);
            }
        }
        (self.pixel_by_method(view), body)
    }

    /// The pixel by the plan's method, without the whole-disk shortcut: from the pixel table
    /// where it holds the frame, else directly.
    fn pixel_by_method(&self, view: &SphereView) -> PixelValue {
        if let Some(table) = &self.pixel_table {
            let node = |v: &SphereView| {
                let plan = crate::integrate::method::IntegratorPlan {
                    tolerance: NODE_TOLERANCE * self.plan.integrator.tolerance,
                    ..self.plan.integrator
                };
                let p = plan.pixel_value(&self.footprint(*v), || self.exact(v));
                Estimate {
                    value: p.value,
                    error: p.error,
                    evaluations: p.evaluations,
                    converged: p.converged,
                }
            };
            if let Some((value, error)) = table.get(view, node) {
                return PixelValue {
                    value,
                    error,
                    evaluations: 0,
                    converged: true,
                };
            }
        }
        self.plan
            .integrator
            .pixel_value(&self.footprint(*view), || self.exact(view))
    }

    /// Whether the pixel's value is the body irradiance over ∫ W dA: irradiance weighting
    /// (whose W dA is cos θ dω, the body irradiance's measure), a quadrature method (auto or
    /// adaptive; a sampler samples the pixel), no closed form, and the pixel containing the
    /// whole disk (its footprint integral is then the whole disk's).
    fn pixel_is_body(&self, view: &SphereView) -> bool {
        use crate::integrate::method::IntegratorMethod as M;
        let fp = self.footprint(*view);
        let rho = view.tan_alpha;
        let r = fp.rect;
        fp.weighting == crate::camera::Weighting::Irradiance
            && matches!(self.plan.integrator.method, M::Auto | M::Adaptive)
            && self.plan.surface.uniform_radiance().is_none()
            && r.x0 <= -rho
            && r.x1 >= rho
            && r.y0 <= -rho
            && r.y1 >= rho
    }

    /// The pixel as `body`/∫ W dA (evaluations 0: they are the body irradiance's), where the
    /// quotient keeps its digits: None when `body` is not a normal number with room to spare
    /// (a scale near the ends of the f64 range; the pixel is then integrated on its own,
    /// in the scaled form that never forms the product of the scales).
    fn pixel_from_body(&self, view: &SphereView, body: &PixelValue) -> Option<PixelValue> {
        let norm = self
            .plan
            .camera
            .weighting
            .rect_integral(&self.footprint(*view).rect);
        let value = body.value / norm;
        let normal = |v: f64| v == 0.0 || (v.is_finite() && v.abs() >= 1e-280 && v.abs() <= 1e280);
        (normal(body.value) && normal(value) && normal(body.error / norm)).then(|| PixelValue {
            value,
            error: body.error / norm,
            evaluations: 0,
            converged: body.converged,
        })
    }
}

/// Whether runs may interpolate across frames: yes, unless the environment variable
/// `LUNACAM_TABLES` is `off` (for measuring the frame-by-frame path against the tables:
/// `LUNACAM_TABLES=off lunacam bench`; values agree within their estimates either way).
fn tables_enabled() -> bool {
    static ON: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    *ON.get_or_init(|| std::env::var("LUNACAM_TABLES").map_or(true, |v| v != "off"))
}

/// The α of the run's first and last frames, widened by 1e-9 relative (the frames between lie
/// in that range: distances spaced linearly or logarithmically between the ends, or times on
/// a straight-line trajectory, whose distance is monotone): the part of α a run's tables
/// cover, known from the plan alone. None for times along a ballistic trajectory (whose
/// distance may rise and fall; those runs keep the direct path).
pub fn frames_alpha_range(plan: &Plan) -> Option<(f64, f64)> {
    let frames = FrameAlphas::of(plan)?;
    let (a0, a1) = (frames.alpha(0), frames.alpha(plan.frames.count - 1));
    Some((a0.min(a1) * (1.0 - 1e-9), a0.max(a1) * (1.0 + 1e-9)))
}

/// The α of a run's frames where the plan fixes their distances in advance: d = p + q·v for
/// the schedule's values v (distances, p = 0 and q = 1; or times on a straight line, from its
/// start at its speed), monotone in the frame index, so α is too.
#[derive(Debug, Clone, Copy)]
struct FrameAlphas {
    schedule: crate::config::FrameSchedule,
    p: f64,
    q: f64,
    radius: f64,
}

impl FrameAlphas {
    /// None for times along a ballistic trajectory, or frames not all outside the body.
    fn of(plan: &Plan) -> Option<Self> {
        use crate::config::FrameRange;
        use crate::trajectory::TrajectoryPlan;
        let (p, q) = match (plan.frames.range, &plan.trajectory) {
            (FrameRange::Distance { .. }, _) => (0.0, 1.0),
            (
                FrameRange::Time { .. },
                TrajectoryPlan::Linear {
                    start_distance_m,
                    speed_m_s,
                },
            ) => (*start_distance_m, *speed_m_s),
            _ => return None,
        };
        let f = FrameAlphas {
            schedule: plan.frames,
            p,
            q,
            radius: plan.radius_m,
        };
        let n = plan.frames.count;
        (f.distance(0) > f.radius && f.distance(n - 1) > f.radius).then_some(f)
    }

    fn distance(&self, i: u64) -> f64 {
        self.p + self.q * self.schedule.value(i)
    }

    fn alpha(&self, i: u64) -> f64 {
        SphereView::new(self.radius, self.distance(i)).angular_radius_rad()
    }

    /// How many frames have α < x (`strict`) or ≤ x, by bisection on the monotone index.
    fn below(&self, x: f64, strict: bool) -> u64 {
        let n = self.schedule.count;
        let inside = |i: u64| {
            let a = self.alpha(i);
            if strict {
                a < x
            } else {
                a <= x
            }
        };
        let increasing = self.alpha(n - 1) >= self.alpha(0);
        // the first index where `inside` differs from its value at 0, by bisection
        let first = inside(0);
        let (mut lo, mut hi) = (0u64, n);
        while lo < hi {
            let m = lo + (hi - lo) / 2;
            if inside(m) == first {
                lo = m + 1;
            } else {
                hi = m;
            }
        }
        match (increasing, first) {
            (true, true) => lo,
            (false, false) => n - lo,
            (true, false) => 0,
            (false, true) => n,
        }
    }

    /// How many frames have α in [a, b].
    fn count_in(&self, a: f64, b: f64) -> u64 {
        self.below(b, false).saturating_sub(self.below(a, true))
    }
}

/// The points of [`pixel_events`]' grid over the whole scale, from where an image point comes
/// onto the disk (1e-10 of its α there) to the surface.
const EVENT_GRID: usize = 2048;

/// The angular radii α in `range` at which the centred square [−u, u]² changes how the limb and
/// the terminator cut it, where the pixel value as a function of α has a power of a square
/// root: the limb through the edges' midpoints (tan α = u) and through the corners
/// (tan α = √2·u); the terminator through a corner, and tangent to an edge (with the sun in
/// the x–z plane the terminator's extreme x lies on y = 0, so through the points (±u, 0)),
/// each found as a root of μ₀ at that image point by bracketing on a grid geometric in the
/// distance from where the point comes onto the disk (as fine there as the pixel is small),
/// and bisection to the last bit. The grid covers only the part of that scale the range
/// holds, at the density of [`EVENT_GRID`] points over the whole of it.
pub fn pixel_events(u: f64, sun: glam::DVec3, range: (f64, f64)) -> Vec<f64> {
    let mut out = vec![u.atan(), (std::f64::consts::SQRT_2 * u).atan()];
    let hi = std::f64::consts::FRAC_PI_2 - crate::pipeline::distance_table::SURFACE_GAP;
    for &(x, y) in &[(u, 0.0), (-u, 0.0), (u, u), (-u, u)] {
        let r2: f64 = x * x + y * y;
        let lo = r2.sqrt().atan(); // the point is on the disk for α above this
                                   // μ₀ at image point (x, y) on the sphere of angular radius α (the hit point's normal
                                   // in closed form, as footprint_interior has it)
        let mu0 = |alpha: f64| {
            let (sa, ca) = alpha.sin_cos();
            let rho2 = (sa / ca) * (sa / ca);
            let t = (r2 / rho2).min(1.0);
            let sigma = (1.0 - t).sqrt();
            let q2 = 1.0 + r2;
            let d = 1.0 / sa;
            let m = ((d - 1.0) + t / (1.0 + sigma)) / q2;
            let n = glam::DVec3::new(m * x, m * y, (d * r2 + sigma) / q2);
            n.dot(sun)
        };
        // the grid geometric in α − lo over [1e-10·lo, hi − lo]: as fine near lo (where the
        // point has just come onto the disk, and a crescent's roots crowd) as the pixel is
        // small; of it, the part over the range (widened by a grid step each way)
        let (full0, full1) = ((1e-10 * lo).ln(), (hi - lo).ln());
        let step = (full1 - full0) / EVENT_GRID as f64;
        let (r0, r1) = (range.0.min(hi), range.1.min(hi));
        if r1 <= lo {
            continue; // the point is off the disk over the whole range
        }
        let g0 = if r0 > lo {
            ((r0 - lo).ln() - step).max(full0)
        } else {
            full0
        };
        let g1 = ((r1 - lo).ln() + step).min(full1);
        let points = (((g1 - g0) / step).ceil() as usize).max(1);
        let at = |i: usize| lo + (g0 + (g1 - g0) * i as f64 / points as f64).exp();
        let mut prev = (at(0), mu0(at(0)));
        for i in 1..=points {
            let a = at(i);
            let v = mu0(a);
            if (v > 0.0) != (prev.1 > 0.0) {
                let (mut l, mut h) = (prev.0, a);
                let left_positive = prev.1 > 0.0;
                for _ in 0..200 {
                    let m = 0.5 * (l + h);
                    if m <= l || m >= h {
                        break;
                    }
                    if (mu0(m) > 0.0) == left_positive {
                        l = m;
                    } else {
                        h = m;
                    }
                }
                out.push(0.5 * (l + h));
            }
            prev = (a, v);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::parse_plan;
    use std::path::Path;

    /// A sunlit test plan: `law` at phase `g`, u = 0.01, R = 1, tolerance 1e-12, camera
    /// starting at `start` m, `frames` the [frames] table's keys.
    pub(super) fn plan_with(law: &str, g: f64, start: f64, frames: &str) -> Plan {
        let toml = format!(
            "name = \"t\"\n[body]\nradius_m = 1.0\n[surface]\nmodel = \"{law}\"\nalbedo = 0.12\n[sun]\nirradiance_w_m2 = 1361.0\nphase_angle_deg = {g}\n[camera]\nfocal_length_m = 0.05\npixel_pitch_m = 1.0e-3\n[trajectory]\nkind = \"linear\"\nstart_distance_m = {start:?}\nspeed_m_s = 1.0\n[frames]\n{frames}\n[integrator]\nmethod = \"adaptive\"\ntolerance = 1e-12\n"
        );
        parse_plan(&toml, Path::new("t.toml")).unwrap()
    }

    fn plan(law: &str, g: f64) -> Plan {
        plan_with(law, g, 2.0, "count = 2\nstart_s = 1.0\nend_s = 2.0")
    }

    #[test]
    fn a_pixel_containing_the_disk_is_the_body_irradiance_and_agrees_with_its_own_quadrature() {
        // Falloff (the pixel, half-width 0.01, contains the disk for d/R > 100): the pixel
        // from the body irradiance against the pixel's own footprint quadrature at 1e-12:
        // within 1e-12 relative and within the two estimates; pixel() and pixel_and_body()
        // the same bits; and outside the falloff pixel_and_body leaves the pixel alone.
        for law in crate::scene::surface::Surface::SUNLIT_NAMES {
            for &g in &[0.0, 30.0, 90.0, 150.0] {
                let p = plan(law, g);
                let eval = PixelEvaluator::new(&p);
                for &d in &[100.5, 300.0, 1e4, 1e8] {
                    let view = eval.view(d);
                    assert!(eval.pixel_is_body(&view), "{law} g={g} d={d}");
                    let (pixel, body) = eval.pixel_and_body(&view);
                    let own = eval.pixel_by_method(&view);
                    let alone = eval.pixel(&view);
                    assert_eq!(pixel.value.to_bits(), alone.value.to_bits());
                    assert_eq!(body, eval.body_irradiance(&view));
                    assert_eq!(pixel.evaluations, 0);
                    let diff = (pixel.value - own.value).abs();
                    let floor = 8.0 * f64::EPSILON * own.value.abs();
                    let case = format!("{law} g={g} d={d}: {} vs {}", pixel.value, own.value);
                    assert!(diff <= 1e-12 * own.value.abs() + floor, "{case}");
                    assert!(diff <= pixel.error + own.error + floor, "{case}");
                }
                let view = eval.view(50.0);
                assert!(!eval.pixel_is_body(&view));
                let (pixel, _) = eval.pixel_and_body(&view);
                assert_eq!(pixel, eval.pixel_by_method(&view));
            }
        }
    }
}

#[cfg(test)]
mod table_tests {
    use super::*;

    fn plan(law: &str, g: f64) -> Plan {
        plan_to(law, g, 1e8)
    }

    /// 2000 frames log-spaced from d/R = 1 + 1e-9 to `to`.
    fn plan_to(law: &str, g: f64, to: f64) -> Plan {
        let frames = format!("count = 2000\nfrom_distance_m = 1.000000001\nto_distance_m = {to:?}");
        super::tests::plan_with(law, g, 1.0000000005, &frames)
    }

    /// Frames from the tables against the same frames computed directly, d/R from 1 + 1e-9 to
    /// 1e8 (body) and to 141 (pixel: plateau and transition of a pixel of half-width 0.01),
    /// each in a run of 2000 frames over that range (the tables are sized to the frames they
    /// serve): (frames served by the table, worst relative difference, worst difference over
    /// the sum of the two estimates). Every difference must lie within 1e-12 relative and
    /// within the two estimates.
    fn compare(law: &str, g: f64) -> [(usize, f64, f64); 2] {
        let (p, q) = (plan(law, g), plan_to(law, g, 141.0));
        let direct = PixelEvaluator::with_tables(&p, false);
        let table = PixelEvaluator::new(&p);
        let pixel_table = PixelEvaluator::new(&q);
        let m = 400;
        let mut out = [(0, 0.0f64, 0.0f64); 2];
        for i in 0..m {
            for (k, out) in out.iter_mut().enumerate() {
                let d = if k == 0 {
                    (1.0 + 1e-9) * 10f64.powf(8.0 * i as f64 / m as f64)
                } else {
                    (1.0 + 1e-9) * 141f64.powf(i as f64 / m as f64)
                };
                let v = direct.view(d);
                let (a, b) = if k == 0 {
                    (direct.body_irradiance(&v), table.body_irradiance(&v))
                } else if direct.pixel_is_body(&v) {
                    continue;
                } else {
                    (direct.pixel(&v), pixel_table.pixel(&v))
                };
                if b.evaluations > 0 {
                    assert_eq!(a, b, "{law} g={g} d={d}: a frame left to the direct path");
                    continue;
                }
                let diff = (a.value - b.value).abs();
                let case = format!("{law} g={g} d={d} ({k}): {} vs {}", a.value, b.value);
                assert!(diff <= 1e-12 * a.value.abs(), "{case}");
                assert!(
                    diff <= a.error + b.error,
                    "{case}: estimates {} {}",
                    a.error,
                    b.error
                );
                out.0 += 1;
                out.1 = out.1.max(diff / a.value.abs());
                out.2 = out.2.max(diff / (a.error + b.error));
            }
        }
        out
    }

    #[test]
    fn tabulated_frames_agree_with_direct_ones_within_both_estimates_and_most_are_tabulated() {
        for law in crate::scene::surface::Surface::SUNLIT_NAMES {
            for &g in &[0.0, 30.0, 60.0, 90.0, 150.0] {
                let [body, pixel] = compare(law, g);
                println!("{law} g={g}: body {body:?}, pixel {pixel:?}");
                if g <= 60.0 {
                    // where the direct path is cheap the tables serve most frames (measured:
                    // body 400 of 400; pixel 373 of 400 but for the ratio laws at g = 0, 264,
                    // where the plateau's first segment after the limb leaves the corners is
                    // left to the direct path)
                    assert!(body.0 >= 390, "{law} g={g}: body {body:?}");
                    assert!(pixel.0 >= 250, "{law} g={g}: pixel {pixel:?}");
                }
            }
        }
    }

    /// Every frame of a 2000-frame run from 1 + 1e-7 R to 1e15 R, interpolated against direct:
    /// within 1e-12 relative or within the two estimates. Regressions of a review's two
    /// reproducers: (g = 120°, a/f = 1e-5) where the lit crescent enters the pixel (the events
    /// grid missed it and a piece of dark nodes served 0 ± 0 for 27 lit frames), and
    /// (g = 0°, a/f = 1e-8) where a plateau piece spanning decades converged on its first five
    /// points, all far above α ~ a/f (24 % off, claiming 6e-13).
    #[test]
    fn every_frame_of_a_wide_run_agrees_with_its_direct_value() {
        for (law, g, pitch) in [
            ("lambertian", 120.0, 5e-7),
            ("lambertian", 0.0, 5e-10),
            ("lommel-seeliger", 170.0, 1e-5),
        ] {
            let toml = format!(
                "name = \"t\"\n[body]\nradius_m = 1737400.0\n[surface]\nmodel = \"{law}\"\nalbedo = 0.12\n[sun]\nirradiance_w_m2 = 1361.0\nphase_angle_deg = {g:?}\n[camera]\nfocal_length_m = 0.05\npixel_pitch_m = {pitch:e}\n[trajectory]\nkind = \"linear\"\nstart_distance_m = 1737400.08687\nspeed_m_s = 2400.0\n[frames]\ncount = 2000\nspacing = \"log\"\nfrom_distance_m = 1737400.17374\nto_distance_m = 1.7374e21\n[integrator]\nmethod = \"adaptive\"\ntolerance = 1e-12\n"
            );
            let p = crate::config::parse_plan(&toml, std::path::Path::new("t.toml")).unwrap();
            let (direct, table) = (
                PixelEvaluator::with_tables(&p, false),
                PixelEvaluator::new(&p),
            );
            let mut served = 0;
            for i in 0..p.frames.count {
                let d = p.frames.value(i);
                let v = direct.view(d);
                for (a, b) in [
                    (direct.pixel(&v), table.pixel(&v)),
                    (direct.body_irradiance(&v), table.body_irradiance(&v)),
                ] {
                    served += (b.evaluations == 0 && a.evaluations > 0) as u32;
                    let diff = (a.value - b.value).abs();
                    let ok = diff <= 1e-12 * a.value.abs() || diff <= a.error + b.error;
                    assert!(
                        ok,
                        "{law} g={g} a/f={} d={d}: {} vs {} ± {}",
                        2.0 * pitch / 0.1,
                        a.value,
                        b.value,
                        b.error
                    );
                }
            }
            assert!(
                served > 1000,
                "{law} g={g}: the tables served {served} values"
            );
        }
    }

    #[test]
    fn the_events_are_the_limb_and_terminator_crossings_of_the_pixel() {
        // g = 30°, u = 0.01: the limb through the edges' midpoints and corners; the terminator
        // through (−u, 0) and (−u, ±u): there μ₀ = 0 to rounding
        let p = plan("lambertian", 30.0);
        let s = p.sun.unwrap().direction();
        let ev = pixel_events(0.01, s, (1e-6, 1.5));
        assert_eq!(ev[0], 0.01f64.atan());
        assert_eq!(ev[1], (std::f64::consts::SQRT_2 * 0.01).atan());
        assert_eq!(ev.len(), 4, "{ev:?}");
        for &a in &ev[2..] {
            let e = PixelEvaluator::with_tables(&p, false);
            let view = SphereView::from_sin_cos(a.sin(), a.cos());
            // the pixel's value is continuous across an event: equal on both sides to 1e-9
            let near = |h: f64| {
                let v = SphereView::from_sin_cos((a * (1.0 + h)).sin(), (a * (1.0 + h)).cos());
                e.pixel(&v).value
            };
            let (lo, hi) = (near(-1e-9), near(1e-9));
            assert!((lo - hi).abs() <= 1e-8 * lo.abs(), "{a}: {lo} {hi}");
            assert!(e.pixel(&view).converged);
        }
    }

    #[test]
    fn the_events_in_a_range_are_those_of_the_whole_grid_that_lie_in_it() {
        // the grid over a run's range only finds the roots the whole grid finds there, to a
        // few ulps (bisected from other brackets), at every phase and for pixels of 1e-8 to
        // 0.3 rad; ranges inside, across and beside where the points come onto the disk
        let full = (1e-12, std::f64::consts::FRAC_PI_2);
        for &g in &[0.0f64, 30.0, 89.0, 120.0, 150.0, 179.0] {
            let g = g.to_radians();
            let s = glam::DVec3::new(g.sin(), 0.0, g.cos());
            for &u in &[1e-8, 1e-5, 0.01, 0.3] {
                let all = pixel_events(u, s, full);
                let c = (std::f64::consts::SQRT_2 * u).atan();
                for &(lo, hi) in &[
                    (0.5 * c, 2.0 * c),
                    (c, 1.5),
                    (1.2 * c, 40.0 * c),
                    (0.9 * c, c * (1.0 + 1e-6)),
                ] {
                    let hi = hi.min(1.5);
                    let within = |v: &Vec<f64>| {
                        let mut w: Vec<f64> = v[2..]
                            .iter()
                            .copied()
                            .filter(|&a| a > lo && a < hi)
                            .collect();
                        w.sort_by(f64::total_cmp);
                        w
                    };
                    let (want, got) = (within(&all), within(&pixel_events(u, s, (lo, hi))));
                    assert_eq!(
                        want.len(),
                        got.len(),
                        "g {g} u {u} [{lo}, {hi}]: {want:?} {got:?}"
                    );
                    for (a, b) in want.iter().zip(&got) {
                        assert!(
                            (a - b).abs() <= 4.0 * f64::EPSILON * a,
                            "g {g} u {u}: {a} {b}"
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn the_frames_in_an_interval_of_alpha_are_counted_as_one_by_one() {
        // by bisection on the index, against counting every frame: distances (log and
        // linear spacing), and times on a straight line outward and inward
        let cases = [
            (
                "count = 2000\nfrom_distance_m = 1.000000001\nto_distance_m = 1e8",
                1.0000000005,
            ),
            (
                "count = 777\nspacing = \"linear\"\nfrom_distance_m = 1.5\nto_distance_m = 90.0",
                1.0000000005,
            ),
            ("count = 1000\nstart_s = 1e-3\nend_s = 500.0", 1.5),
        ];
        for (frames, start) in cases {
            let p = super::tests::plan_with("lambertian", 30.0, start, frames);
            let f = FrameAlphas::of(&p).expect("distances known in advance");
            let alphas: Vec<f64> = (0..p.frames.count).map(|i| f.alpha(i)).collect();
            let (lo, hi) = frames_alpha_range(&p).unwrap();
            for k in 0..60 {
                let a = lo + (hi - lo) * ((k * 7919) % 60) as f64 / 60.0;
                let b = a + (hi - lo) * (k % 13) as f64 / 13.0;
                let want = alphas.iter().filter(|&&x| x >= a && x <= b).count() as u64;
                assert_eq!(f.count_in(a, b), want, "{frames}: [{a}, {b}]");
            }
            // a frame's own α counts, at either end of the interval
            let a = alphas[17];
            assert_eq!(f.count_in(a, a), 1, "{frames}");
            assert_eq!(f.count_in(lo, hi), p.frames.count, "{frames}");
        }
        // inward on a straight line (negative speed): the same by the schedule's times
        let mut p = super::tests::plan_with(
            "lambertian",
            30.0,
            100.0,
            "count = 600\nspacing = \"linear\"\nstart_s = 0.0\nend_s = 90.0",
        );
        if let crate::trajectory::TrajectoryPlan::Linear { speed_m_s, .. } = &mut p.trajectory {
            *speed_m_s = -1.0;
        }
        let f = FrameAlphas::of(&p).expect("distances known in advance");
        let alphas: Vec<f64> = (0..p.frames.count).map(|i| f.alpha(i)).collect();
        let (lo, hi) = frames_alpha_range(&p).unwrap();
        let mid = 0.5 * (lo + hi);
        let want = alphas.iter().filter(|&&x| x >= lo && x <= mid).count() as u64;
        assert_eq!(f.count_in(lo, mid), want);
    }

    #[test]
    fn runs_whose_distance_is_not_known_in_advance_keep_the_direct_path() {
        let mut p = plan("lambertian", 30.0);
        assert!(frames_alpha_range(&p).is_some());
        p.frames.count = 100; // below TABLE_MIN_FRAMES
        let e = PixelEvaluator::new(&p);
        assert!(e.body_table.is_none() && e.pixel_table.is_none());
    }
}
