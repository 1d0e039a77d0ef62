//! Configuration: raw TOML structs (serde, every table `deny_unknown_fields`) validated into a
//! [`Plan`] in which every value is known good. Validation errors name the file, the line and
//! the dotted key, and say what is allowed.

mod locate;
mod plan;
mod raw;
mod read;
mod validate;

pub use crate::integrate::method::{IntegratorMethod, IntegratorPlan};
pub use crate::trajectory::TrajectoryPlan;
pub use plan::{
    FrameFormat, FrameRange, FrameSchedule, OutputsPlan, Plan, PngExposure, Spacing, XAxis,
};
pub use validate::{line_of, load_plan, parse_plan, MAX_FRAMES, MAX_FRAME_PIXELS};
