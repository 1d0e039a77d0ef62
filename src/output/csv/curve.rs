//! curve.csv's columns, its rows, its streaming writer and the reading back of a row (see
//! the module above).

use super::table::{write_shortest, write_u64, BlockSink, Cell, Table};
use crate::pipeline::sensor::SensorRecord;
use crate::pipeline::sequence::FrameRecord;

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
fn sensor_bits(s: &SensorRecord) -> [u64; 8] {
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
pub struct CurveWriter<W: BlockSink> {
    table: Table<W>,
    columns: CurveColumns,
    /// The sensor columns of the row before ([`SensorText`]).
    sensor: SensorText,
}

/// The longest text of curve.csv's eight sensor fields with their commas (six floats, a comma
/// and at most 24 bytes each; two integers, a comma and at most 20 digits each), and 32 bytes
/// to spare for the fixed-size copies that write a field.
const SENSOR_BLOCK: usize = 6 * 25 + 2 * 21 + 32;

/// The sensor columns of the row before: their values' bits and their bytes (commas
/// included), with the fields that seldom change kept apart. A row whose sensor values are
/// bit for bit the row before's (a saturated plateau at a fixed exposure) copies these bytes
/// instead of writing eight fields. Otherwise the block is written again in place: the
/// exposure's field is the block's first and stays where it is while the exposure does not
/// change, and the dark electrons' (which change only with the exposure) is copied from a
/// [`Field`] of its own, formatted again only when its value changes; so a changing row at a
/// fixed exposure is four floats formatted and two integers written one after the other,
/// without a test per field or a table (no cell, no per-field bookkeeping of the table, no
/// allocation). (A field of its own for the mean DN, which repeats in the rows where the ADC
/// clips a signal that still changes, did not pay: 7 % of the changing rows at 200 000
/// frames, less than the copy and the test cost in the others.)
///
/// It always describes some record: it starts as the text of the all-zero one, so that the
/// first row needs no flag (a first row of zeros copies the bytes that it would have written).
#[derive(Clone, Copy)]
struct SensorText {
    /// The bits of the eight values, in [`SENSOR_COLUMNS`]' order ([`sensor_bits`]).
    bits: [u64; 8],
    /// The eight fields, each with the comma before it.
    bytes: [u8; SENSOR_BLOCK],
    len: usize,
    /// Where the exposure's field (the block's first) ends: the signal's comma.
    exposure_end: usize,
    /// The dark electrons' field.
    dark: Field,
}

/// One float field of [`SensorText`] kept apart from its block: its comma and its text (at
/// most 25 bytes), copied into the block as one fixed 32-byte copy.
#[derive(Clone, Copy)]
struct Field {
    bytes: [u8; 32],
    len: usize,
}

impl Field {
    const EMPTY: Field = Field {
        bytes: [0; 32],
        len: 0,
    };

    /// The field of `x`.
    fn set(&mut self, x: f64) {
        self.len = put_float(&mut self.bytes, 0, x);
    }

    /// This field copied to `p` of `blk` (with 32 bytes free from `p`); where it ends.
    #[inline(always)]
    fn copy_to(&self, blk: &mut [u8], p: usize) -> usize {
        blk[p..p + 32].copy_from_slice(&self.bytes);
        p + self.len
    }
}

/// `x`'s field, its comma and its shortest text ([`write_shortest`]), written at `p` of
/// `blk` (with 25 bytes free from `p`); where it ends.
#[inline(always)]
fn put_float(blk: &mut [u8], p: usize, x: f64) -> usize {
    let field = &mut blk[p..p + 25];
    field[0] = b',';
    p + 1 + write_shortest(&mut field[1..], x)
}

/// [`write_u64`] of `dn as u64` (a DN, a whole number: NaN and negatives give 0, from 2⁶⁴ on
/// `u64::MAX`): one conversion where it is below 10 000 (a 12-bit ADC's always is), where the
/// saturating `as u64` is a dozen instructions.
#[inline(always)]
fn write_dn(dst: &mut [u8], dn: f64) -> usize {
    if (0.0..10_000.0).contains(&dn) {
        write_u64(dst, dn as u16 as u64)
    } else {
        write_dn_wide(dst, dn)
    }
}

/// [`write_dn`] from 10 000 on, or not a number.
#[cold]
#[inline(never)]
fn write_dn_wide(dst: &mut [u8], dn: f64) -> usize {
    write_u64(dst, dn as u64)
}

impl SensorText {
    /// The text of the all-zero record (every float 0.0, not saturated, DN 0).
    fn new() -> SensorText {
        let mut t = SensorText {
            // not the zero record's: its exposure and dark fields are written below
            bits: [u64::MAX; 8],
            bytes: [0; SENSOR_BLOCK],
            len: 0,
            exposure_end: 0,
            dark: Field::EMPTY,
        };
        t.fill(&SensorRecord::ZEROS);
        t
    }

    /// This block written again for a row whose sensor values (`s`) are not all the
    /// block's: the exposure's and the dark electrons' fields only where their bits changed,
    /// the others always. Out of line: the common row (all the same) stays a
    /// comparison and a copy in the row writer.
    #[inline(never)]
    fn fill(&mut self, s: &SensorRecord) {
        let bits = sensor_bits(s);
        let [exposure, signal, dark, noise, snr, dn_mean, saturated, dn] = bits;
        if exposure != self.bits[0] {
            self.exposure_end = put_float(&mut self.bytes, 0, f64::from_bits(exposure));
        }
        if dark != self.bits[2] {
            self.dark.set(f64::from_bits(dark));
        }
        let blk = &mut self.bytes;
        let mut p = put_float(blk, self.exposure_end, f64::from_bits(signal));
        p = self.dark.copy_to(blk, p);
        p = put_float(blk, p, f64::from_bits(noise));
        p = put_float(blk, p, f64::from_bits(snr));
        p = put_float(blk, p, f64::from_bits(dn_mean));
        // `saturated` is 0 or 1
        blk[p] = b',';
        blk[p + 1] = b'0' + saturated as u8;
        blk[p + 2] = b',';
        p += 3;
        p += write_dn(&mut blk[p..p + 24], f64::from_bits(dn));
        self.len = p;
        self.bits = bits;
    }
}

impl<W: BlockSink> CurveWriter<W> {
    /// Continue a curve whose header (and some rows) are already written.
    pub fn append(w: W, columns: CurveColumns) -> Self {
        CurveWriter {
            table: Table::append(w),
            columns,
            sensor: SensorText::new(),
        }
    }

    /// A new curve: writes the header now.
    pub fn new(w: W, columns: CurveColumns) -> std::io::Result<Self> {
        let header = curve_columns(columns);
        Ok(CurveWriter {
            table: Table::new(w, &header)?,
            columns,
            sensor: SensorText::new(),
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
                    let text = &mut self.sensor;
                    if !same_bits(&text.bits, &sensor_bits(s)) {
                        text.fill(s);
                    }
                    t.repeat_block(SENSOR_COLUMNS.len(), &text.bytes, text.len)?;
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
        self.table.finish().map(drop)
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
    use crate::camera::regime::Regime;
    use crate::camera::sensor::Expected;
    use crate::integrate::footprint::PixelValue;

    fn pv(value: f64, error: f64, evaluations: u64) -> PixelValue {
        PixelValue {
            value,
            error,
            evaluations,
            converged: true,
        }
    }

    /// CurveWriter::write's bytes for `records` against the reference, Table::row of
    /// curve_row_with, with the optional groups of `c`.
    fn assert_writes_its_cells(records: &[FrameRecord], c: CurveColumns) {
        let mut w = CurveWriter::new(Vec::new(), c).unwrap();
        let mut t = Table::new(Vec::new(), &curve_columns(c)).unwrap();
        for r in records {
            w.write(r).unwrap();
            t.row(curve_row_with(r, c)).unwrap();
        }
        let got = String::from_utf8(w.table.finish().unwrap()).unwrap();
        let want = String::from_utf8(t.finish().unwrap()).unwrap();
        if got != want {
            // the first row that differs, rather than two files of megabytes
            let (g, w) = got
                .lines()
                .zip(want.lines())
                .find(|(g, w)| g != w)
                .unwrap_or(("(a row missing)", "(a row missing)"));
            panic!("{c:?}: the writer wrote\n{g}\nwhere the cells are\n{w}");
        }
    }

    #[test]
    fn the_curve_writer_writes_the_bytes_of_its_cells() {
        // CurveWriter::write writes field by field; Table::row of curve_row_with is the
        // reference. Every optional group on and off, sensor records present and absent,
        // repeated and changing values (the column caches and the sensor group's copy),
        // integers of every width, and enough rows that the buffer is flushed mid-table.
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
                    assert_writes_its_cells(&records, c);
                }
            }
        }
    }

    /// A sensor record's values from a pattern number `j`: fixed and automatic exposures
    /// (the exposure's and the dark electrons' fields kept in the block, written again when
    /// they change, the dark electrons also alone), the all-zero record the block starts
    /// as, values that are not finite, huge (an exponent's '+' dropped) or tiny, DNs of every
    /// width and the conversions of `as u64` at its edges, and blocks of every length the
    /// row writer copies differently (up to 64, 96, 128 bytes, and longer).
    fn sensor_record(j: u64) -> SensorRecord {
        const ODD: [f64; 12] = [
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            -0.0,
            5e-324,
            1e15,
            9_999_999_999_999_998.0,
            1e16,
            -1.25e21,
            1.7976931348623157e308,
            2.2250738585072014e-308,
            0.1 + 0.2,
        ];
        const DN: [f64; 20] = [
            0.0,
            4095.0,
            9999.0,
            9999.9,
            10_000.0,
            65_535.0,
            65_536.0,
            70_000.0,
            1e20,
            9_223_372_036_854_775_808.0,
            18_446_744_073_709_551_616.0,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            -1.0,
            -0.0,
            0.5,
            12.7,
            -1e300,
            9.5,
        ];
        let x = j as f64;
        if j % 41 == 0 {
            // the all-zero record (the first row is one): the block it starts with
            return SensorRecord::ZEROS;
        }
        // a fixed exposure, an automatic one (a new one every row) and one held for 9 rows
        let exposure_s = match (j / 200) % 3 {
            0 => 3e-4,
            1 => 1e-4 * (1.0 + (j % 17) as f64 / 7.0),
            _ => 2e-3 / (1 + j / 9) as f64,
        };
        // the dark electrons follow the exposure, and sometimes change alone
        let dark_e = 125.0 * exposure_s + if j % 13 == 0 { 1e-3 } else { 0.0 };
        let long = j % 97 < 3; // six 22- to 24-byte floats and a 20-digit DN: > 128 bytes
        let odd = |k: u64| ODD[((j + k) % ODD.len() as u64) as usize];
        let pick = |k: u64, plain: f64| {
            if long {
                -1.234_567_890_123_456_7e-300 * (1.0 + k as f64)
            } else if (j + k) % 23 == 0 {
                odd(k)
            } else {
                plain
            }
        };
        let signal_e = pick(1, 1e5 / (1.0 + x * x));
        let noise_e = pick(2, (signal_e.abs() + 169.5).sqrt());
        let dn_mean = pick(3, if j % 4 == 0 { 4095.0 } else { 100.0 + x / 3.3 });
        SensorRecord {
            expected: Expected {
                signal_e,
                dark_e: if long { pick(4, dark_e) } else { dark_e },
                noise_e,
                snr: pick(5, signal_e / noise_e),
                dn_mean,
                saturated: j % 3 == 0,
                exposure_s: if long {
                    pick(6, exposure_s)
                } else {
                    exposure_s
                },
            },
            dn: if long {
                1e20
            } else if j % 5 == 0 {
                DN[((j / 5) % DN.len() as u64) as usize]
            } else {
                (j * 37 % 4096) as f64
            },
        }
    }

    #[test]
    fn the_sensor_block_writes_the_bytes_of_its_cells() {
        // The sensor block's writer (SensorText::fill, the row writer's repeated-row copy,
        // Table::repeat_block) against Table::row of curve_row_with: the records of
        // `sensor_record`, each once in some stretches and six times over in others (the
        // copy of the row before's block, including right after a changing row and where
        // the row before had no sensor record), rows without a record, and enough rows
        // that the buffer is flushed mid-table, at every offset of a block.
        let mut records = Vec::new();
        for i in 0..12_000u64 {
            let j = if (i / 300) % 2 == 0 { i / 6 } else { i };
            let x = i as f64;
            records.push(FrameRecord {
                frame: i,
                time_s: 1.0 + x * 0.1,
                distance_m: 1.7384e6 * (1.0 + x),
                angular_radius_rad: 1.0 / (1.0 + x),
                regime: Regime::Falloff,
                pixel: pv(52.0 / (1.0 + x), 0.0, 0),
                exact: Some(52.0),
                body_irradiance: pv(162.7 / (1.0 + x), 0.0, 0),
                sensor: (i % 59 != 58).then(|| sensor_record(j)),
            });
        }
        // rows that differ from the row before in one value only, each of the eight in turn
        // (and back): the repeated-row test must look at every one
        let base = records[records.len() - 1];
        for i in 0..160u64 {
            let mut r = base;
            let s = r.sensor.as_mut().expect("a sensor record");
            let e = &mut s.expected;
            if i % 2 == 1 {
                match (i / 2) % 8 {
                    0 => e.exposure_s *= 1.5,
                    1 => e.signal_e += 1.0,
                    2 => e.dark_e += 1e-3,
                    3 => e.noise_e += 1.0,
                    4 => e.snr += 1.0,
                    5 => e.dn_mean += 1.0,
                    6 => e.saturated = !e.saturated,
                    _ => s.dn += 1.0,
                }
            }
            records.push(r);
        }
        for exact in [false, true] {
            let c = CurveColumns {
                exact,
                efficacy_lm_w: None,
                sensor: true,
            };
            assert_writes_its_cells(&records, c);
        }
        // every length of block the row writer copies differently occurs
        let lengths: Vec<usize> = (0..1000)
            .map(|j| {
                let mut text = SensorText::new();
                text.fill(&sensor_record(j));
                text.len
            })
            .collect();
        for (lo, hi) in [(0, 64), (65, 96), (97, 128), (129, SENSOR_BLOCK)] {
            assert!(
                lengths.iter().any(|n| (lo..=hi).contains(n)),
                "no block of {lo} to {hi} bytes"
            );
        }
    }

    #[test]
    fn a_dn_is_written_as_its_integer() {
        // write_dn (one conversion below 10 000) against write_u64 of `dn as u64`: every
        // whole DN to 70 000, fractions, and the edges of `as u64`.
        let mut values: Vec<f64> = (0..70_000).map(|v| v as f64).collect();
        values.extend((0..20_000).map(|v| v as f64 * 0.37));
        values.extend([
            -0.0,
            -0.5,
            -1.0,
            9_999.999_999_999_998,
            10_000.0,
            f64::NAN,
            -f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            9_223_372_036_854_775_807.0,
            9_223_372_036_854_775_808.0,
            18_446_744_073_709_549_568.0,
            18_446_744_073_709_551_616.0,
            1e300,
            5e-324,
        ]);
        let (mut got, mut want) = ([0u8; 24], [0u8; 24]);
        for dn in values {
            let n = write_dn(&mut got, dn);
            let m = write_u64(&mut want, dn as u64);
            assert_eq!(&got[..n], &want[..m], "{dn:e}");
        }
    }
}
