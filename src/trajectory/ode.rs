//! The Dormand–Prince 5(4) pair with Shampine's dense output (Hairer's DOPRI5/CONTD5), for
//! a two-component autonomous system: the tableau, one step, its error estimate, the
//! continuous extension of an accepted step, and Hairer's step-size controller constants.

/// The state of the two-component system.
pub(crate) type Y = [f64; 2];

// Dormand–Prince 5(4) tableau. The system is autonomous, so the nodes c_i are not needed.
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
// 5th-order weights (= row 7 of A; b2 = b7 = 0).
const A71: f64 = 35.0 / 384.0;
const A73: f64 = 500.0 / 1113.0;
const A74: f64 = 125.0 / 192.0;
const A75: f64 = -2187.0 / 6784.0;
const A76: f64 = 11.0 / 84.0;
// e = b(5th) − b̂(4th).
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;
// Shampine's dense output (Hairer's CONTD5), d2 = 0.
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;

// Hairer's controller constants (DOPRI5 defaults with PI control).
pub(crate) const SAFE: f64 = 0.9;
pub(crate) const BETA: f64 = 0.04;
pub(crate) const EXPO1: f64 = 0.2 - BETA * 0.75;
/// 1/FAC1: the step shrinks at most 5×.
pub(crate) const FACC1: f64 = 5.0;
/// 1/FAC2: the step grows at most 10×.
pub(crate) const FACC2: f64 = 0.1;

/// One Dormand–Prince step of size `h` from `y` with `k1 = f(y)`: the 5th-order solution and
/// the seven stage derivatives (`k[6] = f(y1)`, the FSAL stage).
pub(crate) fn dopri_attempt(rhs: fn(&Y) -> Y, y: &Y, k1: &Y, h: f64) -> (Y, [Y; 7]) {
    let k2 = rhs(&std::array::from_fn(|i| y[i] + h * (A21 * k1[i])));
    let k3 = rhs(&std::array::from_fn(|i| {
        y[i] + h * (A31 * k1[i] + A32 * k2[i])
    }));
    let k4 = rhs(&std::array::from_fn(|i| {
        y[i] + h * (A41 * k1[i] + A42 * k2[i] + A43 * k3[i])
    }));
    let k5 = rhs(&std::array::from_fn(|i| {
        y[i] + h * (A51 * k1[i] + A52 * k2[i] + A53 * k3[i] + A54 * k4[i])
    }));
    let k6 = rhs(&std::array::from_fn(|i| {
        y[i] + h * (A61 * k1[i] + A62 * k2[i] + A63 * k3[i] + A64 * k4[i] + A65 * k5[i])
    }));
    let y1: Y = std::array::from_fn(|i| {
        y[i] + h * (A71 * k1[i] + A73 * k3[i] + A74 * k4[i] + A75 * k5[i] + A76 * k6[i])
    });
    let k7 = rhs(&y1);
    (y1, [*k1, k2, k3, k4, k5, k6, k7])
}

/// Continuous extension of one accepted step: `y(τ0 + θh)` for θ ∈ [0, 1].
#[derive(Debug, Clone, Copy)]
pub(crate) struct Segment {
    /// Start of the step (scaled time).
    pub(crate) tau0: f64,
    /// Its size.
    pub(crate) h: f64,
    rcont: [Y; 5],
}

impl Segment {
    pub(crate) fn new(tau0: f64, h: f64, y0: &Y, y1: &Y, k: &[Y; 7]) -> Self {
        let mut rcont = [[0.0; 2]; 5];
        for i in 0..2 {
            let ydiff = y1[i] - y0[i];
            let bspl = h * k[0][i] - ydiff;
            rcont[0][i] = y0[i];
            rcont[1][i] = ydiff;
            rcont[2][i] = bspl;
            rcont[3][i] = ydiff - h * k[6][i] - bspl;
            rcont[4][i] = h
                * (D1 * k[0][i]
                    + D3 * k[2][i]
                    + D4 * k[3][i]
                    + D5 * k[4][i]
                    + D6 * k[5][i]
                    + D7 * k[6][i]);
        }
        Segment { tau0, h, rcont }
    }

    pub(crate) fn eval(&self, theta: f64) -> Y {
        let t1 = 1.0 - theta;
        let c = &self.rcont;
        std::array::from_fn(|i| {
            c[0][i] + theta * (c[1][i] + t1 * (c[2][i] + theta * (c[3][i] + t1 * c[4][i])))
        })
    }
}

/// The embedded error estimate `h·Σ eᵢ kᵢ` (5th − 4th order) of a step with stages `k`.
pub(crate) fn error_estimate(k: &[Y; 7], h: f64) -> Y {
    std::array::from_fn(|i| {
        h * (E1 * k[0][i]
            + E3 * k[2][i]
            + E4 * k[3][i]
            + E5 * k[4][i]
            + E6 * k[5][i]
            + E7 * k[6][i])
    })
}
