//! Log axes: a linear axis over log10 values with our own decade key points, tick choice,
//! chart building, the mesh and the optional right-hand axis.

use super::style::FONT;
use super::style::{Sty, INK};
use super::text::{fit_size, log_tick_label, text_size};
use anyhow::Result;
use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint, Ranged};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::FontStyle;

pub(super) type LogChart<'a, DB> = ChartContext<'a, DB, Cartesian2d<LogAxis, LogAxis>>;

/// A linear axis over log10 values with our own decade key points.
pub(super) struct LogAxis {
    pub(super) lo: f64,
    pub(super) hi: f64,
    pub(super) major: Vec<f64>,
    pub(super) minor: Vec<f64>,
    pub(super) decades: bool,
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

pub(super) fn lg(v: f64) -> Option<f64> {
    if v.is_finite() && v > 0.0 {
        let l = v.log10();
        l.is_finite().then_some(l)
    } else {
        None
    }
}

/// Axis range in log10 space covering `vals`, padded, at least `min_span` wide.
pub(super) fn log_range(
    vals: impl IntoIterator<Item = f64>,
    pad: f64,
    min_span: f64,
) -> (f64, f64) {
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
pub(super) struct Ticks {
    /// Labelled positions.
    pub(super) major: Vec<f64>,
    /// Grid-only positions.
    pub(super) minor: Vec<f64>,
    /// True when the labels are whole decades (`10ⁿ`), false for 1-2-5
    /// mantissas (plain numbers).
    pub(super) decades: bool,
}

/// Decade ticks when at least three decades are in range, else 1-2-5 (or
/// 1..9) mantissas; never more than `max_labels` labels when avoidable.
pub(super) fn log_ticks(lo: f64, hi: f64, max_labels: usize) -> Ticks {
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

pub(super) fn with_keys(lo: f64, hi: f64, max_labels: usize) -> LogAxis {
    let t = log_ticks(lo, hi, max_labels);
    LogAxis {
        lo,
        hi,
        major: t.major,
        minor: t.minor,
        decades: t.decades,
    }
}

pub(super) fn label_area_sizes<DB: DrawingBackend>(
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

pub(super) fn build_log_chart<'a, DB: DrawingBackend>(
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

pub(super) fn y_label_budget(height: u32, st: &Sty) -> usize {
    ((height as f64) / (st.tick * 2.4)).floor().clamp(2.0, 10.0) as usize
}

/// Axis-description size that lets `x_label` and `y_label` fit along the plot.
pub(super) fn axis_desc_size<DB: DrawingBackend>(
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

/// Opacity of the major grid lines (black over the background).
pub(super) const GRID_BOLD: f64 = 0.16;
/// Opacity of the minor grid lines.
pub(super) const GRID_LIGHT: f64 = 0.06;

pub(super) fn configure_log_mesh<DB: DrawingBackend>(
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
    let mut mesh = chart.configure_mesh();
    mesh.x_desc(x_label)
        .y_desc(y_label)
        .x_label_formatter(&xfmt)
        .y_label_formatter(&yfmt)
        .x_label_offset(0);
    house_mesh(&mut mesh, desc, st).draw()?;
    Ok(())
}

/// The house style of a mesh: tick and description fonts (`desc` px), grid opacities, axis
/// line and tick marks; every figure's axes use it.
pub(super) fn house_mesh<'m, 'a, 'b, X: Ranged, Y: Ranged, DB: DrawingBackend>(
    mesh: &'m mut plotters::chart::MeshStyle<'a, 'b, X, Y, DB>,
    desc: f64,
    st: &Sty,
) -> &'m mut plotters::chart::MeshStyle<'a, 'b, X, Y, DB> {
    mesh.label_style(st.font_c(st.tick, INK))
        .axis_desc_style(st.font_c(desc, INK))
        .bold_line_style(BLACK.mix(GRID_BOLD).stroke_width(1))
        .light_line_style(BLACK.mix(GRID_LIGHT).stroke_width(1))
        .axis_style(INK.stroke_width(st.thin))
        .set_all_tick_mark_size((st.tick * 0.3) as i32)
}

pub(super) fn rect_of<DB: DrawingBackend>(chart: &LogChart<DB>) -> (f64, f64, f64, f64) {
    let xr = chart.x_range();
    let yr = chart.y_range();
    (xr.start, xr.end, yr.start, yr.end)
}

/// The right-hand axis of a panel whose primary y range is `yr`: (label, log10 range, tick
/// labels), from `secondary = (label, factor)`.
pub(super) fn secondary_axis(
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
pub(super) fn valid_secondary(secondary: &Option<(String, f64)>) -> Option<(String, f64)> {
    secondary.clone().filter(|(_, f)| f.is_finite() && *f > 0.0)
}

/// The major tick labels of a log10 range `r` with at most `max_labels` labels.
pub(super) fn log_tick_labels(r: (f64, f64), max_labels: usize) -> Vec<String> {
    let t = log_ticks(r.0, r.1, max_labels);
    t.major
        .iter()
        .map(|l| log_tick_label(*l, t.decades))
        .collect()
}
