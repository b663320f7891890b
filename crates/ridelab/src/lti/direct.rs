//! The direct second-order route: `H(jω)` of a mechanical system from
//! `(K − ω²M + jωC) Q = (K_i + jωC_i) U`, `y = (C_q + jωC_v − ω²C_a) Q + (D_u + jωE_u) U`,
//! one complex LU of the DOF-sized dynamic stiffness per frequency. It never forms `M⁻¹` and
//! never cancels a feedthrough against a state-space term, so an acceleration's response at
//! 1e-5 Hz is −ω² times a displacement (≈ 1e-20), not the 1e-10 rounding floor of
//! `C (jωI − A)⁻¹ B + D`. `StateSpace::from_mechanical` attaches this form to the state space it
//! realises; `lti::freqresp` evaluates by it wherever it is attached. The state-space paths
//! (`lti::freqresp`'s LU, `lti::modal`, `lti::hessenberg`) serve systems without one.

use faer::prelude::*;
use faer::{c64, Mat};

use crate::error::{Error, Result};
use crate::second_order::MechanicalSystem;

/// A mechanical system's matrices and output rows, as the direct solve needs them.
#[derive(Debug, Clone)]
pub(crate) struct SecondOrderForm {
    m: Mat<f64>,
    c: Mat<f64>,
    k: Mat<f64>,
    ki: Mat<f64>,
    ci: Mat<f64>,
    cq: Mat<f64>,
    cv: Mat<f64>,
    ca: Mat<f64>,
    du: Mat<f64>,
    eu: Mat<f64>,
}

impl SecondOrderForm {
    /// The form of a validated mechanical system (rows in its output order, columns in its
    /// input order).
    pub(crate) fn new(sys: &MechanicalSystem) -> SecondOrderForm {
        let (n, p, ny) = (sys.n_dofs(), sys.n_inputs(), sys.outputs.len());
        let rows = |f: &dyn Fn(usize, usize) -> f64, cols: usize| Mat::from_fn(ny, cols, f);
        let o = &sys.outputs;
        SecondOrderForm {
            m: sys.mass.clone(),
            c: sys.damping.clone(),
            k: sys.stiffness.clone(),
            ki: sys.input_stiffness.clone(),
            ci: sys.input_damping.clone(),
            cq: rows(&|i, j| o[i].disp[j], n),
            cv: rows(&|i, j| o[i].vel[j], n),
            ca: rows(&|i, j| o[i].accel[j], n),
            du: rows(&|i, j| o[i].input[j], p),
            eu: rows(&|i, j| o[i].input_rate[j], p),
        }
    }

    /// The same form restricted to inputs `iu` and outputs `iy` (indices, in that order).
    pub(crate) fn select(&self, iu: &[usize], iy: &[usize]) -> SecondOrderForm {
        let cols = |m: &Mat<f64>| Mat::from_fn(m.nrows(), iu.len(), |i, j| m[(i, iu[j])]);
        let rows = |m: &Mat<f64>| Mat::from_fn(iy.len(), m.ncols(), |i, j| m[(iy[i], j)]);
        let both = |m: &Mat<f64>| Mat::from_fn(iy.len(), iu.len(), |i, j| m[(iy[i], iu[j])]);
        SecondOrderForm {
            m: self.m.clone(),
            c: self.c.clone(),
            k: self.k.clone(),
            ki: cols(&self.ki),
            ci: cols(&self.ci),
            cq: rows(&self.cq),
            cv: rows(&self.cv),
            ca: rows(&self.ca),
            du: both(&self.du),
            eu: both(&self.eu),
        }
    }

    /// The form of the loop `u_a = gain · y_s` closed around it (actuator inputs `ia`, sensor
    /// outputs `is`), the actuator inputs removed, as `lti::feedback::close_static_loop` closes
    /// the state space: with P = K_i,a G and Q = D_a G, M − P C_a,s, C − P C_v,s, K − P C_q,s,
    /// K_i + P D_s, C_i + P E_s, and every output row plus Q times the sensors'. `None` where
    /// the loop is not mechanical in this sense (an actuator with a rate term, a sensor that
    /// reads an actuator directly): the state space then serves alone.
    pub(crate) fn close_static_loop(
        &self,
        ia: &[usize],
        is: &[usize],
        iu: &[usize],
        gain: &Mat<f64>,
    ) -> Option<SecondOrderForm> {
        let direct_loop = is.iter().any(|&s| {
            ia.iter()
                .any(|&a| self.du[(s, a)] != 0.0 || self.eu[(s, a)] != 0.0)
        });
        let rate_actuator = ia.iter().any(|&a| {
            (0..self.n_dofs()).any(|i| self.ci[(i, a)] != 0.0)
                || (0..self.n_outputs()).any(|i| self.eu[(i, a)] != 0.0)
        });
        if direct_loop || rate_actuator {
            return None;
        }
        let (n, ny) = (self.n_dofs(), self.n_outputs());
        let ki_a = Mat::from_fn(n, ia.len(), |i, j| self.ki[(i, ia[j])]);
        let du_a = Mat::from_fn(ny, ia.len(), |i, j| self.du[(i, ia[j])]);
        let p = &ki_a * gain; // n × sensors
        let q = &du_a * gain; // outputs × sensors
        let sensor = |m: &Mat<f64>| Mat::from_fn(is.len(), m.ncols(), |i, j| m[(is[i], j)]);
        let road = |m: &Mat<f64>| Mat::from_fn(m.nrows(), iu.len(), |i, j| m[(i, iu[j])]);
        let (cq_s, cv_s, ca_s) = (sensor(&self.cq), sensor(&self.cv), sensor(&self.ca));
        let (du_s, eu_s) = (road(&sensor(&self.du)), road(&sensor(&self.eu)));
        Some(SecondOrderForm {
            m: &self.m - &p * &ca_s,
            c: &self.c - &p * &cv_s,
            k: &self.k - &p * &cq_s,
            ki: road(&self.ki) + &p * &du_s,
            ci: road(&self.ci) + &p * &eu_s,
            cq: &self.cq + &q * &cq_s,
            cv: &self.cv + &q * &cv_s,
            ca: &self.ca + &q * &ca_s,
            du: road(&self.du) + &q * &du_s,
            eu: road(&self.eu) + &q * &eu_s,
        })
    }

    pub(crate) fn n_dofs(&self) -> usize {
        self.m.nrows()
    }

    pub(crate) fn n_inputs(&self) -> usize {
        self.ki.ncols()
    }

    pub(crate) fn n_outputs(&self) -> usize {
        self.cq.nrows()
    }

    /// A solver with its buffers, for many frequencies.
    pub(crate) fn solver(&self) -> DirectSolver<'_> {
        let (n, p, ny) = (self.n_dofs(), self.n_inputs(), self.n_outputs());
        DirectSolver {
            form: self,
            extended: true,
            z: Mat::zeros(n, n),
            r: Mat::zeros(n, p),
            y: Mat::zeros(ny, n),
            h: Mat::zeros(ny, p),
            terms: Mat::zeros(ny, p),
            scale: vec![1.0; n],
            q_abs: Mat::zeros(n, p),
            last_step: Mat::zeros(n, p),
            lu: None,
        }
    }
}

/// Reused buffers of the direct solve.
pub(crate) struct DirectSolver<'a> {
    form: &'a SecondOrderForm,
    /// Refine with residuals and output sums in double-double arithmetic (the reference); off
    /// for a quadrature's integrand, where a cancelled channel's rounding is integrated over.
    pub(crate) extended: bool,
    z: Mat<c64>,
    r: Mat<c64>,
    y: Mat<c64>,
    h: Mat<c64>,
    terms: Mat<f64>,
    scale: Vec<f64>,
    /// |Q| of the last solve, and |δQ| of its last refinement step (what it may still be off)
    q_abs: Mat<f64>,
    last_step: Mat<f64>,
    /// the last solve's factors of the equilibrated dynamic stiffness, for the adjoint
    lu: Option<faer::linalg::solvers::PartialPivLu<c64>>,
}

impl DirectSolver<'_> {
    /// Appends H(j2πf) (row-major `[output][input]`) to `values`; returns the relative residual
    /// ‖Z Q − R‖ / (‖Z‖ ‖Q‖ + ‖R‖) (max-norms) after one step of iterative refinement.
    ///
    /// The dynamic stiffness is equilibrated symmetrically by d_i = (K_ii + ω²M_ii + ω|C_ii|)^-½
    /// first (a rotation in rad beside a wheel in m, a 1e12 N/m contact beside a 1e4 N/m
    /// spring), so that partial pivoting sees comparable entries; the scaling changes no
    /// exact zero (a decoupled channel stays 0: the factors keep the blocks apart).
    pub(crate) fn evaluate(&mut self, freq_hz: f64, values: &mut Vec<c64>) -> Result<f64> {
        let s = c64::new(0.0, std::f64::consts::TAU * freq_hz);
        let residual = self.solve_at(s)?;
        let (ny, p) = (self.form.n_outputs(), self.form.n_inputs());
        for i in 0..ny {
            for j in 0..p {
                let v = self.h[(i, j)];
                if !(v.re.is_finite() && v.im.is_finite()) {
                    return Err(Error::Numerical(format!(
                        "non-finite response at {freq_hz} Hz (output {i}, input {j}) of the \
                         second-order solve"
                    )));
                }
                values.push(v);
            }
        }
        Ok(residual)
    }

    /// H(s) at a complex point into `self.h`, and `self.terms`: Σ_k |Y_ik||Q_kj| + |D_ij| +
    /// |s E_ij|, the size of what each entry is made of (an exact zero is far below it).
    /// Returns the relative residual of the refined solve.
    pub(crate) fn solve_at(&mut self, s: c64) -> Result<f64> {
        let f = self.form;
        let (n, p, ny) = (f.n_dofs(), f.n_inputs(), f.n_outputs());
        let s2 = s * s;
        let (sa, s2a) = (s.norm(), s2.norm());
        for i in 0..n {
            let d = f.k[(i, i)].abs() + s2a * f.m[(i, i)].abs() + sa * f.c[(i, i)].abs();
            self.scale[i] = if d > 0.0 && d.is_finite() {
                1.0 / d.sqrt()
            } else {
                1.0
            };
        }
        for j in 0..n {
            for i in 0..n {
                self.z[(i, j)] = s2 * f.m[(i, j)] + s * f.c[(i, j)] + f.k[(i, j)];
            }
        }
        for j in 0..p {
            for i in 0..n {
                self.r[(i, j)] = s * f.ci[(i, j)] + f.ki[(i, j)];
            }
        }
        let sc = &self.scale;
        let zs = Mat::<c64>::from_fn(n, n, |i, j| self.z[(i, j)] * (sc[i] * sc[j]));
        let lu = zs.partial_piv_lu();
        let rs = Mat::<c64>::from_fn(n, p, |i, j| self.r[(i, j)] * sc[i]);
        let ys = lu.solve(&rs);
        let mut q = Mat::<c64>::from_fn(n, p, |i, j| ys[(i, j)] * sc[i]);
        // Q = q + q_lo: refined against residuals in the original rows, solved in the scaled
        // ones. In double-double the residual is exact enough for Q to come out right to its
        // last bit in every component whatever the cancellation (a 1e8 N/m mount's deflection
        // is the difference of two nearly equal displacements), as long as κ ε ≪ 1.
        let mut q_lo = Mat::<c64>::zeros(n, p);
        self.last_step.fill(0.0);
        // each step gains about -log10(κ ε) digits: up to six, until the correction is below
        // the last bit of Q (one in double arithmetic, which cannot gain more)
        for _ in 0..if self.extended { 6 } else { 1 } {
            let res = if self.extended {
                dd::residual(f, s, &q, &q_lo)
            } else {
                &self.r - &self.z * &q
            };
            let rs = Mat::<c64>::from_fn(n, p, |i, j| res[(i, j)] * sc[i]);
            let dy = lu.solve(&rs);
            let mut step: f64 = 0.0;
            for j in 0..p {
                for i in 0..n {
                    let d = dy[(i, j)] * sc[i];
                    step = step.max(d.norm());
                    self.last_step[(i, j)] = d.norm();
                    if self.extended {
                        q_lo[(i, j)] += d;
                    } else {
                        q[(i, j)] += d;
                    }
                }
            }
            if step <= 1e-17 * q.norm_max() {
                break;
            }
        }
        let q_all = &q + &q_lo;
        self.q_abs = Mat::from_fn(n, p, |i, j| q_all[(i, j)].norm());
        self.lu = Some(lu);
        let res = (&self.r - &self.z * &q_all).norm_max();
        let denom =
            (self.z.norm_max() * q_all.norm_max() + self.r.norm_max()).max(f64::MIN_POSITIVE);
        for j in 0..n {
            for i in 0..ny {
                self.y[(i, j)] = s2 * f.ca[(i, j)] + s * f.cv[(i, j)] + f.cq[(i, j)];
            }
        }
        if self.extended {
            self.h = dd::outputs(f, s, &self.y, &q, &q_lo);
        } else {
            self.h = &self.y * &q;
            for i in 0..ny {
                for j in 0..p {
                    self.h[(i, j)] += s * f.eu[(i, j)] + f.du[(i, j)];
                }
            }
        }
        for i in 0..ny {
            for j in 0..p {
                self.terms[(i, j)] = (0..n)
                    .map(|k| self.y[(i, k)].norm() * q_all[(k, j)].norm())
                    .sum::<f64>()
                    + f.du[(i, j)].abs()
                    + sa * f.eu[(i, j)].abs();
            }
        }
        Ok(res / denom)
    }

    /// The last [`DirectSolver::solve_at`]'s H and term sizes.
    pub(crate) fn last(&self) -> (&Mat<c64>, &Mat<f64>) {
        (&self.h, &self.terms)
    }

    /// A bound on how far each entry of the last solve's H may be from the H of the model's
    /// exact data: the matrices' own rounding (a relative ε in every entry of M, C, K, K_i,
    /// C_i and of the output rows, which assembly leaves) carried to H through the adjoint,
    /// ε (|W| (|Z| |Q| + |R|) + |Y| |Q| + |D| + |sE|) with W = Y Z⁻¹, plus what the last
    /// refinement step says the solve itself may still be off. A value below it could as well
    /// be 0: a static response there is the data's rounding, not the vehicle's.
    pub(crate) fn rounding_floor(&self, s: c64) -> Mat<f64> {
        let f = self.form;
        let (n, p, ny) = (f.n_dofs(), f.n_inputs(), f.n_outputs());
        let Some(lu) = &self.lu else {
            return Mat::from_fn(ny, p, |_, _| f64::INFINITY);
        };
        let sc = &self.scale;
        // Wᵀ = S Z_sᵀ⁻¹ S Yᵀ for the equilibrated Z_s = S Z S
        let rhs = Mat::<c64>::from_fn(n, ny, |k, i| self.y[(i, k)] * sc[k]);
        let x = lu.solve_transpose(&rhs);
        let w_abs = Mat::<f64>::from_fn(ny, n, |i, k| (x[(k, i)] * sc[k]).norm());
        let s2 = s * s;
        let (sa, s2a) = (s.norm(), s2.norm());
        let z_abs = Mat::<f64>::from_fn(n, n, |i, k| {
            f.k[(i, k)].abs() + sa * f.c[(i, k)].abs() + s2a * f.m[(i, k)].abs()
        });
        let load = Mat::<f64>::from_fn(n, p, |k, j| {
            (0..n)
                .map(|l| z_abs[(k, l)] * self.q_abs[(l, j)])
                .sum::<f64>()
                + f.ki[(k, j)].abs()
                + sa * f.ci[(k, j)].abs()
        });
        Mat::from_fn(ny, p, |i, j| {
            let carried: f64 = (0..n).map(|k| w_abs[(i, k)] * load[(k, j)]).sum();
            let unsettled: f64 = (0..n)
                .map(|k| self.y[(i, k)].norm() * self.last_step[(k, j)])
                .sum();
            8.0 * f64::EPSILON * (carried + self.terms[(i, j)]) + 2.0 * unsettled
        })
    }
}

/// Double-double arithmetic (Dekker, Knuth: an unevaluated sum hi + lo of two doubles, about
/// 32 digits) for the direct solve's residuals and output sums.
mod dd {
    use super::SecondOrderForm;
    use faer::{c64, Mat};

    #[derive(Clone, Copy, Default)]
    struct Dd {
        hi: f64,
        lo: f64,
    }

    fn two_sum(a: f64, b: f64) -> (f64, f64) {
        let s = a + b;
        let v = s - a;
        (s, (a - (s - v)) + (b - v))
    }

    impl Dd {
        fn of(a: f64) -> Dd {
            Dd { hi: a, lo: 0.0 }
        }
        /// this + a·b, the product exact by fused multiply-add
        fn add_prod(self, a: f64, b: f64) -> Dd {
            let p = a * b;
            let e = a.mul_add(b, -p);
            let (s, t) = two_sum(self.hi, p);
            let lo = t + self.lo + e;
            let (hi, lo) = two_sum(s, lo);
            Dd { hi, lo }
        }
        /// this + a·b for a double-double a
        fn add_prod_dd(self, a: Dd, b: f64) -> Dd {
            self.add_prod(a.hi, b).add_prod(a.lo, b)
        }
        fn value(self) -> f64 {
            self.hi + self.lo
        }
    }

    /// s² as double-double parts (re, im) of a complex s.
    fn square(s: c64) -> (Dd, Dd) {
        let re = Dd::of(0.0).add_prod(s.re, s.re).add_prod(-s.im, s.im);
        let im = Dd::of(0.0).add_prod(2.0 * s.re, s.im);
        (re, im)
    }

    /// R − Z (q + q_lo) with Z = K + sC + s²M and R = K_i + sC_i, in double-double.
    pub(super) fn residual(f: &SecondOrderForm, s: c64, q: &Mat<c64>, q_lo: &Mat<c64>) -> Mat<c64> {
        let (n, p) = (f.m.nrows(), f.ki.ncols());
        let (s2r, s2i) = square(s);
        // Z's entries in double-double: re = K + a C + Re(s²) M, im = b C + Im(s²) M
        let mut zr = vec![Dd::default(); n * n];
        let mut zi = vec![Dd::default(); n * n];
        for k in 0..n {
            for i in 0..n {
                let (m, c) = (f.m[(i, k)], f.c[(i, k)]);
                zr[k * n + i] = Dd::of(f.k[(i, k)]).add_prod(s.re, c).add_prod_dd(s2r, m);
                zi[k * n + i] = Dd::of(0.0).add_prod(s.im, c).add_prod_dd(s2i, m);
            }
        }
        Mat::from_fn(n, p, |i, j| {
            let mut re = Dd::of(f.ki[(i, j)]).add_prod(s.re, f.ci[(i, j)]);
            let mut im = Dd::of(0.0).add_prod(s.im, f.ci[(i, j)]);
            for k in 0..n {
                let (a, b) = (zr[k * n + i], zi[k * n + i]);
                for x in [q[(k, j)], q_lo[(k, j)]] {
                    // −(a + jb)(x.re + j x.im)
                    re = re.add_prod_dd(a, -x.re).add_prod_dd(b, x.im);
                    im = im.add_prod_dd(a, -x.im).add_prod_dd(b, -x.re);
                }
            }
            c64::new(re.value(), im.value())
        })
    }

    /// Y (q + q_lo) + D + sE with the sums in double-double (Y in double: each entry is one
    /// of C_q, sC_v, s²C_a in practice, so its rounding is a relative one of that entry).
    pub(super) fn outputs(
        f: &SecondOrderForm,
        s: c64,
        y: &Mat<c64>,
        q: &Mat<c64>,
        q_lo: &Mat<c64>,
    ) -> Mat<c64> {
        let (ny, n, p) = (y.nrows(), y.ncols(), q.ncols());
        Mat::from_fn(ny, p, |i, j| {
            let (du, eu) = (f.du[(i, j)], f.eu[(i, j)]);
            let mut re = Dd::of(du).add_prod(s.re, eu);
            let mut im = Dd::of(0.0).add_prod(s.im, eu);
            for k in 0..n {
                let a = y[(i, k)];
                if a.re == 0.0 && a.im == 0.0 {
                    continue;
                }
                for x in [q[(k, j)], q_lo[(k, j)]] {
                    re = re.add_prod(a.re, x.re).add_prod(-a.im, x.im);
                    im = im.add_prod(a.re, x.im).add_prod(a.im, x.re);
                }
            }
            c64::new(re.value(), im.value())
        })
    }
}
