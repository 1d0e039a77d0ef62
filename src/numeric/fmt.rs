//! Numbers as text: [`fmt_f64`] for files (shortest round-trip form), [`digits_before`] for
//! integers written into a caller's buffer, [`human`] for people, [`superscript`] for exponents
//! in words and on axes.

/// Format a float in the shortest form that reads back to the same f64.
pub fn fmt_f64(x: f64) -> String {
    if x.is_finite() {
        let mut b = ryu::Buffer::new();
        b.format_finite(x).to_string()
    } else if x.is_nan() {
        "NaN".into()
    } else if x > 0.0 {
        "inf".into()
    } else {
        "-inf".into()
    }
}

/// The decimal digits of `v` written right-aligned into `digits`, ending just before index
/// `end`; returns the index of the first digit. Written by hand (as `itoa` would, without its
/// two-digit table): the callers copy fixed-size blocks around it (curve.csv) or add a sign
/// (the SVG writer), which a formatter that returns its own buffer does not allow.
#[inline]
pub fn digits_before(digits: &mut [u8], end: usize, mut v: u64) -> usize {
    let mut i = end;
    loop {
        i -= 1;
        digits[i] = b'0' + (v % 10) as u8;
        v /= 10;
        if v == 0 {
            return i;
        }
    }
}

/// A number for people: plain for 1e-3 ≤ |x| < 1e7, else scientific (1e-300, not 0.000…).
pub fn human(x: f64) -> String {
    if x == 0.0 || !x.is_finite() || (1e-3..1e7).contains(&x.abs()) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// An integer in Unicode superscript digits (10⁻³⁰ axis labels).
pub fn superscript(n: i64) -> String {
    n.to_string()
        .chars()
        .map(|c| match c {
            '-' => '⁻',
            '0' => '⁰',
            '1' => '¹',
            '2' => '²',
            '3' => '³',
            '4' => '⁴',
            '5' => '⁵',
            '6' => '⁶',
            '7' => '⁷',
            '8' => '⁸',
            '9' => '⁹',
            other => other,
        })
        .collect()
}
