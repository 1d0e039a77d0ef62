//! The lecture's Figure 8 as pictures, drawn with the plot toolkit: the slide (six zoomed views
//! above the whole curve, numbered markers at their distances) and the frames of the demo
//! animation (a zoomed view, what its 9×9 camera pixels record, the curve up to that frame).
//!
//! Every brightness uses one exposure (`white`: the surface's largest radiance is white), so
//! the dimming in the falloff is visible as it is.

use anyhow::{anyhow, Result};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::axes::{lg, LogChart, GRID_BOLD, GRID_LIGHT};
use super::geom::polylines;
use super::panel::{draw_panel, regime_bands_x, PanelFrame};
use super::style::{regime_colour, regime_label, Sty, DATA, GREY, INK, NOW};
use super::text::{draw_titles, fit_size, short_number, text_size};
use super::{render_png, render_rgb, render_svg};
use crate::camera::Regime;
use crate::output::gif::Palette;
use crate::output::png::{srgb8, OUTLINE};
use crate::pipeline::describe::{sig, BandWords, Scene};
use crate::pipeline::render::FrameImage;
use plotters::style::FontStyle;

/// Camera pixels across a zoomed view (odd: the centre pixel in the middle).
pub const ZOOM_PIXELS: u32 = 9;
/// Screen pixels per camera pixel in the animation's zoomed view.
pub const FRAME_SUB: u32 = 40;
/// Screen pixels per camera pixel in the slide's thumbnails.
pub const THUMB_SUB: u32 = 24;
/// Animation frame size.
pub const FRAME_W: u32 = 1280;
/// Animation frame size.
pub const FRAME_H: u32 = 720;
/// Slide size.
const SLIDE: (u32, u32) = (1600, 1000);
/// The camera's pixel grid over a zoomed view.
const GRID_LINE: [u8; 3] = [0x80, 0x80, 0x80];
/// The frame around a zoomed view (a white view on a white page).
const VIEW_FRAME: [u8; 3] = [0x40, 0x40, 0x40];

/// The centre pixel's curve as the figures draw it.
pub struct DemoCurve {
    /// Distance over body radius per point.
    pub d_over_r: Vec<f64>,
    /// Centre-pixel value per point [W m⁻² sr⁻¹].
    pub value: Vec<f64>,
    /// d/R where the plateau ends.
    pub plateau_end: f64,
    /// d/R where the falloff starts.
    pub falloff_start: f64,
    /// The radiance drawn white [W m⁻² sr⁻¹].
    pub white: f64,
    /// The centre pixel's value in the first frame.
    pub first: f64,
    /// What the curve does over each regime's stretch (the bands' words).
    pub bands: Vec<BandWords>,
    /// What the whole disk delivers at the last frame (the scene's headline number).
    pub whole_disk: Option<WholeDisk>,
}

/// What the whole disk delivers at the camera in one frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WholeDisk {
    /// Camera distance from the body's centre \[m\].
    pub distance_m: f64,
    /// Irradiance from the whole body at the camera \[W m⁻²\].
    pub irradiance_w_m2: f64,
    /// The same in lux, with photometry.
    pub illuminance_lux: Option<f64>,
}

impl WholeDisk {
    /// The headline in words: "at the last frame, d = 3.844×10⁵ km from the centre, the whole
    /// disk gives 0.327 lx (0.00335 W m⁻²)".
    pub fn words(&self) -> String {
        let e = format!("{} W m⁻²", sig(self.irradiance_w_m2, 3));
        let what = match self.illuminance_lux {
            Some(lx) => format!("{} lx ({e})", sig(lx, 3)),
            None => e,
        };
        format!(
            "at the last frame, d = {} km from the centre, the whole disk gives {what}",
            sig(self.distance_m / 1e3, 4)
        )
    }
}

impl DemoCurve {
    /// The words for `r`'s stretch of the curve, when the frames reach it.
    pub fn band(&self, r: Regime) -> Option<&BandWords> {
        self.bands.iter().find(|b| b.regime == r)
    }
}

/// One zoomed view: its distance, its sub-pixel image and what the 9×9 pixels record.
pub struct ZoomView {
    /// Distance to the body's centre \[m\].
    pub distance_m: f64,
    /// Distance over body radius.
    pub d_over_r: f64,
    /// Time of the trajectory at this distance, when known \[s\].
    pub time_s: Option<f64>,
    /// The 9×9-pixel neighbourhood at `sub` screen pixels per camera pixel.
    pub zoom: FrameImage,
    /// What the 9×9 camera pixels record.
    pub recorded: FrameImage,
    /// The centre pixel's value [W m⁻² sr⁻¹].
    pub centre: f64,
    /// The centre pixel's regime.
    pub regime: Regime,
    /// What the picture shows.
    pub scene: Scene,
    /// What the whole disk delivers at this distance (it falls as 1/d² while a plateau
    /// pixel stays constant).
    pub whole_disk: Option<WholeDisk>,
}

impl ZoomView {
    /// The caption under a view: what the picture shows, and what the curve does in its regime.
    pub fn caption(&self, c: &DemoCurve) -> (String, String) {
        let curve = c
            .band(self.regime)
            .map_or_else(|| regime_label(self.regime).to_string(), BandWords::legend);
        (self.scene.words(), curve)
    }
}

/// The slide's and the frames' title and subtitle.
pub type Titles = (String, String);

/// The slide as PNG bytes.
pub fn figure8_png(titles: &Titles, c: &DemoCurve, views: &[ZoomView]) -> Result<Vec<u8>> {
    render_png(SLIDE.0, SLIDE.1, |root, st| {
        draw_figure8(root, titles, c, views, st, true).map(|_| ())
    })
}

/// The slide as an SVG document; the zoomed views are embedded as PNG pictures (one element
/// each, not one rectangle per run of pixels), so the document stays small.
pub fn figure8_svg(titles: &Titles, c: &DemoCurve, views: &[ZoomView]) -> Result<String> {
    let mut at = Vec::new();
    let svg = render_svg(SLIDE.0, SLIDE.1, |root, st| {
        at = draw_figure8(root, titles, c, views, st, false)?;
        Ok(())
    })?;
    let mut pictures = String::new();
    for ((x, y), v) in at.iter().zip(views) {
        let img = zoom_rgb(v, THUMB_SUB, c.white);
        let mut png = std::io::Cursor::new(Vec::new());
        img.write_to(&mut png, image::ImageFormat::Png)?;
        pictures.push_str(&format!(
            "<image x=\"{x}\" y=\"{y}\" width=\"{w}\" height=\"{h}\" style=\"image-rendering:pixelated\" href=\"data:image/png;base64,{}\"/>\n",
            super::base64(&png.into_inner()),
            w = img.width(),
            h = img.height(),
        ));
    }
    let end = svg
        .rfind("</svg>")
        .ok_or_else(|| anyhow!("SVG without an end tag"))?;
    Ok(format!("{}{pictures}{}", &svg[..end], &svg[end..]))
}

/// One animation frame as `FRAME_W × FRAME_H` RGB bytes.
pub fn animation_frame(titles: &Titles, c: &DemoCurve, v: &ZoomView) -> Result<Vec<u8>> {
    render_rgb(FRAME_W, FRAME_H, |root, st| {
        draw_animation_frame(root, titles, c, v, st)
    })
}

/// The animation's global palette: the figure colours over white (and their anti-aliased
/// blends), the dark colours and the grid lines over each regime band.
pub fn animation_palette() -> Palette {
    let rgb = |c: RGBColor| [c.0, c.1, c.2];
    let mix = |a: [u8; 3], w: [u8; 3], t: f64| {
        let m = |a: u8, w: u8| (a as f64 * t + w as f64 * (1.0 - t)).round() as u8;
        [m(a[0], w[0]), m(a[1], w[1]), m(a[2], w[2])]
    };
    let bands =
        [Regime::Plateau, Regime::Transition, Regime::Falloff].map(|r| rgb(regime_colour(r)));
    let mut accents = vec![rgb(DATA), rgb(NOW)];
    accents.extend(bands);
    accents.extend([rgb(GREY), OUTLINE]);
    let mut colours = Vec::new();
    for c in accents {
        for t in [1.0, 0.75, 0.5, 0.25] {
            colours.push(mix(c, [255; 3], t));
        }
    }
    for b in bands {
        for c in [DATA, NOW, INK] {
            for t in [0.75, 0.5, 0.25] {
                colours.push(mix(rgb(c), b, t));
            }
        }
        // the mesh's bold and light grid lines
        for t in [GRID_BOLD, GRID_LIGHT] {
            colours.push(mix([0; 3], b, t));
        }
    }
    Palette::new(&colours)
}

/// Text with its top-left corner at `pos`.
fn text<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    s: &str,
    pos: (i32, i32),
    size: f64,
    colour: RGBColor,
    st: &Sty,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    root.draw_text(s, &st.font_c(size, colour), pos)?;
    Ok(())
}

/// An 8-bit RGB picture of a zoomed view: sub-pixels by one exposure, the camera's pixel
/// grid over them, the centre pixel outlined.
fn zoom_rgb(view: &ZoomView, sub: u32, white: f64) -> image::RgbImage {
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
    for t in 0..n {
        for (x, y) in [(t, 0), (t, n - 1), (0, t), (n - 1, t)] {
            img.put_pixel(x, y, image::Rgb(VIEW_FRAME));
        }
    }
    img
}

/// What the 9×9 camera pixels record, `block` screen pixels each, centre outlined.
fn recorded_rgb(view: &ZoomView, block: u32, white: f64) -> image::RgbImage {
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

/// What the demo's curve panel marks: the curve drawn up to `upto` (all of it if None),
/// numbered markers at `(d/R, value)`, and the current frame.
struct Marks<'m> {
    upto: Option<f64>,
    markers: &'m [(f64, f64)],
    current: Option<(f64, f64)>,
}

/// The curve panel: log-log centre-pixel value against d/R with the toolkit's axes and regime
/// bands, and what `marks` asks for.
fn draw_demo_curve<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    area: &DrawingArea<DB, Shift>,
    c: &DemoCurve,
    marks: Marks,
    st: &Sty,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let (d_lo, d_hi) = c
        .d_over_r
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(lo, hi), &d| {
            (lo.min(d), hi.max(d))
        });
    let (v_lo, v_hi) = c
        .value
        .iter()
        .filter(|v| **v > 0.0)
        .fold((f64::INFINITY, 0.0f64), |(lo, hi), &v| {
            (lo.min(v), hi.max(v))
        });
    let xr = match (lg(d_lo / 1.3), lg(d_hi * 1.3)) {
        (Some(a), Some(b)) if b > a => (a, b),
        _ => (0.0, 1.0),
    };
    // headroom above the curve for the bands' two lines of words
    let yr = match (lg(v_lo.min(c.white) / 3.0), lg(v_hi.max(c.white) * 40.0)) {
        (Some(a), Some(b)) if b > a => (a, b),
        _ => (0.0, 1.0),
    };
    let frame = PanelFrame {
        caption: None,
        x_label: "distance from the Moon's centre  d / R".into(),
        y_label: "centre pixel [W m⁻² sr⁻¹]".into(),
        xr,
        yr,
        bands: regime_bands_x(xr, lg(c.plateau_end), lg(c.falloff_start)),
        vlines: Vec::new(),
        secondary: None,
    };
    draw_panel(root, area, &frame, st, |chart, rect| {
        draw_demo_curve_body(root, chart, &frame, c, &marks, rect, st)
    })
}

/// What goes inside the demo's curve panel: regime names, the curve, markers, the current frame.
fn draw_demo_curve_body<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    chart: &mut LogChart<DB>,
    frame: &PanelFrame,
    c: &DemoCurve,
    marks: &Marks,
    rect: (f64, f64, f64, f64),
    st: &Sty,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    // along the top of each band: its geometry, and what the curve does there (two lines,
    // drawn only where the band is wide enough for them)
    let name_style = st
        .font_c(st.tick, GREY)
        .pos(Pos::new(HPos::Center, VPos::Top));
    for (a, b, r) in &frame.bands {
        let lines = c.band(*r).map_or_else(
            || [regime_label(*r).to_string(), String::new()],
            |w| w.label(),
        );
        let left = chart.backend_coord(&(*a, rect.3));
        let right = chart.backend_coord(&(*b, rect.3));
        let room = (right.0 - left.0) as f64 - f64::from(st.pad);
        let fits = lines.iter().all(|l| {
            text_size(root, l, &st.font(st.tick)).is_ok_and(|(w, _)| f64::from(w) <= room)
        });
        if fits {
            let x = (left.0 + right.0) / 2;
            for (k, l) in lines.iter().enumerate() {
                let y = left.1 + st.pad / 2 + k as i32 * (st.tick * 1.2) as i32;
                root.draw_text(l, &name_style, (x, y))?;
            }
        }
    }
    let pts = c
        .d_over_r
        .iter()
        .zip(&c.value)
        .filter(|(d, _)| marks.upto.is_none_or(|u| **d <= u))
        .map(|(d, v)| lg(*d).zip(lg(*v)));
    for line in polylines(pts, rect) {
        chart.draw_series(std::iter::once(PathElement::new(
            line,
            DATA.stroke_width(st.line),
        )))?;
    }
    let r = (st.tick * 0.55) as i32;
    let number = st.font_c(st.tick, INK);
    for (k, &(d, v)) in marks.markers.iter().enumerate() {
        if let Some(q) = lg(d).zip(lg(v)) {
            let at = chart.backend_coord(&q);
            root.draw(&Circle::new(at, r, INK.filled()))?;
            // numbers alternately above and below the curve: close markers stay readable
            let (dy, vpos) = if k % 2 == 0 {
                (-(r + st.pad / 2), VPos::Bottom)
            } else {
                (r + st.pad / 2, VPos::Top)
            };
            root.draw_text(
                &format!("{}", k + 1),
                &number.pos(Pos::new(HPos::Center, vpos)),
                (at.0, at.1 + dy),
            )?;
        }
    }
    if let Some(q) = marks.current.and_then(|(d, v)| lg(d).zip(lg(v))) {
        let at = chart.backend_coord(&q);
        root.draw(&Circle::new(at, (st.tick * 0.5) as i32, NOW.filled()))?;
    }
    Ok(())
}

/// Draws the slide; the zoomed views only when `pictures` (the SVG embeds them itself).
/// Returns the top-left corners of the views.
fn draw_figure8<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    (title, subtitle): &Titles,
    c: &DemoCurve,
    views: &[ZoomView],
    st: &Sty,
    pictures: bool,
) -> Result<Vec<(i32, i32)>>
where
    DB::ErrorType: 'static,
{
    let mut top = draw_titles(root, title, subtitle, st)?;
    // the scene's headline number, under the titles
    if let Some(w) = &c.whole_disk {
        let line = w.words();
        let avail = SLIDE.0 as i32 - 2 * st.pad;
        let size = fit_size(root, &line, st.subtitle, FontStyle::Normal, avail)?;
        let f = st.font_c(size, INK).pos(Pos::new(HPos::Center, VPos::Top));
        root.draw_text(&line, &f, (SLIDE.0 as i32 / 2, top))?;
        top += (st.subtitle * 1.2) as i32;
    }
    let side = (ZOOM_PIXELS * THUMB_SUB) as i32;
    let margin = 40;
    let gap = (SLIDE.0 as i32 - 2 * margin - 6 * side) / 5;
    let y = top + 36;
    let mut at = Vec::new();
    for (k, v) in views.iter().enumerate() {
        let x = margin + k as i32 * (side + gap);
        if pictures {
            blit(root, &zoom_rgb(v, THUMB_SUB, c.white), x, y)?;
        }
        at.push((x, y));
        text(root, &format!("{}", k + 1), (x, y - 34), 28.0, INK, st)?;
        let head = c.band(v.regime).map_or_else(
            || regime_label(v.regime).to_string(),
            |b| b.label()[0].clone(),
        );
        text(root, &head, (x + 30, y - 28), 20.0, GREY, st)?;
        let words = v.scene.words();
        let mut lines = vec![
            (format!("d/R = {}", short_number(v.d_over_r)), 20.0, INK),
            (format!("pixel: {} W m⁻² sr⁻¹", sig(v.centre, 4)), 20.0, INK),
        ];
        lines.extend(words.split("; ").map(|w| (w.to_string(), 18.0, GREY)));
        if let Some(w) = &v.whole_disk {
            let what = match w.illuminance_lux {
                Some(lx) => format!("whole disk: {} lx", sig(lx, 3)),
                None => format!("whole disk: {} W m⁻²", sig(w.irradiance_w_m2, 3)),
            };
            lines.insert(2, (what, 18.0, INK));
        }
        for (l, (s, size, colour)) in lines.iter().enumerate() {
            text(
                root,
                s,
                (x, y + side + 10 + 25 * l as i32),
                *size,
                *colour,
                st,
            )?;
        }
    }
    let curve_top = y + side + 10 + 25 * 5 + 8;
    let area = root.margin(curve_top, 10, 20, 20);
    let markers: Vec<(f64, f64)> = views.iter().map(|v| (v.d_over_r, v.centre)).collect();
    let marks = Marks {
        upto: None,
        markers: &markers,
        current: None,
    };
    draw_demo_curve(root, &area, c, marks, st)?;
    Ok(at)
}

fn draw_animation_frame<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    (title, subtitle): &Titles,
    c: &DemoCurve,
    v: &ZoomView,
    st: &Sty,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let top = draw_titles(root, title, subtitle, st)?;
    let side = (ZOOM_PIXELS * FRAME_SUB) as i32;
    let (caption_y, y0) = (top + 6, top + 38);
    let size = 22.0;
    text(
        root,
        "camera view, 9×9 pixels",
        (20, caption_y),
        size,
        INK,
        st,
    )?;
    blit(root, &zoom_rgb(v, FRAME_SUB, c.white), 20, y0)?;
    let block = 18u32;
    let rx = 20 + side + 24;
    text(root, "what they record", (rx, caption_y), size, INK, st)?;
    blit(root, &recorded_rgb(v, block, c.white), rx, y0)?;
    let mut y = y0 + (ZOOM_PIXELS * block) as i32 + 14;
    let lines = [
        format!("d = {} m", short_number(v.distance_m)),
        format!("d/R = {}", short_number(v.d_over_r)),
        v.time_s
            .map_or(String::new(), |t| format!("t = {} s", short_number(t))),
        "centre pixel:".to_string(),
        format!("{} W m⁻² sr⁻¹", sig(v.centre, 4)),
        format!("{} × frame 1", sig(v.centre / c.first, 3)),
    ];
    for s in lines {
        text(root, &s, (rx, y), size, INK, st)?;
        y += 29;
    }
    // under the views: what the picture shows, and what the curve does in this regime
    let (seen, curve) = v.caption(c);
    let mut cy = y0 + side + 16;
    root.draw(&Rectangle::new(
        [(14, cy - 4), (rx + 230, cy + 30)],
        regime_colour(v.regime).filled(),
    ))?;
    text(root, &curve, (20, cy), size, INK, st)?;
    cy += 40;
    text(root, &seen, (20, cy), size, INK, st)?;
    let cx = rx + 250;
    let area = root.margin(y0 - 8, 10, cx, 10);
    let marks = Marks {
        upto: Some(v.d_over_r),
        markers: &[],
        current: Some((v.d_over_r, v.centre)),
    };
    draw_demo_curve(root, &area, c, marks, st)
}
