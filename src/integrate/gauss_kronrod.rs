//! Globally adaptive Gauss–Kronrod quadrature (the QUADPACK QAG/QAGP scheme) with an honest
//! error estimate.
//!
//! Written here rather than taken from a crate because it must (a) accept an integrand that
//! returns its own error (a nested inner integral), folding that error into each panel's
//! estimate, (b) start from a list of breakpoints where the integrand has kinks, and (c)
//! report evaluation counts for the error-against-cost study. No maintained crate offers all
//! three.
//!
//! Rule: 10-point Gauss embedded in the 21-point Kronrod rule (QUADPACK `dqk21`). Panel error:
//! QUADPACK's `resasc·min(1, (200·|K − G|/resasc)^{3/2})`, floored at 10ε·∫|f|, plus the
//! Kronrod-weighted sum of the integrand's own errors.

pub use crate::numeric::sum::compensated_sum;

/// The 11 non-negative Kronrod nodes (QUADPACK dqk21 `xgk`); odd indices are Gauss nodes.
#[allow(clippy::excessive_precision)] // QUADPACK's published digits, kept verbatim
pub(crate) const XGK: [f64; 11] = [
    0.995_657_163_025_808_080_735_527_280_689_003,
    0.973_906_528_517_171_720_077_964_012_084_452,
    0.930_157_491_355_708_226_001_207_180_059_508,
    0.865_063_366_688_984_510_732_096_688_423_493,
    0.780_817_726_586_416_897_063_717_578_345_042,
    0.679_409_568_299_024_406_234_327_365_114_874,
    0.562_757_134_668_604_683_339_000_099_272_694,
    0.433_395_394_129_247_190_799_265_943_165_784,
    0.294_392_862_701_460_198_131_126_603_103_866,
    0.148_874_338_981_631_210_884_826_001_129_720,
    0.0,
];
/// Kronrod weights (`wgk`).
#[allow(clippy::excessive_precision)] // QUADPACK's published digits, kept verbatim
pub(crate) const WGK: [f64; 11] = [
    0.011_694_638_867_371_874_278_064_396_062_192,
    0.032_558_162_307_964_727_478_818_972_459_390,
    0.054_755_896_574_351_996_031_381_300_244_580,
    0.075_039_674_810_919_952_767_043_140_916_190,
    0.093_125_454_583_697_605_535_065_465_083_366,
    0.109_387_158_802_297_641_899_210_590_325_805,
    0.123_491_976_262_065_851_077_600_525_650_660,
    0.134_709_217_311_473_325_928_054_001_771_707,
    0.142_775_938_577_060_080_797_094_273_138_717,
    0.147_739_104_901_338_491_374_841_515_972_068,
    0.149_445_554_002_916_905_664_936_468_389_821,
];
/// Gauss weights (`wg`) for the nodes XGK[1], XGK[3], …, XGK[9].
#[allow(clippy::excessive_precision)] // QUADPACK's published digits, kept verbatim
pub(crate) const WG: [f64; 5] = [
    0.066_671_344_308_688_137_593_568_809_893_332,
    0.149_451_349_150_580_593_145_776_339_657_697,
    0.219_086_362_515_982_043_995_534_934_228_163,
    0.269_266_719_309_996_355_091_226_921_569_469,
    0.295_524_224_714_752_870_173_892_994_651_338,
];

/// A Gauss–Kronrod pair: the non-negative Kronrod nodes (descending, 0 last), their weights,
/// and the Gauss weights of the odd-indexed nodes.
pub(crate) struct Kronrod {
    pub(crate) x: &'static [f64],
    pub(crate) wk: &'static [f64],
    pub(crate) wg: &'static [f64],
}

/// The 10-point Gauss rule in the 21-point Kronrod rule (QUADPACK dqk21).
pub(crate) const K21: Kronrod = Kronrod {
    x: &XGK,
    wk: &WGK,
    wg: &WG,
};

/// The 7-point Gauss rule in the 15-point Kronrod rule (QUADPACK dqk15; exactness through
/// degree 22 checked by `kronrod_15_is_exact_through_degree_22`).
#[allow(clippy::excessive_precision)] // QUADPACK's published digits, kept verbatim
pub(crate) const K15: Kronrod = Kronrod {
    x: &[
        0.991_455_371_120_812_639_206_854_697_526_329,
        0.949_107_912_342_758_524_526_189_684_047_851,
        0.864_864_423_359_769_072_789_712_788_640_926,
        0.741_531_185_599_394_439_863_864_773_280_788,
        0.586_087_235_467_691_130_294_144_845_693_013,
        0.405_845_151_377_397_166_906_606_412_076_961,
        0.207_784_955_007_898_467_600_689_403_773_245,
        0.0,
    ],
    wk: &[
        0.022_935_322_010_529_224_963_732_008_058_970,
        0.063_092_092_629_978_553_290_700_663_189_204,
        0.104_790_010_322_250_183_839_876_322_541_518,
        0.140_653_259_715_525_918_745_189_590_510_238,
        0.169_004_726_639_267_902_826_583_426_598_550,
        0.190_350_578_064_785_409_913_256_402_421_014,
        0.204_432_940_075_298_892_414_161_999_234_649,
        0.209_482_141_084_727_828_012_999_174_891_714,
    ],
    wg: &[
        0.129_484_966_168_869_693_270_611_432_679_082,
        0.279_705_391_489_276_667_901_467_771_423_780,
        0.381_830_050_505_118_944_950_369_775_488_975,
        0.417_959_183_673_469_387_755_102_040_816_327,
    ],
};

/// Result of an adaptive integration.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Estimate {
    /// The integral's value.
    pub value: f64,
    /// Estimated absolute error (an upper bound in practice for smooth panels).
    pub error: f64,
    /// Integrand evaluations (for nested integrals: evaluations of the outer integrand).
    pub evaluations: u64,
    /// Whether the requested tolerance was met within the panel budget.
    pub converged: bool,
}

/// Tolerances and budget.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tolerance {
    /// Relative tolerance on the total.
    pub rel: f64,
    /// Absolute tolerance on the total (0 for purely relative).
    pub abs: f64,
    /// Largest number of panels before giving up (reported as not converged).
    pub max_panels: usize,
}

#[derive(Debug, Clone, Copy)]
struct Panel {
    a: f64,
    b: f64,
    value: f64,
    error: f64,
}

/// A panel's nodes, ascending, for a rule with h = `x.len()` non-negative nodes (n = 2h − 1
/// in all): index j < h − 1 is centre − half·x\[j\], h − 1 the centre, n − 1 − j is
/// centre + half·x\[j\]. (At most 21, for K21.)
pub type Nodes = [f64];

/// One Kronrod panel on [a, b] by `rule` of an integrand that takes the panel's nodes at once
/// ([`Nodes`]) and returns (value, own error) at each: a caller can then evaluate the nodes
/// stage by stage, so that their independent chains of square roots, divisions and library
/// calls overlap in the processor instead of running one after the other. The sums run in
/// the same order for every rule (for K21 as QUADPACK's dqk21).
fn kronrod_panel<F: FnMut(&Nodes, &mut [(f64, f64)])>(
    rule: &Kronrod,
    f: &mut F,
    a: f64,
    b: f64,
) -> Panel {
    let centre = 0.5 * (a + b);
    let half = 0.5 * (b - a);
    let last = rule.x.len() - 1;
    let n = 2 * last + 1;
    let mut xs = [centre; 21];
    for j in 0..last {
        let dx = half * rule.x[j];
        xs[j] = centre - dx;
        xs[n - 1 - j] = centre + dx;
    }
    let mut out = [(0.0f64, 0.0f64); 21];
    f(&xs[..n], &mut out[..n]);
    let fv: [f64; 21] = std::array::from_fn(|i| out[i].0);
    let fc = fv[last];
    let (wc, gc) = (
        rule.wk[last],
        if last % 2 == 1 {
            rule.wg[last / 2]
        } else {
            0.0
        },
    );
    let mut own_err = wc * out[last].1;
    for j in 0..last {
        own_err += rule.wk[j] * (out[j].1 + out[n - 1 - j].1);
    }
    let mut resk = wc * fc;
    let mut resabs = wc * fc.abs();
    let mut resg = gc * fc;
    for j in 0..last {
        let (f1, f2) = (fv[j], fv[n - 1 - j]);
        resk += rule.wk[j] * (f1 + f2);
        resabs += rule.wk[j] * (f1.abs() + f2.abs());
        if j % 2 == 1 {
            resg += rule.wg[j / 2] * (f1 + f2);
        }
    }
    let mean = 0.5 * resk;
    let mut resasc = wc * (fc - mean).abs();
    for j in 0..last {
        resasc += rule.wk[j] * ((fv[j] - mean).abs() + (fv[n - 1 - j] - mean).abs());
    }
    let hl = half.abs();
    let mut err = ((resk - resg) * half).abs();
    let resasc = resasc * hl;
    let resabs = resabs * hl;
    if resasc != 0.0 && err != 0.0 {
        // x^{3/2} as x·√x (pow was 1 % of a sunlit frame)
        let x = 200.0 * err / resasc;
        err = resasc * (x * x.sqrt()).min(1.0);
    }
    if resabs > f64::MIN_POSITIVE / (10.0 * f64::EPSILON) {
        err = err.max(10.0 * f64::EPSILON * resabs);
    }
    Panel {
        a,
        b,
        value: resk * half,
        error: err + own_err * hl,
    }
}

/// Integrate an integrand that returns (value, its own absolute error) over the union of the
/// consecutive intervals given by `breakpoints` (sorted, at least two), bisecting the panel
/// with the largest error until the total error is within tolerance.
pub fn integrate_with_error<F: FnMut(f64) -> (f64, f64)>(
    mut f: F,
    breakpoints: &[f64],
    tol: Tolerance,
) -> Estimate {
    integrate_nodes(
        &K21,
        |xs, out| {
            for (x, o) in xs.iter().zip(out.iter_mut()) {
                *o = f(*x);
            }
        },
        breakpoints,
        tol,
    )
}

/// [`integrate_with_error`] by `rule`, with an integrand that takes a panel's nodes at once
/// ([`Nodes`]).
pub(crate) fn integrate_nodes<F: FnMut(&Nodes, &mut [(f64, f64)])>(
    rule: &Kronrod,
    mut f: F,
    breakpoints: &[f64],
    tol: Tolerance,
) -> Estimate {
    let mut panels: Vec<Panel> = Vec::with_capacity(32);
    for w in breakpoints.windows(2) {
        if w[1] > w[0] {
            panels.push(kronrod_panel(rule, &mut f, w[0], w[1]));
        }
    }
    let per_panel = 2 * rule.x.len() as u64 - 1;
    let mut evaluations = per_panel * panels.len() as u64;
    let total = |p: &[Panel]| {
        (
            compensated_sum(p.iter().map(|q| q.value)),
            compensated_sum(p.iter().map(|q| q.error)),
        )
    };
    let (mut value, mut error) = total(&panels);
    let mut converged = error <= tol.abs.max(tol.rel * value.abs());
    while !converged && panels.len() < tol.max_panels {
        // a stop requested (Ctrl-C): the caller discards this unconverged value
        if panels.len() % 8 == 0 && crate::cancel::requested() {
            break;
        }
        // bisect the worst panel
        let (worst, _) = panels
            .iter()
            .enumerate()
            .fold((0, -1.0), |(bi, be), (i, p)| {
                if p.error > be {
                    (i, p.error)
                } else {
                    (bi, be)
                }
            });
        let p = panels[worst];
        let mid = 0.5 * (p.a + p.b);
        if !(mid > p.a && mid < p.b) {
            break; // the panel cannot be split further in f64
        }
        panels[worst] = kronrod_panel(rule, &mut f, p.a, mid);
        panels.push(kronrod_panel(rule, &mut f, mid, p.b));
        evaluations += 2 * per_panel;
        let (v, e) = total(&panels);
        value = v;
        error = e;
        converged = error <= tol.abs.max(tol.rel * value.abs());
    }
    Estimate {
        value,
        error,
        evaluations,
        converged,
    }
}

/// Integrate a plain integrand over `[breakpoints[0], breakpoints[last]]`.
pub fn integrate<F: FnMut(f64) -> f64>(mut f: F, breakpoints: &[f64], tol: Tolerance) -> Estimate {
    integrate_with_error(|x| (f(x), 0.0), breakpoints, tol)
}

#[cfg(test)]
mod tests {
    use super::*;

    const TIGHT: Tolerance = Tolerance {
        rel: 1e-13,
        abs: 0.0,
        max_panels: 500,
    };

    /// One panel of a node-by-node integrand.
    fn panel_of<G: FnMut(f64) -> (f64, f64)>(g: &mut G, a: f64, b: f64) -> Panel {
        kronrod_panel(
            &K21,
            &mut |xs: &Nodes, out: &mut [(f64, f64)]| {
                for (x, o) in xs.iter().zip(out.iter_mut()) {
                    *o = g(*x);
                }
            },
            a,
            b,
        )
    }

    #[test]
    fn kronrod_15_is_exact_through_degree_22() {
        // the constants typed from QUADPACK: K15 integrates x^p exactly for p ≤ 22, its Gauss
        // part (7 points) for p ≤ 13, and neither beyond (a wrong digit shows as a failure)
        let rule = |f: &dyn Fn(f64) -> f64, gauss: bool| {
            let last = K15.x.len() - 1;
            let mut sum = 0.0;
            for (j, &x) in K15.x.iter().enumerate() {
                let v = if j == last { f(0.0) } else { f(-x) + f(x) };
                sum += v * if gauss {
                    if j % 2 == 1 {
                        K15.wg[j / 2]
                    } else {
                        0.0
                    }
                } else {
                    K15.wk[j]
                };
            }
            sum
        };
        for p in (0..=24).step_by(2) {
            let exact = 2.0 / (p as f64 + 1.0);
            let f = |x: f64| x.powi(p);
            let (k, g) = (rule(&f, false), rule(&f, true));
            assert_eq!(
                (k - exact).abs() < 1e-15,
                p <= 22,
                "K15, x^{p}: {k} vs {exact}"
            );
            assert_eq!(
                (g - exact).abs() < 1e-15,
                p <= 12,
                "G7, x^{p}: {g} vs {exact}"
            );
        }
    }

    #[test]
    fn kronrod_rule_is_exact_for_polynomials_up_to_degree_31() {
        // ∫_{-1}^{1} x^k dx = 2/(k+1) for even k, 0 for odd k; one panel, no subdivision.
        for k in 0..=31 {
            let mut f = |x: f64| (x.powi(k), 0.0);
            let p = panel_of(&mut f, -1.0, 1.0);
            let exact = if k % 2 == 0 {
                2.0 / (k as f64 + 1.0)
            } else {
                0.0
            };
            assert!((p.value - exact).abs() < 1e-15, "degree {k}: {}", p.value);
        }
    }

    #[test]
    fn gauss_rule_is_exact_to_degree_19_and_kronrod_error_is_small_there() {
        // The embedded Gauss rule integrates x^18 exactly; K − G then vanishes to rounding.
        let mut f = |x: f64| (x.powi(18), 0.0);
        let p = panel_of(&mut f, -1.0, 1.0);
        assert!(p.error < 1e-14, "{}", p.error);
        // x^20 is beyond the Gauss rule: K − G is non-zero and the estimate covers the truth.
        let mut g = |x: f64| (x.powi(40), 0.0);
        let q = panel_of(&mut g, -1.0, 1.0);
        assert!((q.value - 2.0 / 41.0).abs() <= q.error);
    }

    #[test]
    fn adaptive_rule_handles_a_square_root_endpoint_and_bounds_its_error() {
        // ∫_0^1 √x dx = 2/3 : algebraic endpoint singularity, converges by bisection.
        let e = integrate(|x: f64| x.sqrt(), &[0.0, 1.0], TIGHT);
        assert!(e.converged);
        let true_err = (e.value - 2.0 / 3.0).abs();
        assert!(
            true_err <= e.error,
            "true {true_err} > estimate {}",
            e.error
        );
        assert!(true_err < 1e-13);
    }

    #[test]
    fn breakpoints_at_kinks_give_fast_convergence() {
        // |x − 1/3| on [0,1]: exact 5/18. With the kink as a breakpoint: one panel each side.
        let e = integrate(
            |x: f64| (x - 1.0 / 3.0).abs(),
            &[0.0, 1.0 / 3.0, 1.0],
            TIGHT,
        );
        assert!((e.value - 5.0 / 18.0).abs() < 1e-15);
        assert_eq!(e.evaluations, 42);
    }

    #[test]
    fn nested_errors_are_folded_into_the_estimate() {
        let e = integrate_with_error(|_x| (1.0, 1e-6), &[0.0, 2.0], TIGHT);
        assert!((e.value - 2.0).abs() < 1e-15);
        assert!((e.error - 2e-6).abs() < 1e-12, "{}", e.error);
        assert!(!e.converged);
    }

    #[test]
    fn compensated_sum_keeps_small_terms() {
        let v = [1.0, 1e-16, 1e-16, 1e-16, 1e-16, -1.0];
        assert!((compensated_sum(v.into_iter()) - 4e-16).abs() < 1e-31);
    }
}
