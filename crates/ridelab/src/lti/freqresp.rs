//! MIMO frequency response `H(jω) = C (jωI − A)⁻¹ B + D + jω E` by one complex LU solve per
//! frequency — never through polynomials. Grids live in `lti::grid`; what the responses mean
//! physically (transmissibility, RMS) lives in `analysis`.

use crate::channel::{Input, Output};
use faer::prelude::*;
use faer::{c64, Mat};
use serde::Serialize;

use crate::channel::Channel;
use crate::error::{Error, Result};
use crate::lti::fast_freqresp::ResponsePath;
use crate::lti::state_space::StateSpace;

/// Complex responses on a grid, `H[k](output, input)` in SI units per unit input.
///
/// Serialises as `{freq_hz, inputs, outputs, accuracy, responses: [{output, input, unit, re,
/// im}]}`, one entry per channel (outputs outer, inputs inner): the layout of
/// `ridelab freqresp --format json`.
#[derive(Debug, Clone)]
#[non_exhaustive]
pub struct FrequencyResponse {
    /// The grid, Hz.
    pub freq_hz: Vec<f64>,
    /// The inputs, in the order of the last index.
    pub inputs: Vec<Channel>,
    /// The outputs, in the order of the middle index.
    pub outputs: Vec<Channel>,
    /// How it was computed and the evidence that it is accurate.
    pub accuracy: ResponseAccuracy,
    /// Row-major `[frequency][output][input]`.
    values: Vec<c64>,
}

impl Serialize for FrequencyResponse {
    fn serialize<S: serde::Serializer>(
        &self,
        serializer: S,
    ) -> std::result::Result<S::Ok, S::Error> {
        use serde::ser::SerializeStruct;
        #[derive(Serialize)]
        struct Response<'a> {
            output: &'a str,
            input: &'a str,
            unit: String,
            re: Vec<f64>,
            im: Vec<f64>,
        }
        let nk = self.freq_hz.len();
        let mut responses = Vec::with_capacity(self.outputs.len() * self.inputs.len());
        for (i, o) in self.outputs.iter().enumerate() {
            for (j, u) in self.inputs.iter().enumerate() {
                responses.push(Response {
                    output: &o.name,
                    input: &u.name,
                    unit: crate::channel::ratio_unit(o, u),
                    re: (0..nk).map(|k| self.at(k, i, j).re).collect(),
                    im: (0..nk).map(|k| self.at(k, i, j).im).collect(),
                });
            }
        }
        let mut st = serializer.serialize_struct("FrequencyResponse", 5)?;
        st.serialize_field("freq_hz", &self.freq_hz)?;
        st.serialize_field("inputs", &self.inputs)?;
        st.serialize_field("outputs", &self.outputs)?;
        st.serialize_field("accuracy", &self.accuracy)?;
        st.serialize_field("responses", &responses)?;
        st.end()
    }
}

/// Which path computed a response, and its accuracy evidence.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct ResponseAccuracy {
    /// The path that computed the response.
    pub path: ResponsePath,
    /// LU: max over the grid of ‖(jωI − A) X − B‖ / (‖jωI − A‖ ‖X‖ + ‖B‖) (max-norms).
    /// Modal: max|AV − VΛ| / (max|A| max|V|). Hessenberg: max|A(Qx) − Q(Hx)| / (max|A| max|x|)
    /// on fixed probe vectors.
    pub max_relative_residual: f64,
    /// Modal path: κ₁ of the unit-column eigenvector matrix.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub eigenvector_condition: Option<f64>,
    /// Hessenberg path: smallest pivot of the per-frequency solves relative to ‖jωI − H‖₁.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub min_relative_pivot: Option<f64>,
}

impl ResponseAccuracy {
    /// The worse of two pieces of evidence for the same path (blocks of one grid).
    pub fn worst(self, other: ResponseAccuracy) -> ResponseAccuracy {
        let max = |a: Option<f64>, b: Option<f64>| match (a, b) {
            (Some(x), Some(y)) => Some(x.max(y)),
            (x, y) => x.or(y),
        };
        let min = |a: Option<f64>, b: Option<f64>| match (a, b) {
            (Some(x), Some(y)) => Some(x.min(y)),
            (x, y) => x.or(y),
        };
        ResponseAccuracy {
            path: self.path,
            max_relative_residual: self.max_relative_residual.max(other.max_relative_residual),
            eigenvector_condition: max(self.eigenvector_condition, other.eigenvector_condition),
            min_relative_pivot: min(self.min_relative_pivot, other.min_relative_pivot),
        }
    }
}

impl FrequencyResponse {
    pub(crate) fn from_parts(
        sys: &StateSpace,
        freq_hz: &[f64],
        accuracy: ResponseAccuracy,
        values: Vec<c64>,
    ) -> FrequencyResponse {
        FrequencyResponse {
            freq_hz: freq_hz.to_vec(),
            inputs: sys.inputs.clone(),
            outputs: sys.outputs.clone(),
            accuracy,
            values,
        }
    }

    /// All values, row-major `[frequency][output][input]`.
    pub fn values(&self) -> &[c64] {
        &self.values
    }

    /// The values, owned (row-major `[frequency][output][input]`): handed on without a copy.
    pub fn into_values(self) -> Vec<c64> {
        self.values
    }

    /// H at grid point `k` from input `input` to output `output` (indices).
    pub fn at(&self, k: usize, output: usize, input: usize) -> c64 {
        let (ny, nu) = (self.outputs.len(), self.inputs.len());
        self.values[(k * ny + output) * nu + input]
    }

    /// One channel over the grid, by name.
    ///
    /// # Errors
    /// [`Error::UnknownChannel`] for a name the system does not have, listing those it has.
    pub fn channel(&self, Output(output): Output, Input(input): Input) -> Result<Vec<c64>> {
        let i = index_of(&self.outputs, output, "output")?;
        let j = index_of(&self.inputs, input, "input")?;
        Ok((0..self.freq_hz.len()).map(|k| self.at(k, i, j)).collect())
    }
}

/// H(s) at one complex point (`outputs × inputs`), by one LU solve; `s` must not be a pole.
pub fn evaluate_at(sys: &StateSpace, s: c64) -> Result<Mat<c64>> {
    if let Some(form) = &sys.second_order {
        let mut solver = form.solver();
        solver.solve_at(s)?;
        let h = solver.last().0.clone();
        let finite = (0..h.ncols())
            .all(|j| (0..h.nrows()).all(|i| h[(i, j)].re.is_finite() && h[(i, j)].im.is_finite()));
        if !finite {
            return Err(Error::Numerical(format!(
                "H(s) is not finite at s = {s} (a pole?)"
            )));
        }
        return Ok(h);
    }
    let scaled = crate::lti::scaling::coordinates_for_stiff(sys).map(|t| t.apply(sys));
    let sys = scaled.as_ref().unwrap_or(sys);
    let n = sys.n_states();
    let z = Mat::<c64>::from_fn(n, n, |i, j| {
        let diag = if i == j { s } else { c64::new(0.0, 0.0) };
        diag - c64::new(sys.a[(i, j)], 0.0)
    });
    let b = Mat::<c64>::from_fn(n, sys.inputs.len(), |i, j| c64::new(sys.b[(i, j)], 0.0));
    let x = z.partial_piv_lu().solve(&b);
    let h = Mat::<c64>::from_fn(sys.outputs.len(), sys.inputs.len(), |i, j| {
        let cx: c64 = (0..n).map(|k| x[(k, j)] * sys.c[(i, k)]).sum();
        cx + sys.d[(i, j)] + s * sys.e[(i, j)]
    });
    let finite = (0..h.ncols())
        .all(|j| (0..h.nrows()).all(|i| h[(i, j)].re.is_finite() && h[(i, j)].im.is_finite()));
    if !finite {
        return Err(Error::Numerical(format!(
            "H(s) is not finite at s = {s} (a pole?)"
        )));
    }
    Ok(h)
}

fn index_of(channels: &[Channel], name: &str, kind: &'static str) -> Result<usize> {
    channels
        .iter()
        .position(|c| c.name == name)
        .ok_or_else(|| Error::UnknownChannel {
            kind,
            name: name.to_string(),
            available: crate::channel::names(channels),
        })
}

/// The one rule every path refuses by: a frequency within this many rad/s of an eigenvalue of
/// A, `1e-12 · (1 + ‖A‖max)`, is on a pole (closer than the eigenvalues themselves are known).
pub fn pole_tolerance(sys: &StateSpace) -> f64 {
    1e-12 * (1.0 + sys.a.norm_max())
}

/// The pole within `tol` rad/s of j2πf, if any.
pub fn pole_near(poles: &[c64], freq_hz: f64, tol: f64) -> Option<c64> {
    let s = c64::new(0.0, std::f64::consts::TAU * freq_hz);
    poles.iter().copied().find(|p| (s - p).norm() <= tol)
}

/// Refuses the first frequency of `freq_hz` that lies on a pole of `sys` by the reference rule
/// ([`pole_tolerance`]), naming it and the pole.
pub fn refuse_poles_on_grid(sys: &StateSpace, freq_hz: &[f64]) -> Result<()> {
    let poles = sys.poles()?;
    let tol = pole_tolerance(sys);
    for &f in freq_hz {
        if let Some(p) = pole_near(&poles, f, tol) {
            return Err(Error::PoleOnGrid {
                freq_hz: f,
                pole_re: p.re,
                pole_im: p.im,
            });
        }
    }
    Ok(())
}

/// Evaluates the response at every frequency (Hz) of `freq_hz`.
///
/// A frequency within `1e-12 · (1 + ‖A‖_max)` rad/s of a pole — closer than the eigenvalues
/// themselves are known — is refused with [`Error::PoleOnGrid`] naming it; any non-finite result
/// is refused too, so no inf/NaN ever leaves this function.
///
/// ```
/// use ridelab::{freqresp, Input, Model, Output, Vehicle};
/// let model = Model::zhang2016();
/// let sys = model.state_space(Some("coupled"))?;
/// let h = freqresp(&sys, &[0.0, 1.0, 10.0])?;
/// // at 0 Hz the car tilts about the rear contact: the CG rises b/L per metre of front road
/// let Vehicle::HalfCar(car) = &model.vehicle else { unreachable!() };
/// let heave = h.channel(Output("body_disp"), Input("road_front"))?;
/// assert!((heave[0].re - car.cg_to_rear_axle_m / car.wheelbase_m()).abs() < 1e-12);
/// assert!(heave[0].im.abs() < 1e-12);
/// # Ok::<(), ridelab::Error>(())
/// ```
///
/// # Errors
/// [`Error::PoleOnGrid`] as above; [`Error::BadlyScaled`] when no route resolves the response
/// to its stated accuracy; [`Error::Refused`] when the response would not fit in memory.
pub fn freqresp(sys: &StateSpace, freq_hz: &[f64]) -> Result<FrequencyResponse> {
    PreparedResponse::new(sys)?.response(freq_hz)
}

/// The reference path prepared once for many small grids (an adaptive quadrature's 15-point
/// panels, a peak search's single frequencies): the well-scaled coordinates, the poles and the
/// complex B and C are computed once, then each grid costs its LU solves. The same arithmetic
/// as [`freqresp`], so the same numbers bit for bit, exact zeros included (a channel a design
/// cuts off is 0, not rounding noise, which a Hessenberg or modal basis would mix in).
/// [`PreparedResponse::hessenberg`] evaluates by the fast Hessenberg path instead (about 4×
/// cheaper per frequency for a half car, good to about 1e-13 relative, no exact zeros).
#[derive(Debug, Clone)]
pub struct PreparedResponse {
    sys: StateSpace,
    poles: Vec<c64>,
    pole_tol: f64,
    b: Mat<c64>,
    c: Mat<c64>,
    fast: Option<crate::lti::fast_freqresp::ResponsePlan>,
    /// The direct second-order route, where the system came from a mechanical one.
    direct: Option<std::sync::Arc<crate::lti::direct::SecondOrderForm>>,
    /// The direct solve refined in double-double (the reference); plain double for an
    /// integrand ([`PreparedResponse::fast`]).
    extended: bool,
}

impl PreparedResponse {
    /// Scales `sys` (`lti::scaling::coordinates_for_stiff`) and finds its poles.
    pub fn new(sys: &StateSpace) -> Result<PreparedResponse> {
        // H is the same in any coordinates; a stiff model is evaluated in the well-scaled ones.
        let sys = match crate::lti::scaling::coordinates_for_stiff(sys) {
            Some(s) => s.apply(sys),
            None => sys.clone(),
        };
        let direct = sys.second_order.clone();
        let n = sys.n_states();
        let (ny, nu) = (sys.outputs.len(), sys.inputs.len());
        Ok(PreparedResponse {
            direct,
            extended: true,
            poles: sys.poles()?,
            pole_tol: pole_tolerance(&sys),
            b: Mat::<c64>::from_fn(n, nu, |i, j| c64::new(sys.b[(i, j)], 0.0)),
            c: Mat::<c64>::from_fn(ny, n, |i, j| c64::new(sys.c[(i, j)], 0.0)),
            sys,
            fast: None,
        })
    }

    /// As [`PreparedResponse::new`], but on the state-space LU path even where the system
    /// carries its second-order form (the `lu` path of `freqresp --path`, and the second route
    /// the tests compare the direct solve with).
    pub fn state_space_lu(sys: &StateSpace) -> Result<PreparedResponse> {
        let mut prepared = PreparedResponse::new(sys)?;
        prepared.direct = None;
        Ok(prepared)
    }

    /// The quickest accurate route for many frequencies (an adaptive quadrature's integrand):
    /// the direct second-order solve where the system has one (a DOF-sized LU, no cancellation
    /// at low frequency), else the Hessenberg path. (The RMS quadrature of a stiff model takes
    /// the Hessenberg path in scaled coordinates instead: see `analysis::random_response`.)
    pub fn fast(sys: &StateSpace) -> Result<PreparedResponse> {
        if sys.second_order.is_some() {
            let mut prepared = PreparedResponse::new(sys)?;
            prepared.extended = false;
            Ok(prepared)
        } else {
            PreparedResponse::hessenberg(sys)
        }
    }

    /// The path [`PreparedResponse::response`] and [`PreparedResponse::values`] evaluate by.
    pub fn path(&self) -> ResponsePath {
        match (&self.fast, &self.direct) {
            (Some(plan), _) => plan.path(),
            (None, Some(_)) => ResponsePath::SecondOrder,
            (None, None) => ResponsePath::Lu,
        }
    }

    /// Scales `sys` and reduces it to Hessenberg form: [`PreparedResponse::values`] then takes
    /// the fast path (one thread), which the tests hold to the reference.
    pub fn hessenberg(sys: &StateSpace) -> Result<PreparedResponse> {
        use crate::lti::fast_freqresp::{ResponsePath, ResponsePlan};
        let mut prepared = PreparedResponse::state_space_lu(sys)?;
        prepared.fast = Some(ResponsePlan::new(
            &prepared.sys,
            ResponsePath::Hessenberg,
            0,
        )?);
        Ok(prepared)
    }

    /// The system as evaluated (its channels are the original's).
    pub fn system(&self) -> &StateSpace {
        &self.sys
    }

    /// The reference response on `freq_hz` with its residual evidence ([`freqresp`]).
    pub fn response(&self, freq_hz: &[f64]) -> Result<FrequencyResponse> {
        let mut values = Vec::with_capacity(freq_hz.len() * self.b.ncols() * self.c.nrows());
        let max_relative_residual = self.solve(freq_hz, true, &mut values)?;
        Ok(FrequencyResponse {
            freq_hz: freq_hz.to_vec(),
            inputs: self.sys.inputs.clone(),
            outputs: self.sys.outputs.clone(),
            accuracy: ResponseAccuracy {
                path: self.path(),
                max_relative_residual,
                eigenvector_condition: None,
                min_relative_pivot: None,
            },
            values,
        })
    }

    /// [`PreparedResponse::response`]'s values appended to `values` (a streamed block reuses
    /// one buffer), with its accuracy evidence.
    pub(crate) fn response_into(
        &self,
        freq_hz: &[f64],
        values: &mut Vec<c64>,
    ) -> Result<ResponseAccuracy> {
        let max_relative_residual = self.solve(freq_hz, true, values)?;
        Ok(ResponseAccuracy {
            path: self.path(),
            max_relative_residual,
            eigenvector_condition: None,
            min_relative_pivot: None,
        })
    }

    /// H on `freq_hz`, row-major `[frequency][output][input]`, without the residuals (on the
    /// Hessenberg path if prepared so, else the reference's).
    pub fn values(&self, freq_hz: &[f64]) -> Result<Vec<c64>> {
        let m = self.b.ncols() * self.c.nrows();
        if let Some(plan) = &self.fast {
            let mut out = vec![c64::new(0.0, 0.0); freq_hz.len() * m];
            let threads = crate::lti::fast_freqresp::Threads::Single;
            plan.evaluate_into(&self.sys, freq_hz, &mut out, threads)?;
            return Ok(out);
        }
        let mut values = Vec::with_capacity(freq_hz.len() * m);
        self.solve(freq_hz, false, &mut values)?;
        Ok(values)
    }

    /// One complex LU per frequency into `values`; the largest relative residual if asked.
    /// The factors, permutation and solution live in buffers reused across frequencies (faer's
    /// in-place LU and solve, the kernels `partial_piv_lu` calls, without its per-call copies).
    fn solve(&self, freq_hz: &[f64], residual: bool, values: &mut Vec<c64>) -> Result<f64> {
        use faer::linalg::lu::partial_pivoting::{factor, solve};
        if let Some(form) = &self.direct {
            let mut solver = form.solver();
            solver.extended = self.extended;
            let mut max_relative_residual: f64 = 0.0;
            for &f in freq_hz {
                if let Some(p) = pole_near(&self.poles, f, self.pole_tol) {
                    return Err(Error::PoleOnGrid {
                        freq_hz: f,
                        pole_re: p.re,
                        pole_im: p.im,
                    });
                }
                max_relative_residual = max_relative_residual.max(solver.evaluate(f, values)?);
            }
            let _ = residual; // the direct solve's residual comes with its refinement
            return Ok(max_relative_residual);
        }
        let (sys, b, c) = (&self.sys, &self.b, &self.c);
        let n = sys.n_states();
        let (ny, nu) = (sys.outputs.len(), sys.inputs.len());
        let par = faer::Par::Seq;
        let mut lu = Mat::<c64>::zeros(n, n);
        let mut z = Mat::<c64>::zeros(n, n);
        let mut x = Mat::<c64>::zeros(n, nu);
        let mut h = Mat::<c64>::zeros(ny, nu);
        let (mut fwd, mut bwd) = (vec![0usize; n], vec![0usize; n]);
        let mut mem = faer::dyn_stack::MemBuffer::new(
            factor::lu_in_place_scratch::<usize, c64>(n, n, par, Default::default())
                .or(solve::solve_in_place_scratch::<usize, c64>(n, nu, par)),
        );
        let mut max_relative_residual: f64 = 0.0;
        for &f in freq_hz {
            let w = 2.0 * std::f64::consts::PI * f;
            let s = c64::new(0.0, w);
            if let Some(p) = pole_near(&self.poles, f, self.pole_tol) {
                return Err(Error::PoleOnGrid {
                    freq_hz: f,
                    pole_re: p.re,
                    pole_im: p.im,
                });
            }
            for j in 0..n {
                for i in 0..n {
                    let diag = if i == j { s } else { c64::new(0.0, 0.0) };
                    z[(i, j)] = diag - c64::new(sys.a[(i, j)], 0.0);
                }
            }
            lu.copy_from(&z);
            let (_, perm) = factor::lu_in_place(
                lu.as_mut(),
                &mut fwd,
                &mut bwd,
                par,
                faer::dyn_stack::MemStack::new(&mut mem),
                Default::default(),
            );
            x.copy_from(b);
            // the unit-lower solve reads below the diagonal, the upper one on and above it
            solve::solve_in_place_with_conj(
                lu.as_ref(),
                lu.as_ref(),
                perm,
                faer::Conj::No,
                x.as_mut(),
                par,
                faer::dyn_stack::MemStack::new(&mut mem),
            );
            if residual {
                let res = (&z * &x - b).norm_max()
                    / (z.norm_max() * x.norm_max() + b.norm_max()).max(f64::MIN_POSITIVE);
                max_relative_residual = max_relative_residual.max(res);
            }
            faer::linalg::matmul::matmul(
                h.as_mut(),
                faer::Accum::Replace,
                c.as_ref(),
                x.as_ref(),
                c64::new(1.0, 0.0),
                par,
            );
            for i in 0..ny {
                for j in 0..nu {
                    let v = h[(i, j)] + sys.d[(i, j)] + s * sys.e[(i, j)];
                    if !(v.re.is_finite() && v.im.is_finite()) {
                        return Err(Error::Numerical(format!(
                            "non-finite response at {f} Hz from {} to {}",
                            sys.inputs[j].name, sys.outputs[i].name
                        )));
                    }
                    values.push(v);
                }
            }
        }
        Ok(max_relative_residual)
    }
}
