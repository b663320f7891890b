//! Hessenberg frequency-response path (Laub 1981): `A = Q H Qᵀ` once, then each frequency solves
//! `(jωI − H) x = QᵀB` in O(n²) and returns `CQ x + D + jω E`. Works for any A (defective or not),
//! so it is the fallback when the eigenvector basis is ill-conditioned. The path choice lives in
//! `lti::fast_freqresp`.
//!
//! The solve eliminates the subdiagonal with column operations from the right (column partial
//! pivoting, the transpose of GEPP). Each column of U is final as soon as it is formed, so the
//! back-substitution runs alongside and only O(n) vectors are written per frequency: H is read
//! once. For up to two right-hand sides the steps go in pairs (`two_steps`): one pass over the
//! rows does two columns of the elimination, so the vectors it streams through L1 are read and
//! written half as often (0.40 → 0.31 ms per frequency at n = 800).

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::evd::hessenberg::{hessenberg_in_place, hessenberg_in_place_scratch};
use faer::linalg::householder::{
    apply_block_householder_sequence_on_the_left_in_place_scratch,
    apply_block_householder_sequence_on_the_left_in_place_with_conj,
    apply_block_householder_sequence_transpose_on_the_left_in_place_scratch,
    apply_block_householder_sequence_transpose_on_the_left_in_place_with_conj,
};
use faer::{c64, Mat, Par};

use crate::error::{Error, Result};
use crate::lti::row_major;
use crate::lti::state_space::StateSpace;

/// `H = QᵀAQ` with the projected input and output matrices.
#[derive(Debug, Clone)]
pub struct HessenbergForm {
    n: usize,
    n_out: usize,
    n_in: usize,
    /// H column-major, `h[k·n + i] = H[i, k]`.
    h: Vec<f64>,
    /// QᵀB column-major (`n` per input).
    b: Vec<f64>,
    /// CQ row-major (`n` per output).
    c: Vec<f64>,
    d: Vec<f64>,
    e: Vec<f64>,
    /// `max|A(Qx) − Q(Hx)| / (max|A| max|x|)` on fixed probe vectors x: the reduction's
    /// residual, measured in O(n²) without forming Q.
    pub reduction_residual: f64,
    h_norm1: f64,
}

/// faer's own threads only where a single reduction is big enough to pay for them (never
/// inside a sweep's per-design work, whose matrices are small).
fn reduction_par(n: usize) -> Par {
    if n >= 256 {
        Par::rayon(0)
    } else {
        Par::Seq
    }
}

/// Probe vectors for the reduction residual.
const PROBES: usize = 2;

/// Reusable per-thread scratch, so no frequency allocates.
#[derive(Debug, Clone)]
pub struct HessenbergWork {
    cur_re: Vec<f64>,
    cur_im: Vec<f64>,
    nxt_re: Vec<f64>,
    nxt_im: Vec<f64>,
    z_re: Vec<f64>,
    z_im: Vec<f64>,
    alpha: Vec<c64>,
    swapped: Vec<bool>,
    /// Smallest pivot seen relative to ‖jωI − H‖₁, over all frequencies evaluated.
    pub min_relative_pivot: f64,
}

impl HessenbergForm {
    /// Reduces A to upper Hessenberg form H = Qᵀ A Q (B and C carried along), with the
    /// reduction's residual as evidence.
    pub fn new(sys: &StateSpace) -> Result<HessenbergForm> {
        let n = sys.n_states();
        let (ny, nu) = (sys.outputs.len(), sys.inputs.len());
        let mut h = sys.a.clone();
        let mut qtb = sys.b.clone();
        let mut qtct = sys.c.transpose().to_owned(); // (CQ)ᵀ = Qᵀ Cᵀ
        let mut reduction_residual = 0.0;
        if n > 2 {
            let bs =
                faer::linalg::qr::no_pivoting::factor::recommended_block_size::<f64>(n - 1, n - 1);
            let mut hh = Mat::<f64>::zeros(bs, n - 1);
            let cols = nu.max(ny).max(PROBES);
            let mut mem = MemBuffer::new(
                hessenberg_in_place_scratch::<f64>(n, bs, reduction_par(n), Default::default())
                    .or(
                        apply_block_householder_sequence_on_the_left_in_place_scratch::<f64>(
                            n - 1,
                            bs,
                            cols,
                        ),
                    )
                    .or(
                        apply_block_householder_sequence_transpose_on_the_left_in_place_scratch::<
                            f64,
                        >(n - 1, bs, cols),
                    ),
            );
            hessenberg_in_place(
                h.as_mut(),
                hh.as_mut(),
                reduction_par(n),
                MemStack::new(&mut mem),
                Default::default(),
            );
            // Q = diag(1, Q̃) with Q̃ the Householder sequence stored below the subdiagonal; it
            // is applied to the few columns that need it and never formed (O(n²) per column).
            let basis = h.as_ref().submatrix(1, 0, n - 1, n - 1).to_owned();
            let mut apply = |m: &mut Mat<f64>, transpose: bool| {
                let rows = m.as_mut().subrows_mut(1, n - 1);
                let stack = MemStack::new(&mut mem);
                if transpose {
                    apply_block_householder_sequence_transpose_on_the_left_in_place_with_conj(
                        basis.as_ref(),
                        hh.as_ref(),
                        faer::Conj::No,
                        rows,
                        Par::Seq,
                        stack,
                    );
                } else {
                    apply_block_householder_sequence_on_the_left_in_place_with_conj(
                        basis.as_ref(),
                        hh.as_ref(),
                        faer::Conj::No,
                        rows,
                        Par::Seq,
                        stack,
                    );
                }
            };
            apply(&mut qtb, true);
            apply(&mut qtct, true);
            for j in 0..n {
                for i in (j + 2)..n {
                    h[(i, j)] = 0.0;
                }
            }
            // Accuracy evidence in O(n²): A(Qx) against Q(Hx) on fixed probe vectors.
            let x = Mat::<f64>::from_fn(n, PROBES, |i, j| {
                1.0 + ((i * (j + 3) + 7 * j) % 11) as f64 / 11.0 - 0.5 * ((i + j) % 2) as f64
            });
            let mut qx = x.clone();
            apply(&mut qx, false);
            let mut qhx = &h * &x;
            apply(&mut qhx, false);
            reduction_residual = (&sys.a * &qx - &qhx).norm_max()
                / (sys.a.norm_max() * x.norm_max()).max(f64::MIN_POSITIVE);
        }
        let cq = qtct.transpose().to_owned();
        let h_norm1 = (0..n)
            .map(|j| (0..n).map(|i| h[(i, j)].abs()).sum::<f64>())
            .fold(0.0, f64::max);
        if !h.norm_max().is_finite() {
            return Err(Error::Numerical(
                "Hessenberg reduction is not finite".into(),
            ));
        }
        Ok(HessenbergForm {
            n,
            n_out: ny,
            n_in: nu,
            h: (0..n)
                .flat_map(|j| (0..n).map(move |i| (i, j)))
                .map(|(i, j)| h[(i, j)])
                .collect(),
            b: (0..nu)
                .flat_map(|j| (0..n).map(move |i| (i, j)))
                .map(|(i, j)| qtb[(i, j)])
                .collect(),
            c: (0..ny)
                .flat_map(|i| (0..n).map(move |k| (i, k)))
                .map(|(i, k)| cq[(i, k)])
                .collect(),
            d: row_major(&sys.d),
            e: row_major(&sys.e),
            reduction_residual,
            h_norm1,
        })
    }

    /// Scratch for one thread's solves (allocated once, reused per frequency).
    pub fn workspace(&self) -> HessenbergWork {
        let n = self.n;
        HessenbergWork {
            cur_re: vec![0.0; n],
            cur_im: vec![0.0; n],
            nxt_re: vec![0.0; n],
            nxt_im: vec![0.0; n],
            // at least one right-hand side, so the fused pass always has a slice to write
            z_re: vec![0.0; n * self.n_in.max(1)],
            z_im: vec![0.0; n * self.n_in.max(1)],
            alpha: vec![c64::new(0.0, 0.0); n],
            swapped: vec![false; n],
            min_relative_pivot: f64::INFINITY,
        }
    }

    /// Writes `H(jω)` for each `omega` (rad/s) into `out` (`omega.len() × outputs × inputs`).
    pub fn evaluate_into(&self, omega: &[f64], out: &mut [c64], work: &mut HessenbergWork) {
        pulp::Arch::new().dispatch(HessenbergKernel {
            form: self,
            omega,
            out,
            work,
        });
    }
}

struct HessenbergKernel<'a> {
    form: &'a HessenbergForm,
    omega: &'a [f64],
    out: &'a mut [c64],
    work: &'a mut HessenbergWork,
}

impl pulp::WithSimd for HessenbergKernel<'_> {
    type Output = ();

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) {
        let f = self.form;
        let (n, nu, ny) = (f.n, f.n_in, f.n_out);
        let m = ny * nu;
        for (&w, out) in self.omega.iter().zip(self.out.chunks_exact_mut(m)) {
            if n == 0 {
                for (i, o) in out.iter_mut().enumerate() {
                    *o = c64::new(f.d[i], w * f.e[i]);
                }
                continue;
            }
            let pivot = solve_one::<S>(f, w, self.work);
            let scale = f.h_norm1 + w.abs();
            self.work.min_relative_pivot = self
                .work
                .min_relative_pivot
                .min(pivot / scale.max(f64::MIN_POSITIVE));
            let wk = &*self.work;
            for i in 0..ny {
                let ci = &f.c[i * n..(i + 1) * n];
                for j in 0..nu {
                    let (zr, zi) = (&wk.z_re[j * n..(j + 1) * n], &wk.z_im[j * n..(j + 1) * n]);
                    let yr = dot(ci, zr);
                    let yi = dot(ci, zi);
                    let idx = i * nu + j;
                    out[idx] = c64::new(yr + f.d[idx], yi + w * f.e[idx]);
                }
            }
        }
    }
}

/// Solves `(jωI − H) X = QᵀB` into `work.z_*`; returns the smallest pivot magnitude.
#[inline(always)]
fn solve_one<S: pulp::Simd>(f: &HessenbergForm, w: f64, work: &mut HessenbergWork) -> f64 {
    let (n, nu) = (f.n, f.n_in);
    work.z_re[..n * nu].copy_from_slice(&f.b);
    work.z_re[n * nu..].iter_mut().for_each(|x| *x = 0.0);
    work.z_im.iter_mut().for_each(|x| *x = 0.0);
    // cur = column n−1 of M = jωI − H.
    let last = &f.h[(n - 1) * n..n * n];
    for ((r, i), &h) in work.cur_re.iter_mut().zip(work.cur_im.iter_mut()).zip(last) {
        *r = -h;
        *i = 0.0;
    }
    work.cur_im[n - 1] = w;
    let mut min_pivot = f64::INFINITY;
    let mut zk = [c64::new(0.0, 0.0); 2];
    let mut k = n - 1;
    while k >= 1 {
        if k >= 2 && nu <= 2 {
            min_pivot = min_pivot.min(two_steps::<S>(f, w, k, work));
            std::mem::swap(&mut work.cur_re, &mut work.nxt_re);
            std::mem::swap(&mut work.cur_im, &mut work.nxt_im);
            k -= 2;
            continue;
        }
        let HessenbergWork {
            cur_re,
            cur_im,
            nxt_re,
            nxt_im,
            z_re,
            z_im,
            alpha,
            swapped,
            ..
        } = &mut *work;
        let col = &f.h[(k - 1) * n..(k - 1) * n + k + 1];
        // Row k holds two entries: cur[k] (column k so far) and −H[k, k−1] (column k−1).
        let sub = -col[k];
        let swap = sub * sub > cur_re[k] * cur_re[k] + cur_im[k] * cur_im[k];
        swapped[k] = swap;
        if swap {
            // The untouched column k−1 becomes the pivot column: materialise it in `nxt` and
            // exchange, so the elimination below always subtracts a multiple of `cur`.
            for ((r, i), &h) in nxt_re[..=k].iter_mut().zip(&mut nxt_im[..=k]).zip(col) {
                *r = -h;
                *i = 0.0;
            }
            nxt_im[k - 1] = w;
            std::mem::swap(cur_re, nxt_re);
            std::mem::swap(cur_im, nxt_im);
        }
        let piv = c64::new(cur_re[k], cur_im[k]);
        min_pivot = min_pivot.min(piv.norm_sqr());
        let a = if swap {
            c64::new(nxt_re[k], nxt_im[k]) / piv
        } else {
            c64::new(sub, 0.0) / piv
        };
        alpha[k] = a;
        // U[:, k] = cur is final: back-substitute its row now.
        for j in 0..nu {
            let z = c64::new(z_re[j * n + k], z_im[j * n + k]) / piv;
            z_re[j * n + k] = z.re;
            z_im[j * n + k] = z.im;
            if j < 2 {
                zk[j] = z;
            }
        }
        // One pass over rows 0..k: column k−1 −= α·cur (formed from H on the fly when it was
        // not materialised) and z_j −= z_j[k]·cur for the first two right-hand sides.
        let (cr, ci) = (&cur_re[..k], &cur_im[..k]);
        let (nr, ni) = (&mut nxt_re[..k], &mut nxt_im[..k]);
        let (z0, z1) = z_re.split_at_mut(n);
        let (y0, y1) = z_im.split_at_mut(n);
        let fresh = if swap { None } else { Some(&col[..k]) };
        match (nu, fresh) {
            (2, Some(h)) => fused::<S, 2, true>(
                h,
                nr,
                ni,
                a,
                cr,
                ci,
                [&mut z0[..k], &mut z1[..k]],
                [&mut y0[..k], &mut y1[..k]],
                zk,
            ),
            (2, None) => fused::<S, 2, false>(
                &[],
                nr,
                ni,
                a,
                cr,
                ci,
                [&mut z0[..k], &mut z1[..k]],
                [&mut y0[..k], &mut y1[..k]],
                zk,
            ),
            (_, Some(h)) => fused::<S, 1, true>(
                h,
                nr,
                ni,
                a,
                cr,
                ci,
                [&mut z0[..k], &mut []],
                [&mut y0[..k], &mut []],
                zk,
            ),
            (_, None) => fused::<S, 1, false>(
                &[],
                nr,
                ni,
                a,
                cr,
                ci,
                [&mut z0[..k], &mut []],
                [&mut y0[..k], &mut []],
                zk,
            ),
        }
        if !swap {
            nxt_im[k - 1] += w; // the diagonal of column k−1 is −H[k−1, k−1] + jω
        }
        // Right-hand sides not fused above (only when there are more than two): a pass each.
        for j in (if nu == 2 { 2 } else { 1 })..nu {
            let z = c64::new(z_re[j * n + k], z_im[j * n + k]);
            let (zr, zi) = (&mut z_re[j * n..j * n + k], &mut z_im[j * n..j * n + k]);
            sub_scaled(zr, zi, z, &cur_re[..k], &cur_im[..k]);
        }
        std::mem::swap(cur_re, nxt_re);
        std::mem::swap(cur_im, nxt_im);
        k -= 1;
    }
    let HessenbergWork {
        cur_re,
        cur_im,
        z_re,
        z_im,
        alpha,
        swapped,
        ..
    } = work;
    let piv = c64::new(cur_re[0], cur_im[0]);
    min_pivot = min_pivot.min(piv.norm_sqr());
    for j in 0..nu {
        let z0 = c64::new(z_re[j * n], z_im[j * n]) / piv;
        z_re[j * n] = z0.re;
        z_im[j * n] = z0.im;
    }
    // x = (P_{n−1}E_{n−1}) ⋯ (P_1E_1) z: undo the column operations, first one first.
    for j in 0..nu {
        let (zr, zi) = (&mut z_re[j * n..(j + 1) * n], &mut z_im[j * n..(j + 1) * n]);
        for k in 1..n {
            let a = alpha[k];
            let (pr, pi) = (zr[k - 1], zi[k - 1]);
            zr[k] -= a.re * pr - a.im * pi;
            zi[k] -= a.re * pi + a.im * pr;
            if swapped[k] {
                zr.swap(k - 1, k);
                zi.swap(k - 1, k);
            }
        }
    }
    min_pivot.sqrt()
}

/// Steps k and k−1 of [`solve_one`] in one pass over rows 0..k−2, for at most two right-hand
/// sides: the right-hand sides are read and written once for two columns of U, which halves the
/// memory traffic of the pass (its bound at n = 800). The pivots, multipliers and rows k−1,
/// k−2 are settled as scalars first, exactly as the single steps would; the intermediate
/// column k−1 of U is formed in registers and never stored. Writes column k−2 into `nxt`;
/// returns the smaller |pivot|².
#[inline(always)]
fn two_steps<S: pulp::Simd>(
    f: &HessenbergForm,
    w: f64,
    k: usize,
    work: &mut HessenbergWork,
) -> f64 {
    let (n, nu) = (f.n, f.n_in);
    let HessenbergWork {
        cur_re,
        cur_im,
        nxt_re,
        nxt_im,
        z_re,
        z_im,
        alpha,
        swapped,
        ..
    } = work;
    // g1 = column k−1 of M = jωI − H, g2 = column k−2 (negated H; jω on their diagonals).
    let h1 = &f.h[(k - 1) * n..(k - 1) * n + k + 1];
    let h2 = &f.h[(k - 2) * n..(k - 2) * n + k];
    let g1 = |i: usize| c64::new(-h1[i], if i == k - 1 { w } else { 0.0 });
    let g2 = |i: usize| c64::new(-h2[i], if i == k - 2 { w } else { 0.0 });
    let cur = |i: usize| c64::new(cur_re[i], cur_im[i]);
    let zget =
        |z_re: &[f64], z_im: &[f64], j: usize, i: usize| c64::new(z_re[j * n + i], z_im[j * n + i]);

    // Step k: the pivot column P (cur, or g1 if |g1[k]| is larger) and the other one O.
    let swap1 = g1(k).norm_sqr() > cur(k).norm_sqr();
    let p1 = |i: usize| if swap1 { g1(i) } else { cur(i) };
    let o1 = |i: usize| if swap1 { cur(i) } else { g1(i) };
    let piv1 = p1(k);
    let a1 = o1(k) / piv1;
    alpha[k] = a1;
    swapped[k] = swap1;
    let mut zk1 = [c64::new(0.0, 0.0); 2];
    for (j, zk) in zk1.iter_mut().enumerate().take(nu) {
        *zk = zget(z_re, z_im, j, k) / piv1;
        z_re[j * n + k] = zk.re;
        z_im[j * n + k] = zk.im;
    }
    // Rows k−1 and k−2 after step k: t = O − a1·P (column k−1 of the next step), z −= zk1·P.
    let t = |i: usize| o1(i) - a1 * p1(i);
    let (t1, t2) = (t(k - 1), t(k - 2));
    let (p1_1, p1_2) = (p1(k - 1), p1(k - 2));
    for (j, zk) in zk1.iter().enumerate().take(nu) {
        for (i, p) in [(k - 1, p1_1), (k - 2, p1_2)] {
            let z = zget(z_re, z_im, j, i) - zk * p;
            z_re[j * n + i] = z.re;
            z_im[j * n + i] = z.im;
        }
    }
    // Step k−1: pivot between t and g2 at row k−1.
    let swap2 = g2(k - 1).norm_sqr() > t1.norm_sqr();
    let (piv2, other2) = if swap2 {
        (g2(k - 1), t1)
    } else {
        (t1, g2(k - 1))
    };
    let a2 = other2 / piv2;
    alpha[k - 1] = a2;
    swapped[k - 1] = swap2;
    let mut zk2 = [c64::new(0.0, 0.0); 2];
    for (j, zk) in zk2.iter_mut().enumerate().take(nu) {
        *zk = zget(z_re, z_im, j, k - 1) / piv2;
        z_re[j * n + k - 1] = zk.re;
        z_im[j * n + k - 1] = zk.im;
    }
    // Row k−2 after step k−1: column k−2 of U-to-be = O2 − a2·P2, z −= zk2·P2.
    let (p2_2, o2_2) = if swap2 {
        (g2(k - 2), t2)
    } else {
        (t2, g2(k - 2))
    };
    let next = o2_2 - a2 * p2_2;
    nxt_re[k - 2] = next.re;
    nxt_im[k - 2] = next.im;
    for (j, zk) in zk2.iter().enumerate().take(nu) {
        let z = zget(z_re, z_im, j, k - 2) - zk * p2_2;
        z_re[j * n + k - 2] = z.re;
        z_im[j * n + k - 2] = z.im;
    }
    // Rows 0..k−2, where g1 and g2 are real: one fused pass.
    let rows = k - 2;
    let pass = Pass {
        h1: &h1[..rows],
        h2: &h2[..rows],
        cr: &cur_re[..rows],
        ci: &cur_im[..rows],
        a1,
        a2,
        zk1,
        zk2,
    };
    let (nr, ni) = (&mut nxt_re[..rows], &mut nxt_im[..rows]);
    let (z0r, z1r) = z_re.split_at_mut(n);
    let (z0i, z1i) = z_im.split_at_mut(n);
    let z0 = (&mut z0r[..rows], &mut z0i[..rows]);
    let z1 = if nu == 2 {
        (&mut z1r[..rows], &mut z1i[..rows])
    } else {
        (&mut z1r[..0], &mut z1i[..0])
    };
    match (swap1, swap2, nu == 2) {
        (false, false, true) => pass.run::<S, false, false, 2>(nr, ni, z0, z1),
        (false, true, true) => pass.run::<S, false, true, 2>(nr, ni, z0, z1),
        (true, false, true) => pass.run::<S, true, false, 2>(nr, ni, z0, z1),
        (true, true, true) => pass.run::<S, true, true, 2>(nr, ni, z0, z1),
        (false, false, false) => pass.run::<S, false, false, 1>(nr, ni, z0, z1),
        (false, true, false) => pass.run::<S, false, true, 1>(nr, ni, z0, z1),
        (true, false, false) => pass.run::<S, true, false, 1>(nr, ni, z0, z1),
        (true, true, false) => pass.run::<S, true, true, 1>(nr, ni, z0, z1),
    }
    piv1.norm_sqr().min(piv2.norm_sqr())
}

/// The row pass of [`two_steps`] on rows where both fresh columns are real (`−h1`, `−h2`).
struct Pass<'a> {
    h1: &'a [f64],
    h2: &'a [f64],
    cr: &'a [f64],
    ci: &'a [f64],
    a1: c64,
    a2: c64,
    zk1: [c64; 2],
    zk2: [c64; 2],
}

type Split<'a> = (&'a mut [f64], &'a mut [f64]);

impl Pass<'_> {
    /// `SWAP1`/`SWAP2`: whether steps k and k−1 pivoted on the fresh column.
    #[inline(always)]
    fn run<S: pulp::Simd, const SWAP1: bool, const SWAP2: bool, const NU: usize>(
        &self,
        nr: &mut [f64],
        ni: &mut [f64],
        z0: Split,
        z1: Split,
    ) {
        let rows = self.cr.len();
        let (h1, h2, cr, ci) = (
            &self.h1[..rows],
            &self.h2[..rows],
            &self.cr[..rows],
            &self.ci[..rows],
        );
        let (nr, ni) = (&mut nr[..rows], &mut ni[..rows]);
        let (z0r, z0i) = (&mut z0.0[..rows], &mut z0.1[..rows]);
        let (z1r, z1i) = if NU == 2 {
            (&mut z1.0[..rows], &mut z1.1[..rows])
        } else {
            (&mut z1.0[..0], &mut z1.1[..0])
        };
        let (a1, a2, zk1, zk2) = (self.a1, self.a2, self.zk1, self.zk2);
        // (x + jy) −= (c + jd)(p + jq), fused where the SIMD level has FMA
        let sub = |x: f64, y: f64, c: c64, p: f64, q: f64| -> (f64, f64) {
            (
                madd::<S>(-c.re, p, madd::<S>(c.im, q, x)),
                madd::<S>(-c.re, q, madd::<S>(-c.im, p, y)),
            )
        };
        for i in 0..rows {
            let (g1, g2) = (-h1[i], -h2[i]);
            // step k: P1 and O1
            let (p_r, p_i, o_r, o_i) = if SWAP1 {
                (g1, 0.0, cr[i], ci[i])
            } else {
                (cr[i], ci[i], g1, 0.0)
            };
            let (t_r, t_i) = sub(o_r, o_i, a1, p_r, p_i);
            let (mut x0r, mut x0i) = sub(z0r[i], z0i[i], zk1[0], p_r, p_i);
            // step k−1: P2 and O2
            let (q_r, q_i, u_r, u_i) = if SWAP2 {
                (g2, 0.0, t_r, t_i)
            } else {
                (t_r, t_i, g2, 0.0)
            };
            let (n_r, n_i) = sub(u_r, u_i, a2, q_r, q_i);
            nr[i] = n_r;
            ni[i] = n_i;
            (x0r, x0i) = sub(x0r, x0i, zk2[0], q_r, q_i);
            z0r[i] = x0r;
            z0i[i] = x0i;
            if NU == 2 {
                let (x1r, x1i) = sub(z1r[i], z1i[i], zk1[1], p_r, p_i);
                let (x1r, x1i) = sub(x1r, x1i, zk2[1], q_r, q_i);
                z1r[i] = x1r;
                z1i[i] = x1i;
            }
        }
    }
}

/// `y −= a x` on split real/imaginary slices (zipped so the loop vectorises).
#[inline(always)]
fn sub_scaled(yr: &mut [f64], yi: &mut [f64], a: c64, xr: &[f64], xi: &[f64]) {
    for ((yr, yi), (&xr, &xi)) in yr.iter_mut().zip(yi.iter_mut()).zip(xr.iter().zip(xi)) {
        *yr -= a.re * xr - a.im * xi;
        *yi -= a.re * xi + a.im * xr;
    }
}

/// A dot product with four independent accumulators, so it vectorises without reassociation.
#[inline(always)]
fn dot(x: &[f64], y: &[f64]) -> f64 {
    let mut acc = [0.0; 4];
    let (xc, yc) = (x.chunks_exact(4), y.chunks_exact(4));
    let tail: f64 = xc
        .remainder()
        .iter()
        .zip(yc.remainder())
        .map(|(a, b)| a * b)
        .sum();
    for (a, b) in xc.zip(yc) {
        for l in 0..4 {
            acc[l] += a[l] * b[l];
        }
    }
    acc.iter().sum::<f64>() + tail
}

/// `a·b + c`, fused where the SIMD level guarantees hardware FMA (never a slow software fma).
#[inline(always)]
fn madd<S: pulp::Simd>(a: f64, b: f64, c: f64) -> f64 {
    if S::IS_SCALAR {
        a * b + c
    } else {
        a.mul_add(b, c)
    }
}

/// The fused row pass of [`solve_one`]: `n = fresh − α·x` (or `n −= α·x` when `FRESH` is false;
/// `fresh` is column k−1 of H, negated on the fly) and `z_j −= zk_j·x` for `NU` right-hand sides.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn fused<S: pulp::Simd, const NU: usize, const FRESH: bool>(
    h: &[f64],
    nr: &mut [f64],
    ni: &mut [f64],
    a: c64,
    xr: &[f64],
    xi: &[f64],
    zr: [&mut [f64]; 2],
    zi: [&mut [f64]; 2],
    zk: [c64; 2],
) {
    let k = xr.len();
    let (nr, ni, xi) = (&mut nr[..k], &mut ni[..k], &xi[..k]);
    let [zr0, zr1] = zr;
    let [zi0, zi1] = zi;
    let (zr0, zi0) = (&mut zr0[..k], &mut zi0[..k]);
    let (zr1, zi1) = if NU == 2 {
        (&mut zr1[..k], &mut zi1[..k])
    } else {
        (&mut zr1[..0], &mut zi1[..0])
    };
    let h = if FRESH { &h[..k] } else { &h[..0] };
    for i in 0..k {
        let (x, y) = (xr[i], xi[i]);
        if FRESH {
            nr[i] = madd::<S>(-a.re, x, madd::<S>(a.im, y, -h[i]));
            ni[i] = madd::<S>(-a.re, y, -a.im * x);
        } else {
            nr[i] = madd::<S>(-a.re, x, madd::<S>(a.im, y, nr[i]));
            ni[i] = madd::<S>(-a.re, y, madd::<S>(-a.im, x, ni[i]));
        }
        zr0[i] = madd::<S>(-zk[0].re, x, madd::<S>(zk[0].im, y, zr0[i]));
        zi0[i] = madd::<S>(-zk[0].re, y, madd::<S>(-zk[0].im, x, zi0[i]));
        if NU == 2 {
            zr1[i] = madd::<S>(-zk[1].re, x, madd::<S>(zk[1].im, y, zr1[i]));
            zi1[i] = madd::<S>(-zk[1].re, y, madd::<S>(-zk[1].im, x, zi1[i]));
        }
    }
}
