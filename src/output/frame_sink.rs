//! The kept frames of a run (`[outputs] frames`): each frame of the curve's stream that
//! `every` keeps is rendered in full ([`crate::pipeline::render`]), its centre checked against the
//! curve's value bit for bit, and written to `frames/frame_000123.exr` / `.png` as it
//! streams. The PNG's grey levels (`outputs.png_exposure`, docs/config.md): by default each
//! frame's brightest pixel is white ("auto"), so a dim falloff frame still shows its Moon;
//! "fixed" draws `outputs.exposure_w_m2_sr` white in every frame; with `[sensor]` the frame is
//! the DN the sensor recorded with the curve's exposure, grey = (DN − bias)/(2^bits − 1 − bias).
//! The caption strip states which.

use crate::config::{FrameFormat, Plan, PngExposure};
use crate::output::exr::{exr_bytes_with_sensor, FrameMeta, SensorChannels};
use crate::output::frame_file_name;
use crate::output::png::png_bytes_grey;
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
    /// How the PNG frames' grey levels were chosen (None without PNG frames).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub png_exposure: Option<PngExposure>,
    /// With `png_exposure = "fixed"`: the radiance drawn white in every PNG frame
    /// [W m⁻² sr⁻¹].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub exposure_w_m2_sr: Option<f64>,
    /// With `png_exposure = "auto"`: the least and the largest radiance drawn white over the
    /// frames written [W m⁻² sr⁻¹] (a frame with no light in view is black and not counted).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub auto_white_range_w_m2_sr: Option<[f64; 2]>,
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
                png_exposure: o.png_exposure,
                exposure_w_m2_sr: (o.png_exposure == Some(PngExposure::Fixed))
                    .then_some(o.exposure_w_m2_sr),
                ..Default::default()
            },
            integrator: plan
                .integrator
                .label(plan.surface.uniform_radiance().is_some()),
        })
    }

    /// The PNG caption strip: time, d/R, regime and how the grey levels were chosen.
    fn caption(&self, r: &FrameRecord, exposure: &str) -> String {
        use crate::pipeline::describe::sig;
        format!(
            "t = {} s   d/R = {}   {}   {exposure}",
            sig(r.time_s, 4),
            sig(r.distance_m / self.plan.radius_m, 5),
            r.regime.as_str(),
        )
    }

    /// The PNG frame's linear grey levels and the caption's words for its exposure.
    fn png_grey(
        &mut self,
        img: &crate::pipeline::render::FrameImage,
        sensed: Option<&crate::pipeline::sensor::SensorFrame>,
    ) -> (Vec<f64>, String) {
        use crate::pipeline::describe::sig;
        if let (Some(s), Some(sensor)) = (sensed, &self.sensor) {
            let p = &sensor.sensor;
            let grey = dn_grey(p.bias_dn as f64, p.full_scale_dn(), &s.dn);
            let words = format!(
                "DN, exposure {} (black = bias {} DN, white = {} DN)",
                exposure_text(s.exposure_s),
                p.bias_dn,
                p.full_scale_dn()
            );
            return (grey, words);
        }
        match self.report.png_exposure {
            Some(PngExposure::Fixed) => {
                let white = self.plan.outputs.exposure_w_m2_sr;
                let grey = img.radiance.iter().map(|v| v / white).collect();
                (
                    grey,
                    format!("white = {} W m⁻² sr⁻¹ (fixed)", sig(white, 3)),
                )
            }
            _ => {
                let white = auto_white(&img.radiance);
                let Some(white) = white else {
                    return (
                        vec![0.0; img.radiance.len()],
                        "no light in view: black (auto exposure)".into(),
                    );
                };
                let range = self
                    .report
                    .auto_white_range_w_m2_sr
                    .get_or_insert([white; 2]);
                range[0] = range[0].min(white);
                range[1] = range[1].max(white);
                let grey = img.radiance.iter().map(|v| v / white).collect();
                (
                    grey,
                    format!(
                        "white = {} W m⁻² sr⁻¹ (auto: the frame's brightest pixel)",
                        sig(white, 3)
                    ),
                )
            }
        }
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
        let formats = self.report.formats.clone();
        for (f, name) in formats.iter().zip(&names) {
            let bytes = match f {
                FrameFormat::Exr => exr_bytes_with_sensor(&img, &self.meta(r), channels.as_ref())?,
                FrameFormat::Png => {
                    let (grey, words) = self.png_grey(&img, sensed.as_ref());
                    let caption = self.plan.outputs.caption.then(|| self.caption(r, &words));
                    png_bytes_grey(img.width, img.height, &grey, caption.as_deref())?
                }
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

/// Auto exposure: the frame's brightest pixel value, None when nothing in view is lit (no
/// positive finite value).
pub fn auto_white(radiance: &[f64]) -> Option<f64> {
    let m = radiance
        .iter()
        .copied()
        .filter(|v| v.is_finite())
        .fold(0.0f64, f64::max);
    (m > 0.0).then_some(m)
}

/// The grey levels of a DN frame: (DN − bias)/(full scale − bias), clipped to [0, 1] (a DN
/// below the bias, read noise on a dark pixel, is black). With the bias at full scale, only
/// full scale is white.
pub fn dn_grey(bias_dn: f64, full_scale_dn: f64, dn: &[f64]) -> Vec<f64> {
    let range = full_scale_dn - bias_dn;
    dn.iter()
        .map(|&d| {
            if range > 0.0 {
                ((d - bias_dn) / range).clamp(0.0, 1.0)
            } else if d >= full_scale_dn {
                1.0
            } else {
                0.0
            }
        })
        .collect()
}

/// An exposure time for people: "1 ms", "0.3 ms", "250 µs", "2 s".
pub fn exposure_text(t_s: f64) -> String {
    let (v, unit) = if t_s >= 1.0 {
        (t_s, "s")
    } else if t_s >= 1e-4 {
        (t_s * 1e3, "ms")
    } else if t_s >= 1e-7 {
        (t_s * 1e6, "µs")
    } else {
        (t_s * 1e9, "ns")
    };
    let digits = if v >= 100.0 {
        0
    } else if v >= 10.0 {
        1
    } else {
        2
    };
    let mut s = format!("{v:.digits$}");
    if s.contains('.') {
        s = s.trim_end_matches('0').trim_end_matches('.').to_string();
    }
    format!("{s} {unit}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dn_grey_maps_bias_to_black_and_full_scale_to_white() {
        let g = dn_grey(100.0, 4095.0, &[0.0, 100.0, 2097.5, 4095.0, 101.0]);
        assert_eq!(&g[..4], &[0.0, 0.0, 0.5, 1.0]);
        assert!((g[4] - 1.0 / 3995.0).abs() < 1e-18);
        assert_eq!(dn_grey(4095.0, 4095.0, &[4094.0, 4095.0]), vec![0.0, 1.0]);
    }

    #[test]
    fn auto_white_is_the_brightest_lit_pixel() {
        assert_eq!(auto_white(&[0.0, 3.0, f64::NAN, 2.0]), Some(3.0));
        assert_eq!(auto_white(&[0.0, 0.0]), None);
        assert_eq!(auto_white(&[1e-300, 0.0]), Some(1e-300));
    }

    #[test]
    fn exposure_text_names_the_unit() {
        assert_eq!(exposure_text(1e-3), "1 ms");
        assert_eq!(exposure_text(3e-4), "0.3 ms");
        assert_eq!(exposure_text(2.5e-5), "25 µs");
        assert_eq!(exposure_text(2.0), "2 s");
        assert_eq!(exposure_text(0.0123), "12.3 ms");
    }
}
