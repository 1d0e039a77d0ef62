//! curve.csv's columns, its rows, its streaming writer and the reading back of a row (see
//! the module above).

use super::table::{write_shortest, write_u64, Cell, Table};
use crate::pipeline::sequence::FrameRecord;
use std::io::Write;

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
    let mut row = Vec::with_capacity(24);
    push_curve_row_with(&mut row, r, c);
    row
}

/// [`curve_row_with`] appended to `row` (a buffer reused from row to row).
fn push_curve_row_with(row: &mut Vec<Cell>, r: &FrameRecord, c: CurveColumns) {
    push_curve_row(row, r, c.exact, c.efficacy_lm_w);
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
    let mut row = Vec::with_capacity(16);
    push_curve_row(&mut row, r, with_exact, efficacy_lm_w);
    row
}

/// [`curve_row`] appended to `s`.
fn push_curve_row(
    s: &mut Vec<Cell>,
    r: &FrameRecord,
    with_exact: bool,
    efficacy_lm_w: Option<f64>,
) {
    s.extend([
        r.frame.into(),
        r.time_s.into(),
        r.distance_m.into(),
        r.angular_radius_rad.into(),
        Cell::Str(r.regime.as_str()),
        r.pixel.value.into(),
        r.pixel.error.into(),
    ]);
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
}

/// The bits of a sensor record's eight columns, in [`SENSOR_COLUMNS`]' order.
#[inline(always)]
fn sensor_bits(s: &crate::pipeline::sensor::SensorRecord) -> [u64; 8] {
    let e = &s.expected;
    [
        e.exposure_s.to_bits(),
        e.signal_e.to_bits(),
        e.dark_e.to_bits(),
        e.noise_e.to_bits(),
        e.snr.to_bits(),
        e.dn_mean.to_bits(),
        e.saturated as u64,
        s.dn.to_bits(),
    ]
}

/// Whether two rows' sensor bits are the same: word by word without a branch (`==` on the
/// arrays calls memcmp).
#[inline(always)]
fn same_bits(a: &[u64; 8], b: &[u64; 8]) -> bool {
    a.iter().zip(b).fold(0, |d, (x, y)| d | (x ^ y)) == 0
}

/// A buffered streaming writer of curve.csv.
pub struct CurveWriter<W: Write> {
    table: Table<W>,
    columns: CurveColumns,
    /// The sensor columns of the row before and the buffer of the next row's
    /// ([`SensorText`]): `texts[cur]` is the row before's when `have_last`.
    texts: [SensorText; 2],
    cur: usize,
    have_last: bool,
}

/// The longest text of curve.csv's eight sensor fields with their commas (six floats, a comma
/// and at most 24 bytes each; two integers, a comma and at most 20 digits each), and 32 bytes
/// to spare for the fixed-size copies that write a field.
const SENSOR_BLOCK: usize = 6 * 25 + 2 * 21 + 32;

/// The sensor columns of one row: their values' bits, their bytes (commas included) and where
/// each field's bytes end. A row whose sensor values are bit for bit the row before's (a
/// saturated plateau at a fixed exposure) copies that row's bytes instead of writing eight
/// fields; otherwise a column whose value repeats (the exposure, the dark electrons) copies
/// its field, and the others are formatted, straight into the other of two blocks (no cell,
/// no per-field bookkeeping of the table, no allocation), which the table takes as one.
#[derive(Clone, Copy)]
struct SensorText {
    bits: [u64; 8],
    bytes: [u8; SENSOR_BLOCK],
    len: usize,
    /// Where each float field's bytes begin (after its comma) and how many there are.
    starts: [u8; 6],
    lens: [u8; 6],
}

impl SensorText {
    const EMPTY: SensorText = SensorText {
        bits: [0; 8],
        bytes: [0; SENSOR_BLOCK],
        len: 0,
        starts: [0; 6],
        lens: [0; 6],
    };

    /// This block written for a row whose sensor values (`bits`: the six floats', then the
    /// two integers') are not all the row before's (`last`, if there is one): a float whose
    /// bits are the same copies that row's field (a fixed 24-byte copy advanced by its
    /// length; a field is at most 24 bytes), the others are formatted in place. Out of line:
    /// the common row (all the same) stays a comparison and a copy in the row writer.
    #[inline(never)]
    fn fill(
        &mut self,
        last: Option<&SensorText>,
        bits: &[u64; 8],
        floats: &[f64; 6],
        ints: [u64; 2],
    ) {
        let blk = &mut self.bytes;
        let mut p = 0;
        for (k, &x) in floats.iter().enumerate() {
            blk[p] = b',';
            p += 1;
            let n = match last {
                Some(l) if l.bits[k] == bits[k] => {
                    let (from, n) = (l.starts[k] as usize, l.lens[k] as usize);
                    blk[p..p + 24].copy_from_slice(&l.bytes[from..from + 24]);
                    n
                }
                _ => write_shortest(&mut blk[p..p + 24], x),
            };
            self.starts[k] = p as u8;
            self.lens[k] = n as u8;
            p += n;
        }
        for v in ints {
            blk[p] = b',';
            p += 1;
            p += write_u64(&mut blk[p..p + 24], v);
        }
        self.len = p;
        self.bits = *bits;
    }
}

impl<W: Write> CurveWriter<W> {
    /// Continue a curve whose header (and some rows) are already written.
    pub fn append(w: W, columns: CurveColumns) -> Self {
        CurveWriter {
            table: Table::append(w),
            columns,
            texts: [SensorText::EMPTY; 2],
            cur: 0,
            have_last: false,
        }
    }

    /// A new curve: writes the header now.
    pub fn new(w: W, columns: CurveColumns) -> std::io::Result<Self> {
        let header = curve_columns(columns);
        Ok(CurveWriter {
            table: Table::new(w, &header)?,
            columns,
            texts: [SensorText::EMPTY; 2],
            cur: 0,
            have_last: false,
        })
    }

    /// Write one frame's row: the cells of [`curve_row_with`], field by field (no `Cell` is
    /// built; a unit test compares the bytes with [`Table::row`] of [`curve_row_with`]).
    pub fn write(&mut self, r: &FrameRecord) -> std::io::Result<()> {
        let (t, c) = (&mut self.table, self.columns);
        t.u64(r.frame)?;
        t.f64(r.time_s)?;
        t.f64(r.distance_m)?;
        t.f64(r.angular_radius_rad)?;
        t.str(r.regime.as_str())?;
        t.f64(r.pixel.value)?;
        t.f64(r.pixel.error)?;
        if c.exact {
            match r.exact {
                Some(x) => t.f64(x)?,
                None => t.empty()?,
            }
        }
        t.u64(r.pixel.evaluations)?;
        t.f64(r.body_irradiance.value)?;
        if let Some(k) = c.efficacy_lm_w {
            t.f64(k * r.pixel.value)?;
            t.f64(k * r.body_irradiance.value)?;
        }
        t.f64(r.body_irradiance.error)?;
        if c.sensor {
            match &r.sensor {
                Some(s) => {
                    let e = &s.expected;
                    let [t0, t1] = &mut self.texts;
                    let (last, next) = if self.cur == 0 {
                        (&*t0, t1)
                    } else {
                        (&*t1, t0)
                    };
                    let have_last = self.have_last;
                    if have_last && same_bits(&last.bits, &sensor_bits(s)) {
                        t.repeat_block(SENSOR_COLUMNS.len(), &last.bytes, last.len)?;
                    } else {
                        let floats = [
                            e.exposure_s,
                            e.signal_e,
                            e.dark_e,
                            e.noise_e,
                            e.snr,
                            e.dn_mean,
                        ];
                        let ints = [e.saturated as u64, s.dn as u64];
                        next.fill(have_last.then_some(last), &sensor_bits(s), &floats, ints);
                        let p = next.len;
                        t.repeat_block(SENSOR_COLUMNS.len(), &next.bytes, p)?;
                        self.cur ^= 1;
                        self.have_last = true;
                    }
                }
                None => {
                    for _ in SENSOR_COLUMNS {
                        t.empty()?;
                    }
                }
            }
        }
        t.end_row()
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_curve_writer_writes_the_bytes_of_its_cells() {
        // CurveWriter::write writes field by field; Table::row of curve_row_with is the
        // reference. Every optional group on and off, sensor records present and absent,
        // repeated and changing values (the column caches and the sensor group's copy),
        // integers of every width, and enough rows that the buffer is flushed mid-table.
        use crate::camera::regime::Regime;
        use crate::camera::sensor::Expected;
        use crate::integrate::footprint::PixelValue;
        use crate::pipeline::sensor::SensorRecord;
        let pv = |value: f64, error: f64, evaluations: u64| PixelValue {
            value,
            error,
            evaluations,
            converged: true,
        };
        let mut records = Vec::new();
        for i in 0..3000u64 {
            let x = i as f64;
            let sensor = (i % 7 != 3).then_some(SensorRecord {
                expected: Expected {
                    signal_e: if i < 100 {
                        17670.283530319506
                    } else {
                        1e5 / (x * x)
                    },
                    dark_e: 0.0375,
                    noise_e: (x + 0.1).sqrt(),
                    snr: x / 3.0,
                    // a saturated plateau first: the same sensor values row after row (the
                    // group's copy), broken by rows without a sensor record
                    dn_mean: if i < 100 || i % 2 == 0 {
                        4095.0
                    } else {
                        100.0 + x / 3.3
                    },
                    saturated: i < 100,
                    exposure_s: 3e-4,
                },
                dn: if i < 100 {
                    4095.0
                } else {
                    (i * 37 % 4096) as f64
                },
            });
            records.push(FrameRecord {
                frame: if i == 7 { u64::MAX } else { i * 1_000_003 },
                time_s: 1.0 + x * 0.1,
                distance_m: 1.7384e6 * (1.0 + x),
                angular_radius_rad: 1.0 / (1.0 + x),
                regime: [Regime::Plateau, Regime::Transition, Regime::Falloff][(i % 3) as usize],
                pixel: pv(52.0 / (1.0 + (i / 50) as f64), 1e-17 * x, i * i * i),
                exact: (i % 5 != 0).then_some(52.0),
                body_irradiance: pv(162.7 / (1.0 + x), 0.0, 0),
                sensor,
            });
        }
        for exact in [false, true] {
            for efficacy_lm_w in [None, Some(93.0)] {
                for sensor in [false, true] {
                    let c = CurveColumns {
                        exact,
                        efficacy_lm_w,
                        sensor,
                    };
                    let mut w = CurveWriter::new(Vec::new(), c).unwrap();
                    let mut t = Table::new(Vec::new(), &curve_columns(c)).unwrap();
                    for r in &records {
                        w.write(r).unwrap();
                        t.row(curve_row_with(r, c)).unwrap();
                    }
                    let got = w.table.finish().unwrap();
                    let want = t.finish().unwrap();
                    assert_eq!(
                        String::from_utf8(got).unwrap(),
                        String::from_utf8(want).unwrap(),
                        "{c:?}"
                    );
                }
            }
        }
    }
}
