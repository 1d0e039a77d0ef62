//! The convergence figure: relative error against wall time, one panel per regime.

use super::axes::{build_log_chart, configure_log_mesh, lg, log_range, rect_of};
use super::geom::{clip_segment, polylines, visible_points};
use super::legend::{draw_header, LegendItem, Swatch};
use super::panel::body_below;
use super::style::{draw_marker, method_style, Sty, GREY};
use super::text::slope_label;
use super::{render_png, render_svg};
use anyhow::Result;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// One method's convergence measurements.
#[derive(Debug, Clone, Default)]
pub struct ConvergenceSeries {
    /// Method name shown in the legend.
    pub method: String,
    /// Wall time per frame \[s\].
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

pub(super) fn draw_convergence<DB: DrawingBackend>(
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
                colour: method_style(m, i).0,
                width: st.line,
                dashed: false,
                marker: Some(method_style(m, i).1),
            },
            // Exact zeros are drawn at EXACT_FLOOR on the dashed "error = 0"
            // line, which says so; the legend keeps the method's own name (a zero
            // error can mean agreement with a reference of the same method).
            // the guide's slope goes in the legend, not over the data
            label: {
                let _ = exact;
                let mut slopes: Vec<f64> = panels
                    .iter()
                    .flat_map(|p| &p.series)
                    .filter(|s| &s.method == m)
                    .filter_map(|s| s.guide_slope.filter(|g| g.is_finite()))
                    .collect();
                slopes.dedup();
                match slopes.as_slice() {
                    [g] => format!("{m} (guide {})", slope_label(*g)),
                    _ => m.clone(),
                }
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

    // Shared ranges (the slopes are named in the legend, so no room is kept for labels).
    let xr = log_range(xs.iter().copied(), 0.05, 1.0);
    let yr = log_range(ys.iter().copied(), 0.06, 1.0);
    let _ = any_guide;

    let body = body_below(root, y, st);
    let areas = body.split_evenly((1, panels.len()));
    for (k, (area, panel)) in areas.iter().zip(panels).enumerate() {
        draw_convergence_panel(root, area, k, panel, (xr, yr), &method_index, st)?;
    }
    Ok(())
}

/// Panel `k` of the convergence figure on `area`, on the shared log10 ranges `(xr, yr)`:
/// the "error = 0" line, each method's guide, line and markers, and the slope labels.
fn draw_convergence_panel<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    area: &DrawingArea<DB, Shift>,
    k: usize,
    panel: &ConvergencePanel,
    (xr, yr): ((f64, f64), (f64, f64)),
    method_index: &dyn Fn(&str) -> usize,
    st: &Sty,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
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
        let (colour, mi) = method_style(&s.method, method_index(&s.method));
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
    Ok(())
}
