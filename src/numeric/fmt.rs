//! Numbers as text: [`fmt_f64`] for files (shortest round-trip form), [`human`] for people.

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

/// A number for people: plain for 1e-3 ≤ |x| < 1e7, else scientific (1e-300, not 0.000…).
pub fn human(x: f64) -> String {
    if x == 0.0 || !x.is_finite() || (1e-3..1e7).contains(&x.abs()) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}
