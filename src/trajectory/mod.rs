//! Time → camera distance from the body's centre.
//!
//! `linear`: d(t) = start + speed·t. `ballistic`: radial motion under the body's gravity,
//! integrated by Dormand–Prince 5(4) with dense output (see [`ballistic`]).

pub mod ballistic;
mod ode;

use serde::Serialize;

/// A validated trajectory (`[trajectory]`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum TrajectoryPlan {
    /// d(t) = start + speed·t
    Linear {
        start_distance_m: f64,
        speed_m_s: f64,
    },
    /// radial motion under gravity
    Ballistic {
        start_distance_m: f64,
        speed_m_s: f64,
        gm_m3_s2: f64,
        tolerance: f64,
        /// End the sequence at the last frame before the camera reaches the surface (with a
        /// note) instead of refusing the configuration.
        stop_at_impact: bool,
    },
}

impl TrajectoryPlan {
    pub fn start_distance_m(&self) -> f64 {
        match *self {
            TrajectoryPlan::Linear {
                start_distance_m, ..
            }
            | TrajectoryPlan::Ballistic {
                start_distance_m, ..
            } => start_distance_m,
        }
    }

    /// Whether a ballistic sequence ends at the surface (`stop_at_impact = true`).
    pub fn stops_at_impact(&self) -> bool {
        matches!(
            self,
            TrajectoryPlan::Ballistic {
                stop_at_impact: true,
                ..
            }
        )
    }
}

/// A streaming evaluator of the trajectory: times must be non-decreasing across calls.
pub enum Trajectory {
    Linear { start_m: f64, speed_m_s: f64 },
    Ballistic(Box<ballistic::Ballistic>),
}

/// Why a trajectory cannot give a distance.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TrajectoryError {
    #[error("the camera reaches the body's surface at t = {time_s} s (distance {distance_m} m ≤ radius {radius_m} m); end the frames before then")]
    Inside {
        time_s: f64,
        distance_m: f64,
        radius_m: f64,
    },
    #[error("ballistic trajectory: {0}")]
    Ballistic(#[from] ballistic::BallisticError),
}

impl Trajectory {
    pub fn new(plan: &TrajectoryPlan, radius_m: f64) -> Result<Trajectory, TrajectoryError> {
        Ok(match *plan {
            TrajectoryPlan::Linear {
                start_distance_m,
                speed_m_s,
            } => Trajectory::Linear {
                start_m: start_distance_m,
                speed_m_s,
            },
            TrajectoryPlan::Ballistic {
                start_distance_m,
                speed_m_s,
                gm_m3_s2,
                tolerance,
                ..
            } => Trajectory::Ballistic(Box::new(ballistic::Ballistic::new(
                ballistic::BallisticParams {
                    gm_m3_s2,
                    start_distance_m,
                    speed_m_s,
                    surface_radius_m: radius_m,
                    rtol: tolerance,
                    atol_m: tolerance * radius_m * 1e-3,
                },
            )?)),
        })
    }

    /// Distance at time t [m].
    pub fn distance_at(&mut self, t_s: f64) -> Result<f64, TrajectoryError> {
        match self {
            Trajectory::Linear { start_m, speed_m_s } => Ok(*start_m + *speed_m_s * t_s),
            Trajectory::Ballistic(b) => Ok(b.state_at(t_s)?.distance_m),
        }
    }

    /// The integrator's work and error so far (None for a linear trajectory).
    pub fn stats(&self) -> Option<ballistic::BallisticStats> {
        match self {
            Trajectory::Linear { .. } => None,
            Trajectory::Ballistic(b) => Some(b.stats()),
        }
    }

    /// The closed-form impact time of a ballistic flight that falls back (None otherwise).
    pub fn predicted_impact_time_s(&self) -> Option<f64> {
        match self {
            Trajectory::Linear { .. } => None,
            Trajectory::Ballistic(b) => ballistic::Ballistic::predicted_impact_time_s(b.params()),
        }
    }

    /// Time at which a linear trajectory is at distance d (None for ballistic).
    pub fn time_at_distance(&self, d_m: f64) -> Option<f64> {
        match *self {
            Trajectory::Linear { start_m, speed_m_s } if speed_m_s != 0.0 => {
                Some((d_m - start_m) / speed_m_s)
            }
            Trajectory::Linear { .. } => Some(0.0),
            Trajectory::Ballistic(_) => None,
        }
    }
}
