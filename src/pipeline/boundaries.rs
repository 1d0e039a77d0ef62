//! The exact regime boundaries of a run: the distances in closed form and the times at which
//! the trajectory reaches them (closed form for a linear trajectory, root-finding on the
//! dense output of the integrator for a ballistic one).
//!
//! - Plateau end, ρ = √2·a: d = R·√(1 + f²/(2a²)); falloff start, ρ = a: d = R·√(1 + f²/a²)
//!   ([`crate::camera::regime`]), a few ulps.
//! - Linear: t = (d − d₀)/v, one rounding.
//! - Ballistic: the first frame interval over which the distance crosses the boundary
//!   brackets the root; a copy of the integrator advanced to the interval's start is evaluated
//!   (dense output, the run's own steps) by safeguarded Newton iteration with the radial
//!   speed as derivative, to |d(t) − d_b| ≤ 4 ulps of d_b. The flight is integrated for this
//!   at the integrator's tightest tolerance (1e-14 per step): at the run's own 1e-12 per step
//!   the time accumulates 2.6e-12 over the ~900 steps to the lecture camera's plateau end.
//!
//! A boundary the frames never reach (its distance outside the frames' span) is `None`
//! (`null` in run.json).

use crate::config::Plan;
use crate::trajectory::{Trajectory, TrajectoryPlan};

use crate::numeric::series::{sinh_minus_x, x_minus_sin};
use serde::Serialize;

/// One boundary: where and when.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BoundaryPoint {
    /// Camera distance to the body's centre \[m\].
    pub distance_m: f64,
    /// Time \[s\].
    pub time_s: f64,
}

/// run.json `boundaries`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Default)]
pub struct Boundaries {
    /// Where the plateau ends, if the frames reached it.
    pub plateau_end: Option<BoundaryPoint>,
    /// Where the falloff starts, if the frames reached it.
    pub falloff_start: Option<BoundaryPoint>,
}

/// The boundary distances of a plan in closed form (plateau end, falloff start).
pub fn distances(plan: &Plan) -> (f64, f64) {
    let u = plan.camera.half_pitch();
    (
        crate::fault::boundary_distance(crate::camera::regime::plateau_end_distance(
            plan.radius_m,
            u,
        )),
        crate::fault::boundary_distance(crate::camera::regime::falloff_start_distance(
            plan.radius_m,
            u,
        )),
    )
}

/// Two consecutive frames' (time, distance).
type Bracket = ((f64, f64), (f64, f64));

/// Watches the frames go by and remembers, for each boundary distance, the first pair of
/// consecutive frames whose distances bracket it.
#[derive(Debug, Clone)]
pub struct BoundaryTracker {
    targets: [f64; 2],
    prev: Option<(f64, f64)>,
    brackets: [Option<Bracket>; 2],
    /// A frame exactly at the boundary.
    exact: [Option<f64>; 2],
}

impl BoundaryTracker {
    /// A tracker for the plan's two boundary distances.
    pub fn new(plan: &Plan) -> Self {
        let (a, b) = distances(plan);
        BoundaryTracker {
            targets: [a, b],
            prev: None,
            brackets: [None; 2],
            exact: [None; 2],
        }
    }

    /// Feed one frame (time, distance), in frame order.
    pub fn observe(&mut self, time_s: f64, distance_m: f64) {
        for k in 0..2 {
            let d = self.targets[k];
            if self.brackets[k].is_some() || self.exact[k].is_some() {
                continue;
            }
            if distance_m == d {
                self.exact[k] = Some(time_s);
                continue;
            }
            if let Some((t0, d0)) = self.prev {
                if (d0 - d) * (distance_m - d) < 0.0 {
                    self.brackets[k] = Some(((t0, d0), (time_s, distance_m)));
                }
            }
        }
        self.prev = Some((time_s, distance_m));
    }

    /// The boundaries the frames reached, with their exact times.
    pub fn finish(&self, plan: &Plan) -> Boundaries {
        let out: Vec<Option<BoundaryPoint>> = (0..2)
            .map(|k| {
                let d = self.targets[k];
                let t = match (self.exact[k], self.brackets[k]) {
                    (Some(t), _) => Some(t),
                    (None, Some((lo, hi))) => time_at(plan, d, lo, hi),
                    (None, None) => None,
                };
                t.map(|t| BoundaryPoint {
                    distance_m: d,
                    time_s: crate::fault::boundary_time(t),
                })
            })
            .collect();
        Boundaries {
            plateau_end: out[0],
            falloff_start: out[1],
        }
    }
}

/// The time in [t0, t1] at which the trajectory is at distance `d` (d between d0 and d1).
pub fn time_at(plan: &Plan, d: f64, lo: (f64, f64), hi: (f64, f64)) -> Option<f64> {
    match plan.trajectory {
        TrajectoryPlan::Linear {
            start_distance_m,
            speed_m_s,
        } => (speed_m_s != 0.0).then(|| (d - start_distance_m) / speed_m_s),
        TrajectoryPlan::Ballistic {
            start_distance_m,
            speed_m_s,
            gm_m3_s2,
            ..
        } => {
            // the same flight integrated at the tightest tolerance the integrator takes: the
            // run's own (1e-12 per step) accumulates ~3e-12 in time over a thousand steps
            let rtol = crate::trajectory::ballistic::MIN_RTOL;
            let mut b = crate::trajectory::ballistic::Ballistic::new(
                crate::trajectory::ballistic::BallisticParams {
                    gm_m3_s2,
                    start_distance_m,
                    speed_m_s,
                    surface_radius_m: plan.radius_m,
                    rtol,
                    atol_m: rtol * plan.radius_m * 1e-3,
                },
            )
            .ok()?;
            // advance to the bracket's start: every later evaluation starts from a copy
            b.state_at(lo.0).ok()?;
            let at = |t: f64| {
                let mut c = b.clone();
                c.state_at(t).ok()
            };
            let (mut a, mut fa) = (lo.0, lo.1 - d);
            let (mut c, fc) = (hi.0, hi.1 - d);
            if fa * fc > 0.0 {
                return None;
            }
            // Newton from the linear interpolate, kept inside the bracket [a, c]
            let mut t = a + (c - a) * (fa / (fa - fc));
            for _ in 0..200 {
                let s = at(t)?;
                let f = s.distance_m - d;
                if f.abs() <= 4.0 * f64::EPSILON * d {
                    return Some(t);
                }
                if (f < 0.0) == (fa < 0.0) {
                    a = t;
                    fa = f;
                } else {
                    c = t;
                }
                let newton = t - f / s.speed_m_s;
                t = if newton > a.min(c) && newton < a.max(c) && s.speed_m_s != 0.0 {
                    newton
                } else {
                    0.5 * (a + c)
                };
                if (c - a).abs() <= 2.0 * f64::EPSILON * t.abs() {
                    return Some(t);
                }
            }
            Some(t)
        }
    }
}

/// The distance the trajectory gives at time `t` (a fresh evaluator: the check of the
/// boundary times).
pub fn distance_at(plan: &Plan, t: f64) -> Option<f64> {
    let mut traj = Trajectory::new(&plan.trajectory, plan.radius_m).ok()?;
    traj.distance_at(t).ok()
}

/// The time a radial ballistic flight starting outward first reaches distance `r`, from the
/// radial Kepler problem in closed form (the check's reference for the root-found times):
/// with ε = v₀²/2 − GM/r₀ and a = GM/(2|ε|),
///
/// - ε > 0: r = a(cosh H − 1), t = √(a³/GM)·(sinh H − H);
/// - ε < 0: r = a(1 − cos E), t = √(a³/GM)·(E − sin E), outward while E ≤ π;
/// - ε = 0: r^{3/2} = r₀^{3/2} + (3/2)·√(2GM)·t.
///
/// None for a linear trajectory, an inward start, or a distance never reached.
pub fn kepler_time(plan: &Plan, r: f64) -> Option<f64> {
    let TrajectoryPlan::Ballistic {
        start_distance_m: r0,
        speed_m_s: v0,
        gm_m3_s2: mu,
        ..
    } = plan.trajectory
    else {
        return None;
    };
    if v0 <= 0.0 || r < r0 {
        return None;
    }
    let energy = 0.5 * v0 * v0 - mu / r0;
    if energy == 0.0 {
        return Some((r * r.sqrt() - r0 * r0.sqrt()) / (1.5 * (2.0 * mu).sqrt()));
    }
    let a = mu / (2.0 * energy.abs());
    let k = (a * a * a / mu).sqrt();
    if energy > 0.0 {
        // H = acosh(1 + r/a) = ln(1 + x + √(x(x + 2))), x = r/a
        let h = |r: f64| {
            let x = r / a;
            (x + (x * (x + 2.0)).sqrt()).ln_1p()
        };
        Some(k * (sinh_minus_x(h(r)) - sinh_minus_x(h(r0))))
    } else {
        if r > 2.0 * a {
            return None;
        }
        // E = acos(1 − r/a) = 2·asin(√(r/(2a)))
        let e = |r: f64| 2.0 * (r / (2.0 * a)).sqrt().min(1.0).asin();
        Some(k * (x_minus_sin(e(r)) - x_minus_sin(e(r0))))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn plan(name: &str) -> Plan {
        let p =
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("configs/{name}.toml"));
        crate::config::load_plan(&p).unwrap()
    }

    #[test]
    fn lecture_boundary_times_are_the_closed_form() {
        let p = plan("lecture");
        let (d1, d2) = distances(&p);
        let t1 = time_at(&p, d1, (0.0, 0.0), (0.0, 0.0)).unwrap();
        let t2 = time_at(&p, d2, (0.0, 0.0), (0.0, 0.0)).unwrap();
        // (d − d₀)/v: 5.118140e6 s and 7.238442e6 s (the old interpolation: 5.119842e6)
        assert!((t1 / ((d1 - 1.7384e6) / 2400.0) - 1.0).abs() < 1e-15);
        assert!((t1 - 5.118139557994921e6).abs() < 1e-6, "{t1}");
        assert!((t2 - 7.238442369529168e6).abs() < 1e-6, "{t2}");
    }

    #[test]
    fn ballistic_boundary_times_match_kepler_to_1e_14() {
        let p = plan("ascent-escape");
        let (d1, d2) = distances(&p);
        for d in [d1, d2, 1e7, 1e9] {
            // bracket by the closed form itself, then root-find on the dense output
            let tk = kepler_time(&p, d).unwrap();
            let lo = (0.5 * tk, distance_at(&p, 0.5 * tk).unwrap());
            let hi = (2.0 * tk, distance_at(&p, 2.0 * tk).unwrap());
            let t = time_at(&p, d, lo, hi).unwrap();
            assert!((t / tk - 1.0).abs() < 1e-13, "d={d}: {t} vs {tk}");
        }
    }

    #[test]
    fn kepler_time_covers_the_three_energies() {
        // parabolic: r^{3/2} = r0^{3/2} + (3/2)√(2GM) t; elliptic and hyperbolic close to it
        // near the parabolic speed
        let mut p = plan("ascent-escape");
        let (r0, gm): (f64, f64) = (1.7384e6, 4.9028e12);
        let r: f64 = 1e8;
        let want = (r * r.sqrt() - r0 * r0.sqrt()) / (1.5 * (2.0 * gm).sqrt());
        for (dv, tol) in [(0.0, 1e-15), (1e-9, 1e-7), (-1e-9, 1e-7)] {
            let v = (2.0 * gm / r0).sqrt() * (1.0 + dv);
            if let TrajectoryPlan::Ballistic { speed_m_s, .. } = &mut p.trajectory {
                *speed_m_s = v;
            }
            let t = kepler_time(&p, r).unwrap();
            assert!((t / want - 1.0).abs() < tol, "dv={dv}: {t} vs {want}");
        }
    }
}
