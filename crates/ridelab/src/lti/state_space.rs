//! Continuous-time state space `x' = A x + B u`, `y = C x + D u + E u'` with named channels, and
//! its realisation from a second-order mechanical system. Frequency responses live in
//! `lti::freqresp`, feedback interconnection in `lti::feedback`.

use faer::prelude::*;
use faer::{c64, Mat};

use crate::channel::{names, Channel};
use crate::error::{Error, Result};
use crate::second_order::{all_finite, MechanicalSystem};

/// `x' = A x + B u`, `y = C x + D u + E u'`.
///
/// `E` is the input-rate feedthrough. It is zero except for outputs that physically depend on
/// the road *rate* with tyre damping (wheel acceleration, dynamic tyre load): their response to
/// road displacement is improper, `H(s) = C (sI − A)⁻¹ B + D + E s`, and saying so beats
/// differentiating the input.
///
/// Built from a model ([`crate::Model::state_space`]) or from matrices ([`StateSpace::new`]);
/// either way the shapes agree, every entry is finite and every channel has a name, so the
/// fields are read through accessors only.
///
/// ```
/// use ridelab::{faer::mat, StateSpace};
/// // a mass on a spring and damper, forced: x = [position; velocity]
/// let sys = StateSpace::new(
///     mat![[0.0, 1.0], [-100.0, -2.0]],
///     mat![[0.0], [1.0]],
///     mat![[1.0, 0.0]],
///     mat![[0.0]],
/// )?
/// .with_inputs(["force"])?
/// .with_outputs(["position"])?;
/// assert_eq!(sys.input_index("force")?, 0);
/// assert!(StateSpace::new(mat![[0.0]], mat![[1.0], [2.0]], mat![[1.0]], mat![[0.0]]).is_err());
/// # Ok::<(), ridelab::Error>(())
/// ```
#[derive(Debug, Clone)]
pub struct StateSpace {
    pub(crate) a: Mat<f64>,
    pub(crate) b: Mat<f64>,
    pub(crate) c: Mat<f64>,
    pub(crate) d: Mat<f64>,
    pub(crate) e: Mat<f64>,
    pub(crate) states: Vec<Channel>,
    pub(crate) inputs: Vec<Channel>,
    pub(crate) outputs: Vec<Channel>,
    /// The mechanical system this realises, when it came from one: frequency responses are
    /// then evaluated by the direct second-order solve (`lti::direct`). Any change to A, B, C,
    /// D or E that is not a change of coordinates must drop it.
    pub(crate) second_order: Option<std::sync::Arc<crate::lti::direct::SecondOrderForm>>,
}

impl StateSpace {
    /// `x' = A x + B u`, `y = C x + D u` with default channel names `u0..`, `y0..`, `x0..`
    /// (unit `-`). Refuses, naming the matrix and both shapes, any A that is not square or has no
    /// state, any B, C or D whose shape does not fit A and each other, and any non-finite entry.
    pub fn new(a: Mat<f64>, b: Mat<f64>, c: Mat<f64>, d: Mat<f64>) -> Result<Self> {
        let shape = |m: &Mat<f64>| format!("{}x{}", m.nrows(), m.ncols());
        let n = a.nrows();
        if a.ncols() != n || n == 0 {
            return Err(Error::argument(
                "A",
                shape(&a),
                "must be square with at least one state (n x n, n >= 1)",
            ));
        }
        let (m, p) = (b.ncols(), c.nrows());
        let rules = [
            (
                "B",
                &b,
                b.nrows() == n && m >= 1,
                format!("must be {n} x m with m >= 1 inputs (A is {n}x{n})"),
            ),
            (
                "C",
                &c,
                c.ncols() == n && p >= 1,
                format!("must be p x {n} with p >= 1 outputs (A is {n}x{n})"),
            ),
            (
                "D",
                &d,
                d.nrows() == p && d.ncols() == m,
                format!("must be {p}x{m} (outputs of C x inputs of B)"),
            ),
        ];
        for (name, mat, ok, rule) in rules {
            if !ok {
                return Err(Error::argument(name, shape(mat), rule));
            }
        }
        let sys = StateSpace {
            e: Mat::zeros(p, m),
            states: default_names("x", n),
            inputs: default_names("u", m),
            outputs: default_names("y", p),
            second_order: None,
            a,
            b,
            c,
            d,
        };
        sys.check_finite_entries()?;
        Ok(sys)
    }

    /// The same system with the input-rate feedthrough `E` (`y = C x + D u + E u'`), shaped
    /// as D.
    pub fn with_e(mut self, e: Mat<f64>) -> Result<Self> {
        if e.nrows() != self.d.nrows() || e.ncols() != self.d.ncols() {
            return Err(Error::argument(
                "E",
                format!("{}x{}", e.nrows(), e.ncols()),
                format!(
                    "must be shaped as D ({}x{})",
                    self.d.nrows(),
                    self.d.ncols()
                ),
            ));
        }
        self.e = e;
        self.second_order = None;
        self.check_finite_entries()?;
        Ok(self)
    }

    /// Names the inputs (one per column of B, unique, not empty); unit `-`.
    pub fn with_inputs<S: AsRef<str>>(self, names: impl IntoIterator<Item = S>) -> Result<Self> {
        let channels = channels_named("inputs", names)?;
        self.with_input_channels(channels)
    }

    /// Names the outputs (one per row of C, unique, not empty); unit `-`.
    pub fn with_outputs<S: AsRef<str>>(self, names: impl IntoIterator<Item = S>) -> Result<Self> {
        let channels = channels_named("outputs", names)?;
        self.with_output_channels(channels)
    }

    /// Names the states (one per row of A, unique, not empty); unit `-`.
    pub fn with_states<S: AsRef<str>>(self, names: impl IntoIterator<Item = S>) -> Result<Self> {
        let channels = channels_named("states", names)?;
        self.with_state_channels(channels)
    }

    /// Inputs with units and descriptions.
    pub fn with_input_channels(mut self, channels: Vec<Channel>) -> Result<Self> {
        check_channels("inputs", &channels, self.b.ncols(), "columns of B")?;
        self.inputs = channels;
        Ok(self)
    }

    /// Outputs with units and descriptions.
    pub fn with_output_channels(mut self, channels: Vec<Channel>) -> Result<Self> {
        check_channels("outputs", &channels, self.c.nrows(), "rows of C")?;
        self.outputs = channels;
        Ok(self)
    }

    /// States with units and descriptions.
    pub fn with_state_channels(mut self, channels: Vec<Channel>) -> Result<Self> {
        check_channels("states", &channels, self.a.nrows(), "states of A")?;
        self.states = channels;
        Ok(self)
    }

    /// The state matrix A (n x n).
    pub fn a(&self) -> &Mat<f64> {
        &self.a
    }

    /// The input matrix B (n x m).
    pub fn b(&self) -> &Mat<f64> {
        &self.b
    }

    /// The output matrix C (p x n).
    pub fn c(&self) -> &Mat<f64> {
        &self.c
    }

    /// The feedthrough D (p x m).
    pub fn d(&self) -> &Mat<f64> {
        &self.d
    }

    /// The input-rate feedthrough E (p x m; zero for a proper system).
    pub fn e(&self) -> &Mat<f64> {
        &self.e
    }

    /// The states, in the order of A's rows.
    pub fn states(&self) -> &[Channel] {
        &self.states
    }

    /// The inputs, in the order of B's columns.
    pub fn inputs(&self) -> &[Channel] {
        &self.inputs
    }

    /// The outputs, in the order of C's rows.
    pub fn outputs(&self) -> &[Channel] {
        &self.outputs
    }

    /// How many states (A is n x n).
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
        REALISATIONS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        sys.validate()?;
        let n = sys.n_dofs();
        let p = sys.n_inputs();
        // A wide model's realisation (A, B, C, D and E, the second-order form beside them,
        // and the products on the way) is sized first, so a limited run is refused, not
        // aborted; the small ones a sweep realises by the thousand skip the reading.
        let ny = sys.outputs.len();
        let bytes = 8
            * (3 * (4 * n * n + 2 * n * p + 2 * ny * n + 2 * ny * p)
                + 3 * n * n
                + 3 * ny * n
                + 2 * ny * p);
        if bytes > 1 << 24 {
            crate::budget::check_bytes(
                &format!("the state space of {n} DOFs, {ny} outputs and {p} inputs"),
                bytes,
            )?;
        }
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
            second_order: Some(std::sync::Arc::new(
                crate::lti::direct::SecondOrderForm::new(sys),
            )),
        };
        ss.check_finite()?;
        Ok(ss)
    }

    /// The position of the input named `name`, or an error listing the inputs.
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

    /// The position of the output named `name`, or an error listing the outputs.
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
            second_order: self
                .second_order
                .as_ref()
                .map(|f| std::sync::Arc::new(f.select(&iu, &iy))),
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
            .map_err(|e| Error::decomposition("the eigenvalues of A", e))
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

    /// As `check_finite`, as a bad argument (the user's matrices) rather than a numerical failure.
    fn check_finite_entries(&self) -> Result<()> {
        for (name, m) in self.named_matrices() {
            for j in 0..m.ncols() {
                for i in 0..m.nrows() {
                    if !m[(i, j)].is_finite() {
                        return Err(Error::argument(
                            format!("{name}[{i}, {j}]"),
                            m[(i, j)],
                            "every entry must be finite",
                        ));
                    }
                }
            }
        }
        Ok(())
    }

    fn named_matrices(&self) -> [(&'static str, &Mat<f64>); 5] {
        [
            ("A", &self.a),
            ("B", &self.b),
            ("C", &self.c),
            ("D", &self.d),
            ("E", &self.e),
        ]
    }

    pub(crate) fn check_finite(&self) -> Result<()> {
        for (name, m) in self.named_matrices() {
            if !all_finite(m) {
                return Err(Error::Numerical(format!(
                    "state-space matrix {name} has a non-finite entry"
                )));
            }
        }
        Ok(())
    }
}

fn default_names(prefix: &str, count: usize) -> Vec<Channel> {
    (0..count)
        .map(|i| Channel::new(format!("{prefix}{i}"), "-", ""))
        .collect()
}

fn channels_named<S: AsRef<str>>(
    what: &str,
    names: impl IntoIterator<Item = S>,
) -> Result<Vec<Channel>> {
    let channels: Vec<Channel> = names
        .into_iter()
        .map(|s| Channel::new(s.as_ref().to_string(), "-", ""))
        .collect();
    if channels.is_empty() {
        return Err(Error::argument(what, "[]", "give one name per channel"));
    }
    Ok(channels)
}

fn check_channels(what: &str, channels: &[Channel], count: usize, of: &str) -> Result<()> {
    if channels.len() != count {
        return Err(Error::argument(
            what,
            format!("{} names ({})", channels.len(), names(channels)),
            format!("needs exactly one name per channel: {count} ({of})"),
        ));
    }
    for (i, ch) in channels.iter().enumerate() {
        if ch.name.trim().is_empty() {
            return Err(Error::argument(
                format!("{what}[{i}]"),
                format!("{:?}", ch.name),
                "a name must not be empty",
            ));
        }
        if channels[..i].iter().any(|o| o.name == ch.name) {
            return Err(Error::argument(
                format!("{what}[{i}]"),
                &ch.name,
                "names must be unique (a channel is selected by name)",
            ));
        }
    }
    Ok(())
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

static REALISATIONS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);

/// How many second-order forms this process has realised as state spaces
/// ([`StateSpace::from_mechanical`]): for profiling, and for the test that a report builds each
/// design's system once.
pub fn realisations() -> usize {
    REALISATIONS.load(std::sync::atomic::Ordering::Relaxed)
}
