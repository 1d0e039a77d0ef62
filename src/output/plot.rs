//! Lecture-slide figures for the pixel-radiance simulation.
//!
//! Two figures are drawn, each as PNG bytes or as an SVG string from one
//! shared, backend-generic drawing routine:
//!
//! * the **curve figure** ([`curve_png`], [`curve_svg`]): the centre-pixel
//!   radiance on log-log axes, (a) against the distance to the body's centre
//!   in body radii `d / R` and (b) against time. Both panels shade the three
//!   regimes (plateau, transition, falloff) as light background bands, mark
//!   the regime boundaries with dashed vertical lines, draw a `∝ d⁻²` guide
//!   through the falloff part (anchored on the last frame), the simulated
//!   frames as a line with markers (at most about 90 markers per panel; the
//!   line goes through every frame) and, when given, the closed-form curve as
//!   a thin dashed line. An optional secondary y axis (for instance
//!   luminance) is drawn on the right of panel (a). Landscape figures put the
//!   panels side by side, portrait ones stack them.
//! * the **convergence figure** ([`convergence_png`], [`convergence_svg`]):
//!   one log-log panel per regime of relative error against wall time per
//!   frame, one coloured line with markers per method and optional dashed
//!   guide lines `relative error ∝ time^s`. Relative errors of exactly 0 are
//!   drawn at 1e-17 on a dashed "error = 0" line.
//!
//! Figures smaller than 240 x 180 px are refused with an error; degenerate
//! data (no frames, one frame, constant values, `t = 0`) still renders.
//!
//! All text uses DejaVu Sans embedded from the `dejavu` crate, registered
//! once with plotters' `ab_glyph` font table: no system fonts are needed.
//! Log axes are drawn in `log10` space with decade tick labels such as
//! `10⁻³⁰`, so 30 and more decades stay readable; non-positive and
//! non-finite values are skipped on log axes instead of failing.

use std::io::Cursor;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Once;

use anyhow::{anyhow, bail, Result};
use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint, Ranged};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters::style::FontStyle;

/// Font family name under which DejaVu Sans is registered.
const FONT: &str = "DejaVu Sans";

static FONT_ONCE: Once = Once::new();
static FONT_OK: AtomicBool = AtomicBool::new(false);

/// Registers the embedded DejaVu Sans faces once per process.
pub(crate) fn ensure_font() -> Result<()> {
    FONT_ONCE.call_once(|| {
        let ok = plotters::style::register_font(FONT, FontStyle::Normal, dejavu::sans::regular())
            .is_ok()
            && plotters::style::register_font(FONT, FontStyle::Bold, dejavu::sans::bold()).is_ok()
            && plotters::style::register_font(FONT, FontStyle::Italic, dejavu::sans::oblique())
                .is_ok()
            && plotters::style::register_font(FONT, FontStyle::Oblique, dejavu::sans::oblique())
                .is_ok();
        FONT_OK.store(ok, Ordering::SeqCst);
    });
    if FONT_OK.load(Ordering::SeqCst) {
        Ok(())
    } else {
        Err(anyhow!("could not register the embedded DejaVu Sans font"))
    }
}

// ---------------------------------------------------------------------------
// Public API
// ---------------------------------------------------------------------------

/// Regime of one frame, as far as the figures are concerned.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum RegimeTag {
    /// The body's disk covers the whole pixel.
    Plateau,
    /// The limb crosses the pixel.
    Transition,
    /// The whole sphere is inside the pixel: radiance falls as d⁻².
    Falloff,
}

impl RegimeTag {
    /// Name used in legends.
    pub fn label(self) -> &'static str {
        match self {
            RegimeTag::Plateau => "plateau",
            RegimeTag::Transition => "transition",
            RegimeTag::Falloff => "falloff",
        }
    }

    fn band_colour(self) -> RGBColor {
        match self {
            RegimeTag::Plateau => RGBColor(0xD4, 0xE5, 0xF7),
            RegimeTag::Transition => RGBColor(0xFD, 0xE8, 0xB4),
            RegimeTag::Falloff => RGBColor(0xD9, 0xEF, 0xD3),
        }
    }
}

/// Everything the curve figure shows. Slices are per frame; if their lengths
/// differ, the shortest of `distance_m`, `time_s`, `value` and `regime` wins
/// (`exact` is used where it has a value).
#[derive(Debug, Clone)]
pub struct CurvePlot<'a> {
    /// Figure title, e.g. "lecture: uniform Moon, irradiance weighting".
    pub title: String,
    /// Second title line, e.g. "f = 50 mm, pitch = 10 µm, R = 1737.4 km".
    pub subtitle: String,
    /// Camera distance to the body's centre per frame [m].
    pub distance_m: &'a [f64],
    /// Time per frame [s]; `t <= 0` is skipped on the log time axis.
    pub time_s: &'a [f64],
    /// Pixel radiance per frame [W m⁻² sr⁻¹]; non-positive values are skipped.
    pub value: &'a [f64],
    /// Optional closed-form values per frame.
    pub exact: Option<&'a [f64]>,
    /// Regime per frame.
    pub regime: &'a [RegimeTag],
    /// Body radius [m].
    pub radius_m: f64,
    /// Distance where the disk stops covering the pixel [m].
    pub plateau_end_distance_m: f64,
    /// Distance where the sphere is wholly inside the pixel [m].
    pub falloff_start_distance_m: f64,
    /// Label of the y axis.
    pub value_label: String,
    /// Optional right-hand axis of panel (a): `(label, factor)` with
    /// `secondary = value * factor`.
    pub secondary: Option<(String, f64)>,
}

/// One method's convergence measurements.
#[derive(Debug, Clone, Default)]
pub struct ConvergenceSeries {
    /// Method name shown in the legend.
    pub method: String,
    /// Wall time per frame [s].
    pub wall_s: Vec<f64>,
    /// Relative error; exact zeros are drawn at 1e-17 on the "error = 0" line,
    /// negative and non-finite values are skipped.
    pub rel_error: Vec<f64>,
    /// Optional guide slope `s` of `relative error ∝ time^s`.
    pub guide_slope: Option<f64>,
}

/// One panel (regime) of the convergence figure.
#[derive(Debug, Clone, Default)]
pub struct ConvergencePanel {
    /// Regime name, used as the panel caption ("plateau", ...).
    pub regime: String,
    /// The methods measured in this regime.
    pub series: Vec<ConvergenceSeries>,
}

/// Renders the curve figure as PNG bytes.
pub fn curve_png(p: &CurvePlot, width: u32, height: u32) -> Result<Vec<u8>> {
    render_png(width, height, |root, st| draw_curve(root, p, st))
}

/// Renders the curve figure as an SVG document.
pub fn curve_svg(p: &CurvePlot, width: u32, height: u32) -> Result<String> {
    render_svg(width, height, |root, st| draw_curve(root, p, st))
}

/// Renders the convergence figure as PNG bytes.
pub fn convergence_png(
    title: &str,
    panels: &[ConvergencePanel],
    width: u32,
    height: u32,
) -> Result<Vec<u8>> {
    render_png(width, height, |root, st| {
        draw_convergence(root, title, panels, st)
    })
}

/// Renders the convergence figure as an SVG document.
pub fn convergence_svg(
    title: &str,
    panels: &[ConvergencePanel],
    width: u32,
    height: u32,
) -> Result<String> {
    render_svg(width, height, |root, st| {
        draw_convergence(root, title, panels, st)
    })
}

// ---------------------------------------------------------------------------
// Backends
// ---------------------------------------------------------------------------

const MIN_SIZE: (u32, u32) = (240, 180);
const MAX_SIDE: u32 = 16_384;

fn check_size(width: u32, height: u32) -> Result<()> {
    if width < MIN_SIZE.0 || height < MIN_SIZE.1 {
        bail!(
            "figure size {width}x{height} is too small (minimum {}x{})",
            MIN_SIZE.0,
            MIN_SIZE.1
        );
    }
    if width > MAX_SIDE || height > MAX_SIDE {
        bail!("figure size {width}x{height} is too large (maximum side {MAX_SIDE})");
    }
    Ok(())
}

fn render_png<F>(width: u32, height: u32, draw: F) -> Result<Vec<u8>>
where
    F: for<'b> FnOnce(&DrawingArea<BitMapBackend<'b>, Shift>, &Sty) -> Result<()>,
{
    check_size(width, height)?;
    ensure_font()?;
    let st = Sty::new(width, height);
    let mut buf = vec![255u8; width as usize * height as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (width, height)).into_drawing_area();
        root.fill(&WHITE)?;
        draw(&root, &st)?;
        root.present()?;
    }
    let img = image::RgbImage::from_raw(width, height, buf)
        .ok_or_else(|| anyhow!("bitmap buffer has the wrong size"))?;
    let mut out = Cursor::new(Vec::new());
    img.write_to(&mut out, image::ImageFormat::Png)?;
    Ok(out.into_inner())
}

fn render_svg<F>(width: u32, height: u32, draw: F) -> Result<String>
where
    F: for<'b> FnOnce(&DrawingArea<SVGBackend<'b>, Shift>, &Sty) -> Result<()>,
{
    check_size(width, height)?;
    ensure_font()?;
    let st = Sty::new(width, height);
    let mut out = String::new();
    {
        let root = SVGBackend::with_string(&mut out, (width, height)).into_drawing_area();
        root.fill(&WHITE)?;
        draw(&root, &st)?;
        root.present()?;
    }
    Ok(out)
}

// ---------------------------------------------------------------------------
// Style
// ---------------------------------------------------------------------------

/// Sizes scaled to the figure (reference: 1600 x 1000 px).
struct Sty {
    title: f64,
    subtitle: f64,
    axis: f64,
    tick: f64,
    legend: f64,
    note: f64,
    caption: f64,
    line: u32,
    thin: u32,
    marker: i32,
    pad: i32,
}

impl Sty {
    fn new(width: u32, height: u32) -> Self {
        let s = (f64::from(width) / 1600.0)
            .min(f64::from(height) / 1000.0)
            .clamp(0.2, 8.0);
        let px = |v: f64, min: f64| (v * s).max(min).round();
        Sty {
            title: px(44.0, 14.0),
            subtitle: px(30.0, 11.0),
            axis: px(30.0, 11.0),
            tick: px(28.0, 10.0),
            legend: px(28.0, 10.0),
            note: px(26.0, 10.0),
            caption: px(32.0, 11.0),
            line: px(3.0, 1.0) as u32,
            thin: px(2.0, 1.0) as u32,
            marker: px(5.0, 2.0) as i32,
            pad: px(16.0, 4.0) as i32,
        }
    }

    fn font(&self, size: f64) -> TextStyle<'static> {
        TextStyle::from((FONT, size).into_font())
    }

    fn font_c(&self, size: f64, colour: RGBColor) -> TextStyle<'static> {
        let f = TextStyle::from((FONT, size).into_font());
        TextStyle {
            color: colour.to_backend_color(),
            ..f
        }
    }
}

const INK: RGBColor = RGBColor(0x1A, 0x1A, 0x1A);
const GREY: RGBColor = RGBColor(0x55, 0x55, 0x55);
const DATA: RGBColor = RGBColor(0x1B, 0x3A, 0x6B);
const EXACT: RGBColor = RGBColor(0xE0, 0x4A, 0x1F);
const GUIDE: RGBColor = RGBColor(0x8E, 0x44, 0xAD);

/// Distinct colours for the convergence methods.
const PALETTE: [RGBColor; 10] = [
    RGBColor(0x1F, 0x77, 0xB4),
    RGBColor(0xD6, 0x27, 0x28),
    RGBColor(0x2C, 0xA0, 0x2C),
    RGBColor(0xFF, 0x7F, 0x0E),
    RGBColor(0x94, 0x67, 0xBD),
    RGBColor(0x8C, 0x56, 0x4B),
    RGBColor(0xE3, 0x77, 0xC2),
    RGBColor(0x17, 0xBE, 0xCF),
    RGBColor(0x7F, 0x7F, 0x7F),
    RGBColor(0xBC, 0xBD, 0x22),
];

// ---------------------------------------------------------------------------
// Log-axis helpers
// ---------------------------------------------------------------------------

type LogChart<'a, DB> = ChartContext<'a, DB, Cartesian2d<LogAxis, LogAxis>>;

/// A linear axis over log10 values with our own decade key points.
struct LogAxis {
    lo: f64,
    hi: f64,
    major: Vec<f64>,
    minor: Vec<f64>,
    decades: bool,
}

impl Ranged for LogAxis {
    type FormatOption = DefaultFormatting;
    type ValueType = f64;

    fn map(&self, v: &f64, limit: (i32, i32)) -> i32 {
        let span = self.hi - self.lo;
        if span.abs() < f64::EPSILON {
            return (limit.0 + limit.1) / 2;
        }
        let f = (v - self.lo) / span;
        let px = f64::from(limit.0) + f * f64::from(limit.1 - limit.0);
        px.clamp(-1e7, 1e7).round() as i32
    }

    fn key_points<H: KeyPointHint>(&self, hint: H) -> Vec<f64> {
        if hint.weight().allow_light_points() {
            self.minor.clone()
        } else {
            self.major.clone()
        }
    }

    fn range(&self) -> std::ops::Range<f64> {
        self.lo..self.hi
    }
}

fn lg(v: f64) -> Option<f64> {
    if v.is_finite() && v > 0.0 {
        let l = v.log10();
        l.is_finite().then_some(l)
    } else {
        None
    }
}

/// Axis range in log10 space covering `vals`, padded, at least `min_span` wide.
fn log_range(vals: impl IntoIterator<Item = f64>, pad: f64, min_span: f64) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in vals {
        if v.is_finite() {
            lo = lo.min(v);
            hi = hi.max(v);
        }
    }
    if !lo.is_finite() || !hi.is_finite() {
        return (0.0, 1.0);
    }
    let span = hi - lo;
    if span < min_span {
        let c = 0.5 * (lo + hi);
        (c - 0.5 * min_span, c + 0.5 * min_span)
    } else {
        (lo - pad * span, hi + pad * span)
    }
}

/// Tick positions in log10 space.
struct Ticks {
    /// Labelled positions.
    major: Vec<f64>,
    /// Grid-only positions.
    minor: Vec<f64>,
    /// True when the labels are whole decades (`10ⁿ`), false for 1-2-5
    /// mantissas (plain numbers).
    decades: bool,
}

/// Decade ticks when at least three decades are in range, else 1-2-5 (or
/// 1..9) mantissas; never more than `max_labels` labels when avoidable.
fn log_ticks(lo: f64, hi: f64, max_labels: usize) -> Ticks {
    const EPS: f64 = 1e-9;
    let max_labels = max_labels.max(2);
    let first = (lo - EPS).ceil() as i64;
    let last = (hi + EPS).floor() as i64;
    let n = last - first + 1;
    let inside = |l: f64| l >= lo - EPS && l <= hi + EPS;
    let pick = |ms: &[u32]| -> Vec<f64> {
        let mut v = Vec::new();
        for e in (lo.floor() as i64 - 1)..=(hi.ceil() as i64) {
            for &m in ms {
                let l = e as f64 + f64::from(m).log10();
                if inside(l) {
                    v.push(l);
                }
            }
        }
        v
    };
    let not_in = |v: Vec<f64>, major: &[f64]| -> Vec<f64> {
        v.into_iter()
            .filter(|l| !major.iter().any(|m| (m - l).abs() < EPS))
            .collect()
    };
    if n < 3 || hi - lo < 2.0 {
        let coarse = pick(&[1, 2, 5]);
        if coarse.len() <= max_labels || n < 2 {
            let major = if coarse.len() >= 3 {
                coarse
            } else {
                pick(&[1, 2, 3, 4, 5, 6, 7, 8, 9])
            };
            let minor = not_in(pick(&[1, 2, 3, 4, 5, 6, 7, 8, 9]), &major);
            return Ticks {
                major,
                minor,
                decades: false,
            };
        }
    }
    let max_labels = max_labels as i64;
    let step = [1i64, 2, 3, 5, 10, 20, 25, 50, 100, 200, 500]
        .into_iter()
        .find(|s| (n + s - 1) / s <= max_labels)
        .unwrap_or(1000);
    let mut major: Vec<f64> = (first..=last)
        .filter(|e| e.rem_euclid(step) == 0)
        .map(|e| e as f64)
        .collect();
    if major.len() < 2 {
        major = (first..=last)
            .step_by(step as usize)
            .map(|e| e as f64)
            .collect();
    }
    let minor = if step == 1 && hi - lo <= 14.0 {
        not_in(pick(&[2, 3, 4, 5, 6, 7, 8, 9]), &major)
    } else {
        not_in((first..=last).map(|e| e as f64).collect(), &major)
    };
    Ticks {
        major,
        minor,
        decades: true,
    }
}

/// An integer in Unicode superscript digits (10⁻³⁰ axis labels).
pub(crate) fn superscript(n: i64) -> String {
    n.to_string()
        .chars()
        .map(|c| match c {
            '-' => '⁻',
            '0' => '⁰',
            '1' => '¹',
            '2' => '²',
            '3' => '³',
            '4' => '⁴',
            '5' => '⁵',
            '6' => '⁶',
            '7' => '⁷',
            '8' => '⁸',
            '9' => '⁹',
            other => other,
        })
        .collect()
}

/// Tick label for a position in log10 space: `10ⁿ` in decade mode, else a
/// plain number (or `m×10ⁿ` for very large or small magnitudes).
fn log_tick_label(l: f64, decades: bool) -> String {
    let r = l.round();
    let e = (l + 1e-9).floor();
    let ei = e as i64;
    if (l - r).abs() < 1e-6 && (decades || !(-3..=4).contains(&ei)) {
        return format!("10{}", superscript(r as i64));
    }
    let m = (10f64.powf(l - e) * 10.0).round() / 10.0;
    if (-3..=4).contains(&ei) {
        trim_num(m * 10f64.powi(ei as i32), (1 - ei).max(0) as usize)
    } else {
        format!("{}×10{}", trim_num(m, 1), superscript(ei))
    }
}

/// The major tick labels of a log10 range `r` with at most `max_labels` labels.
fn log_tick_labels(r: (f64, f64), max_labels: usize) -> Vec<String> {
    let t = log_ticks(r.0, r.1, max_labels);
    t.major
        .iter()
        .map(|l| log_tick_label(*l, t.decades))
        .collect()
}

fn trim_num(v: f64, decimals: usize) -> String {
    let s = format!("{v:.decimals$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// A short human number with 3-4 significant digits (annotations).
fn human(v: f64) -> String {
    if !v.is_finite() {
        return format!("{v}");
    }
    let a = v.abs();
    if a == 0.0 {
        "0".to_string()
    } else if (1e-2..1e5).contains(&a) {
        let dec = (3 - a.log10().floor() as i64).clamp(0, 4) as usize;
        trim_num(v, dec)
    } else {
        let e = a.log10().floor();
        let m = v / 10f64.powf(e);
        format!("{}×10{}", trim_num(m, 2), superscript(e as i64))
    }
}

/// Slope as a small fraction when it is one ("−1/2"), else a decimal.
fn slope_label(s: f64) -> String {
    let sign = if s < 0.0 { "−" } else { "" };
    let a = s.abs();
    for den in 1..=8u32 {
        let num = a * f64::from(den);
        if (num - num.round()).abs() < 1e-6 {
            let num = num.round() as i64;
            return if den == 1 {
                format!("slope {sign}{num}")
            } else {
                format!("slope {sign}{num}/{den}")
            };
        }
    }
    format!("slope {sign}{}", trim_num(a, 2))
}

fn with_keys(lo: f64, hi: f64, max_labels: usize) -> LogAxis {
    let t = log_ticks(lo, hi, max_labels);
    LogAxis {
        lo,
        hi,
        major: t.major,
        minor: t.minor,
        decades: t.decades,
    }
}

/// Clips the segment a-b to the rectangle (Liang-Barsky); None when outside.
fn clip_segment(
    a: (f64, f64),
    b: (f64, f64),
    (x0, x1, y0, y1): (f64, f64, f64, f64),
) -> Option<((f64, f64), (f64, f64))> {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (p, q) in [
        (-dx, a.0 - x0),
        (dx, x1 - a.0),
        (-dy, a.1 - y0),
        (dy, y1 - a.1),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let r = q / p;
            if p < 0.0 {
                t0 = t0.max(r);
            } else {
                t1 = t1.min(r);
            }
            if t0 > t1 {
                return None;
            }
        }
    }
    Some((
        (a.0 + t0 * dx, a.1 + t0 * dy),
        (a.0 + t1 * dx, a.1 + t1 * dy),
    ))
}

/// Splits a sequence of optional points into visible polylines clipped to `rect`.
fn polylines(
    pts: impl IntoIterator<Item = Option<(f64, f64)>>,
    rect: (f64, f64, f64, f64),
) -> Vec<Vec<(f64, f64)>> {
    let mut out: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut cur: Vec<(f64, f64)> = Vec::new();
    let mut prev: Option<(f64, f64)> = None;
    let flush = |cur: &mut Vec<(f64, f64)>, out: &mut Vec<Vec<(f64, f64)>>| {
        if !cur.is_empty() {
            out.push(std::mem::take(cur));
        }
    };
    for p in pts {
        match (prev, p) {
            (Some(a), Some(b)) => match clip_segment(a, b, rect) {
                Some((ca, cb)) => {
                    let joined = cur
                        .last()
                        .is_some_and(|l| (l.0 - ca.0).abs() < 1e-12 && (l.1 - ca.1).abs() < 1e-12);
                    if !joined {
                        flush(&mut cur, &mut out);
                        cur.push(ca);
                    }
                    cur.push(cb);
                }
                None => flush(&mut cur, &mut out),
            },
            (None, Some(b)) => {
                flush(&mut cur, &mut out);
                let (x0, x1, y0, y1) = rect;
                if b.0 >= x0 && b.0 <= x1 && b.1 >= y0 && b.1 <= y1 {
                    cur.push(b);
                }
            }
            (_, None) => flush(&mut cur, &mut out),
        }
        prev = p;
    }
    flush(&mut cur, &mut out);
    // Drop points that are within a fraction of a pixel of the last one kept,
    // so that very long runs stay cheap to draw (and SVGs stay small).
    let (x0, x1, y0, y1) = rect;
    let (tx, ty) = ((x1 - x0).abs() / 4000.0, (y1 - y0).abs() / 4000.0);
    for line in &mut out {
        if line.len() > 2 {
            let last = line[line.len() - 1];
            let mut kept = vec![line[0]];
            for q in &line[1..line.len() - 1] {
                let k = kept[kept.len() - 1];
                if (q.0 - k.0).abs() > tx || (q.1 - k.1).abs() > ty {
                    kept.push(*q);
                }
            }
            kept.push(last);
            *line = kept;
        }
    }
    out
}

fn in_rect(p: (f64, f64), (x0, x1, y0, y1): (f64, f64, f64, f64)) -> bool {
    p.0 >= x0 && p.0 <= x1 && p.1 >= y0 && p.1 <= y1
}

// ---------------------------------------------------------------------------
// Small drawing primitives (pixel space on the root area)
// ---------------------------------------------------------------------------

/// The points of `pts` inside `rect`, in order.
fn visible_points(pts: &[Option<(f64, f64)>], rect: (f64, f64, f64, f64)) -> Vec<(f64, f64)> {
    pts.iter()
        .flatten()
        .copied()
        .filter(|q| in_rect(*q, rect))
        .collect()
}

fn draw_marker<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    kind: usize,
    (x, y): (i32, i32),
    r: i32,
    colour: RGBColor,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let fill = colour.filled();
    let edge = WHITE.stroke_width(1);
    match kind % 6 {
        0 => {
            root.draw(&Circle::new((x, y), r, fill))?;
            root.draw(&Circle::new((x, y), r, edge))?;
        }
        1 => {
            let q = (f64::from(r) * 0.9).round() as i32;
            root.draw(&Rectangle::new([(x - q, y - q), (x + q, y + q)], fill))?;
        }
        2 => {
            let q = (f64::from(r) * 1.25).round() as i32;
            root.draw(&Polygon::new(
                vec![(x, y - q), (x + q, y + q * 3 / 4), (x - q, y + q * 3 / 4)],
                fill,
            ))?;
        }
        3 => {
            let q = (f64::from(r) * 1.3).round() as i32;
            root.draw(&Polygon::new(
                vec![(x, y - q), (x + q, y), (x, y + q), (x - q, y)],
                fill,
            ))?;
        }
        4 => {
            let q = (f64::from(r) * 1.25).round() as i32;
            root.draw(&Polygon::new(
                vec![(x, y + q), (x + q, y - q * 3 / 4), (x - q, y - q * 3 / 4)],
                fill,
            ))?;
        }
        _ => {
            root.draw(&Circle::new((x, y), r, colour.stroke_width(2)))?;
        }
    }
    Ok(())
}

fn text_size<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    text: &str,
    style: &TextStyle,
) -> Result<(i32, i32)>
where
    DB::ErrorType: 'static,
{
    let (w, h) = root.estimate_text_size(text, style)?;
    Ok((w as i32, h as i32))
}

/// The box `[left, top, width, height]` of `text` anchored at `pos`.
fn text_box<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    text: &str,
    style: &TextStyle,
    (x, y): (i32, i32),
    anchor: (HPos, VPos),
) -> Result<[i32; 4]>
where
    DB::ErrorType: 'static,
{
    let (w, h) = text_size(root, text, style)?;
    let left = match anchor.0 {
        HPos::Left => x,
        HPos::Center => x - w / 2,
        HPos::Right => x - w,
    };
    let top = match anchor.1 {
        VPos::Top => y,
        VPos::Center => y - h / 2,
        VPos::Bottom => y - h,
    };
    Ok([left, top, w, h])
}

/// Text whose box starts at (left, top), on a translucent white box.
fn draw_boxed_at<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    text: &str,
    style: &TextStyle,
    left: i32,
    top: i32,
    h: i32,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let (w, _) = text_size(root, text, style)?;
    let m = (h / 5).max(2);
    root.draw(&Rectangle::new(
        [(left - m, top - m), (left + w + m, top + h + m)],
        WHITE.mix(0.8).filled(),
    ))?;
    root.draw_text(
        text,
        &style.pos(Pos::new(HPos::Left, VPos::Top)),
        (left, top),
    )?;
    Ok(())
}

/// Text with a translucent white box behind it, anchored at `pos` by `anchor`.
fn boxed_text<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    text: &str,
    style: &TextStyle,
    pos: (i32, i32),
    anchor: (HPos, VPos),
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let b = text_box(root, text, style, pos, anchor)?;
    draw_boxed_at(root, text, style, b[0], b[1], b[3])
}

// ---------------------------------------------------------------------------
// Legend strip
// ---------------------------------------------------------------------------

#[derive(Clone)]
enum Swatch {
    Line {
        colour: RGBColor,
        width: u32,
        dashed: bool,
        marker: Option<usize>,
    },
    Wide(RGBColor),
    Band(RGBColor),
}

struct LegendItem {
    swatch: Swatch,
    label: String,
}

/// Legend items per row, each with its width in pixels.
type LegendRows<'i> = Vec<Vec<(&'i LegendItem, i32)>>;

/// Lays out the items in centred rows; returns (rows of (item, width), row height).
fn legend_layout<'i, DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    items: &'i [LegendItem],
    avail: i32,
    st: &Sty,
) -> Result<(LegendRows<'i>, i32)>
where
    DB::ErrorType: 'static,
{
    let font = st.font(st.legend);
    let sw = (st.legend * 2.0) as i32;
    let gap = (st.legend * 0.4) as i32;
    let spacing = (st.legend * 1.3) as i32;
    let mut rows: LegendRows = vec![Vec::new()];
    let mut used = 0;
    for it in items {
        let (tw, _) = text_size(root, &it.label, &font)?;
        let w = sw + gap + tw;
        let need = if used == 0 { w } else { used + spacing + w };
        if need > avail && used > 0 {
            rows.push(Vec::new());
            used = w;
        } else {
            used = need;
        }
        if let Some(row) = rows.last_mut() {
            row.push((it, w));
        }
    }
    rows.retain(|r| !r.is_empty());
    Ok((rows, (st.legend * 1.55) as i32))
}

fn draw_legend<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    rows: &[Vec<(&LegendItem, i32)>],
    row_h: i32,
    (left, top, width): (i32, i32, i32),
    st: &Sty,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let font = st.font_c(st.legend, INK);
    let sw = (st.legend * 2.0) as i32;
    let gap = (st.legend * 0.4) as i32;
    let spacing = (st.legend * 1.3) as i32;
    for (r, row) in rows.iter().enumerate() {
        let total: i32 =
            row.iter().map(|(_, w)| *w).sum::<i32>() + spacing * (row.len() as i32 - 1);
        let mut x = left + (width - total) / 2;
        let cy = top + r as i32 * row_h + row_h / 2;
        for (it, w) in row {
            let hh = (st.legend * 0.35) as i32;
            match &it.swatch {
                Swatch::Band(c) => {
                    root.draw(&Rectangle::new(
                        [(x, cy - hh), (x + sw, cy + hh)],
                        c.filled(),
                    ))?;
                    root.draw(&Rectangle::new(
                        [(x, cy - hh), (x + sw, cy + hh)],
                        GREY.mix(0.6).stroke_width(1),
                    ))?;
                }
                Swatch::Wide(c) => {
                    root.draw(&PathElement::new(
                        vec![(x, cy), (x + sw, cy)],
                        c.mix(0.35).stroke_width((st.line * 4).max(4)),
                    ))?;
                }
                Swatch::Line {
                    colour,
                    width,
                    dashed,
                    marker,
                } => {
                    let style = colour.stroke_width(*width);
                    if *dashed {
                        let d = (sw / 5).max(3);
                        let mut xx = x;
                        while xx < x + sw {
                            let e = (xx + d).min(x + sw);
                            root.draw(&PathElement::new(vec![(xx, cy), (e, cy)], style))?;
                            xx += 2 * d - d / 3;
                        }
                    } else {
                        root.draw(&PathElement::new(vec![(x, cy), (x + sw, cy)], style))?;
                    }
                    if let Some(k) = marker {
                        draw_marker(root, *k, (x + sw / 2, cy), st.marker + 1, *colour)?;
                    }
                }
            }
            root.draw_text(
                &it.label,
                &font.pos(Pos::new(HPos::Left, VPos::Center)),
                (x + sw + gap, cy),
            )?;
            x += w + spacing;
        }
    }
    Ok(())
}

/// Draws title and subtitle centred at the top; returns the y below them.
fn draw_titles<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    subtitle: &str,
    st: &Sty,
) -> Result<i32>
where
    DB::ErrorType: 'static,
{
    let (w, _) = root.dim_in_pixel();
    let cx = w as i32 / 2;
    let avail = w as i32 - 2 * st.pad;
    let mut y = st.pad;
    if !title.is_empty() {
        let size = fit_size(root, title, st.title, FontStyle::Bold, avail)?;
        let f = TextStyle::from((FONT, size, FontStyle::Bold).into_font())
            .pos(Pos::new(HPos::Center, VPos::Top));
        root.draw_text(title, &f, (cx, y))?;
        y += (st.title * 1.25) as i32;
    }
    if !subtitle.is_empty() {
        let size = fit_size(root, subtitle, st.subtitle, FontStyle::Normal, avail)?;
        let f = st.font_c(size, GREY).pos(Pos::new(HPos::Center, VPos::Top));
        root.draw_text(subtitle, &f, (cx, y))?;
        y += (st.subtitle * 1.3) as i32;
    }
    Ok(y)
}

/// The font size at most `size` at which `text` is at most `max_w` wide.
fn fit_size<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    text: &str,
    size: f64,
    style: FontStyle,
    max_w: i32,
) -> Result<f64>
where
    DB::ErrorType: 'static,
{
    let f = TextStyle::from((FONT, size, style).into_font());
    let (tw, _) = text_size(root, text, &f)?;
    if tw <= max_w || tw <= 0 {
        return Ok(size);
    }
    Ok((size * f64::from(max_w.max(1)) / f64::from(tw))
        .floor()
        .max(8.0))
}

// ---------------------------------------------------------------------------
// Curve figure
// ---------------------------------------------------------------------------

/// One panel of the curve figure, everything in log10 space.
struct CurvePanel {
    frame: PanelFrame,
    data: Vec<Option<(f64, f64)>>,
    exact: Vec<Option<(f64, f64)>>,
    guide: Vec<Option<(f64, f64)>>,
    /// Shown when no frame is visible on the log axes.
    empty_note: &'static str,
}

/// What every log-log panel has: axes, regime bands and boundary lines, optional right axis.
struct PanelFrame {
    caption: Option<String>,
    x_label: String,
    y_label: String,
    xr: (f64, f64),
    yr: (f64, f64),
    /// Background bands (x0, x1, regime), already ordered.
    bands: Vec<(f64, f64, RegimeTag)>,
    /// Vertical boundary lines (x, label).
    vlines: Vec<(f64, String)>,
    /// Optional right-hand axis `(label, factor)`.
    secondary: Option<(String, f64)>,
}

struct CurveData {
    d_r: Vec<f64>,
    t: Vec<f64>,
    v: Vec<f64>,
    ex: Vec<f64>,
    reg: Vec<RegimeTag>,
}

fn collect_curve(p: &CurvePlot) -> CurveData {
    let n = p
        .distance_m
        .len()
        .min(p.time_s.len())
        .min(p.value.len())
        .min(p.regime.len());
    let r = unit_radius(p.radius_m);
    CurveData {
        d_r: p.distance_m[..n].iter().map(|d| d / r).collect(),
        t: p.time_s[..n].to_vec(),
        v: p.value[..n].to_vec(),
        ex: (0..n)
            .map(|i| p.exact.and_then(|e| e.get(i).copied()).unwrap_or(f64::NAN))
            .collect(),
        reg: p.regime[..n].to_vec(),
    }
}

/// Time at which the regime changes between frames i-1 and i, interpolated
/// at the transition distance when it lies between the two frames.
fn boundary_time(c: &CurveData, i: usize, pe_r: f64, fs_r: f64) -> Option<f64> {
    let (a, b) = (c.reg[i - 1], c.reg[i]);
    let pair = |x, y| (a == x && b == y) || (a == y && b == x);
    let dist = if pair(RegimeTag::Plateau, RegimeTag::Transition) {
        Some(pe_r)
    } else if pair(RegimeTag::Transition, RegimeTag::Falloff) {
        Some(fs_r)
    } else {
        None
    };
    let (t0, t1) = (c.t[i - 1], c.t[i]);
    let frac = match (dist.and_then(lg), lg(c.d_r[i - 1]), lg(c.d_r[i])) {
        (Some(ld), Some(l0), Some(l1)) if (l1 - l0).abs() > 0.0 => {
            let f = (ld - l0) / (l1 - l0);
            (0.0..=1.0).contains(&f).then_some(f)
        }
        _ => None,
    };
    match (lg(t0), lg(t1)) {
        (Some(a), Some(b)) => Some(10f64.powf(a + frac.unwrap_or(0.5) * (b - a))),
        (None, Some(_)) => {
            let t = if t0.is_finite() {
                t0 + frac.unwrap_or(1.0) * (t1 - t0)
            } else {
                t1
            };
            Some(if t > 0.0 { t } else { t1 })
        }
        (Some(_), None) => Some(t0),
        (None, None) => None,
    }
}

fn regime_bands_x(xr: (f64, f64), pe: Option<f64>, fs: Option<f64>) -> Vec<(f64, f64, RegimeTag)> {
    let (lo, hi) = xr;
    let (a, b) = match (pe, fs) {
        (Some(a), Some(b)) => (a.min(b), a.max(b)),
        (Some(a), None) => (a, a),
        (None, Some(b)) => (b, b),
        (None, None) => return Vec::new(),
    };
    [
        (lo, a.min(hi), RegimeTag::Plateau),
        (a.max(lo), b.min(hi), RegimeTag::Transition),
        (b.max(lo), hi, RegimeTag::Falloff),
    ]
    .into_iter()
    .filter(|(x0, x1, _)| x1 > x0)
    .collect()
}

/// A positive, finite body radius, else 1 (distances are shown in units of it).
fn unit_radius(r: f64) -> f64 {
    if r.is_finite() && r > 0.0 {
        r
    } else {
        1.0
    }
}

/// Vertical lines at the regime boundaries `(log10 d/R, d/R)` that lie inside `xr`, in order.
fn boundary_vlines(bounds: [(Option<f64>, f64); 2], xr: (f64, f64)) -> Vec<(f64, String)> {
    let mut v: Vec<(f64, String)> = bounds
        .into_iter()
        .filter_map(|(l, d)| l.map(|l| (l, format!("d/R = {}", human(d)))))
        .filter(|(l, _)| *l > xr.0 && *l < xr.1)
        .collect();
    v.sort_by(|a, b| a.0.total_cmp(&b.0));
    v
}

/// Appends one legend item per regime among `bands`, in regime order.
fn push_regime_items<'b>(
    items: &mut Vec<LegendItem>,
    bands: impl Iterator<Item = &'b (f64, f64, RegimeTag)>,
) {
    let mut shown: Vec<RegimeTag> = bands.map(|b| b.2).collect();
    shown.sort_by_key(|r| *r as u8);
    shown.dedup();
    for rg in shown {
        items.push(LegendItem {
            swatch: Swatch::Band(rg.band_colour()),
            label: rg.label().to_string(),
        });
    }
}

/// Draws the titles and the legend `items` under them; returns the y below the header.
fn draw_header<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    subtitle: &str,
    items: &[LegendItem],
    st: &Sty,
) -> Result<i32>
where
    DB::ErrorType: 'static,
{
    let w = root.dim_in_pixel().0 as i32;
    let y = draw_titles(root, title, subtitle, st)?;
    let (rows, row_h) = legend_layout(root, items, w - 2 * st.pad, st)?;
    draw_legend(root, &rows, row_h, (st.pad, y, w - 2 * st.pad), st)?;
    Ok(y + rows.len() as i32 * row_h + st.pad / 2)
}

/// The figure's area below a header that ends at `y`.
fn body_below<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    y: i32,
    st: &Sty,
) -> DrawingArea<DB, Shift> {
    let h = root.dim_in_pixel().1 as i32;
    root.margin(y.min(h / 2), st.pad / 2, st.pad / 2, st.pad)
}

/// Two panels side by side on a wide `body`, else stacked; the flag says stacked.
fn split_panels<DB: DrawingBackend>(
    body: &DrawingArea<DB, Shift>,
) -> (DrawingArea<DB, Shift>, DrawingArea<DB, Shift>, bool) {
    let (bw, bh) = body.dim_in_pixel();
    if bw as f64 >= 1.2 * bh as f64 {
        let (pa, pb) = body.split_horizontally(bw as i32 / 2);
        (pa, pb, false)
    } else {
        let (pa, pb) = body.split_vertically(bh as i32 / 2);
        (pa, pb, true)
    }
}

fn draw_curve<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    p: &CurvePlot,
    st: &Sty,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let c = collect_curve(p);
    let n = c.v.len();
    let r = unit_radius(p.radius_m);
    let pe_r = p.plateau_end_distance_m / r;
    let fs_r = p.falloff_start_distance_m / r;
    let lpe = lg(pe_r);
    let lfs = lg(fs_r);

    // d^-2 guide through the falloff part, anchored on the last frame.
    let guide_anchor = (n > 0 && c.reg[n - 1] == RegimeTag::Falloff)
        .then(|| (c.d_r[n - 1], c.v[n - 1]))
        .filter(|(d, v)| lg(*d).is_some() && lg(*v).is_some());
    let guide_val = |d: f64| guide_anchor.map(|(da, va)| va * (da / d).powi(2));
    let guide_from = match (lpe, lfs) {
        (Some(a), Some(b)) => Some(a.min(b)),
        (a, b) => a.or(b),
    };

    // Shared y range: data, exact and the guide.
    let mut ys: Vec<f64> =
        c.v.iter()
            .chain(c.ex.iter())
            .filter_map(|v| lg(*v))
            .collect();
    if let Some((da, _)) = guide_anchor {
        for d in c
            .d_r
            .iter()
            .filter(|d| lg(**d).is_some_and(|l| guide_from.is_none_or(|g| l >= g)))
        {
            ys.extend(guide_val(*d).and_then(lg));
        }
        if let Some(g) = guide_from {
            if 10f64.powf(g) < da {
                ys.extend(guide_val(10f64.powf(g)).and_then(lg));
            }
        }
    }
    let yr = log_range(ys, 0.06, 1.0);

    // Panel (a): distance.
    let xa: Vec<Option<f64>> = c.d_r.iter().map(|d| lg(*d)).collect();
    let xr_a = log_range(xa.iter().flatten().copied(), 0.03, 1.0);
    let vlines_a = boundary_vlines([(lpe, pe_r), (lfs, fs_r)], xr_a);
    let pt = |x: Option<f64>, v: f64| x.zip(lg(v));
    let guide_a: Vec<Option<(f64, f64)>> = match guide_anchor {
        Some((da, va)) => {
            let x1 = da.log10();
            let x0 = guide_from.unwrap_or(x1).max(xr_a.0).min(x1);
            vec![
                Some((x0, va.log10() + 2.0 * (x1 - x0))),
                Some((x1, va.log10())),
            ]
        }
        None => Vec::new(),
    };
    let panel_a = CurvePanel {
        frame: PanelFrame {
            caption: None,
            x_label: "distance to centre d / R".to_string(),
            y_label: p.value_label.clone(),
            xr: xr_a,
            yr,
            bands: regime_bands_x(xr_a, lpe, lfs),
            vlines: vlines_a,
            secondary: valid_secondary(&p.secondary),
        },
        data: (0..n).map(|i| pt(xa[i], c.v[i])).collect(),
        exact: (0..n).map(|i| pt(xa[i], c.ex[i])).collect(),
        guide: guide_a,
        empty_note: "no frame with d > 0 and a positive value",
    };

    // Panel (b): time.
    let xb: Vec<Option<f64>> = c.t.iter().map(|t| lg(*t)).collect();
    let xr_b = log_range(xb.iter().flatten().copied(), 0.03, 1.0);
    let mut bounds: Vec<(f64, RegimeTag, RegimeTag)> = Vec::new();
    for i in 1..n {
        if c.reg[i] != c.reg[i - 1] {
            if let Some(t) = boundary_time(&c, i, pe_r, fs_r).and_then(lg) {
                bounds.push((t, c.reg[i - 1], c.reg[i]));
            }
        }
    }
    bounds.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut bands_b = Vec::new();
    if n > 0 {
        // Regime of the earliest frame that is visible on the time axis.
        let first = (0..n)
            .filter(|&i| xb[i].is_some())
            .min_by(|&i, &j| c.t[i].total_cmp(&c.t[j]))
            .map(|i| c.reg[i]);
        let mut cur_x = xr_b.0;
        let mut cur_reg = bounds.first().map(|b| b.1).or(first);
        for (x, _, to) in &bounds {
            let x = x.clamp(xr_b.0, xr_b.1);
            if let Some(rg) = cur_reg {
                if x > cur_x {
                    bands_b.push((cur_x, x, rg));
                }
            }
            cur_x = x;
            cur_reg = Some(*to);
        }
        if let Some(rg) = cur_reg {
            if xr_b.1 > cur_x {
                bands_b.push((cur_x, xr_b.1, rg));
            }
        }
    }
    let vlines_b: Vec<(f64, String)> = bounds
        .iter()
        .filter(|(x, _, _)| *x > xr_b.0 && *x < xr_b.1)
        .map(|(x, _, _)| (*x, format!("t = {} s", human(10f64.powf(*x)))))
        .collect();
    let guide_b: Vec<Option<(f64, f64)>> = if guide_anchor.is_some() {
        (0..n)
            .filter(|&i| lg(c.d_r[i]).is_some_and(|l| guide_from.is_none_or(|g| l >= g)))
            .map(|i| xb[i].zip(guide_val(c.d_r[i]).and_then(lg)))
            .collect()
    } else {
        Vec::new()
    };
    let panel_b = CurvePanel {
        frame: PanelFrame {
            caption: None,
            x_label: "time t [s]".to_string(),
            y_label: p.value_label.clone(),
            xr: xr_b,
            yr,
            bands: bands_b,
            vlines: vlines_b,
            secondary: None,
        },
        data: (0..n).map(|i| pt(xb[i], c.v[i])).collect(),
        exact: (0..n).map(|i| pt(xb[i], c.ex[i])).collect(),
        guide: guide_b,
        empty_note: "no frame with t > 0 and a positive value",
    };

    // Header: titles and one legend for both panels.
    let mut items = vec![LegendItem {
        swatch: Swatch::Line {
            colour: DATA,
            width: st.line,
            dashed: false,
            marker: Some(0),
        },
        label: "simulation".to_string(),
    }];
    if c.ex.iter().any(|v| lg(*v).is_some()) {
        items.push(LegendItem {
            swatch: Swatch::Line {
                colour: EXACT,
                width: st.thin,
                dashed: true,
                marker: None,
            },
            label: "closed form".to_string(),
        });
    }
    if guide_anchor.is_some() {
        items.push(LegendItem {
            swatch: Swatch::Wide(GUIDE),
            label: "∝ d⁻² guide".to_string(),
        });
    }
    push_regime_items(
        &mut items,
        panel_a.frame.bands.iter().chain(panel_b.frame.bands.iter()),
    );
    let y = draw_header(root, &p.title, &p.subtitle, &items, st)?;

    let (pa, pb, stacked) = split_panels(&body_below(root, y, st));
    if !stacked {
        draw_curve_panel(root, &pa, &panel_a, st)?;
        draw_curve_panel(root, &pb, &panel_b, st)?;
    } else {
        // Stacked: keep the plot areas aligned when panel (a) has a right axis.
        let (_, ah) = pa.dim_in_pixel();
        let right = match secondary_axis(
            panel_a.frame.secondary.as_ref(),
            panel_a.frame.yr,
            y_label_budget(ah, st),
        ) {
            Some((_, _, labels)) => label_area_sizes(root, &labels, st)? + st.pad,
            None => 0,
        };
        draw_curve_panel(root, &pa, &panel_a, st)?;
        draw_curve_panel(root, &pb.margin(0, 0, 0, right), &panel_b, st)?;
    }
    Ok(())
}

fn label_area_sizes<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    ylabels: &[String],
    st: &Sty,
) -> Result<i32>
where
    DB::ErrorType: 'static,
{
    let f = st.font(st.tick);
    let mut wmax = 0;
    for l in ylabels {
        wmax = wmax.max(text_size(root, l, &f)?.0);
    }
    Ok(wmax + (st.axis * 1.6) as i32 + st.pad / 2)
}

fn build_log_chart<'a, DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    area: &'a DrawingArea<DB, Shift>,
    xr: (f64, f64),
    yr: (f64, f64),
    right_labels: Option<&[String]>,
    caption: Option<&str>,
    st: &Sty,
) -> Result<LogChart<'a, DB>>
where
    DB::ErrorType: 'static,
{
    let (aw, ah) = area.dim_in_pixel();
    let max_y = y_label_budget(ah, st);
    let ylabels = log_tick_labels(yr, max_y);
    let left = label_area_sizes(root, &ylabels, st)?;
    let right = match right_labels {
        Some(l) => label_area_sizes(root, l, st)?,
        None => 0,
    };
    // As many x labels as fit with a gap of most of an em between them.
    let fine = log_ticks(xr.0, xr.1, 12);
    let mut xw = 1;
    for l in &fine.major {
        xw = xw.max(text_size(root, &log_tick_label(*l, fine.decades), &st.font(st.tick))?.0);
    }
    let plot_w = aw as i32 - left - right - 2 * st.pad;
    let max_x = (f64::from(plot_w) / (f64::from(xw) + st.tick * 0.8))
        .floor()
        .clamp(2.0, 12.0) as usize;
    let mut b = ChartBuilder::on(area);
    b.margin_top(st.pad / 2)
        .margin_bottom(st.pad / 2)
        .margin_left(st.pad)
        .margin_right(if right_labels.is_some() {
            2 * st.pad
        } else {
            st.pad
        })
        .x_label_area_size((st.tick * 1.5 + st.axis * 1.6) as i32)
        .y_label_area_size(left);
    if right_labels.is_some() {
        b.right_y_label_area_size(right);
    }
    if let Some(cap) = caption {
        b.caption(cap, (FONT, st.caption, FontStyle::Bold).into_font());
    }
    let chart = b.build_cartesian_2d(with_keys(xr.0, xr.1, max_x), with_keys(yr.0, yr.1, max_y))?;
    Ok(chart)
}

fn y_label_budget(height: u32, st: &Sty) -> usize {
    ((height as f64) / (st.tick * 2.4)).floor().clamp(2.0, 10.0) as usize
}

/// Axis-description size that lets `x_label` and `y_label` fit along the plot.
fn axis_desc_size<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    chart: &LogChart<DB>,
    labels: (&str, &str),
    st: &Sty,
) -> Result<f64>
where
    DB::ErrorType: 'static,
{
    let (px, py) = chart.plotting_area().get_pixel_range();
    let along = |r: std::ops::Range<i32>| ((r.end - r.start) as f64 * 0.96) as i32;
    let sx = fit_size(root, labels.0, st.axis, FontStyle::Normal, along(px))?;
    let sy = fit_size(root, labels.1, st.axis, FontStyle::Normal, along(py))?;
    Ok(sx.min(sy))
}

fn configure_log_mesh<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    chart: &mut LogChart<DB>,
    x_label: &str,
    y_label: &str,
    st: &Sty,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let desc = axis_desc_size(root, chart, (x_label, y_label), st)?;
    let xd = chart.as_coord_spec().x_spec().decades;
    let yd = chart.as_coord_spec().y_spec().decades;
    let xfmt = |v: &f64| log_tick_label(*v, xd);
    let yfmt = |v: &f64| log_tick_label(*v, yd);
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .x_label_formatter(&xfmt)
        .y_label_formatter(&yfmt)
        .label_style(st.font_c(st.tick, INK))
        .axis_desc_style(st.font_c(desc, INK))
        .bold_line_style(BLACK.mix(0.16).stroke_width(1))
        .light_line_style(BLACK.mix(0.06).stroke_width(1))
        .axis_style(INK.stroke_width(st.thin))
        .set_all_tick_mark_size((st.tick * 0.3) as i32)
        .x_label_offset(0)
        .draw()?;
    Ok(())
}

fn rect_of<DB: DrawingBackend>(chart: &LogChart<DB>) -> (f64, f64, f64, f64) {
    let xr = chart.x_range();
    let yr = chart.y_range();
    (xr.start, xr.end, yr.start, yr.end)
}

/// The right-hand axis of a panel whose primary y range is `yr`: (label, log10 range, tick
/// labels), from `secondary = (label, factor)`.
fn secondary_axis(
    secondary: Option<&(String, f64)>,
    yr: (f64, f64),
    max_y: usize,
) -> Option<(String, (f64, f64), Vec<String>)> {
    secondary.map(|(label, f)| {
        let s = f.log10();
        let yr2 = (yr.0 + s, yr.1 + s);
        (label.clone(), yr2, log_tick_labels(yr2, max_y))
    })
}

/// A positive, finite right-hand axis factor, else no right-hand axis.
fn valid_secondary(secondary: &Option<(String, f64)>) -> Option<(String, f64)> {
    secondary.clone().filter(|(_, f)| f.is_finite() && *f > 0.0)
}

/// One log-log panel on `area`: builds the chart, attaches the optional right-hand axis, draws
/// the regime bands and the mesh, lets `body` draw into the chart (given its rectangle in log10
/// space), then draws the right-hand axis.
fn draw_panel<'a, DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    area: &'a DrawingArea<DB, Shift>,
    frame: &PanelFrame,
    st: &Sty,
    mut body: impl FnMut(&mut LogChart<'a, DB>, (f64, f64, f64, f64)) -> Result<()>,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let (_, ah) = area.dim_in_pixel();
    let max_y = y_label_budget(ah, st);
    let (xr, yr) = (frame.xr, frame.yr);
    let sec = secondary_axis(frame.secondary.as_ref(), yr, max_y);
    let chart = build_log_chart(
        root,
        area,
        xr,
        yr,
        sec.as_ref().map(|s| s.2.as_slice()),
        frame.caption.as_deref(),
        st,
    )?;
    let mut body = |chart: &mut LogChart<'a, DB>| -> Result<()> {
        let rect = draw_bands_and_mesh(
            root,
            chart,
            &frame.bands,
            (&frame.x_label, &frame.y_label),
            st,
        )?;
        body(chart, rect)
    };
    match &sec {
        Some((label, yr2, _)) => {
            // The secondary coordinate takes over the right label area, so it
            // must be attached before the primary mesh is drawn.
            let y2 = with_keys(yr2.0, yr2.1, max_y);
            let y2d = y2.decades;
            let mut dual = chart.set_secondary_coord(with_keys(xr.0, xr.1, 2), y2);
            body(&mut dual)?;
            let desc = axis_desc_size(root, &dual, ("", label), st)?;
            let fmt = |v: &f64| log_tick_label(*v, y2d);
            dual.configure_secondary_axes()
                .y_desc(label.as_str())
                .y_label_formatter(&fmt)
                .label_style(st.font_c(st.tick, INK))
                .axis_desc_style(st.font_c(desc, INK))
                .axis_style(INK.stroke_width(st.thin))
                .set_all_tick_mark_size((st.tick * 0.3) as i32)
                .draw()?;
        }
        None => {
            let mut chart = chart;
            body(&mut chart)?;
        }
    }
    Ok(())
}

/// Regime bands first, so that the grid shows on top of them, then the mesh; returns the
/// chart's rectangle in log10 space.
fn draw_bands_and_mesh<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    chart: &mut LogChart<DB>,
    bands: &[(f64, f64, RegimeTag)],
    (x_label, y_label): (&str, &str),
    st: &Sty,
) -> Result<(f64, f64, f64, f64)>
where
    DB::ErrorType: 'static,
{
    let rect = rect_of(chart);
    for (x0, x1, rg) in bands {
        chart.draw_series(std::iter::once(Rectangle::new(
            [(*x0, rect.2), (*x1, rect.3)],
            rg.band_colour().filled(),
        )))?;
    }
    configure_log_mesh(root, chart, x_label, y_label, st)?;
    Ok(rect)
}

/// Dashed vertical lines at the regime boundaries.
fn draw_vlines<DB: DrawingBackend>(
    chart: &mut LogChart<DB>,
    vlines: &[(f64, String)],
    rect: (f64, f64, f64, f64),
    st: &Sty,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    for (x, _) in vlines {
        chart.draw_series(DashedLineSeries::new(
            vec![(*x, rect.2), (*x, rect.3)],
            (st.tick * 0.45) as i32,
            (st.tick * 0.3) as i32,
            GREY.stroke_width(st.thin),
        ))?;
    }
    Ok(())
}

/// A polyline in backend pixels.
fn to_pixels<DB: DrawingBackend>(chart: &LogChart<DB>, line: &[(f64, f64)]) -> Vec<(f64, f64)> {
    line.iter()
        .map(|q| {
            let c = chart.backend_coord(q);
            (f64::from(c.0), f64::from(c.1))
        })
        .collect()
}

fn draw_curve_panel<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    area: &DrawingArea<DB, Shift>,
    pl: &CurvePanel,
    st: &Sty,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    draw_panel(root, area, &pl.frame, st, |chart, rect| {
        draw_curve_content(root, chart, pl, rect, st)
    })
}

fn draw_curve_content<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    chart: &mut LogChart<DB>,
    pl: &CurvePanel,
    rect: (f64, f64, f64, f64),
    st: &Sty,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let (pxr, pyr) = chart.plotting_area().get_pixel_range();

    // Guide: a wide translucent band under the data.
    let guide_lines = polylines(pl.guide.iter().copied(), rect);
    for line in &guide_lines {
        chart.draw_series(std::iter::once(PathElement::new(
            line.clone(),
            GUIDE.mix(0.28).stroke_width((st.line * 4).max(4)),
        )))?;
    }

    // Regime boundaries.
    draw_vlines(chart, &pl.frame.vlines, rect, st)?;

    // Data line, then the closed form on top of it, then markers.
    let data_lines = polylines(pl.data.iter().copied(), rect);
    for line in &data_lines {
        chart.draw_series(std::iter::once(PathElement::new(
            line.clone(),
            DATA.stroke_width(st.line),
        )))?;
    }
    // The drawn curves in pixels, to keep labels off them.
    let px_lines: Vec<Vec<(f64, f64)>> = data_lines
        .iter()
        .chain(guide_lines.iter())
        .map(|l| to_pixels(chart, l))
        .collect();
    for line in polylines(pl.exact.iter().copied(), rect) {
        if line.len() >= 2 {
            chart.draw_series(DashedLineSeries::new(
                line,
                (st.tick * 0.5) as i32,
                (st.tick * 0.3) as i32,
                EXACT.stroke_width(st.thin),
            ))?;
        }
    }
    let visible = visible_points(&pl.data, rect);
    let stride = visible.len().div_ceil(90).max(1);
    for (i, q) in visible.iter().enumerate() {
        if i % stride == 0 || i + 1 == visible.len() {
            let c = chart.backend_coord(q);
            draw_marker(root, 0, c, st.marker, DATA)?;
        }
    }
    if visible.is_empty() {
        boxed_text(
            root,
            pl.empty_note,
            &st.font_c(st.note, GREY),
            ((pxr.start + pxr.end) / 2, (pyr.start + pyr.end) / 2),
            (HPos::Center, VPos::Center),
        )?;
    }
    // A lone point still shows something.
    if visible.len() == 1 {
        let c = chart.backend_coord(&visible[0]);
        draw_marker(root, 0, c, st.marker * 2, DATA)?;
    }

    // Label boxes drawn so far, which later labels keep clear of.
    let mut placed: Vec<[i32; 4]> = Vec::new();

    // Guide label: beside the middle of the guide, on its upper side.
    if let Some(line) = guide_lines
        .iter()
        .max_by_key(|l| l.len())
        .filter(|l| l.len() >= 2)
    {
        let px: Vec<(f64, f64)> = to_pixels(chart, line);
        let mut cum = vec![0.0];
        for w in px.windows(2) {
            let l = cum[cum.len() - 1] + (w[1].0 - w[0].0).hypot(w[1].1 - w[0].1);
            cum.push(l);
        }
        let total = cum[cum.len() - 1];
        if total < f64::from(st.pad) * 3.0 {
            // Too short to label.
            return label_boundaries(root, chart, &pl.frame.vlines, rect, &px_lines, placed, st);
        }
        let at = |f: f64| -> (f64, f64) {
            let target = f * total;
            let i = cum
                .iter()
                .position(|c| *c >= target)
                .unwrap_or(cum.len() - 1);
            if i == 0 {
                return px[0];
            }
            let seg = cum[i] - cum[i - 1];
            let u = if seg > 0.0 {
                (target - cum[i - 1]) / seg
            } else {
                0.0
            };
            (
                px[i - 1].0 + u * (px[i].0 - px[i - 1].0),
                px[i - 1].1 + u * (px[i].1 - px[i - 1].1),
            )
        };
        let px_vlines: Vec<Vec<(f64, f64)>> = pl
            .frame
            .vlines
            .iter()
            .map(|(x, _)| to_pixels(chart, &[(*x, rect.2), (*x, rect.3)]))
            .collect();
        let style = st.font_c(st.note, GUIDE);
        let off = f64::from(st.pad + st.marker) + f64::from(st.line) * 2.0;
        let mut best: Option<([i32; 4], usize)> = None;
        for f in [0.5, 0.4, 0.6, 0.3, 0.7, 0.2, 0.8] {
            let mid = at(f);
            let (p0, p1) = (at(f - 0.1), at(f + 0.1));
            let (dx, dy) = (p1.0 - p0.0, p1.1 - p0.1);
            let len = dx.hypot(dy);
            // Normal towards the upper side of the line (pixel y grows downwards).
            let (nx, ny) = if len > 0.0 {
                let (nx, ny) = (dy / len, -dx / len);
                if ny > 0.0 {
                    (-nx, -ny)
                } else {
                    (nx, ny)
                }
            } else {
                (0.0, -1.0)
            };
            for side in [1.0, -1.0] {
                let (nx, ny) = (nx * side, ny * side);
                let corner = (
                    (mid.0 + nx * off).round() as i32,
                    (mid.1 + ny * off).round() as i32,
                );
                let anchor = (
                    if nx >= 0.0 { HPos::Left } else { HPos::Right },
                    if ny <= 0.0 { VPos::Bottom } else { VPos::Top },
                );
                let mut b = text_box(root, "∝ d⁻²", &style, corner, anchor)?;
                let (l0, t0) = (b[0], b[1]);
                b[0] = b[0].clamp(pxr.start + 4, (pxr.end - 4 - b[2]).max(pxr.start + 4));
                b[1] = b[1].clamp(pyr.start + 4, (pyr.end - 4 - b[3]).max(pyr.start + 4));
                let moved = usize::from(b[0] != l0 || b[1] != t0);
                let cost = (box_hits(&b, &px_lines, 2) + box_hits(&b, &px_vlines, 2)) * 10 + moved;
                if best.is_none_or(|(_, c)| cost < c) {
                    best = Some((b, cost));
                }
            }
            if best.is_some_and(|(_, c)| c == 0) {
                break;
            }
        }
        if let Some((b, _)) = best {
            draw_boxed_at(root, "∝ d⁻²", &style, b[0], b[1], b[3])?;
            placed.push(b);
        }
    }

    label_boundaries(root, chart, &pl.frame.vlines, rect, &px_lines, placed, st)
}

/// Labels the regime-boundary lines (when there are few enough to read).
fn label_boundaries<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    chart: &LogChart<DB>,
    vlines: &[(f64, String)],
    rect: (f64, f64, f64, f64),
    px_lines: &[Vec<(f64, f64)>],
    mut placed: Vec<[i32; 4]>,
    st: &Sty,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    if vlines.len() > 4 {
        return Ok(());
    }
    let note = st.font_c(st.note, INK);
    let (pxr, pyr) = chart.plotting_area().get_pixel_range();
    // Boundary labels: left of the first line and right of the second, at
    // the bottom or top; the first placement that stays inside the plot and
    // off the curves and the other labels wins.
    let inner = (pxr.start + 4, pxr.end - 4, pyr.start + 4, pyr.end - 4);
    for (k, (x, label)) in vlines.iter().enumerate() {
        let c = chart.backend_coord(&(*x, rect.2));
        let gap = st.pad / 2;
        let sides = if k % 2 == 0 {
            [(HPos::Right, c.0 - gap), (HPos::Left, c.0 + gap)]
        } else {
            [(HPos::Left, c.0 + gap), (HPos::Right, c.0 - gap)]
        };
        let ends = [
            (VPos::Bottom, pyr.end - st.pad / 2),
            (VPos::Top, pyr.start + st.pad / 2),
        ];
        let mut best: Option<([i32; 4], usize)> = None;
        for (vp, yy) in ends {
            for (hp, xx) in sides {
                let b = text_box(root, label, &note, (xx, yy), (hp, vp))?;
                let outside = b[0] < inner.0 || b[0] + b[2] > inner.1;
                let clash = placed.iter().any(|o| boxes_overlap(&b, o, 4));
                let hits = box_hits(&b, px_lines, st.pad / 2);
                let cost = usize::from(outside) * 1000 + usize::from(clash) * 1000 + hits;
                if best.is_none_or(|(_, c)| cost < c) {
                    best = Some((b, cost));
                }
            }
        }
        if let Some((mut b, _)) = best {
            b[0] = b[0].clamp(inner.0, (inner.1 - b[2]).max(inner.0));
            let mut tries = placed.len();
            while tries > 0 && placed.iter().any(|o| boxes_overlap(&b, o, 4)) {
                let dir = if b[1] > (inner.2 + inner.3) / 2 {
                    -1
                } else {
                    1
                };
                b[1] += dir * (b[3] + st.pad / 2);
                tries -= 1;
            }
            draw_boxed_at(root, label, &note, b[0], b[1], b[3])?;
            placed.push(b);
        }
    }
    Ok(())
}

fn boxes_overlap(a: &[i32; 4], b: &[i32; 4], gap: i32) -> bool {
    a[0] < b[0] + b[2] + gap
        && b[0] < a[0] + a[2] + gap
        && a[1] < b[1] + b[3] + gap
        && b[1] < a[1] + a[3] + gap
}

/// How many segments of `lines` (pixels) cross the box grown by `grow`.
fn box_hits(b: &[i32; 4], lines: &[Vec<(f64, f64)>], grow: i32) -> usize {
    let r = (
        f64::from(b[0] - grow),
        f64::from(b[0] + b[2] + grow),
        f64::from(b[1] - grow),
        f64::from(b[1] + b[3] + grow),
    );
    lines
        .iter()
        .map(|l| {
            if l.len() == 1 {
                usize::from(in_rect(l[0], r))
            } else {
                l.windows(2)
                    .filter(|w| clip_segment(w[0], w[1], r).is_some())
                    .count()
            }
        })
        .sum()
}

// ---------------------------------------------------------------------------
// Convergence figure
// ---------------------------------------------------------------------------

const EXACT_FLOOR: f64 = 1e-17;

fn conv_points(s: &ConvergenceSeries) -> (Vec<Option<(f64, f64)>>, bool) {
    let mut exact = false;
    let pts = s
        .wall_s
        .iter()
        .zip(&s.rel_error)
        .map(|(t, e)| {
            let e = if *e == 0.0 {
                exact = true;
                EXACT_FLOOR
            } else {
                *e
            };
            lg(*t).zip(lg(e))
        })
        .collect();
    (pts, exact)
}

fn draw_convergence<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    panels: &[ConvergencePanel],
    st: &Sty,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let (w, h) = root.dim_in_pixel();
    let (w, h) = (w as i32, h as i32);

    // Methods in order of first appearance: colour and marker per method.
    let mut methods: Vec<(String, bool)> = Vec::new();
    let mut xs = Vec::new();
    let mut ys = Vec::new();
    let mut any_guide = false;
    for p in panels {
        for s in &p.series {
            let (pts, exact) = conv_points(s);
            for q in pts.iter().flatten() {
                xs.push(q.0);
                ys.push(q.1);
            }
            any_guide |= s.guide_slope.is_some_and(f64::is_finite);
            match methods.iter_mut().find(|m| m.0 == s.method) {
                Some(m) => m.1 |= exact,
                None => methods.push((s.method.clone(), exact)),
            }
        }
    }
    let method_index = |name: &str| methods.iter().position(|m| m.0 == name).unwrap_or(0);

    let items: Vec<LegendItem> = methods
        .iter()
        .enumerate()
        .map(|(i, (m, exact))| LegendItem {
            swatch: Swatch::Line {
                colour: PALETTE[i % PALETTE.len()],
                width: st.line,
                dashed: false,
                marker: Some(i),
            },
            // Exact zeros are drawn at EXACT_FLOOR on the dashed "error = 0"
            // line, which says so; the legend keeps the method's own name (a zero
            // error can mean agreement with a reference of the same method).
            label: {
                let _ = exact;
                m.clone()
            },
        })
        .collect();
    let y = draw_header(root, title, "", &items, st)?;

    if panels.is_empty() {
        let f = st
            .font_c(st.axis, GREY)
            .pos(Pos::new(HPos::Center, VPos::Center));
        root.draw_text("no convergence data", &f, (w / 2, (y + h) / 2))?;
        return Ok(());
    }

    // Shared ranges; extra room on the right for the slope labels.
    let (x0, x1) = log_range(xs.iter().copied(), 0.05, 1.0);
    let yr = log_range(ys.iter().copied(), 0.06, 1.0);
    let xr = if any_guide {
        let note = st.font(st.note);
        let mut lw = 0;
        for s in panels.iter().flat_map(|p| &p.series) {
            if let Some(g) = s.guide_slope.filter(|g| g.is_finite()) {
                lw = lw.max(text_size(root, &slope_label(g), &note)?.0);
            }
        }
        let yt = log_ticks(yr.0, yr.1, 10);
        let mut yw = 0;
        for l in &yt.major {
            yw = yw.max(text_size(root, &log_tick_label(*l, yt.decades), &st.font(st.tick))?.0);
        }
        let panel_w = (w - 2 * st.pad) / panels.len().max(1) as i32;
        let plot_w = (panel_w - yw - (st.axis * 1.6) as i32 - 2 * st.pad).max(1);
        let frac = (f64::from(lw + st.pad) / f64::from(plot_w)).clamp(0.05, 0.6);
        (x0, x1 + frac * (x1 - x0) / (1.0 - frac))
    } else {
        (x0, x1)
    };

    let body = body_below(root, y, st);
    let areas = body.split_evenly((1, panels.len()));
    for (k, (area, panel)) in areas.iter().zip(panels).enumerate() {
        let caption = if panel.regime.is_empty() {
            format!("panel {}", k + 1)
        } else {
            panel.regime.clone()
        };
        let mut chart = build_log_chart(root, area, xr, yr, None, Some(&caption), st)?;
        let y_label = if k == 0 { "relative error" } else { "" };
        configure_log_mesh(root, &mut chart, "wall time per frame [s]", y_label, st)?;
        let rect = rect_of(&chart);
        let (px, py) = chart.plotting_area().get_pixel_range();
        let note_px = st.note;
        let mut labels: Vec<(i32, i32, String, RGBColor)> = Vec::new();

        // Where exact zeros are drawn.
        let floor = EXACT_FLOOR.log10();
        if panel.series.iter().any(|s| s.rel_error.contains(&0.0)) && floor > rect.2 {
            chart.draw_series(DashedLineSeries::new(
                vec![(rect.0, floor), (rect.1, floor)],
                (st.note * 0.2) as i32,
                (st.note * 0.3) as i32,
                GREY.mix(0.8).stroke_width(1),
            ))?;
            let c = chart.backend_coord(&(rect.1, floor));
            root.draw_text(
                "error = 0",
                &st.font_c(st.note, GREY)
                    .pos(Pos::new(HPos::Right, VPos::Bottom)),
                (c.0 - st.pad / 2, c.1 - 3),
            )?;
        }

        for s in &panel.series {
            let mi = method_index(&s.method);
            let colour = PALETTE[mi % PALETTE.len()];
            let (pts, _) = conv_points(s);
            // Guide first, under the data.
            if let (Some(slope), Some(first)) = (
                s.guide_slope.filter(|v| v.is_finite()),
                pts.iter().flatten().next().copied(),
            ) {
                let last_x = pts.iter().flatten().map(|q| q.0).fold(first.0, f64::max);
                let end_x = if last_x > first.0 {
                    last_x
                } else {
                    first.0 + 1.0
                };
                let a = first;
                let b = (end_x, first.1 + slope * (end_x - first.0));
                if let Some((ca, cb)) = clip_segment(a, b, rect) {
                    chart.draw_series(DashedLineSeries::new(
                        vec![ca, cb],
                        (st.tick * 0.5) as i32,
                        (st.tick * 0.35) as i32,
                        colour.mix(0.85).stroke_width(st.thin),
                    ))?;
                    let pc = chart.backend_coord(&cb);
                    labels.push((pc.0, pc.1, slope_label(slope), colour));
                }
            }
            for line in polylines(pts.iter().copied(), rect) {
                chart.draw_series(std::iter::once(PathElement::new(
                    line,
                    colour.stroke_width(st.line),
                )))?;
            }
            let vis = visible_points(&pts, rect);
            let stride = vis.len().div_ceil(40).max(1);
            for (i, q) in vis.iter().enumerate() {
                if i % stride == 0 || i + 1 == vis.len() {
                    let c = chart.backend_coord(q);
                    draw_marker(root, mi, c, st.marker + 1, colour)?;
                }
            }
        }

        // Slope labels: right of the guide's end, pushed apart vertically.
        let font = st.font(note_px);
        let mut placed: Vec<(i32, i32, i32, String, RGBColor)> = Vec::new();
        for (x, y, text, colour) in labels {
            let (tw, th) = text_size(root, &text, &font)?;
            let mut lx = x + st.pad;
            let mut ly = y - th / 2;
            if lx + tw > px.end - 4 {
                lx = px.end - 4 - tw;
                ly = y + st.pad / 2;
            }
            ly = ly.clamp(py.start + 2, (py.end - th - 2).max(py.start + 2));
            placed.push((lx, ly, tw, text, colour));
        }
        placed.sort_by_key(|p| p.1);
        let th = (note_px * 1.15) as i32;
        for i in 1..placed.len() {
            let (prev_x, prev_y, prev_w) = (placed[i - 1].0, placed[i - 1].1, placed[i - 1].2);
            let cur = &mut placed[i];
            let overlap_x = cur.0 < prev_x + prev_w && prev_x < cur.0 + cur.2;
            if overlap_x && cur.1 < prev_y + th {
                cur.1 = prev_y + th;
            }
        }
        for (lx, ly, _, text, colour) in &placed {
            boxed_text(
                root,
                text,
                &st.font_c(note_px, *colour),
                (*lx, *ly),
                (HPos::Left, VPos::Top),
            )?;
        }
        if panel.series.iter().all(|s| s.wall_s.is_empty()) {
            let f = st
                .font_c(st.axis, GREY)
                .pos(Pos::new(HPos::Center, VPos::Center));
            root.draw_text(
                "no data",
                &f,
                ((px.start + px.end) / 2, (py.start + py.end) / 2),
            )?;
        }
    }
    Ok(())
}

// ---------------------------------------------------------------------------
// Model comparison figure
// ---------------------------------------------------------------------------

/// One surface model's curve in the comparison figure.
#[derive(Debug, Clone)]
pub struct CompareSeries<'a> {
    /// Legend text, e.g. "lambertian (A = 0.12)".
    pub label: String,
    /// Pixel radiance per frame [W m⁻² sr⁻¹]; non-positive values are skipped.
    pub value: &'a [f64],
}

/// Everything the comparison figure ([`compare_png`], [`compare_svg`]) shows: (a) every model's
/// centre-pixel radiance against d/R on log-log axes, regimes shaded, optional luminance axis on
/// the right; (b) a close-up of the plateau and the transition on a y axis fitted to them, where
/// a drooping plateau and a flat one are told apart.
#[derive(Debug, Clone)]
pub struct ComparePlot<'a> {
    pub title: String,
    pub subtitle: String,
    /// Camera distance to the body's centre per frame [m] (shared by the models).
    pub distance_m: &'a [f64],
    /// Regime per frame (geometry only, so shared by the models).
    pub regime: &'a [RegimeTag],
    pub series: Vec<CompareSeries<'a>>,
    pub radius_m: f64,
    pub plateau_end_distance_m: f64,
    pub falloff_start_distance_m: f64,
    pub value_label: String,
    /// Optional right-hand axis of panel (a): `(label, factor)`, `secondary = value * factor`.
    pub secondary: Option<(String, f64)>,
}

/// Renders the comparison figure as PNG bytes.
pub fn compare_png(p: &ComparePlot, width: u32, height: u32) -> Result<Vec<u8>> {
    render_png(width, height, |root, st| draw_compare(root, p, st))
}

/// Renders the comparison figure as an SVG document.
pub fn compare_svg(p: &ComparePlot, width: u32, height: u32) -> Result<String> {
    render_svg(width, height, |root, st| draw_compare(root, p, st))
}

/// One panel of the comparison figure, in log10 space.
struct ComparePanel {
    frame: PanelFrame,
    /// One point sequence per model.
    lines: Vec<Vec<Option<(f64, f64)>>>,
}

fn draw_compare<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    p: &ComparePlot,
    st: &Sty,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let n = p
        .series
        .iter()
        .map(|s| s.value.len())
        .fold(p.distance_m.len().min(p.regime.len()), usize::min);
    let r = unit_radius(p.radius_m);
    let d_r: Vec<f64> = p.distance_m[..n].iter().map(|d| d / r).collect();
    let xs: Vec<Option<f64>> = d_r.iter().map(|d| lg(*d)).collect();
    let (pe_r, fs_r) = (p.plateau_end_distance_m / r, p.falloff_start_distance_m / r);
    let (lpe, lfs) = (lg(pe_r), lg(fs_r));
    let vlines = |xr: (f64, f64)| boundary_vlines([(lpe, pe_r), (lfs, fs_r)], xr);

    // (a) every frame, log-log
    let xr_a = log_range(xs.iter().flatten().copied(), 0.03, 1.0);
    let yr_a = log_range(
        p.series
            .iter()
            .flat_map(|s| s.value[..n].iter().filter_map(|v| lg(*v))),
        0.06,
        1.0,
    );
    let panel_a = ComparePanel {
        frame: PanelFrame {
            caption: Some("(a) centre pixel, every frame".into()),
            x_label: "distance to centre d / R".into(),
            y_label: p.value_label.clone(),
            xr: xr_a,
            yr: yr_a,
            bands: regime_bands_x(xr_a, lpe, lfs),
            vlines: vlines(xr_a),
            secondary: valid_secondary(&p.secondary),
        },
        lines: p
            .series
            .iter()
            .map(|s| (0..n).map(|i| xs[i].zip(lg(s.value[i]))).collect())
            .collect(),
    };

    // (b) plateau and transition only, on a y axis fitted to them: a drooping plateau and a
    // flat one are told apart here, where (a) spans every decade of the falloff
    let near: Vec<usize> = (0..n)
        .filter(|&i| p.regime[i] != RegimeTag::Falloff)
        .collect();
    let close: Vec<Vec<Option<(f64, f64)>>> = p
        .series
        .iter()
        .map(|s| near.iter().map(|&i| xs[i].zip(lg(s.value[i]))).collect())
        .collect();
    let xr_b = match (near.first(), near.last()) {
        (Some(&a), Some(&b)) => {
            let lo = xs[a].unwrap_or(xr_a.0);
            // up to the falloff's start when the frames get there, else to the last frame
            let last = xs[b].unwrap_or(xr_a.1);
            let hi = if near.len() < n {
                lfs.unwrap_or(last)
            } else {
                last
            };
            let hi = hi.max(lo + 1e-3);
            (lo - 0.02 * (hi - lo), hi + 0.02 * (hi - lo))
        }
        _ => xr_a,
    };
    let yr_b = log_range(close.iter().flatten().flatten().map(|q| q.1), 0.12, 0.1);
    let panel_b = ComparePanel {
        frame: PanelFrame {
            caption: Some("(b) plateau close-up".into()),
            x_label: "distance to centre d / R".into(),
            y_label: p.value_label.clone(),
            xr: xr_b,
            yr: yr_b,
            bands: regime_bands_x(xr_b, lpe, lfs),
            vlines: vlines(xr_b),
            secondary: None,
        },
        lines: close,
    };

    // Header: titles and one legend.
    let mut items: Vec<LegendItem> = p
        .series
        .iter()
        .enumerate()
        .map(|(k, s)| LegendItem {
            swatch: Swatch::Line {
                colour: PALETTE[k % PALETTE.len()],
                width: st.line,
                dashed: false,
                marker: Some(k),
            },
            label: s.label.clone(),
        })
        .collect();
    push_regime_items(&mut items, panel_a.frame.bands.iter());
    let y = draw_header(root, &p.title, &p.subtitle, &items, st)?;

    let (pa, pb, _) = split_panels(&body_below(root, y, st));
    for (area, pl) in [(&pa, &panel_a), (&pb, &panel_b)] {
        draw_panel(root, area, &pl.frame, st, |chart, rect| {
            draw_compare_body(root, chart, pl, rect, st)
        })?;
    }
    Ok(())
}

fn draw_compare_body<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    chart: &mut LogChart<DB>,
    pl: &ComparePanel,
    rect: (f64, f64, f64, f64),
    st: &Sty,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    draw_vlines(chart, &pl.frame.vlines, rect, st)?;
    let mut px_lines: Vec<Vec<(f64, f64)>> = Vec::new();
    // Later models are drawn thinner on top, so that coinciding curves stay visible.
    let count = pl.lines.len().max(1);
    for (k, pts) in pl.lines.iter().enumerate() {
        let colour = PALETTE[k % PALETTE.len()];
        let width = (st.line as usize * (count + 1 - k) / count).max(1) as u32;
        for line in polylines(pts.iter().copied(), rect) {
            px_lines.push(to_pixels(chart, &line));
            chart.draw_series(std::iter::once(PathElement::new(
                line,
                colour.stroke_width(width),
            )))?;
        }
        let vis = visible_points(pts, rect);
        // Markers staggered between models so that coinciding curves show every marker kind.
        let stride = vis.len().div_ceil(36).max(1);
        let offset = k * stride / count;
        for (i, q) in vis.iter().enumerate() {
            if i % stride == offset % stride {
                let c = chart.backend_coord(q);
                draw_marker(root, k, c, st.marker + 1, colour)?;
            }
        }
    }
    // The regime boundaries' labels, kept off the curves.
    label_boundaries(
        root,
        chart,
        &pl.frame.vlines,
        rect,
        &px_lines,
        Vec::new(),
        st,
    )
}

// ---------------------------------------------------------------------------
// Tests
// ---------------------------------------------------------------------------

#[cfg(test)]
mod tests {
    use super::*;

    const PNG_SIG: [u8; 8] = [0x89, b'P', b'N', b'G', 0x0D, 0x0A, 0x1A, 0x0A];
    const R: f64 = 1.7374e6;

    struct Synth {
        d: Vec<f64>,
        t: Vec<f64>,
        v: Vec<f64>,
        reg: Vec<RegimeTag>,
        pe: f64,
        fs: f64,
    }

    fn synth(n: usize) -> Synth {
        let pe = R * 2f64.sqrt() * 2500.0;
        let fs = R * 5000.0;
        let (l0, l1) = ((R * (1.0 + 1e-3)).ln(), (R * 1e6).ln());
        let mut s = Synth {
            d: Vec::new(),
            t: Vec::new(),
            v: Vec::new(),
            reg: Vec::new(),
            pe,
            fs,
        };
        for i in 0..n {
            let f = if n > 1 {
                i as f64 / (n - 1) as f64
            } else {
                0.0
            };
            let d = (l0 + f * (l1 - l0)).exp();
            let fall = 100.0 * (fs / d).powi(2);
            let (v, r) = if d <= pe {
                (100.0, RegimeTag::Plateau)
            } else if d >= fs {
                (fall, RegimeTag::Falloff)
            } else {
                let u = (d.ln() - pe.ln()) / (fs.ln() - pe.ln());
                let w = u * u * (3.0 - 2.0 * u);
                (
                    10f64.powf((1.0 - w) * 2.0 + w * fall.log10()),
                    RegimeTag::Transition,
                )
            };
            s.d.push(d);
            s.t.push((d - s.d[0]) / 1.0e4);
            s.v.push(v);
            s.reg.push(r);
        }
        s
    }

    fn plot<'a>(s: &'a Synth, exact: Option<&'a [f64]>) -> CurvePlot<'a> {
        CurvePlot {
            title: "lecture: uniform Moon, irradiance weighting".into(),
            subtitle: "f = 50 mm, pitch = 10 µm, R = 1737.4 km".into(),
            distance_m: &s.d,
            time_s: &s.t,
            value: &s.v,
            exact,
            regime: &s.reg,
            radius_m: R,
            plateau_end_distance_m: s.pe,
            falloff_start_distance_m: s.fs,
            value_label: "pixel radiance [W m⁻² sr⁻¹]".into(),
            secondary: Some(("luminance [cd m⁻²]".into(), 93.0)),
        }
    }

    fn both(p: &CurvePlot) {
        let png = curve_png(p, 800, 500).expect("png");
        assert_eq!(&png[..8], &PNG_SIG);
        let svg = curve_svg(p, 800, 500).expect("svg");
        assert!(svg.contains("<svg"));
    }

    #[test]
    fn curve_full() {
        let s = synth(400);
        let exact = s.v.clone();
        let p = plot(&s, Some(&exact));
        let png = curve_png(&p, 1600, 1000).unwrap();
        assert_eq!(&png[..8], &PNG_SIG);
        let svg = curve_svg(&p, 1600, 1000).unwrap();
        assert!(svg.contains("<svg") && svg.contains(FONT));
        assert!(svg.contains("plateau") && svg.contains("transition") && svg.contains("falloff"));
        // Portrait: the panels are stacked.
        let png = curve_png(&p, 700, 1000).unwrap();
        assert_eq!(&png[..8], &PNG_SIG);
    }

    #[test]
    fn curve_degenerate() {
        // One frame.
        let s = synth(1);
        both(&plot(&s, None));
        // No frames at all.
        let s0 = synth(0);
        both(&plot(&s0, None));
        // All frames in one regime, all values equal, t = 0 first.
        let mut s = synth(50);
        for i in 0..s.v.len() {
            s.v[i] = 42.0;
            s.reg[i] = RegimeTag::Plateau;
        }
        both(&plot(&s, None));
        // All falloff, with a dark (zero) frame, negative and NaN values,
        // values down to 1e-30 and a secondary factor that is unusable.
        let mut s = synth(60);
        for i in 0..s.v.len() {
            s.reg[i] = RegimeTag::Falloff;
            s.v[i] = 10f64.powf(3.0 - 33.0 * i as f64 / 59.0);
        }
        s.v[5] = 0.0;
        s.v[6] = -1.0;
        s.v[7] = f64::NAN;
        let mut p = plot(&s, None);
        p.secondary = Some(("x".into(), 0.0));
        both(&p);
        // Mismatched lengths, a zero radius and nonsense boundaries.
        let mut p = plot(&s, Some(&s.v[..3]));
        p.regime = &s.reg[..10];
        p.radius_m = 0.0;
        p.plateau_end_distance_m = f64::NAN;
        p.falloff_start_distance_m = -1.0;
        both(&p);
        // All times zero.
        let mut s = synth(10);
        s.t.iter_mut().for_each(|t| *t = 0.0);
        both(&plot(&s, None));
    }

    #[test]
    fn curve_hostile_inputs() {
        // Extreme magnitudes, infinities, an approaching camera, negative
        // times and regimes that flip back and forth; smallest figure size.
        let mut s = synth(40);
        s.d.reverse();
        s.v[0] = 1e300;
        s.v[1] = 1e-300;
        s.v[2] = f64::INFINITY;
        s.t[3] = -5.0;
        s.t[4] = f64::NAN;
        for (i, r) in s.reg.iter_mut().enumerate() {
            *r = [
                RegimeTag::Falloff,
                RegimeTag::Plateau,
                RegimeTag::Transition,
            ][i % 3];
        }
        let p = plot(&s, Some(&s.v));
        for (w, h) in [(240, 180), (2400, 1500)] {
            assert_eq!(&curve_png(&p, w, h).unwrap()[..8], &PNG_SIG);
            assert!(curve_svg(&p, w, h).unwrap().contains("<svg"));
        }
        let panels = vec![ConvergencePanel {
            regime: "falloff".into(),
            series: vec![ConvergenceSeries {
                method: "odd".into(),
                wall_s: vec![f64::NAN, -1.0, 0.0, 1e-9, 1e9],
                rel_error: vec![1.0, f64::INFINITY, -0.5, 0.0, 1e-300],
                guide_slope: Some(f64::NAN),
            }],
        }];
        assert_eq!(
            &convergence_png("x", &panels, 240, 180).unwrap()[..8],
            &PNG_SIG
        );
    }

    #[test]
    fn too_small_is_an_error() {
        let s = synth(10);
        assert!(curve_png(&plot(&s, None), 10, 10).is_err());
        assert!(convergence_svg("x", &[], 0, 0).is_err());
    }

    fn conv_panels() -> Vec<ConvergencePanel> {
        let mk = |m: &str, t0: f64, e0: f64, s: f64, g: Option<f64>| {
            let wall: Vec<f64> = (0..8).map(|k| t0 * 2f64.powi(k)).collect();
            let err = wall.iter().map(|t| e0 * (t / t0).powf(s)).collect();
            ConvergenceSeries {
                method: m.into(),
                wall_s: wall,
                rel_error: err,
                guide_slope: g,
            }
        };
        ["plateau", "transition", "falloff"]
            .iter()
            .map(|r| ConvergencePanel {
                regime: r.to_string(),
                series: vec![
                    mk("random", 1e-4, 1e-2, -0.5, Some(-0.5)),
                    mk("sobol", 1e-4, 1e-2, -1.0, Some(-1.0)),
                    ConvergenceSeries {
                        method: "closed form".into(),
                        wall_s: vec![2e-6, 3e-6],
                        rel_error: vec![0.0, 0.0],
                        guide_slope: None,
                    },
                ],
            })
            .collect()
    }

    #[test]
    fn convergence_full_and_degenerate() {
        let p = conv_panels();
        let png = convergence_png("convergence", &p, 1600, 900).unwrap();
        assert_eq!(&png[..8], &PNG_SIG);
        let svg = convergence_svg("convergence", &p, 1600, 900).unwrap();
        assert!(svg.contains("<svg") && svg.contains("error = 0"));
        // No panels, an empty panel, an empty series, a single point.
        for panels in [
            Vec::new(),
            vec![ConvergencePanel::default()],
            vec![ConvergencePanel {
                regime: "plateau".into(),
                series: vec![
                    ConvergenceSeries::default(),
                    ConvergenceSeries {
                        method: "one".into(),
                        wall_s: vec![1e-3],
                        rel_error: vec![1e-30],
                        guide_slope: Some(-0.5),
                    },
                ],
            }],
        ] {
            let png = convergence_png("t", &panels, 800, 450).unwrap();
            assert_eq!(&png[..8], &PNG_SIG);
            assert!(convergence_svg("t", &panels, 800, 450)
                .unwrap()
                .contains("<svg"));
        }
    }

    #[test]
    fn ticks_and_labels() {
        let t = log_ticks(-30.0, 3.0, 8);
        assert!(t.decades && t.major.len() >= 2 && t.major.len() <= 8);
        assert_eq!(log_tick_label(-30.0, true), "10⁻³⁰");
        assert_eq!(log_tick_label(3.0, true), "10³");
        assert_eq!(log_tick_label(2f64.log10() + 1.0, false), "20");
        assert_eq!(log_tick_label(2.0, false), "100");
        assert_eq!(log_tick_label(5f64.log10() - 7.0, false), "5×10⁻⁷");
        let t = log_ticks(1.5, 2.5, 8);
        assert!(!t.decades && t.major.len() >= 3);
        assert_eq!(slope_label(-0.5), "slope −1/2");
        assert_eq!(slope_label(-1.0), "slope −1");
        assert_eq!(slope_label(-0.75), "slope −3/4");
        let rect = (0.0, 1.0, 0.0, 1.0);
        assert!(clip_segment((-1.0, 0.5), (2.0, 0.5), rect).is_some());
        assert!(clip_segment((-1.0, 2.0), (2.0, 2.0), rect).is_none());
    }
}

/// The sensor figure (`sensor.png`): the recorded DN against distance.
#[derive(Debug, Clone)]
pub struct SensorPlot<'a> {
    pub title: String,
    pub distance_m: &'a [f64],
    /// One noisy sample per frame [DN].
    pub dn: &'a [f64],
    /// The expected DN per frame.
    pub dn_mean: &'a [f64],
    /// σ per frame in DN (noise_e / gain).
    pub sigma_dn: &'a [f64],
    pub full_scale_dn: f64,
    /// bias + the noise floor σ in DN.
    pub noise_floor_dn: f64,
    pub saturation_distance_m: Option<f64>,
    pub snr1_distance_m: Option<f64>,
}

/// Renders the sensor figure as PNG bytes.
pub fn sensor_png(p: &SensorPlot, width: u32, height: u32) -> Result<Vec<u8>> {
    render_png(width, height, |root, st| draw_sensor(root, p, st))
}

fn draw_sensor<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    p: &SensorPlot,
    st: &Sty,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let n = p
        .distance_m
        .len()
        .min(p.dn.len())
        .min(p.dn_mean.len())
        .min(p.sigma_dn.len());
    let (mut dlo, mut dhi) = (f64::INFINITY, 0.0f64);
    for &d in &p.distance_m[..n] {
        if d > 0.0 {
            dlo = dlo.min(d);
            dhi = dhi.max(d);
        }
    }
    if n == 0 || dlo >= dhi {
        return Ok(());
    }
    let ymax = p.full_scale_dn * 1.05;
    let mut chart = ChartBuilder::on(root)
        .caption(&p.title, st.font(st.title))
        .margin(st.pad)
        .x_label_area_size(st.axis as i32 * 3)
        .y_label_area_size(st.axis as i32 * 4)
        .build_cartesian_2d((dlo..dhi).log_scale(), 0.0..ymax)?;
    chart
        .configure_mesh()
        .x_desc("camera distance from the Moon's centre [m]")
        .y_desc("recorded value [DN]")
        .x_label_formatter(&|x| format!("{x:.0e}"))
        .y_label_formatter(&|y| format!("{y:.0}"))
        .axis_desc_style(st.font(st.axis))
        .label_style(st.font(st.tick))
        .draw()?;
    let band: Vec<(f64, f64)> = (0..n)
        .map(|i| (p.distance_m[i], (p.dn_mean[i] + p.sigma_dn[i]).min(ymax)))
        .chain(
            (0..n)
                .rev()
                .map(|i| (p.distance_m[i], (p.dn_mean[i] - p.sigma_dn[i]).max(0.0))),
        )
        .collect();
    chart
        .draw_series(std::iter::once(Polygon::new(
            band,
            RGBColor(180, 200, 240).mix(0.6).filled(),
        )))?
        .label("expected DN ± 1σ")
        .legend(|(x, y)| {
            Rectangle::new(
                [(x, y - 6), (x + 20, y + 6)],
                RGBColor(180, 200, 240).filled(),
            )
        });
    chart
        .draw_series(LineSeries::new(
            (0..n).map(|i| (p.distance_m[i], p.dn_mean[i])),
            RGBColor(30, 60, 160).stroke_width(st.line),
        ))?
        .label("expected DN (noise-free, clipped)")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], RGBColor(30, 60, 160)));
    chart
        .draw_series((0..n).map(|i| {
            Circle::new(
                (p.distance_m[i], p.dn[i]),
                st.marker / 2 + 1,
                BLACK.filled(),
            )
        }))?
        .label("recorded dn (one noisy sample per frame)")
        .legend(|(x, y)| Circle::new((x + 10, y), 3, BLACK.filled()));
    for (y, label, colour) in [
        (p.full_scale_dn, "ADC full scale", RGBColor(200, 30, 30)),
        (
            p.noise_floor_dn,
            "noise floor: bias + 1σ at zero signal",
            RGBColor(120, 120, 120),
        ),
    ] {
        chart
            .draw_series(LineSeries::new(
                vec![(dlo, y), (dhi, y)],
                colour.stroke_width(st.thin),
            ))?
            .label(label)
            .legend(move |(x, yy)| PathElement::new(vec![(x, yy), (x + 20, yy)], colour));
    }
    for (d, label, colour) in [
        (
            p.saturation_distance_m,
            "saturation ends",
            RGBColor(200, 120, 0),
        ),
        (p.snr1_distance_m, "SNR = 1", RGBColor(0, 140, 60)),
    ] {
        if let Some(d) = d.filter(|d| *d > dlo && *d < dhi) {
            chart
                .draw_series(LineSeries::new(
                    vec![(d, 0.0), (d, ymax)],
                    colour.stroke_width(st.thin),
                ))?
                .label(label)
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], colour));
        }
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::LowerLeft)
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK)
        .label_font(st.font(st.legend))
        .draw()?;
    Ok(())
}
