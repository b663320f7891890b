//! Linear time responses by exact discretisation: one matrix exponential per run, then
//! `x_{k+1} = Φ x_k + Γ0 u_k + Γ1 (u_{k+1} − u_k)`, so a piecewise-linear road gives the exact
//! solution at any step size. Nonlinear and switched systems are integrated in `time::controlled`.

use crate::error::{Error, Result};
use crate::lti::discretize::{discretize, Hold};
use crate::lti::{row_major, StateSpace};
use crate::time::response::{SolverStats, TimeResponse};
use crate::time::road::RoadSignal;

/// The response of `sys` (from rest) to one road signal per input, on `time_s` (uniform, from 0).
/// Outputs are `y = C x + D u + E u'`, with u' the road's exact rate.
pub fn simulate_linear(
    sys: &StateSpace,
    roads: &[RoadSignal],
    time_s: &[f64],
    hold: Hold,
) -> Result<TimeResponse> {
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
    crate::budget::check_memory(
        &format!("a time response of {} samples x {ny} outputs", time_s.len()),
        8.0 * (time_s.len() * (ny + 1)) as f64,
        "--duration-s / --dt-s",
        format!("{} samples", time_s.len()),
    )?;
    let dt = uniform_step(time_s)?;
    let disc = discretize(&sys.a, &sys.b, dt, hold)?;
    let phi = row_major(&disc.phi);
    let g0 = row_major(&disc.gamma0);
    let g1 = row_major(&disc.gamma1);
    let (c, d, e) = (row_major(&sys.c), row_major(&sys.d), row_major(&sys.e));

    let mut x = vec![0.0; n];
    let mut next = vec![0.0; n];
    let mut values = vec![Vec::with_capacity(time_s.len()); ny];
    let mut u = vec![0.0; m];
    let mut u_rate = vec![0.0; m];
    let mut u_next = vec![0.0; m];
    for (k, &t) in time_s.iter().enumerate() {
        for j in 0..m {
            (u[j], u_rate[j]) = roads[j].value_rate(t);
        }
        for (i, out) in values.iter_mut().enumerate() {
            let mut y = 0.0;
            for s in 0..n {
                y += c[i * n + s] * x[s];
            }
            for j in 0..m {
                y += d[i * m + j] * u[j] + e[i * m + j] * u_rate[j];
            }
            out.push(y);
        }
        let Some(&t_next) = time_s.get(k + 1) else {
            break;
        };
        for j in 0..m {
            u_next[j] = match hold {
                Hold::First => roads[j].value_before(t_next),
                Hold::Zero => u[j],
            };
        }
        for i in 0..n {
            let mut acc = 0.0;
            for s in 0..n {
                acc += phi[i * n + s] * x[s];
            }
            for j in 0..m {
                acc += g0[i * m + j] * u[j] + g1[i * m + j] * (u_next[j] - u[j]);
            }
            next[i] = acc;
        }
        std::mem::swap(&mut x, &mut next);
    }
    let resp = TimeResponse {
        time_s: time_s.to_vec(),
        channels: sys.outputs.clone(),
        values,
        method: match hold {
            Hold::First => "exact_foh".to_string(),
            Hold::Zero => "exact_zoh".to_string(),
        },
        stats: SolverStats::default(),
    };
    resp.check_finite()?;
    Ok(resp)
}

/// The common step of a grid `t_k = k·dt` (at least two points).
fn uniform_step(time_s: &[f64]) -> Result<f64> {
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
