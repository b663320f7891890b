//! Continuous Lyapunov equations A X + X Aᵀ + Q = 0 by Bartels–Stewart on a complex Schur form,
//! and the covariance of a state space driven by white noise (MATLAB `covar` semantics:
//! an output with direct feedthrough of the noise has infinite variance).
//!
//! faer 0.24 has no public Schur decomposition; its public QZ does: for the pencil (A, I),
//! A = Q S Zᴴ and I = Q T Zᴴ with T unitary and triangular, i.e. diagonal, so A = Q (S Tᴴ) Qᴴ
//! is a Schur form. The triangular Sylvester step is then O(n³), column by column.

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::gevd::{gen_hessenberg, qz_cplx};
use faer::{c64, Mat, Par};

use crate::error::{Error, Result};

/// X with its accuracy evidence.
#[derive(Debug, Clone)]
pub struct LyapunovSolution {
    /// The solution X of A X + X Aᵀ + Q = 0.
    pub x: Mat<f64>,
    /// ‖A X + X Aᵀ + Q‖_F / (2 ‖A‖_F ‖X‖_F + ‖Q‖_F).
    pub relative_residual: f64,
    /// The eigenvalues of A (the Schur form's diagonal), for conditioning estimates.
    pub eigenvalues: Vec<c64>,
}

/// A = U R Uᴴ with U unitary and R upper triangular.
pub fn complex_schur(a: &Mat<f64>) -> Result<(Mat<c64>, Mat<c64>)> {
    let n = a.nrows();
    let mut s = Mat::<c64>::from_fn(n, n, |i, j| c64::new(a[(i, j)], 0.0));
    let mut t = Mat::<c64>::identity(n, n);
    let mut q = Mat::<c64>::identity(n, n);
    let mut z = Mat::<c64>::identity(n, n);
    let mut alpha = faer::Col::<c64>::zeros(n);
    let mut beta = faer::Col::<c64>::zeros(n);
    let hess_params = faer::auto!(c64);
    let schur_params = faer::auto!(c64);
    let mut mem = MemBuffer::new(
        gen_hessenberg::generalized_hessenberg_scratch::<c64>(n, hess_params).or(
            qz_cplx::hessenberg_to_qz_scratch::<c64>(n, Par::Seq, schur_params),
        ),
    );
    let stack = MemStack::new(&mut mem);
    gen_hessenberg::generalized_hessenberg(
        s.as_mut(),
        t.as_mut(),
        Some(q.as_mut()),
        Some(z.as_mut()),
        Par::Seq,
        stack,
        hess_params,
    );
    qz_cplx::hessenberg_to_qz(
        s.as_mut(),
        t.as_mut(),
        Some(q.as_mut()),
        Some(z.as_mut()),
        alpha.as_mut(),
        beta.as_mut(),
        faer::linalg::evd::ComputeEigenvectors::Yes,
        Par::Seq,
        schur_params,
        stack,
    );
    let r = &s * t.adjoint();
    let err = (&q * &r * q.adjoint() - Mat::<c64>::from_fn(n, n, |i, j| c64::new(a[(i, j)], 0.0)))
        .norm_l2();
    if err.is_nan() || err > 1e-10 * (1.0 + a.norm_l2()) {
        return Err(Error::Numerical(format!(
            "Schur form of A did not converge (reconstruction error {err:e})"
        )));
    }
    Ok((q, r))
}

/// Solves A X + X Aᵀ + Q = 0 for a Hurwitz A (every eigenvalue in the open left half-plane).
pub fn lyapunov(a: &Mat<f64>, q: &Mat<f64>) -> Result<LyapunovSolution> {
    let n = a.nrows();
    let (u, r) = complex_schur(a)?;
    let resolution = crate::lti::eigenvalue_resolution(a);
    if let Some(k) = (0..n).find(|&k| r[(k, k)].re >= -resolution) {
        let l = r[(k, k)];
        return Err(Error::Numerical(format!(
            "the model is not asymptotically stable (eigenvalue {} {:+}j rad/s): a stationary RMS does not exist",
            l.re, l.im
        )));
    }
    let qc = Mat::<c64>::from_fn(n, n, |i, j| c64::new(q[(i, j)], 0.0));
    let c = -(u.adjoint() * &qc * &u); // R Y + Y Rᴴ = C
    let mut y = Mat::<c64>::zeros(n, n);
    for j in (0..n).rev() {
        // (R + conj(r_jj) I) y_j = c_j − Σ_{k>j} conj(r_jk) y_k, back substitution
        let mut rhs: Vec<c64> = (0..n).map(|i| c[(i, j)]).collect();
        for k in j + 1..n {
            let w = r[(j, k)].conj();
            for (i, v) in rhs.iter_mut().enumerate() {
                *v -= w * y[(i, k)];
            }
        }
        let shift = r[(j, j)].conj();
        for i in (0..n).rev() {
            let mut v = rhs[i];
            for k in i + 1..n {
                v -= r[(i, k)] * y[(k, j)];
            }
            y[(i, j)] = v / (r[(i, i)] + shift);
        }
    }
    let xc = &u * &y * u.adjoint();
    let x = Mat::<f64>::from_fn(n, n, |i, j| 0.5 * (xc[(i, j)].re + xc[(j, i)].re));
    let res = (a * &x + &x * a.transpose() + q).norm_l2();
    let scale = 2.0 * a.norm_l2() * x.norm_l2() + q.norm_l2();
    let relative_residual = if scale > 0.0 { res / scale } else { 0.0 };
    if !relative_residual.is_finite() || relative_residual > 1e-8 {
        return Err(Error::Numerical(format!(
            "Lyapunov solve is inaccurate (relative residual {relative_residual:e})"
        )));
    }
    Ok(LyapunovSolution {
        x,
        relative_residual,
        eigenvalues: (0..n).map(|k| r[(k, k)]).collect(),
    })
}

#[cfg(test)]
mod tests {
    //! The solver against closed forms, a Kronecker solve (nalgebra's LU, another route) and its
    //! own residual.
    use super::lyapunov;
    use nalgebra::{DMatrix, DVector};

    struct XorShift(u64);
    impl XorShift {
        fn next(&mut self) -> f64 {
            self.0 ^= self.0 << 13;
            self.0 ^= self.0 >> 7;
            self.0 ^= self.0 << 17;
            (self.0 >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        }
    }

    /// A seeded random Hurwitz matrix: random entries, diagonal shifted left by its Gershgorin radius.
    fn random_stable(n: usize, seed: u64) -> faer::Mat<f64> {
        let mut r = XorShift(seed);
        let mut a = faer::Mat::<f64>::from_fn(n, n, |_, _| r.next());
        for i in 0..n {
            let radius: f64 = (0..n).filter(|&j| j != i).map(|j| a[(i, j)].abs()).sum();
            a[(i, i)] -= radius + 0.1 + r.next().abs();
        }
        a
    }

    #[test]
    fn lyapunov_residuals_on_random_stable_systems() {
        for (n, seed) in [(3, 1), (17, 2), (60, 3), (200, 4)] {
            let a = random_stable(n, seed);
            let mut r = XorShift(seed + 100);
            let b = faer::Mat::<f64>::from_fn(n, 2, |_, _| r.next());
            let q = &b * b.transpose();
            let sol = lyapunov(&a, &q).unwrap();
            assert!(
                sol.relative_residual < 1e-13,
                "n = {n}: residual {:e}",
                sol.relative_residual
            );
            // X is the covariance: symmetric positive semi-definite
            let x = DMatrix::from_fn(n, n, |i, j| sol.x[(i, j)]);
            assert!((&x - x.transpose()).amax() == 0.0);
            let eig = x.symmetric_eigen().eigenvalues;
            assert!(
                eig.iter().all(|&l| l > -1e-12 * eig.amax()),
                "n = {n}: X is PSD"
            );
        }
    }

    #[test]
    fn lyapunov_matches_a_kronecker_solve() {
        // (I ⊗ A + A ⊗ I) vec X = −vec Q with nalgebra's LU: an independent route, 1e-11 relative.
        let n = 7;
        let a = random_stable(n, 9);
        let mut r = XorShift(10);
        let g = faer::Mat::<f64>::from_fn(n, n, |_, _| r.next());
        let q = &g * g.transpose();
        let x = lyapunov(&a, &q).unwrap().x;
        let an = DMatrix::from_fn(n, n, |i, j| a[(i, j)]);
        let big = DMatrix::from_fn(n * n, n * n, |r, c| {
            let (i, j, k, l) = (r % n, r / n, c % n, c / n); // vec is column-major: index = i + n j
            (if j == l { an[(i, k)] } else { 0.0 }) + (if i == k { an[(j, l)] } else { 0.0 })
        });
        let rhs = DVector::from_fn(n * n, |r, _| -q[(r % n, r / n)]);
        let v = big.lu().solve(&rhs).unwrap();
        for i in 0..n {
            for j in 0..n {
                assert!(
                    (x[(i, j)] - v[i + n * j]).abs() <= 1e-11 * v.amax(),
                    "X[{i},{j}]"
                );
            }
        }
    }

    #[test]
    fn one_dof_oscillator_under_white_noise() {
        // x'' + 2ζω x' + ω² x = w, E[w(t)w(τ)] = q δ(t − τ): σ²_x = q/(4ζω³), σ²_v = q/(4ζω).
        for (zeta, w, q) in [(0.05, 2.0, 1.0), (0.3, 60.0, 3.5), (0.9, 7.0, 0.2)] {
            let a = faer::mat![[0.0, 1.0], [-w * w, -2.0 * zeta * w]];
            let qq = faer::mat![[0.0, 0.0], [0.0, q]];
            let x = lyapunov(&a, &qq).unwrap().x;
            let want: f64 = q / (4.0 * zeta * w * w * w);
            assert!(
                (x[(0, 0)] / want - 1.0).abs() < 1e-12,
                "{} vs {want}",
                x[(0, 0)]
            );
            assert!((x[(1, 1)] / (q / (4.0 * zeta * w)) - 1.0).abs() < 1e-12);
            assert!(x[(0, 1)].abs() < 1e-12 * want, "x and x' are uncorrelated");
        }
    }

    #[test]
    fn an_unstable_matrix_is_refused() {
        let a = faer::mat![[0.1, 1.0], [-4.0, 0.0]];
        let err = lyapunov(&a, &faer::mat![[1.0, 0.0], [0.0, 1.0]])
            .unwrap_err()
            .to_string();
        assert!(err.contains("not asymptotically stable"), "{err}");
    }
}
