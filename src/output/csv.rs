//! CSV: the one path every table of lunacam is written by (curve.csv, compare.csv,
//! convergence.csv, stress.csv). [`Table`] streams rows of [`Cell`]s, quoting only where a
//! cell needs it (the `csv` crate's `QuoteStyle::Necessary` rules, byte for byte: a text cell
//! holding a comma, a quote, `\r` or `\n` is quoted with quotes doubled, and a record with no
//! bytes at all is written `""`); floats are written in the shortest form that reads back to
//! the same f64, in `ryu`'s format (written by `zmij`: [`Formatted::new`]). The curve's own
//! columns and rows are defined here too.
//!
//! The writer is the cost of a long run (the frames of a closed-form scene take tens of
//! nanoseconds each, a row's text about a microsecond): cells are formatted on the stack and
//! copied into one buffer, never allocated, and a column whose float is the same as on the
//! row before (a constant exposure, a saturated plateau) copies the text formatted then;
//! curve.csv's eight sensor columns, when all eight repeat, are copied as one block.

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
    /// Text known when the program was built (a regime's name): as `Text`, not allocated.
    Str(&'static str),
    /// An empty cell (a value that does not exist for this row).
    Empty,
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

/// The text of one float cell, formatted once: its bits and its bytes (at most 24: ryu's
/// longest f64 is 24 bytes, `-inf` and `NaN` fewer).
#[derive(Clone, Copy)]
struct Formatted {
    bits: u64,
    len: u8,
    bytes: [u8; 24],
}

impl Formatted {
    /// The shortest text that reads back to `x`, in `ryu`'s format ("1.5", "0.0003",
    /// "2.7e-6", "1e16"), written by `zmij` (a Schubfach/yy formatter, the one `serde_json`
    /// uses; about 1.7× faster than `ryu` here): the two give the same digits, and differ only
    /// in that `zmij` writes a positive exponent as "e+16" where `ryu` writes "e16", so the
    /// "+" is dropped (a unit test compares both over 10⁶ values of every magnitude).
    fn new(x: f64) -> Formatted {
        let mut f = Formatted {
            bits: x.to_bits(),
            len: 0,
            bytes: [0; 24],
        };
        let mut b = zmij::Buffer::new();
        let text: &[u8] = if x.is_finite() {
            b.format_finite(x).as_bytes()
        } else if x.is_nan() {
            b"NaN"
        } else if x > 0.0 {
            b"inf"
        } else {
            b"-inf"
        };
        // a positive exponent's '+' is one of the last four bytes ("e+5" … "e+308"): only
        // those are searched
        let tail = text.len().saturating_sub(4);
        let len = match text[tail..]
            .iter()
            .position(|&c| c == b'+')
            .map(|p| p + tail)
        {
            Some(p) => {
                f.bytes[..p].copy_from_slice(&text[..p]);
                f.bytes[p..text.len() - 1].copy_from_slice(&text[p + 1..]);
                text.len() - 1
            }
            None => {
                f.bytes[..text.len()].copy_from_slice(text);
                text.len()
            }
        };
        f.len = len as u8;
        f
    }
}

/// `src` (at most 24 bytes) copied to the front of `dst` (at least 24 bytes) by two fixed-size
/// copies that overlap where they must (the way a small `memcpy` works, without the call):
/// a float's text is 3 to 24 bytes.
#[inline]
fn copy_short(dst: &mut [u8], src: &[u8]) {
    let n = src.len();
    if n >= 16 {
        dst[..16].copy_from_slice(&src[..16]);
        dst[n - 16..n].copy_from_slice(&src[n - 16..]);
    } else if n >= 8 {
        dst[..8].copy_from_slice(&src[..8]);
        dst[n - 8..n].copy_from_slice(&src[n - 8..]);
    } else if n >= 4 {
        dst[..4].copy_from_slice(&src[..4]);
        dst[n - 4..n].copy_from_slice(&src[n - 4..]);
    } else {
        for (d, s) in dst.iter_mut().zip(src) {
            *d = *s;
        }
    }
}

/// [`Formatted::new`]'s bytes for `x` written to the front of `dst` (at least 24 bytes); their
/// length. The same `zmij` digits and the same '+' dropped (a unit test compares both over
/// 10⁶ values), without the 24-byte cell between: `zmij` writes a positive exponent ("e+16")
/// only from 1e16 on (its fixed notation covers decimal exponents −5 to 15), so below 1e15
/// there is no '+' to look for.
#[inline(always)]
fn write_shortest(dst: &mut [u8], x: f64) -> usize {
    if x.abs() < 1e15 {
        // finite, and in fixed notation or a negative exponent: no '+'
        let mut b = zmij::Buffer::new();
        let text = b.format_finite(x).as_bytes();
        copy_short(dst, text);
        return text.len();
    }
    write_shortest_wide(dst, x)
}

/// [`write_shortest`] of a value from 1e15 on, or not finite (NaN fails `x.abs() < 1e15`).
#[cold]
#[inline(never)]
fn write_shortest_wide(dst: &mut [u8], x: f64) -> usize {
    if !x.is_finite() {
        let f = Formatted::new(x);
        let n = f.len as usize;
        dst[..n].copy_from_slice(&f.bytes[..n]);
        return n;
    }
    let mut b = zmij::Buffer::new();
    let text = b.format_finite(x).as_bytes();
    let n = text.len();
    copy_short(dst, text);
    let tail = n.saturating_sub(4);
    match dst[tail..n].iter().position(|&c| c == b'+') {
        Some(p) => {
            dst.copy_within(tail + p + 1..n, tail + p);
            n - 1
        }
        None => n,
    }
}

/// "00" to "99".
const DIGIT_PAIRS: [[u8; 2]; 100] = {
    let mut t = [[0u8; 2]; 100];
    let mut i = 0;
    while i < 100 {
        t[i] = [b'0' + (i / 10) as u8, b'0' + (i % 10) as u8];
        i += 1;
    }
    t
};

/// [`Table::u64`]'s digits of `v` written to the front of `dst` (at least 24 bytes), as
/// [`Table::u64`] writes them (a fixed 24-byte copy from the first digit); their length.
#[inline(always)]
fn write_u64(dst: &mut [u8], v: u64) -> usize {
    if v < 10 {
        // one digit (curve.csv's `saturated`, 0 or 1)
        dst[0] = b'0' + v as u8;
        return 1;
    }
    if v < 10_000 {
        // a DN of up to four digits (a 12-bit ADC's), two at a time from a table
        let v = v as usize;
        let (hi, lo) = (v / 100, v % 100);
        return if hi == 0 {
            dst[..2].copy_from_slice(&DIGIT_PAIRS[lo]);
            2
        } else if hi < 10 {
            dst[0] = b'0' + hi as u8;
            dst[1..3].copy_from_slice(&DIGIT_PAIRS[lo]);
            3
        } else {
            dst[..2].copy_from_slice(&DIGIT_PAIRS[hi]);
            dst[2..4].copy_from_slice(&DIGIT_PAIRS[lo]);
            4
        };
    }
    let mut digits = [0u8; 44];
    let i = crate::numeric::fmt::digits_before(&mut digits, 20, v);
    dst[..24].copy_from_slice(&digits[i..i + 24]);
    20 - i
}

/// Whether a text cell needs quotes (`QuoteStyle::Necessary` with the default delimiter,
/// quote and terminator).
fn needs_quotes(s: &[u8]) -> bool {
    s.iter().any(|&b| matches!(b, b',' | b'"' | b'\r' | b'\n'))
}

/// Size of a table's buffer \[bytes\].
const BUFFER: usize = 1 << 16;
/// Room kept free in the buffer before each number: the longest number cell (24 bytes) and
/// its comma, copied as a fixed 24-byte block and cut to length.
const SLACK: usize = 32;

/// A streaming CSV table: a header, then rows, buffered; [`Table::finish`] flushes.
///
/// A row is written either whole ([`Table::row`], from [`Cell`]s) or field by field
/// ([`Table::f64`], [`Table::u64`], [`Table::str`], [`Table::empty`], then
/// [`Table::end_row`]: no `Cell` is built, which is what curve.csv's writer uses); both go
/// through the same field writers, so their bytes are the same.
pub struct Table<W: Write> {
    out: W,
    /// Bytes not yet handed to `out` (flushed when fewer than [`SLACK`] bytes are free).
    buf: Vec<u8>,
    /// Per column, the last float written there.
    last: Vec<Option<Formatted>>,
    /// Fields of the first row written: every later row must have as many.
    fields: Option<usize>,
    /// Fields of the row being written so far.
    n: usize,
    /// Whether the row being written has a byte or a second field (else it must be `""`).
    wrote: bool,
}

impl<W: Write> Table<W> {
    /// A table whose header is already written (continuing an interrupted file).
    pub fn append(w: W) -> Self {
        Table {
            out: w,
            buf: Vec::with_capacity(BUFFER),
            last: Vec::new(),
            fields: None,
            n: 0,
            wrote: false,
        }
    }

    /// A new table: writes the header now.
    pub fn new<S: AsRef<str>>(w: W, header: &[S]) -> std::io::Result<Self> {
        let mut t = Table::append(w);
        t.row(header.iter().map(|h| Cell::Text(h.as_ref().to_string())))?;
        Ok(t)
    }

    /// Write one row.
    pub fn row(&mut self, cells: impl IntoIterator<Item = Cell>) -> std::io::Result<()> {
        for cell in cells {
            match cell {
                Cell::F64(x) => self.f64(x)?,
                Cell::U64(v) => self.u64(v)?,
                Cell::Text(s) => self.str(&s)?,
                Cell::Str(s) => self.str(s)?,
                Cell::Empty => self.empty()?,
            }
        }
        self.end_row()
    }

    /// Start the next field: room for a number, and its comma. The column's index.
    #[inline]
    fn field(&mut self) -> std::io::Result<usize> {
        if self.buf.capacity() - self.buf.len() < SLACK {
            self.flush_buf()?;
        }
        let col = self.n;
        if col > 0 {
            self.buf.push(b',');
            self.wrote = true;
        }
        self.n += 1;
        Ok(col)
    }

    /// A float field, in shortest round-trip form; the column's last text is reused when the
    /// value repeats.
    #[inline]
    pub fn f64(&mut self, x: f64) -> std::io::Result<()> {
        let col = self.field()?;
        if self.last.len() <= col {
            self.last.resize(col + 1, None);
        }
        let f = match &self.last[col] {
            Some(f) if f.bits == x.to_bits() => f,
            _ => self.last[col].insert(Formatted::new(x)),
        };
        // a fixed 24-byte copy cut to length: no call to memcpy for a short cell
        let at = self.buf.len();
        self.buf.extend_from_slice(&f.bytes);
        self.buf.truncate(at + f.len as usize);
        self.wrote = true;
        Ok(())
    }

    /// An unsigned integer field.
    #[inline]
    pub fn u64(&mut self, v: u64) -> std::io::Result<()> {
        self.field()?;
        // Written by hand rather than through `itoa`: the digits are written right-aligned
        // ending at byte 20 of a 44-byte block, and the 24 bytes from the first digit are
        // copied whole, then cut: a fixed-size copy, no call to memcpy, no digit count.
        let mut digits = [0u8; 44];
        let i = crate::numeric::fmt::digits_before(&mut digits, 20, v);
        let at = self.buf.len();
        self.buf.extend_from_slice(&digits[i..i + 24]);
        self.buf.truncate(at + 20 - i);
        self.wrote = true;
        Ok(())
    }

    /// `fields` fields whose bytes (with their commas) were written before or elsewhere:
    /// copied, not formatted again.
    #[cold]
    #[inline(never)]
    fn repeat_fields(&mut self, fields: usize, bytes: &[u8]) -> std::io::Result<()> {
        if self.buf.capacity() - self.buf.len() < bytes.len() + SLACK {
            self.flush_buf()?;
        }
        // the first field's comma is in `bytes` only when it was not the row's first field
        debug_assert!(self.n > 0, "a repeated group never starts a row");
        self.buf.extend_from_slice(bytes);
        self.n += fields;
        self.wrote = true;
        Ok(())
    }

    /// [`Table::repeat_fields`] of the first `len` bytes of `block`: up to [`SHORT_BLOCK`]
    /// bytes as one fixed-size copy cut to length (no call to memcpy; the sensor's eight
    /// fields are about 60 to 100 bytes), a longer group as it is.
    #[inline(always)]
    fn repeat_block(
        &mut self,
        fields: usize,
        block: &[u8; SENSOR_BLOCK],
        len: usize,
    ) -> std::io::Result<()> {
        if len > SHORT_BLOCK || self.buf.capacity() - self.buf.len() < SHORT_BLOCK + SLACK {
            return self.repeat_fields(fields, &block[..len]);
        }
        debug_assert!(self.n > 0, "a repeated group never starts a row");
        let at = self.buf.len();
        let head: &[u8; SHORT_BLOCK] = block[..SHORT_BLOCK].try_into().expect("a fixed slice");
        self.buf.extend_from_slice(head);
        self.buf.truncate(at + len);
        self.n += fields;
        self.wrote = true;
        Ok(())
    }

    /// A text field, quoted where it holds a comma, a quote or a line break.
    pub fn str(&mut self, s: &str) -> std::io::Result<()> {
        self.field()?;
        let b = s.as_bytes();
        self.wrote |= !b.is_empty();
        if !needs_quotes(b) {
            self.buf.extend_from_slice(b);
            return Ok(());
        }
        self.buf.push(b'"');
        for part in b.split_inclusive(|&c| c == b'"') {
            self.buf.extend_from_slice(part);
            if part.last() == Some(&b'"') {
                self.buf.push(b'"');
            }
        }
        self.buf.push(b'"');
        Ok(())
    }

    /// An empty field (a value that does not exist for this row).
    #[inline]
    pub fn empty(&mut self) -> std::io::Result<()> {
        self.field().map(|_| ())
    }

    /// End the row begun by the field writers; a row of another length than the first is
    /// refused.
    pub fn end_row(&mut self) -> std::io::Result<()> {
        let n = std::mem::take(&mut self.n);
        if !std::mem::take(&mut self.wrote) {
            // An empty record (or one empty field) reads back only quoted.
            if self.buf.capacity() - self.buf.len() < SLACK {
                self.flush_buf()?;
            }
            self.buf.extend_from_slice(b"\"\"");
        }
        self.buf.push(b'\n');
        match self.fields {
            None => self.fields = Some(n),
            Some(f) if f != n => {
                return Err(std::io::Error::other(format!(
                "CSV error: found record with {n} fields, but the previous record has {f} fields"
            )))
            }
            Some(_) => {}
        }
        Ok(())
    }

    /// Hand the buffered bytes to the writer.
    fn flush_buf(&mut self) -> std::io::Result<()> {
        self.out.write_all(&self.buf)?;
        self.buf.clear();
        Ok(())
    }

    /// Flush everything and hand back the writer.
    pub fn finish(mut self) -> std::io::Result<W> {
        self.flush_buf()?;
        self.out.flush()?;
        Ok(self.out)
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
/// A sensor group up to this many bytes is handed to the table as one fixed-size copy.
const SHORT_BLOCK: usize = 128;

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

    /// The `csv` crate's bytes for the same rows (the writer this one replaced).
    fn by_csv_crate(rows: &[Vec<Cell>]) -> Vec<u8> {
        let mut w = csv::WriterBuilder::new()
            .flexible(true)
            .from_writer(Vec::new());
        for r in rows {
            w.write_record(r.iter().map(|c| match c {
                Cell::F64(x) => crate::numeric::fmt::fmt_f64(*x),
                Cell::U64(n) => n.to_string(),
                Cell::Text(s) => s.clone(),
                Cell::Str(s) => s.to_string(),
                Cell::Empty => String::new(),
            }))
            .unwrap();
        }
        w.into_inner().unwrap()
    }

    #[test]
    fn rows_are_byte_identical_to_the_csv_crate() {
        let specials = [
            0.0,
            -0.0,
            1.0,
            52.0,
            1e-300,
            5e-324,
            f64::MAX,
            -1.25e21,
            0.1 + 0.2,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            17670.283530319506,
        ];
        let texts = [
            "plain",
            "a,b",
            "say \"hi\"",
            "\"",
            "line\nbreak",
            "cr\rhere",
            "",
            "µ·±",
        ];
        let mut rows: Vec<Vec<Cell>> = Vec::new();
        for (i, &x) in specials.iter().enumerate() {
            for t in &texts {
                rows.push(vec![
                    Cell::U64(i as u64 * 1_000_000_007),
                    Cell::F64(x),
                    Cell::F64(x), // the same value twice: the column's cache
                    Cell::Text(t.to_string()),
                    Cell::Str("plateau"),
                    Cell::Empty,
                    Cell::U64(u64::MAX),
                ]);
            }
        }
        // a record that is one empty field, and one of a single text
        let mut t = Table::append(Vec::new());
        let mut want_rows = rows.clone();
        for r in &rows {
            t.row(r.clone()).unwrap();
        }
        assert_eq!(t.finish().unwrap(), by_csv_crate(&want_rows));
        // rows longer than the buffer: many numbers, one long text
        let long: Vec<Cell> = (0..6000).map(|i| Cell::F64(i as f64 / 7.0)).collect();
        let text = vec![Cell::Text("ab\"c,".repeat(30_000)), Cell::F64(1.5)];
        for r in [long, text] {
            let mut t = Table::append(Vec::new());
            t.row(r.clone()).unwrap();
            t.row(r.clone()).unwrap();
            assert_eq!(t.finish().unwrap(), by_csv_crate(&[r.clone(), r]));
        }
        for single in [
            vec![Cell::Empty],
            vec![Cell::Text("x,y".into())],
            vec![Cell::Str("")],
        ] {
            let mut t = Table::append(Vec::new());
            t.row(single.clone()).unwrap();
            want_rows = vec![single];
            assert_eq!(t.finish().unwrap(), by_csv_crate(&want_rows));
        }
    }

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

    #[test]
    fn floats_are_written_as_ryu_writes_them() {
        // 10⁶ values: random bit patterns (every exponent, subnormals), short decimals, and
        // values around the switch to exponent form (1e16, 1e-5); plus the extremes.
        let mut s: u64 = 0x9E37_79B9_7F4A_7C15;
        let mut values = vec![0.0, -0.0, 5e-324, f64::MAX, f64::MIN_POSITIVE, 1e16, 1e-5];
        for i in 0..1_000_000u64 {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            values.push(match i % 4 {
                0 => f64::from_bits(s),
                1 => (s % 1_000_000) as f64 / 10f64.powi((s % 30) as i32),
                2 => (s >> 11) as f64 * 2f64.powi(-53) * 10f64.powi((s % 44) as i32 - 22),
                _ => -((s % 100_000) as f64) * 10f64.powi((s % 600) as i32 - 300),
            });
        }
        values.extend([f64::INFINITY, f64::NEG_INFINITY, f64::NAN, -f64::NAN]);
        let mut written = [b'x'; 40];
        for x in values {
            let f = Formatted::new(x);
            // the sensor columns' writer writes the same bytes
            let n = write_shortest(&mut written[1..], x);
            assert_eq!(&written[1..1 + n], &f.bytes[..f.len as usize], "{x:e}");
            if !x.is_finite() {
                continue;
            }
            let mut r = ryu::Buffer::new();
            assert_eq!(
                &f.bytes[..f.len as usize],
                r.format_finite(x).as_bytes(),
                "{x:e}"
            );
        }
        let mut digits = [0u8; 24];
        let wide = [
            10_000,
            65_535,
            99_999,
            100_000,
            1 << 32,
            u64::MAX - 1,
            u64::MAX,
        ];
        for v in (0..100_000).chain(wide) {
            let n = write_u64(&mut digits, v);
            assert_eq!(&digits[..n], v.to_string().as_bytes());
        }
    }

    #[test]
    fn a_row_of_another_length_is_refused() {
        let mut t = Table::new(Vec::new(), &["a", "b"]).unwrap();
        t.row([Cell::U64(1), Cell::U64(2)]).unwrap();
        let e = t.row([Cell::U64(1)]).unwrap_err();
        assert!(e.to_string().contains("1 fields"), "{e}");
    }
}
