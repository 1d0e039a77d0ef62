//! The model comparison figure: every surface model's curve, and a plateau close-up.

use super::axes::{lg, log_range, valid_secondary, LogChart};
use super::geom::{polylines, to_pixels, visible_points};
use super::legend::{draw_header, push_regime_items, LegendItem, Swatch};
use super::panel::{
    body_below, boundary_vlines, draw_panel, draw_vlines, label_boundaries, regime_bands_x,
    split_panels, unit_radius, PanelFrame,
};
use super::style::{draw_marker, Sty, PALETTE};
use super::{render_png, render_svg};
use crate::camera::Regime;
use anyhow::Result;
use plotters::coord::Shift;
use plotters::prelude::*;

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
    /// Figure title.
    pub title: String,
    /// Line under the title.
    pub subtitle: String,
    /// Camera distance to the body's centre per frame \[m\] (shared by the models).
    pub distance_m: &'a [f64],
    /// Regime per frame (geometry only, so shared by the models).
    pub regime: &'a [Regime],
    /// One series per model.
    pub series: Vec<CompareSeries<'a>>,
    /// Body radius R \[m\] (the x axis is d/R).
    pub radius_m: f64,
    /// Distance where the plateau ends \[m\].
    pub plateau_end_distance_m: f64,
    /// Distance where the falloff starts \[m\].
    pub falloff_start_distance_m: f64,
    /// Label of the value axis.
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
    pub(super) frame: PanelFrame,
    /// One point sequence per model.
    pub(super) lines: Vec<Vec<Option<(f64, f64)>>>,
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
    let vlines = |xr: (f64, f64)| boundary_vlines([(lpe, pe_r), (lfs, fs_r)], xr, ("d/R", ""));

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
    let near: Vec<usize> = (0..n).filter(|&i| p.regime[i] != Regime::Falloff).collect();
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
    )?;
    Ok(())
}

// ---------------------------------------------------------------------------
