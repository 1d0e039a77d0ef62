//! lunacam: what one camera pixel sees as a lander's camera retreats from the Moon.
//!
//! The pipeline: a TOML configuration is validated into a [`config::Plan`]; the
//! [`sequence`] driver walks the frames (time → camera distance via [`trajectory`]), computes
//! the centre pixel's value for each with the cheapest method that is exact for the scene
//! ([`integrate::exact`] closed forms, else [`integrate::footprint`] adaptive quadrature),
//! streams rows to the [`output`] writers and feeds the [`check`]s, which verify the plateau,
//! the 1/d² falloff and the transition distances against exact results.

pub mod camera;
pub mod commands;
pub mod config;
pub mod error;
pub mod fault;
pub mod integrate;
pub mod numeric;
pub mod output;
pub mod photometry;
pub mod pipeline;
pub mod scene;
pub mod trajectory;
