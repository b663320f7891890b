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

/// Above this relative residual `max|AV − VΛ| / (max|A| max|V|)` a modal route is not used.
/// Both routes give ≈ 1e-16 on every sound decomposition; a repeated eigenvalue whose vectors
/// were not repaired gave 1e-6 to 1e-3.
pub const MODAL_RESIDUAL_LIMIT: f64 = 1e-12;

/// The eigen-decomposition A V = V Λ with the evidence that it holds.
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
        let mut quick = None;
        if a.nrows() <= SMALL_N {
            // The quick route, kept only if its residual shows it worked (a non-converged Schur
            // iteration or a degenerate block must not pass silently).
            if let Ok(e) = Eigen::with_route(a, EigenRoute::SchurBackSubstitution) {
                if e.residual <= MODAL_RESIDUAL_LIMIT {
                    return Ok(e);
                }
                quick = Some(e);
            }
        }
        // The better of the two by residual; callers read `is_well_conditioned` before trusting V.
        match (Eigen::with_route(a, EigenRoute::Faer), quick) {
            (Ok(f), Some(q)) if q.residual < f.residual => Ok(q),
            (Ok(f), _) => Ok(f),
            (Err(_), Some(q)) => Ok(q),
            (Err(e), None) => Err(e),
        }
    }

    /// The decomposition of a system's A, computed in the well-scaled coordinates of
    /// `lti::scaling` when the model is stiff (the eigenvalues there are known to ε‖A_z‖
    /// instead of ε‖A‖, ‖A‖ ≈ k_max/m_min) and mapped back, `V = T V_z`, so that vectors and
    /// residual are in the physical coordinates every caller reads.
    pub fn of_system(sys: &crate::lti::StateSpace) -> Result<Eigen> {
        match crate::lti::scaling::coordinates_for_stiff(sys) {
            None => Eigen::new(&sys.a),
            Some(s) => {
                let az = &s.t_inv * &sys.a * &s.t;
                let ez = Eigen::new(&az)?;
                let n = az.nrows();
                let v = Mat::<c64>::from_fn(n, n, |i, j| {
                    (0..n).map(|k| ez.v[(k, j)] * s.t[(i, k)]).sum::<c64>()
                });
                // clusters were repaired in the scaled coordinates, where it is accurate
                let mut e = Eigen::from_pairs(&sys.a, ez.lambda, v, false)?;
                // the physical residual is relative to ‖A‖ ≈ k_max/m_min, which hides nothing
                // and shows nothing about the slow modes: the scaled one is the evidence
                e.residual = e.residual.max(ez.residual);
                e.condition = e.condition.max(ez.condition);
                Ok(e)
            }
        }
    }

    /// The decomposition by a chosen route (the tests compare them).
    pub fn with_route(a: &Mat<f64>, route: EigenRoute) -> Result<Eigen> {
        let (lambda, v) = match route {
            EigenRoute::SchurBackSubstitution => schur_pairs(a)?,
            EigenRoute::Faer => faer_pairs(a)?,
        };
        Eigen::from_pairs(a, lambda, v, true)
    }

    fn from_pairs(
        a: &Mat<f64>,
        mut lambda: Vec<c64>,
        mut v: Mat<c64>,
        repair: bool,
    ) -> Result<Eigen> {
        let n = a.nrows();
        normalise_columns(&mut v);
        if repair {
            repair_clusters(a, &mut lambda, &mut v);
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

    /// Whether modal routes may use this decomposition: a well-conditioned basis *and* a small
    /// residual (a basis can be well conditioned and still wrong, as repeated eigenvalues showed).
    pub fn is_well_conditioned(&self) -> bool {
        self.condition <= MODAL_CONDITION_LIMIT && self.residual <= MODAL_RESIDUAL_LIMIT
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

fn normalise_columns(v: &mut Mat<c64>) {
    let n = v.nrows();
    for j in 0..v.ncols() {
        let norm = (0..n).map(|i| v[(i, j)].norm_sqr()).sum::<f64>().sqrt();
        if norm > 0.0 {
            for i in 0..n {
                v[(i, j)] /= norm;
            }
        }
    }
}

/// Two computed eigenvalues closer than this are one repeated eigenvalue: ≈ 1e-9 relative, or
/// a few hundred ε‖A‖ (the absolute accuracy of every computed eigenvalue), whichever is larger.
/// (Squared, compared with squared distances; 1e-9 (|x| + |y|) bounded by √2·1e-9·√(|x|² + |y|²).)
fn cluster_tolerance_sqr(a_norm: f64, x: c64, y: c64) -> f64 {
    (2e-18 * (x.norm_sqr() + y.norm_sqr())).max((256.0 * f64::EPSILON * a_norm).powi(2))
}

/// Repeated eigenvalues (every symmetric vehicle: identical corners, DI = 1) come out of any
/// Schur-based solver as a cluster of nearly equal values whose individual eigenvectors are
/// arbitrary and inaccurate (residuals of 1e-6 to 1e-3 were seen). For each cluster of `k`
/// members that is semi-simple, the eigenvalue is set to the cluster mean and the vectors to a
/// basis of the null space of `A − λI` (its `k` smallest right singular vectors), localised so
/// that each vector is 1 on one coordinate and 0 on the others' (the corner modes of a
/// symmetric car, not arbitrary mixtures). A defective cluster (a Jordan block: the `k`-th
/// singular value is not at rounding level) is left alone, and its condition number reports it.
fn repair_clusters(a: &Mat<f64>, lambda: &mut [c64], v: &mut Mat<c64>) {
    let n = lambda.len();
    let a_norm = a.norm_max();
    let mut assigned = vec![false; n];
    for i in 0..n {
        if assigned[i] || lambda[i].im < 0.0 {
            continue;
        }
        // squared distances against squared tolerances: no hypot in this O(n²) screen
        let members: Vec<usize> = (i..n)
            .filter(|&j| {
                !assigned[j]
                    && lambda[j].im >= 0.0
                    && (lambda[j] - lambda[i]).norm_sqr()
                        <= cluster_tolerance_sqr(a_norm, lambda[i], lambda[j])
            })
            .collect();
        for &j in &members {
            assigned[j] = true;
        }
        let k = members.len();
        if k < 2 {
            continue;
        }
        let mean = members.iter().map(|&j| lambda[j]).sum::<c64>() / k as f64;
        let real = mean.im.abs() <= 1e-12 * (1.0 + mean.norm());
        let mean = if real { c64::new(mean.re, 0.0) } else { mean };
        let Some(basis) = null_space(a, mean, k) else {
            continue;
        };
        // the conjugate partners of a complex cluster, matched one to one
        let partners: Vec<usize> = if real {
            Vec::new()
        } else {
            let mut free: Vec<usize> = (0..n)
                .filter(|&j| !assigned[j] && lambda[j].im < 0.0)
                .collect();
            let mut p = Vec::with_capacity(k);
            for &j in &members {
                let target = lambda[j].conj();
                let Some(pos) = (0..free.len()).min_by(|&x, &y| {
                    (lambda[free[x]] - target)
                        .norm()
                        .total_cmp(&(lambda[free[y]] - target).norm())
                }) else {
                    break;
                };
                p.push(free.swap_remove(pos));
            }
            if p.len() != k {
                continue;
            }
            p
        };
        for (c, &j) in members.iter().enumerate() {
            lambda[j] = mean;
            for r in 0..n {
                v[(r, j)] = basis[(r, c)];
            }
            if let Some(&pj) = partners.get(c) {
                lambda[pj] = mean.conj();
                for r in 0..n {
                    v[(r, pj)] = basis[(r, c)].conj();
                }
            }
        }
        for &pj in &partners {
            assigned[pj] = true;
        }
    }
}

/// A localised orthonormal-then-echelon basis of the null space of `A − λI` of dimension `k`,
/// unit columns; `None` when the `k`-th smallest singular value is not at rounding level.
fn null_space(a: &Mat<f64>, lambda: c64, k: usize) -> Option<Mat<c64>> {
    let n = a.nrows();
    let m = nalgebra::DMatrix::<nalgebra::Complex<f64>>::from_fn(n, n, |i, j| {
        let d = if i == j { lambda } else { c64::new(0.0, 0.0) };
        nalgebra::Complex::new(a[(i, j)] - d.re, -d.im)
    });
    let scale = m.iter().fold(0.0f64, |s, z| s.max(z.norm()));
    let svd = m.svd(false, true);
    let v_t = svd.v_t?;
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&x, &y| svd.singular_values[x].total_cmp(&svd.singular_values[y]));
    let kth = svd.singular_values[order[k - 1]];
    if kth > 1e3 * f64::EPSILON * scale.max(f64::MIN_POSITIVE) * n as f64 {
        return None;
    }
    // columns: conj of the rows of Vᴴ with the smallest singular values
    let mut w = Mat::<c64>::from_fn(n, k, |r, c| {
        let z = v_t[(order[c], r)];
        c64::new(z.re, -z.im)
    });
    // Gauss–Jordan with complete pivoting on the columns: each vector becomes 1 at its pivot
    // coordinate and 0 at the other vectors' pivots (any basis of the space is as exact).
    let mut used_rows = vec![false; n];
    let mut used_cols = vec![false; k];
    for _ in 0..k {
        let mut best = (0, 0, -1.0);
        for c in (0..k).filter(|&c| !used_cols[c]) {
            for r in (0..n).filter(|&r| !used_rows[r]) {
                let x = w[(r, c)].norm();
                if x > best.2 {
                    best = (r, c, x);
                }
            }
        }
        let (pr, pc, _) = best;
        used_rows[pr] = true;
        used_cols[pc] = true;
        let piv = w[(pr, pc)];
        for r in 0..n {
            w[(r, pc)] /= piv;
        }
        for c in (0..k).filter(|&c| c != pc) {
            let f = w[(pr, c)];
            for r in 0..n {
                let x = w[(r, pc)];
                w[(r, c)] -= f * x;
            }
        }
    }
    normalise_columns(&mut w);
    Some(w)
}

fn faer_pairs(a: &Mat<f64>) -> Result<Pairs> {
    let evd = a
        .as_ref()
        .eigen()
        .map_err(|e| Error::decomposition("the eigendecomposition of A", e))?;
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
