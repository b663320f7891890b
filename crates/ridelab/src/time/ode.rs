//! Adaptive integration of switched systems with dense output: a discrete "held" state (damper
//! on/off, a sampled command) is frozen during each step, and changes only at a located guard
//! crossing, a controller sample instant or a known breakpoint of the input — so no step
//! straddles a discontinuity and the error control stays valid. Two schemes share the step loop:
//! Dormand–Prince 5(4) (`ode::dormand_prince`) for everything, and the Rosenbrock-W ROS34PW2
//! (`ode::rosenbrock_w`) for systems that name their stiff states. What is integrated is defined
//! in `time::controlled`.
//!
//! Written here rather than taken from a crate: the Rust ODE crates we looked at (ode_solvers,
//! russell_ode) do not locate events on the dense output or hold a discrete state.

mod dormand_prince;
mod rosenbrock_w;

use dormand_prince::DormandPrince;
use rosenbrock_w::RosenbrockW;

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
    /// The diagonal of ∂f/∂x for the states that make the system stiff (0 elsewhere) into `d`,
    /// or false when the system names none. A Rosenbrock-W scheme keeps its order for any such
    /// approximation of the Jacobian; the diagonal only has to hold the stiff eigenvalues.
    fn stiff_diagonal(&self, _t: f64, _x: &[f64], _held: &[f64], _d: &mut [f64]) -> bool {
        false
    }
    /// [`Switched::rhs`] and [`Switched::stiff_diagonal`] at one point (a system that can share
    /// the work of both overrides this).
    fn rhs_and_diagonal(
        &self,
        t: f64,
        x: &[f64],
        held: &[f64],
        dx: &mut [f64],
        d: &mut [f64],
    ) -> bool {
        self.rhs(t, x, held, dx);
        self.stiff_diagonal(t, x, held, d)
    }
}

/// Which scheme integrates.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum Method {
    /// Dormand–Prince 5(4): explicit, for any system.
    DormandPrince,
    /// ROS34PW2 (Rang & Angermann 2005), a Rosenbrock-W method of order 3(2), linearly implicit
    /// in the states [`Switched::stiff_diagonal`] names: for a system that is stiff in a few
    /// states of its own (the MR damper's Bouc–Wen state). Needs no guards.
    RosenbrockW,
}

/// One step of a scheme, its error, and its continuous extension.
trait Scheme {
    /// The order of the error estimate's leading term in h (step-size control exponent).
    const ERROR_ORDER: f64;
    /// The PI step controller's exponents on this error and the last accepted one.
    const PI_EXPONENTS: (f64, f64);
    /// How `solver_stats` names the scheme.
    const NAME: &'static str;
    /// One step of size h from (t, y); y_new, the error and the dense output are left inside.
    fn step<S: Switched>(
        &mut self,
        sys: &S,
        t: f64,
        y: &[f64],
        held: &[f64],
        h: f64,
        stats: &mut SolverStats,
    );
    /// The error estimate of the last step, per state.
    fn error(&self) -> &[f64];
    /// The state at θ ∈ [0, 1] of the last step from `y`.
    fn dense(&self, y: &[f64], theta: f64, out: &mut [f64]);
    /// The state at the end of the last step.
    fn y_new(&self) -> &[f64];
    /// Whether the next step may reuse f at the end of the last one (nothing changed there).
    fn set_fsal(&mut self, valid: bool);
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
    /// The scheme.
    pub method: Method,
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
    sample: impl FnMut(usize, f64, &[f64], &[f64]) -> bool,
) -> Result<SolverStats> {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: AVX2 was just detected on this CPU.
        return unsafe { integrate_avx2(sys, x0, out_times, breakpoints, tol, sample) };
    }
    integrate_portable(sys, x0, out_times, breakpoints, tol, sample)
}

/// [`integrate`] as compiled for any x86-64 (or other) CPU, never the AVX2 version: the second
/// route the tests hold the AVX2 version to, bit for bit.
pub fn integrate_portable<S: Switched>(
    sys: &S,
    x0: &[f64],
    out_times: &[f64],
    breakpoints: &[f64],
    tol: &Tolerances,
    sample: impl FnMut(usize, f64, &[f64], &[f64]) -> bool,
) -> Result<SolverStats> {
    integrate_here(sys, x0, out_times, breakpoints, tol, sample)
}

/// [`integrate`] compiled for AVX2, the step loop and the system inlined into it (11 % off an
/// MR run here). No FMA: the same operations in the same order, so the same bits as
/// [`integrate_portable`] (tested on MR runs by both schemes).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn integrate_avx2<S: Switched>(
    sys: &S,
    x0: &[f64],
    out_times: &[f64],
    breakpoints: &[f64],
    tol: &Tolerances,
    sample: impl FnMut(usize, f64, &[f64], &[f64]) -> bool,
) -> Result<SolverStats> {
    integrate_here(sys, x0, out_times, breakpoints, tol, sample)
}

#[inline(always)]
fn integrate_here<S: Switched>(
    sys: &S,
    x0: &[f64],
    out_times: &[f64],
    breakpoints: &[f64],
    tol: &Tolerances,
    sample: impl FnMut(usize, f64, &[f64], &[f64]) -> bool,
) -> Result<SolverStats> {
    let n = sys.dim();
    match tol.method {
        Method::DormandPrince => run(
            DormandPrince::new(n),
            sys,
            x0,
            out_times,
            breakpoints,
            tol,
            sample,
        ),
        Method::RosenbrockW => {
            if sys.n_guards() > 0 {
                return Err(Error::Numerical(
                    "the Rosenbrock-W scheme does not locate switching events: integrate an unsampled switching rule with Dormand-Prince".into(),
                ));
            }
            run(
                RosenbrockW::new(n),
                sys,
                x0,
                out_times,
                breakpoints,
                tol,
                sample,
            )
        }
    }
}

#[inline(always)]
fn run<S: Switched, M: Scheme>(
    mut st: M,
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
    let mut stats = SolverStats {
        method: M::NAME,
        ..SolverStats::default()
    };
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

    let mut guards = Guards::new(sys.n_guards(), n);
    let mut xi = vec![0.0; n];
    let span = t_end - t;
    let mut h = tol.fixed_step_s.unwrap_or(span * 1e-4);
    // the PI controller's memory, kept raised to its exponent (one powf per step, not two)
    let mut err_prev_pow: f64 = 1e-4f64.powf(M::PI_EXPONENTS.1);
    let t_start = t;
    let mut projected = false;
    for &stop in &stops {
        // Integrate to `stop` with the held values frozen, stopping early at guard crossings.
        st.set_fsal(false);
        while t < stop {
            let steps = stats.accepted_steps + stats.rejected_steps;
            // Said early, not after the work: once a twentieth of the step budget is spent,
            // the rate so far projects the whole run, and one that would pass the budget is
            // refused now rather than at the budget, minutes later.
            if !projected && steps >= tol.max_steps / 20 && t > t_start {
                projected = true;
                let whole = steps as f64 * span / (t - t_start);
                if whole > tol.max_steps as f64 {
                    return Err(Error::Refused(format!(
                        "the integrator took {steps} steps for the first {:.4} s of {span:.4} s; the whole run would take about {whole:.1e}, more than the {} allowed (stiff or chattering): shorten `duration_s`, or give a switching controller a sample rate (sample_hz > 0)",
                        t - t_start,
                        tol.max_steps
                    )));
                }
            }
            if steps >= tol.max_steps {
                return Err(Error::Refused(format!(
                    "the integrator needed more than {} steps by t = {t} s (stiff or chattering): \
                     shorten `duration_s`, or give a switching controller a sample rate (sample_hz > 0)",
                    tol.max_steps
                )));
            }
            let last = h >= stop - t;
            let step = if last { stop - t } else { h };
            st.step(sys, t, &x, &held, step, &mut stats);
            let err = match tol.fixed_step_s {
                // no error control, but a diverged state is still refused below
                Some(_) if st.y_new().iter().all(|v| v.is_finite()) => 0.0,
                Some(_) => f64::NAN,
                None => weighted_rms(st.error(), &x, st.y_new(), tol),
            };
            if !err.is_finite() {
                return Err(Error::Numerical(format!(
                    "the state became non-finite near t = {t} s (the run diverged)"
                )));
            }
            if err > 1.0 {
                stats.rejected_steps += 1;
                h = step * (0.9 * err.powf(-1.0 / M::ERROR_ORDER)).max(0.2);
                if h < 1e-14 * t_end.max(1.0) {
                    return Err(Error::Numerical(format!(
                        "step size underflow at t = {t} s"
                    )));
                }
                // a retry starts where the rejected step did: each scheme keeps what it still
                // holds of that start (the W-method its f(t, y); Dormand–Prince nothing)
                continue;
            }
            // A guard that changed sign inside the step: shorten the step to just past it.
            let mut t_new = if last { stop } else { t + step };
            let crossing = guards.first_crossing(&st, sys, t, &x, &held, step);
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
            x.copy_from_slice(st.y_new());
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
                st.set_fsal(false);
            } else {
                st.set_fsal(true);
                if tol.fixed_step_s.is_none() {
                    // PI control (Hairer & Wanner II §IV.2, DOPRI5's β = 0.04): remembering
                    // the last accepted error damps the accept/reject cycling at a stability
                    // limit (a stiff MR damper rejected one step in four with I control).
                    let fac = if err == 0.0 {
                        5.0
                    } else {
                        (0.9 * err.powf(-M::PI_EXPONENTS.0) * err_prev_pow).clamp(0.2, 5.0)
                    };
                    // a step cut short to land on a stop says nothing against the full one:
                    // without this a sampled controller restarts from a sliver every sample,
                    // and the sliver's small error would hold the next steps back
                    if last {
                        h = h.max(step * fac);
                    } else {
                        err_prev_pow = err.max(1e-4).powf(M::PI_EXPONENTS.1);
                        h = step * fac;
                    }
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

/// A step's error as `sqrt(mean((err_i / (atol_i + rtol·max(|y_i|, |y_new_i|)))²))` (≤ 1:
/// accepted).
#[inline(always)]
fn weighted_rms(err: &[f64], y: &[f64], y_new: &[f64], tol: &Tolerances) -> f64 {
    let sum: f64 = err
        .iter()
        .zip(y.iter().zip(y_new))
        .zip(&tol.atol)
        .map(|((e, (a, b)), atol)| {
            let sc = atol + tol.rtol * a.abs().max(b.abs());
            (e / sc).powi(2)
        })
        .sum();
    (sum / y.len() as f64).sqrt()
}

/// Guard values at both ends of a step, and the search for the first sign change between.
struct Guards {
    g0: Vec<f64>,
    g1: Vec<f64>,
    g: Vec<f64>,
    probe: Vec<f64>,
}

impl Guards {
    fn new(n_guards: usize, n: usize) -> Self {
        Guards {
            g0: vec![0.0; n_guards],
            g1: vec![0.0; n_guards],
            g: vec![0.0; n_guards],
            probe: vec![0.0; if n_guards > 0 { n } else { 0 }],
        }
    }

    /// θ just past the earliest sign change of a guard inside the last step, by bisection on
    /// the dense output to 1e-10 of the step; `None` when no guard changed sign.
    fn first_crossing<S: Switched, M: Scheme>(
        &mut self,
        st: &M,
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
        sys.guards(t + h, st.y_new(), held, &mut self.g1);
        let changed =
            |g0: &[f64], g1: &[f64]| g0.iter().zip(g1).any(|(a, b)| (*a > 0.0) != (*b > 0.0));
        if !changed(&self.g0, &self.g1) {
            return None;
        }
        let (mut lo, mut hi) = (0.0, 1.0);
        while hi - lo > 1e-10 {
            let mid = 0.5 * (lo + hi);
            st.dense(y, mid, &mut self.probe);
            sys.guards(t + mid * h, &self.probe, held, &mut self.g);
            if changed(&self.g0, &self.g) {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        Some(hi)
    }
}
