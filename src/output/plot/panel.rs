//! Log-log panels: the frame every panel has (axes, regime bands, boundary lines, right
//! axis), the figure layout below the header, and the boundary labels.

use super::axes::{
    axis_desc_size, build_log_chart, configure_log_mesh, rect_of, secondary_axis, with_keys,
    y_label_budget, LogChart,
};
use super::geom::{box_hits, boxes_overlap};
use super::style::{regime_colour, Sty, GREY, INK};
use super::text::{draw_boxed_at, log_tick_label, short_number, text_box};
use crate::camera::Regime;
use anyhow::Result;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, VPos};

/// A background band `(x0, x1, regime)` in log10 space.
pub(super) type Band = (f64, f64, Regime);
/// A vertical boundary line `(x, label)` in log10 space.
pub(super) type VLine = (f64, String);

/// What every log-log panel has: axes, regime bands and boundary lines, optional right axis.
pub(super) struct PanelFrame {
    pub(super) caption: Option<String>,
    pub(super) x_label: String,
    pub(super) y_label: String,
    pub(super) xr: (f64, f64),
    pub(super) yr: (f64, f64),
    /// Background bands (x0, x1, regime), already ordered.
    pub(super) bands: Vec<(f64, f64, Regime)>,
    /// Vertical boundary lines (x, label).
    pub(super) vlines: Vec<(f64, String)>,
    /// Optional right-hand axis `(label, factor)`.
    pub(super) secondary: Option<(String, f64)>,
}

pub(super) fn regime_bands_x(
    xr: (f64, f64),
    pe: Option<f64>,
    fs: Option<f64>,
) -> Vec<(f64, f64, Regime)> {
    let (lo, hi) = xr;
    let (a, b) = match (pe, fs) {
        (Some(a), Some(b)) => (a.min(b), a.max(b)),
        (Some(a), None) => (a, a),
        (None, Some(b)) => (b, b),
        (None, None) => return Vec::new(),
    };
    [
        (lo, a.min(hi), Regime::Plateau),
        (a.max(lo), b.min(hi), Regime::Transition),
        (b.max(lo), hi, Regime::Falloff),
    ]
    .into_iter()
    .filter(|(x0, x1, _)| x1 > x0)
    .collect()
}

/// A positive, finite body radius, else 1 (distances are shown in units of it).
pub(super) fn unit_radius(r: f64) -> f64 {
    if r.is_finite() && r > 0.0 {
        r
    } else {
        1.0
    }
}

/// Vertical lines at the regime boundaries `(log10 x, x)` that lie inside `xr`, in order,
/// labelled `"{name} = {x}{unit}"` (e.g. "d/R = 7071", "h = 1.2×10⁷ km").
pub(super) fn boundary_vlines(
    bounds: [(Option<f64>, f64); 2],
    xr: (f64, f64),
    (name, unit): (&str, &str),
) -> Vec<(f64, String)> {
    let mut v: Vec<(f64, String)> = bounds
        .into_iter()
        .filter_map(|(l, d)| l.map(|l| (l, format!("{name} = {}{unit}", short_number(d)))))
        .filter(|(l, _)| *l > xr.0 && *l < xr.1)
        .collect();
    v.sort_by(|a, b| a.0.total_cmp(&b.0));
    v
}

/// The figure's area below a header that ends at `y`.
pub(super) fn body_below<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    y: i32,
    st: &Sty,
) -> DrawingArea<DB, Shift> {
    let h = root.dim_in_pixel().1 as i32;
    root.margin(y.min(h / 2), st.pad / 2, st.pad / 2, st.pad)
}

/// Two panels side by side on a wide `body`, else stacked; the flag says stacked.
pub(super) fn split_panels<DB: DrawingBackend>(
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

/// One log-log panel on `area`: builds the chart, attaches the optional right-hand axis, draws
/// the regime bands and the mesh, lets `body` draw into the chart (given its rectangle in log10
/// space), then draws the right-hand axis.
pub(super) fn draw_panel<'a, DB: DrawingBackend>(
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
pub(super) fn draw_bands_and_mesh<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    chart: &mut LogChart<DB>,
    bands: &[(f64, f64, Regime)],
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
            regime_colour(*rg).filled(),
        )))?;
    }
    configure_log_mesh(root, chart, x_label, y_label, st)?;
    Ok(rect)
}

/// Dashed vertical lines at the regime boundaries.
pub(super) fn draw_vlines<DB: DrawingBackend>(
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

/// Labels the regime-boundary lines (when there are few enough to read); returns `placed`
/// with the labels' boxes added.
pub(super) fn label_boundaries<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    chart: &LogChart<DB>,
    vlines: &[(f64, String)],
    rect: (f64, f64, f64, f64),
    px_lines: &[Vec<(f64, f64)>],
    mut placed: Vec<[i32; 4]>,
    st: &Sty,
) -> Result<Vec<[i32; 4]>>
where
    DB::ErrorType: 'static,
{
    if vlines.len() > 4 {
        return Ok(placed);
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
    Ok(placed)
}
