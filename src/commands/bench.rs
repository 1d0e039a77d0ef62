//! `lunacam bench`: frames per second of the sequence driver on the benchmark scenes of
//! docs/performance.md, on one core and on all cores. Timing is repeated until the total is
//! long enough to be reliable; the median is reported. Benchmarks measure, tests never time.

use crate::config::{parse_plan, Plan};
use crate::pipeline::sequence::run_frames;
use std::path::Path;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

/// One benchmark scene: a name and its configuration.
pub struct BenchCase {
    pub name: &'static str,
    pub toml: String,
}

fn scene(name: &str, surface: &str, count: u64, extra: &str) -> String {
    format!(
        r#"name = "{name}"
[body]
radius_m = 1737.4e3
{surface}
[camera]
focal_length_m = 0.05
pixel_pitch_m = 1.0e-5
[trajectory]
kind = "linear"
start_distance_m = 1.7384e6
speed_m_s = 2400.0
[frames]
count = {count}
spacing = "log"
start_s = 1.0
end_s = 1.0e9
{extra}
"#
    )
}

/// The benchmark table of docs/performance.md.
pub fn cases() -> Vec<BenchCase> {
    let uniform = "[surface]\nmodel = \"uniform\"\nradiance_w_m2_sr = 100.0\n";
    let lambert = |g: f64| {
        format!("[surface]\nmodel = \"lambertian\"\nalbedo = 0.12\n[sun]\nirradiance_w_m2 = 1361.0\nphase_angle_deg = {g}\n")
    };
    // The issue's sensor without PSF or blur: its cost over the same scene is the overhead
    // the sensor adds (issue #13: at most 10 %).
    let sensor = "[sensor]\nf_number = 2.8\ntransmission = 0.9\nquantum_efficiency = 0.6\nwavelength_m = 550e-9\nexposure_s = 1e-3\nfull_well_e = 20000.0\nread_noise_e = 5.0\ndark_current_e_s = 10.0\ngain_e_per_dn = 2.0\nbias_dn = 100\nadc_bits = 12\nseed = 1\n";
    let lambert_adaptive = "[integrator]\nmethod = \"adaptive\"\ntolerance = 1e-10\n";
    vec![
        BenchCase {
            name: "uniform, exact, 100000 frames",
            toml: scene("b1", uniform, 100_000, ""),
        },
        BenchCase {
            name: "uniform, exact, 100000 frames, [sensor]",
            toml: scene("b1s", uniform, 100_000, sensor),
        },
        BenchCase {
            name: "lambertian g=0°, adaptive 1e-10, 10000 frames",
            toml: scene(
                "b2",
                &lambert(0.0),
                10_000,
                "[integrator]\nmethod = \"adaptive\"\ntolerance = 1e-10",
            ),
        },
        BenchCase {
            name: "lambertian g=60°, adaptive 1e-10, 10000 frames",
            toml: scene(
                "b3",
                &lambert(60.0),
                10_000,
                "[integrator]\nmethod = \"adaptive\"\ntolerance = 1e-10",
            ),
        },
        BenchCase {
            name: "lambertian g=60°, adaptive 1e-10, 10000 frames, [sensor]",
            toml: scene(
                "b3s",
                &lambert(60.0),
                10_000,
                &format!("{lambert_adaptive}{sensor}"),
            ),
        },
    ]
}

/// Measured speed of one case.
#[derive(Debug, Clone)]
pub struct BenchResult {
    pub name: String,
    pub threads: usize,
    pub frames: u64,
    pub median_s: f64,
    pub repeats: usize,
    pub frames_per_second: f64,
    pub evaluations_per_frame: f64,
}

/// Time the sequence for `plan` on a pool of `threads`.
pub fn time_plan(name: &str, plan: &Plan, threads: usize, min_total_s: f64) -> BenchResult {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("thread pool");
    let cancel = AtomicBool::new(false);
    let mut times = Vec::new();
    let mut evals = 0;
    let start = Instant::now();
    while times.len() < 3 || (start.elapsed().as_secs_f64() < min_total_s && times.len() < 50) {
        let t0 = Instant::now();
        let stats = pool
            .install(|| run_frames::<crate::trajectory::TrajectoryError>(plan, &cancel, |_| Ok(())))
            .expect("benchmark scenes are valid");
        times.push(t0.elapsed().as_secs_f64());
        evals = stats.evaluations;
    }
    times.sort_by(f64::total_cmp);
    let median = times[times.len() / 2];
    BenchResult {
        name: name.to_string(),
        threads,
        frames: plan.frames.count,
        median_s: median,
        repeats: times.len(),
        frames_per_second: plan.frames.count as f64 / median,
        evaluations_per_frame: evals as f64 / plan.frames.count as f64,
    }
}

/// Run every case on one thread and on all available threads; returns a markdown table.
pub fn run_all(min_total_s: f64) -> (Vec<BenchResult>, String) {
    let all = std::thread::available_parallelism().map_or(1, |n| n.get());
    let mut results = Vec::new();
    for c in cases() {
        let plan = parse_plan(&c.toml, Path::new("<bench>")).expect("benchmark config is valid");
        for threads in if all > 1 { vec![1, all] } else { vec![1] } {
            results.push(time_plan(c.name, &plan, threads, min_total_s));
        }
    }
    let mut md = String::from("| scene | threads | frames | median wall [s] | frames/s | radiance evaluations/frame |\n|---|---|---|---|---|---|\n");
    for r in &results {
        md.push_str(&format!(
            "| {} | {} | {} | {:.4} | {:.3e} | {:.0} |\n",
            r.name, r.threads, r.frames, r.median_s, r.frames_per_second, r.evaluations_per_frame
        ));
    }
    (results, md)
}

/// One full-frame benchmark scene: the lecture camera (50 mm, 10 µm pixels) at n×n pixels,
/// at the distance where the Moon's disk has a radius of 0.4·n pixels, so every size shows
/// the same picture: limb and terminator pixels grow as n, all pixels as n². Two more scenes
/// isolate the parts: the Moon inside the centre pixel leaves only the per-pixel overhead, a
/// sunlit Moon filling the frame only smooth-rule pixels.
pub struct FrameCase {
    pub name: &'static str,
    pub surface: String,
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
#[derive(Debug, Clone)]
pub struct FrameBenchResult {
    pub name: String,
    pub resolution: u32,
    pub threads: usize,
    pub median_s: f64,
    /// The fastest repeat: the least disturbed by other processes on a shared machine.
    pub min_s: f64,
    pub repeats: usize,
    pub stats: crate::pipeline::render::FrameStats,
}

/// Time one frame of `case` at n×n pixels on a pool of `threads`.
pub fn time_frame(case: &FrameCase, n: u32, threads: usize, min_total_s: f64) -> FrameBenchResult {
    let (plan, d) = frame_plan(case, n);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("thread pool");
    let renderer = crate::pipeline::render::FrameRenderer::new(&plan);
    let mut times = Vec::new();
    let mut stats = Default::default();
    let start = Instant::now();
    while times.len() < 3 || (start.elapsed().as_secs_f64() < min_total_s && times.len() < 50) {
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
        repeats: times.len(),
        stats,
    }
}

/// The frame benchmark: every case at 101² … 2001² on one thread, and at 1001² on all
/// threads; returns a markdown table.
pub fn run_frame_bench(min_total_s: f64, sizes: &[u32]) -> (Vec<FrameBenchResult>, String) {
    let all = std::thread::available_parallelism().map_or(1, |n| n.get());
    let mut results = Vec::new();
    for c in frame_cases() {
        for &n in sizes {
            results.push(time_frame(&c, n, 1, min_total_s));
            if n == 1001 && all > 1 {
                results.push(time_frame(&c, n, all, min_total_s));
            }
        }
    }
    let mut md = String::from("| scene | pixels | threads | median s/frame | fastest s/frame | ns/pixel (fastest) | quadrature pixels (share) | smooth-rule pixels | radiance evaluations/frame | quadrature evaluations/quadrature pixel |\n|---|---|---|---|---|---|---|---|---|---|\n");
    for r in &results {
        let s = &r.stats;
        let px = s.pixels as f64;
        md.push_str(&format!(
            "| {} | {}² | {} | {:.4} | {:.4} | {:.0} | {} ({:.2}%) | {} | {:.3e} | {:.0} |\n",
            r.name,
            r.resolution,
            r.threads,
            r.median_s,
            r.min_s,
            r.min_s / px * 1e9,
            s.quadrature,
            100.0 * s.quadrature as f64 / px,
            s.smooth_rule,
            s.evaluations as f64,
            s.quadrature_evaluations as f64 / (s.quadrature as f64).max(1.0),
        ));
    }
    (results, md)
}

/// `lunacam bench`: measure frames per second on the benchmark scenes (one core and all
/// cores) and print a markdown table (docs/performance.md).
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Least total time per measurement in seconds (more repeats → steadier medians)
    #[arg(long, default_value_t = 2.0)]
    pub min_time: f64,
    /// Time full frames instead (101² … 2001², uniform and sunlit scenes)
    #[arg(long)]
    pub frames: bool,
}

/// Run the command; the exit code on success (0).
pub fn execute(args: Args) -> anyhow::Result<i32> {
    let md = if args.frames {
        run_frame_bench(args.min_time, &[101, 201, 501, 1001, 2001]).1
    } else {
        run_all(args.min_time).1
    };
    print!("{md}");
    Ok(0)
}
