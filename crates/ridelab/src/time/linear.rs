//! Linear time responses by exact discretisation: one matrix exponential per run, then
//! `x_{k+1} = Φ x_k + Σ_j Γ_j a_j` with the road over each step a polynomial (held, linear, or
//! the cubic Hermite interpolant of its value and rate, the default), so a road of that form
//! gives the exact solution at any step size and a smooth one errs by (ωh)⁴/384; a kink or jump
//! between samples is stepped to (the step is split there). Nonlinear and switched systems are integrated in `time::controlled`.

use crate::error::{Error, Result};
use crate::lti::discretize::{discretize, DiscreteStep, Hold};
use crate::lti::{row_major, StateSpace};
use crate::time::response::{SolverStats, TimeResponse};
use crate::time::road::RoadSignal;

/// Samples per block of [`simulate_linear_blocks`]: 1024 × (states + outputs) numbers stay in
/// cache, and a consumer writes kilobytes at a time.
pub const TIME_BLOCK: usize = 1024;

/// The response of `sys` (from rest) to one road signal per input, on `time_s` (uniform, from 0).
/// Outputs are `y = C x + D u + E u'`, with u' the road's exact rate.
pub fn simulate_linear(
    sys: &StateSpace,
    roads: &[RoadSignal],
    time_s: &[f64],
    hold: Hold,
) -> Result<TimeResponse> {
    let ny = sys.outputs.len();
    crate::budget::check_time_response(time_s.len(), ny)?;
    let mut values = vec![Vec::with_capacity(time_s.len()); ny];
    simulate_linear_blocks(sys, roads, time_s, hold, |_, block| {
        for row in block.chunks_exact(ny.max(1)) {
            for (out, v) in values.iter_mut().zip(row) {
                out.push(*v);
            }
        }
        Ok(true)
    })?;
    Ok(TimeResponse {
        time_s: time_s.to_vec(),
        channels: sys.outputs.clone(),
        values,
        method: method_name(hold).to_string(),
        stats: SolverStats::default(),
    })
}

/// `exact_cubic_hold`, `exact_foh` or `exact_zoh`.
pub fn method_name(hold: Hold) -> &'static str {
    match hold {
        Hold::Cubic => "exact_cubic_hold",
        Hold::First => "exact_foh",
        Hold::Zero => "exact_zoh",
    }
}

/// [`simulate_linear`] in blocks of [`TIME_BLOCK`] samples: `sink(samples, values)` gets the
/// range of sample indices and
/// their outputs row-major `[sample][output]`, and returns false to stop early (a reader that went
/// away). Memory is one block whatever the run's length; nothing is allocated per step. A
/// non-finite output is refused before its block reaches the sink.
pub fn simulate_linear_blocks<F>(
    sys: &StateSpace,
    roads: &[RoadSignal],
    time_s: &[f64],
    hold: Hold,
    mut sink: F,
) -> Result<()>
where
    F: FnMut(std::ops::Range<usize>, &[f64]) -> Result<bool>,
{
    // From rest, so the coordinates are free: a stiff model steps in the well-scaled ones.
    let scaled = crate::lti::scaling::coordinates_for_stiff(sys).map(|s| s.apply(sys));
    let sys = scaled.as_ref().unwrap_or(sys);
    let (n, m, ny) = (sys.n_states(), sys.inputs.len(), sys.outputs.len());
    if roads.len() != m {
        return Err(Error::Numerical(format!(
            "{} road signals for {m} inputs",
            roads.len()
        )));
    }
    let dt = uniform_step(time_s)?;
    let step = DiscreteStep::new(&discretize(&sys.a, &sys.b, dt, hold)?);
    let (c, d, e) = (row_major(&sys.c), row_major(&sys.d), row_major(&sys.e));

    let mut x = vec![0.0; n];
    let mut next = vec![0.0; n];
    let mut u = vec![(0.0, 0.0); m];
    let mut coeffs = vec![[0.0; 4]; m];
    // a random road is read once per step, not twice (its left limits are its values)
    let smooth: Vec<bool> = roads.iter().map(RoadSignal::is_smooth).collect();
    let mut y_block = vec![0.0; TIME_BLOCK * ny];
    let mut x_block = vec![0.0; TIME_BLOCK * n];
    let mut u_block = vec![0.0; TIME_BLOCK * m];
    let mut rate_block = vec![0.0; TIME_BLOCK * m];
    for (j, r) in roads.iter().enumerate() {
        u[j] = r.value_rate(time_s[0]);
    }
    // the roads' kinks and jumps that fall between samples (those on a sample need nothing)
    let t_end = *time_s.last().unwrap_or(&0.0);
    let on_sample = |b: &f64| {
        let k = (b / dt).round();
        (b - k * dt).abs() <= 1e-9 * dt.max(*b)
    };
    let mut all: Vec<f64> = roads.iter().flat_map(|r| r.breakpoints(t_end)).collect();
    all.sort_by(f64::total_cmp);
    let breaks: Vec<f64> = all.iter().copied().filter(|b| !on_sample(b)).collect();
    // A kink on a sample is read at its exact time: k·dt may land a rounding error past it
    // (and see a jump's far side as its left limit).
    let snapped: Vec<f64> = all.into_iter().filter(on_sample).collect();
    let mut next_snap = 0;
    crate::budget::check_count(
        "road kinks between samples (two matrix exponentials each)",
        breaks.len() as f64,
        1e6,
        "`dt_s` (or a road whose kinks fall on samples)",
        breaks.len(),
    )?;
    let mut next_break = 0;
    let mut start = 0;
    while start < time_s.len() {
        let len = TIME_BLOCK.min(time_s.len() - start);
        for k in 0..len {
            x_block[k * n..(k + 1) * n].copy_from_slice(&x);
            for j in 0..m {
                (u_block[k * m + j], rate_block[k * m + j]) = u[j];
            }
            let Some(&t_next) = time_s.get(start + k + 1) else {
                break;
            };
            let t_now = time_s[start + k];
            // A kink or jump of a road inside the step: step to it and on from it, so the hold
            // never straddles it (two matrix exponentials per such breakpoint).
            let mut t_from = t_now;
            while next_break < breaks.len() && breaks[next_break] < t_next - 1e-9 * dt {
                let b = breaks[next_break];
                next_break += 1;
                if b <= t_from + 1e-9 * dt {
                    continue;
                }
                let h = b - t_from;
                let part = DiscreteStep::new(&discretize(&sys.a, &sys.b, h, hold)?);
                for (j, road) in roads.iter().enumerate() {
                    coeffs[j] = hold.coefficients(h, u[j], road.value_rate_before(b));
                    u[j] = road.value_rate(b);
                }
                part.advance(&x, &coeffs, &mut next);
                std::mem::swap(&mut x, &mut next);
                t_from = b;
            }
            let h = t_next - t_from;
            while next_snap < snapped.len() && snapped[next_snap] < t_next - 0.5 * dt {
                next_snap += 1;
            }
            let t_read = match snapped.get(next_snap) {
                Some(&b) if (b - t_next).abs() <= 1e-9 * dt.max(b) => b,
                _ => t_next,
            };
            let tail = (t_from > t_now)
                .then(|| discretize(&sys.a, &sys.b, h, hold).map(|d| DiscreteStep::new(&d)))
                .transpose()?;
            for (j, road) in roads.iter().enumerate() {
                let after = road.value_rate(t_read);
                let before = if smooth[j] {
                    after
                } else {
                    road.value_rate_before(t_read)
                };
                coeffs[j] = hold.coefficients(h, u[j], before);
                u[j] = after;
            }
            tail.as_ref()
                .unwrap_or(&step)
                .advance(&x, &coeffs, &mut next);
            std::mem::swap(&mut x, &mut next);
        }
        for k in 0..len {
            let (xk, uk, rk) = (
                &x_block[k * n..(k + 1) * n],
                &u_block[k * m..(k + 1) * m],
                &rate_block[k * m..(k + 1) * m],
            );
            for i in 0..ny {
                let y = dot(&c[i * n..(i + 1) * n], xk)
                    + dot(&d[i * m..(i + 1) * m], uk)
                    + dot(&e[i * m..(i + 1) * m], rk);
                if !y.is_finite() {
                    return Err(Error::Numerical(format!(
                        "output '{}' is not finite at t = {} s (the run diverged)",
                        sys.outputs[i].name,
                        time_s[start + k]
                    )));
                }
                y_block[k * ny + i] = y;
            }
        }
        if !sink(start..start + len, &y_block[..len * ny])? {
            return Ok(());
        }
        start += len;
    }
    Ok(())
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(p, q)| p * q).sum()
}

/// The common step of a grid `t_k = k·dt` (at least two points).
pub(crate) fn uniform_step(time_s: &[f64]) -> Result<f64> {
    if time_s.len() < 2 || time_s[0] != 0.0 {
        return Err(Error::Numerical(
            "a time grid needs at least two points starting at 0".into(),
        ));
    }
    let dt = time_s[1] - time_s[0];
    let uniform = time_s
        .iter()
        .enumerate()
        .all(|(k, &t)| (t - k as f64 * dt).abs() <= 1e-9 * dt.max(t));
    if dt <= 0.0 || !uniform {
        return Err(Error::Numerical("the time grid is not uniform".into()));
    }
    Ok(dt)
}
