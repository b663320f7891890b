//! ROS34PW2 (Rang & Angermann 2005, BIT 45: 761–787): a 4-stage Rosenbrock-W method of order
//! 3 with an embedded order-2 solution, stiffly accurate and L-stable, for a system that is stiff
//! in a few states of its own. Being a W-method it keeps its order for any matrix T standing in
//! for the Jacobian; T here is the diagonal the system names ([`Switched::stiff_diagonal`]), so
//! each stage's linear solve is one division per state (the diagonal is evaluated with f at each
//! step's end, where the next step starts), and the time derivative ∂f/∂t it would
//! otherwise need is dropped as a zero column of T. States with no diagonal are stepped
//! explicitly (their stability is that of an explicit 4-stage scheme, ample for a vehicle's
//! modes at the ≤ 1 ms steps a sampled controller imposes). The step loop is `time::ode`.

use super::{Scheme, Switched};
use crate::time::response::SolverStats;

const GAMMA: f64 = 0.435_866_521_508_459;
/// α_ij (strictly lower), by row.
const ALPHA: [[f64; 3]; 4] = [
    [0.0, 0.0, 0.0],
    [0.871_733_043_016_918, 0.0, 0.0],
    [0.844_570_600_153_694_2, -0.112_990_642_364_841_85, 0.0],
    [0.0, 0.0, 1.0],
];
/// γ_ij (strictly lower), by row; γ_ii = [`GAMMA`].
const GAMMA_LOWER: [[f64; 3]; 4] = [
    [0.0, 0.0, 0.0],
    [-0.871_733_043_016_918, 0.0, 0.0],
    [-0.903_380_570_130_440_8, 0.054_180_672_388_095_326, 0.0],
    [
        0.242_123_807_060_953_46,
        -1.223_250_583_904_514_7,
        0.545_260_255_335_102_1,
    ],
];
/// The order-3 weights.
const B: [f64; 4] = [
    0.242_123_807_060_953_46,
    -1.223_250_583_904_514_7,
    1.545_260_255_335_102,
    0.435_866_521_508_459,
];
/// The embedded order-2 weights.
const B_HAT: [f64; 4] = [
    0.378_109_031_458_193_7,
    -0.096_042_292_212_423_18,
    0.5,
    0.217_933_260_754_229_5,
];

/// The W-method's stages, and f at both ends of the last step for its cubic Hermite dense output.
pub(super) struct RosenbrockW {
    /// The stage increments K_i (already × h).
    k: [Vec<f64>; 4],
    /// f(t, y) at the step's start; reused from the last step's end when nothing changed there.
    f0: Vec<f64>,
    /// f(t + h, y_new).
    f1: Vec<f64>,
    f_stage: Vec<f64>,
    y_stage: Vec<f64>,
    diag: Vec<f64>,
    /// The stiff diagonal at (t + h, y_new), computed with f1: the next step's, if it starts
    /// there (`None`: the system names none).
    diag_end: Vec<f64>,
    diag_end_named: Option<bool>,
    /// Where `diag` was taken: a retry of a rejected step starts there again.
    diag_at: Option<f64>,
    y_at: Vec<f64>,
    t_end: f64,
    /// 1 / (1 − hγ d_i).
    inv: Vec<f64>,
    y_new: Vec<f64>,
    err: Vec<f64>,
    h: f64,
    /// f0 holds f at the current (t, y).
    f0_valid: bool,
    fsal: bool,
}

impl RosenbrockW {
    pub(super) fn new(n: usize) -> Self {
        let v = || vec![0.0; n];
        RosenbrockW {
            k: std::array::from_fn(|_| v()),
            f0: v(),
            f1: v(),
            f_stage: v(),
            y_stage: v(),
            diag: v(),
            diag_end: v(),
            diag_end_named: None,
            diag_at: None,
            y_at: v(),
            t_end: f64::NAN,
            inv: v(),
            y_new: v(),
            err: v(),
            h: 0.0,
            f0_valid: false,
            fsal: false,
        }
    }
}

impl Scheme for RosenbrockW {
    const ERROR_ORDER: f64 = 3.0;
    // Hairer & Wanner's PI pair 0.7/k, 0.4/k at k = 3
    const PI_EXPONENTS: (f64, f64) = (0.7 / 3.0, 0.4 / 3.0);
    const NAME: &'static str = "rosenbrock-w-ros34pw2";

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
        if self.fsal {
            // the last step ended here with the same held values: its f1 is this f0
            std::mem::swap(&mut self.f0, &mut self.f1);
            self.fsal = false;
            self.f0_valid = true;
        }
        if !self.f0_valid {
            sys.rhs(t, y, held, &mut self.f0);
            stats.rhs_evaluations += 1;
            self.f0_valid = true;
        }
        // T, the diagonal at (t, y): kept for a retry from the same start, taken from the last
        // step's end when this step starts there, else evaluated
        let same_start = self.diag_at == Some(t) && self.y_at[..n] == y[..n];
        if !same_start {
            let named = match self.diag_end_named {
                Some(named) if self.t_end == t && self.y_new[..n] == y[..n] => {
                    std::mem::swap(&mut self.diag, &mut self.diag_end);
                    named
                }
                _ => sys.stiff_diagonal(t, y, held, &mut self.diag),
            };
            if named {
                // a positive entry is an unstable direction: integrated explicitly
                for d in &mut self.diag {
                    *d = d.min(0.0);
                }
            } else {
                self.diag.fill(0.0);
            }
            self.diag_at = Some(t);
            self.y_at[..n].copy_from_slice(&y[..n]);
        }
        self.diag_end_named = None;
        for (inv, d) in self.inv.iter_mut().zip(&self.diag) {
            *inv = 1.0 / (1.0 - h * GAMMA * d);
        }
        for s in 0..4 {
            let (done, rest) = self.k.split_at_mut(s);
            let ks = &mut rest[0][..n];
            let f = if s == 0 {
                &self.f0[..n]
            } else {
                let ys = &mut self.y_stage[..n];
                ys.copy_from_slice(&y[..n]);
                for (a, kj) in ALPHA[s].iter().zip(done.iter()) {
                    if *a != 0.0 {
                        for (v, kv) in ys.iter_mut().zip(&kj[..n]) {
                            *v += a * kv;
                        }
                    }
                }
                let c: f64 = ALPHA[s].iter().sum();
                sys.rhs(t + c * h, &self.y_stage, held, &mut self.f_stage);
                stats.rhs_evaluations += 1;
                &self.f_stage[..n]
            };
            // K_s = (h f + h d Σ γ_sj K_j) / (1 − hγ d), the coupling sum built in K_s itself
            ks.fill(0.0);
            for (g, kj) in GAMMA_LOWER[s].iter().zip(done.iter()) {
                for (v, kv) in ks.iter_mut().zip(&kj[..n]) {
                    *v += g * kv;
                }
            }
            for (((v, fi), d), inv) in ks.iter_mut().zip(f).zip(&self.diag).zip(&self.inv) {
                *v = h * (fi + d * *v) * inv;
            }
        }
        let [k0, k1, k2, k3] = &self.k;
        for (i, (yn, e)) in self.y_new[..n]
            .iter_mut()
            .zip(&mut self.err[..n])
            .enumerate()
        {
            let k = [k0[i], k1[i], k2[i], k3[i]];
            *yn = y[i] + (B[0] * k[0] + B[1] * k[1] + B[2] * k[2] + B[3] * k[3]);
            *e = (B[0] - B_HAT[0]) * k[0]
                + (B[1] - B_HAT[1]) * k[1]
                + (B[2] - B_HAT[2]) * k[2]
                + (B[3] - B_HAT[3]) * k[3];
        }
        let named =
            sys.rhs_and_diagonal(t + h, &self.y_new, held, &mut self.f1, &mut self.diag_end);
        self.diag_end_named = Some(named);
        self.t_end = t + h;
        stats.rhs_evaluations += 1;
        self.h = h;
    }

    fn error(&self) -> &[f64] {
        &self.err
    }

    /// The cubic Hermite interpolant through (y, f0) and (y_new, f1): third order, as the step.
    fn dense(&self, y: &[f64], theta: f64, out: &mut [f64]) {
        let h = self.h;
        let (t2, t3) = (theta * theta, theta * theta * theta);
        let h00 = 2.0 * t3 - 3.0 * t2 + 1.0;
        let h10 = t3 - 2.0 * t2 + theta;
        let h01 = -2.0 * t3 + 3.0 * t2;
        let h11 = t3 - t2;
        for (((o, yi), (f0, f1)), yn) in out
            .iter_mut()
            .zip(y)
            .zip(self.f0.iter().zip(&self.f1))
            .zip(&self.y_new)
        {
            *o = h00 * yi + h * h10 * f0 + h01 * yn + h * h11 * f1;
        }
    }

    fn y_new(&self) -> &[f64] {
        &self.y_new
    }

    fn set_fsal(&mut self, valid: bool) {
        // accepted: the start moves to y_new, whose f is f1 only while the held values stand
        self.fsal = valid;
        self.f0_valid = false;
    }
}
