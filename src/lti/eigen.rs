//! The eigendecomposition `A = V Λ V⁻¹` (unit-norm columns) with its accuracy evidence and the
//! projections `V⁻¹B` and `CV`, computed once and shared by the modal response path
//! (`lti::modal`), the modes (`analysis::modes`) and the modal covariance route
//! (`analysis::random_response`).

use faer::linalg::solvers::{PartialPivLu, Solve};
use faer::{c64, Mat};

use crate::error::{Error, Result};
use crate::lti::condition::inverse_norm1_estimate;

/// Above this κ₁(V) a modal route is not used: its rounding grows like κ(V)·ε, so 1e6 keeps
/// it near 1e-10 (`tests/it/fast_freqresp.rs` measures it on nearly defective systems).
pub const MODAL_CONDITION_LIMIT: f64 = 1e6;

#[derive(Debug, Clone)]
pub struct Eigen {
    /// Eigenvalues in faer's (Schur) order; conjugate pairs adjacent.
    pub lambda: Vec<c64>,
    /// Right eigenvectors, unit 2-norm columns.
    pub v: Mat<c64>,
    /// κ₁(V) = ‖V‖₁‖V⁻¹‖₁ (‖V⁻¹‖₁ estimated, Hager–Higham); `inf` for a defective A.
    pub condition: f64,
    /// `max|AV − VΛ| / (max|A| · max|V|)`.
    pub residual: f64,
    lu: PartialPivLu<c64>,
}

impl Eigen {
    pub fn new(a: &Mat<f64>) -> Result<Eigen> {
        let n = a.nrows();
        let evd = a
            .as_ref()
            .eigen()
            .map_err(|e| Error::Numerical(format!("eigendecomposition of A failed: {e:?}")))?;
        let lambda: Vec<c64> = evd.S().column_vector().iter().copied().collect();
        let mut v: Mat<c64> = evd.U().to_owned();
        for j in 0..n {
            let norm = (0..n).map(|i| v[(i, j)].norm_sqr()).sum::<f64>().sqrt();
            if norm > 0.0 {
                for i in 0..n {
                    v[(i, j)] /= norm;
                }
            }
        }
        let mut res: f64 = 0.0;
        for j in 0..n {
            for i in 0..n {
                let av: c64 = (0..n).map(|k| v[(k, j)] * a[(i, k)]).sum();
                res = res.max((av - v[(i, j)] * lambda[j]).norm_sqr());
            }
        }
        let residual = res.sqrt() / (a.norm_max().max(f64::MIN_POSITIVE) * v.norm_max());
        let lu = v.partial_piv_lu();
        let v_norm1 = (0..n)
            .map(|j| (0..n).map(|i| v[(i, j)].norm()).sum::<f64>())
            .fold(0.0, f64::max);
        let condition = v_norm1 * inverse_norm1_estimate(&lu, n);
        Ok(Eigen {
            lambda,
            v,
            condition: if condition.is_finite() {
                condition
            } else {
                f64::INFINITY
            },
            residual,
            lu,
        })
    }

    /// Whether modal routes may use this decomposition.
    pub fn is_well_conditioned(&self) -> bool {
        self.condition <= MODAL_CONDITION_LIMIT
    }

    /// `V⁻¹ B` (modal input matrix).
    pub fn solve(&self, b: &Mat<f64>) -> Mat<c64> {
        let b_c = Mat::<c64>::from_fn(b.nrows(), b.ncols(), |i, j| c64::new(b[(i, j)], 0.0));
        self.lu.solve(&b_c)
    }

    /// `C V` (modal output matrix).
    pub fn times_v(&self, c: &Mat<f64>) -> Mat<c64> {
        let n = self.lambda.len();
        Mat::<c64>::from_fn(c.nrows(), n, |i, j| {
            (0..n).map(|k| self.v[(k, j)] * c[(i, k)]).sum::<c64>()
        })
    }
}
