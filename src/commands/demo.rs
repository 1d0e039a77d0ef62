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
use crate::output::plot::ensure_font;
use crate::output::plot::superscript;
use crate::output::png::{srgb8, OUTLINE};
use crate::pipeline::render::{FrameImage, FrameRenderer, Grid};
use crate::pipeline::sequence::{run_frames, PixelEvaluator};
use crate::trajectory::{Trajectory, TrajectoryError};
use anyhow::{anyhow, Result};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::sync::atomic::AtomicBool;

/// Camera pixels across the zoomed view (odd: the centre pixel in the middle).
pub const ZOOM_PIXELS: u32 = 9;
/// Screen pixels per camera pixel in the GIF's zoomed view.
const GIF_SUB: u32 = 40;
/// Screen pixels per camera pixel in the figure's thumbnails.
const THUMB_SUB: u32 = 24;
/// GIF frames: before, inside and after the window where the outline is in view.
const GIF_FRAMES: [usize; 3] = [10, 64, 10];
/// GIF canvas.
const GIF_W: u32 = 1160;
const GIF_H: u32 = 520;

const FONT: &str = "DejaVu Sans";
const INK: RGBColor = RGBColor(0x1A, 0x1A, 0x1A);
const GREY: RGBColor = RGBColor(0x6A, 0x6A, 0x6A);
const DATA: RGBColor = RGBColor(0x1B, 0x3A, 0x6B);
const NOW: RGBColor = RGBColor(0xD6, 0x27, 0x28);
const GRID_LINE: [u8; 3] = [0x80, 0x80, 0x80];
const BANDS: [RGBColor; 3] = [
    RGBColor(0xD4, 0xE5, 0xF7),
    RGBColor(0xFD, 0xE8, 0xB4),
    RGBColor(0xD9, 0xEF, 0xD3),
];

/// The demo's products.
pub struct Demo {
    pub gif: Vec<u8>,
    pub figure8_png: Vec<u8>,
    pub figure8_svg: String,
    pub gif_frames: usize,
    /// What the lecturer should know (e.g. frames that never leave the plateau).
    pub notes: Vec<String>,
}

/// The curve as the figures draw it.
struct Curve {
    d_over_r: Vec<f64>,
    value: Vec<f64>,
    plateau_end: f64,
    falloff_start: f64,
    x_range: (f64, f64),
    y_range: (f64, f64),
    white: f64,
    /// The centre pixel's value in the first frame.
    first: f64,
}

/// One zoomed view: its distance, its sub-pixel image and what the 9×9 pixels record.
struct View {
    distance_m: f64,
    d_over_r: f64,
    time_s: Option<f64>,
    zoom: FrameImage,
    recorded: FrameImage,
    centre: f64,
    regime: Regime,
}

fn regime_text(r: Regime) -> (&'static str, &'static str) {
    match r {
        Regime::Plateau => (
            "plateau",
            "the Moon covers the whole pixel: its brightness stays constant",
        ),
        Regime::Transition => ("transition", "the limb crosses the pixel: it starts to dim"),
        Regime::Falloff => (
            "falloff",
            "the whole Moon is inside the pixel: brightness ∝ 1/d²",
        ),
    }
}

fn band(r: Regime) -> RGBColor {
    match r {
        Regime::Plateau => BANDS[0],
        Regime::Transition => BANDS[1],
        Regime::Falloff => BANDS[2],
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

fn sci(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let e = v.abs().log10().floor();
    let m = v / 10f64.powf(e);
    if (-2.0..4.0).contains(&e) {
        let dec = (2.0 - e).clamp(0.0, 4.0) as usize;
        format!("{v:.dec$}")
    } else {
        format!("{m:.2}×10{}", superscript(e as i64))
    }
}

fn decade_label(v: f64) -> String {
    let e = v.log10().round();
    if (v.log10() - e).abs() < 1e-6 {
        format!("10{}", superscript(e as i64))
    } else {
        String::new()
    }
}

struct Demonstrator<'a> {
    plan: &'a Plan,
    renderer: FrameRenderer<'a>,
    eval: PixelEvaluator<'a>,
    nine: Camera,
    traj: Option<Trajectory>,
}

impl<'a> Demonstrator<'a> {
    fn view(&self, distance_m: f64, sub: u32) -> View {
        let u = self.plan.camera.half_pitch();
        let zoom = self.renderer.grid(
            distance_m,
            &Grid::square(ZOOM_PIXELS as f64 * u, ZOOM_PIXELS * sub),
        );
        let recorded = self.renderer.grid(distance_m, &Grid::camera(&self.nine));
        let v = self.eval.view(distance_m);
        View {
            distance_m,
            d_over_r: distance_m / self.plan.radius_m,
            time_s: self
                .traj
                .as_ref()
                .and_then(|t| t.time_at_distance(distance_m)),
            centre: self.eval.pixel(&v).value,
            regime: Regime::classify(v.tan_alpha, u),
            zoom,
            recorded,
        }
    }
}

/// Build the demo for `plan`: the curve over the plan's frames, the GIF and Figure 8.
pub fn demo(plan: &Plan, cancel: &AtomicBool) -> Result<Demo> {
    ensure_font()?;
    // the curve, thinned to at most 4000 points
    let stride = plan.frames.count.div_ceil(4000).max(1);
    let mut d_over_r = Vec::new();
    let mut value = Vec::new();
    run_frames::<TrajectoryError>(plan, cancel, |r| {
        if r.frame % stride == 0 || r.frame + 1 == plan.frames.count {
            d_over_r.push(r.distance_m / plan.radius_m);
            value.push(r.pixel.value);
        }
        Ok(())
    })?;
    let (d_first, d_last) = d_over_r
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(lo, hi), &d| {
            (lo.min(d), hi.max(d))
        });
    let (d_first, d_last) = (d_first * plan.radius_m, d_last * plan.radius_m);
    let positive = value.iter().copied().filter(|v| *v > 0.0);
    let (vmin, vmax) = positive.fold((f64::INFINITY, 0.0f64), |(lo, hi), v| {
        (lo.min(v), hi.max(v))
    });
    let white = plan.surface.max_radiance();
    let u = plan.camera.half_pitch();
    let curve = Curve {
        plateau_end: plateau_end_distance(plan.radius_m, u) / plan.radius_m,
        falloff_start: falloff_start_distance(plan.radius_m, u) / plan.radius_m,
        x_range: (d_first / plan.radius_m / 1.3, d_last / plan.radius_m * 1.3),
        y_range: (vmin.min(white) / 3.0, vmax.max(white) * 3.0),
        first: value.first().copied().unwrap_or(white),
        d_over_r,
        value,
        white,
    };
    let mut nine = plan.camera;
    nine.resolution = [ZOOM_PIXELS, ZOOM_PIXELS];
    let demo = Demonstrator {
        plan,
        renderer: FrameRenderer::new(plan),
        eval: PixelEvaluator::new(plan),
        nine,
        traj: Trajectory::new(&plan.trajectory, plan.radius_m).ok(),
    };

    // GIF distances: a few frames to the outline entering the view, most while it is in
    // view (radius 7 → 0.12 camera pixels), a few after
    let d_in = distance_for_radius_px(plan, 7.0).clamp(d_first, d_last);
    let d_out = distance_for_radius_px(plan, 0.12).clamp(d_first, d_last);
    let mut distances = log_space(d_first, d_in, GIF_FRAMES[0] + 1);
    distances.pop();
    let mut mid = log_space(d_in, d_out, GIF_FRAMES[1] + 1);
    mid.pop();
    distances.extend(mid);
    distances.extend(log_space(d_out, d_last, GIF_FRAMES[2]));
    distances.dedup();
    let mut notes = Vec::new();
    let total: usize = GIF_FRAMES.iter().sum();
    if distances.len() < total * 3 / 4 {
        // the configured frames miss the window where the outline is in view: spread the
        // GIF over what they do cover
        distances = log_space(d_first, d_last, total);
        distances.dedup();
    }
    let pe = plateau_end_distance(plan.radius_m, u);
    let fs = falloff_start_distance(plan.radius_m, u);
    if d_last < fs {
        notes.push(format!(
            "the configured frames end at d/R = {:.4}, before {} (d/R = {:.4}); to show {}, extend the frames (frames.end_s or frames.to_distance_m)",
            d_last / plan.radius_m,
            if d_last < pe { "the plateau ends" } else { "the falloff starts" },
            if d_last < pe { pe } else { fs } / plan.radius_m,
            if d_last < pe { "the transition and the falloff" } else { "the falloff" }
        ));
    }
    let gif = encode_gif(&demo, &curve, &distances)?;

    // Figure 8: six distances along the story, kept inside the configured range
    let picks: Vec<(f64, &str)> = vec![
        (
            distance_for_radius_px(plan, 40.0),
            "the Moon fills the view",
        ),
        (
            distance_for_radius_px(plan, 3.0),
            "smaller, still covers the pixel",
        ),
        (
            plateau_end_distance(plan.radius_m, u),
            "limb at the pixel's corners",
        ),
        (distance_for_radius_px(plan, 0.6), "limb crosses the pixel"),
        (
            falloff_start_distance(plan.radius_m, u),
            "Moon just inside the pixel",
        ),
        (
            distance_for_radius_px(plan, 0.2),
            "inside the pixel: ∝ 1/d²",
        ),
    ];
    // picks outside the configured range are replaced by distances spread over it
    let inside = picks
        .iter()
        .filter(|(d, _)| (d_first..=d_last).contains(d))
        .count();
    let picks: Vec<(f64, &str)> = if inside >= 4 {
        picks
            .into_iter()
            .map(|(d, s)| (d.clamp(d_first, d_last), s))
            .collect()
    } else {
        log_space(d_first, d_last, 6)
            .into_iter()
            .map(|d| (d, ""))
            .collect()
    };
    let views: Vec<(View, &str)> = picks
        .into_iter()
        .map(|(d, s)| (demo.view(d, THUMB_SUB), s))
        .collect();
    let title = figure_title(plan);
    let png = {
        let (w, h) = (1600u32, 1000u32);
        let mut buf = vec![255u8; (w * h * 3) as usize];
        {
            let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
            draw_figure8(&root, &title, &curve, &views)?;
            root.present().map_err(|e| anyhow!("{e}"))?;
        }
        let img = image::RgbImage::from_raw(w, h, buf).ok_or_else(|| anyhow!("figure buffer"))?;
        let mut out = std::io::Cursor::new(Vec::new());
        img.write_to(&mut out, image::ImageFormat::Png)?;
        out.into_inner()
    };
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (1600, 1000)).into_drawing_area();
        draw_figure8(&root, &title, &curve, &views)?;
        root.present().map_err(|e| anyhow!("{e}"))?;
    }
    Ok(Demo {
        gif,
        figure8_png: png,
        figure8_svg: svg,
        gif_frames: distances.len(),
        notes,
    })
}

fn figure_title(plan: &Plan) -> (String, String) {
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

/// An 8-bit RGB picture of a zoomed view: sub-pixels by one exposure, the camera's pixel
/// grid over them, the centre pixel outlined.
fn zoom_rgb(view: &View, sub: u32, white: f64) -> image::RgbImage {
    let z = &view.zoom;
    let mut img = image::RgbImage::from_fn(z.width, z.height, |i, j| {
        let g = srgb8(z.at(i, j) / white);
        image::Rgb([g, g, g])
    });
    let n = z.width;
    for k in 1..ZOOM_PIXELS {
        let p = k * sub;
        for t in 0..n {
            img.put_pixel(p, t, image::Rgb(GRID_LINE));
            img.put_pixel(t, p, image::Rgb(GRID_LINE));
        }
    }
    // the centre pixel's outline, centred on its edges and thin, so the limb stays visible
    let c0 = (ZOOM_PIXELS / 2 * sub) as i64;
    let th = (sub as i64 / 20).max(1);
    let (a, b) = (c0, c0 + sub as i64);
    for y in a - th..=b + th - 1 {
        for x in a - th..=b + th - 1 {
            let on_v = (x - a).abs() < th || (x - b).abs() < th;
            let on_h = (y - a).abs() < th || (y - b).abs() < th;
            if (on_v || on_h) && x >= 0 && y >= 0 && x < n as i64 && y < n as i64 {
                img.put_pixel(x as u32, y as u32, image::Rgb(OUTLINE));
            }
        }
    }
    // a dark frame around the whole view (a white view on a white page)
    for t in 0..n {
        for (x, y) in [(t, 0), (t, n - 1), (0, t), (n - 1, t)] {
            img.put_pixel(x, y, image::Rgb([0x40, 0x40, 0x40]));
        }
    }
    img
}

/// What the 9×9 camera pixels record, `block` screen pixels each, centre outlined.
fn recorded_rgb(view: &View, block: u32, white: f64) -> image::RgbImage {
    let r = &view.recorded;
    let mut img = image::RgbImage::from_fn(r.width * block, r.height * block, |x, y| {
        let g = srgb8(r.at(x / block, y / block) / white);
        image::Rgb([g, g, g])
    });
    let c0 = ZOOM_PIXELS / 2 * block;
    for t in 0..block {
        for (x, y) in [
            (c0 + t, c0),
            (c0 + t, c0 + block - 1),
            (c0, c0 + t),
            (c0 + block - 1, c0 + t),
        ] {
            img.put_pixel(x, y, image::Rgb(OUTLINE));
        }
    }
    img
}

/// Draw an RGB picture at (x, y) as runs of equal colour (so that an SVG stays small).
fn blit<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    img: &image::RgbImage,
    x: i32,
    y: i32,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    for row in 0..img.height() {
        let mut start = 0;
        while start < img.width() {
            let c = img.get_pixel(start, row).0;
            let mut end = start + 1;
            while end < img.width() && img.get_pixel(end, row).0 == c {
                end += 1;
            }
            let (x0, y0) = (x + start as i32, y + row as i32);
            root.draw(&Rectangle::new(
                [(x0, y0), (x + end as i32, y0 + 1)],
                RGBColor(c[0], c[1], c[2]).filled(),
            ))
            .map_err(|e| anyhow!("{e}"))?;
            start = end;
        }
    }
    Ok(())
}

fn text<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    s: &str,
    (x, y): (i32, i32),
    size: f64,
    colour: RGBColor,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let style = TextStyle::from((FONT, size).into_font()).color(&colour);
    root.draw(&Text::new(s.to_string(), (x, y), style))
        .map_err(|e| anyhow!("{e}"))
}

/// The curve panel: log-log centre-pixel value against d/R, regime bands, the curve up to
/// `upto` (all of it if None), numbered markers, and the current frame.
fn draw_curve<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    c: &Curve,
    upto: Option<f64>,
    markers: &[(f64, f64)],
    current: Option<(f64, f64)>,
    font: f64,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| anyhow!("{e}");
    let (x0, x1) = c.x_range;
    let (y0, y1) = c.y_range;
    let mut chart = ChartBuilder::on(area)
        .margin(12)
        .x_label_area_size((font * 2.6) as i32)
        .y_label_area_size((font * 3.6) as i32)
        .build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale())
        .map_err(e)?;
    // regime bands
    for (a, b, r) in [
        (x0, c.plateau_end, Regime::Plateau),
        (c.plateau_end, c.falloff_start, Regime::Transition),
        (c.falloff_start, x1, Regime::Falloff),
    ] {
        let (a, b) = (a.max(x0), b.min(x1));
        if b > a {
            chart
                .draw_series(std::iter::once(Rectangle::new(
                    [(a, y0), (b, y1)],
                    band(r).filled(),
                )))
                .map_err(e)?;
        }
    }
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc("distance from the Moon's centre  d / R")
        .y_desc("centre pixel [W m⁻² sr⁻¹]")
        .axis_desc_style((FONT, font))
        .label_style((FONT, font * 0.9))
        .x_labels(12)
        .y_labels(12)
        .x_label_formatter(&|v| decade_label(*v))
        .y_label_formatter(&|v| decade_label(*v))
        .draw()
        .map_err(e)?;
    // regime names along the top
    for (a, b, r) in [
        (x0, c.plateau_end, Regime::Plateau),
        (c.plateau_end, c.falloff_start, Regime::Transition),
        (c.falloff_start, x1, Regime::Falloff),
    ] {
        let (a, b) = (a.max(x0), b.min(x1));
        let name = regime_text(r).0;
        if b > a && (b / a).log10() > 0.6 {
            let xm = (a * b).sqrt();
            chart
                .draw_series(std::iter::once(Text::new(
                    name.to_string(),
                    (xm, y1 / 1.6),
                    TextStyle::from((FONT, font).into_font()).color(&GREY).pos(
                        plotters::style::text_anchor::Pos::new(
                            plotters::style::text_anchor::HPos::Center,
                            plotters::style::text_anchor::VPos::Top,
                        ),
                    ),
                )))
                .map_err(e)?;
        }
    }
    let pts: Vec<(f64, f64)> = c
        .d_over_r
        .iter()
        .zip(&c.value)
        .filter(|(d, v)| **v > 0.0 && upto.is_none_or(|u| **d <= u))
        .map(|(d, v)| (*d, *v))
        .collect();
    chart
        .draw_series(LineSeries::new(
            pts,
            DATA.stroke_width((font / 6.0).max(2.0) as u32),
        ))
        .map_err(e)?;
    for (k, &(d, v)) in markers.iter().enumerate() {
        if v > 0.0 {
            chart
                .draw_series(std::iter::once(Circle::new(
                    (d, v),
                    (font * 0.55) as i32,
                    INK.filled(),
                )))
                .map_err(e)?;
            // numbers alternately above and below the curve: close markers stay readable
            let (y, vpos) = if k % 2 == 0 {
                (v * 1.9, plotters::style::text_anchor::VPos::Bottom)
            } else {
                (v / 1.9, plotters::style::text_anchor::VPos::Top)
            };
            chart
                .draw_series(std::iter::once(Text::new(
                    format!("{}", k + 1),
                    (d, y),
                    TextStyle::from((FONT, font).into_font()).color(&INK).pos(
                        plotters::style::text_anchor::Pos::new(
                            plotters::style::text_anchor::HPos::Center,
                            vpos,
                        ),
                    ),
                )))
                .map_err(e)?;
        }
    }
    if let Some((d, v)) = current {
        if v > 0.0 {
            chart
                .draw_series(std::iter::once(Circle::new(
                    (d, v),
                    (font * 0.5) as i32,
                    NOW.filled(),
                )))
                .map_err(e)?;
        }
    }
    Ok(())
}

fn draw_figure8<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    (title, subtitle): &(String, String),
    c: &Curve,
    views: &[(View, &str)],
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(|e| anyhow!("{e}"))?;
    text(root, title, (40, 22), 40.0, INK)?;
    text(root, subtitle, (40, 72), 24.0, GREY)?;
    let side = (ZOOM_PIXELS * THUMB_SUB) as i32;
    let gap = (1600 - 2 * 40 - 6 * side) / 5;
    for (k, (v, story)) in views.iter().enumerate() {
        let x = 40 + k as i32 * (side + gap);
        let y = 140;
        blit(root, &zoom_rgb(v, THUMB_SUB, c.white), x, y)?;
        text(root, &format!("{}", k + 1), (x, y - 34), 28.0, INK)?;
        text(root, regime_text(v.regime).0, (x + 30, y - 30), 22.0, GREY)?;
        let lines = [
            format!("d/R = {}", sci(v.d_over_r)),
            format!("pixel: {} W m⁻² sr⁻¹", sci(v.centre)),
            story.to_string(),
        ];
        for (l, s) in lines.iter().enumerate() {
            let size = if l == 2 { 17.0 } else { 20.0 };
            text(
                root,
                s,
                (x, y + side + 10 + 26 * l as i32),
                size,
                if l == 2 { GREY } else { INK },
            )?;
        }
    }
    let area = root.clone().shrink((20, 470), (1560, 520));
    let markers: Vec<(f64, f64)> = views.iter().map(|(v, _)| (v.d_over_r, v.centre)).collect();
    draw_curve(&area, c, None, &markers, None, 24.0)
}

/// The GIF palette: 192 greys, then the interface colours and their blends with white and
/// with each other's neighbours, so that every frame uses one global palette exactly.
struct Palette {
    rgb: Vec<[u8; 3]>,
    /// Nearest palette index for each 5-bit-per-channel colour.
    lut: Vec<u8>,
}

impl Palette {
    fn new() -> Palette {
        let mut rgb: Vec<[u8; 3]> = (0..192u32)
            .map(|k| {
                let g = ((k * 255 + 95) / 191) as u8;
                [g, g, g]
            })
            .collect();
        let ui = [
            DATA,
            NOW,
            BANDS[0],
            BANDS[1],
            BANDS[2],
            GREY,
            RGBColor(OUTLINE[0], OUTLINE[1], OUTLINE[2]),
        ];
        for c in ui {
            for t in [1.0, 0.75, 0.5, 0.25] {
                let mix = |a: u8| (a as f64 * t + 255.0 * (1.0 - t)).round() as u8;
                rgb.push([mix(c.0), mix(c.1), mix(c.2)]);
            }
        }
        // dark interface colours over the bands (text and lines)
        for b in BANDS {
            for c in [DATA, NOW, INK] {
                for t in [0.75, 0.5, 0.25] {
                    let mix = |a: u8, w: u8| (a as f64 * t + w as f64 * (1.0 - t)).round() as u8;
                    rgb.push([mix(c.0, b.0), mix(c.1, b.1), mix(c.2, b.2)]);
                }
            }
        }
        rgb.truncate(256);
        let mut lut = vec![0u8; 32 * 32 * 32];
        for (k, slot) in lut.iter_mut().enumerate() {
            let q = |s: usize| ((s & 31) * 255 / 31) as i32;
            let (r, g, b) = (q(k >> 10), q(k >> 5), q(k));
            let mut best = (i32::MAX, 0);
            for (idx, p) in rgb.iter().enumerate() {
                let d =
                    (r - p[0] as i32).pow(2) + (g - p[1] as i32).pow(2) + (b - p[2] as i32).pow(2);
                if d < best.0 {
                    best = (d, idx);
                }
            }
            *slot = best.1 as u8;
        }
        Palette { rgb, lut }
    }

    fn index(&self, p: [u8; 3]) -> u8 {
        if p[0] == p[1] && p[1] == p[2] {
            return ((p[0] as u32 * 191 + 127) / 255) as u8;
        }
        let k = ((p[0] as usize >> 3) << 10) | ((p[1] as usize >> 3) << 5) | (p[2] as usize >> 3);
        self.lut[k]
    }
}

/// One GIF frame as RGB: the zoomed view, what the pixels record, the curve so far.
fn gif_frame(
    demo: &Demonstrator,
    c: &Curve,
    v: &View,
    title: &(String, String),
) -> Result<Vec<u8>> {
    let (w, h) = (GIF_W, GIF_H);
    let mut buf = vec![255u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        let er = |e| anyhow!("{e:?}");
        root.fill(&WHITE).map_err(er)?;
        text(&root, &title.0, (20, 10), 24.0, INK)?;
        text(&root, &title.1, (20, 42), 15.0, GREY)?;
        let side = (ZOOM_PIXELS * GIF_SUB) as i32;
        text(
            &root,
            "camera view, 9×9 pixels around the centre pixel",
            (20, 78),
            16.0,
            INK,
        )?;
        blit(&root, &zoom_rgb(v, GIF_SUB, c.white), 20, 104)?;
        let block = 18u32;
        let rx = 20 + side + 24;
        text(&root, "what the pixels record", (rx, 78), 16.0, INK)?;
        blit(&root, &recorded_rgb(v, block, c.white), rx, 104)?;
        let (name, what) = regime_text(v.regime);
        let mut y = 104 + (ZOOM_PIXELS * block) as i32 + 18;
        let lines = [
            (format!("d = {} m", sci(v.distance_m)), 17.0, INK),
            (format!("d/R = {}", sci(v.d_over_r)), 17.0, INK),
            (
                v.time_s
                    .map_or(String::new(), |t| format!("t = {} s", sci(t))),
                17.0,
                INK,
            ),
            ("centre pixel:".to_string(), 17.0, INK),
            (format!("{} W m⁻² sr⁻¹", sci(v.centre)), 17.0, INK),
            (
                format!("{:.3} × the first frame's", v.centre / c.first),
                17.0,
                INK,
            ),
        ];
        for (s, size, col) in lines {
            text(&root, &s, (rx, y), size, col)?;
            y += 26;
        }
        // the regime, in its band colour
        y += 6;
        root.draw(&Rectangle::new(
            [(rx - 6, y - 4), (rx + 170, y + 26)],
            band(v.regime).filled(),
        ))
        .map_err(er)?;
        text(&root, name, (rx, y), 20.0, INK)?;
        let _ = demo;
        let cx = rx + 190;
        text(&root, &format!("{name}: {what}"), (cx, 78), 16.0, INK)?;
        let area = root
            .clone()
            .shrink((cx as u32, 96), (w - cx as u32 - 10, h - 106));
        draw_curve(
            &area,
            c,
            Some(v.d_over_r),
            &[],
            Some((v.d_over_r, v.centre)),
            15.0,
        )?;
        root.present().map_err(er)?;
    }
    Ok(buf)
}

fn encode_gif(demo: &Demonstrator, c: &Curve, distances: &[f64]) -> Result<Vec<u8>> {
    let palette = Palette::new();
    let flat: Vec<u8> = palette.rgb.iter().flatten().copied().collect();
    let title = figure_title(demo.plan);
    let mut out = Vec::new();
    {
        let mut enc = gif::Encoder::new(&mut out, GIF_W as u16, GIF_H as u16, &flat)?;
        enc.set_repeat(gif::Repeat::Infinite)?;
        let n = distances.len();
        for (k, &d) in distances.iter().enumerate() {
            let v = demo.view(d, GIF_SUB);
            let rgb = gif_frame(demo, c, &v, &title)?;
            let idx: Vec<u8> = rgb
                .chunks_exact(3)
                .map(|p| palette.index([p[0], p[1], p[2]]))
                .collect();
            let mut f = gif::Frame::from_indexed_pixels(GIF_W as u16, GIF_H as u16, idx, None);
            // 1/100 s units: a pause on the first and the last frame
            f.delay = if k == 0 || k + 1 == n { 150 } else { 12 };
            enc.write_frame(&f)?;
        }
    }
    Ok(out)
}

/// `lunacam demo`: the lecture's Figure 8 as pictures — demo.gif (the camera's view zoomed on
/// the centre pixel beside the curve, frame by frame) and figure8.png / figure8.svg (one
/// slide) in outputs/<name>/.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The TOML configuration; without one, the built-in lecture scene (the `lecture`
    /// template of `lunacam init`), so the demo runs from any folder
    pub config: Option<std::path::PathBuf>,
    /// Write here instead of outputs/<name>/
    #[arg(long, value_name = "DIR")]
    pub out: Option<std::path::PathBuf>,
    /// Replace the files lunacam writes in an existing output folder
    #[arg(long)]
    pub force: bool,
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
    let files = ["demo.gif", "figure8.png", "figure8.svg"];
    let dir = crate::output::OutputDir::prepare(&target, args.force, &files)?;
    let cancel = super::cancel_flag();
    let demo = demo(&plan, &cancel)?;
    dir.write("demo.gif", &demo.gif)?;
    dir.write("figure8.png", &demo.figure8_png)?;
    dir.write("figure8.svg", demo.figure8_svg.as_bytes())?;
    let written = dir.commit()?;
    for n in &demo.notes {
        println!("note: {n}");
    }
    println!(
        "wrote {}/ (demo.gif: {} frames, {:.1} MB; figure8.png, figure8.svg)",
        written.display(),
        demo.gif_frames,
        demo.gif.len() as f64 / 1e6
    );
    Ok(0)
}
