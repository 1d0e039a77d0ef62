//! The sensor figure (`sensor.png`): the recorded DN against distance, the expected DN with a
//! ±1σ band, the ADC full scale, the noise floor, and where saturation ends and SNR = 1.

use super::render_png;
use super::style::Sty;
use anyhow::Result;
use plotters::coord::Shift;
use plotters::prelude::*;

/// What the sensor figure shows.
#[derive(Debug, Clone)]
pub struct SensorPlot<'a> {
    /// Figure title.
    pub title: String,
    /// Camera distance to the body's centre per frame \[m\].
    pub distance_m: &'a [f64],
    /// One noisy sample per frame \[DN\].
    pub dn: &'a [f64],
    /// The expected DN per frame.
    pub dn_mean: &'a [f64],
    /// σ per frame in DN (noise_e / gain).
    pub sigma_dn: &'a [f64],
    /// The ADC's full scale \[DN\].
    pub full_scale_dn: f64,
    /// bias + the noise floor σ in DN.
    pub noise_floor_dn: f64,
    /// Distance where the centre pixel saturates \[m\], if reached.
    pub saturation_distance_m: Option<f64>,
    /// Distance where the SNR falls to 1 \[m\], if reached.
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
