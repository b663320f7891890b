//! Dormand–Prince 5(4) (Hairer, Nørsett & Wanner, *Solving ODEs I*, §II.4–5): the explicit scheme
//! for everything that is not stiff. The step loop it runs in is `time::ode::integrate`.

use super::{Scheme, Switched};
use crate::time::response::SolverStats;

// Dormand–Prince 5(4) tableau.
const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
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
const A71: f64 = 35.0 / 384.0;
const A73: f64 = 500.0 / 1113.0;
const A74: f64 = 125.0 / 192.0;
const A75: f64 = -2187.0 / 6784.0;
const A76: f64 = 11.0 / 84.0;
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;
// Dense output (Hairer's contd5).
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;

/// Dormand–Prince 5(4) with FSAL and Hairer's 4th-order dense output.
pub(super) struct DormandPrince {
    k: [Vec<f64>; 7],
    tmp: Vec<f64>,
    y_new: Vec<f64>,
    err: Vec<f64>,
    h: f64,
    fsal_valid: bool,
}

impl DormandPrince {
    pub(super) fn new(n: usize) -> Self {
        DormandPrince {
            k: std::array::from_fn(|_| vec![0.0; n]),
            tmp: vec![0.0; n],
            y_new: vec![0.0; n],
            err: vec![0.0; n],
            h: 0.0,
            fsal_valid: false,
        }
    }
}

impl Scheme for DormandPrince {
    const ERROR_ORDER: f64 = 5.0;
    // DOPRI5's β = 0.04 with α = 1/5 − 0.75 β (Hairer & Wanner II §IV.2)
    const PI_EXPONENTS: (f64, f64) = (0.17, 0.04);
    const NAME: &'static str = "dormand-prince-5(4)";

    /// One step of size h from (t, y); y_new, err and the stages are left for the caller.
    // The stage sums read seven arrays at the same index; indexing says that most plainly.
    #[allow(clippy::needless_range_loop)]
    #[inline(always)]
    fn step<S: Switched>(
        &mut self,
        sys: &S,
        t: f64,
        y: &[f64],
        held: &[f64],
        h: f64,
        stats: &mut SolverStats,
    ) {
        let n = y.len();
        if self.fsal_valid {
            let (first, rest) = self.k.split_at_mut(1);
            first[0].copy_from_slice(&rest[5]);
        } else {
            sys.rhs(t, y, held, &mut self.k[0]);
            stats.rhs_evaluations += 1;
        }
        // k7 is overwritten below, so a retried step must evaluate k1 afresh; the caller sets
        // the flag again once a step is accepted.
        self.fsal_valid = false;
        let rows: [(f64, &[f64]); 5] = [
            (C2, &[A21]),
            (C3, &[A31, A32]),
            (C4, &[A41, A42, A43]),
            (C5, &[A51, A52, A53, A54]),
            (1.0, &[A61, A62, A63, A64, A65]),
        ];
        for (s, (c, a)) in rows.iter().enumerate() {
            // Σ_j a_j k_j summed in j order for every i at once (the same rounding as a sum per
            // i, but over whole slices: no bounds checks, and it vectorises)
            let tmp = &mut self.tmp[..n];
            tmp.fill(0.0);
            for (aj, kj) in a.iter().zip(&self.k) {
                for (t, kv) in tmp.iter_mut().zip(&kj[..n]) {
                    *t += aj * kv;
                }
            }
            for (t, yi) in tmp.iter_mut().zip(&y[..n]) {
                *t = yi + h * *t;
            }
            let (_, rest) = self.k.split_at_mut(s + 1);
            sys.rhs(t + c * h, &self.tmp, held, &mut rest[0]);
            stats.rhs_evaluations += 1;
        }
        for i in 0..n {
            self.y_new[i] = y[i]
                + h * (A71 * self.k[0][i]
                    + A73 * self.k[2][i]
                    + A74 * self.k[3][i]
                    + A75 * self.k[4][i]
                    + A76 * self.k[5][i]);
        }
        let (_, rest) = self.k.split_at_mut(6);
        sys.rhs(t + h, &self.y_new, held, &mut rest[0]);
        stats.rhs_evaluations += 1;
        for i in 0..n {
            self.err[i] = h
                * (E1 * self.k[0][i]
                    + E3 * self.k[2][i]
                    + E4 * self.k[3][i]
                    + E5 * self.k[4][i]
                    + E6 * self.k[5][i]
                    + E7 * self.k[6][i]);
        }
        self.h = h;
    }

    fn error(&self) -> &[f64] {
        &self.err
    }

    /// The 4th-order continuous extension at θ ∈ [0, 1] of the last step from `y`.
    fn dense(&self, y: &[f64], theta: f64, out: &mut [f64]) {
        let h = self.h;
        let th1 = 1.0 - theta;
        for i in 0..y.len() {
            let r2 = self.y_new[i] - y[i];
            let r3 = h * self.k[0][i] - r2;
            let r4 = r2 - h * self.k[6][i] - r3;
            let r5 = h
                * (D1 * self.k[0][i]
                    + D3 * self.k[2][i]
                    + D4 * self.k[3][i]
                    + D5 * self.k[4][i]
                    + D6 * self.k[5][i]
                    + D7 * self.k[6][i]);
            out[i] = y[i] + theta * (r2 + th1 * (r3 + theta * (r4 + th1 * r5)));
        }
    }

    fn y_new(&self) -> &[f64] {
        &self.y_new
    }

    fn set_fsal(&mut self, valid: bool) {
        self.fsal_valid = valid;
    }
}
