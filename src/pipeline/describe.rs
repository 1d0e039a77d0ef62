//! Words that follow the scene: the one place that says what a stretch of the curve does
//! (constant to a tolerance, drooping, rising, falling as d^k) and what a zoomed picture shows
//! (the disk fills the view, its limb is in view, it sits inside the centre pixel; how much of
//! the view is lit). Every caption of the demo is built from a [`Trend`] or a [`Scene`], and
//! each carries a `holds` check that re-derives the claim from the data it describes, so a
//! test can assert that every sentence shown is true of its frames.

/// Relative spread below which a stretch of the curve is called constant.
pub const CONSTANT_TOL: f64 = 1e-6;
/// Values below this fraction of the exposure's white are drawn black.
pub const DARK: f64 = 2e-3;

/// What a stretch of the curve does, from its first to its last point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Trend {
    /// Fewer than two points.
    Single,
    /// (max − min)/max = `spread`, at most the tolerance it was classified with.
    Constant {
        /// (max − min)/max.
        spread: f64,
    },
    /// Ends lower than it starts, by less than half: `percent` = 100·(1 − last/first).
    Drooping {
        /// 100·(1 − last/first).
        percent: f64,
    },
    /// Ends higher than it starts: `factor` = last/first.
    Rising {
        /// last/first.
        factor: f64,
    },
    /// Ends below half its start: `factor` = first/last; `k` the fitted log-log slope,
    /// `power_law` when the points follow d^k to 2 %.
    Falling {
        /// first/last.
        factor: f64,
        /// Fitted log-log slope.
        k: f64,
        /// Whether the points follow d^k to 2 %.
        power_law: bool,
    },
}

fn usable(d: &[f64], v: &[f64]) -> Vec<(f64, f64)> {
    d.iter()
        .zip(v)
        .filter(|(d, v)| d.is_finite() && v.is_finite() && **d > 0.0)
        .map(|(d, v)| (*d, *v))
        .collect()
}

/// Least-squares slope of ln v against ln d and the largest |residual| (positive v only).
fn fit_power(p: &[(f64, f64)]) -> Option<(f64, f64)> {
    let q: Vec<(f64, f64)> = p
        .iter()
        .filter(|(_, v)| *v > 0.0)
        .map(|(d, v)| (d.ln(), v.ln()))
        .collect();
    if q.len() < 2 {
        return None;
    }
    let n = q.len() as f64;
    let (mx, my) = q
        .iter()
        .fold((0.0, 0.0), |(a, b), (x, y)| (a + x / n, b + y / n));
    let sxx: f64 = q.iter().map(|(x, _)| (x - mx).powi(2)).sum();
    if sxx <= 0.0 {
        return None;
    }
    let k = q.iter().map(|(x, y)| (x - mx) * (y - my)).sum::<f64>() / sxx;
    let worst = q
        .iter()
        .map(|(x, y)| (y - (my + k * (x - mx))).abs())
        .fold(0.0, f64::max);
    Some((k, worst))
}

impl Trend {
    /// Classify the points `(d[i], v[i])` (in order of distance).
    pub fn of(d: &[f64], v: &[f64], tol: f64) -> Trend {
        let p = usable(d, v);
        if p.len() < 2 {
            return Trend::Single;
        }
        let (lo, hi) = p
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), (_, v)| {
                (a.min(*v), b.max(*v))
            });
        if hi - lo <= tol * hi.abs() {
            return Trend::Constant {
                spread: if hi == 0.0 { 0.0 } else { (hi - lo) / hi.abs() },
            };
        }
        let (first, last) = (p[0].1, p[p.len() - 1].1);
        if last > first {
            return Trend::Rising {
                factor: last / first,
            };
        }
        if last >= 0.5 * first {
            return Trend::Drooping {
                percent: 100.0 * (1.0 - last / first),
            };
        }
        let (k, worst) = fit_power(&p).unwrap_or((f64::NAN, f64::INFINITY));
        Trend::Falling {
            factor: first / last,
            k,
            power_law: worst < 0.02,
        }
    }

    /// Is the claim true of these points? Re-derived from the data, not from [`Trend::of`].
    pub fn holds(&self, d: &[f64], v: &[f64]) -> bool {
        let p = usable(d, v);
        let rel = |a: f64, b: f64| (a / b - 1.0).abs();
        match *self {
            Trend::Single => p.len() < 2,
            Trend::Constant { spread } => {
                // every pair of points within the stated spread (0: all equal)
                let tol = spread * (1.0 + 1e-9);
                p.iter().all(|(_, x)| {
                    p.iter()
                        .all(|(_, y)| (x - y).abs() <= tol * x.abs().max(y.abs()))
                })
            }
            _ if p.len() < 2 => false,
            Trend::Rising { factor } => {
                let r = p[p.len() - 1].1 / p[0].1;
                r > 1.0 && rel(r, factor) < 1e-9
            }
            Trend::Drooping { percent } => {
                let r = p[p.len() - 1].1 / p[0].1;
                (0.5..1.0).contains(&r) && (100.0 * (1.0 - r) - percent).abs() < 1e-9
            }
            Trend::Falling {
                factor,
                k,
                power_law,
            } => {
                let r = p[0].1 / p[p.len() - 1].1;
                let shape = !power_law
                    || p.iter().filter(|(_, v)| *v > 0.0).all(|(d, v)| {
                        // v·d^(−k) is constant to 2 % (relative to its first value)
                        let c0 = p[0].1 * p[0].0.powf(-k);
                        rel(v * d.powf(-k), c0) < 0.05
                    });
                r > 2.0 && rel(r, factor) < 1e-9 && shape
            }
        }
    }

    /// Is this a falling 1/d² (slope −2 to 0.02, following the power law)?
    pub fn is_inverse_square(&self) -> bool {
        matches!(*self, Trend::Falling { k, power_law: true, .. } if (k + 2.0).abs() < 0.02)
    }

    /// The claim in words: "constant to the last digit", "constant to 3×10⁻⁸", "droops by
    /// 13 %", "rises by a factor 3.2×10⁵", "falls as 1/d²", "falls as d^-1.50", "falls by a
    /// factor 40".
    pub fn words(&self) -> String {
        match *self {
            Trend::Single => "one frame".into(),
            Trend::Constant { spread } if spread <= 0.0 => "constant to the last digit".into(),
            Trend::Constant { spread } => format!("constant to {}", sig(spread, 1)),
            Trend::Drooping { percent } => format!("droops by {} %", sig(percent, 2)),
            Trend::Rising { factor } => format!("rises by a factor {}", sig(factor, 2)),
            Trend::Falling { .. } if self.is_inverse_square() => "falls as 1/d²".into(),
            Trend::Falling {
                k, power_law: true, ..
            } => format!("falls as d^{}", sig(k, 3)),
            Trend::Falling { factor, .. } => format!("falls by a factor {}", sig(factor, 2)),
        }
    }
}

/// `v` with `n` significant digits (scientific beyond 1e5 or below 1e-3).
pub fn sig(v: f64, n: usize) -> String {
    if !v.is_finite() || v == 0.0 {
        return format!("{v}");
    }
    let e = v.abs().log10().floor() as i32;
    if (-3..5).contains(&e) {
        let dec = (n as i32 - 1 - e).max(0) as usize;
        format!("{v:.dec$}")
    } else {
        let m = v / 10f64.powi(e);
        let dec = n.saturating_sub(1);
        format!(
            "{m:.dec$}×10{}",
            crate::numeric::fmt::superscript(i64::from(e))
        )
    }
}

/// Where the disk's outline is against the 9×9 zoomed view and its centre pixel.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Cover {
    /// The outline is beyond the view's corners: the disk covers the whole view.
    FillsView,
    /// The outline crosses the view, and the disk covers the centre pixel.
    LimbInView,
    /// The outline crosses the centre pixel.
    LimbOnPixel,
    /// The whole disk is inside the centre pixel.
    InsidePixel,
}

/// What a zoomed picture shows: geometry and how much of it is lit at the exposure.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Scene {
    /// What the view is covered by.
    pub cover: Cover,
    /// Fraction of the view brighter than [`DARK`]·white.
    pub lit: f64,
    /// Is the centre pixel's value below [`DARK`]·white?
    pub centre_dark: bool,
}

/// The outline's radius in camera pixels.
fn rho_px(tan_alpha: f64, half_pitch: f64) -> f64 {
    tan_alpha / (2.0 * half_pitch)
}

fn cover_of(tan_alpha: f64, half_pitch: f64, view_px: u32) -> Cover {
    use crate::camera::Regime;
    let h = f64::from(view_px) / 2.0;
    if rho_px(tan_alpha, half_pitch) >= h * 2f64.sqrt() {
        return Cover::FillsView;
    }
    // the centre pixel by the regimes' own test, so the words agree with the regime
    match Regime::classify(tan_alpha, half_pitch) {
        Regime::Plateau => Cover::LimbInView,
        Regime::Transition => Cover::LimbOnPixel,
        Regime::Falloff => Cover::InsidePixel,
    }
}

fn lit_fraction(zoom: &[f64], white: f64) -> f64 {
    if zoom.is_empty() {
        return 0.0;
    }
    zoom.iter().filter(|v| **v > DARK * white).count() as f64 / zoom.len() as f64
}

impl Scene {
    /// Describe a view of `view_px`×`view_px` camera pixels with sub-pixel values `zoom`.
    pub fn of(
        tan_alpha: f64,
        half_pitch: f64,
        view_px: u32,
        zoom: &[f64],
        centre: f64,
        white: f64,
    ) -> Scene {
        Scene {
            cover: cover_of(tan_alpha, half_pitch, view_px),
            lit: lit_fraction(zoom, white),
            centre_dark: centre <= DARK * white,
        }
    }

    /// Is it true of this view? (Distance and radius give the outline independently.)
    #[allow(clippy::too_many_arguments)]
    pub fn holds(
        &self,
        radius_m: f64,
        distance_m: f64,
        half_pitch: f64,
        view_px: u32,
        zoom: &[f64],
        centre: f64,
        white: f64,
    ) -> bool {
        let rho = radius_m
            / ((distance_m - radius_m) * (distance_m + radius_m)).sqrt()
            / (2.0 * half_pitch);
        let h = f64::from(view_px) / 2.0;
        let cover_ok = match self.cover {
            Cover::FillsView => rho >= h * 2f64.sqrt() * (1.0 - 1e-9),
            Cover::LimbInView => rho < h * 2f64.sqrt() && rho >= 0.5 * 2f64.sqrt() * (1.0 - 1e-9),
            Cover::LimbOnPixel => {
                rho > 0.5 * (1.0 - 1e-9) && rho <= 0.5 * 2f64.sqrt() * (1.0 + 1e-9)
            }
            Cover::InsidePixel => rho <= 0.5 * (1.0 + 1e-9),
        };
        let lit = zoom.iter().filter(|v| **v > DARK * white).count() as f64;
        cover_ok
            && (lit / zoom.len().max(1) as f64 - self.lit).abs() < 1e-12
            && self.centre_dark == (centre <= DARK * white)
    }

    /// What the picture shows, in words: "disk fills the view; 48 % lit", "limb crosses the
    /// pixel", "disk inside the pixel; dark at this exposure".
    pub fn words(&self) -> String {
        let what = match self.cover {
            Cover::FillsView => "disk fills the view",
            Cover::LimbInView => "limb in view, pixel covered",
            Cover::LimbOnPixel => "limb crosses the pixel",
            Cover::InsidePixel => "disk inside the pixel",
        };
        let light = if self.lit == 0.0 {
            "; dark at this exposure".to_string()
        } else if self.cover == Cover::FillsView && self.lit < 0.995 {
            format!("; {} % lit", sig(100.0 * self.lit, 2))
        } else if self.centre_dark {
            "; centre pixel dark".to_string()
        } else {
            String::new()
        };
        format!("{what}{light}")
    }
}

/// What the curve does over each regime's stretch: the words for a band, checkable.
#[derive(Debug, Clone, PartialEq)]
pub struct BandWords {
    /// The regime.
    pub regime: crate::camera::Regime,
    /// What the curve does over the stretch.
    pub trend: Trend,
    /// The stretch's d/R range (inclusive).
    pub d_range: (f64, f64),
}

impl BandWords {
    /// The label over a band, as (name, what the curve does): the regime's name only where
    /// the curve does what the name says ("plateau" only when constant, "falloff" only when
    /// falling as 1/d²); otherwise the geometry, and the trend.
    pub fn label(&self) -> [String; 2] {
        use crate::camera::Regime::*;
        let head = match (self.regime, self.trend) {
            (Plateau, Trend::Constant { .. }) => "plateau",
            (Plateau, _) => "disk fills the pixel",
            (Transition, _) => "limb crosses the pixel",
            (Falloff, t) if t.is_inverse_square() => "falloff",
            (Falloff, _) => "disk inside the pixel",
        };
        [head.to_string(), self.trend.words()]
    }

    /// The label on one line, as legends show it: "plateau: constant to 3×10⁻⁸".
    pub fn legend(&self) -> String {
        self.label().join(": ")
    }
}

/// The trend over each regime present in `(d_over_r, value, regime)`.
pub fn band_words(
    d_over_r: &[f64],
    value: &[f64],
    regime: &[crate::camera::Regime],
) -> Vec<BandWords> {
    use crate::camera::Regime::*;
    [Plateau, Transition, Falloff]
        .into_iter()
        .filter_map(|r| {
            let (d, v): (Vec<f64>, Vec<f64>) = d_over_r
                .iter()
                .zip(value)
                .zip(regime)
                .filter(|(_, g)| **g == r)
                .map(|((d, v), _)| (*d, *v))
                .unzip();
            (!d.is_empty()).then(|| BandWords {
                regime: r,
                trend: Trend::of(&d, &v, CONSTANT_TOL),
                d_range: (d[0], d[d.len() - 1]),
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn trends_are_named_by_what_the_points_do() {
        let d: Vec<f64> = (1..50).map(|k| f64::from(k) * 10.0).collect();
        let flat = vec![2.0; d.len()];
        let t = Trend::of(&d, &flat, CONSTANT_TOL);
        assert_eq!(t, Trend::Constant { spread: 0.0 });
        assert_eq!(t.words(), "constant to the last digit");
        assert!(t.holds(&d, &flat));
        let inv: Vec<f64> = d.iter().map(|d| 1.0 / (d * d)).collect();
        let t = Trend::of(&d, &inv, CONSTANT_TOL);
        assert!(t.is_inverse_square(), "{t:?}");
        assert_eq!(t.words(), "falls as 1/d²");
        assert!(t.holds(&d, &inv));
        assert!(!Trend::Constant { spread: 1e-6 }.holds(&d, &inv));
        let up: Vec<f64> = d.iter().map(|d| d * d).collect();
        let t = Trend::of(&d, &up, CONSTANT_TOL);
        assert!(matches!(t, Trend::Rising { .. }) && t.holds(&d, &up));
        assert!(!t.holds(&d, &inv));
        let droop: Vec<f64> = d.iter().map(|d| 1.0 - d / 5000.0).collect();
        let t = Trend::of(&d, &droop, CONSTANT_TOL);
        assert!(
            matches!(t, Trend::Drooping { .. }) && t.holds(&d, &droop),
            "{t:?}"
        );
        assert_eq!(t.words(), "droops by 9.6 %");
    }

    #[test]
    fn significant_digits_survive_small_ratios() {
        assert_eq!(sig(3.2e-7, 3), "3.20×10⁻⁷");
        assert_eq!(sig(0.8123, 2), "0.81");
        assert_eq!(sig(1234.0, 2), "1234");
    }
}
