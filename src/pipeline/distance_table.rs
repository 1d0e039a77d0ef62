//! A frame's value as a function of the distance, interpolated across the frames of a run.
//!
//! For a run's plan (one body, one surface law, one sun direction, one pixel) a frame's
//! whole-disk irradiance depends on the distance only, through the angular radius α: it is
//! sin²α·G(α) with G piecewise analytic on (0, π/2); so is the centre pixel's value. So
//! instead of one footprint quadrature per frame, a run with many frames evaluates G by the
//! quadrature at the Chebyshev points of the first kind on each piece once, and every frame
//! by Clenshaw's recurrence on the interpolant: a few hundred nanoseconds instead of
//! microseconds, at the same tolerance, with an error estimate of its own (below). The
//! pixel's pieces end where the limb or the terminator crosses the pixel's corners and
//! edges ([`crate::pipeline::evaluator::pixel_events`]).
//!
//! **Pieces and the map.** G is analytic between the α where the region's shape changes, and
//! has at most a power of a square root at those ends (the limb circle tangent to the
//! terminator: α* = min(g, π − g) for phase angle g, where the lit region's boundary starts to
//! cross the visible cap). On a piece [a, b] the variable is x ∈ [−1, 1] with
//! α = a + (b − a)·sin²θ, θ = π(x + 1)/4: α − a and b − α are quadratic in x + 1 and 1 − x, so
//! a √ at either end becomes analytic in x and the interpolant converges geometrically. x is
//! taken from τ = (α − a)/(b − a) and 1 − τ = (b − α)/(b − a), each formed from its own side
//! (b − α from π/2 − α = atan2(cos α, sin α) near the surface), so neither end loses digits.
//!
//! **Degree and error.** Each piece starts at 5 points and triples (the points nest, no value
//! is computed twice) up to 135, until the estimate below is within ¾ of the tolerance of the
//! largest |G| at the nodes. No point is an end of the piece: at α* the lit part of the cap
//! shrinks to nothing, where a quadrature to a relative tolerance is at its most expensive. A
//! piece that does not converge, or whose coefficients' decay says it will not by 135 points,
//! or that has a node whose quadrature failed, is halved (in log α where it spans more than a
//! factor 4; six times at most), and a part that
//! never converges is left to the direct quadrature, as is a segment whose every node is dark.
//! Told how many of the run's frames lie in an interval ([`DistanceTable::with_frames`]), a
//! segment takes at most ¾ of a node per frame it holds, and a piece spends at most a budget
//! per frame of its own (about what half its frames would cost directly); past it the rest of
//! the piece is direct too. The budget counts per piece, in the piece's own order, so what is
//! tabulated does not depend on which frames came first. The estimate for a frame
//! is
//!
//!   tail + Λ_N·max_j e_j + rounding + |dG/dα|max·α·8ε,
//!
//! tail = Σ_{k≥2N/3}|c_k| (the error of the two-thirds-degree interpolant: conservative for the one
//! used), Λ_N the Lebesgue constant's bound times the nodes' own error estimates e_j (each node
//! taken at a sixteenth of the tolerance), Clenshaw's rounding, and the rounding of α itself
//! (a few ulps from the distance) through the steepest slope of the piece. A frame whose
//! estimate exceeds the tolerance times its own |G| (G small against the piece's largest, as
//! on a thin crescent) is computed directly, as is any frame outside the tabulated α.
//!
//! **What stays the same.** A piece's interpolant depends on the plan only (not on which frames
//! asked for it, or on the thread that built it), so values are identical across thread
//! counts and resumed runs. Pieces are built when a frame first needs them.

use crate::camera::regime::SphereView;
use crate::integrate::gauss_kronrod::Estimate;
use crate::numeric::chebyshev;
use std::f64::consts::{FRAC_PI_2, PI};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::OnceLock;

/// The smallest α tabulated (d/R = 1e12); farther frames are computed directly.
pub const ALPHA_MIN: f64 = 1e-12;
/// π/2 minus the largest α tabulated (d − R ≈ 5e-15 R); closer frames are computed directly.
pub const SURFACE_GAP: f64 = 1e-7;
/// The numbers of points tried on a piece (each set contains the one before).
const POINTS: [usize; 4] = [5, 15, 45, 135];
/// How many times a piece may be halved when its interpolant does not converge.
const MAX_SPLITS: u32 = 6;
/// The nodes' quadrature runs at this fraction of the tolerance.
pub const NODE_TOLERANCE: f64 = 0.0625;
/// A node whose quadrature costs more evaluations than this (the direct path bisecting, as
/// where the terminator meets the limb at a camera on the surface) leaves its segment to the
/// direct path: halving the segment would not make its nodes cheaper.
const MAX_NODE_EVALUATIONS: u64 = 4000;

/// An interpolant of G on one piece of α, or the verdict that frames there are computed
/// directly.
#[derive(Debug, Clone)]
struct Segment {
    a: f64,
    b: f64,
    fit: Option<Fit>,
    /// The evaluations its own fit cost (an attempt that ended in halving is counted in
    /// neither half).
    cost: u64,
}

#[derive(Debug, Clone)]
struct Fit {
    coefficients: Vec<f64>,
    /// tail + Λ·max e_j + rounding, absolute, uniform on the segment.
    error: f64,
    /// max |dG/dα|·α on the segment (for the rounding of a frame's α).
    slope: f64,
}

/// Why a segment has no interpolant: it did not converge, or will not by the last degree, or
/// a node failed or cost too much, or its next degree would outgrow its frames (halve it); or
/// every node is dark, or it holds too few frames to pay for the least fit (leave it to the
/// direct path whole); or the piece's budget of nodes is spent (leave it, and the rest of the
/// piece, to the direct path).
enum Stop {
    Split,
    Dark,
    Few,
    Budget,
}

/// How many of the run's frames have their α in [a, b] (see [`DistanceTable::with_frames`]).
pub type FrameCount = Box<dyn Fn(f64, f64) -> u64 + Send + Sync>;

/// A segment takes at most this many nodes per frame it holds, as the ratio (numerator,
/// denominator): a node costs about 1.3 frames' quadrature (at 1/16 of the tolerance), so a
/// fit of N nodes pays for itself over more than about 1.3·N frames.
const NODES_PER_FRAME: (u64, u64) = (3, 4);

/// What a piece's nodes have spent, and may.
struct Purse {
    spent: u64,
    budget: u64,
}

/// A lazily built, piecewise Chebyshev interpolant of a function of α.
pub struct DistanceTable {
    rel_tol: f64,
    /// The pieces' ends, increasing, in [ALPHA_MIN, π/2 − SURFACE_GAP]; none when empty.
    ends: Vec<f64>,
    pieces: Vec<OnceLock<Vec<Segment>>>,
    /// The most evaluations one piece's nodes may spend (the rest of the piece is then left
    /// to the direct path).
    budget: u64,
    /// With `frames`: a piece's budget per frame it holds.
    budget_per_frame: u64,
    /// The run's frames in [a, b], when known: a segment's nodes and a piece's budget are then
    /// sized to the frames they serve.
    frames: Option<FrameCount>,
    evaluations: AtomicU64,
}

/// Where α lies in [a, b]: x ∈ [−1, 1] of the map α = a + (b − a)·sin²(π(x + 1)/4).
fn x_of(view_alpha: (f64, f64), a: f64, b: f64) -> f64 {
    let (alpha, gap) = view_alpha; // α and π/2 − α, each keeping its relative digits
    let w = b - a;
    let tau = (alpha - a) / w;
    // θ = asin √τ from the nearer end's own side, so that θ and π/2 − θ keep their digits
    // (asin: a third of atan2's cost, and as accurate where its argument is ≤ √½)
    let theta = if tau <= 0.5 {
        tau.max(0.0).sqrt().asin()
    } else {
        // b − α: from π/2 − α when b is the surface end's neighbourhood (keeps its digits there)
        let one_minus_tau = if b > 0.25 * PI {
            (gap - (FRAC_PI_2 - b)) / w
        } else {
            (b - alpha) / w
        };
        FRAC_PI_2 - one_minus_tau.max(0.0).sqrt().asin()
    };
    theta * (4.0 / PI) - 1.0
}

/// The view at x of the piece [a, b] (the inverse of [`x_of`]), with sin α and cos α each
/// from the side that keeps its digits.
fn view_at(x: f64, a: f64, b: f64) -> SphereView {
    let theta = PI * (x + 1.0) / 4.0;
    let (st, ct) = theta.sin_cos();
    let w = b - a;
    if b > 0.25 * PI {
        // π/2 − α = (π/2 − b) + (b − a)·cos²θ
        let gap = (FRAC_PI_2 - b) + w * ct * ct;
        let (c, s) = gap.sin_cos();
        SphereView::from_sin_cos(s, c)
    } else {
        let alpha = a + w * st * st;
        let (s, c) = alpha.sin_cos();
        SphereView::from_sin_cos(s, c)
    }
}

impl DistanceTable {
    /// A table of G on [lo, hi] ∩ [ALPHA_MIN, π/2 − SURFACE_GAP] (the run's frames' α) with
    /// pieces ending at `breaks` (those inside the range are kept), to relative tolerance
    /// `rel_tol`, each piece spending at most `budget` evaluations.
    pub fn new(breaks: &[f64], range: (f64, f64), rel_tol: f64, budget: u64) -> Self {
        Self::graded(breaks, range, rel_tol, budget, f64::INFINITY)
    }

    /// As [`Self::new`], with every piece cut further so that no piece's ends are more than a
    /// factor `max_ratio` apart in α. For a function whose features sit at one scale of α (the
    /// pixel's, α ~ a/f) on a piece that spans decades, the few first points of a wide piece
    /// would all fall where it is flat and agree on a wrong interpolant; graded pieces put
    /// points at every scale.
    pub fn graded(
        breaks: &[f64],
        (lo, hi): (f64, f64),
        rel_tol: f64,
        budget: u64,
        max_ratio: f64,
    ) -> Self {
        let lo = lo.max(ALPHA_MIN);
        let hi = hi.min(FRAC_PI_2 - SURFACE_GAP).max(lo);
        let mut ends = vec![lo];
        let mut inner: Vec<f64> = breaks
            .iter()
            .copied()
            .filter(|&b| b > lo * (1.0 + 1e-9) && b < hi * (1.0 - 1e-9))
            .collect();
        inner.sort_by(f64::total_cmp);
        inner.dedup();
        ends.extend(inner);
        ends.push(hi);
        if max_ratio.is_finite() {
            let mut graded = vec![ends[0]];
            for w in ends.windows(2) {
                let k = ((w[1] / w[0]).ln() / max_ratio.ln()).ceil().max(1.0) as usize;
                for i in 1..k {
                    graded.push(w[0] * (w[1] / w[0]).powf(i as f64 / k as f64));
                }
                graded.push(w[1]);
            }
            ends = graded;
        }
        if ends[1] <= ends[0] {
            ends.truncate(1); // an empty range: no piece
        }
        let pieces = (1..ends.len()).map(|_| OnceLock::new()).collect();
        DistanceTable {
            rel_tol,
            ends,
            pieces,
            budget,
            budget_per_frame: 0,
            frames: None,
            evaluations: AtomicU64::new(0),
        }
    }

    /// The same table, told how many of the run's frames lie in an interval of α: a segment
    /// then takes at most [`NODES_PER_FRAME`] nodes per frame it holds (one that could not
    /// afford the 15 points of the least fit accepted is left to the direct path unbuilt, and
    /// a fit that would outgrow its frames is halved), and a piece's budget is
    /// `budget_per_frame` times its own frames (at most the table's budget): the tables never
    /// cost much more than the frames they serve would directly.
    pub fn with_frames(mut self, frames: FrameCount, budget_per_frame: u64) -> Self {
        self.frames = Some(frames);
        self.budget_per_frame = budget_per_frame;
        self
    }

    /// The segments built so far: (a, b, coefficients kept, evaluations its nodes cost), 0
    /// coefficients where frames are computed directly.
    pub fn segments(&self) -> Vec<(f64, f64, usize, u64)> {
        self.pieces
            .iter()
            .filter_map(|p| p.get())
            .flatten()
            .map(|s| {
                let kept = s.fit.as_ref().map_or(0, |f| f.coefficients.len());
                (s.a, s.b, kept, s.cost)
            })
            .collect()
    }

    /// The function's evaluations spent building the pieces so far.
    pub fn evaluations(&self) -> u64 {
        self.evaluations.load(Ordering::Relaxed)
    }

    /// G at `view` from the interpolant, with its error estimate: None where the frame is to
    /// be computed directly. `g` evaluates G at a view by the direct method (the nodes); it
    /// is called only while a piece is built, and must be the same function on every call.
    pub fn get(
        &self,
        view: &SphereView,
        g: impl Fn(&SphereView) -> Estimate,
    ) -> Option<(f64, f64)> {
        // α and π/2 − α, the smaller as the asin of its sine (≤ √½: well conditioned) and the
        // other as its complement (then above π/4, keeping its relative digits)
        let (alpha, gap) = if view.sin_alpha <= view.cos_alpha {
            let a = view.sin_alpha.asin();
            (a, FRAC_PI_2 - a)
        } else {
            let g = view.cos_alpha.asin();
            (FRAC_PI_2 - g, g)
        };
        let (lo, hi) = (self.ends[0], self.ends[self.ends.len() - 1]);
        if !(alpha >= lo && alpha <= hi) || self.pieces.is_empty() {
            return None;
        }
        // the piece: the last whose start is ≤ α
        let i = self.ends[1..]
            .partition_point(|&e| e < alpha)
            .min(self.pieces.len() - 1);
        let segments =
            self.pieces[i].get_or_init(|| self.build(self.ends[i], self.ends[i + 1], &g));
        let j = segments
            .partition_point(|s| s.b < alpha)
            .min(segments.len() - 1);
        let seg = &segments[j];
        let fit = seg.fit.as_ref()?;
        let x = x_of((alpha, gap), seg.a, seg.b);
        let value = chebyshev::clenshaw(&fit.coefficients, x);
        let error = fit.error + fit.slope * 8.0 * f64::EPSILON;
        (error <= self.rel_tol * value.abs()).then_some((value, error))
    }

    /// The segments of the piece [a, b].
    fn build(&self, a: f64, b: f64, g: &impl Fn(&SphereView) -> Estimate) -> Vec<Segment> {
        let mut out = Vec::new();
        let budget = match &self.frames {
            Some(frames) => (frames(a, b) * self.budget_per_frame).min(self.budget),
            None => self.budget,
        };
        let mut purse = Purse { spent: 0, budget };
        self.build_into(a, b, g, 0, &mut purse, &mut out);
        out
    }

    fn build_into(
        &self,
        a: f64,
        b: f64,
        g: &impl Fn(&SphereView) -> Estimate,
        depth: u32,
        purse: &mut Purse,
        out: &mut Vec<Segment>,
    ) {
        let before = purse.spent;
        match self.fit(a, b, g, purse) {
            Ok(fit) => out.push(Segment {
                a,
                b,
                fit: Some(fit),
                cost: purse.spent - before,
            }),
            Err(Stop::Split) if depth < MAX_SPLITS => {
                // halved in log α when the segment spans more than a factor 4 (a frame's value
                // changes on the scale of α itself), else in α
                let m = if b > 4.0 * a {
                    (a * b).sqrt()
                } else {
                    0.5 * (a + b)
                };
                self.build_into(a, m, g, depth + 1, purse, out);
                self.build_into(m, b, g, depth + 1, purse, out);
            }
            Err(_) => out.push(Segment {
                a,
                b,
                fit: None,
                cost: purse.spent - before,
            }),
        }
    }

    /// The interpolant of G on [a, b] at the first degree that meets ¾ of the tolerance at the
    /// smallest |G| of its nodes that is at least a hundredth of their largest.
    fn fit(
        &self,
        a: f64,
        b: f64,
        g: &impl Fn(&SphereView) -> Estimate,
        purse: &mut Purse,
    ) -> Result<Fit, Stop> {
        // the most nodes this segment's frames pay for
        let affordable = self.frames.as_ref().map_or(u64::MAX, |f| {
            f(a, b) * NODES_PER_FRAME.0 / NODES_PER_FRAME.1
        });
        if affordable < POINTS[1] as u64 {
            return Err(Stop::Few);
        }
        let mut last_tail = f64::INFINITY;
        let mut values: Vec<f64> = Vec::new();
        let mut errors: Vec<f64> = Vec::new();
        for &n in &POINTS {
            if n as u64 > affordable {
                return Err(Stop::Split); // the halves, with fewer points each, may converge
            }
            let xs = chebyshev::points(n);
            let (mut v, mut e) = (vec![0.0; n], vec![0.0; n]);
            let have = values.len(); // the points of n/3, every third of n's (j = 3i + 1)
            for (j, &x) in xs.iter().enumerate() {
                if have > 0 && j % 3 == 1 {
                    v[j] = values[j / 3];
                    e[j] = errors[j / 3];
                    continue;
                }
                if purse.spent >= purse.budget {
                    return Err(Stop::Budget);
                }
                let est = g(&view_at(x, a, b));
                purse.spent += est.evaluations.max(1);
                self.evaluations
                    .fetch_add(est.evaluations, Ordering::Relaxed);
                if !est.converged
                    || !est.value.is_finite()
                    || !est.error.is_finite()
                    || est.evaluations > MAX_NODE_EVALUATIONS
                {
                    return Err(Stop::Split);
                }
                v[j] = est.value;
                e[j] = est.error;
            }
            values = v;
            errors = e;
            // Every node exactly zero: the segment is dark (the pixel on the night side, the
            // body past α* at g > 90°), and its frames are left to the direct path, which
            // finds them dark or finds a crescent that entered between the nodes. (Halving it
            // only spent nodes on more zeros: at g = 150° six halvings of every piece, 100 000
            // evaluations in a 2000-frame run.)
            if values.iter().all(|&v| v == 0.0) {
                return Err(Stop::Dark);
            }
            // An exact zero among lit nodes is a dark part of the piece (a function analytic
            // on the piece that vanished on an interval would vanish on all of it): the edge
            // of that dark part is an event the breaks missed, so the piece is halved and,
            // if that never isolates it, left to the direct path.
            if values.contains(&0.0) {
                return Err(Stop::Split);
            }
            let c = chebyshev::coefficients(&values);
            let node_error = errors.iter().copied().fold(0.0, f64::max);
            let scale = values.iter().map(|v| v.abs()).fold(0.0, f64::max);
            let tail = chebyshev::tail(&c);
            let error =
                tail + chebyshev::lebesgue_bound(n) * node_error + chebyshev::clenshaw_rounding(&c);
            // a fit must serve its piece: every frame whose |G| is at least a hundredth of the
            // piece's largest (the nodes' smallest such |G| stands for them; below it, as on
            // a crescent vanishing at the piece's end, frames are computed directly), else
            // the next degree or the halves are worth their nodes
            let floor = values
                .iter()
                .map(|v| v.abs())
                .filter(|&v| v >= 0.01 * scale)
                .fold(scale, f64::min);
            let target = 0.75 * self.rel_tol * floor;
            // never from the first 5 points alone: their agreement is no evidence yet
            if n > POINTS[0] && error <= target {
                // the coefficients past the rounding floor are dropped (what they sum to is
                // added to the estimate: at most a quarter more)
                let (keep, dropped) = chebyshev::chop(&c, 0.25 * error);
                let mut c = c;
                c.truncate(keep);
                let slope = slope(&c, a, b);
                return Ok(Fit {
                    coefficients: c,
                    error: error + dropped,
                    slope,
                });
            }
            // the tail's rate from the last doubling: if keeping it up to the last degree
            // would not reach the target, halve now rather than spend the nodes
            let rate = tail / last_tail;
            let steps = POINTS.iter().filter(|&&m| m > n).count() as i32;
            if n >= 45 && steps > 0 && tail * rate.powi(steps) > target {
                return Err(Stop::Split);
            }
            last_tail = tail;
        }
        Err(Stop::Split)
    }
}

/// max |dG/dα|·α over [a, b] for the interpolant `c` (on a grid of 4n interior points, the
/// derivative by the Chebyshev derivative recurrence): the frame's α rounding term's slope.
fn slope(c: &[f64], a: f64, b: f64) -> f64 {
    let n = c.len() - 1; // the degree
                         // derivative coefficients: c'_{k−1} = c'_{k+1} + 2k·c_k
    let mut d = vec![0.0; n + 1];
    for k in (1..=n).rev() {
        let next = if k < n { d[k + 1] } else { 0.0 };
        d[k - 1] = next + 2.0 * k as f64 * c[k];
    }
    d[0] *= 0.5;
    let d = &d[..n.max(1)];
    let m = 4 * n;
    (0..m)
        .map(|i| {
            let theta = PI * 0.5 * (i as f64 + 0.5) / m as f64; // θ ∈ (0, π/2)
            let x = theta * (4.0 / PI) - 1.0;
            let (st, ct) = theta.sin_cos();
            // dα/dx = (b − a)·2 sinθ cosθ·π/4
            let dalpha_dx = (b - a) * 2.0 * st * ct * PI / 4.0;
            let alpha = a + (b - a) * st * st;
            (chebyshev::clenshaw(d, x) / dalpha_dx).abs() * alpha
        })
        .fold(0.0, f64::max)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn est(value: f64) -> Estimate {
        Estimate {
            value,
            error: 1e-17 * value.abs(),
            evaluations: 1,
            converged: true,
        }
    }

    #[test]
    fn the_map_and_its_inverse_agree_at_both_ends_of_a_piece() {
        // x → view → x → view returns the same α and π/2 − α to a few ulps (x itself moves
        // by up to √ε at a mapped end, where α does not depend on it to first order)
        let angles = |v: &SphereView| {
            (
                v.sin_alpha.atan2(v.cos_alpha),
                v.cos_alpha.atan2(v.sin_alpha),
            )
        };
        for &(a, b) in &[
            (ALPHA_MIN, 0.5),
            (0.5, FRAC_PI_2 - SURFACE_GAP),
            (1e-9, 1e-6),
        ] {
            for i in 0..=20 {
                let x = -1.0 + i as f64 / 10.0;
                let v = view_at(x, a, b);
                let back = view_at(x_of(angles(&v), a, b), a, b);
                let ((a1, g1), (a2, g2)) = (angles(&v), angles(&back));
                assert!(
                    (a1 - a2).abs() <= 8.0 * f64::EPSILON * a1,
                    "[{a}, {b}] x = {x}"
                );
                assert!(
                    (g1 - g2).abs() <= 8.0 * f64::EPSILON * g1.max(a1),
                    "[{a}, {b}] x = {x}"
                );
            }
        }
    }

    #[test]
    fn a_square_root_end_is_interpolated_to_the_tolerance_and_its_estimate_bounds_the_error() {
        // G(α) = 1 + (α₀ − α)^{3/2} below α₀ and 1 above (the shape of the cap tangent to
        // the terminator), α₀ = 0.4, as a piece break: within 1e-12 relative everywhere, and
        // the estimate above the true error
        let a0 = 0.4;
        let f = |v: &SphereView| {
            let al = v.sin_alpha.atan2(v.cos_alpha);
            est(1.0 + (a0 - al).max(0.0).powf(1.5))
        };
        let t = DistanceTable::new(&[a0], (0.0, FRAC_PI_2), 1e-12, 100_000);
        let mut worst = 0.0f64;
        for i in 1..2000 {
            let al = ALPHA_MIN + (FRAC_PI_2 - 2e-7) * i as f64 / 2000.0;
            let v = SphereView::from_sin_cos(al.sin(), al.cos());
            let (g, e) = t.get(&v, f).expect("tabulated");
            let want = f(&v).value;
            assert!(
                (g - want).abs() <= e,
                "α = {al}: {g} vs {want}, estimate {e}"
            );
            worst = worst.max((g - want).abs() / want);
        }
        assert!(worst < 1e-12, "{worst}");
        assert!(t.evaluations() <= 2 * 135, "{}", t.evaluations());
        // without the break the √ sits inside a piece: the table does not converge there and
        // hands those frames back (None), rather than returning a wrong value
        let t = DistanceTable::new(&[], (0.0, FRAC_PI_2), 1e-12, 100_000);
        let v = SphereView::from_sin_cos(0.39f64.sin(), 0.39f64.cos());
        match t.get(&v, f) {
            None => {}
            Some((g, e)) => assert!((g - f(&v).value).abs() <= e),
        }
    }

    #[test]
    fn a_component_the_first_points_alias_is_seen_by_the_tail_and_resolved() {
        // G = 1 + 1e-6·T_50(x) on one piece: at 15 points T_50 aliases to ∓T_10, at 45 to
        // −T_40, each inside the last third of the coefficients, so neither fit is accepted
        // (the piece is halved, and its halves resolve it). A tail over fewer of the last
        // coefficients (the last two: both 0 at 45 points) accepts the aliased fit, 2e-6 off.
        let (a, b) = (0.1, 0.2);
        let f = |v: &SphereView| {
            let al = v.sin_alpha.atan2(v.cos_alpha);
            let x = x_of((al, FRAC_PI_2 - al), a, b).clamp(-1.0, 1.0);
            est(1.0 + 1e-6 * (50.0 * x.acos()).cos())
        };
        let t = DistanceTable::new(&[], (a, b), 1e-12, 100_000);
        for i in 0..200 {
            let al = a + (b - a) * (i as f64 + 0.5) / 200.0;
            let v = SphereView::from_sin_cos(al.sin(), al.cos());
            if let Some((g, e)) = t.get(&v, f) {
                let want = f(&v).value;
                assert!(
                    (g - want).abs() <= e,
                    "α = {al}: {g} vs {want}, estimate {e}"
                );
            }
        }
        assert!(t.evaluations() > 135, "{}", t.evaluations());
    }

    #[test]
    fn a_node_that_did_not_converge_leaves_its_piece_to_the_direct_path() {
        let f = |v: &SphereView| Estimate {
            converged: v.sin_alpha < 0.3,
            ..est(1.0)
        };
        let t = DistanceTable::new(&[], (0.0, FRAC_PI_2), 1e-12, 100_000);
        let v = SphereView::from_sin_cos(0.1f64.sin(), 0.1f64.cos());
        // every split of [ALPHA_MIN, π/2) that reaches α > asin(0.3) fails; the one at 0.1
        // (the first quarter's first half… ) is fitted from converged nodes only
        if let Some((g, _)) = t.get(&v, f) {
            assert_eq!(g, 1.0);
        }
        let v = SphereView::from_sin_cos(1.0f64.sin(), 1.0f64.cos());
        assert!(t.get(&v, f).is_none());
    }

    #[test]
    fn frames_outside_the_tabulated_range_are_computed_directly() {
        let t = DistanceTable::new(&[], (0.0, FRAC_PI_2), 1e-12, 100_000);
        let f = |_: &SphereView| est(1.0);
        let far = SphereView::from_sin_cos(1e-13, 1.0);
        assert!(t.get(&far, f).is_none());
        let near = SphereView::from_sin_cos(1.0, 1e-8);
        assert!(t.get(&near, f).is_none());
        assert_eq!(t.evaluations(), 0);
    }
}
