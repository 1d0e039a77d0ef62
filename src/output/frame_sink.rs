//! The kept frames of a run (`[outputs] frames`): each frame of the curve's stream that
//! `every` keeps is rendered in full ([`crate::pipeline::render`]), its centre checked against the
//! curve's value bit for bit, and written to `frames/frame_000123.exr` / `.png` as it
//! streams. The PNG exposure is fixed before the run (`outputs.exposure_w_m2_sr`, by default
//! the surface's largest radiance), so one exposure serves the whole sequence.

use crate::config::{FrameFormat, Plan};
use crate::output::exr::{exr_bytes_with_sensor, FrameMeta, SensorChannels};
use crate::output::frame_file_name;
use crate::output::png::png_bytes;
use crate::output::OutputDir;
use crate::pipeline::check::CheckResult;
use crate::pipeline::render::{FrameRenderer, FrameStats};
use crate::pipeline::sequence::FrameRecord;
use anyhow::Result;
use serde::Serialize;
use std::time::Instant;

/// Folder of the frame files inside the output folder.
pub const FRAMES_DIR: &str = "frames";

/// What the frames of a run cost and found, for run.json and the summary.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct FramesReport {
    /// Formats the frames were written in.
    pub formats: Vec<FrameFormat>,
    /// Every `every`-th frame was kept.
    pub every: u64,
    /// Frames rendered and written by this run.
    pub frames_written: u64,
    /// Frame size in pixels, [width, height].
    pub resolution: [u32; 2],
    /// Radiance drawn as white in the PNG frames [W m⁻² sr⁻¹].
    pub exposure_w_m2_sr: f64,
    /// Wall time spent rendering, all threads \[s\].
    pub render_wall_s: f64,
    /// Wall time spent encoding and writing \[s\].
    pub write_wall_s: f64,
    /// Pixel counts and evaluations summed over the frames.
    pub totals: FrameStats,
    /// Frames whose centre pixel differed from the curve's value (must be 0).
    pub centre_mismatches: u64,
    /// Frames a resumed run found already written (not rendered again, not in `totals`).
    pub frames_kept_from_interrupted_run: u64,
}

/// Renders and writes the kept frames as the records stream by.
pub struct FrameSink<'a> {
    plan: &'a Plan,
    renderer: FrameRenderer<'a>,
    sensor: Option<crate::pipeline::sensor::SensorEvaluator<'a>>,
    report: FramesReport,
    integrator: String,
}

impl<'a> FrameSink<'a> {
    /// None when the plan asks for no frames.
    pub fn new(plan: &'a Plan) -> Option<Self> {
        let o = &plan.outputs;
        o.renders_frames().then(|| FrameSink {
            plan,
            renderer: FrameRenderer::new(plan),
            sensor: crate::pipeline::sensor::SensorEvaluator::new(plan),
            report: FramesReport {
                formats: o.frames.clone(),
                every: o.every,
                resolution: plan.camera.resolution,
                exposure_w_m2_sr: o.exposure_w_m2_sr,
                ..Default::default()
            },
            integrator: plan
                .integrator
                .label(plan.surface.uniform_radiance().is_some()),
        })
    }

    /// The PNG caption strip: time, d/R, regime and the exposure.
    fn caption(&self, r: &FrameRecord) -> String {
        use crate::pipeline::describe::sig;
        format!(
            "t = {} s   d/R = {}   {}   white = {} W m⁻² sr⁻¹",
            sig(r.time_s, 4),
            sig(r.distance_m / self.plan.radius_m, 5),
            r.regime.as_str(),
            sig(self.report.exposure_w_m2_sr, 3)
        )
    }

    fn meta(&self, r: &FrameRecord) -> FrameMeta {
        let p = self.plan;
        let json = |v: serde_json::Result<String>| v.unwrap_or_default();
        let mut surface = json(serde_json::to_string(&p.surface));
        if let Some(sun) = &p.sun {
            surface.push_str(&format!("; sun {}", json(serde_json::to_string(sun))));
        }
        FrameMeta {
            scene: p.name.clone(),
            frame: r.frame,
            time_s: r.time_s,
            distance_m: r.distance_m,
            radius_m: p.radius_m,
            angular_radius_rad: r.angular_radius_rad,
            regime: r.regime.as_str().to_string(),
            focal_length_m: p.camera.focal_length_m,
            pixel_pitch_m: p.camera.pixel_pitch_m,
            weighting: p.camera.weighting.as_str().to_string(),
            surface,
            integrator: self.integrator.clone(),
            config_toml: p.source_text.clone(),
        }
    }

    /// Render, check and write frame `r` if `every` keeps it. A frame whose files are all in
    /// the staging folder already (a resumed run replaying its first frames) is left alone.
    pub fn observe(&mut self, r: &FrameRecord, out: &OutputDir) -> Result<()> {
        if !self.plan.outputs.keeps(r.frame) {
            return Ok(());
        }
        let names: Vec<String> = self
            .report
            .formats
            .iter()
            .map(|f| format!("{FRAMES_DIR}/{}", frame_file_name(r.frame, f.extension())))
            .collect();
        if names.iter().all(|n| out.staged(n).is_file()) {
            self.report.frames_written += 1;
            self.report.frames_kept_from_interrupted_run += 1;
            return Ok(());
        }
        let t0 = Instant::now();
        let img = self.renderer.frame(r.distance_m);
        let t1 = Instant::now();
        if crate::cancel::requested() {
            // cut short by a stop: not written (a resumed run renders it)
            return Ok(());
        }
        let [w, h] = self.plan.camera.resolution;
        if img.at((w - 1) / 2, (h - 1) / 2).to_bits() != r.pixel.value.to_bits() {
            self.report.centre_mismatches += 1;
        }
        // The sensor's frame (the curve's exposure), for the EXR channels DN and signal_e.
        let sensed = match (&self.sensor, &r.sensor) {
            (Some(s), Some(rec)) => Some(s.frame(&img, r.frame, rec)),
            _ => None,
        };
        let channels = sensed.as_ref().map(|s| SensorChannels {
            signal_e: &s.signal_e,
            dn: &s.dn,
            exposure_s: s.exposure_s,
        });
        for (f, name) in self.report.formats.iter().zip(&names) {
            let bytes = match f {
                FrameFormat::Exr => exr_bytes_with_sensor(&img, &self.meta(r), channels.as_ref())?,
                FrameFormat::Png => png_bytes(
                    &img,
                    self.report.exposure_w_m2_sr,
                    self.plan
                        .outputs
                        .caption
                        .then(|| self.caption(r))
                        .as_deref(),
                )?,
            };
            // written under a temporary name and renamed: a frame file is whole or absent
            out.write_atomic(name, &bytes)?;
        }
        self.report.render_wall_s += (t1 - t0).as_secs_f64();
        self.report.write_wall_s += t1.elapsed().as_secs_f64();
        self.report.frames_written += 1;
        self.report.totals.merge(&img.stats);
        Ok(())
    }

    /// The report, and the check that every frame's centre is the curve's value.
    pub fn finish(self) -> (FramesReport, CheckResult) {
        let r = self.report;
        let t = &r.totals;
        let check = CheckResult {
            name: "frame-centre-and-tolerance".into(),
            passed: r.centre_mismatches == 0 && t.unconverged == 0,
            measured: r.centre_mismatches as f64,
            tolerance: 0.0,
            detail: format!(
                "{} frames of {}×{}: centre pixel equal to the curve's value bit for bit in {} of them; {} of {} pixels needed quadrature (limb, terminator), {} unconverged; largest relative error estimate {:.1e}",
                r.frames_written,
                r.resolution[0],
                r.resolution[1],
                r.frames_written - r.centre_mismatches,
                t.quadrature,
                t.pixels,
                t.unconverged,
                t.max_relative_error
            ),
            ..Default::default()
        };
        (r, check)
    }
}
