//! The table writer: [`Table`] streams rows of [`Cell`]s (see the module above).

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
pub(super) fn write_shortest(dst: &mut [u8], x: f64) -> usize {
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
pub(super) fn write_u64(dst: &mut [u8], v: u64) -> usize {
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

/// A repeated group up to this many bytes is copied by [`Table::repeat_block`] as fixed-size
/// copies (one of half this size, or two that overlap).
pub(super) const SHORT_BLOCK: usize = 128;

/// Size of a table's buffer \[bytes\]: 1 MiB, because the kernel's cost of a buffered write
/// falls with its size (a 40 MB file on this project's CI-class machine: 17.5 ms of system
/// time in 64 KiB writes, 14.0 ms in 1 MiB writes, 13.3 ms in 4 MiB writes), and a long run's
/// curve.csv is tens of MB (200 000 frames with the sensor: 41 MB). A killed run loses at most
/// this buffer's rows (and, where a [`BackgroundWriter`](super::BackgroundWriter) writes them,
/// the blocks still queued for its thread: at most 3 MiB more), which `--resume` computes
/// again.
const BUFFER: usize = 1 << 20;
/// Room made free in the buffer before each field: the longest number cell (24 bytes) and
/// its comma, copied as a fixed 24-byte block and cut to length.
const SLACK: usize = 32;

/// A streaming CSV table: a header, then rows, buffered; [`Table::finish`] flushes.
///
/// A row is written either whole ([`Table::row`], from [`Cell`]s) or field by field
/// ([`Table::f64`], [`Table::u64`], [`Table::str`], [`Table::empty`], then
/// [`Table::end_row`]: no `Cell` is built, which is what curve.csv's writer uses); both go
/// through the same field writers, so their bytes are the same.
///
/// The buffer is a fixed, initialised block with a length of its own (not a `Vec`): a field
/// is a fixed-size copy at a position and a new length, with no capacity to check and no
/// `truncate` after, and a group of fields can be copied as two fixed-size halves that
/// overlap ([`Table::repeat_block`]), which a `Vec` cannot do without `unsafe`.
pub struct Table<W: BlockSink> {
    out: W,
    /// Bytes not yet handed to `out`: the first `len` (flushed when a field would not fit).
    buf: Block,
    len: usize,
    /// Per column, the last float written there.
    last: Vec<Option<Formatted>>,
    /// Fields of the first row written: every later row must have as many.
    fields: Option<usize>,
    /// Fields of the row being written so far.
    n: usize,
    /// Whether the row being written has a byte or a second field (else it must be `""`).
    wrote: bool,
}

impl<W: BlockSink> Table<W> {
    /// A table whose header is already written (continuing an interrupted file).
    pub fn append(w: W) -> Self {
        Table {
            out: w,
            buf: new_block(),
            len: 0,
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

    /// Where the next `n` bytes (`n` at most [`BUFFER`]) go, with at least `n` bytes free
    /// from there: the buffer is flushed first where they would not fit.
    #[inline(always)]
    fn room(&mut self, n: usize) -> std::io::Result<usize> {
        if self.len > BUFFER - n {
            self.flush_buf()?;
            return Ok(0);
        }
        Ok(self.len)
    }

    /// Start the next field: room for a number, and its comma. Where the field's bytes go.
    #[inline]
    fn field(&mut self) -> std::io::Result<usize> {
        let at = self.room(SLACK)?;
        // the comma is stored either way (one store, no branch) but counted only after the
        // row's first field; a first field's bytes overwrite it
        self.buf[at] = b',';
        let comma = self.n > 0;
        self.wrote |= comma;
        self.n += 1;
        let at = at + comma as usize;
        self.len = at;
        Ok(at)
    }

    /// A float field, in shortest round-trip form; the column's last text is reused when the
    /// value repeats.
    #[inline]
    pub fn f64(&mut self, x: f64) -> std::io::Result<()> {
        let col = self.n;
        let at = self.field()?;
        if self.last.len() <= col {
            self.last.resize(col + 1, None);
        }
        let f = match &self.last[col] {
            Some(f) if f.bits == x.to_bits() => f,
            _ => self.last[col].insert(Formatted::new(x)),
        };
        // a fixed 24-byte copy, then the length: no call to memcpy for a short cell
        self.buf[at..at + 24].copy_from_slice(&f.bytes);
        self.len = at + f.len as usize;
        self.wrote = true;
        Ok(())
    }

    /// An unsigned integer field.
    #[inline]
    pub fn u64(&mut self, v: u64) -> std::io::Result<()> {
        let at = self.field()?;
        // Written by hand rather than through `itoa`: the digits are written right-aligned
        // ending at byte 20 of a 44-byte block, and the 24 bytes from the first digit are
        // copied whole, then cut: a fixed-size copy, no call to memcpy, no digit count.
        let mut digits = [0u8; 44];
        let i = crate::numeric::fmt::digits_before(&mut digits, 20, v);
        self.buf[at..at + 24].copy_from_slice(&digits[i..i + 24]);
        self.len = at + 20 - i;
        self.wrote = true;
        Ok(())
    }

    /// `bytes` appended as they are, of any length: through the buffer, or (longer than the
    /// whole buffer) straight to the writer after it.
    fn put(&mut self, bytes: &[u8]) -> std::io::Result<()> {
        if bytes.len() > BUFFER - self.len {
            self.flush_buf()?;
            if bytes.len() > BUFFER {
                return self.out.put_bytes(bytes);
            }
        }
        self.buf[self.len..self.len + bytes.len()].copy_from_slice(bytes);
        self.len += bytes.len();
        Ok(())
    }

    /// `fields` fields whose bytes (with their commas) were written before or elsewhere:
    /// copied, not formatted again.
    #[cold]
    #[inline(never)]
    fn repeat_fields(&mut self, fields: usize, bytes: &[u8]) -> std::io::Result<()> {
        // the first field's comma is in `bytes` only when it was not the row's first field
        debug_assert!(self.n > 0, "a repeated group never starts a row");
        self.put(bytes)?;
        self.n += fields;
        self.wrote = true;
        Ok(())
    }

    /// [`Table::repeat_fields`] of the first `len` bytes of `block`: up to [`SHORT_BLOCK`]
    /// bytes as fixed-size copies (no call to memcpy; the sensor's eight fields are about 60
    /// to 125 bytes), a longer group as it is. The group's first half of [`SHORT_BLOCK`] is
    /// copied, and where it is longer, its last half or (up to three quarters) its last
    /// quarter, ending at `len`: the copies overlap, every byte of the group is written, and
    /// none after it is counted.
    #[inline(always)]
    pub(super) fn repeat_block<const N: usize>(
        &mut self,
        fields: usize,
        block: &[u8; N],
        len: usize,
    ) -> std::io::Result<()> {
        const HALF: usize = SHORT_BLOCK / 2;
        const { assert!(N >= SHORT_BLOCK, "a block holds SHORT_BLOCK bytes to copy") };
        if len > SHORT_BLOCK {
            return self.repeat_fields(fields, &block[..len]);
        }
        debug_assert!(self.n > 0, "a repeated group never starts a row");
        let at = self.room(SHORT_BLOCK)?;
        let dst = &mut self.buf[at..at + SHORT_BLOCK];
        const QUARTER: usize = SHORT_BLOCK / 4;
        dst[..HALF].copy_from_slice(&block[..HALF]);
        if len > HALF + QUARTER {
            dst[len - HALF..len].copy_from_slice(&block[len - HALF..len]);
        } else if len > HALF {
            dst[len - QUARTER..len].copy_from_slice(&block[len - QUARTER..len]);
        }
        self.len = at + len;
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
            return self.put(b);
        }
        self.put(b"\"")?;
        for part in b.split_inclusive(|&c| c == b'"') {
            self.put(part)?;
            if part.last() == Some(&b'"') {
                self.put(b"\"")?;
            }
        }
        self.put(b"\"")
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
        let mut at = self.room(3)?;
        if !std::mem::take(&mut self.wrote) {
            // An empty record (or one empty field) reads back only quoted.
            self.buf[at..at + 2].copy_from_slice(b"\"\"");
            at += 2;
        }
        self.buf[at] = b'\n';
        self.len = at + 1;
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
        self.out.put_block(&mut self.buf, self.len)?;
        self.len = 0;
        Ok(())
    }

    /// The writer (for tests of what it has been handed).
    #[cfg(test)]
    pub(super) fn writer(&self) -> &W {
        &self.out
    }

    /// Flush everything (every byte written: [`BlockSink::flush_all`]) and hand back the
    /// writer.
    pub fn finish(mut self) -> std::io::Result<W> {
        self.flush_buf()?;
        self.out.flush_all()?;
        Ok(self.out)
    }
}

/// A table's buffer: [`BUFFER`] bytes.
pub type Block = Box<[u8; BUFFER]>;

/// A new, zeroed [`Block`].
pub(super) fn new_block() -> Block {
    vec![0; BUFFER]
        .into_boxed_slice()
        .try_into()
        .expect("a buffer of BUFFER bytes")
}

/// Where a [`Table`]'s bytes go: every `Write` (written where handed), and
/// [`BackgroundWriter`](super::BackgroundWriter), which hands the full buffer to a thread of
/// its own and gives the table an empty one back.
pub trait BlockSink {
    /// The first `len` bytes of `block`, after every byte handed before; `block` may be
    /// exchanged for another (its contents are then the table's to overwrite).
    fn put_block(&mut self, block: &mut Block, len: usize) -> std::io::Result<()>;
    /// `bytes` (longer than a block), after every byte handed before.
    fn put_bytes(&mut self, bytes: &[u8]) -> std::io::Result<()>;
    /// Every byte handed is written to its destination and flushed.
    fn flush_all(&mut self) -> std::io::Result<()>;
}

impl<W: Write> BlockSink for W {
    fn put_block(&mut self, block: &mut Block, len: usize) -> std::io::Result<()> {
        self.write_all(&block[..len])
    }

    fn put_bytes(&mut self, bytes: &[u8]) -> std::io::Result<()> {
        self.write_all(bytes)
    }

    fn flush_all(&mut self) -> std::io::Result<()> {
        self.flush()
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
        // and a text longer than the buffer without quotes: written past the buffer
        let plain = vec![Cell::F64(2.5), Cell::Text("plain".repeat(40_000))];
        for r in [long, text, plain] {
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
        // where the fast path stops looking for a '+' (below 1e15) and zmij's exponent form
        // begins (1e16), and the sensor's kind of values (electrons, noise, SNR, DN means)
        values.extend([
            999_999_999_999_999.9,
            1e15,
            1e15 + 0.125,
            -1e15,
            9_999_999_999_999_998.0,
            1e16,
            1.000_000_000_000_000_2e16,
            -1e16,
            17670.283530319506,
            0.0375,
            3e-4,
            4095.0,
        ]);
        for i in 0..1000 {
            let s = 1e5 / (1.0 + i as f64).powi(2);
            let n = (s + 169.0 + 3.3 * 3.3 / 12.0).sqrt();
            values.extend([s, n, s / n, 100.0 + (s + 0.0375).min(13500.0) / 3.3]);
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
    fn a_repeated_group_is_copied_as_it_is() {
        // Table::repeat_block (fixed-size copies that overlap) against the same bytes put as
        // they are (Table::repeat_fields): every length from 0 to past SHORT_BLOCK, at every
        // offset of the buffer (the rows flush it on the way).
        let mut block = [0u8; 2 * SHORT_BLOCK];
        for (i, b) in block.iter_mut().enumerate() {
            *b = b'a' + (i % 26) as u8;
        }
        let mut fast = Table::append(Vec::new());
        let mut slow = Table::append(Vec::new());
        // about 73 bytes a round: enough rounds for the rows to flush the buffer four times
        for round in 0..5000 * (BUFFER >> 16) {
            let len = round % (SHORT_BLOCK + 10);
            fast.u64(round as u64).unwrap();
            slow.u64(round as u64).unwrap();
            fast.repeat_block(2, &block, len).unwrap();
            slow.repeat_fields(2, &block[..len]).unwrap();
            fast.end_row().unwrap();
            slow.end_row().unwrap();
        }
        let (got, want) = (fast.finish().unwrap(), slow.finish().unwrap());
        assert!(want.len() > 4 * BUFFER, "{} bytes", want.len());
        assert!(got == want, "the copied groups differ");
    }

    #[test]
    fn a_row_of_another_length_is_refused() {
        let mut t = Table::new(Vec::new(), &["a", "b"]).unwrap();
        t.row([Cell::U64(1), Cell::U64(2)]).unwrap();
        let e = t.row([Cell::U64(1)]).unwrap_err();
        assert!(e.to_string().contains("1 fields"), "{e}");
    }
}
