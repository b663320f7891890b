//! Hessenberg frequency-response path (Laub 1981): `A = Q H Qᵀ` once, then each frequency solves
//! `(jωI − H) x = QᵀB` in O(n²) and returns `CQ x + D + jω E`. Works for any A (defective or not),
//! so it is the fallback when the eigenvector basis is ill-conditioned. The path choice lives in
//! `lti::fast_freqresp`.
//!
//! The solve eliminates the subdiagonal with column operations from the right (column partial
//! pivoting, the transpose of GEPP). Each column of U is final as soon as it is formed, so the
//! back-substitution runs alongside and only O(n) vectors are written per frequency: H is read
//! once, and for n = 800 it fits in a core's L2 cache.

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::evd::hessenberg::{hessenberg_in_place, hessenberg_in_place_scratch};
use faer::linalg::householder::{
    apply_block_householder_sequence_on_the_right_in_place_scratch,
    apply_block_householder_sequence_on_the_right_in_place_with_conj,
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
    /// `max|QHQᵀ − A| / max|A|`.
    pub reduction_residual: f64,
    h_norm1: f64,
}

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
    pub fn new(sys: &StateSpace) -> Result<HessenbergForm> {
        let n = sys.n_states();
        let (ny, nu) = (sys.outputs.len(), sys.inputs.len());
        let mut h = sys.a.clone();
        let mut q = Mat::<f64>::identity(n, n);
        if n > 2 {
            let bs =
                faer::linalg::qr::no_pivoting::factor::recommended_block_size::<f64>(n - 1, n - 1);
            let mut hh = Mat::<f64>::zeros(bs, n - 1);
            let mut mem = MemBuffer::new(
                hessenberg_in_place_scratch::<f64>(n, bs, Par::Seq, Default::default()).or(
                    apply_block_householder_sequence_on_the_right_in_place_scratch::<f64>(
                        n - 1,
                        bs,
                        n - 1,
                    ),
                ),
            );
            hessenberg_in_place(
                h.as_mut(),
                hh.as_mut(),
                Par::Seq,
                MemStack::new(&mut mem),
                Default::default(),
            );
            apply_block_householder_sequence_on_the_right_in_place_with_conj(
                h.as_ref().submatrix(1, 0, n - 1, n - 1),
                hh.as_ref(),
                faer::Conj::No,
                q.as_mut().submatrix_mut(1, 1, n - 1, n - 1),
                Par::Seq,
                MemStack::new(&mut mem),
            );
            for j in 0..n {
                for i in (j + 2)..n {
                    h[(i, j)] = 0.0;
                }
            }
        }
        let reduction_residual = if n <= 400 {
            let back = &q * &h * q.transpose();
            (&back - &sys.a).norm_max() / sys.a.norm_max().max(f64::MIN_POSITIVE)
        } else {
            // Householder reduction is backward stable (Wilkinson); the O(n³) check is skipped
            // above 400 states to keep setup cheap. Tests check it at 800.
            f64::NAN
        };
        let qtb = q.transpose() * &sys.b;
        let cq = &sys.c * &q;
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

    pub fn workspace(&self) -> HessenbergWork {
        let n = self.n;
        HessenbergWork {
            cur_re: vec![0.0; n],
            cur_im: vec![0.0; n],
            nxt_re: vec![0.0; n],
            nxt_im: vec![0.0; n],
            z_re: vec![0.0; n * self.n_in],
            z_im: vec![0.0; n * self.n_in],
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
            let pivot = solve_one(f, w, self.work);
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
fn solve_one(f: &HessenbergForm, w: f64, work: &mut HessenbergWork) -> f64 {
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
    z_re.copy_from_slice(&f.b);
    z_im.iter_mut().for_each(|x| *x = 0.0);
    // cur = column n−1 of M = jωI − H.
    let last = &f.h[(n - 1) * n..n * n];
    for ((r, i), &h) in cur_re.iter_mut().zip(cur_im.iter_mut()).zip(last) {
        *r = -h;
        *i = 0.0;
    }
    cur_im[n - 1] = w;
    let mut min_pivot = f64::INFINITY;
    for k in (1..n).rev() {
        let col = &f.h[(k - 1) * n..(k - 1) * n + k + 1];
        for ((r, i), &h) in nxt_re[..=k].iter_mut().zip(&mut nxt_im[..=k]).zip(col) {
            *r = -h;
            *i = 0.0;
        }
        nxt_im[k - 1] = w;
        let cur_k = cur_re[k] * cur_re[k] + cur_im[k] * cur_im[k];
        let nxt_k = nxt_re[k] * nxt_re[k] + nxt_im[k] * nxt_im[k];
        swapped[k] = nxt_k > cur_k;
        if swapped[k] {
            std::mem::swap(cur_re, nxt_re);
            std::mem::swap(cur_im, nxt_im);
        }
        let piv = c64::new(cur_re[k], cur_im[k]);
        min_pivot = min_pivot.min(piv.norm());
        let a = c64::new(nxt_re[k], nxt_im[k]) / piv;
        alpha[k] = a;
        // nxt −= α cur (rows 0..k): column k−1 loses its row-k entry.
        sub_scaled(
            &mut nxt_re[..k],
            &mut nxt_im[..k],
            a,
            &cur_re[..k],
            &cur_im[..k],
        );
        // U[:, k] = cur is final: back-substitute its row now.
        for j in 0..nu {
            let (zr, zi) = (&mut z_re[j * n..(j + 1) * n], &mut z_im[j * n..(j + 1) * n]);
            let zk = c64::new(zr[k], zi[k]) / piv;
            zr[k] = zk.re;
            zi[k] = zk.im;
            sub_scaled(&mut zr[..k], &mut zi[..k], zk, &cur_re[..k], &cur_im[..k]);
        }
        std::mem::swap(cur_re, nxt_re);
        std::mem::swap(cur_im, nxt_im);
    }
    let piv = c64::new(cur_re[0], cur_im[0]);
    min_pivot = min_pivot.min(piv.norm());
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
    min_pivot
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
