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
