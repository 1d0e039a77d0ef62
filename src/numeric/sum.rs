//! Compensated (Neumaier) summation: one implementation for the samplers, the quadrature
//! panels and the ray-cast references.

/// Neumaier's improved Kahan–Babuška summation.
#[derive(Debug, Clone, Copy, Default)]
pub struct Neumaier {
    /// The running sum.
    pub sum: f64,
    /// The compensation: the rounding errors of the additions so far.
    pub comp: f64,
}

impl Neumaier {
    #[inline]
    pub fn add(&mut self, v: f64) {
        let t = self.sum + v;
        if self.sum.abs() >= v.abs() {
            self.comp += (self.sum - t) + v;
        } else {
            self.comp += (v - t) + self.sum;
        }
        self.sum = t;
    }

    pub fn merge(&mut self, other: &Neumaier) {
        self.add(other.sum);
        self.add(other.comp);
    }

    pub fn total(&self) -> f64 {
        if self.sum.is_finite() {
            self.sum + self.comp
        } else {
            self.sum
        }
    }
}

/// The Neumaier sum of `values`, `sum + comp` (panels can number in the hundreds and span
/// many magnitudes).
pub fn compensated_sum(values: impl Iterator<Item = f64>) -> f64 {
    let mut acc = Neumaier::default();
    for v in values {
        acc.add(v);
    }
    acc.sum + acc.comp
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn compensated_summation() {
        // 1 + 2^24 × 2^-53: naive summation loses every small term.
        let mut acc = Neumaier::default();
        acc.add(1.0);
        for _ in 0..1 << 24 {
            acc.add(f64::EPSILON / 2.0);
        }
        assert_eq!(acc.total(), 1.0 + (1u64 << 24) as f64 * f64::EPSILON / 2.0);
        let mut inf = Neumaier::default();
        inf.add(f64::INFINITY);
        inf.add(1.0);
        assert_eq!(inf.total(), f64::INFINITY);
    }
}
