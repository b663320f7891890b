//! Modal frequency-response path: diagonalise `A = V Λ V⁻¹` once, then
//! `H(jω) = Σ_k R_k / (jω − λ_k) + D + jω E` with residues `R_k = (C v_k)(w_kᵀ B)`. Conjugate
//! pairs are summed in real arithmetic (half the work). The path choice lives in
//! `lti::fast_freqresp`; the reference LU path in `lti::freqresp`.

use faer::c64;

use crate::error::{Error, Result};
use crate::lti::eigen::Eigen;
use crate::lti::row_major;
use crate::lti::state_space::StateSpace;

/// A diagonalised system, ready to evaluate at any number of frequencies.
#[derive(Debug, Clone)]
pub struct ModalForm {
    /// Eigenvalues with `im > 0`, one per conjugate pair.
    pub pair_poles: Vec<c64>,
    /// Real eigenvalues.
    pub real_poles: Vec<f64>,
    /// κ₁(V) = ‖V‖₁‖V⁻¹‖₁ with unit-2-norm eigenvector columns (‖V⁻¹‖₁ estimated, Hager–Higham):
    /// how much the modal sum can amplify rounding in V and Λ.
    pub eigenvector_condition: f64,
    /// `max|AV − VΛ| / (max|A| · max|V|)`.
    pub eigen_residual: f64,
    n_out: usize,
    n_in: usize,
    /// Per pair p: `Q`, `P` so that its term is `(Q + jωP) / ((jω − λ)(jω − λ̄))`; per real
    /// pole r: its residue `R_r`. Each `m = outputs × inputs` long (row-major `[output][input]`)
    /// and every entry duplicated per (re, im) slot, as the kernel reads them.
    pair_q2: Vec<f64>,
    pair_p2: Vec<f64>,
    real_r2: Vec<f64>,
    d: Vec<f64>,
    e: Vec<f64>,
}

/// Eigenvalues whose imaginary part is below this (relative to `1 + |λ|`) are treated as real.
const REAL_TOL: f64 = 1e-12;

impl ModalForm {
    pub fn new(sys: &StateSpace) -> Result<ModalForm> {
        ModalForm::from_eigen(sys, &Eigen::new(&sys.a)?)
    }

    /// The modal form of `sys` from an eigendecomposition of `sys.a` already at hand.
    pub fn from_eigen(sys: &StateSpace, eig: &Eigen) -> Result<ModalForm> {
        let n = sys.n_states();
        let (ny, nu) = (sys.outputs.len(), sys.inputs.len());
        let lambda = &eig.lambda;
        let wb = eig.solve(&sys.b); // V⁻¹ B
        let cv = eig.times_v(&sys.c); // C V
        let eigenvector_condition = eig.condition;
        let eigen_residual = eig.residual;
        if !eigenvector_condition.is_finite() || !wb.norm_max().is_finite() {
            return Err(Error::Numerical(
                "the eigenvector basis is singular (a defective A)".into(),
            ));
        }

        let m = ny * nu;
        let residue = |k: usize, i: usize, j: usize| cv[(i, k)] * wb[(k, j)];
        let (mut pair_poles, mut real_poles) = (Vec::new(), Vec::new());
        let (mut pair_q, mut pair_p, mut real_r) = (Vec::new(), Vec::new(), Vec::new());
        for (k, &l) in lambda.iter().enumerate() {
            if l.im.abs() <= REAL_TOL * (1.0 + l.norm()) {
                real_poles.push(l.re);
                for i in 0..ny {
                    for j in 0..nu {
                        real_r.push(residue(k, i, j).re);
                    }
                }
            } else if l.im > 0.0 {
                // R/(s−λ) + R̄/(s−λ̄) = (2 Re R · s − 2 Re(R λ̄)) / ((s − λ)(s − λ̄)).
                pair_poles.push(l);
                for i in 0..ny {
                    for j in 0..nu {
                        let r = residue(k, i, j);
                        pair_p.push(2.0 * r.re);
                        pair_q.push(-2.0 * (r * l.conj()).re);
                    }
                }
            }
        }
        if 2 * pair_poles.len() + real_poles.len() != n {
            return Err(Error::Numerical(
                "eigenvalues of a real A did not come in conjugate pairs".into(),
            ));
        }
        debug_assert_eq!(pair_q.len(), pair_poles.len() * m);
        Ok(ModalForm {
            pair_poles,
            real_poles,
            eigenvector_condition,
            eigen_residual,
            n_out: ny,
            n_in: nu,
            pair_q2: pair_q.iter().flat_map(|&x| [x, x]).collect(),
            pair_p2: pair_p.iter().flat_map(|&x| [x, x]).collect(),
            real_r2: real_r.iter().flat_map(|&x| [x, x]).collect(),
            d: row_major(&sys.d),
            e: row_major(&sys.e),
        })
    }

    /// The smallest distance from `jω` to a pole, in rad/s.
    pub fn distance_to_poles(&self, w: f64) -> f64 {
        // Squared distances: `hypot` per pole and frequency would cost more than the response.
        let pairs = self
            .pair_poles
            .iter()
            .map(|p| p.re * p.re + (w - p.im) * (w - p.im));
        let reals = self.real_poles.iter().map(|&p| p * p + w * w);
        pairs.chain(reals).fold(f64::INFINITY, f64::min).sqrt()
    }

    /// Writes `H(jω)` for each `omega` (rad/s, at most [`MODAL_CHUNK`] of them) into `out`
    /// (`omega.len() × outputs × inputs`, row-major). `acc` is scratch of [`Self::scratch_len`].
    pub fn evaluate_into(&self, omega: &[f64], out: &mut [c64], acc: &mut [f64]) {
        assert!(omega.len() <= MODAL_CHUNK && acc.len() >= self.scratch_len());
        pulp::Arch::new().dispatch(ModalKernel {
            form: self,
            omega,
            out,
            acc,
        });
    }

    /// Scratch length for [`Self::evaluate_into`].
    pub fn scratch_len(&self) -> usize {
        2 * self.n_states() * MODAL_CHUNK
    }

    pub fn n_states(&self) -> usize {
        2 * self.pair_poles.len() + self.real_poles.len()
    }

    pub fn n_outputs(&self) -> usize {
        self.n_out
    }

    pub fn n_inputs(&self) -> usize {
        self.n_in
    }
}

/// Frequencies per kernel call: the accumulators (`2 m` rows of this length) stay in L1/L2.
pub const MODAL_CHUNK: usize = 256;

/// The modal sum over a chunk of frequencies, laid out `[channel][frequency]` so that the inner
/// loop is a streaming multiply-add over frequencies (what a GEMM would do, without the
/// packing); compiled once per SIMD level by `pulp`.
struct ModalKernel<'a> {
    form: &'a ModalForm,
    omega: &'a [f64],
    out: &'a mut [c64],
    acc: &'a mut [f64],
}

impl pulp::WithSimd for ModalKernel<'_> {
    type Output = ();

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) {
        let f = self.form;
        let m = f.n_out * f.n_in;
        let nf = self.omega.len();
        let w = self.omega;
        let np = f.pair_poles.len();
        let nr = f.real_poles.len();
        // g[p][t] = (a, b) with a + jb = 1 / ((jω − λ)(jω − λ̄)), computed vectorised over t.
        let (ga, rest) = self.acc.split_at_mut(np * nf);
        let (gb, rest) = rest.split_at_mut(np * nf);
        let (ra, rest) = rest.split_at_mut(nr * nf);
        let (rb, _) = rest.split_at_mut(nr * nf);
        for (p, l) in f.pair_poles.iter().enumerate() {
            let l2 = l.norm_sqr();
            let (a, b) = (&mut ga[p * nf..(p + 1) * nf], &mut gb[p * nf..(p + 1) * nf]);
            for ((a, b), &w) in a.iter_mut().zip(b.iter_mut()).zip(w) {
                let (dr, di) = (l2 - w * w, -2.0 * l.re * w);
                let inv = 1.0 / (dr * dr + di * di);
                *a = dr * inv;
                *b = -di * inv;
            }
        }
        for (r, &l) in f.real_poles.iter().enumerate() {
            // 1 / (jω − λ) = (−λ − jω) / (λ² + ω²).
            let (a, b) = (&mut ra[r * nf..(r + 1) * nf], &mut rb[r * nf..(r + 1) * nf]);
            for ((a, b), &w) in a.iter_mut().zip(b.iter_mut()).zip(w) {
                let s = 1.0 / (l * l + w * w);
                *a = -l * s;
                *b = -w * s;
            }
        }
        // Accumulate straight into the interleaved output, vectorised over channels: the term of
        // pair p is Q·g + P·(jω g), with Q, P stored duplicated per (re, im) slot.
        for (t, o) in self.out.chunks_exact_mut(m).enumerate().take(nf) {
            let o: &mut [f64] = bytemuck_c64(o);
            let wt = w[t];
            for ((o, &d), &e) in o.chunks_exact_mut(2).zip(&f.d).zip(&f.e) {
                o[0] = d;
                o[1] = wt * e;
            }
            for p in 0..np {
                let (a, b) = (ga[p * nf + t], gb[p * nf + t]);
                // [re, im] patterns repeated to a 4-wide lane, so the update is whole-register
                let g = [a, b, a, b];
                let h = [-wt * b, wt * a, -wt * b, wt * a];
                let q = &f.pair_q2[p * 2 * m..(p + 1) * 2 * m];
                let pp = &f.pair_p2[p * 2 * m..(p + 1) * 2 * m];
                let (oc, qc, pc) = (o.chunks_exact_mut(4), q.chunks_exact(4), pp.chunks_exact(4));
                let tail = 2 * m - 2 * m % 4;
                for ((o, q), pp) in oc.zip(qc).zip(pc) {
                    for l in 0..4 {
                        o[l] += q[l] * g[l] + pp[l] * h[l];
                    }
                }
                for l in tail..2 * m {
                    o[l] += q[l] * g[l % 2] + pp[l] * h[l % 2];
                }
            }
            for r in 0..nr {
                let g = [ra[r * nf + t], rb[r * nf + t]];
                let rr = &f.real_r2[r * 2 * m..(r + 1) * 2 * m];
                for (o, rr) in o.chunks_exact_mut(2).zip(rr.chunks_exact(2)) {
                    o[0] += rr[0] * g[0];
                    o[1] += rr[1] * g[1];
                }
            }
        }
    }
}

/// Views complex values as interleaved `[re, im]` pairs (`c64` is `#[repr(C)]`).
#[inline(always)]
fn bytemuck_c64(z: &mut [c64]) -> &mut [f64] {
    // SAFETY: num_complex::Complex<f64> is #[repr(C)] { re: f64, im: f64 }, so a slice of n
    // values is 2n contiguous, aligned f64s; the borrow is carried over unchanged.
    unsafe { std::slice::from_raw_parts_mut(z.as_mut_ptr().cast::<f64>(), 2 * z.len()) }
}
