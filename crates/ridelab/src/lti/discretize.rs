//! Exact discretisation of `x' = A x + B u` over a step h for an input that is held (ZOH),
//! linear (FOH) or cubic (Hermite, from the input's value and rate at both ends) between
//! samples, from one matrix exponential of a block matrix (Van Loan 1978), and the step itself
//! ([`DiscreteStep`]). The time loops live in `time::linear` and `time::controlled`.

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
    /// The cubic Hermite interpolant of the input's value and rate at both ends of each step:
    /// exact for inputs cubic between samples, and for a smooth road of angular frequency ω in
    /// error by about (ωh)⁴/384 of its amplitude where FOH errs by (ωh)²/8.
    Cubic,
}

impl Hold {
    /// How many polynomial coefficients per input a step takes (1, 2 or 4).
    pub fn order(self) -> usize {
        match self {
            Hold::Zero => 1,
            Hold::First => 2,
            Hold::Cubic => 4,
        }
    }

    /// The input over one step as `u(s) = Σ_j a_j s^j`, s = τ/h ∈ [0, 1], from the value and
    /// rate at the step's start and the left limits at its end (a jump at the end is kept for
    /// the next step).
    pub fn coefficients(self, h: f64, (u0, r0): (f64, f64), (u1, r1): (f64, f64)) -> [f64; 4] {
        let d = u1 - u0;
        match self {
            Hold::Zero => [u0, 0.0, 0.0, 0.0],
            Hold::First => [u0, d, 0.0, 0.0],
            Hold::Cubic => [
                u0,
                h * r0,
                3.0 * d - 2.0 * h * r0 - h * r1,
                -2.0 * d + h * r0 + h * r1,
            ],
        }
    }
}

/// `x_{k+1} = Φ x_k + Σ_j Γ_j a_j` for an input `u(s) = Σ_j a_j s^j` over the step (s = τ/h):
/// for FOH `Γ0 u_k + Γ1 (u_{k+1} − u_k)`; Γ1 = 0 for ZOH, Γ2 = Γ3 = 0 unless cubic.
#[derive(Debug, Clone)]
pub struct Discretized {
    /// The step h, s.
    pub step_s: f64,
    /// How the input is held over a step.
    pub hold: Hold,
    /// Φ = e^{Ah}.
    pub phi: Mat<f64>,
    /// Γ0: the input's value at the step start.
    pub gamma0: Mat<f64>,
    /// Γ1: its linear term (FOH and cubic).
    pub gamma1: Mat<f64>,
    /// Γ2: its quadratic term (cubic only).
    pub gamma2: Mat<f64>,
    /// Γ3: its cubic term (cubic only).
    pub gamma3: Mat<f64>,
}

/// A [`Discretized`] system in row-major arrays for the time loops: one step is
/// `n² + n·m·order` multiply-adds and allocates nothing.
#[derive(Debug, Clone)]
pub struct DiscreteStep {
    n: usize,
    m: usize,
    order: usize,
    phi: Vec<f64>,
    /// Γ_j row-major, j = 0..order, one after another.
    gamma: Vec<f64>,
}

impl DiscreteStep {
    /// The row-major copy of `d`.
    pub fn new(d: &Discretized) -> Self {
        let (n, m, order) = (d.phi.nrows(), d.gamma0.ncols(), d.hold.order());
        let mut gamma = Vec::with_capacity(order * n * m);
        for g in [&d.gamma0, &d.gamma1, &d.gamma2, &d.gamma3]
            .iter()
            .take(order)
        {
            gamma.extend(crate::lti::row_major(g));
        }
        DiscreteStep {
            n,
            m,
            order,
            phi: crate::lti::row_major(&d.phi),
            gamma,
        }
    }

    /// `next = Φ x + Σ_j Γ_j a_j`, with `coeffs[i]` the [`Hold::coefficients`] of input i.
    pub fn advance(&self, x: &[f64], coeffs: &[[f64; 4]], next: &mut [f64]) {
        let (n, m) = (self.n, self.m);
        for (i, out) in next.iter_mut().enumerate().take(n) {
            let mut acc: f64 = self.phi[i * n..(i + 1) * n]
                .iter()
                .zip(x)
                .map(|(p, q)| p * q)
                .sum();
            for j in 0..self.order {
                let g = &self.gamma[(j * n + i) * m..(j * n + i + 1) * m];
                for (gi, c) in g.iter().zip(coeffs) {
                    acc += gi * c[j];
                }
            }
            *out = acc;
        }
    }
}

/// Φ = e^{Ah} and Γ_j = ∫₀ʰ e^{A(h−τ)} B (τ/h)^j dτ for j below the hold's order (Γ0 =
/// ∫₀ʰ e^{Aτ} dτ B, Γ1 = ∫₀ʰ e^{Aτ}(h − τ)/h dτ B, …), read off the exponential of
/// [[A h, B h, 0, …], [0, 0, I, …], …, [0, …, 0]].
pub fn discretize(a: &Mat<f64>, b: &Mat<f64>, step_s: f64, hold: Hold) -> Result<Discretized> {
    if !(step_s.is_finite() && step_s > 0.0) {
        return Err(Error::argument(
            "step_s",
            step_s,
            "must be a positive number of seconds",
        ));
    }
    let (n, m, q) = (a.nrows(), b.ncols(), hold.order());
    // x' = A h x + B h w0, w0' = w1, …: started from w_j = I, w0(s) = s^j/j!, so the (x, w_j)
    // block is Γ_j / j!.
    let size = n + q * m;
    let big = Mat::from_fn(size, size, |i, j| {
        if i < n && j < n {
            a[(i, j)] * step_s
        } else if i < n && j < n + m {
            b[(i, j - n)] * step_s
        } else if i >= n && j >= n + m {
            let (ri, rj) = ((i - n) / m, (j - n) / m);
            f64::from(u8::from(rj == ri + 1 && (j - n) % m == (i - n) % m))
        } else {
            0.0
        }
    });
    let e = expm(&big)?;
    let phi = Mat::from_fn(n, n, |i, j| e[(i, j)]);
    let block = |r: usize, factorial: f64| {
        if r < q {
            Mat::from_fn(n, m, |i, j| factorial * e[(i, n + r * m + j)])
        } else {
            Mat::zeros(n, m)
        }
    };
    let (gamma0, gamma1, gamma2, gamma3) =
        (block(0, 1.0), block(1, 1.0), block(2, 2.0), block(3, 6.0));
    Ok(Discretized {
        step_s,
        hold,
        phi,
        gamma0,
        gamma1,
        gamma2,
        gamma3,
    })
}
