#![warn(missing_docs)]
//! lunacam: what one camera pixel sees as a lander's camera retreats from the Moon.
//!
//! The pipeline in one paragraph: a TOML configuration is read and validated by [`config`]
//! into a [`config::Plan`] — a plan is valid or does not exist. The [`pipeline::sequence`]
//! driver walks the frames: the [`trajectory`] gives the camera's distance at each time, the
//! [`camera`] says which regime the centre pixel is in, and [`integrate`] computes the pixel's
//! value with the cheapest method that is exact for the [`scene`] (closed forms for a uniform
//! emitter, adaptive quadrature of the footprint for a sunlit surface). Each frame's record
//! streams to the [`pipeline::check`]s, which verify the plateau, the transition distances and
//! the 1/d² falloff against independent references, and to the [`output`] serialisers (CSV,
//! JSON, EXR, PNG, plots), which write through the one place that touches the file system.
//! The [`commands`] of the binary compose these; [`numeric`] holds the arithmetic that knows
//! nothing of cameras.
//!
//! Layers, from the bottom: `numeric` → `camera`, `scene`, `photometry` → `trajectory`,
//! `integrate` → `config` → `pipeline` → `output` → `commands`. A module imports only from
//! layers below it (docs/architecture.md); [`cancel`], the stop flag that signals set, is below
//! them all.
//!
//! ```
//! use lunacam::config::parse_plan;
//! use lunacam::pipeline::sequence::run_frames;
//! let toml = r#"
//! name = "doc"
//! body = { radius_m = 1737.4e3 }
//! surface = { model = "uniform", radiance_w_m2_sr = 100.0 }
//! camera = { focal_length_m = 0.05, pixel_pitch_m = 1.0e-5 }
//! trajectory = { kind = "linear", start_distance_m = 1.7384e6, speed_m_s = 2400.0 }
//! frames = { count = 3, spacing = "log", start_s = 1.0, end_s = 1.0e9 }
//! "#;
//! let plan = parse_plan(toml, std::path::Path::new("doc.toml")).unwrap();
//! let mut values = Vec::new();
//! run_frames::<anyhow::Error>(&plan, &Default::default(), |r| {
//!     values.push(r.pixel.value);
//!     Ok(())
//! })
//! .unwrap();
//! assert_eq!(values[0], 100.0); // the plateau: the Moon fills the pixel
//! assert!(values[2] < 1e-2); // the falloff: 1/d²
//! ```

pub mod camera;
pub mod cancel;
pub mod cli;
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
