//! What a run prints: the header before the work (scene, camera, regimes and the estimated
//! cost, from timing a few frames) and the summary after it. Separate from run.json's record
//! ([`super::record`]): this is text for people, free to change without touching a contract.

use super::record::RunReport;
use crate::config::Plan;
use crate::pipeline::check::{CheckKind, CheckResult, CheckStatus, Checker, Verify};
use std::time::Instant;

/// The run header, printed before the work: the scene, the camera, the regimes' distances
/// (known from the plan alone) and the cost the run is about to spend.
pub fn header(plan: &Plan) -> String {
    let p = plan;
    let checker = Checker::new(plan);
    let surface = match p.sun {
        Some(sun) => format!("{}, phase {}°", p.surface.describe(), sun.phase_angle_deg),
        None => p.surface.describe(),
    };
    let mut s = format!("lunacam {} — {}\n", env!("CARGO_PKG_VERSION"), p.name);
    s.push_str(&format!(
        "  scene     sphere R = {} m; {surface}\n  camera    f = {} m, pitch = {} m (a/f = {:.3e}), {} weighting\n",
        p.radius_m,
        p.camera.focal_length_m,
        p.camera.pixel_pitch_m,
        p.camera.half_pitch(),
        p.camera.weighting.as_str()
    ));
    let (d1, d2) = (
        checker.plateau_end_distance_m(),
        checker.falloff_start_distance_m(),
    );
    s.push_str(&format!(
        "  regimes   plateau    d ≤ {d1:.6e} m (d/R ≤ {:.6e})\n            transition between\n            falloff    d ≥ {d2:.6e} m (d/R ≥ {:.6e})\n",
        d1 / p.radius_m,
        d2 / p.radius_m
    ));
    let full = p.outputs.kept_frames(p.frames.count);
    let full_frames = if full > 0 {
        let [w, h] = p.camera.resolution;
        format!(" and {full} full frames of {w}×{h} pixels")
    } else {
        String::new()
    };
    let est = estimate(plan);
    let seconds = est.frames_s + est.full_frames_s.unwrap_or(0.0);
    s.push_str(&format!(
        "  cost      estimated {} ({} centre-pixel frames{full_frames}, integrator {}; from timing {} sample frames{} on {} threads)\n",
        human_seconds(seconds),
        p.frames.count,
        p.integrator.label(p.surface.uniform_radiance().is_some()),
        est.sampled,
        if est.full_frames_s.is_some() {
            " and a window of a full frame"
        } else {
            ""
        },
        rayon::current_num_threads()
    ));
    s
}

/// What the header says the run will cost: from timing a few of its frames before the work.
struct Estimate {
    /// Frames timed.
    sampled: u64,
    /// The centre-pixel frames \[s\] (the sequence runs them in parallel).
    frames_s: f64,
    /// The full frames, when asked for \[s\].
    full_frames_s: Option<f64>,
}

/// A quick calibration: the frames spread evenly over the schedule (at most 12) timed one by
/// one, their mean cost times the frame count over the threads; with full frames, a window
/// of up to 24×24 pixels around the centre (where the limb is) rendered at the first, middle
/// and last kept frame, per pixel times every pixel of every kept frame. An estimate: the
/// checks, the references and the writing are not in it.
fn estimate(plan: &Plan) -> Estimate {
    use crate::pipeline::evaluator::PixelEvaluator;
    let n = plan.frames.count;
    let eval = PixelEvaluator::new(plan);
    let Ok(mut traj) = crate::trajectory::Trajectory::new(&plan.trajectory, plan.radius_m) else {
        return Estimate {
            sampled: 0,
            frames_s: 0.0,
            full_frames_s: None,
        };
    };
    let k = n.min(12);
    let picks: Vec<u64> = (0..k).map(|j| j * (n - 1) / (k - 1).max(1)).collect();
    let sampled: Vec<(u64, f64, f64)> = picks
        .iter()
        .filter_map(|&i| {
            plan.frames
                .position(&mut traj, i)
                .ok()
                .map(|p| (i, p.0, p.1))
        })
        .collect();
    let sensor = crate::pipeline::sensor::SensorEvaluator::new(plan);
    let pass = || {
        let start = Instant::now();
        for &(i, t, d) in &sampled {
            // what the sequence does for a frame
            let v = eval.view(d);
            let pixel = eval.pixel(&v);
            let body = eval.body_irradiance(&v);
            let rec = sensor
                .as_ref()
                .map(|s| s.record(&eval, i, t, d, pixel.value));
            std::hint::black_box((pixel, body, rec));
        }
        start.elapsed().as_secs_f64()
    };
    // A run that interpolates across its frames builds its tables on the first pass (the
    // pieces these frames touch: a one-off cost, not one per frame); the second pass is then
    // what a frame costs. A run frame by frame: the two passes cost the same.
    let (first, second) = (pass(), pass());
    let positions: Vec<f64> = sampled.iter().map(|p| p.2).collect();
    let k = positions.len().max(1) as f64;
    let per_frame = second / k;
    let tables_s = (first - second).max(0.0);
    let threads = rayon::current_num_threads().max(1) as f64;
    let full = plan.outputs.kept_frames(n);
    let full_frames_s = (full > 0 && !positions.is_empty()).then(|| {
        let renderer = crate::pipeline::render::FrameRenderer::new(plan);
        let [w, h] = plan.camera.resolution;
        let (ww, wh) = (w.min(24), h.min(24));
        let grid = crate::pipeline::render::Grid::camera_window(
            &plan.camera,
            (w - ww) / 2,
            (h - wh) / 2,
            ww,
            wh,
        );
        let at = [0, positions.len() / 2, positions.len() - 1];
        let start = Instant::now();
        for &j in &at {
            std::hint::black_box(renderer.grid(positions[j], &grid));
        }
        let per_pixel = start.elapsed().as_secs_f64() / (at.len() as f64 * f64::from(ww * wh));
        per_pixel * full as f64 * f64::from(w) * f64::from(h)
    });
    Estimate {
        sampled: positions.len() as u64,
        frames_s: tables_s + per_frame * n as f64 / threads,
        full_frames_s,
    }
}

/// A duration for people: "under a second", "3 s", "2.5 min", "1.2 h".
fn human_seconds(s: f64) -> String {
    if s < 1.0 {
        "under a second".into()
    } else if s < 100.0 {
        format!("about {s:.0} s")
    } else if s < 6000.0 {
        format!("about {:.1} min", s / 60.0)
    } else {
        format!("about {:.1} h", s / 3600.0)
    }
}

/// The terminal summary of a run, printed after the work (below [`header`]).
pub fn summary(report: &RunReport, written: Option<&std::path::Path>) -> String {
    let mut s = String::new();
    // a boundary the frames do not cross is said in words, not "ends at not reached"
    let rf = report.regime_frames;
    let at = |x: Option<f64>, verb: &str, within: bool| match (x, within) {
        (Some(t), _) => format!("; {verb} at t = {t:.15e} s (exact)"),
        (None, true) if verb == "ends" => "; it lasts past the last frame".to_string(),
        (None, false) if verb == "ends" => "; the frames start beyond it".to_string(),
        (None, true) => "; it holds from the first frame".to_string(),
        (None, false) => "; the frames end before it".to_string(),
    };
    s.push_str(&format!(
        "  frames    plateau    {}{}\n",
        report.regime_frames.plateau,
        at(report.plateau_end_time_s, "ends", rf.plateau > 0)
    ));
    s.push_str(&format!(
        "            transition {}\n            falloff    {}{}\n",
        report.regime_frames.transition,
        report.regime_frames.falloff,
        at(report.falloff_start_time_s, "starts", rf.falloff > 0)
    ));
    s.push_str(&format!(
        "  integrator {}: largest error estimate {:.3e} W m⁻² sr⁻¹ (relative {:.1e}), median {:.3e}\n",
        report.integrator,
        report.max_error_estimate_w_m2_sr,
        report.max_relative_error_estimate,
        report.median_error_estimate_w_m2_sr
    ));
    if let Some(ph) = &report.photometry {
        s.push_str(&format!(
            "  photometry {}: luminous efficacy K = {:.3} lm/W{}\n",
            ph.source,
            ph.luminous_efficacy_lm_w,
            ph.sun_illuminance_lux
                .map(|l| format!("; the sun gives {l:.5e} lx at the body"))
                .unwrap_or_default()
        ));
    }
    for (which, f) in [("first", &report.first_frame), ("last", &report.last_frame)] {
        if let Some(f) = f {
            let lum = |x: Option<f64>, unit: &str| {
                x.map(|v| format!(" ({v:.5e} {unit})")).unwrap_or_default()
            };
            s.push_str(&format!(
                "  {which:<5}     d = {:.6e} m: pixel {:.5e} W m⁻² sr⁻¹{}; whole body {:.5e} W m⁻²{}\n",
                f.distance_m,
                f.radiance_w_m2_sr,
                lum(f.luminance_cd_m2, "cd m⁻²"),
                f.body_irradiance_w_m2,
                lum(f.body_illuminance_lux, "lx"),
            ));
        }
    }
    if let Some(sr) = &report.sensor {
        let d = |x: Option<f64>| x.map_or("not reached".to_string(), |v| format!("{v:.4e} m"));
        s.push_str(&format!(
            "  sensor    {:.4e} e⁻/s per W m⁻² sr⁻¹, full scale {} DN; saturated until {}, SNR = 10 at {}, SNR = 1 at {} ({})\n",
            sr.photon_transfer.electrons_per_s_per_w_m2_sr,
            sr.photon_transfer.full_scale_dn,
            d(sr.limits.saturation_distance_m),
            d(sr.limits.snr10_distance_m),
            d(sr.limits.snr1_distance_m),
            sr.limits.method
        ));
    }
    if let (Some(steps), Some(err)) = (
        report.trajectory.accepted_steps,
        report.trajectory.max_local_error_rel,
    ) {
        s.push_str(&format!(
            "  trajectory ballistic, Dormand–Prince 5(4): {steps} steps ({} rejected, {} evaluations), largest local error estimate {err:.1e} relative\n",
            report.trajectory.rejected_steps.unwrap_or(0),
            report.trajectory.function_evaluations.unwrap_or(0)
        ));
    }
    for (kind, title) in [
        (
            CheckKind::Verification,
            "checks    (against independent references)",
        ),
        (CheckKind::Status, "status"),
        (
            CheckKind::Property,
            "properties (physical laws, not verification)",
        ),
        (
            CheckKind::Identity,
            "identities (hold by construction, not counted as verification)",
        ),
    ] {
        let group: Vec<&CheckResult> = report.checks.iter().filter(|c| c.kind == kind).collect();
        if group.is_empty() {
            continue;
        }
        s.push_str(&format!("  {title}\n"));
        for c in group {
            s.push_str(&format!(
                "    {:<4} {:<26} {}\n",
                c.status.as_str(),
                c.name,
                c.detail
            ));
            if kind == CheckKind::Verification && c.status != CheckStatus::NotApplicable {
                s.push_str(&format!(
                    "         {:<26} reference: {}; allowance: {}\n",
                    "", c.reference, c.allowance
                ));
            }
        }
    }
    let v = &report.verification;
    s.push_str(&format!(
        "  verified  {} verification check(s) passed, {} failed, {} n/a; {} frame(s) against the references ({}) in {:.3} s\n",
        v.verification_passed,
        v.verification_failed,
        v.not_applicable,
        v.frames_verified,
        match v.mode {
            Verify::All => "every frame",
            Verify::Sample => "sampled; --verify all checks every frame",
        },
        v.wall_time_s
    ));
    for n in &report.notes {
        s.push_str(&format!("  note      {n}\n"));
    }
    s.push_str(&format!(
        "  time      {} frames in {:.3} s ({:.3e} frames/s)\n",
        report.frames, report.wall_time_s, report.frames_per_second
    ));
    if let Some(f) = &report.frame_files {
        let t = &f.totals;
        s.push_str(&format!(
            "  frames    {} frames of {}×{} rendered in {:.3} s ({:.3} s/frame), written in {:.3} s; {:.2}% of pixels needed quadrature (limb, terminator)\n",
            f.frames_written,
            f.resolution[0],
            f.resolution[1],
            f.render_wall_s,
            f.render_wall_s / (f.frames_written as f64).max(1.0),
            f.write_wall_s,
            100.0 * t.quadrature as f64 / (t.pixels as f64).max(1.0)
        ));
    }
    if report.interrupted {
        s.push_str("  INTERRUPTED: not every frame was computed\n");
    }
    if let Some(w) = written {
        let frames = if report.frame_files.is_some() {
            ", frames/"
        } else {
            ""
        };
        s.push_str(&format!(
            "  wrote     {}/ (curve.csv, curve.png, curve.svg, run.json{frames})\n",
            w.display()
        ));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_header_states_an_estimated_time() {
        let plan = crate::config::load_plan(
            &std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/sunlit-frames.toml"),
        )
        .unwrap();
        let h = header(&plan);
        let cost = h.lines().find(|l| l.starts_with("  cost")).unwrap();
        assert!(cost.starts_with("  cost      estimated "), "{cost}");
        assert!(cost.contains("from timing 12 sample frames and a window of a full frame"));
        let e = estimate(&plan);
        assert_eq!(e.sampled, 12);
        assert!(e.frames_s > 0.0 && e.full_frames_s.is_some_and(|s| s > 0.0));
    }

    #[test]
    fn durations_read_as_people_say_them() {
        assert_eq!(human_seconds(0.2), "under a second");
        assert_eq!(human_seconds(42.4), "about 42 s");
        assert_eq!(human_seconds(150.0), "about 2.5 min");
        assert_eq!(human_seconds(7200.0), "about 2.0 h");
    }
}
