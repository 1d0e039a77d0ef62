//! `lunacam demo`: the lecture's Figure 8 as pictures. Two products from one configuration:
//!
//! - `demo.gif`: each frame shows, side by side, the camera's view zoomed on the centre pixel
//!   (a 9×9 neighbourhood of camera pixels, each drawn as 40×40 screen pixels, every screen
//!   pixel itself a small footprint integrated exactly, with the camera's pixel grid drawn
//!   over it and the centre pixel outlined), what those 9×9 pixels record, and the curve
//!   drawn up to that frame with the current regime named;
//! - `figure8.png` / `figure8.svg`: one slide with six zoomed views at chosen distances
//!   (deep plateau, plateau with the limb in view, end of plateau, transition, start of the
//!   falloff, falloff) above the whole curve, with numbered markers at those distances.
//!
//! Every brightness uses one exposure (the surface's largest radiance is white), so the
//! dimming in the falloff is visible as it is. The GIF frames are spaced in distance so
//! that most of them fall where the Moon's outline is inside the zoomed view.

use crate::camera::regime::{falloff_start_distance, plateau_end_distance, Regime};
use crate::camera::Camera;
use crate::config::Plan;
use crate::output::gif::{self, GifFrame};
use crate::output::plot::figure8::{
    self, animation_frame, animation_palette, DemoCurve, Titles, ZoomView, FRAME_H, FRAME_SUB,
    FRAME_W, THUMB_SUB, ZOOM_PIXELS,
};
use crate::pipeline::describe::{band_words, BandWords, Scene};
use crate::pipeline::render::{FrameRenderer, Grid};
use crate::pipeline::sequence::{run_frames, PixelEvaluator};
use crate::trajectory::{Trajectory, TrajectoryError};
use anyhow::Result;
use std::sync::atomic::AtomicBool;

/// GIF frames: before, inside and after the window where the outline is in view.
const GIF_FRAMES: [usize; 3] = [10, 64, 10];

/// The demo's products.
pub struct Demo {
    /// The animated GIF.
    pub gif: Vec<u8>,
    /// Figure 8 as PNG.
    pub figure8_png: Vec<u8>,
    /// Figure 8 as SVG.
    pub figure8_svg: String,
    /// Frames in the GIF.
    pub gif_frames: usize,
    /// What the lecturer should know (e.g. frames that never leave the plateau).
    pub notes: Vec<String>,
    /// Every caption the pictures show, with the data it describes.
    pub captions: Vec<Caption>,
    /// With `[sensor]`: what the camera records (the DN curve and DN views); None without.
    pub sensor: Option<SensorDemo>,
}

/// The demo's sensor products (only with `[sensor]`).
pub struct SensorDemo {
    /// `sensor.png`: the DN curve over the plan's frames (the DN panel `lunacam run` draws below
    /// curve.png's radiance, as a figure of its own for slides).
    pub curve_png: Vec<u8>,
    /// `dn_view_1.png` … : the 9×9 camera pixels around the centre as the sensor records them,
    /// at Figure 8's distances.
    pub views: Vec<DnView>,
}

/// The 9×9 camera pixels around the centre at one distance, as DN.
pub struct DnView {
    /// Camera distance from the body's centre \[m\].
    pub distance_m: f64,
    /// The exposure the sensor chose for the centre pixel \[s\].
    pub exposure_s: f64,
    /// One DN sample per pixel, row-major, keyed by (seed, view index, pixel index in the
    /// 9×9 window).
    pub dn: Vec<f64>,
    /// The PNG: grey = (DN − bias)/(2^bits − 1 − bias), with its caption.
    pub png: Vec<u8>,
}

/// Screen pixels per camera pixel in the DN views.
pub const DN_VIEW_SCALE: u32 = 64;

/// A caption shown in a picture and what it claims.
pub struct Caption {
    /// Where it is shown, e.g. "demo.gif frame 12" or "figure8.png band plateau".
    pub place: String,
    /// The words shown.
    pub text: String,
    /// What it claims, with the data to check it against.
    pub claim: Claim,
}

/// What a caption claims, with the data to check it against.
pub enum Claim {
    /// What the curve does over a regime's frames `(d/R, value)`.
    Band {
        /// What the caption says of the curve.
        words: BandWords,
        /// Distance over body radius, d/R, per frame.
        d_over_r: Vec<f64>,
        /// The curve's value per frame.
        value: Vec<f64>,
    },
    /// What a zoomed view shows: its distance, its sub-pixel values, its centre pixel.
    View {
        /// The scene shown.
        scene: Scene,
        /// Body radius \[m\].
        radius_m: f64,
        /// Camera distance from the body's centre \[m\].
        distance_m: f64,
        /// Pixel half pitch over focal length, a/f.
        half_pitch: f64,
        /// The sub-pixel values shown.
        zoom: Vec<f64>,
        /// The centre pixel's value.
        centre: f64,
        /// The value shown as white (the exposure).
        white: f64,
    },
}

impl Caption {
    /// Is the claim true of its data?
    pub fn holds(&self) -> bool {
        match &self.claim {
            Claim::Band {
                words,
                d_over_r,
                value,
            } => words.trend.holds(d_over_r, value),
            Claim::View {
                scene,
                radius_m,
                distance_m,
                half_pitch,
                zoom,
                centre,
                white,
            } => scene.holds(
                *radius_m,
                *distance_m,
                *half_pitch,
                ZOOM_PIXELS,
                zoom,
                *centre,
                *white,
            ),
        }
    }
}

/// Distance at which the disk's radius is `k` camera pixels (pitch 2u).
fn distance_for_radius_px(plan: &Plan, k: f64) -> f64 {
    let rho = k * 2.0 * plan.camera.half_pitch();
    plan.radius_m * (1.0 + 1.0 / (rho * rho)).sqrt()
}

/// `n` distances log-spaced from `a` to `b` (both included when n ≥ 2).
fn log_space(a: f64, b: f64, n: usize) -> Vec<f64> {
    if n == 0 || a >= b {
        return Vec::new();
    }
    if n == 1 {
        return vec![a];
    }
    (0..n)
        .map(|k| (a.ln() + (b.ln() - a.ln()) * k as f64 / (n - 1) as f64).exp())
        .collect()
}

struct Demonstrator<'a> {
    plan: &'a Plan,
    renderer: FrameRenderer<'a>,
    eval: PixelEvaluator<'a>,
    nine: Camera,
    traj: Option<Trajectory>,
    /// The radiance drawn white.
    white: f64,
}

impl<'a> Demonstrator<'a> {
    fn view(&self, distance_m: f64, sub: u32) -> ZoomView {
        let u = self.plan.camera.half_pitch();
        let zoom = self.renderer.grid(
            distance_m,
            &Grid::square(ZOOM_PIXELS as f64 * u, ZOOM_PIXELS * sub),
        );
        let recorded = self.renderer.grid(distance_m, &Grid::camera(&self.nine));
        let v = self.eval.view(distance_m);
        let centre = self.eval.pixel(&v).value;
        let white = self.white;
        ZoomView {
            scene: Scene::of(v.tan_alpha, u, ZOOM_PIXELS, &zoom.radiance, centre, white),
            distance_m,
            d_over_r: distance_m / self.plan.radius_m,
            time_s: self
                .traj
                .as_ref()
                .and_then(|t| t.time_at_distance(distance_m)),
            centre,
            regime: Regime::classify(v.tan_alpha, u),
            zoom,
            recorded,
            whole_disk: Some(figure8::WholeDisk {
                distance_m,
                irradiance_w_m2: self.eval.body_irradiance(&v).value,
                illuminance_lux: self
                    .plan
                    .photometry
                    .map(|p| p.luminous_efficacy_lm_w * self.eval.body_irradiance(&v).value),
            }),
        }
    }
}

/// The centre pixel's curve over the plan's frames, thinned to at most 4000 points.
fn curve_of(plan: &Plan, cancel: &AtomicBool) -> Result<Curve> {
    let stride = plan.frames.count.div_ceil(4000).max(1);
    let mut d_over_r = Vec::new();
    let mut value = Vec::new();
    let mut regime = Vec::new();
    let mut sensed = Vec::new();
    let mut last = None;
    let stats = run_frames::<TrajectoryError>(plan, cancel, |r| {
        last = Some((r.distance_m, r.body_irradiance.value));
        if r.frame % stride == 0 || r.frame + 1 == plan.frames.count {
            d_over_r.push(r.distance_m / plan.radius_m);
            value.push(r.pixel.value);
            regime.push(r.regime);
            if let (Some(sr), Some(sp)) = (&r.sensor, &plan.sensor) {
                sensed.push((
                    r.distance_m,
                    sr.dn,
                    sr.expected.dn_mean,
                    sr.expected.noise_e / sp.gain_e_per_dn,
                ));
            }
        }
        Ok(())
    })?;
    if stats.interrupted {
        anyhow::bail!("interrupted"); // the caller reports it (no figure is drawn)
    }
    let white = plan.surface.max_radiance();
    let u = plan.camera.half_pitch();
    let curve = DemoCurve {
        plateau_end: plateau_end_distance(plan.radius_m, u) / plan.radius_m,
        falloff_start: falloff_start_distance(plan.radius_m, u) / plan.radius_m,
        first: value.first().copied().unwrap_or(white),
        bands: band_words(&d_over_r, &value, &regime),
        d_over_r,
        value,
        white,
        whole_disk: last.map(|(distance_m, irradiance_w_m2)| figure8::WholeDisk {
            distance_m,
            irradiance_w_m2,
            illuminance_lux: plan
                .photometry
                .map(|p| p.luminous_efficacy_lm_w * irradiance_w_m2),
        }),
    };
    Ok(Curve { curve, sensed })
}

/// The curve with what the sensor recorded at its points: (d \[m\], dn, dn_mean, σ \[DN\]).
struct Curve {
    curve: DemoCurve,
    sensed: Vec<(f64, f64, f64, f64)>,
}

/// `sensor.png` of the demo: the DN curve with the limits of run.json's `sensor`.
fn sensor_curve_png(plan: &Plan, sensed: &[(f64, f64, f64, f64)]) -> Result<Vec<u8>> {
    let sp = plan.sensor.expect("called with a sensor");
    let s = crate::pipeline::sensor::SensorEvaluator::new(plan).expect("a sensor");
    let eval = PixelEvaluator::new(plan);
    let d: Vec<f64> = sensed.iter().map(|x| x.0).collect();
    let (d_min, d_max) = d
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(a, b), &x| (a.min(x), b.max(x)));
    let report = s.report(&eval, d_min, d_max);
    let floor = report
        .photon_transfer
        .noise_floor_e
        .unwrap_or_else(|| sp.noise_floor_var_e2(0.0).sqrt());
    let dn: Vec<f64> = sensed.iter().map(|x| x.1).collect();
    let mean: Vec<f64> = sensed.iter().map(|x| x.2).collect();
    let sigma: Vec<f64> = sensed.iter().map(|x| x.3).collect();
    crate::output::plot::sensor_png(
        &crate::output::plot::SensorPlot {
            title: format!("{}: what the camera records", plan.name),
            distance_m: &d,
            dn: crate::output::plot::DnSeries {
                dn: &dn,
                dn_mean: &mean,
                sigma_dn: &sigma,
                full_scale_dn: sp.full_scale_dn(),
                noise_floor_dn: sp.bias_dn as f64 + floor / sp.gain_e_per_dn,
                saturation_distance_m: report.limits.saturation_distance_m,
                snr1_distance_m: report.limits.snr1_distance_m,
            },
        },
        1600,
        1000,
    )
}

/// The DN views at `distances`: the 9×9 camera pixels around the centre rendered (the same
/// pixels as Figure 8's "recorded" panels), then recorded by the sensor with the exposure it
/// chooses for the centre pixel there; view k draws its noise as frame k.
fn dn_views(plan: &Plan, distances: &[f64]) -> Result<Vec<DnView>> {
    use crate::output::frame_sink::{dn_grey, exposure_text};
    let mut nine_plan = plan.clone();
    nine_plan.camera.resolution = [ZOOM_PIXELS, ZOOM_PIXELS];
    let s = crate::pipeline::sensor::SensorEvaluator::new(&nine_plan).expect("a sensor");
    let eval = PixelEvaluator::new(&nine_plan);
    let renderer = FrameRenderer::new(&nine_plan);
    let sp = s.sensor;
    let traj = Trajectory::new(&plan.trajectory, plan.radius_m).ok();
    distances
        .iter()
        .enumerate()
        .map(|(k, &d)| {
            let img = renderer.grid(d, &Grid::camera(&nine_plan.camera));
            let t = traj
                .as_ref()
                .and_then(|tr| tr.time_at_distance(d))
                .unwrap_or(0.0);
            let centre = eval.pixel(&eval.view(d)).value;
            let rec = s.record(&eval, k as u64, t, d, centre);
            let frame = s.frame(&img, k as u64, &rec);
            let grey = dn_grey(sp.bias_dn as f64, sp.full_scale_dn(), &frame.dn);
            let c = (ZOOM_PIXELS * ZOOM_PIXELS / 2) as usize;
            let caption = format!(
                "d/R = {}   DN, exposure {}   centre {} DN",
                crate::pipeline::describe::sig(d / plan.radius_m, 4),
                exposure_text(frame.exposure_s),
                frame.dn[c]
            );
            let png = crate::output::png::png_bytes_grey_scaled(
                ZOOM_PIXELS,
                ZOOM_PIXELS,
                &grey,
                DN_VIEW_SCALE,
                Some(&caption),
            )?;
            Ok(DnView {
                distance_m: d,
                exposure_s: frame.exposure_s,
                dn: frame.dn,
                png,
            })
        })
        .collect()
}

/// The GIF's distances in `[d_first, d_last]`: a few frames to the outline entering the view,
/// most while it is in view (radius 7 → 0.12 camera pixels), a few after.
fn gif_distances(plan: &Plan, d_first: f64, d_last: f64) -> Vec<f64> {
    let d_in = distance_for_radius_px(plan, 7.0).clamp(d_first, d_last);
    let d_out = distance_for_radius_px(plan, 0.12).clamp(d_first, d_last);
    let mut distances = log_space(d_first, d_in, GIF_FRAMES[0] + 1);
    distances.pop();
    let mut mid = log_space(d_in, d_out, GIF_FRAMES[1] + 1);
    mid.pop();
    distances.extend(mid);
    distances.extend(log_space(d_out, d_last, GIF_FRAMES[2]));
    distances.dedup();
    let total: usize = GIF_FRAMES.iter().sum();
    if distances.len() < total * 3 / 4 {
        // the configured frames miss the window where the outline is in view: spread the
        // GIF over what they do cover
        distances = log_space(d_first, d_last, total);
        distances.dedup();
    }
    distances
}

/// Figure 8's six distances along the story (deep plateau, plateau with the limb in view, end
/// of the plateau, transition, start of the falloff, falloff), kept inside `[d_first, d_last]`;
/// spread over the range when most of them fall outside it. Their captions come from what
/// each view shows (pipeline/describe.rs), not from this order.
fn figure8_picks(plan: &Plan, d_first: f64, d_last: f64) -> Vec<f64> {
    let u = plan.camera.half_pitch();
    let picks = [
        distance_for_radius_px(plan, 40.0),
        distance_for_radius_px(plan, 3.0),
        plateau_end_distance(plan.radius_m, u),
        distance_for_radius_px(plan, 0.6),
        falloff_start_distance(plan.radius_m, u),
        distance_for_radius_px(plan, 0.2),
    ];
    let inside = picks
        .iter()
        .filter(|d| (d_first..=d_last).contains(*d))
        .count();
    if inside >= 4 {
        picks
            .into_iter()
            .map(|d| d.clamp(d_first, d_last))
            .collect()
    } else {
        log_space(d_first, d_last, 6)
    }
}

/// A note when the configured frames end before the falloff.
fn range_note(plan: &Plan, d_last: f64) -> Option<String> {
    let u = plan.camera.half_pitch();
    let pe = plateau_end_distance(plan.radius_m, u);
    let fs = falloff_start_distance(plan.radius_m, u);
    (d_last < fs).then(|| {
        format!(
            "the configured frames end at d/R = {:.4}, before {} (d/R = {:.4}); to show {}, extend the frames (frames.end_s or frames.to_distance_m)",
            d_last / plan.radius_m,
            if d_last < pe { "the plateau ends" } else { "the falloff starts" },
            if d_last < pe { pe } else { fs } / plan.radius_m,
            if d_last < pe { "the transition and the falloff" } else { "the falloff" }
        )
    })
}

/// Build the demo for `plan`: the curve over the plan's frames, the GIF and Figure 8.
pub fn demo(plan: &Plan, cancel: &AtomicBool) -> Result<Demo> {
    demo_with_progress(plan, cancel, &indicatif::ProgressBar::hidden())
}

/// [`demo`], advancing `bar` by one per animation frame drawn.
pub fn demo_with_progress(
    plan: &Plan,
    cancel: &AtomicBool,
    bar: &indicatif::ProgressBar,
) -> Result<Demo> {
    let Curve { curve, sensed } = curve_of(plan, cancel)?;
    let (d_first, d_last) = curve
        .d_over_r
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(lo, hi), &d| {
            (lo.min(d), hi.max(d))
        });
    let (d_first, d_last) = (d_first * plan.radius_m, d_last * plan.radius_m);
    let mut nine = plan.camera;
    nine.resolution = [ZOOM_PIXELS, ZOOM_PIXELS];
    let demo = Demonstrator {
        plan,
        renderer: FrameRenderer::new(plan),
        eval: PixelEvaluator::new(plan),
        nine,
        traj: Trajectory::new(&plan.trajectory, plan.radius_m).ok(),
        white: curve.white,
    };
    let title = figure_title(plan);
    let mut captions = band_captions(&curve);

    let distances = gif_distances(plan, d_first, d_last);
    let n = distances.len();
    bar.set_length(n as u64);
    let mut gif_captions = Vec::new();
    let frames = distances.iter().enumerate().map(|(k, &d)| {
        bar.inc(1);
        if crate::cancel::requested() {
            anyhow::bail!("interrupted"); // the caller reports it
        }
        let view = demo.view(d, FRAME_SUB);
        let rgb = animation_frame(&title, &curve, &view)?;
        gif_captions.push(view_caption(
            plan,
            &view,
            format!("demo.gif frame {}", k + 1),
        ));
        // 1/100 s units: a pause on the first and the last frame
        let delay_cs = if k == 0 || k + 1 == n { 150 } else { 12 };
        Ok(GifFrame { rgb, delay_cs })
    });
    let gif = gif::encode(FRAME_W as u16, FRAME_H as u16, &animation_palette(), frames)?;
    captions.extend(gif_captions);

    let picks = figure8_picks(plan, d_first, d_last);
    let views: Vec<ZoomView> = picks.iter().map(|&d| demo.view(d, THUMB_SUB)).collect();
    let sensor = match plan.sensor {
        Some(_) => Some(SensorDemo {
            curve_png: sensor_curve_png(plan, &sensed)?,
            views: dn_views(plan, &picks)?,
        }),
        None => None,
    };
    for (k, v) in views.iter().enumerate() {
        captions.push(view_caption(plan, v, format!("figure8 view {}", k + 1)));
    }
    Ok(Demo {
        gif,
        figure8_png: figure8::figure8_png(&title, &curve, &views)?,
        figure8_svg: figure8::figure8_svg(&title, &curve, &views)?,
        gif_frames: n,
        notes: range_note(plan, d_last).into_iter().collect(),
        captions,
        sensor,
    })
}

/// The bands' words (shown over the curve in every figure and under every view) with the
/// curve points of each band.
fn band_captions(curve: &DemoCurve) -> Vec<Caption> {
    curve
        .bands
        .iter()
        .map(|b| {
            let (d_over_r, value): (Vec<f64>, Vec<f64>) = curve
                .d_over_r
                .iter()
                .zip(&curve.value)
                .filter(|(d, _)| (b.d_range.0..=b.d_range.1).contains(*d))
                .map(|(d, v)| (*d, *v))
                .unzip();
            Caption {
                place: format!("band {}", b.regime.as_str()),
                text: b.label().join(": "),
                claim: Claim::Band {
                    words: b.clone(),
                    d_over_r,
                    value,
                },
            }
        })
        .collect()
}

/// A view's caption (what its picture shows) with the view's data.
fn view_caption(plan: &Plan, v: &ZoomView, place: String) -> Caption {
    Caption {
        place,
        text: v.scene.words(),
        claim: Claim::View {
            scene: v.scene,
            radius_m: plan.radius_m,
            distance_m: v.distance_m,
            half_pitch: plan.camera.half_pitch(),
            zoom: v.zoom.radiance.clone(),
            centre: v.centre,
            white: plan.surface.max_radiance(),
        },
    }
}

fn figure_title(plan: &Plan) -> Titles {
    let surface = match plan.surface.uniform_radiance() {
        Some(l) => format!(
            "uniform Moon, L₀ = {} W m⁻² sr⁻¹",
            crate::numeric::fmt::human(l)
        ),
        None => format!(
            "{} Moon, phase {}°",
            plan.surface.name(),
            plan.sun.map_or(0.0, |s| s.phase_angle_deg)
        ),
    };
    (
        "What the centre pixel sees as the camera leaves the Moon".to_string(),
        format!(
            "{}: {surface}; f = {} mm, pixel pitch {} µm, {} weighting",
            plan.name,
            plan.camera.focal_length_m * 1e3,
            plan.camera.pixel_pitch_m * 1e6,
            plan.camera.weighting.as_str()
        ),
    )
}

/// `lunacam demo`: the lecture's Figure 8 as pictures — demo.gif (the camera's view zoomed on
/// the centre pixel beside the curve, frame by frame) and figure8.png / figure8.svg (one
/// slide) in `outputs/<name>/`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The TOML configuration; without one, the built-in lecture scene (the `lecture`
    /// template of `lunacam init`), so the demo runs from any folder
    pub config: Option<std::path::PathBuf>,
    /// Write here instead of `outputs/<name>/`
    #[arg(long, value_name = "DIR")]
    pub out: Option<std::path::PathBuf>,
    /// Replace the files lunacam writes in an existing output folder
    #[arg(long)]
    pub force: bool,
    /// Print nothing but errors
    #[arg(long, short)]
    pub quiet: bool,
}

/// Run the command; the exit code on success (0).
pub fn execute(args: Args) -> Result<i32> {
    let plan = match &args.config {
        Some(path) => crate::config::load_plan(path)?,
        None => crate::config::parse_plan(
            super::init::template("lecture").expect("the lecture template is built in"),
            std::path::Path::new("<built-in lecture scene>"),
        )?,
    };
    let target = args.out.unwrap_or_else(|| super::default_out(&plan));
    let mut files: Vec<String> = ["demo.gif", "figure8.png", "figure8.svg"]
        .map(String::from)
        .to_vec();
    if plan.sensor.is_some() {
        // what the camera records: the DN curve and the DN views at Figure 8's distances
        files.push("sensor.png".into());
        files.extend((1..=6).map(|k| format!("dn_view_{k}.png")));
    }
    let files: Vec<&str> = files.iter().map(String::as_str).collect();
    let dir = crate::output::OutputDir::prepare(&target, "demo", args.force, false, &files)?;
    let cancel = super::cancel_flag();
    let bar = crate::output::term::progress(0, "animation frames", !args.quiet);
    let demo = demo_with_progress(&plan, &cancel, &bar);
    bar.finish_and_clear();
    super::check_interrupt("while drawing the demo")?;
    let demo = demo?;
    dir.write("demo.gif", &demo.gif)?;
    dir.write("figure8.png", &demo.figure8_png)?;
    dir.write("figure8.svg", demo.figure8_svg.as_bytes())?;
    if let Some(sd) = &demo.sensor {
        dir.write("sensor.png", &sd.curve_png)?;
        for (k, v) in sd.views.iter().enumerate() {
            dir.write(&format!("dn_view_{}.png", k + 1), &v.png)?;
        }
    }
    let written = dir.commit()?;
    let mut text: String = demo.notes.iter().map(|n| format!("note: {n}\n")).collect();
    text.push_str(&format!(
        "wrote {}/ (demo.gif: {} frames, {:.1} MB; figure8.png, figure8.svg{})\n",
        written.display(),
        demo.gif_frames,
        demo.gif.len() as f64 / 1e6,
        match &demo.sensor {
            Some(sd) => format!(
                "; with the sensor: sensor.png (the DN curve), dn_view_1.png … dn_view_{}.png (the 9×9 pixels in DN at Figure 8's distances)",
                sd.views.len()
            ),
            None => String::new(),
        }
    ));
    if !args.quiet {
        crate::output::term::print(&text)?;
    }
    Ok(0)
}
