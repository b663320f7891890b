//! Exact discretisation of `x' = A x + B u` over a step h for an input that is held (ZOH) or
//! linear (FOH) between samples, from one matrix exponential of a block matrix (Van Loan 1978).
//! The time-stepping itself lives in `time::linear`.

use faer::Mat;

use crate::error::{Error, Result};
use crate::lti::expm::expm;

/// How the input behaves between samples.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Hold {
    /// Constant over each step: u(t) = u_k.
    Zero,
    /// Linear over each step (piecewise-linear input): exact for ramps, steps at samples, bumps
    /// made of line segments.
    First,
}

/// `x_{k+1} = Φ x_k + Γ0 u_k + Γ1 (u_{k+1} − u_k)` (Γ1 = 0 for ZOH).
#[derive(Debug, Clone)]
pub struct Discretized {
    pub step_s: f64,
    pub hold: Hold,
    pub phi: Mat<f64>,
    pub gamma0: Mat<f64>,
    pub gamma1: Mat<f64>,
}

/// Φ = e^{Ah}, Γ0 = ∫₀ʰ e^{Aτ} dτ B, Γ1 = ∫₀ʰ e^{Aτ}(h − τ)/h dτ B, read off
/// exp([[A h, B h, 0], [0, 0, I], [0, 0, 0]]).
pub fn discretize(a: &Mat<f64>, b: &Mat<f64>, step_s: f64, hold: Hold) -> Result<Discretized> {
    if !(step_s.is_finite() && step_s > 0.0) {
        return Err(Error::argument(
            "step_s",
            step_s,
            "must be a positive number of seconds",
        ));
    }
    let (n, m) = (a.nrows(), b.ncols());
    let size = match hold {
        Hold::Zero => n + m,
        Hold::First => n + 2 * m,
    };
    let big = Mat::from_fn(size, size, |i, j| {
        if i < n && j < n {
            a[(i, j)] * step_s
        } else if i < n && j < n + m {
            b[(i, j - n)] * step_s
        } else if hold == Hold::First && i >= n && i < n + m && j >= n + m {
            f64::from(u8::from(j - n - m == i - n))
        } else {
            0.0
        }
    });
    let e = expm(&big)?;
    let phi = Mat::from_fn(n, n, |i, j| e[(i, j)]);
    let gamma0 = Mat::from_fn(n, m, |i, j| e[(i, n + j)]);
    let gamma1 = match hold {
        Hold::Zero => Mat::zeros(n, m),
        Hold::First => Mat::from_fn(n, m, |i, j| e[(i, n + m + j)]),
    };
    Ok(Discretized {
        step_s,
        hold,
        phi,
        gamma0,
        gamma1,
    })
}
