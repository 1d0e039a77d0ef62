//! The centre-pixel curve through the library API: a config text → a validated plan → one
//! record per frame (time, distance, regime, radiance with its error estimate).
//!
//! `cargo run --release --example curve`

use lunacam::config::parse_plan;
use lunacam::pipeline::sequence::{run_frames, FrameRecord};
use std::path::Path;
use std::sync::atomic::AtomicBool;

const SCENE: &str = r#"
name = "example"
body = { radius_m = 1737.4e3 }
surface = { model = "uniform", radiance_w_m2_sr = 100.0 }
camera = { focal_length_m = 0.05, pixel_pitch_m = 1.0e-5 }
trajectory = { kind = "linear", start_distance_m = 1.7384e6, speed_m_s = 2400.0 }
frames = { count = 13, spacing = "log", start_s = 1.0, end_s = 1.0e9 }
"#;

fn main() -> anyhow::Result<()> {
    let plan = parse_plan(SCENE, Path::new("example.toml"))?;
    println!(
        "{:>10} {:>14} {:>11} {:>24}",
        "t [s]", "d [m]", "regime", "L [W m⁻² sr⁻¹]"
    );
    run_frames(&plan, &AtomicBool::new(false), |r: &FrameRecord| {
        let (t, d, regime) = (r.time_s, r.distance_m, r.regime.as_str());
        println!(
            "{t:>10.3e} {d:>14.6e} {regime:>11} {:>15.9e} ± {:.0e}",
            r.pixel.value, r.pixel.error
        );
        anyhow::Ok(())
    })?;
    Ok(())
}
