//! The curve figure: the centre-pixel radiance against d/R and against time.

use super::axes::{
    label_area_sizes, lg, log_range, secondary_axis, valid_secondary, y_label_budget, LogChart,
};
use super::geom::{box_hits, polylines, to_pixels, visible_points};
use super::inset::{draw_inset, inset_min_width, place_inset, Inset};
use super::legend::{draw_header, draw_legend, legend_layout, push_band_items, LegendItem, Swatch};
use super::panel::{
    body_below, boundary_vlines, draw_panel, draw_vlines, label_boundaries, regime_bands_x,
    split_panels, unit_radius, Band, PanelFrame, VLine,
};
use super::sensor::{dn_legend_items, draw_dn_panel, DnAxis, DnSeries};
use super::style::{draw_marker, Sty, DATA, EXACT, GREY, GUIDE};
use super::text::{boxed_text, draw_boxed_at, short_number, text_box};
use super::{render_png, render_svg};
use crate::camera::Regime;
use crate::pipeline::describe::{band_words, BandWords};
use anyhow::Result;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, VPos};

/// Everything the curve figure shows. Slices are per frame; if their lengths
/// differ, the shortest of `distance_m`, `time_s`, `value` and `regime` wins
/// (`exact` is used where it has a value).
#[derive(Debug, Clone)]
pub struct CurvePlot<'a> {
    /// Figure title, e.g. "lecture: uniform Moon, irradiance weighting".
    pub title: String,
    /// Second title line, e.g. "f = 50 mm, pitch = 10 µm, R = 1737.4 km".
    pub subtitle: String,
    /// Camera distance to the body's centre per frame \[m\].
    pub distance_m: &'a [f64],
    /// Time per frame \[s\]; `t <= 0` is skipped on the log time axis.
    pub time_s: &'a [f64],
    /// Pixel radiance per frame [W m⁻² sr⁻¹]; non-positive values are skipped.
    pub value: &'a [f64],
    /// Optional closed-form values per frame.
    pub exact: Option<&'a [f64]>,
    /// Regime per frame.
    pub regime: &'a [Regime],
    /// Body radius \[m\].
    pub radius_m: f64,
    /// Distance where the disk stops covering the pixel \[m\].
    pub plateau_end_distance_m: f64,
    /// Distance where the sphere is wholly inside the pixel \[m\].
    pub falloff_start_distance_m: f64,
    /// Label of the y axis.
    pub value_label: String,
    /// Optional right-hand axis of panel (a): `(label, factor)` with
    /// `secondary = value * factor`.
    pub secondary: Option<(String, f64)>,
    /// Panel (a) against the altitude d − R \[km\] (log) instead of d/R: near-surface
    /// frames then spread over the decades of altitude instead of a spike at d/R = 1.
    pub altitude_axis: bool,
    /// A linear-scale inset of the plateau frames on panel (a) (sunlit runs: their droop
    /// of 10–20 % is invisible on the log axis), placed where it covers no data.
    pub plateau_inset: bool,
    /// With a sensor: what the camera records, drawn as a DN panel below panel (a) with its
    /// key beside it.
    pub sensor: Option<DnSeries<'a>>,
}

/// Renders the curve figure as PNG bytes.
pub fn curve_png(p: &CurvePlot, width: u32, height: u32) -> Result<Vec<u8>> {
    render_png(width, height, |root, st| draw_curve(root, p, st))
}

/// Renders the curve figure as an SVG document.
pub fn curve_svg(p: &CurvePlot, width: u32, height: u32) -> Result<String> {
    render_svg(width, height, |root, st| draw_curve(root, p, st))
}

/// One panel of the curve figure, everything in log10 space.
struct CurvePanel {
    pub(super) frame: PanelFrame,
    pub(super) data: Vec<Option<(f64, f64)>>,
    pub(super) exact: Vec<Option<(f64, f64)>>,
    pub(super) guide: Vec<Option<(f64, f64)>>,
    /// Shown when no frame is visible on the log axes.
    pub(super) empty_note: &'static str,
    /// A linear-scale inset, drawn where it covers no curve or label.
    pub(super) inset: Option<Inset>,
}

struct CurveData {
    pub(super) d_r: Vec<f64>,
    /// Distance to the centre \[m\].
    pub(super) d_m: Vec<f64>,
    pub(super) t: Vec<f64>,
    pub(super) v: Vec<f64>,
    pub(super) ex: Vec<f64>,
    pub(super) reg: Vec<Regime>,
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
        d_m: p.distance_m[..n].to_vec(),
        t: p.time_s[..n].to_vec(),
        v: p.value[..n].to_vec(),
        ex: (0..n)
            .map(|i| p.exact.and_then(|e| e.get(i).copied()).unwrap_or(f64::NAN))
            .collect(),
        reg: p.regime[..n].to_vec(),
    }
}

/// The altitude d − R in km of a camera `d_m` from the centre of a body of radius `r_m`.
/// The subtraction is exact for r ≤ d ≤ 2r (Sterbenz) and correctly rounded beyond: no
/// digit of d is lost to cancellation near the surface.
pub(super) fn altitude_km(d_m: f64, r_m: f64) -> f64 {
    (d_m - r_m) / 1e3
}

/// What the curve does over each regime's frames (pipeline/describe.rs), as the figure's
/// legend says it: the words are derived from the very points the figure draws, so each
/// carries a `holds` check against them.
pub fn curve_band_words(p: &CurvePlot) -> Vec<BandWords> {
    let c = collect_curve(p);
    band_words(&c.d_r, &c.v, &c.reg)
}

/// Time at which the regime changes between frames i-1 and i, interpolated
/// at the transition distance when it lies between the two frames.
fn boundary_time(c: &CurveData, i: usize, pe_r: f64, fs_r: f64) -> Option<f64> {
    let (a, b) = (c.reg[i - 1], c.reg[i]);
    let pair = |x, y| (a == x && b == y) || (a == y && b == x);
    let dist = if pair(Regime::Plateau, Regime::Transition) {
        Some(pe_r)
    } else if pair(Regime::Transition, Regime::Falloff) {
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

/// The regime bands and boundary lines of the time panel (x range `xr` in log10 t): each
/// regime change between two frames is placed at its interpolated time.
fn time_bands(
    c: &CurveData,
    xb: &[Option<f64>],
    xr_b: (f64, f64),
    (pe_r, fs_r): (f64, f64),
) -> (Vec<Band>, Vec<VLine>) {
    let n = c.v.len();
    let mut bounds: Vec<(f64, Regime, Regime)> = Vec::new();
    for i in 1..n {
        if c.reg[i] != c.reg[i - 1] {
            if let Some(t) = boundary_time(c, i, pe_r, fs_r).and_then(lg) {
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
        .map(|(x, _, _)| (*x, format!("t = {} s", short_number(10f64.powf(*x)))))
        .collect();
    (bands_b, vlines_b)
}

/// The curve figure's legend: the simulation, the closed form and the guide when drawn, and
/// the regimes shown by either panel.
fn curve_legend(
    has_exact: bool,
    has_guide: bool,
    panels: [&CurvePanel; 2],
    words: &[BandWords],
    st: &Sty,
) -> Vec<LegendItem> {
    let mut items = vec![LegendItem {
        swatch: Swatch::Line {
            colour: DATA,
            width: st.line,
            dashed: false,
            marker: Some(0),
        },
        label: "simulation".to_string(),
    }];
    if has_exact {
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
    if has_guide {
        items.push(LegendItem {
            swatch: Swatch::Wide(GUIDE),
            label: "∝ d⁻² guide".to_string(),
        });
    }
    push_band_items(
        &mut items,
        panels[0]
            .frame
            .bands
            .iter()
            .chain(panels[1].frame.bands.iter()),
        words,
    );
    items
}

/// The two panels side by side on a wide `body`, else stacked with their plot areas aligned.
fn draw_curve_panels<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    body: &DrawingArea<DB, Shift>,
    panel_a: &CurvePanel,
    panel_b: &CurvePanel,
    st: &Sty,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let (pa, pb, stacked) = split_panels(body);
    if !stacked {
        draw_curve_panel(root, &pa, panel_a, st)?;
        draw_curve_panel(root, &pb, panel_b, st)?;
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
        draw_curve_panel(root, &pa, panel_a, st)?;
        draw_curve_panel(root, &pb.margin(0, 0, 0, right), panel_b, st)?;
    }
    Ok(())
}

pub(super) fn draw_curve<DB: DrawingBackend>(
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
    let guide_anchor = (n > 0 && c.reg[n - 1] == Regime::Falloff)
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

    // Panel (a): distance, as d/R or as the altitude d − R in km. d − R is exact for
    // R ≤ d ≤ 2R (Sterbenz) and correctly rounded beyond, so the altitude keeps every digit
    // the distance has (no cancellation); only d itself carries its rounding.
    let alt_km = |d_m: f64| altitude_km(d_m, r);
    let to_x = |d_r: f64, d_m: f64| {
        if p.altitude_axis {
            lg(alt_km(d_m))
        } else {
            lg(d_r)
        }
    };
    let xa: Vec<Option<f64>> = (0..n).map(|i| to_x(c.d_r[i], c.d_m[i])).collect();
    let xr_a = log_range(xa.iter().flatten().copied(), 0.03, 1.0);
    let (bx_pe, bx_fs) = if p.altitude_axis {
        (
            alt_km(p.plateau_end_distance_m),
            alt_km(p.falloff_start_distance_m),
        )
    } else {
        (pe_r, fs_r)
    };
    let (xpe, xfs) = (lg(bx_pe), lg(bx_fs));
    let vlines_a = boundary_vlines(
        [(xpe, bx_pe), (xfs, bx_fs)],
        xr_a,
        if p.altitude_axis {
            ("h", " km")
        } else {
            ("d/R", "")
        },
    );
    let pt = |x: Option<f64>, v: f64| x.zip(lg(v));
    // the guide at the boundary where it starts and at every frame beyond it (a straight
    // line against d/R, bending towards one against d − R near the surface)
    let guide_a: Vec<Option<(f64, f64)>> = match (guide_anchor, guide_from) {
        (Some((da, _)), g) => {
            let start = g
                .map(|g| 10f64.powf(g))
                .filter(|d0| *d0 < da)
                .map(|d0| to_x(d0, d0 * r).zip(guide_val(d0).and_then(lg)));
            start
                .into_iter()
                .chain(
                    (0..n)
                        .filter(|&i| lg(c.d_r[i]).is_some_and(|l| g.is_none_or(|g| l >= g)))
                        .map(|i| xa[i].zip(guide_val(c.d_r[i]).and_then(lg))),
                )
                .collect()
        }
        (None, _) => Vec::new(),
    };
    let panel_a = CurvePanel {
        frame: PanelFrame {
            caption: None,
            x_label: if p.altitude_axis {
                "altitude above the surface d − R [km]".to_string()
            } else {
                "distance to centre d / R".to_string()
            },
            y_label: p.value_label.clone(),
            xr: xr_a,
            yr,
            bands: regime_bands_x(xr_a, xpe, xfs),
            vlines: vlines_a,
            secondary: valid_secondary(&p.secondary),
        },
        data: (0..n).map(|i| pt(xa[i], c.v[i])).collect(),
        exact: (0..n).map(|i| pt(xa[i], c.ex[i])).collect(),
        guide: guide_a,
        empty_note: "no frame with d > 0 and a positive value",
        inset: p.plateau_inset.then(|| plateau_inset(&c, &xa)).flatten(),
    };

    // Panel (b): time.
    let xb: Vec<Option<f64>> = c.t.iter().map(|t| lg(*t)).collect();
    let xr_b = log_range(xb.iter().flatten().copied(), 0.03, 1.0);
    let (bands_b, vlines_b) = time_bands(&c, &xb, xr_b, (pe_r, fs_r));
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
        inset: None,
    };

    // Header: titles and one legend for both panels.
    let has_exact = c.ex.iter().any(|v| lg(*v).is_some());
    let words = band_words(&c.d_r, &c.v, &c.reg);
    let items = curve_legend(
        has_exact,
        guide_anchor.is_some(),
        [&panel_a, &panel_b],
        &words,
        st,
    );
    let y = draw_header(root, &p.title, &p.subtitle, &items, st)?;

    let body = body_below(root, y, st);
    let Some(sensor) = &p.sensor else {
        return draw_curve_panels(root, &body, &panel_a, &panel_b, st);
    };
    // with a sensor: the radiance panels above, the DN panel below panel (a) on its x axis,
    // and the DN panel's key beside it
    let (bw, bh) = body.dim_in_pixel();
    let (top, bottom) = body.split_vertically((f64::from(bh) * 0.6) as i32);
    draw_curve_panels(root, &top, &panel_a, &panel_b, st)?;
    let (left, right) = bottom.split_horizontally(bw as i32 / 2);
    let of_distance = |d: f64| {
        to_x(d / r, d).map(|x| {
            let words = if p.altitude_axis {
                format!("h = {} km", short_number(alt_km(d)))
            } else {
                format!("d/R = {}", short_number(d / r))
            };
            (x, words)
        })
    };
    let axis = DnAxis {
        x: xa.clone(),
        xr: xr_a,
        label: panel_a.frame.x_label.clone(),
        of_distance: &of_distance,
    };
    draw_dn_panel(root, &left, sensor, &axis, st)?;
    let items = dn_legend_items(sensor, &axis, st);
    let (rows, row_h) = legend_layout(root, &items, 1, st)?;
    let (x0, y0) = right.get_base_pixel();
    for (k, row) in rows.iter().enumerate() {
        let w = row.iter().map(|(_, w)| *w).sum::<i32>();
        let top = y0 + st.pad + k as i32 * row_h;
        draw_legend(
            root,
            std::slice::from_ref(row),
            row_h,
            (x0 + st.pad, top, w),
            st,
        )?;
    }
    Ok(())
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
    placed.extend(label_guide(
        root,
        chart,
        pl,
        rect,
        &guide_lines,
        &px_lines,
        st,
    )?);

    let placed = label_boundaries(root, chart, &pl.frame.vlines, rect, &px_lines, placed, st)?;

    if let Some(inset) = &pl.inset {
        let plot = [
            pxr.start,
            pyr.start,
            pxr.end - pxr.start,
            pyr.end - pyr.start,
        ];
        let vl: Vec<Vec<(f64, f64)>> = pl
            .frame
            .vlines
            .iter()
            .map(|(x, _)| to_pixels(chart, &[(*x, rect.2), (*x, rect.3)]))
            .collect();
        let all: Vec<Vec<(f64, f64)>> = px_lines.iter().chain(vl.iter()).cloned().collect();
        // off the curves and the boundary lines if it can be, else off the curves only
        let min_w = inset_min_width(root, inset, st)?;
        let at = place_inset(plot, &all, &placed, st.pad / 2, min_w)
            .or_else(|| place_inset(plot, &px_lines, &placed, st.pad / 2, min_w));
        if let Some(b) = at {
            draw_inset(root, b, inset, st)?;
        }
    }
    Ok(())
}

/// The inset of the plateau frames: panel (a)'s x, the value over the first plateau frame's
/// on a linear scale. None with fewer than two plateau frames.
fn plateau_inset(c: &CurveData, xa: &[Option<f64>]) -> Option<Inset> {
    let idx: Vec<usize> = (0..c.v.len())
        .filter(|&i| c.reg[i] == Regime::Plateau && xa[i].is_some() && c.v[i].is_finite())
        .collect();
    let first = c.v[*idx.first()?];
    if idx.len() < 2 || first.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
        return None;
    }
    // only where the log axis hides what the plateau does: a droop (a factor under 2); a
    // rise by decades shows on the log axis itself
    let (lo, hi) = idx.iter().fold((f64::INFINITY, 0.0f64), |(a, b), &i| {
        (a.min(c.v[i]), b.max(c.v[i]))
    });
    if !(lo > 0.0 && hi < 2.0 * lo) {
        return None;
    }
    Some(Inset {
        caption: "plateau, linear: ÷ first frame".to_string(),
        points: idx
            .iter()
            .filter_map(|&i| xa[i].map(|x| (x, c.v[i] / first)))
            .collect(),
    })
}

/// Places the guide's "∝ d⁻²" label beside the middle of the longest guide line, on its upper
/// side and off the curves and boundary lines; returns its box when drawn.
fn label_guide<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    chart: &LogChart<DB>,
    pl: &CurvePanel,
    rect: (f64, f64, f64, f64),
    guide_lines: &[Vec<(f64, f64)>],
    px_lines: &[Vec<(f64, f64)>],
    st: &Sty,
) -> Result<Option<[i32; 4]>>
where
    DB::ErrorType: 'static,
{
    let (pxr, pyr) = chart.plotting_area().get_pixel_range();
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
            return Ok(None);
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
                let cost = (box_hits(&b, px_lines, 2) + box_hits(&b, &px_vlines, 2)) * 10 + moved;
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
            return Ok(Some(b));
        }
    }
    Ok(None)
}
