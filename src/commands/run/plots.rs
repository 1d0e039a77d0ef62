//! The run's figures: the frames kept for the plots ([`PlotSample`], filled as the frames
//! stream) and curve.png and curve.svg drawn from them (with a sensor, both gain the DN panel;
//! the DN figure alone, sensor.png, is the demo's: it would draw the same panel again).
//! Separate from the flow: it only turns a finished run into figures.

use super::record::RunReport;
use crate::camera::regime::Regime;
use crate::config::Plan;
use crate::output::plot::{self, CurvePlot};
use crate::output::OutputDir;
use anyhow::Result;

/// The frames kept for the plot.
#[derive(Default)]
pub(super) struct PlotSample {
    pub(super) distance: Vec<f64>,
    pub(super) time: Vec<f64>,
    pub(super) value: Vec<f64>,
    pub(super) exact: Vec<f64>,
    pub(super) regime: Vec<Regime>,
    /// With a sensor: (dn, dn_mean, σ in DN) per sampled frame.
    pub(super) sensor: Vec<(f64, f64, f64)>,
}

pub(super) fn write_plots(
    plan: &Plan,
    report: &RunReport,
    s: &PlotSample,
    out: &OutputDir,
) -> Result<()> {
    let exact = if plan.surface.uniform_radiance().is_some() {
        Some(s.exact.as_slice())
    } else {
        None
    };
    let surface = match plan.surface.uniform_radiance() {
        Some(radiance_w_m2_sr) => {
            format!(
                "uniform Moon, L₀ = {} W m⁻² sr⁻¹",
                crate::numeric::fmt::human(radiance_w_m2_sr)
            )
        }
        None => format!(
            "{} Moon, phase {}°",
            plan.surface.name(),
            plan.sun.map_or(0.0, |s| s.phase_angle_deg)
        ),
    };
    let dn: Vec<f64> = s.sensor.iter().map(|x| x.0).collect();
    let mean: Vec<f64> = s.sensor.iter().map(|x| x.1).collect();
    let sigma: Vec<f64> = s.sensor.iter().map(|x| x.2).collect();
    let series = match (&plan.sensor, &report.sensor) {
        (Some(sp), Some(sr)) => {
            let floor = sr
                .photon_transfer
                .noise_floor_e
                .unwrap_or_else(|| sp.noise_floor_var_e2(0.0).sqrt());
            Some(plot::DnSeries {
                dn: &dn,
                dn_mean: &mean,
                sigma_dn: &sigma,
                full_scale_dn: sp.full_scale_dn(),
                noise_floor_dn: sp.bias_dn as f64 + floor / sp.gain_e_per_dn,
                saturation_distance_m: sr.limits.saturation_distance_m,
                snr1_distance_m: sr.limits.snr1_distance_m,
            })
        }
        _ => None,
    };
    let p = CurvePlot {
        title: format!(
            "{}: {}, {} weighting",
            plan.name,
            surface,
            plan.camera.weighting.as_str()
        ),
        subtitle: format!(
            "f = {} mm, pixel pitch = {} µm, R = {} km — {}",
            plan.camera.focal_length_m * 1e3,
            plan.camera.pixel_pitch_m * 1e6,
            plan.radius_m / 1e3,
            report.integrator
        ),
        distance_m: &s.distance,
        time_s: &s.time,
        value: &s.value,
        exact,
        regime: &s.regime,
        radius_m: plan.radius_m,
        plateau_end_distance_m: report.plateau_end_distance_m,
        falloff_start_distance_m: report.falloff_start_distance_m,
        // shorter above a DN panel, where the panel is lower (the title names the pixel)
        value_label: if series.is_some() {
            "radiance [W m⁻² sr⁻¹]".into()
        } else {
            "centre-pixel radiance [W m⁻² sr⁻¹]".into()
        },
        secondary: plan
            .photometry
            .map(|p| ("luminance [cd m⁻²]".to_string(), p.luminous_efficacy_lm_w)),
        altitude_axis: plan.outputs.x_axis.altitude(
            s.distance.iter().copied().fold(f64::INFINITY, f64::min),
            plan.radius_m,
        ),
        plateau_inset: plan.sun.is_some(),
        sensor: series,
    };
    out.write("curve.png", &plot::curve_png(&p, 1600, 1000)?)?;
    out.write("curve.svg", plot::curve_svg(&p, 1600, 1000)?.as_bytes())?;
    Ok(())
}
