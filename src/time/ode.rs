//! Adaptive Dormand–Prince 5(4) (Hairer, Nørsett & Wanner, *Solving ODEs I*, §II.4–5) with dense
//! output, for switched systems: a discrete "held" state (damper on/off, a sampled command) is
//! frozen during each step, and changes only at a located guard crossing, a controller sample
//! instant or a known breakpoint of the input — so no step straddles a discontinuity and the
//! error control stays valid. What is integrated is defined in `time::controlled`.
//!
//! Written here rather than taken from a crate: the Rust ODE crates we looked at (ode_solvers,
//! russell_ode) do not locate events on the dense output or hold a discrete state.

use crate::error::{Error, Result};
use crate::time::response::SolverStats;

/// A system `x' = f(t, x, held)` whose held values change only at events.
pub trait Switched {
    /// How many states.
    fn dim(&self) -> usize;
    /// How many held values there are.
    fn n_held(&self) -> usize;
    /// The held values decided at (t, x): called at the start, after each event and at each
    /// controller sample.
    fn decide(&self, t: f64, x: &[f64], held: &mut [f64]);
    /// x' = f(t, x, held) into `dx`.
    fn rhs(&self, t: f64, x: &[f64], held: &[f64], dx: &mut [f64]);
    /// Guard functions whose sign changes are events (e.g. v_body·v_rel for on–off skyhook).
    fn n_guards(&self) -> usize {
        0
    }
    /// The guard values at (t, x) into `g`.
    fn guards(&self, _t: f64, _x: &[f64], _held: &[f64], _g: &mut [f64]) {}
    /// A sampled controller's period, s; `None` when it acts continuously.
    fn sample_period_s(&self) -> Option<f64> {
        None
    }
}

/// Error-control settings. The error per step is measured as
/// `sqrt(mean((err_i / (atol_i + rtol·|x_i|))²)) ≤ 1`.
#[derive(Debug, Clone)]
pub struct Tolerances {
    /// Relative tolerance.
    pub rtol: f64,
    /// One absolute tolerance per state, in the state's unit.
    pub atol: Vec<f64>,
    /// Take fixed steps of this size with no error control (convergence studies).
    pub fixed_step_s: Option<f64>,
    /// Steps (accepted and rejected) after which the run is refused.
    pub max_steps: usize,
}

/// More switching events than this means a sliding mode (the rule flips faster than any
/// physical valve): the run stops with advice instead of crawling.
pub const MAX_SWITCHING_EVENTS: usize = 100_000;

/// Calls `sample(k, t, x, held)` at every time of `out_times` (ascending, from `t0`); the run
/// stops early, with what it cost so far, when `sample` returns false.
pub fn integrate<S: Switched>(
    sys: &S,
    x0: &[f64],
    out_times: &[f64],
    breakpoints: &[f64],
    tol: &Tolerances,
    mut sample: impl FnMut(usize, f64, &[f64], &[f64]) -> bool,
) -> Result<SolverStats> {
    let n = sys.dim();
    assert_eq!(x0.len(), n);
    assert_eq!(tol.atol.len(), n);
    let t_end = *out_times.last().expect("at least one output time");
    let mut stats = SolverStats::default();
    let mut held = vec![0.0; sys.n_held()];
    let mut t = out_times[0];
    let mut x = x0.to_vec();
    sys.decide(t, &x, &mut held);
    let mut next_out = 0;
    while next_out < out_times.len() && out_times[next_out] <= t {
        if !sample(next_out, t, &x, &held) {
            return Ok(stats);
        }
        next_out += 1;
    }

    let mut stops: Vec<f64> = breakpoints
        .iter()
        .copied()
        .filter(|&b| b > t && b < t_end)
        .collect();
    if let Some(p) = sys.sample_period_s() {
        let count = ((t_end - t) / p).floor() as usize;
        stops.extend((1..=count).map(|k| t + k as f64 * p));
    }
    stops.push(t_end);
    stops.sort_by(f64::total_cmp);
    stops.dedup_by(|a, b| (*a - *b).abs() <= 1e-12 * t_end.max(1.0));

    let mut st = Stepper::new(n, sys.n_guards());
    let mut xi = vec![0.0; n];
    let span = t_end - t;
    let mut h = tol.fixed_step_s.unwrap_or(span * 1e-4);
    let mut err_prev: f64 = 1e-4;
    for &stop in &stops {
        // Integrate to `stop` with the held values frozen, stopping early at guard crossings.
        st.fsal_valid = false;
        while t < stop {
            if stats.accepted_steps + stats.rejected_steps >= tol.max_steps {
                return Err(Error::Refused(format!(
                    "the integrator needed more than {} steps by t = {t} s (stiff or chattering): \
                     shorten --duration-s, or give a switching controller a sample rate (sample_hz > 0)",
                    tol.max_steps
                )));
            }
            let last = h >= stop - t;
            let step = if last { stop - t } else { h };
            st.step(sys, t, &x, &held, step, &mut stats);
            let err = match tol.fixed_step_s {
                Some(_) => 0.0,
                None => st.error_norm(&x, tol),
            };
            if !err.is_finite() {
                return Err(Error::Numerical(format!(
                    "the state became non-finite near t = {t} s (the run diverged)"
                )));
            }
            if err > 1.0 {
                stats.rejected_steps += 1;
                h = step * (0.9 * err.powf(-0.2)).max(0.2);
                if h < 1e-14 * t_end.max(1.0) {
                    return Err(Error::Numerical(format!(
                        "step size underflow at t = {t} s"
                    )));
                }
                st.fsal_valid = false;
                continue;
            }
            // A guard that changed sign inside the step: shorten the step to just past it.
            let mut t_new = if last { stop } else { t + step };
            let crossing = st.first_crossing(sys, t, &x, &held, step);
            let event = crossing.is_some();
            if let Some(theta) = crossing {
                let h_event = theta * step;
                st.step(sys, t, &x, &held, h_event, &mut stats);
                t_new = t + h_event;
            }
            stats.accepted_steps += 1;
            while next_out < out_times.len() && out_times[next_out] <= t_new {
                let theta = (out_times[next_out] - t) / (t_new - t);
                st.dense(&x, theta, &mut xi);
                if !sample(next_out, out_times[next_out], &xi, &held) {
                    return Ok(stats);
                }
                next_out += 1;
            }
            x.copy_from_slice(&st.y_new);
            t = t_new;
            if event {
                stats.switching_events += 1;
                if stats.switching_events > MAX_SWITCHING_EVENTS {
                    return Err(Error::Refused(format!(
                        "more than {MAX_SWITCHING_EVENTS} switching events by t = {t} s: the \
                         switching rule chatters (a sliding mode); give the controller a sample \
                         rate (sample_hz > 0)"
                    )));
                }
                sys.decide(t, &x, &mut held);
                st.fsal_valid = false;
            } else {
                st.fsal_valid = true;
                if tol.fixed_step_s.is_none() {
                    // PI control (Hairer & Wanner II §IV.2, DOPRI5's β = 0.04): remembering
                    // the last accepted error damps the accept/reject cycling at a stability
                    // limit (a stiff MR damper rejected one step in four with I control).
                    let fac = if err == 0.0 {
                        5.0
                    } else {
                        (0.9 * err.powf(-0.17) * err_prev.powf(0.04)).clamp(0.2, 5.0)
                    };
                    err_prev = err.max(1e-4);
                    // a step cut short to land on a stop says nothing against the full one:
                    // without this a sampled controller restarts from a sliver every sample
                    h = if last { h.max(step * fac) } else { step * fac };
                }
            }
        }
        t = stop;
        // A sampled controller decides at its samples only (a kink of the road is not one); an
        // unsampled one re-decides where the input jumps or kinks.
        let decides = match sys.sample_period_s() {
            Some(p) => {
                let k = ((stop - out_times[0]) / p).round();
                k >= 1.0 && (stop - out_times[0] - k * p).abs() <= 1e-9 * p.max(stop)
            }
            None => breakpoints.contains(&stop),
        };
        if decides {
            stats.controller_samples += usize::from(sys.sample_period_s().is_some());
            sys.decide(t, &x, &mut held);
        }
    }
    while next_out < out_times.len() {
        if !sample(next_out, out_times[next_out], &x, &held) {
            break;
        }
        next_out += 1;
    }
    Ok(stats)
}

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

struct Stepper {
    k: [Vec<f64>; 7],
    tmp: Vec<f64>,
    y_new: Vec<f64>,
    err: Vec<f64>,
    h: f64,
    fsal_valid: bool,
    g0: Vec<f64>,
    g1: Vec<f64>,
}

impl Stepper {
    fn new(n: usize, n_guards: usize) -> Self {
        Stepper {
            k: std::array::from_fn(|_| vec![0.0; n]),
            tmp: vec![0.0; n],
            y_new: vec![0.0; n],
            err: vec![0.0; n],
            h: 0.0,
            fsal_valid: false,
            g0: vec![0.0; n_guards],
            g1: vec![0.0; n_guards],
        }
    }

    /// One step of size h from (t, y); y_new, err and the stages are left for the caller.
    // The stage sums read seven arrays at the same index; indexing says that most plainly.
    #[allow(clippy::needless_range_loop)]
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

    fn error_norm(&self, y: &[f64], tol: &Tolerances) -> f64 {
        let n = y.len();
        let sum: f64 = (0..n)
            .map(|i| {
                let sc = tol.atol[i] + tol.rtol * y[i].abs().max(self.y_new[i].abs());
                (self.err[i] / sc).powi(2)
            })
            .sum();
        (sum / n as f64).sqrt()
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

    /// θ just past the earliest sign change of a guard inside the last step, by bisection on
    /// the dense output to 1e-10 of the step; `None` when no guard changed sign.
    fn first_crossing<S: Switched>(
        &mut self,
        sys: &S,
        t: f64,
        y: &[f64],
        held: &[f64],
        h: f64,
    ) -> Option<f64> {
        if self.g0.is_empty() {
            return None;
        }
        sys.guards(t, y, held, &mut self.g0);
        sys.guards(t + h, &self.y_new, held, &mut self.g1);
        let changed =
            |g0: &[f64], g1: &[f64]| g0.iter().zip(g1).any(|(a, b)| (*a > 0.0) != (*b > 0.0));
        if !changed(&self.g0, &self.g1) {
            return None;
        }
        let (mut lo, mut hi) = (0.0, 1.0);
        let mut probe = vec![0.0; y.len()];
        let mut g = vec![0.0; self.g0.len()];
        while hi - lo > 1e-10 {
            let mid = 0.5 * (lo + hi);
            self.dense(y, mid, &mut probe);
            sys.guards(t + mid * h, &probe, held, &mut g);
            if changed(&self.g0, &g) {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        Some(hi)
    }
}
