//! The eigendecomposition `A = V Λ V⁻¹` (unit-norm columns) with its accuracy evidence and the
//! projections `V⁻¹B` and `CV`, computed once and shared by the modal response path
//! (`lti::modal`), the modes (`analysis::modes`) and the modal covariance route
//! (`analysis::random_response`).
//!
//! Two routes to the same decomposition: vehicle-sized matrices (n ≤ [`SMALL_N`]) go through
//! nalgebra's real Schur form and a back-substitution for the eigenvectors of the
//! quasi-triangular factor (LAPACK's `trevc`); faer's blocked solver takes the large ones. At
//! n = 8 the first is ≈ 3× quicker, which a sweep of thousands of designs feels. The tests hold
//! the two routes to each other.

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

/// Matrices up to this size take the Schur + back-substitution route.
pub const SMALL_N: usize = 24;

/// The eigenvalue/eigenvector pairs `(λ, V)` of `A`, by either route.
type Pairs = (Vec<c64>, Mat<c64>);

/// Which way [`Eigen::with_route`] decomposes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EigenRoute {
    /// nalgebra's real Schur form, then eigenvectors of the quasi-triangular factor.
    SchurBackSubstitution,
    /// faer's eigendecomposition.
    Faer,
}

impl Eigen {
    /// The decomposition by the route suited to the size of `a`.
    pub fn new(a: &Mat<f64>) -> Result<Eigen> {
        if a.nrows() <= SMALL_N {
            // The quick route, kept only if its residual shows it worked (it always has, but a
            // non-converged Schur iteration or a degenerate block must not pass silently).
            if let Ok(e) = Eigen::with_route(a, EigenRoute::SchurBackSubstitution) {
                if e.residual <= 1e-10 {
                    return Ok(e);
                }
            }
        }
        Eigen::with_route(a, EigenRoute::Faer)
    }

    /// The decomposition by a chosen route (the tests compare them).
    pub fn with_route(a: &Mat<f64>, route: EigenRoute) -> Result<Eigen> {
        let (lambda, v) = match route {
            EigenRoute::SchurBackSubstitution => schur_pairs(a)?,
            EigenRoute::Faer => faer_pairs(a)?,
        };
        Eigen::from_pairs(a, lambda, v)
    }

    fn from_pairs(a: &Mat<f64>, lambda: Vec<c64>, mut v: Mat<c64>) -> Result<Eigen> {
        let n = a.nrows();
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

fn faer_pairs(a: &Mat<f64>) -> Result<Pairs> {
    let evd = a
        .as_ref()
        .eigen()
        .map_err(|e| Error::Numerical(format!("eigendecomposition of A failed: {e:?}")))?;
    let lambda: Vec<c64> = evd.S().column_vector().iter().copied().collect();
    Ok((lambda, evd.U().to_owned()))
}

/// `A = Q T Qᵀ` (nalgebra, Francis double shift), then for each eigenvalue of a diagonal block
/// of `T` its eigenvector `y` of `T` by back-substitution, and `v = Q y`. Conjugate pairs come
/// out adjacent, `im > 0` first, as faer orders them.
fn schur_pairs(a: &Mat<f64>) -> Result<Pairs> {
    let n = a.nrows();
    let mut m = nalgebra::DMatrix::from_fn(n, n, |i, j| a[(i, j)]);
    let d = balance(&mut m);
    let schur = nalgebra::linalg::Schur::try_new(m, f64::EPSILON, 100 * n.max(1))
        .ok_or_else(|| Error::Numerical("the Schur iteration did not converge".into()))?;
    let (q, t) = schur.unpack();
    let t_norm = t.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    // Below this a pivot of T − λI is replaced, as LAPACK's trevc does, so that a repeated
    // eigenvalue gives a (nearly parallel) vector instead of a division by zero; the condition
    // number then reports it.
    let small = (f64::EPSILON * t_norm).max(f64::MIN_POSITIVE);
    // Diagonal blocks: start row and size (1, or 2 where the subdiagonal is non-zero).
    let mut blocks = Vec::with_capacity(n);
    let mut i = 0;
    while i < n {
        let size = if i + 1 < n && t[(i + 1, i)] != 0.0 {
            2
        } else {
            1
        };
        blocks.push((i, size));
        i += size;
    }
    let mut lambda = Vec::with_capacity(n);
    let mut y = Mat::<c64>::zeros(n, n);
    let tc = |i: usize, j: usize| c64::new(t[(i, j)], 0.0);
    for (bi, &(k, size)) in blocks.iter().enumerate() {
        let own: Vec<c64> = if size == 1 {
            vec![tc(k, k)]
        } else {
            let (p, b, c, d) = (t[(k, k)], t[(k, k + 1)], t[(k + 1, k)], t[(k + 1, k + 1)]);
            let mean = 0.5 * (p + d);
            let disc = 0.25 * (p - d) * (p - d) + b * c;
            if disc < 0.0 {
                let w = (-disc).sqrt();
                vec![c64::new(mean, w), c64::new(mean, -w)]
            } else {
                let r = disc.sqrt();
                vec![c64::new(mean + r, 0.0), c64::new(mean - r, 0.0)]
            }
        };
        for (o, &l) in own.iter().enumerate() {
            let col = lambda.len();
            lambda.push(l);
            if o == 1 && l.im != 0.0 {
                for r in 0..n {
                    y[(r, col)] = y[(r, col - 1)].conj();
                }
                continue;
            }
            // the block's own null vector of T_kk − λI
            if size == 1 {
                y[(k, col)] = c64::new(1.0, 0.0);
            } else {
                let (p, b) = (tc(k, k) - l, tc(k, k + 1));
                let (c, d) = (tc(k + 1, k), tc(k + 1, k + 1) - l);
                let (y0, y1) = if c.norm() + d.norm() >= p.norm() + b.norm() {
                    (d, -c)
                } else {
                    (b, -p)
                };
                y[(k, col)] = y0;
                y[(k + 1, col)] = y1;
            }
            let top = k + size;
            for &(r, rs) in blocks[..bi].iter().rev() {
                let rhs = |row: usize| -> c64 {
                    let mut sum = c64::new(0.0, 0.0);
                    for j in r + rs..top {
                        sum += t[(row, j)] * y[(j, col)];
                    }
                    -sum
                };
                if rs == 1 {
                    let mut piv = tc(r, r) - l;
                    if piv.norm() < small {
                        piv = c64::new(small, 0.0);
                    }
                    y[(r, col)] = rhs(r) / piv;
                } else {
                    let (p, b) = (tc(r, r) - l, tc(r, r + 1));
                    let (c, d) = (tc(r + 1, r), tc(r + 1, r + 1) - l);
                    let mut det = p * d - b * c;
                    if det.norm() < small * small.max(t_norm) {
                        det = c64::new(small * small.max(t_norm), 0.0);
                    }
                    let (f0, f1) = (rhs(r), rhs(r + 1));
                    y[(r, col)] = (d * f0 - b * f1) / det;
                    y[(r + 1, col)] = (p * f1 - c * f0) / det;
                }
            }
        }
    }
    let v = Mat::<c64>::from_fn(n, n, |i, j| {
        let mut sum = c64::new(0.0, 0.0);
        for k in 0..n {
            sum += q[(i, k)] * y[(k, j)];
        }
        sum * d[i]
    });
    Ok((lambda, v))
}

/// Scales `m` in place to `D⁻¹ m D` with `D` a diagonal of powers of two (exact in floating
/// point) that evens out row and column norms (Parlett and Reinsch 1969, as LAPACK's `gebal`
/// without permutations), and returns `D`. A vehicle's A mixes entries of order 1 (the identity
/// block) with stiffness over mass of order 10⁴; balanced, the Schur iteration's rounding is
/// relative to the balanced norm and the eigenvectors `D y` come out more accurate.
fn balance(m: &mut nalgebra::DMatrix<f64>) -> Vec<f64> {
    let n = m.nrows();
    let mut d = vec![1.0; n];
    let mut done = false;
    let mut sweeps = 0;
    while !done && sweeps < 100 {
        done = true;
        sweeps += 1;
        for i in 0..n {
            let (mut c, mut r) = (0.0, 0.0);
            for j in (0..n).filter(|&j| j != i) {
                c += m[(j, i)].abs();
                r += m[(i, j)].abs();
            }
            if c == 0.0 || r == 0.0 {
                continue;
            }
            let s = c + r;
            let mut f = 1.0;
            while c < r / 2.0 {
                f *= 2.0;
                c *= 4.0;
            }
            while c > r * 2.0 {
                f /= 2.0;
                c /= 4.0;
            }
            if (c + r) / f < 0.95 * s {
                done = false;
                d[i] *= f;
                for j in 0..n {
                    m[(i, j)] /= f;
                    m[(j, i)] *= f;
                }
            }
        }
    }
    d
}
