//! Continuous-time state space `x' = A x + B u`, `y = C x + D u + E u'` with named channels, and
//! its realisation from a second-order mechanical system. Frequency responses live in
//! `lti::freqresp`, feedback interconnection in `lti::feedback`.

use faer::prelude::*;
use faer::{c64, Mat};

use crate::channel::{names, Channel};
use crate::error::{Error, Result};
use crate::model::mechanical::{all_finite, MechanicalSystem};

/// `x' = A x + B u`, `y = C x + D u + E u'`.
///
/// `E` is the input-rate feedthrough. It is zero except for outputs that physically depend on
/// the road *rate* with tyre damping (wheel acceleration, dynamic tyre load): their response to
/// road displacement is improper, `H(s) = C (sI − A)⁻¹ B + D + E s`, and saying so beats
/// differentiating the input.
#[derive(Debug, Clone)]
pub struct StateSpace {
    pub a: Mat<f64>,
    pub b: Mat<f64>,
    pub c: Mat<f64>,
    pub d: Mat<f64>,
    pub e: Mat<f64>,
    pub states: Vec<Channel>,
    pub inputs: Vec<Channel>,
    pub outputs: Vec<Channel>,
}

impl StateSpace {
    pub fn n_states(&self) -> usize {
        self.a.nrows()
    }

    /// Realises `M q'' + C q' + K q = K_i u + C_i u'` without differentiating the input.
    ///
    /// States are `x = [q; v]` with the shifted velocity `v = q' − M⁻¹ C_i u`, so that
    /// `v' = M⁻¹ (K_i u − K q − C v − C M⁻¹ C_i u)` holds no `u'`. Velocity outputs gain the
    /// D term `M⁻¹ C_i`, acceleration outputs the D term `M⁻¹ (K_i − C M⁻¹ C_i)` and, where the
    /// input has damping, the rate term `E = M⁻¹ C_i`.
    pub fn from_mechanical(sys: &MechanicalSystem) -> Result<Self> {
        sys.validate()?;
        let n = sys.n_dofs();
        let p = sys.n_inputs();
        let m = &sys.mass;
        // One factorisation of M serves all four solves.
        let lu = m.partial_piv_lu();
        let g = solve_mass(m, &lu, &sys.input_damping)?; // M⁻¹ C_i
        let minv_k = solve_mass(m, &lu, &sys.stiffness)?;
        let minv_c = solve_mass(m, &lu, &sys.damping)?;
        let ki_eff = &sys.input_stiffness - &sys.damping * &g; // K_i − C M⁻¹ C_i
        let minv_ki = solve_mass(m, &lu, &ki_eff)?;

        let a = Mat::from_fn(2 * n, 2 * n, |i, j| match (i < n, j < n) {
            (true, true) => 0.0,
            (true, false) => f64::from(u8::from(j - n == i)),
            (false, true) => -minv_k[(i - n, j)],
            (false, false) => -minv_c[(i - n, j - n)],
        });
        let b = Mat::from_fn(2 * n, p, |i, j| {
            if i < n {
                g[(i, j)]
            } else {
                minv_ki[(i - n, j)]
            }
        });

        let ny = sys.outputs.len();
        let mut c = Mat::<f64>::zeros(ny, 2 * n);
        let mut d = Mat::<f64>::zeros(ny, p);
        let mut e = Mat::<f64>::zeros(ny, p);
        for (r, o) in sys.outputs.iter().enumerate() {
            for j in 0..n {
                let mut cq = o.disp[j];
                let mut cv = o.vel[j];
                for k in 0..n {
                    cq -= o.accel[k] * minv_k[(k, j)];
                    cv -= o.accel[k] * minv_c[(k, j)];
                }
                c[(r, j)] = cq;
                c[(r, n + j)] = cv;
            }
            for j in 0..p {
                let mut dj = o.input[j];
                let mut ej = o.input_rate[j];
                for k in 0..n {
                    dj += o.vel[k] * g[(k, j)] + o.accel[k] * minv_ki[(k, j)];
                    ej += o.accel[k] * g[(k, j)];
                }
                d[(r, j)] = dj;
                e[(r, j)] = ej;
            }
        }

        let mut states: Vec<Channel> = sys.dofs.clone();
        states.extend(sys.dofs.iter().map(|q| {
            Channel::new(
                format!("{}_rate", q.name),
                format!("{}/s", q.unit),
                format!("rate of {} (shifted by the input-rate term)", q.name),
            )
        }));
        let ss = StateSpace {
            a,
            b,
            c,
            d,
            e,
            states,
            inputs: sys.inputs.clone(),
            outputs: sys.outputs.iter().map(|o| o.channel.clone()).collect(),
        };
        ss.check_finite()?;
        Ok(ss)
    }

    pub fn input_index(&self, name: &str) -> Result<usize> {
        self.inputs
            .iter()
            .position(|c| c.name == name)
            .ok_or_else(|| Error::UnknownChannel {
                kind: "input",
                name: name.to_string(),
                available: names(&self.inputs),
            })
    }

    pub fn output_index(&self, name: &str) -> Result<usize> {
        self.outputs
            .iter()
            .position(|c| c.name == name)
            .ok_or_else(|| Error::UnknownChannel {
                kind: "output",
                name: name.to_string(),
                available: names(&self.outputs),
            })
    }

    /// The same system restricted to the named inputs and outputs, in the order given.
    pub fn select<S: AsRef<str>>(&self, inputs: &[S], outputs: &[S]) -> Result<StateSpace> {
        let iu: Vec<usize> = inputs
            .iter()
            .map(|s| self.input_index(s.as_ref()))
            .collect::<Result<_>>()?;
        let iy: Vec<usize> = outputs
            .iter()
            .map(|s| self.output_index(s.as_ref()))
            .collect::<Result<_>>()?;
        let pick = |m: &Mat<f64>, rows: Option<&[usize]>, cols: Option<&[usize]>| {
            let nr = rows.map_or(m.nrows(), <[usize]>::len);
            let nc = cols.map_or(m.ncols(), <[usize]>::len);
            Mat::from_fn(nr, nc, |i, j| {
                m[(rows.map_or(i, |r| r[i]), cols.map_or(j, |c| c[j]))]
            })
        };
        Ok(StateSpace {
            a: self.a.clone(),
            b: pick(&self.b, None, Some(&iu)),
            c: pick(&self.c, Some(&iy), None),
            d: pick(&self.d, Some(&iy), Some(&iu)),
            e: pick(&self.e, Some(&iy), Some(&iu)),
            states: self.states.clone(),
            inputs: iu.iter().map(|&i| self.inputs[i].clone()).collect(),
            outputs: iy.iter().map(|&i| self.outputs[i].clone()).collect(),
        })
    }

    /// Eigenvalues of A (rad/s), unsorted; of the well-scaled A when the model is stiff
    /// (`lti::scaling`), where they are known to ε‖A_z‖ rather than ε‖A‖.
    pub fn poles(&self) -> Result<Vec<c64>> {
        let scaled =
            crate::lti::scaling::coordinates_for_stiff(self).map(|s| &s.t_inv * &self.a * &s.t);
        scaled
            .as_ref()
            .unwrap_or(&self.a)
            .eigenvalues()
            .map_err(|e| Error::Numerical(format!("eigenvalues of A: {e:?}")))
    }

    /// How well the eigenvalues are known, rad/s (`lti::eigenvalue_resolution` of the A they
    /// are computed from): a real part smaller than this is indistinguishable from 0.
    pub fn eigenvalue_resolution(&self) -> f64 {
        match crate::lti::scaling::coordinates_for_stiff(self) {
            Some(s) => crate::lti::eigenvalue_resolution(&(&s.t_inv * &self.a * &s.t)),
            None => crate::lti::eigenvalue_resolution(&self.a),
        }
    }

    /// True when no output depends on an input rate (E = 0), i.e. the system is proper.
    pub fn is_proper(&self) -> bool {
        (0..self.e.ncols()).all(|j| (0..self.e.nrows()).all(|i| self.e[(i, j)] == 0.0))
    }

    pub(crate) fn check_finite(&self) -> Result<()> {
        for (name, m) in [
            ("A", &self.a),
            ("B", &self.b),
            ("C", &self.c),
            ("D", &self.d),
            ("E", &self.e),
        ] {
            if !all_finite(m) {
                return Err(Error::Numerical(format!(
                    "state-space matrix {name} has a non-finite entry"
                )));
            }
        }
        Ok(())
    }
}

/// `M⁻¹ Y` by LU, refusing a singular or badly conditioned mass matrix instead of returning inf.
fn solve_mass(
    m: &Mat<f64>,
    lu: &faer::linalg::solvers::PartialPivLu<f64>,
    y: &Mat<f64>,
) -> Result<Mat<f64>> {
    let x = lu.solve(y);
    let residual = (m * &x - y).norm_max();
    let scale = m.norm_max() * x.norm_max() + y.norm_max();
    if !all_finite(&x) || residual > 1e-10 * scale.max(f64::MIN_POSITIVE) {
        // every legal mass is > 0, so this is a mass or inertia too small for double precision:
        // the user's input, with the value to change
        let smallest = (0..m.nrows())
            .map(|i| m[(i, i)])
            .fold(f64::INFINITY, f64::min);
        return Err(Error::BadlyScaled(format!(
            "the mass matrix cannot be inverted in double precision (smallest mass or inertia {smallest:e}): make the smallest mass or inertia larger"
        )));
    }
    Ok(x)
}
