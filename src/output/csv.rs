//! curve.csv: one row per frame, full f64 precision in shortest round-trip form.

use crate::numeric::fmt::fmt_f64;
use crate::pipeline::sequence::FrameRecord;
use std::io::Write;

/// The header, with `exact_w_m2_sr` only where the scene has a closed form, and the photometric
/// columns `luminance_cd_m2`, `body_illuminance_lux` only with photometry (new columns go last).
pub fn header(with_exact: bool, photometry: bool) -> String {
    let mut h = String::from(
        "frame,time_s,distance_m,angular_radius_rad,regime,radiance_w_m2_sr,error_estimate_w_m2_sr",
    );
    if with_exact {
        h.push_str(",exact_w_m2_sr");
    }
    h.push_str(",evaluations,body_irradiance_w_m2");
    if photometry {
        h.push_str(",luminance_cd_m2,body_illuminance_lux");
    }
    h.push('\n');
    h
}

/// One row; `efficacy_lm_w` (K) turns radiance into luminance and irradiance into illuminance.
pub fn row(r: &FrameRecord, with_exact: bool, efficacy_lm_w: Option<f64>) -> String {
    let mut s = format!(
        "{},{},{},{},{},{},{}",
        r.frame,
        fmt_f64(r.time_s),
        fmt_f64(r.distance_m),
        fmt_f64(r.angular_radius_rad),
        r.regime.as_str(),
        fmt_f64(r.pixel.value),
        fmt_f64(r.pixel.error),
    );
    if with_exact {
        s.push(',');
        s.push_str(&r.exact.map(fmt_f64).unwrap_or_default());
    }
    s.push(',');
    s.push_str(&r.pixel.evaluations.to_string());
    s.push(',');
    s.push_str(&fmt_f64(r.body_irradiance.value));
    if let Some(k) = efficacy_lm_w {
        s.push(',');
        s.push_str(&fmt_f64(k * r.pixel.value));
        s.push(',');
        s.push_str(&fmt_f64(k * r.body_irradiance.value));
    }
    s.push('\n');
    s
}

/// A buffered streaming writer of curve.csv.
pub struct CurveWriter<W: Write> {
    out: std::io::BufWriter<W>,
    with_exact: bool,
    efficacy_lm_w: Option<f64>,
}

impl<W: Write> CurveWriter<W> {
    /// Continue a curve whose header (and some rows) are already written.
    pub fn append(w: W, with_exact: bool, efficacy_lm_w: Option<f64>) -> Self {
        CurveWriter {
            out: std::io::BufWriter::with_capacity(1 << 16, w),
            with_exact,
            efficacy_lm_w,
        }
    }

    pub fn new(w: W, with_exact: bool, efficacy_lm_w: Option<f64>) -> std::io::Result<Self> {
        let mut out = std::io::BufWriter::with_capacity(1 << 16, w);
        out.write_all(header(with_exact, efficacy_lm_w.is_some()).as_bytes())?;
        Ok(CurveWriter {
            out,
            with_exact,
            efficacy_lm_w,
        })
    }
    pub fn write(&mut self, r: &FrameRecord) -> std::io::Result<()> {
        self.out
            .write_all(row(r, self.with_exact, self.efficacy_lm_w).as_bytes())
    }
    pub fn finish(mut self) -> std::io::Result<()> {
        self.out.flush()?;
        self.out.get_mut().flush()
    }
}

/// Read back a row written by [`row`] (for `--resume`), by the header's column names;
/// columns it does not know are ignored. `tolerance` decides whether an adaptive frame had
/// converged (its error estimate within tolerance × value), which the CSV does not store.
pub fn parse_row(header: &[&str], line: &str, tolerance: f64) -> Option<FrameRecord> {
    use crate::camera::regime::Regime;
    let cells: Vec<&str> = line.split(',').collect();
    if cells.len() != header.len() {
        return None;
    }
    let get = |name: &str| header.iter().position(|h| *h == name).map(|i| cells[i]);
    let num = |name: &str| get(name).and_then(|c| c.parse::<f64>().ok());
    let regime = match get("regime")? {
        "plateau" => Regime::Plateau,
        "transition" => Regime::Transition,
        "falloff" => Regime::Falloff,
        _ => return None,
    };
    let value = num("radiance_w_m2_sr")?;
    let error = num("error_estimate_w_m2_sr")?;
    Some(FrameRecord {
        frame: get("frame")?.parse().ok()?,
        time_s: num("time_s")?,
        distance_m: num("distance_m")?,
        angular_radius_rad: num("angular_radius_rad")?,
        regime,
        pixel: crate::integrate::footprint::PixelValue {
            value,
            error,
            evaluations: get("evaluations").and_then(|c| c.parse().ok()).unwrap_or(0),
            converged: error <= tolerance * value.abs() || error == 0.0,
        },
        exact: get("exact_w_m2_sr").and_then(|c| c.parse().ok()),
        // the CSV keeps the body's value only (its error and cost are not stored)
        body_irradiance: crate::integrate::footprint::PixelValue::exact(num(
            "body_irradiance_w_m2",
        )?),
    })
}
