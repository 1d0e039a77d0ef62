//! The full-frame table (`lunacam bench --frames`): one n×n frame of each frame scene, with
//! the pixel classes and evaluations the renderer spends.

use super::*;

/// One full-frame benchmark scene: the lecture camera (50 mm, 10 µm pixels) at n×n pixels,
/// at the distance where the Moon's disk has a radius of 0.4·n pixels, so every size shows
/// the same picture: limb and terminator pixels grow as n, all pixels as n². Two more scenes
/// isolate the parts: the Moon inside the centre pixel leaves only the per-pixel overhead, a
/// sunlit Moon filling the frame only smooth-rule pixels.
pub struct FrameCase {
    /// Short name of the scene.
    pub name: &'static str,
    /// The surface (TOML `[surface]` table).
    pub surface: String,
    /// The integrator method.
    pub integrator: &'static str,
    /// The disk's radius in pixels at n×n pixels: `radius_px(n)`.
    pub radius_px: fn(u32) -> f64,
}

/// The frame scenes of docs/performance.md.
pub fn frame_cases() -> Vec<FrameCase> {
    let lambert = |g: f64| {
        format!("[surface]\nmodel = \"lambertian\"\nalbedo = 0.12\n[sun]\nirradiance_w_m2 = 1361.0\nphase_angle_deg = {g}\n")
    };
    vec![
        FrameCase {
            name: "uniform, exact",
            surface: "[surface]\nmodel = \"uniform\"\nradiance_w_m2_sr = 100.0\n".into(),
            integrator: "",
            radius_px: |n| 0.4 * n as f64,
        },
        FrameCase {
            name: "uniform, Moon inside the centre pixel (per-pixel overhead)",
            surface: "[surface]\nmodel = \"uniform\"\nradiance_w_m2_sr = 100.0\n".into(),
            integrator: "",
            radius_px: |_| 0.3,
        },
        FrameCase {
            name: "lambertian g=0°, tolerance 1e-9",
            surface: lambert(0.0),
            integrator: "[integrator]\nmethod = \"adaptive\"\ntolerance = 1e-9\n",
            radius_px: |n| 0.4 * n as f64,
        },
        FrameCase {
            name: "lambertian g=0°, Moon filling the frame (smooth-rule cost per pixel)",
            surface: lambert(0.0),
            integrator: "[integrator]\nmethod = \"adaptive\"\ntolerance = 1e-9\n",
            radius_px: |n| 10.0 * n as f64,
        },
        FrameCase {
            name: "lambertian g=60°, tolerance 1e-9",
            surface: lambert(60.0),
            integrator: "[integrator]\nmethod = \"adaptive\"\ntolerance = 1e-9\n",
            radius_px: |n| 0.4 * n as f64,
        },
    ]
}

/// The plan of a frame case at n×n pixels, and the distance of the benchmark frame.
pub fn frame_plan(case: &FrameCase, n: u32) -> (Plan, f64) {
    let toml = format!(
        "name = \"frames\"\n[body]\nradius_m = 1737.4e3\n{}[camera]\nfocal_length_m = 0.05\npixel_pitch_m = 1.0e-5\nresolution = [{n}, {n}]\n[trajectory]\nkind = \"linear\"\nstart_distance_m = 1.7384e6\nspeed_m_s = 2400.0\n[frames]\ncount = 1\nstart_s = 1.0\nend_s = 1.0\n{}",
        case.surface, case.integrator
    );
    let plan = parse_plan(&toml, Path::new("<bench>")).expect("benchmark config is valid");
    let rho = (case.radius_px)(n) * 2.0 * plan.camera.half_pitch();
    let d = plan.radius_m * (1.0 + 1.0 / (rho * rho)).sqrt();
    (plan, d)
}

/// Measured cost of one full frame.
#[derive(Debug, Clone, Serialize)]
pub struct FrameBenchResult {
    /// The case's name.
    pub name: String,
    /// Frame size: n×n pixels.
    pub resolution: u32,
    /// Threads of the pool.
    pub threads: usize,
    /// Median wall time of the repeats \[s\].
    pub median_s: f64,
    /// The fastest repeat: the least disturbed by other processes on a shared machine.
    pub min_s: f64,
    /// The slowest repeat.
    pub max_s: f64,
    /// Every repeat's wall time, sorted.
    pub times_s: Vec<f64>,
    /// Number of repeats.
    pub repeats: usize,
    /// The frame's pixel and evaluation counts.
    pub stats: crate::pipeline::render::FrameStats,
}

/// Time one frame of `case` at n×n pixels on a pool of `threads`.
pub fn time_frame(case: &FrameCase, n: u32, threads: usize, min_total_s: f64) -> FrameBenchResult {
    let (plan, d) = frame_plan(case, n);
    let pool = match rayon::ThreadPoolBuilder::new().num_threads(threads).build() {
        Ok(p) => p,
        Err(e) => {
            crate::output::term::warn(&format!(
                "error: cannot start {threads} worker threads: {e}"
            ));
            std::process::exit(crate::error::exit::FAILURE);
        }
    };
    let renderer = crate::pipeline::render::FrameRenderer::new(&plan);
    let mut times = Vec::new();
    let mut stats = Default::default();
    let start = Instant::now();
    while times.len() < 3 || (start.elapsed().as_secs_f64() < min_total_s && times.len() < 50) {
        if crate::cancel::requested() && !times.is_empty() {
            break; // a stop: the caller reports it
        }
        let t0 = Instant::now();
        let img = pool.install(|| renderer.frame(d));
        times.push(t0.elapsed().as_secs_f64());
        stats = img.stats;
    }
    times.sort_by(f64::total_cmp);
    FrameBenchResult {
        name: case.name.to_string(),
        resolution: n,
        threads,
        median_s: times[times.len() / 2],
        min_s: times[0],
        max_s: times[times.len() - 1],
        times_s: times.clone(),
        repeats: times.len(),
        stats,
    }
}

/// The frame benchmark: every case at 101² … 2001² on one thread, and at 1001² on all
/// threads; returns a markdown table.
pub fn run_frame_bench(min_total_s: f64, sizes: &[u32]) -> (Vec<FrameBenchResult>, String) {
    run_frame_bench_with_progress(min_total_s, sizes, &indicatif::ProgressBar::hidden())
}

/// [`run_frame_bench`], advancing `bar` by one per measurement.
pub fn run_frame_bench_with_progress(
    min_total_s: f64,
    sizes: &[u32],
    bar: &indicatif::ProgressBar,
) -> (Vec<FrameBenchResult>, String) {
    let all = std::thread::available_parallelism().map_or(1, |n| n.get());
    let cases = frame_cases();
    let per_case = sizes.len() + usize::from(sizes.contains(&1001) && all > 1);
    bar.set_length((cases.len() * per_case) as u64);
    let mut results = Vec::new();
    for c in cases {
        for &n in sizes {
            bar.set_message(format!("{}, {n}², 1 thread", c.name));
            results.push(time_frame(&c, n, 1, min_total_s));
            bar.inc(1);
            if n == 1001 && all > 1 {
                bar.set_message(format!("{}, {n}², {all} threads", c.name));
                results.push(time_frame(&c, n, all, min_total_s));
                bar.inc(1);
            }
        }
    }
    let md = markdown_frames(&results);
    (results, md)
}

/// The frame benchmark as a markdown table: median with min and max (the spread).
pub fn markdown_frames(results: &[FrameBenchResult]) -> String {
    let mut md = String::from("| scene | pixels | threads | repeats | median s/frame | min s/frame | max s/frame | ns/pixel (min) | quadrature pixels (share) | smooth-rule pixels | radiance evaluations/frame | quadrature evaluations/quadrature pixel |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    for r in results {
        let s = &r.stats;
        let px = s.pixels as f64;
        md.push_str(&format!(
            "| {} | {}² | {} | {} | {:.4} | {:.4} | {:.4} | {:.0} | {} ({:.2}%) | {} | {:.3e} | {:.0} |\n",
            r.name,
            r.resolution,
            r.threads,
            r.repeats,
            r.median_s,
            r.min_s,
            r.max_s,
            r.min_s / px * 1e9,
            s.quadrature,
            100.0 * s.quadrature as f64 / px,
            s.smooth_rule,
            s.evaluations as f64,
            s.quadrature_evaluations as f64 / (s.quadrature as f64).max(1.0),
        ));
    }
    md
}
