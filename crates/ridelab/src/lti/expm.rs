//! The matrix exponential e^A (Higham 2005 scaling and squaring with Padé 13, as nalgebra
//! implements it) and the block-matrix integrals built on it. Discretisation of a state space
//! lives in `lti::discretize`.

use faer::Mat;

use crate::error::{Error, Result};
use crate::second_order::all_finite;

/// e^A. nalgebra's `exp` is a faithful port of Higham's algorithm, so we convert rather than
/// re-derive the Padé coefficients and the norm bounds; the matrices here are ≤ a few dozen wide.
pub fn expm(a: &Mat<f64>) -> Result<Mat<f64>> {
    let n = a.nrows();
    if a.ncols() != n {
        return Err(Error::Numerical(format!(
            "matrix exponential of a {}x{} matrix (must be square)",
            n,
            a.ncols()
        )));
    }
    if !all_finite(a) {
        return Err(Error::Numerical(
            "matrix exponential of a matrix with a non-finite entry".into(),
        ));
    }
    let na = nalgebra::DMatrix::from_fn(n, n, |i, j| a[(i, j)]);
    let e = na.exp();
    let out = Mat::from_fn(n, n, |i, j| e[(i, j)]);
    if !all_finite(&out) {
        return Err(Error::Numerical(
            "the matrix exponential overflowed (a step far longer than the fastest time constant of an unstable system?)".into(),
        ));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::expm;
    use crate::lti::random_system::random_stable;
    use faer::linalg::solvers::DenseSolveCore;
    use faer::{c64, Mat};

    #[test]
    fn expm_equals_the_eigendecomposition_route() {
        // e^{At} = V e^{Λt} V⁻¹ (faer's complex eigensolver) against nalgebra's Padé 13. Both are
        // backward stable; κ(V) of these systems is < 1e3, so 1e-11 relative is 100× margin.
        for (n, seed) in [(2, 1), (8, 2), (20, 3)] {
            let a = random_stable(n, 1, 1, seed).a().clone();
            let t = 0.37;
            let at = Mat::from_fn(n, n, |i, j| a[(i, j)] * t);
            let got = expm(&at).unwrap();
            let evd = a.as_ref().eigen().unwrap();
            let v = evd.U().to_owned();
            let lam: Vec<c64> = evd.S().column_vector().iter().copied().collect();
            let ve = Mat::from_fn(n, n, |i, j| v[(i, j)] * (lam[j] * t).exp());
            let vinv = v.partial_piv_lu().inverse();
            let want = &ve * &vinv;
            let scale = got.norm_max();
            for i in 0..n {
                for j in 0..n {
                    let d = (want[(i, j)] - c64::new(got[(i, j)], 0.0)).norm();
                    assert!(d <= 1e-11 * scale, "n={n} ({i},{j}): {d:e}");
                }
            }
            // Semigroup identity e^{2At} = (e^{At})², and e^{0} = I.
            let two = expm(&Mat::from_fn(n, n, |i, j| 2.0 * at[(i, j)])).unwrap();
            let sq = &got * &got;
            assert!((&two - &sq).norm_max() <= 1e-12 * two.norm_max().max(1.0));
            let zero = expm(&Mat::zeros(n, n)).unwrap();
            assert!((&zero - Mat::<f64>::identity(n, n)).norm_max() == 0.0);
        }
    }
}
