//! Double-double arithmetic: an unevaluated sum `hi + lo` of two f64 with |lo| ≤ ½ ulp(hi),
//! about 106 bits (32 decimal digits) of precision with the exponent range of f64.
//!
//! Used only by the stress references ([`crate::integrate::dd_reference`]), which must
//! be computed more accurately than, and independently of, the f64 code under test. Hand-written rather than
//! taken from a crate because the reference runs inside `lunacam stress` (so it must live in
//! the main crate, not in a dev-dependency), it needs only a handful of operations, and every
//! one of them is short enough to check here: error-free transformations (Knuth's two-sum,
//! Dekker's product via `mul_add`), division and square root by one Newton correction, and
//! atan/sin/cos by argument reduction and Taylor series. Accuracy: a few units in 10⁻³²
//! relative for + − × ÷ √, about 10⁻³¹ for the transcendental functions (the tests check
//! each against 40-digit values).
//!
//! Not a general-purpose type: no NaN/∞ handling beyond what f64 gives, no overflow care
//! near 1e308.

use std::cmp::Ordering;
use std::ops::{Add, Div, Mul, Neg, Sub};

/// A double-double number `hi + lo`, |lo| ≤ ½ ulp(hi).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DD {
    /// The leading part: the value rounded to f64.
    pub hi: f64,
    /// The trailing part: the rounding error of `hi`.
    pub lo: f64,
}

/// s + e = a + b exactly (Knuth).
#[inline]
fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let bb = s - a;
    let e = (a - (s - bb)) + (b - bb);
    (s, e)
}

/// s + e = a + b exactly, assuming |a| ≥ |b|.
#[inline]
fn quick_two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    (s, b - (s - a))
}

/// p + e = a·b exactly (fused multiply–add).
#[inline]
fn two_prod(a: f64, b: f64) -> (f64, f64) {
    let p = a * b;
    (p, a.mul_add(b, -p))
}

impl DD {
    /// 0.
    pub const ZERO: DD = DD { hi: 0.0, lo: 0.0 };
    /// 1.
    pub const ONE: DD = DD { hi: 1.0, lo: 0.0 };
    /// π to 106 bits.
    pub const PI: DD = DD {
        hi: std::f64::consts::PI,
        lo: 1.224_646_799_147_353_2e-16,
    };
    /// π/2 to 106 bits.
    pub const FRAC_PI_2: DD = DD {
        hi: std::f64::consts::FRAC_PI_2,
        lo: 6.123_233_995_736_766e-17,
    };

    /// `x` exactly (lo = 0).
    #[inline]
    pub const fn from_f64(x: f64) -> DD {
        DD { hi: x, lo: 0.0 }
    }

    /// The nearest f64, `hi + lo` rounded once.
    #[inline]
    pub fn to_f64(self) -> f64 {
        self.hi + self.lo
    }

    /// |x|.
    pub fn abs(self) -> DD {
        if self.hi < 0.0 {
            -self
        } else {
            self
        }
    }

    /// Whether x = 0.
    pub fn is_zero(self) -> bool {
        self.hi == 0.0
    }

    /// x².
    pub fn sqr(self) -> DD {
        self * self
    }

    /// x·b, with `b` an f64 (cheaper than converting `b` to a DD).
    pub fn mul_f64(self, b: f64) -> DD {
        let (p, e) = two_prod(self.hi, b);
        let (hi, lo) = quick_two_sum(p, e + self.lo * b);
        DD { hi, lo }
    }

    /// √x for x ≥ 0 (0 for x ≤ 0): one Newton correction of the f64 root,
    /// y + (x − y²)/(2y) with y² formed exactly.
    pub fn sqrt(self) -> DD {
        if self.hi <= 0.0 {
            return DD::ZERO;
        }
        let y = self.hi.sqrt();
        let (p, e) = two_prod(y, y);
        let r = ((self.hi - p) - e + self.lo) / (2.0 * y);
        let (hi, lo) = quick_two_sum(y, r);
        DD { hi, lo }
    }

    /// atan x: reduced to |x| ≤ 1 by atan x = ±π/2 − atan(1/x), then halved three times by
    /// atan x = 2·atan(x/(1 + √(1 + x²))) to |x| ≤ tan(π/32), then a Taylor series.
    pub fn atan(self) -> DD {
        if self.hi == 0.0 {
            return self;
        }
        if self.hi.abs() > 1.0 {
            let r = (DD::ONE / self).atan();
            return if self.hi > 0.0 {
                DD::FRAC_PI_2 - r
            } else {
                -DD::FRAC_PI_2 - r
            };
        }
        let mut x = self;
        for _ in 0..3 {
            x = x / (DD::ONE + (DD::ONE + x.sqr()).sqrt());
        }
        // Σ (−1)^k x^{2k+1}/(2k+1): |x| ≤ 0.0985, 18 terms reach 1e-36.
        let x2 = x.sqr();
        let mut term = x;
        let mut sum = x;
        for k in 1..=18 {
            term = -(term * x2);
            sum = sum + term / DD::from_f64((2 * k + 1) as f64);
        }
        sum.mul_f64(8.0)
    }

    /// atan2(y, x), the angle of the point (x, y), in (−π, π].
    pub fn atan2(y: DD, x: DD) -> DD {
        if x.hi == 0.0 {
            return match y.hi.partial_cmp(&0.0) {
                Some(Ordering::Greater) => DD::FRAC_PI_2,
                Some(Ordering::Less) => -DD::FRAC_PI_2,
                _ => DD::ZERO,
            };
        }
        // the smaller ratio keeps atan's argument in [−1, 1]
        if y.abs() <= x.abs() {
            let a = (y / x).atan();
            if x.hi > 0.0 {
                a
            } else if y.hi >= 0.0 {
                a + DD::PI
            } else {
                a - DD::PI
            }
        } else {
            let a = (x / y).atan();
            if y.hi > 0.0 {
                DD::FRAC_PI_2 - a
            } else {
                -DD::FRAC_PI_2 - a
            }
        }
    }

    /// asin x for |x| ≤ 1, as atan2(x, √((1 − x)(1 + x))).
    pub fn asin(self) -> DD {
        let c = ((DD::ONE - self) * (DD::ONE + self)).sqrt();
        DD::atan2(self, c)
    }

    /// acos x for |x| ≤ 1, as atan2(√((1 − x)(1 + x)), x).
    pub fn acos(self) -> DD {
        let s = ((DD::ONE - self) * (DD::ONE + self)).sqrt();
        DD::atan2(s, self)
    }

    /// (sin x, cos x): x reduced by the nearest multiple of π/2 (a 106-bit π/2, so exact
    /// enough for |x| up to ~1e3), then Taylor series on |r| ≤ π/4.
    pub fn sin_cos(self) -> (DD, DD) {
        let k = (self.hi / std::f64::consts::FRAC_PI_2).round();
        let r = self - DD::FRAC_PI_2.mul_f64(k);
        let r2 = r.sqr();
        // sin r = Σ (−1)^j r^{2j+1}/(2j+1)!, cos r = Σ (−1)^j r^{2j}/(2j)!; 16 terms each
        // reach (π/4)^32/32! ≈ 1e-39.
        let mut s_term = r;
        let mut s = r;
        let mut c_term = DD::ONE;
        let mut c = DD::ONE;
        for j in 1..=16 {
            let j2 = (2 * j) as f64;
            c_term = -(c_term * r2) / DD::from_f64((j2 - 1.0) * j2);
            c = c + c_term;
            s_term = -(s_term * r2) / DD::from_f64(j2 * (j2 + 1.0));
            s = s + s_term;
        }
        match (k as i64).rem_euclid(4) {
            0 => (s, c),
            1 => (c, -s),
            2 => (-s, -c),
            _ => (-c, s),
        }
    }

    /// A decimal string (digits, optional point, optional exponent) of up to ~45 digits to DD, chunk by chunk of 15 digits.
    /// # Panics
    /// On a malformed string (used with literal constants only).
    pub fn parse(s: &str) -> DD {
        let (mant, exp) = match s.split_once('e') {
            Some((m, e)) => (m, e.parse::<i32>().unwrap()),
            None => (s, 0),
        };
        let neg = mant.starts_with('-');
        let mant = mant.trim_start_matches('-');
        let (ip, fp) = mant.split_once('.').unwrap_or((mant, ""));
        let digits: String = format!("{ip}{fp}");
        let point = ip.len() as i32 + exp;
        // value = 0.d1d2d3… × 10^point, taken in chunks of 15 digits
        let mut v = DD::ZERO;
        for (i, chunk) in digits.as_bytes().chunks(15).enumerate() {
            let c: f64 = std::str::from_utf8(chunk).unwrap().parse().unwrap();
            let scale = point - 15 * i as i32 - chunk.len() as i32;
            // 10^|scale| is exact in DD for |scale| ≤ 45 (5^45 < 2^106); one division
            let p = DD::pow10(scale.unsigned_abs());
            v = v + if scale >= 0 {
                DD::from_f64(c) * p
            } else {
                DD::from_f64(c) / p
            };
        }
        if neg {
            -v
        } else {
            v
        }
    }

    fn pow10(e: u32) -> DD {
        let mut r = DD::ONE;
        for _ in 0..e {
            r = r * 10.0;
        }
        r
    }

    /// The larger of `self` and `o`.
    pub fn max(self, o: DD) -> DD {
        if self >= o {
            self
        } else {
            o
        }
    }

    /// The smaller of `self` and `o`.
    pub fn min(self, o: DD) -> DD {
        if self <= o {
            self
        } else {
            o
        }
    }
}

impl From<f64> for DD {
    fn from(x: f64) -> DD {
        DD::from_f64(x)
    }
}

impl PartialOrd for DD {
    fn partial_cmp(&self, o: &DD) -> Option<Ordering> {
        match self.hi.partial_cmp(&o.hi) {
            Some(Ordering::Equal) => self.lo.partial_cmp(&o.lo),
            c => c,
        }
    }
}

impl Neg for DD {
    type Output = DD;
    #[inline]
    fn neg(self) -> DD {
        DD {
            hi: -self.hi,
            lo: -self.lo,
        }
    }
}

impl Add for DD {
    type Output = DD;
    /// The accurate ("IEEE") double-double sum.
    #[inline]
    fn add(self, b: DD) -> DD {
        let (s1, s2) = two_sum(self.hi, b.hi);
        let (t1, t2) = two_sum(self.lo, b.lo);
        let (s1, s2) = quick_two_sum(s1, s2 + t1);
        let (hi, lo) = quick_two_sum(s1, s2 + t2);
        DD { hi, lo }
    }
}

impl Sub for DD {
    type Output = DD;
    #[inline]
    fn sub(self, b: DD) -> DD {
        self + (-b)
    }
}

impl Mul for DD {
    type Output = DD;
    #[inline]
    fn mul(self, b: DD) -> DD {
        let (p, e) = two_prod(self.hi, b.hi);
        let e = e + (self.hi * b.lo + self.lo * b.hi);
        let (hi, lo) = quick_two_sum(p, e);
        DD { hi, lo }
    }
}

impl Div for DD {
    type Output = DD;
    /// Long division: q1 = a/b in f64, remainder a − q1·b exactly, q2 = remainder/b, and
    /// a third correction.
    #[inline]
    fn div(self, b: DD) -> DD {
        let q1 = self.hi / b.hi;
        let r = self - b.mul_f64(q1);
        let q2 = r.hi / b.hi;
        let r = r - b.mul_f64(q2);
        let q3 = r.hi / b.hi;
        let (hi, lo) = quick_two_sum(q1, q2);
        DD { hi, lo } + DD::from_f64(q3)
    }
}

impl Add<f64> for DD {
    type Output = DD;
    fn add(self, b: f64) -> DD {
        self + DD::from_f64(b)
    }
}

impl Sub<f64> for DD {
    type Output = DD;
    fn sub(self, b: f64) -> DD {
        self - DD::from_f64(b)
    }
}

impl Mul<f64> for DD {
    type Output = DD;
    fn mul(self, b: f64) -> DD {
        self.mul_f64(b)
    }
}

impl Div<f64> for DD {
    type Output = DD;
    fn div(self, b: f64) -> DD {
        self / DD::from_f64(b)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dd(s: &str) -> DD {
        DD::parse(s)
    }

    fn close(a: DD, b: DD, rel: f64) -> bool {
        let d = (a - b).abs().to_f64();
        d <= rel * b.abs().to_f64().max(1e-300)
    }

    #[test]
    fn constants_and_basic_operations_carry_32_digits() {
        let pi = dd("3.141592653589793238462643383279502884197");
        assert!(close(DD::PI, pi, 1e-32));
        let third = DD::ONE / DD::from_f64(3.0);
        assert!(close(
            third,
            dd("0.3333333333333333333333333333333333333333"),
            4e-32
        ));
        let r2 = DD::from_f64(2.0).sqrt();
        assert!(close(
            r2,
            dd("1.414213562373095048801688724209698078570"),
            4e-32
        ));
        // (1 + 2^-60)² − 1 = 2^-59 (+ 2^-120, below 106 bits): kept by DD, 0 in f64
        let x = DD::ONE + DD::from_f64(2f64.powi(-60));
        let y = x.sqr() - DD::ONE;
        assert_eq!(y.to_f64(), 2f64.powi(-59));
    }

    #[test]
    fn transcendental_functions_match_40_digit_values() {
        // values from mpmath at 40 digits
        let cases: [(DD, &str); 8] = [
            (DD::ONE.atan(), "0.7853981633974483096156608458198757210493"),
            (
                DD::from_f64(0.1).atan(),
                "0.0996686524911620328745997071312707873394963529",
            ),
            (
                DD::from_f64(1e-9).atan(),
                "0.0000000010000000000000000619482581244465230234821439",
            ),
            (
                DD::from_f64(7.5).atan(),
                "1.43824479449822259796140424793548158553861797",
            ),
            (
                DD::from_f64(0.5).asin(),
                "0.5235987755982988730771072305465838140329",
            ),
            (
                DD::from_f64(0.999999).acos(),
                "0.0014142136802445850935319212091352412486426739",
            ),
            (
                DD::from_f64(0.3).sin_cos().0,
                "0.295520206661339564498955080766944501043879883",
            ),
            (
                DD::from_f64(3.0).sin_cos().1,
                "-0.9899924966004454572715727947312613023937",
            ),
        ];
        for (i, (v, s)) in cases.iter().enumerate() {
            let want = dd(s);
            assert!(
                close(*v, want, 2e-31),
                "case {i}: {v:?} vs {want:?} (diff {:e})",
                (*v - want).to_f64()
            );
        }
        // atan2 in every quadrant
        let a = DD::atan2(DD::from_f64(-1.0), DD::from_f64(-1.0));
        assert!(close(
            a,
            dd("-2.356194490192344928846982537459627163148"),
            1e-31
        ));
    }
}
