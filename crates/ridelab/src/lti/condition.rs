//! Condition estimates from an existing LU factorisation: the Hager–Higham 1-norm estimator of
//! ‖A⁻¹‖₁ (LAPACK's `zlacn2` idea) in O(n²) per step, so no explicit inverse is ever formed. Used
//! by `lti::modal` to decide whether an eigenvector basis can be trusted.

use faer::linalg::solvers::{PartialPivLu, SolveCore};
use faer::{c64, Conj, Mat};

/// Estimate of ‖A⁻¹‖₁ from the LU factors of the `n × n` matrix A. A lower bound that is exact
/// in practice to within a small factor (Higham 1988); `inf` for a singular factorisation.
pub fn inverse_norm1_estimate(lu: &PartialPivLu<c64>, n: usize) -> f64 {
    if n == 0 {
        return 0.0;
    }
    let one = c64::new(1.0, 0.0);
    let norm1 = |y: &Mat<c64>| (0..n).map(|i| y[(i, 0)].norm()).sum::<f64>();
    let mut x = Mat::<c64>::from_fn(n, 1, |_, _| one / n as f64);
    let mut est: f64 = 0.0;
    for iter in 0..5 {
        let mut y = x.clone();
        lu.solve_in_place_with_conj(Conj::No, y.as_mut());
        let e = norm1(&y);
        if !e.is_finite() {
            return f64::INFINITY;
        }
        if iter > 0 && e <= est {
            break;
        }
        est = e;
        let mut z = Mat::<c64>::from_fn(n, 1, |i, _| {
            let v = y[(i, 0)];
            if v.norm() > 0.0 {
                v / v.norm()
            } else {
                one
            }
        });
        lu.solve_transpose_in_place_with_conj(Conj::Yes, z.as_mut()); // Aᴴ z = ξ
        let (j, zmax) = (0..n)
            .map(|i| (i, z[(i, 0)].norm()))
            .fold((0, -1.0), |a, b| if b.1 > a.1 { b } else { a });
        let ztx: f64 = (0..n).map(|i| (z[(i, 0)].conj() * x[(i, 0)]).re).sum();
        if iter > 0 && zmax <= ztx {
            break;
        }
        x = Mat::<c64>::zeros(n, 1);
        x[(j, 0)] = one;
    }
    // Higham's safeguard against the estimator's known blind spots: an alternating-sign probe.
    let denom = (n.max(2) - 1) as f64;
    let mut alt = Mat::<c64>::from_fn(n, 1, |i, _| {
        let sign = if i % 2 == 0 { 1.0 } else { -1.0 };
        c64::new(sign * (1.0 + i as f64 / denom), 0.0)
    });
    lu.solve_in_place_with_conj(Conj::No, alt.as_mut());
    est.max(2.0 * norm1(&alt) / (3.0 * n as f64))
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::linalg::solvers::DenseSolveCore;

    #[test]
    fn matches_the_exact_inverse_norm_on_seeded_matrices() {
        // The estimate is a lower bound, and Higham (1988) finds it rarely more than 3x low; the
        // modal threshold has decades of margin either way.
        let mut seed = 7u64;
        let mut rnd = move || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        for n in [1usize, 2, 5, 17, 40] {
            for scale in [1.0, 1e-4] {
                let a = Mat::<c64>::from_fn(n, n, |i, j| {
                    let diag = if i == j { scale } else { 0.0 };
                    c64::new(rnd() + diag, rnd())
                });
                let lu = a.partial_piv_lu();
                let inv = lu.inverse();
                let exact = (0..n)
                    .map(|j| (0..n).map(|i| inv[(i, j)].norm()).sum::<f64>())
                    .fold(0.0, f64::max);
                let est = inverse_norm1_estimate(&lu, n);
                assert!(est <= exact * (1.0 + 1e-10), "n {n}: {est} > exact {exact}");
                assert!(est >= exact / 3.0, "n {n}: {est} ≪ exact {exact}");
            }
        }
    }
}
