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
    /// Forward error measured against the reference LU solve at probe frequencies (each
    /// oscillatory pole's damped frequency and 0 Hz): max over channels of
    /// `|H_modal − H_lu| / (|H_lu|max,channel + 1e-3·|H_lu|max,output)`. A residual and κ(V)
    /// bound the backward error; this sees the forward error directly.
    pub probe_error: f64,
    n_out: usize,
    n_in: usize,
    /// Per pair p: `Q`, `P` so that its term is `(Q + jωP) / ((jω − λ)(jω − λ̄))`; per real
    /// pole r: its residue `R_r`. Rows of `m = outputs × inputs` (row-major `[output][input]`)
    /// with every entry duplicated per (re, im) slot, as the kernel reads them, each padded
    /// with zeros to `stride` (a whole number of SIMD lanes).
    pair_q2: Vec<f64>,
    pair_p2: Vec<f64>,
    real_r2: Vec<f64>,
    /// `[D, 0]` and `[0, E]` per channel, padded likewise: the row starts as `D + jωE`.
    d2: Vec<f64>,
    e2: Vec<f64>,
    stride: usize,
}

/// Eigenvalues whose imaginary part is below this (relative to `1 + |λ|`) are treated as real.
const REAL_TOL: f64 = 1e-12;

impl ModalForm {
    /// The modal form from a fresh eigen-decomposition of A (refused when it cannot vouch for
    /// itself: κ(V), residual).
    pub fn new(sys: &StateSpace) -> Result<ModalForm> {
        ModalForm::from_eigen(sys, &Eigen::of_system(sys)?)
    }

    /// The modal form of `sys` from an eigendecomposition of `sys.a` already at hand, refused
    /// (an error naming the evidence) unless the decomposition is sound — κ₁(V) ≤ 1e6, residual
    /// ≤ 1e-12 — and the modal sum agrees with the LU reference at the probe frequencies to
    /// [`MODAL_PROBE_LIMIT`]. Callers fall back to the Hessenberg path.
    pub fn from_eigen(sys: &StateSpace, eig: &Eigen) -> Result<ModalForm> {
        if !eig.is_well_conditioned() {
            return Err(Error::Numerical(format!(
                "the modal path is not accurate here: eigenvector condition {:.1e} (limit {:.0e}), eigen residual {:.1e} (limit {:.0e}); use the hessenberg or lu path",
                eig.condition,
                crate::lti::eigen::MODAL_CONDITION_LIMIT,
                eig.residual,
                crate::lti::eigen::MODAL_RESIDUAL_LIMIT
            )));
        }
        let form = ModalForm::unchecked(sys, eig)?;
        if form.probe_error.is_nan() || form.probe_error > MODAL_PROBE_LIMIT {
            return Err(Error::Numerical(format!(
                "the modal path is not accurate here: it differs from the LU reference by {:.1e} (relative) at a probe frequency, limit {MODAL_PROBE_LIMIT:.0e}; use the hessenberg or lu path",
                form.probe_error
            )));
        }
        Ok(form)
    }

    /// The modal form without the accuracy gate (the tests measure what the gate prevents).
    pub(crate) fn unchecked(sys: &StateSpace, eig: &Eigen) -> Result<ModalForm> {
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
        let stride = (2 * m).div_ceil(PAD).max(1) * PAD;
        let mut form = ModalForm {
            pair_poles,
            real_poles,
            eigenvector_condition,
            eigen_residual,
            probe_error: f64::INFINITY,
            n_out: ny,
            n_in: nu,
            pair_q2: padded_rows(&pair_q, m, stride, |x| [x, x]),
            pair_p2: padded_rows(&pair_p, m, stride, |x| [x, x]),
            real_r2: padded_rows(&real_r, m, stride, |x| [x, x]),
            d2: padded_rows(&row_major(&sys.d), m, stride, |x| [x, 0.0]),
            e2: padded_rows(&row_major(&sys.e), m, stride, |x| [0.0, x]),
            stride,
        };
        form.probe_error = form.measure_probe_error(sys);
        Ok(form)
    }

    /// Probe frequencies (rad/s): 0 and the damped frequency of each oscillatory pole, the
    /// least damped first, at most [`MAX_PROBES`]; a probe that would sit on a pole (an
    /// undamped mode) is moved off it by 1e-3 of its frequency.
    fn probe_omegas(&self) -> Vec<f64> {
        let mut pairs: Vec<c64> = self.pair_poles.clone();
        pairs.sort_by(|a, b| (a.re.abs() / a.norm()).total_cmp(&(b.re.abs() / b.norm())));
        let mut w: Vec<f64> = vec![0.0];
        w.extend(pairs.iter().take(MAX_PROBES - 1).map(|p| p.im));
        w.into_iter()
            .map(|w| {
                let d = self.distance_to_poles(w);
                if d <= 1e-6 * (1.0 + w.abs()) {
                    w + 1e-3 * (1.0 + w.abs())
                } else {
                    w
                }
            })
            .collect()
    }

    /// The forward error of the modal sum against the LU reference at the probe frequencies.
    fn measure_probe_error(&self, sys: &StateSpace) -> f64 {
        let omegas = self.probe_omegas();
        let (ny, nu) = (self.n_out, self.n_in);
        let m = ny * nu;
        let mut modal = vec![c64::new(0.0, 0.0); omegas.len() * m];
        let mut acc = vec![0.0; 2 * self.n_states() * omegas.len()];
        if !self.evaluate_into(&omegas, &mut modal, &mut acc) {
            return f64::INFINITY;
        }
        let mut reference = Vec::with_capacity(omegas.len() * m);
        for &w in &omegas {
            match reference_response(sys, w) {
                Some(h) => reference.extend(h),
                None => return f64::INFINITY,
            }
        }
        let mut worst: f64 = 0.0;
        for i in 0..ny {
            let at = |k: usize, j: usize| (k * ny + i) * nu + j;
            let row_scale = (0..omegas.len())
                .flat_map(|k| (0..nu).map(move |j| at(k, j)))
                .map(|x| reference[x].norm())
                .fold(0.0, f64::max);
            for j in 0..nu {
                let scale = (0..omegas.len())
                    .map(|k| reference[at(k, j)].norm())
                    .fold(0.0, f64::max)
                    + 1e-3 * row_scale;
                for k in 0..omegas.len() {
                    let e = (modal[at(k, j)] - reference[at(k, j)]).norm();
                    if e > 0.0 {
                        worst = worst.max(e / scale.max(f64::MIN_POSITIVE));
                    }
                }
            }
        }
        worst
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
    /// Returns `false` if any value written is not finite.
    pub fn evaluate_into(&self, omega: &[f64], out: &mut [c64], acc: &mut [f64]) -> bool {
        assert!(omega.len() <= MODAL_CHUNK && acc.len() >= 2 * self.n_states() * omega.len());
        assert_eq!(
            out.len(),
            omega.len() * self.n_out * self.n_in,
            "output chunk size"
        );
        pulp::Arch::new().dispatch(ModalKernel {
            form: self,
            omega,
            out,
            acc,
        })
    }

    /// Scratch length for [`Self::evaluate_into`].
    pub fn scratch_len(&self) -> usize {
        2 * self.n_states() * MODAL_CHUNK
    }

    /// How many states (modes).
    pub fn n_states(&self) -> usize {
        2 * self.pair_poles.len() + self.real_poles.len()
    }

    /// How many outputs.
    pub fn n_outputs(&self) -> usize {
        self.n_out
    }

    /// How many inputs.
    pub fn n_inputs(&self) -> usize {
        self.n_in
    }
}

/// H(jω) row-major by Gaussian elimination with partial pivoting on (jωI − A) X = B: the
/// reference LU route, written out for the small systems a sweep probes per design (faer's LU
/// and its allocations cost more than the 8 × 8 solve). `None` if singular or not finite.
fn reference_response(sys: &StateSpace, w: f64) -> Option<Vec<c64>> {
    let n = sys.n_states();
    let (ny, nu) = (sys.outputs.len(), sys.inputs.len());
    if n > 32 {
        let h = crate::lti::freqresp::evaluate_at(sys, c64::new(0.0, w)).ok()?;
        let mut out = Vec::with_capacity(ny * nu);
        for i in 0..ny {
            for j in 0..nu {
                out.push(h[(i, j)]);
            }
        }
        return Some(out);
    }
    let cols = n + nu;
    let mut z = vec![c64::new(0.0, 0.0); n * cols];
    for i in 0..n {
        for j in 0..n {
            z[i * cols + j] = c64::new(-sys.a[(i, j)], if i == j { w } else { 0.0 });
        }
        for j in 0..nu {
            z[i * cols + n + j] = c64::new(sys.b[(i, j)], 0.0);
        }
    }
    for k in 0..n {
        let p = (k..n).max_by(|&x, &y| {
            z[x * cols + k]
                .norm_sqr()
                .total_cmp(&z[y * cols + k].norm_sqr())
        })?;
        if z[p * cols + k].norm_sqr() == 0.0 {
            return None;
        }
        if p != k {
            for j in 0..cols {
                z.swap(k * cols + j, p * cols + j);
            }
        }
        let inv = z[k * cols + k].inv();
        for i in k + 1..n {
            let f = z[i * cols + k] * inv;
            if f.norm_sqr() != 0.0 {
                for j in k..cols {
                    let v = z[k * cols + j];
                    z[i * cols + j] -= f * v;
                }
            }
        }
    }
    let mut x = vec![c64::new(0.0, 0.0); n * nu];
    for j in 0..nu {
        for i in (0..n).rev() {
            let mut v = z[i * cols + n + j];
            for k in i + 1..n {
                v -= z[i * cols + k] * x[k * nu + j];
            }
            x[i * nu + j] = v / z[i * cols + i];
        }
    }
    let s = c64::new(0.0, w);
    let mut h = Vec::with_capacity(ny * nu);
    for i in 0..ny {
        for j in 0..nu {
            let cx: c64 = (0..n).map(|k| x[k * nu + j] * sys.c[(i, k)]).sum();
            let v = cx + sys.d[(i, j)] + s * sys.e[(i, j)];
            if !(v.re.is_finite() && v.im.is_finite()) {
                return None;
            }
            h.push(v);
        }
    }
    Some(h)
}

/// The modal path is used only where it agrees with the LU reference at the probes to this
/// (relative to the channel's largest probe value plus 1e-3 of its output's): modal rounding
/// is ≈ κ(V)·ε ≤ 1e-10 when the decomposition is sound, and a broken one (repeated
/// eigenvalues with wrong vectors) was off by 1e-2.
pub const MODAL_PROBE_LIMIT: f64 = 1e-9;

/// At most this many probe frequencies.
const MAX_PROBES: usize = 12;

/// Frequencies per kernel call: the per-pole factors (two rows of this length each) stay in L1/L2.
pub const MODAL_CHUNK: usize = 256;

/// Row padding in doubles: a whole number of SIMD vectors at every width `pulp` picks (8, 4, 2
/// or 1 doubles).
const PAD: usize = 8;

/// SIMD vectors of the output row held in registers at once (AVX-512: 8 × 8 doubles, i.e. 32
/// complex channels).
const MAX_VECTORS: usize = 8;

/// The modal sum over a chunk of frequencies. Per frequency, the output row (interleaved
/// `[re, im]` per channel) is accumulated in registers over all poles, one FMA per vector and
/// residue row, and stored once; the residue rows are read from L1.
struct ModalKernel<'a> {
    form: &'a ModalForm,
    omega: &'a [f64],
    out: &'a mut [c64],
    acc: &'a mut [f64],
}

impl pulp::WithSimd for ModalKernel<'_> {
    /// `false` if any value written is not finite.
    type Output = bool;

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, simd: S) -> bool {
        let f = self.form;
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
        let factors = Factors { w, ga, gb, ra, rb };
        let out: &mut [f64] = bytemuck_c64(self.out);
        if std::mem::size_of::<S::c64s>() != std::mem::size_of::<S::f64s>() {
            return scalar_kernel(f, &factors, out);
        }
        let width = std::mem::size_of::<S::f64s>() / std::mem::size_of::<f64>();
        let vectors = f.stride / width;
        let mut finite = true;
        let mut first = 0;
        while first < vectors {
            let k = (vectors - first).min(MAX_VECTORS);
            let col = first * width;
            finite &= match k {
                1 => vectors_kernel::<S, 1>(simd, f, &factors, out, col),
                2 => vectors_kernel::<S, 2>(simd, f, &factors, out, col),
                3 => vectors_kernel::<S, 3>(simd, f, &factors, out, col),
                4 => vectors_kernel::<S, 4>(simd, f, &factors, out, col),
                5 => vectors_kernel::<S, 5>(simd, f, &factors, out, col),
                6 => vectors_kernel::<S, 6>(simd, f, &factors, out, col),
                7 => vectors_kernel::<S, 7>(simd, f, &factors, out, col),
                _ => vectors_kernel::<S, 8>(simd, f, &factors, out, col),
            };
            first += k;
        }
        finite
    }
}

/// Per-frequency pole factors of one chunk, `[pole][frequency]`.
struct Factors<'a> {
    w: &'a [f64],
    ga: &'a [f64],
    gb: &'a [f64],
    ra: &'a [f64],
    rb: &'a [f64],
}

/// `K` SIMD vectors of one row.
type Vectors<S, const K: usize> = [<S as pulp::Simd>::f64s; K];

/// `K` SIMD vectors of output columns from double `col` on (clipped to the `2m` real ones), for
/// every frequency in the chunk. Returns `false` if any value is not finite.
#[inline(always)]
fn vectors_kernel<S: pulp::Simd, const K: usize>(
    simd: S,
    f: &ModalForm,
    x: &Factors,
    out: &mut [f64],
    col: usize,
) -> bool {
    let width = 2 * f.n_out * f.n_in;
    let lane = std::mem::size_of::<S::f64s>() / std::mem::size_of::<f64>();
    let s = f.stride;
    let nf = x.w.len();
    let (np, nr) = (f.pair_poles.len(), f.real_poles.len());
    let vectors = |v: &[f64]| -> [S::f64s; K] {
        let (head, _) = S::as_simd_f64s(&v[col..col + K * lane]);
        std::array::from_fn(|i| head[i])
    };
    let (d, e) = (vectors(&f.d2), vectors(&f.e2));
    let pairs: Vec<(Vectors<S, K>, Vectors<S, K>)> = (0..np)
        .map(|p| (vectors(&f.pair_q2[p * s..]), vectors(&f.pair_p2[p * s..])))
        .collect();
    let reals: Vec<[S::f64s; K]> = (0..nr).map(|r| vectors(&f.real_r2[r * s..])).collect();
    let splat = |a: f64, b: f64| -> S::f64s {
        let z = simd.splat_c64s(c64::new(a, b));
        // SAFETY: the caller checked that `S::c64s` and `S::f64s` have the same size; both are
        // plain registers of doubles.
        unsafe { std::mem::transmute_copy(&z) }
    };
    // x − x is 0 for every finite x and NaN otherwise; summed, it flags the chunk at once.
    let mut check = simd.splat_f64s(0.0);
    for t in 0..nf {
        let wt = x.w[t];
        let ws = simd.splat_f64s(wt);
        let mut acc: [S::f64s; K] = std::array::from_fn(|i| simd.mul_add_f64s(e[i], ws, d[i]));
        for (p, (q, pp)) in pairs.iter().enumerate() {
            let (a, b) = (x.ga[p * nf + t], x.gb[p * nf + t]);
            // The pair's term is Q·g + P·(jω g), in (re, im) slots.
            let (g, h) = (splat(a, b), splat(-wt * b, wt * a));
            for i in 0..K {
                acc[i] = simd.mul_add_f64s(q[i], g, simd.mul_add_f64s(pp[i], h, acc[i]));
            }
        }
        for (r, rr) in reals.iter().enumerate() {
            let g = splat(x.ra[r * nf + t], x.rb[r * nf + t]);
            for i in 0..K {
                acc[i] = simd.mul_add_f64s(rr[i], g, acc[i]);
            }
        }
        let row = &mut out[t * width..(t + 1) * width];
        for (i, v) in acc.iter().enumerate() {
            check = simd.add_f64s(check, simd.sub_f64s(*v, *v));
            let lo = (col + i * lane).min(width);
            let hi = (col + (i + 1) * lane).min(width);
            simd.partial_store_f64s(&mut row[lo..hi], *v);
        }
    }
    simd.reduce_sum_f64s(check) == 0.0
}

/// The same sum one double at a time, for machines without SIMD registers of two or more doubles.
fn scalar_kernel(f: &ModalForm, x: &Factors, out: &mut [f64]) -> bool {
    let width = 2 * f.n_out * f.n_in;
    let nf = x.w.len();
    for (t, row) in out.chunks_exact_mut(width).enumerate().take(nf) {
        let wt = x.w[t];
        for (j, o) in row.iter_mut().enumerate() {
            *o = f.d2[j] + wt * f.e2[j];
            for p in 0..f.pair_poles.len() {
                let (a, b) = (x.ga[p * nf + t], x.gb[p * nf + t]);
                let (g, h) = if j % 2 == 0 {
                    (a, -wt * b)
                } else {
                    (b, wt * a)
                };
                *o += f.pair_q2[p * f.stride + j] * g + f.pair_p2[p * f.stride + j] * h;
            }
            for r in 0..f.real_poles.len() {
                let g = if j % 2 == 0 {
                    x.ra[r * nf + t]
                } else {
                    x.rb[r * nf + t]
                };
                *o += f.real_r2[r * f.stride + j] * g;
            }
        }
    }
    out.iter().all(|v| v.is_finite())
}

/// Rows of `m` values, each entry expanded to its (re, im) slots and the row zero-padded to
/// `stride` doubles.
fn padded_rows(
    values: &[f64],
    m: usize,
    stride: usize,
    slots: impl Fn(f64) -> [f64; 2],
) -> Vec<f64> {
    let mut rows = Vec::with_capacity(values.len() / m.max(1) * stride);
    for row in values.chunks(m.max(1)) {
        rows.extend(row.iter().flat_map(|&x| slots(x)));
        rows.resize(rows.len() + stride - 2 * row.len(), 0.0);
    }
    rows
}

/// Views complex values as interleaved `[re, im]` pairs (`c64` is `#[repr(C)]`).
#[inline(always)]
fn bytemuck_c64(z: &mut [c64]) -> &mut [f64] {
    // SAFETY: num_complex::Complex<f64> is #[repr(C)] { re: f64, im: f64 }, so a slice of n
    // values is 2n contiguous, aligned f64s; the borrow is carried over unchanged.
    unsafe { std::slice::from_raw_parts_mut(z.as_mut_ptr().cast::<f64>(), 2 * z.len()) }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lti::freqresp::freqresp;
    use crate::lti::random_system::random_stable;

    /// Every kernel this machine can run (scalar, AVX2, AVX-512) against the reference LU path, on
    /// a system with a real pole and 39 channels (several register groups and a partial vector)
    /// and on the full half car (60 channels, D and E terms). Tolerance 1e-11 of the largest
    /// value: both are backward stable here (κ(V) is small) and differ by rounding only.
    #[test]
    fn every_simd_level_matches_the_reference() {
        let systems = [
            random_stable(9, 3, 13, 7),
            crate::model::Model::zhang2016()
                .state_space(Some("coupled"))
                .unwrap(),
        ];
        let freq_hz: Vec<f64> = (0..MODAL_CHUNK).map(|k| 0.013 + 0.08 * k as f64).collect();
        let omega: Vec<f64> = freq_hz.iter().map(|f| std::f64::consts::TAU * f).collect();
        for sys in &systems {
            let form = ModalForm::new(sys).unwrap();
            let reference = freqresp(sys, &freq_hz).unwrap();
            let scale = reference
                .values()
                .iter()
                .map(|z| z.norm())
                .fold(0.0, f64::max);
            let m = sys.outputs.len() * sys.inputs.len();
            let mut levels: Vec<(&str, Vec<c64>)> = Vec::new();
            let mut run = |name, kernel: &dyn Fn(ModalKernel) -> bool| {
                let mut out = vec![c64::new(f64::NAN, f64::NAN); freq_hz.len() * m];
                let mut acc = vec![0.0; form.scratch_len()];
                let finite = kernel(ModalKernel {
                    form: &form,
                    omega: &omega,
                    out: &mut out,
                    acc: &mut acc,
                });
                assert!(finite, "{name}: reported a non-finite value");
                levels.push((name, out));
            };
            use pulp::WithSimd;
            run("scalar", &|k| k.with_simd(pulp::Scalar::new()));
            #[cfg(target_arch = "x86_64")]
            {
                if let Some(simd) = pulp::x86::V3::try_new() {
                    run("avx2", &|k| k.with_simd(simd));
                }
                if let Some(simd) = pulp::x86::V4::try_new() {
                    run("avx512", &|k| k.with_simd(simd));
                }
            }
            for (name, out) in &levels {
                let worst = out
                    .iter()
                    .zip(reference.values())
                    .map(|(a, b)| (a - b).norm())
                    .fold(0.0, f64::max);
                assert!(
                    worst <= 1e-11 * scale,
                    "{name}: {worst:e} vs scale {scale:e}"
                );
            }
        }
    }

    /// A non-finite value anywhere in the chunk is reported.
    #[test]
    fn a_non_finite_residue_is_flagged() {
        let sys = random_stable(6, 2, 3, 3);
        let mut form = ModalForm::new(&sys).unwrap();
        form.pair_q2[5] = f64::INFINITY;
        let omega = [1.0, 2.0, 3.0];
        let mut out = vec![c64::new(0.0, 0.0); omega.len() * 6];
        let mut acc = vec![0.0; form.scratch_len()];
        assert!(!form.evaluate_into(&omega, &mut out, &mut acc));
    }

    /// A decomposition that is well conditioned but wrong (an eigenvalue moved by 1e-6) must not
    /// reach the modal path: the probes against LU refuse it.
    #[test]
    fn a_wrong_but_well_conditioned_decomposition_is_refused() {
        let sys = crate::Model::zhang2016()
            .state_space(Some("coupled"))
            .unwrap();
        let mut eig = crate::lti::eigen::Eigen::new(sys.a()).unwrap();
        let good = ModalForm::from_eigen(&sys, &eig).unwrap();
        assert!(good.probe_error < 1e-11, "sound: {:e}", good.probe_error);
        for l in eig.lambda.iter_mut() {
            *l *= 1.0 + 1e-6;
        }
        assert!(
            eig.is_well_conditioned(),
            "κ and the stale residual look clean"
        );
        let bad = ModalForm::unchecked(&sys, &eig).unwrap();
        assert!(
            bad.probe_error > 1e-7,
            "the probes see it: {:e}",
            bad.probe_error
        );
        let e = ModalForm::from_eigen(&sys, &eig).unwrap_err();
        assert!(e.to_string().contains("LU reference"), "{e}");
    }
}
