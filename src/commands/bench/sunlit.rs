//! The sunlit single-pixel table of issue 15 (`LUNACAM_BENCH=sunlit`): every law in the
//! transition, on the plateau and in the falloff, µs per frame on one core against the first
//! main's figures (`MAIN_US`). Separate from the sequence table: its own scenes and columns.

use super::*;

/// One sunlit single-pixel scene of the issue-15 table: a/f = 1e-2 (f = 50 mm, 1 mm pixels),
/// phase 30°, frames spread evenly in distance over one regime, one core.
pub struct SunlitCase {
    /// Short name of the scene.
    pub name: String,
    /// Its configuration (TOML).
    pub toml: String,
    /// µs per frame measured on main before the fast path (commit 97e09d3), with
    /// `RAYON_NUM_THREADS=1 LUNACAM_BENCH=sunlit lunacam bench`, fastest of the repeats; None if not measured.
    pub main_us: Option<f64>,
}

/// The transition, plateau and falloff windows for a/f = 1e-2: the plateau ends at
/// d/R = √(1 + 1/(2·10⁻⁴)) = 70.71 and the falloff starts at √(1 + 10⁴) = 100.005.
const SUNLIT_WINDOWS: [(&str, f64, f64, &str); 3] = [
    ("transition", 71.0, 99.9, "linear"),
    ("plateau", 1.001, 70.0, "log"),
    ("falloff", 101.0, 1.0e6, "log"),
];

/// Today's main, µs per frame (see `SunlitCase::main_us`): (law, window, tolerance, µs).
const MAIN_US: &[(&str, &str, f64, f64)] = &[
    ("lambertian", "transition", 1e-10, 436.93),
    ("lambertian", "transition", 1e-12, 592.30),
    ("lambertian", "plateau", 1e-12, 67.70),
    ("lambertian", "falloff", 1e-12, 85.34),
    ("lommel-seeliger", "transition", 1e-10, 1427.99),
    ("lommel-seeliger", "transition", 1e-12, 2520.90),
    ("lommel-seeliger", "plateau", 1e-12, 1322.79),
    ("lommel-seeliger", "falloff", 1e-12, 2856.12),
    ("lunar-lambert", "transition", 1e-10, 1435.42),
    ("lunar-lambert", "transition", 1e-12, 2580.20),
    ("lunar-lambert", "plateau", 1e-12, 1308.51),
    ("lunar-lambert", "falloff", 1e-12, 3171.61),
];

/// The sunlit scenes: every law in the transition at tolerances 1e-10 and 1e-12, and every law
/// on the plateau and in the falloff at 1e-12.
pub fn sunlit_cases() -> Vec<SunlitCase> {
    let radius = 1737.4e3;
    let mut out = Vec::new();
    for law in crate::scene::surface::Surface::SUNLIT_NAMES {
        for (window, lo, hi, spacing) in SUNLIT_WINDOWS {
            let tols: &[f64] = if window == "transition" {
                &[1e-10, 1e-12]
            } else {
                &[1e-12]
            };
            for &tol in tols {
                let count = if window == "transition" { 1000 } else { 2000 };
                let toml = format!(
                    r#"name = "sunlit-bench"
[body]
radius_m = {radius}
[surface]
model = "{law}"
albedo = 0.12
[sun]
irradiance_w_m2 = 1361.0
phase_angle_deg = 30.0
[camera]
focal_length_m = 0.05
pixel_pitch_m = 1.0e-3
[trajectory]
kind = "linear"
start_distance_m = {start}
speed_m_s = 1000.0
[frames]
count = {count}
spacing = "{spacing}"
from_distance_m = {from}
to_distance_m = {to}
[integrator]
method = "adaptive"
tolerance = {tol:e}
"#,
                    start = 1.0005 * radius,
                    from = lo * radius,
                    to = hi * radius,
                );
                let main_us = MAIN_US
                    .iter()
                    .find(|(l, w, t, _)| *l == law && *w == window && *t == tol)
                    .map(|m| m.3);
                out.push(SunlitCase {
                    name: format!(
                        "{law}, {window} (d/R {lo}…{hi}), g=30°, tol {tol:e}, {count} frames"
                    ),
                    toml,
                    main_us,
                });
            }
        }
    }
    out
}

/// The sunlit table on one thread: µs per frame (fastest repeat and median), radiance
/// evaluations per frame (pixel and whole-disk irradiance together) and the speed-up against
/// today's main (`MAIN_US`).
pub fn run_sunlit(min_total_s: f64) -> (Vec<BenchResult>, String) {
    run_sunlit_law(min_total_s, None)
}

/// [`run_sunlit`] for the scenes of one law only (`Some("lambertian")`), or of every law.
pub fn run_sunlit_law(min_total_s: f64, law: Option<&str>) -> (Vec<BenchResult>, String) {
    let mut results = Vec::new();
    let mut md = String::from("| scene | µs/frame (fastest) | µs/frame (median) | radiance evaluations/frame | main µs/frame | speed-up |\n|---|---|---|---|---|---|\n");
    for c in sunlit_cases() {
        if law.is_some_and(|l| !c.name.starts_with(&format!("{l},"))) {
            continue;
        }
        let plan = parse_plan(&c.toml, Path::new("<bench>")).expect("benchmark config is valid");
        let r = time_plan(&c.name, &plan, 1, min_total_s);
        let fastest_us = r.min_s / r.frames as f64 * 1e6;
        let (main, speedup) = match c.main_us {
            Some(m) => (format!("{m:.1}"), format!("{:.0}×", m / fastest_us)),
            None => ("—".into(), "—".into()),
        };
        md.push_str(&format!(
            "| {} | {:.2} | {:.2} | {:.0} | {} | {} |\n",
            r.name,
            fastest_us,
            r.median_s / r.frames as f64 * 1e6,
            r.evaluations_per_frame,
            main,
            speedup
        ));
        results.push(r);
    }
    (results, md)
}
