//! CSV: the one path every table of lunacam is written by (curve.csv, compare.csv,
//! convergence.csv, stress.csv). [`Table`] streams rows of [`Cell`]s through the `csv` crate
//! (quoting only where a cell needs it); floats are written in the shortest form that reads
//! back to the same f64. The curve's own columns and rows are defined here too.

use crate::numeric::fmt::fmt_f64;
use crate::pipeline::sequence::FrameRecord;
use std::io::Write;

/// One cell of a CSV row.
#[derive(Debug, Clone, PartialEq)]
pub enum Cell {
    /// A float, written in shortest round-trip form (`inf`, `-inf`, `NaN` where not finite).
    F64(f64),
    /// An unsigned integer.
    U64(u64),
    /// Text, quoted by the writer where it holds a comma, a quote or a line break.
    Text(String),
    /// An empty cell (a value that does not exist for this row).
    Empty,
}

impl Cell {
    fn text(&self) -> String {
        match self {
            Cell::F64(x) => fmt_f64(*x),
            Cell::U64(n) => n.to_string(),
            Cell::Text(s) => s.clone(),
            Cell::Empty => String::new(),
        }
    }
}

impl From<f64> for Cell {
    fn from(x: f64) -> Cell {
        Cell::F64(x)
    }
}
impl From<u64> for Cell {
    fn from(n: u64) -> Cell {
        Cell::U64(n)
    }
}
impl From<&str> for Cell {
    fn from(s: &str) -> Cell {
        Cell::Text(s.to_string())
    }
}
impl From<String> for Cell {
    fn from(s: String) -> Cell {
        Cell::Text(s)
    }
}
impl<T: Into<Cell>> From<Option<T>> for Cell {
    fn from(v: Option<T>) -> Cell {
        v.map_or(Cell::Empty, Into::into)
    }
}

/// A streaming CSV table: a header, then rows, buffered; [`Table::finish`] flushes.
pub struct Table<W: Write> {
    out: csv::Writer<W>,
}

impl<W: Write> Table<W> {
    /// A table whose header is already written (continuing an interrupted file).
    pub fn append(w: W) -> Self {
        Table {
            out: csv::WriterBuilder::new()
                .buffer_capacity(1 << 16)
                .from_writer(w),
        }
    }

    /// A new table: writes the header now.
    pub fn new<S: AsRef<str>>(w: W, header: &[S]) -> std::io::Result<Self> {
        let mut t = Table::append(w);
        t.out
            .write_record(header.iter().map(|h| h.as_ref()))
            .map_err(std::io::Error::other)?;
        Ok(t)
    }

    /// Write one row.
    pub fn row(&mut self, cells: impl IntoIterator<Item = Cell>) -> std::io::Result<()> {
        self.out
            .write_record(cells.into_iter().map(|c| c.text()))
            .map_err(std::io::Error::other)
    }

    /// Flush everything and hand back the writer.
    pub fn finish(self) -> std::io::Result<W> {
        self.out
            .into_inner()
            .map_err(|e| std::io::Error::other(e.to_string()))
    }
}

/// A whole table in memory: the header and rows, as bytes.
pub fn table_bytes<S: AsRef<str>>(
    header: &[S],
    rows: impl IntoIterator<Item = Vec<Cell>>,
) -> std::io::Result<Vec<u8>> {
    let mut t = Table::new(Vec::new(), header)?;
    for r in rows {
        t.row(r)?;
    }
    t.finish()
}

/// The sensor's columns (only with `[sensor]`; docs/sensor.md), last.
pub const SENSOR_COLUMNS: [&str; 8] = [
    "exposure_s",
    "signal_e",
    "dark_e",
    "noise_e",
    "snr",
    "dn_mean",
    "saturated",
    "dn",
];

/// Which optional column groups curve.csv has.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CurveColumns {
    /// `exact_w_m2_sr`: where the scene has a closed form.
    pub exact: bool,
    /// The luminous efficacy K of the photometric columns.
    pub efficacy_lm_w: Option<f64>,
    /// [`SENSOR_COLUMNS`].
    pub sensor: bool,
}

/// curve.csv's columns, with `exact_w_m2_sr` only where the scene has a closed form, the
/// photometric columns `luminance_cd_m2`, `body_illuminance_lux` only with photometry, and
/// the sensor's only with `[sensor]` (new columns go last).
pub fn curve_columns(c: CurveColumns) -> Vec<&'static str> {
    let mut h = curve_header(c.exact, c.efficacy_lm_w.is_some());
    if c.sensor {
        h.extend(SENSOR_COLUMNS);
    }
    h
}

/// One curve.csv row with the optional groups of `c`.
pub fn curve_row_with(r: &FrameRecord, c: CurveColumns) -> Vec<Cell> {
    let mut row = curve_row(r, c.exact, c.efficacy_lm_w);
    if c.sensor {
        match &r.sensor {
            Some(s) => {
                let e = &s.expected;
                row.extend([
                    e.exposure_s.into(),
                    e.signal_e.into(),
                    e.dark_e.into(),
                    e.noise_e.into(),
                    e.snr.into(),
                    e.dn_mean.into(),
                    Cell::U64(e.saturated as u64),
                    Cell::U64(s.dn as u64),
                ]);
            }
            None => row.extend(std::iter::repeat_n(Cell::Empty, SENSOR_COLUMNS.len())),
        }
    }
    row
}

/// curve.csv's columns without the sensor (see [`curve_columns`]): `exact_w_m2_sr` only where
/// the scene has a closed form, the photometric columns only with photometry, then the whole
/// body's error estimate `body_irradiance_error_w_m2`.
pub fn curve_header(with_exact: bool, photometry: bool) -> Vec<&'static str> {
    let mut h = vec![
        "frame",
        "time_s",
        "distance_m",
        "angular_radius_rad",
        "regime",
        "radiance_w_m2_sr",
        "error_estimate_w_m2_sr",
    ];
    if with_exact {
        h.push("exact_w_m2_sr");
    }
    h.extend(["evaluations", "body_irradiance_w_m2"]);
    if photometry {
        h.extend(["luminance_cd_m2", "body_illuminance_lux"]);
    }
    h.push("body_irradiance_error_w_m2");
    h
}

/// One curve.csv row; `efficacy_lm_w` (K) turns radiance into luminance and irradiance into
/// illuminance.
pub fn curve_row(r: &FrameRecord, with_exact: bool, efficacy_lm_w: Option<f64>) -> Vec<Cell> {
    let mut s: Vec<Cell> = vec![
        r.frame.into(),
        r.time_s.into(),
        r.distance_m.into(),
        r.angular_radius_rad.into(),
        r.regime.as_str().into(),
        r.pixel.value.into(),
        r.pixel.error.into(),
    ];
    if with_exact {
        s.push(r.exact.into());
    }
    s.push(r.pixel.evaluations.into());
    s.push(r.body_irradiance.value.into());
    if let Some(k) = efficacy_lm_w {
        s.push((k * r.pixel.value).into());
        s.push((k * r.body_irradiance.value).into());
    }
    s.push(r.body_irradiance.error.into());
    s
}

/// A buffered streaming writer of curve.csv.
pub struct CurveWriter<W: Write> {
    table: Table<W>,
    columns: CurveColumns,
}

impl<W: Write> CurveWriter<W> {
    /// Continue a curve whose header (and some rows) are already written.
    pub fn append(w: W, columns: CurveColumns) -> Self {
        CurveWriter {
            table: Table::append(w),
            columns,
        }
    }

    /// A new curve: writes the header now.
    pub fn new(w: W, columns: CurveColumns) -> std::io::Result<Self> {
        let header = curve_columns(columns);
        Ok(CurveWriter {
            table: Table::new(w, &header)?,
            columns,
        })
    }

    /// Write one frame's row.
    pub fn write(&mut self, r: &FrameRecord) -> std::io::Result<()> {
        self.table.row(curve_row_with(r, self.columns))
    }

    /// Flush the rows and the writer beneath.
    pub fn finish(self) -> std::io::Result<()> {
        self.table.finish()?.flush()
    }
}

/// Read back a row written by [`curve_row`] (for `--resume`), by the header's column names;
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
        // the CSV keeps the body's value and error estimate (not its cost); a curve written
        // before the error column existed gets the bound its convergence implies, tolerance ×
        // value, never 0 (a replayed frame must not claim to be exact)
        body_irradiance: {
            let value = num("body_irradiance_w_m2")?;
            let error = num("body_irradiance_error_w_m2").unwrap_or(tolerance * value.abs());
            crate::integrate::footprint::PixelValue {
                value,
                error,
                evaluations: 0,
                converged: error <= tolerance * value.abs() || error == 0.0,
            }
        },
        sensor: match (num("signal_e"), num("exposure_s"), num("dn")) {
            (Some(signal_e), Some(exposure_s), Some(dn)) => {
                Some(crate::pipeline::sensor::SensorRecord {
                    expected: crate::camera::sensor::Expected {
                        signal_e,
                        dark_e: num("dark_e")?,
                        noise_e: num("noise_e")?,
                        snr: num("snr")?,
                        dn_mean: num("dn_mean")?,
                        saturated: num("saturated")? != 0.0,
                        exposure_s,
                    },
                    dn,
                })
            }
            _ => None,
        },
    })
}
