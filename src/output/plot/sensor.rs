//! What the camera records, in DN: the expected DN with a ±1σ band, one noisy sample per
//! frame, the ADC full scale, the noise floor, and where saturation ends and SNR = 1. One
//! panel ([`draw_dn_panel`]) and its key ([`dn_legend_items`]), drawn alone as `sensor.png`
//! (by `lunacam demo`) and below the radiance panel of curve.png and curve.svg (`lunacam run`).

use super::axes::{house_mesh, with_keys};
use super::geom::m4_thin;
use super::glyphs::FastHasher;
use super::legend::{draw_header, LegendItem, Swatch};
use super::panel::body_below;
use super::render_png;
use super::style::{Sty, INK};
use super::text::{fit_size, log_tick_label, short_number};
use anyhow::Result;
use plotters::coord::Shift;
use plotters::element::{Drawable, PointCollection};
use plotters::prelude::*;
use plotters::style::{FontStyle, SizeDesc};
use plotters_backend::{BackendCoord, DrawingErrorKind};

/// The band of ±1σ around the expected DN.
const BAND: RGBColor = RGBColor(180, 200, 240);
/// The expected DN.
const MEAN: RGBColor = RGBColor(30, 60, 160);
/// The ADC's full scale.
const FULL: RGBColor = RGBColor(200, 30, 30);
/// The noise floor.
const FLOOR: RGBColor = RGBColor(120, 120, 120);
/// Where saturation ends.
const SATURATION: RGBColor = RGBColor(200, 120, 0);
/// Where the SNR falls to 1.
const SNR1: RGBColor = RGBColor(0, 140, 60);

/// The recorded values of a run with a sensor, per frame (the slices are as long as the
/// frames they go with; the shortest wins).
#[derive(Debug, Clone, Copy)]
pub struct DnSeries<'a> {
    /// One noisy sample per frame \[DN\].
    pub dn: &'a [f64],
    /// The expected DN per frame.
    pub dn_mean: &'a [f64],
    /// σ per frame in DN (noise_e / gain).
    pub sigma_dn: &'a [f64],
    /// The ADC's full scale, 2^bits − 1 \[DN\].
    pub full_scale_dn: f64,
    /// bias + the noise floor σ in DN.
    pub noise_floor_dn: f64,
    /// Distance where the centre pixel stops saturating \[m\], if reached.
    pub saturation_distance_m: Option<f64>,
    /// Distance where the SNR falls to 1 \[m\], if reached.
    pub snr1_distance_m: Option<f64>,
}

/// What the sensor figure shows.
#[derive(Debug, Clone)]
pub struct SensorPlot<'a> {
    /// Figure title.
    pub title: String,
    /// Camera distance to the body's centre per frame \[m\].
    pub distance_m: &'a [f64],
    /// The recorded values.
    pub dn: DnSeries<'a>,
}

/// Renders the sensor figure as PNG bytes.
pub fn sensor_png(p: &SensorPlot, width: u32, height: u32) -> Result<Vec<u8>> {
    render_png(width, height, |root, st| draw_sensor(root, p, st))
}

/// The x axis of a DN panel: log10 x per frame, its range and label, and how a distance
/// maps onto it (for the saturation and SNR = 1 lines).
pub(super) struct DnAxis<'f> {
    /// log10 x per frame (None: not drawn).
    pub(super) x: Vec<Option<f64>>,
    /// The range in log10 x.
    pub(super) xr: (f64, f64),
    /// The axis label.
    pub(super) label: String,
    /// log10 x of a distance \[m\], and the distance in the axis's words ("d = 2.2×10¹⁰ m").
    pub(super) of_distance: &'f dyn Fn(f64) -> Option<(f64, String)>,
}

/// The DN panel's key: band, mean, samples, full scale and noise floor with their values,
/// and where saturation ends and SNR = 1 (in the axis's words) when inside the axis.
pub(super) fn dn_legend_items(s: &DnSeries, axis: &DnAxis, st: &Sty) -> Vec<LegendItem> {
    let line = |colour, label: String| LegendItem {
        swatch: Swatch::Line {
            colour,
            width: st.line,
            dashed: false,
            marker: None,
        },
        label,
    };
    let mut items = vec![
        LegendItem {
            swatch: Swatch::Band(BAND),
            label: "expected DN ± 1σ".into(),
        },
        LegendItem {
            swatch: Swatch::Line {
                colour: INK,
                width: 0,
                dashed: false,
                marker: Some(0),
            },
            label: "recorded dn (one noisy sample a frame)".into(),
        },
        line(
            FULL,
            format!("full scale {} DN", short_number(s.full_scale_dn)),
        ),
        line(
            FLOOR,
            format!(
                "noise floor {} DN (bias + 1σ)",
                short_number(s.noise_floor_dn)
            ),
        ),
    ];
    for (d, what, colour) in [
        (s.saturation_distance_m, "saturated until", SATURATION),
        (s.snr1_distance_m, "SNR = 1 at", SNR1),
    ] {
        if let Some((x, words)) = d.and_then(|d| (axis.of_distance)(d)) {
            if x > axis.xr.0 && x < axis.xr.1 {
                items.push(line(colour, format!("{what} {words}")));
            }
        }
    }
    items
}

/// One DN panel on `area`: log x (the figure's own axis), linear DN from 0 to just above
/// full scale.
pub(super) fn draw_dn_panel<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    area: &DrawingArea<DB, Shift>,
    s: &DnSeries,
    axis: &DnAxis,
    st: &Sty,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let n = axis
        .x
        .len()
        .min(s.dn.len())
        .min(s.dn_mean.len())
        .min(s.sigma_dn.len());
    let ymax = s.full_scale_dn * 1.06;
    let (xlo, xhi) = axis.xr;
    let (aw, ah) = area.dim_in_pixel();
    let y_desc = "recorded value [DN]";
    let desc = fit_size(
        root,
        y_desc,
        st.axis,
        FontStyle::Normal,
        (f64::from(ah) * 0.8) as i32,
    )?;
    let max_x = (f64::from(aw) / (st.tick * 4.0)).clamp(2.0, 12.0) as usize;
    let mut chart = ChartBuilder::on(area)
        .margin_top(st.pad / 2)
        .margin_bottom(st.pad / 2)
        .margin_left(st.pad)
        .margin_right(st.pad)
        .x_label_area_size((st.tick * 1.5 + st.axis * 1.6) as i32)
        .y_label_area_size((st.tick * 2.6 + desc * 1.6) as i32)
        .build_cartesian_2d(with_keys(xlo, xhi, max_x), 0.0..ymax)?;
    let xd = chart.as_coord_spec().x_spec().decades;
    let xfmt = |v: &f64| log_tick_label(*v, xd);
    let yfmt = |v: &f64| format!("{v:.0}");
    let mut mesh = chart.configure_mesh();
    mesh.x_desc(axis.label.as_str())
        .y_desc(y_desc)
        .x_label_formatter(&xfmt)
        .y_label_formatter(&yfmt)
        .y_labels(((f64::from(ah) / (st.tick * 2.2)) as usize).clamp(3, 8));
    house_mesh(&mut mesh, desc, st).draw()?;
    let idx: Vec<(usize, f64)> = (0..n).filter_map(|i| axis.x[i].map(|x| (i, x))).collect();
    if idx.is_empty() {
        return Ok(());
    }
    // The band's edges and the mean line as the rasteriser needs them: a long run's 4000
    // plotted frames over a panel some 600 pixels wide keep about two points a pixel column
    // (M4, [`m4_thin`]), which the polygon filler and the line drawer would otherwise walk
    // vertex by vertex (and curve.svg would list).
    let columns: Vec<i32> = idx
        .iter()
        .map(|&(_, x)| chart.backend_coord(&(x, 0.0)).0)
        .collect();
    let edge = |sign: f64| -> Vec<(f64, f64)> {
        let e: Vec<(f64, f64)> = idx
            .iter()
            .map(|&(i, x)| (x, (s.dn_mean[i] + sign * s.sigma_dn[i]).clamp(0.0, ymax)))
            .collect();
        m4_thin(&e, &columns)
    };
    let mut band = edge(1.0);
    band.extend(edge(-1.0).into_iter().rev());
    let mean: Vec<(f64, f64)> = idx
        .iter()
        .map(|&(i, x)| (x, s.dn_mean[i].min(ymax)))
        .collect();
    let mean = m4_thin(&mean, &columns);
    chart.draw_series(std::iter::once(Polygon::new(band, BAND.mix(0.7).filled())))?;
    for (y, colour) in [(s.full_scale_dn, FULL), (s.noise_floor_dn, FLOOR)] {
        chart.draw_series(std::iter::once(PathElement::new(
            vec![(xlo, y), (xhi, y)],
            colour.stroke_width(st.thin),
        )))?;
    }
    for (d, colour) in [
        (s.saturation_distance_m, SATURATION),
        (s.snr1_distance_m, SNR1),
    ] {
        if let Some((x, _)) = d.and_then(|d| (axis.of_distance)(d)) {
            if x > xlo && x < xhi {
                chart.draw_series(std::iter::once(PathElement::new(
                    vec![(x, 0.0), (x, ymax)],
                    colour.stroke_width(st.thin),
                )))?;
            }
        }
    }
    chart.draw_series(std::iter::once(PathElement::new(
        mean,
        MEAN.stroke_width(st.line),
    )))?;
    // One dot per pixel it lands on: of a long run's 4000 plotted frames most fall on a pixel
    // already dotted (the saturated plateau's frames at 4095 DN, neighbours in log d), and an
    // identical opaque dot drawn there again adds only another pass of its anti-aliased rim,
    // at the cost of a whole circle in curve.png and an element in curve.svg.
    // The dots are one element ([`Dots`]): the circles plotters' `Circle` elements would draw,
    // in the same order, without an element, a translation and a borrow of the backend each.
    let r = (st.marker / 2).max(2);
    chart.draw_series(std::iter::once(Dots {
        points: idx
            .iter()
            .map(|&(i, x)| (x, s.dn[i].clamp(0.0, ymax)))
            .collect(),
        radius: r,
        style: INK.filled(),
    }))?;
    Ok(())
}

/// Filled circles of one radius and style at `points`, one per pixel: what
/// `Circle::new(p, radius, style)` draws for each point whose pixel no earlier point took.
struct Dots {
    points: Vec<(f64, f64)>,
    radius: i32,
    style: ShapeStyle,
}

impl<'a> PointCollection<'a, (f64, f64)> for &'a Dots {
    type Point = &'a (f64, f64);
    type IntoIter = &'a [(f64, f64)];
    fn point_iter(self) -> Self::IntoIter {
        &self.points
    }
}

impl<DB: DrawingBackend> Drawable<DB> for Dots {
    fn draw<I: Iterator<Item = BackendCoord>>(
        &self,
        points: I,
        backend: &mut DB,
        ps: (u32, u32),
    ) -> Result<(), DrawingErrorKind<DB::ErrorType>> {
        // `Circle::draw`: the size in pixels, the style's fill; the set of dotted pixels hashed
        // Fx-style ([`FastHasher`]: SipHash cost a hundred instructions a dot)
        let size = self.radius.in_pixels(&ps).max(0) as u32;
        let mut dotted: std::collections::HashSet<
            BackendCoord,
            std::hash::BuildHasherDefault<FastHasher>,
        > = std::collections::HashSet::with_capacity_and_hasher(
            self.points.len(),
            Default::default(),
        );
        for p in points {
            if dotted.insert(p) {
                backend.draw_circle(p, size, &self.style, self.style.filled)?;
            }
        }
        Ok(())
    }
}

/// `sensor.png`: the title and the key, then the DN panel against the distance.
fn draw_sensor<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    p: &SensorPlot,
    st: &Sty,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let lg = super::axes::lg;
    let x: Vec<Option<f64>> = p.distance_m.iter().map(|d| lg(*d)).collect();
    let xr = super::axes::log_range(x.iter().flatten().copied(), 0.02, 1.0);
    let of_distance = |d: f64| lg(d).map(|x| (x, format!("d = {} m", short_number(d))));
    let axis = DnAxis {
        x,
        xr,
        label: "camera distance from the Moon's centre d [m]".into(),
        of_distance: &of_distance,
    };
    let items = dn_legend_items(&p.dn, &axis, st);
    let y = draw_header(root, &p.title, "", &items, st)?;
    draw_dn_panel(root, &body_below(root, y, st), &p.dn, &axis, st)
}
