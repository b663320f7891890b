//! Seeded random stable systems for tests and benchmarks, built the way python-control's `rss`
//! builds them (stable poles in a block-diagonal A, then a random similarity) but from a
//! SplitMix64 stream that `benches/python_control.py` reproduces exactly, so both tools time the
//! same matrices.

use faer::prelude::*;
use faer::Mat;

use crate::channel::Channel;
use crate::lti::state_space::StateSpace;
use crate::rng::SplitMix64;

/// A random stable `n`-state system with `n_in` inputs and `n_out` outputs, D = 0.
///
/// Poles: conjugate pairs (plus one real pole when `n` is odd) with decay rates log-uniform in
/// [0.1, 10] rad/s and frequencies uniform in [0, 120] rad/s (0–19 Hz, the ride band). A =
/// T⁻¹ Λ_blocks T with T = I + G/√n, G uniform in [−1, 1): dense, but with a well-conditioned
/// eigenbasis (κ(T) stays O(10) at any n), as in a lightly coupled structure.
pub fn random_stable(n: usize, n_in: usize, n_out: usize, seed: u64) -> StateSpace {
    let mut rng = SplitMix64::new(seed);
    let mut blocks = Mat::<f64>::zeros(n, n);
    let mut k = 0;
    while k < n {
        let sigma = -(10f64.powf(-1.0 + 2.0 * rng.uniform()));
        if k + 1 < n {
            let w = 120.0 * rng.uniform();
            blocks[(k, k)] = sigma;
            blocks[(k + 1, k + 1)] = sigma;
            blocks[(k, k + 1)] = w;
            blocks[(k + 1, k)] = -w;
            k += 2;
        } else {
            blocks[(k, k)] = sigma;
            k += 1;
        }
    }
    let scale = 1.0 / (n.max(1) as f64).sqrt();
    let mut t = Mat::<f64>::identity(n, n);
    for j in 0..n {
        for i in 0..n {
            t[(i, j)] += scale * (2.0 * rng.uniform() - 1.0);
        }
    }
    let a = t.partial_piv_lu().solve(&(&blocks * &t));
    let b = Mat::<f64>::from_fn(n, n_in, |_, _| 0.0);
    let mut b = b;
    for j in 0..n_in {
        for i in 0..n {
            b[(i, j)] = 2.0 * rng.uniform() - 1.0;
        }
    }
    let mut c = Mat::<f64>::zeros(n_out, n);
    for j in 0..n {
        for i in 0..n_out {
            c[(i, j)] = 2.0 * rng.uniform() - 1.0;
        }
    }
    let names = |prefix: &str, count: usize| {
        (0..count)
            .map(|i| Channel::new(format!("{prefix}{i}"), "1", "random test channel"))
            .collect::<Vec<_>>()
    };
    StateSpace {
        a,
        b,
        c,
        d: Mat::zeros(n_out, n_in),
        e: Mat::zeros(n_out, n_in),
        states: names("x", n),
        inputs: names("u", n_in),
        second_order: None,
        outputs: names("y", n_out),
    }
}
