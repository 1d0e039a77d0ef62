//! A linear-scale inset: a stretch of a log-log panel redrawn with a linear y axis (the
//! sunlit plateau's droop of 10–20 % is invisible over five decades), placed where it covers
//! none of the panel's curves or labels.

use super::axes::with_keys;
use super::geom::{box_hits, boxes_overlap};
use super::style::{draw_marker, Sty, DATA, GREY, INK};
use super::text::{log_tick_label, text_size};
use anyhow::Result;
use plotters::coord::Shift;
use plotters::prelude::*;

/// What an inset shows: points `(log10 x, y)` with y on a linear scale.
pub(super) struct Inset {
    /// The caption above the inset's plot, e.g. "plateau, linear: value ÷ first frame".
    pub(super) caption: String,
    /// The points, x in log10 space (the panel's), y linear.
    pub(super) points: Vec<(f64, f64)>,
}

/// The inset's size as fractions of the plot area, largest first.
const SIZES: [(f64, f64); 3] = [(0.5, 0.44), (0.44, 0.38), (0.38, 0.33)];

/// Where an inset goes inside the plot area `plot` (`[left, top, width, height]` in pixels):
/// the largest of [`SIZES`] at a corner or edge midpoint whose box (grown by `gap`) crosses
/// no segment of `lines` (the panel's curves, in pixels) and overlaps none of `avoid` (label
/// boxes), at least `min_w` wide (its caption's width). None when every place would cover
/// something.
pub(super) fn place_inset(
    plot: [i32; 4],
    lines: &[Vec<(f64, f64)>],
    avoid: &[[i32; 4]],
    gap: i32,
    min_w: i32,
) -> Option<[i32; 4]> {
    let [l, t, w, h] = plot;
    for (fw, fh) in SIZES {
        let iw = ((f64::from(w) * fw) as i32).max(min_w);
        let ih = (f64::from(h) * fh) as i32;
        if iw + 2 * gap > w {
            continue;
        }
        let xs = [l + gap, l + w - iw - gap, l + (w - iw) / 2];
        let ys = [t + h - ih - gap, t + gap, t + (h - ih) / 2];
        for y in ys {
            for x in xs {
                let b = [x, y, iw, ih];
                if box_hits(&b, lines, gap) == 0 && !avoid.iter().any(|a| boxes_overlap(&b, a, gap))
                {
                    return Some(b);
                }
            }
        }
    }
    None
}

/// A linear axis's tick label with as many decimals as the tick spacing `step` needs.
fn linear_label(v: f64, step: f64) -> String {
    let dec = if step > 0.0 && step.is_finite() {
        (-step.log10().floor()).max(0.0) as usize
    } else {
        2
    };
    format!("{v:.dec$}")
}

/// The width the inset needs for its caption \[px\].
pub(super) fn inset_min_width<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    inset: &Inset,
    st: &Sty,
) -> Result<i32>
where
    DB::ErrorType: 'static,
{
    Ok(text_size(root, &inset.caption, &st.font(st.tick))?.0 + 2 * st.pad)
}

/// Draws `inset` in the box `b` of `root`: a white card with a border, its caption, a log x
/// axis (the panel's decades) and a linear y axis.
pub(super) fn draw_inset<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    b: [i32; 4],
    inset: &Inset,
    st: &Sty,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let [x, y, w, h] = b;
    root.draw(&Rectangle::new([(x, y), (x + w, y + h)], WHITE.filled()))?;
    root.draw(&Rectangle::new(
        [(x, y), (x + w, y + h)],
        GREY.stroke_width(st.thin),
    ))?;
    let area = root.clone().shrink((x, y), (w as u32, h as u32));
    let (mut xlo, mut xhi, mut ylo, mut yhi) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for (px, py) in &inset.points {
        xlo = xlo.min(*px);
        xhi = xhi.max(*px);
        ylo = ylo.min(*py);
        yhi = yhi.max(*py);
    }
    if xlo.partial_cmp(&xhi) != Some(std::cmp::Ordering::Less)
        || !ylo.is_finite()
        || !yhi.is_finite()
    {
        return Ok(());
    }
    let pad_x = 0.04 * (xhi - xlo);
    let span = (yhi - ylo).max(1e-9 * yhi.abs().max(1e-300));
    let (ylo, yhi) = (ylo - 0.12 * span, yhi + 0.12 * span);
    let font = st.font_c(st.tick, INK);
    let mut chart = ChartBuilder::on(&area)
        .caption(&inset.caption, st.font_c(st.tick, INK))
        .margin(st.pad / 2)
        .margin_right(st.pad)
        .x_label_area_size((st.tick * 1.3) as i32)
        .y_label_area_size((st.tick * 2.6) as i32)
        .build_cartesian_2d(with_keys(xlo - pad_x, xhi + pad_x, 3), ylo..yhi)?;
    let xd = chart.as_coord_spec().x_spec().decades;
    let step = (yhi - ylo) / 4.0;
    let step = 10f64.powf(step.log10().floor());
    let xfmt = |v: &f64| log_tick_label(*v, xd);
    let yfmt = |v: &f64| linear_label(*v, step);
    chart
        .configure_mesh()
        .x_labels(3)
        .y_labels(4)
        .x_label_formatter(&xfmt)
        .y_label_formatter(&yfmt)
        .label_style(font)
        .bold_line_style(BLACK.mix(0.12).stroke_width(1))
        .light_line_style(BLACK.mix(0.0).stroke_width(0))
        .axis_style(INK.stroke_width(1))
        .set_all_tick_mark_size((st.tick * 0.25) as i32)
        .draw()?;
    chart.draw_series(std::iter::once(PathElement::new(
        inset.points.clone(),
        DATA.stroke_width(st.thin),
    )))?;
    let stride = inset.points.len().div_ceil(30).max(1);
    for (i, q) in inset.points.iter().enumerate() {
        if i % stride == 0 || i + 1 == inset.points.len() {
            let c = chart.backend_coord(q);
            draw_marker(root, 0, c, (st.marker * 3 / 4).max(2), DATA)?;
        }
    }
    Ok(())
}
