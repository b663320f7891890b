//! The `ridelab` Python package's native module (`ridelab._ridelab`): thin bindings over the
//! ridelab library — models, state space, frequency responses, poles and random-road RMS. The
//! numbers are the library's; this file converts arrays and errors, and releases the GIL while
//! Rust computes. The Python-side conveniences (`to_control`, type stubs) live in `ridelab/`.

use numpy::ndarray::{Array2, Array3};
use numpy::{AllowTypeChange, IntoPyArray, PyArray2, PyArray3, PyArrayLike1, PyArrayLike2};
use pyo3::create_exception;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use ridelab::analysis::random_response::{RoadExcitation, RoadModel};
use ridelab::analysis::ride::{rms as ride_rms, Method};
use ridelab::faer::Mat;
use ridelab::lti::damp;
use ridelab::road::RoadSpectrum;

create_exception!(
    _ridelab,
    Error,
    PyValueError,
    "A ridelab refusal: bad input (the field, the value and the rule) or a result that cannot be \
     trusted (the reason and what to change). The message is the CLI's."
);

fn err(e: ridelab::Error) -> PyErr {
    Error::new_err(e.to_string())
}

/// A computation run off the interpreter's thread: the caller waits with the GIL released and
/// wakes every 50 ms to take pending signals, so Ctrl-C raises `KeyboardInterrupt` at once (and
/// sets `stop`, which the sweep and frequency-response loops check between designs and blocks;
/// a single RMS integration runs to its end in the background, its result dropped). A Rust
/// panic becomes `ridelab.Error`, never a `PanicException`.
fn interruptible<T: Send + 'static>(
    py: Python<'_>,
    f: impl FnOnce(&AtomicBool) -> ridelab::Result<T> + Send + 'static,
) -> PyResult<T> {
    let stop = Arc::new(AtomicBool::new(false));
    let (tx, rx) = std::sync::mpsc::channel();
    // a Mutex makes the receiver shareable with the GIL-free closure below
    let rx = std::sync::Mutex::new(rx);
    let flag = Arc::clone(&stop);
    std::thread::Builder::new()
        .name("ridelab".into())
        .spawn(move || {
            let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| f(&flag)));
            let _ = tx.send(r);
        })
        .map_err(|e| Error::new_err(format!("could not start a worker thread: {e}")))?;
    loop {
        let wait = || match rx.lock() {
            Ok(r) => r.recv_timeout(std::time::Duration::from_millis(50)),
            Err(_) => Err(std::sync::mpsc::RecvTimeoutError::Disconnected),
        };
        match py.detach(wait) {
            Ok(Ok(r)) => return r.map_err(err),
            Ok(Err(panic)) => {
                let what = panic
                    .downcast_ref::<&str>()
                    .map(|s| s.to_string())
                    .or_else(|| panic.downcast_ref::<String>().cloned())
                    .unwrap_or_else(|| "a panic".into());
                return Err(Error::new_err(format!(
                    "internal error (a bug in ridelab; please report it with the model): {what}"
                )));
            }
            Err(std::sync::mpsc::RecvTimeoutError::Timeout) => {
                if let Err(e) = py.check_signals() {
                    stop.store(true, Ordering::Relaxed);
                    return Err(e);
                }
            }
            Err(std::sync::mpsc::RecvTimeoutError::Disconnected) => {
                return Err(Error::new_err(
                    "internal error: the worker thread ended without a result",
                ))
            }
        }
    }
}

fn stopped() -> ridelab::Error {
    ridelab::Error::Refused("interrupted".into())
}

fn to_mat(a: &PyArrayLike2<'_, f64, AllowTypeChange>) -> Mat<f64> {
    let v = a.as_array();
    Mat::from_fn(v.nrows(), v.ncols(), |i, j| v[[i, j]])
}

/// A copy: faer pads its columns, so its buffer cannot become a numpy array as it is.
fn to_numpy<'py>(py: Python<'py>, m: &Mat<f64>) -> Bound<'py, PyArray2<f64>> {
    Array2::from_shape_fn((m.nrows(), m.ncols()), |(i, j)| m[(i, j)]).into_pyarray(py)
}

fn names(channels: &[ridelab::Channel]) -> Vec<String> {
    channels.iter().map(|c| c.name.to_string()).collect()
}

/// A vehicle model: a model file, a JSON text or a built-in.
#[pyclass(module = "ridelab", frozen)]
struct Model {
    inner: ridelab::Model,
}

#[pymethods]
impl Model {
    /// Reads and validates a model file.
    #[staticmethod]
    fn from_file(py: Python<'_>, path: std::path::PathBuf) -> PyResult<Self> {
        let inner = interruptible(py, move |_| ridelab::Model::from_file(&path))?;
        Ok(Model { inner })
    }

    /// Parses and validates a model from JSON text.
    #[staticmethod]
    fn from_json(text: &str) -> PyResult<Self> {
        let inner = ridelab::Model::from_json_str(text, "<json text>").map_err(err)?;
        Ok(Model { inner })
    }

    /// A built-in model: "zhang2016", "thuan" or "patil2012".
    #[staticmethod]
    fn builtin(name: &str) -> PyResult<Self> {
        let inner = match name {
            "zhang2016" => ridelab::Model::zhang2016(),
            "thuan" => ridelab::Model::thuan(),
            "patil2012" => ridelab::Model::patil2012(),
            other => {
                return Err(Error::new_err(format!(
                    "builtin = {other}: unknown built-in model (zhang2016, thuan, patil2012)"
                )))
            }
        };
        Ok(Model { inner })
    }

    /// The model's name.
    #[getter]
    fn name(&self) -> String {
        self.inner.name.clone()
    }

    /// The design names (the first is the default).
    #[getter]
    fn designs(&self) -> Vec<&'static str> {
        self.inner.design_names()
    }

    /// The state space of a design (None: the default design).
    #[pyo3(signature = (design=None))]
    fn state_space(&self, py: Python<'_>, design: Option<&str>) -> PyResult<StateSpace> {
        let (m, d) = (self.inner.clone(), design.map(String::from));
        let inner = interruptible(py, move |_| m.state_space(d.as_deref()))?;
        Ok(StateSpace { inner })
    }

    fn __repr__(&self) -> String {
        format!(
            "ridelab.Model({:?}, designs={:?})",
            self.inner.name,
            self.inner.design_names()
        )
    }
}

/// x' = A x + B u, y = C x + D u (+ E u') with named channels.
#[pyclass(module = "ridelab", frozen)]
struct StateSpace {
    inner: ridelab::StateSpace,
}

#[pymethods]
impl StateSpace {
    /// Any system from its matrices; names default to u0.., y0.., x0...
    #[new]
    #[pyo3(signature = (a, b, c, d, inputs=None, outputs=None, states=None))]
    fn new(
        a: PyArrayLike2<'_, f64, AllowTypeChange>,
        b: PyArrayLike2<'_, f64, AllowTypeChange>,
        c: PyArrayLike2<'_, f64, AllowTypeChange>,
        d: PyArrayLike2<'_, f64, AllowTypeChange>,
        inputs: Option<Vec<String>>,
        outputs: Option<Vec<String>>,
        states: Option<Vec<String>>,
    ) -> PyResult<Self> {
        let mut sys = ridelab::StateSpace::new(to_mat(&a), to_mat(&b), to_mat(&c), to_mat(&d))
            .map_err(err)?;
        if let Some(n) = inputs {
            sys = sys.with_inputs(n).map_err(err)?;
        }
        if let Some(n) = outputs {
            sys = sys.with_outputs(n).map_err(err)?;
        }
        if let Some(n) = states {
            sys = sys.with_states(n).map_err(err)?;
        }
        Ok(StateSpace { inner: sys })
    }

    #[getter(A)]
    fn a<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        to_numpy(py, self.inner.a())
    }

    #[getter(B)]
    fn b<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        to_numpy(py, self.inner.b())
    }

    #[getter(C)]
    fn c<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        to_numpy(py, self.inner.c())
    }

    #[getter(D)]
    fn d<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        to_numpy(py, self.inner.d())
    }

    /// The input-rate feedthrough (zero unless an output depends on a road rate).
    #[getter(E)]
    fn e<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        to_numpy(py, self.inner.e())
    }

    #[getter]
    fn inputs(&self) -> Vec<String> {
        names(self.inner.inputs())
    }

    #[getter]
    fn outputs(&self) -> Vec<String> {
        names(self.inner.outputs())
    }

    #[getter]
    fn states(&self) -> Vec<String> {
        names(self.inner.states())
    }

    /// {channel name: SI unit} for inputs, outputs and states.
    #[getter]
    fn units<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        let s = &self.inner;
        for ch in s.inputs().iter().chain(s.outputs()).chain(s.states()) {
            d.set_item(ch.name.as_ref(), ch.unit.as_ref())?;
        }
        Ok(d)
    }

    fn __repr__(&self) -> String {
        format!(
            "ridelab.StateSpace({} states, inputs={:?}, outputs={:?})",
            self.inner.n_states(),
            names(self.inner.inputs()),
            names(self.inner.outputs())
        )
    }
}

/// H(j2πf) for every frequency (Hz): complex array of shape (len(freq_hz), outputs, inputs).
#[pyfunction]
fn freqresp<'py>(
    py: Python<'py>,
    sys: &StateSpace,
    freq_hz: PyArrayLike1<'py, f64, AllowTypeChange>,
) -> PyResult<Bound<'py, PyArray3<numpy::Complex64>>> {
    // a contiguous float64 array is read in place; anything else was converted once on the way in
    let owned: Vec<f64>;
    let f: &[f64] = match freq_hz.as_slice() {
        Ok(s) => s,
        Err(_) => {
            owned = freq_hz.as_array().iter().copied().collect();
            &owned
        }
    };
    let inner = sys.inner.clone();
    let n_f = f.len();
    let (ny, nu) = (inner.outputs().len(), inner.inputs().len());
    // the whole answer is allocated at once: size it against the memory there is first
    let bytes = n_f
        .checked_mul(ny * nu)
        .and_then(|n| n.checked_mul(16))
        .unwrap_or(usize::MAX);
    ridelab::budget::check_bytes("freqresp", bytes).map_err(err)?;
    let f = f.to_vec();
    let values = interruptible(py, move |stop| {
        // blocks of frequencies, so an interrupt stops the work between them
        const BLOCK: usize = 8192;
        let mut values = Vec::with_capacity(n_f * ny * nu);
        for block in f.chunks(BLOCK) {
            if stop.load(Ordering::Relaxed) {
                return Err(stopped());
            }
            values.extend(ridelab::freqresp(&inner, block)?.into_values());
        }
        Ok(values)
    })?;
    // the library's layout is row-major [frequency][output][input], the array's: its buffer
    // becomes the array's without a copy (faer's c64 is numpy's Complex64)
    let arr = Array3::from_shape_vec((n_f, ny, nu), values)
        .map_err(|e| Error::new_err(format!("internal: response shape: {e}")))?;
    Ok(arr.into_pyarray(py))
}

/// One entry per mode, as `ridelab modes` lists them (a conjugate pair once, by its pole with
/// positive imaginary part; real poles each): natural_freq_hz, natural_freq_rad_s,
/// damping_ratio (None at the origin), time_constant_s (None when undamped), pole (complex),
/// kind.
#[pyfunction]
fn modes<'py>(py: Python<'py>, sys: &StateSpace) -> PyResult<Bound<'py, PyList>> {
    let inner = sys.inner.clone();
    let poles = interruptible(py, move |_| damp(&inner))?;
    let out = PyList::empty(py);
    for p in poles.into_iter().filter(|p| p.pole.im >= 0.0) {
        let d = PyDict::new(py);
        d.set_item("natural_freq_hz", p.natural_freq_hz)?;
        d.set_item("natural_freq_rad_s", p.natural_freq_rad_s)?;
        d.set_item("damping_ratio", p.damping_ratio)?;
        d.set_item("time_constant_s", p.time_constant_s)?;
        d.set_item(
            "pole",
            pyo3::types::PyComplex::from_doubles(py, p.pole.re, p.pole.im),
        )?;
        let kind = match (p.pole.im != 0.0, p.natural_freq_rad_s == 0.0) {
            (_, true) => "free",
            (true, _) => "oscillatory",
            (false, _) => "real",
        };
        d.set_item("kind", kind)?;
        out.append(d)?;
    }
    Ok(out)
}

/// RMS of every output over an ISO 8608 road at a speed: {output: float or None}. None is an
/// output the chosen route could not vouch for (never a wrong number); `tolerance` is the
/// spectral integration's relative tolerance (the CLI's default).
#[pyfunction]
#[pyo3(signature = (model, design=None, road="C", speed_m_s=20.0, independent_tracks=false, tolerance=1e-8))]
fn rms<'py>(
    py: Python<'py>,
    model: &Model,
    design: Option<&str>,
    road: &str,
    speed_m_s: f64,
    independent_tracks: bool,
    tolerance: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let class = one_class(road)?;
    check_speed(speed_m_s)?;
    let m = model.inner.clone();
    let design = design.map(String::from);
    let result = interruptible(py, move |_| {
        let m = &m;
        let sys = m.state_space(design.as_deref())?;
        // the CLI's road model: one track, or two on Robson's isotropic surface
        let road_model = if independent_tracks {
            RoadModel::Independent
        } else {
            RoadModel::default()
        };
        let exc = RoadExcitation::for_model(m, RoadSpectrum::class(class)?, speed_m_s, road_model)?;
        ride_rms(m, &sys, &exc, Method::Auto, tolerance)
    })?;
    let d = PyDict::new(py);
    for o in &result.outputs {
        d.set_item(&o.output, o.rms)?;
    }
    Ok(d)
}

/// The optimisation problem of `optimize` and `pareto`: `vary` maps a key to its `(lo, hi)`;
/// `names` are every metric the problem reads (they choose the metric groups).
#[allow(clippy::too_many_arguments)]
fn problem_of(
    model: &Model,
    vary: &Bound<'_, PyDict>,
    minimize: &str,
    names: &[&str],
    subject_to: Option<Vec<String>>,
    design: Option<&str>,
    road: &str,
    speed_m_s: f64,
    starts: usize,
    max_evaluations: usize,
    seed: u64,
    tolerance: f64,
) -> PyResult<ridelab::optimize::Problem> {
    use ridelab::model::variation::ModelTemplate;
    use ridelab::optimize::{metric_groups, Bound as KeyBound, Constraint, Problem};
    use ridelab::sweep::{MetricOptions, Sweep};
    let bounds: Vec<KeyBound> = vary
        .iter()
        .map(|(k, v)| {
            let key = k.extract::<String>()?;
            let (lo, hi) = v.extract::<(f64, f64)>()?;
            Ok(KeyBound { key, lo, hi })
        })
        .collect::<PyResult<_>>()?;
    let subject_to = subject_to
        .unwrap_or_default()
        .iter()
        .map(|c| Constraint::parse(c))
        .collect::<ridelab::Result<Vec<_>>>()
        .map_err(err)?;
    let template = ModelTemplate::new(&model.inner, &model.inner.name);
    for b in &bounds {
        template.check_key(&b.key).map_err(err)?;
    }
    let all: Vec<&str> = names
        .iter()
        .copied()
        .chain(subject_to.iter().map(|c| c.metric.as_str()))
        .collect();
    let (mut metrics, time) = metric_groups(&all);
    if time {
        return Err(Error::new_err(
            "minimize: time metrics are not offered from Python yet; use `ridelab optimize`",
        ));
    }
    if !matches!(model.inner.vehicle, ridelab::Vehicle::HalfCar(_)) {
        metrics.coupling = false;
    }
    check_speed(speed_m_s)?;
    let class = one_class(road)?;
    Ok(Problem {
        sweep: Sweep {
            template,
            keys: bounds.iter().map(|b| b.key.clone()).collect(),
            points: vec![],
            design: design.map(String::from),
            options: MetricOptions {
                metrics,
                freq_hz: ridelab::FrequencyGrid::linear(0.1, 20.0, 400)
                    .map_err(err)?
                    .freq_hz()
                    .to_vec(),
                road: RoadSpectrum::class(class).map_err(err)?,
                speed_m_s,
                road_model: RoadModel::default(),
                time: None,
            },
        },
        bounds,
        minimize: minimize.to_string(),
        subject_to,
        starts,
        max_evaluations,
        seed,
        tolerance,
    })
}

/// The design in a box of model keys that minimises one sweep metric subject to bounds on
/// others (`ridelab optimize`): `vary` maps a key to its `(lo, hi)`, `subject_to` holds
/// `"METRIC<=VALUE"` or `"METRIC>=VALUE"` strings. A dict: `status` ("confirmed", "local" or
/// "infeasible"), `keys`, `best` and `start` (values, objective, constrained metrics), `active`,
/// `starts`, `check`, `evaluations` — the JSON `ridelab optimize --format json` prints.
#[pyfunction]
#[pyo3(signature = (model, vary, minimize, subject_to=None, design=None, road="C", speed_m_s=20.0, starts=4, max_evaluations=400, seed=1, tolerance=1e-4))]
#[allow(clippy::too_many_arguments)]
fn optimize<'py>(
    py: Python<'py>,
    model: &Model,
    vary: &Bound<'py, PyDict>,
    minimize: &str,
    subject_to: Option<Vec<String>>,
    design: Option<&str>,
    road: &str,
    speed_m_s: f64,
    starts: usize,
    max_evaluations: usize,
    seed: u64,
    tolerance: f64,
) -> PyResult<Bound<'py, PyAny>> {
    let problem = problem_of(
        model,
        vary,
        minimize,
        &[minimize],
        subject_to,
        design,
        road,
        speed_m_s,
        starts,
        max_evaluations,
        seed,
        tolerance,
    )?;
    let text = interruptible(py, move |_stop| {
        let r = ridelab::optimize::optimize(&problem, &|_, _| {})?;
        serde_json::to_string(&r).map_err(ridelab::Error::from)
    })?;
    py.import("json")?.call_method1("loads", (text,))
}

/// The trade-off between two metrics (`ridelab optimize --pareto A,B --format json`): `metrics`
/// is `(A, B)`, both minimised under `subject_to`, on `points` points. A dict: `metrics`,
/// `units`, `keys`, `points` (each `values`, `objectives`, `bound`, `status`), `dominated`,
/// `evaluations`.
#[pyfunction]
#[pyo3(signature = (model, vary, metrics, points=9, subject_to=None, design=None, road="C", speed_m_s=20.0, starts=4, max_evaluations=400, seed=1, tolerance=1e-4))]
#[allow(clippy::too_many_arguments)]
fn pareto<'py>(
    py: Python<'py>,
    model: &Model,
    vary: &Bound<'py, PyDict>,
    metrics: (String, String),
    points: usize,
    subject_to: Option<Vec<String>>,
    design: Option<&str>,
    road: &str,
    speed_m_s: f64,
    starts: usize,
    max_evaluations: usize,
    seed: u64,
    tolerance: f64,
) -> PyResult<Bound<'py, PyAny>> {
    let (a, b) = metrics;
    let problem = problem_of(
        model,
        vary,
        &a,
        &[&a, &b],
        subject_to,
        design,
        road,
        speed_m_s,
        starts,
        max_evaluations,
        seed,
        tolerance,
    )?;
    let text = interruptible(py, move |_stop| {
        let r = ridelab::optimize::pareto(&problem, &b, points, &|_, _| {})?;
        serde_json::to_string(&r).map_err(ridelab::Error::from)
    })?;
    py.import("json")?.call_method1("loads", (text,))
}

/// Every combination of the `vary` values (a full grid, first key slowest), each design
/// evaluated for the metric groups named ("modes", "peaks", "rms", "coupling"): a dict of
/// columns, floats as numpy arrays, labels as lists; the varied keys come first.
#[pyfunction]
#[pyo3(signature = (model, vary, metrics=None, design=None, road="C", speed_m_s=20.0, fmin_hz=0.1, fmax_hz=20.0, points=400))]
#[allow(clippy::too_many_arguments)]
fn sweep<'py>(
    py: Python<'py>,
    model: &Model,
    vary: &Bound<'py, PyDict>,
    metrics: Option<Vec<String>>,
    design: Option<&str>,
    road: &str,
    speed_m_s: f64,
    fmin_hz: f64,
    fmax_hz: f64,
    points: usize,
) -> PyResult<Bound<'py, PyDict>> {
    use ridelab::model::variation::ModelTemplate;
    use ridelab::sweep::{evaluate_design, Cell, MetricOptions, MetricSet};
    let mut set = MetricSet {
        modes: false,
        peaks: false,
        rms: false,
        coupling: false,
    };
    for m in metrics.unwrap_or_else(|| vec!["peaks".into(), "rms".into()]) {
        match m.as_str() {
            "modes" => set.modes = true,
            "peaks" => set.peaks = true,
            "rms" => set.rms = true,
            "coupling" => set.coupling = true,
            other => {
                return Err(Error::new_err(format!(
                    "metrics = {other}: unknown metric group (modes, peaks, rms, coupling)"
                )))
            }
        }
    }
    let class = one_class(road)?;
    // the dict's order is the grid's (first key slowest)
    let vary: Vec<(String, Vec<f64>)> = vary
        .iter()
        .map(|(k, v)| Ok((k.extract::<String>()?, v.extract::<Vec<f64>>()?)))
        .collect::<PyResult<_>>()?;
    let template = ModelTemplate::new(&model.inner, &model.inner.name);
    for (key, values) in &vary {
        template.check_key(key).map_err(err)?;
        if values.is_empty() {
            return Err(Error::new_err(format!(
                "vary[{key}] = []: give at least one value"
            )));
        }
    }
    let keys: Vec<&str> = vary.iter().map(|(k, _)| k.as_str()).collect();
    ridelab::sweep::check_sweep(&model.inner, set, &keys).map_err(err)?;
    // the product of the lengths, checked: it must not wrap past 2^64 into a small number
    let total = vary
        .iter()
        .try_fold(1usize, |acc, (_, v)| acc.checked_mul(v.len()))
        .filter(|&n| n <= ridelab::sweep::MAX_SWEEP_DESIGNS)
        .ok_or_else(|| {
            Error::new_err(format!(
                "vary: the value lists ({}) give more than {} designs; give fewer values",
                vary.iter()
                    .map(|(k, v)| format!("{k}: {}", v.len()))
                    .collect::<Vec<_>>()
                    .join(", "),
                ridelab::sweep::MAX_SWEEP_DESIGNS
            ))
        })?;
    let opts = MetricOptions {
        metrics: set,
        freq_hz: ridelab::FrequencyGrid::linear(fmin_hz, fmax_hz, points)
            .map_err(err)?
            .freq_hz()
            .to_vec(),
        road: RoadSpectrum::class(class).map_err(err)?,
        speed_m_s,
        // the road model `rms` takes (one track with the rear delayed; two isotropic tracks)
        road_model: RoadModel::default(),
        time: None,
    };
    check_speed(speed_m_s)?;
    let design = design.map(String::from);
    let vary_owned = vary.clone();
    let rows = interruptible(py, move |stop| {
        use rayon::prelude::*;
        let vary = &vary_owned;
        (0..total)
            .into_par_iter()
            .map(|mut index| {
                // checked between designs: an interrupt stops the sweep
                if stop.load(Ordering::Relaxed) {
                    return Err(stopped());
                }
                let mut values = vec![0.0; vary.len()];
                for (k, (_, v)) in vary.iter().enumerate().rev() {
                    values[k] = v[index % v.len()];
                    index /= v.len();
                }
                let assignments: Vec<(&str, f64)> = vary
                    .iter()
                    .map(|(k, _)| k.as_str())
                    .zip(values.iter().copied())
                    .collect();
                let variant = template.variant(&assignments)?;
                Ok((values, evaluate_design(&variant, design.as_deref(), &opts)?))
            })
            .collect::<ridelab::Result<Vec<_>>>()
    })?;
    let out = PyDict::new(py);
    for (k, (key, _)) in vary.iter().enumerate() {
        let column: Vec<f64> = rows.iter().map(|r| r.0[k]).collect();
        out.set_item(key, column.into_pyarray(py))?;
    }
    if let Some((_, first)) = rows.first() {
        for (c, col) in first.iter().enumerate() {
            // every design has the same columns (sweep fixes them); a cell without a
            // value is NaN in a number column and "" in a label column
            let cells = || rows.iter().map(|r| r.1.get(c).map(|x| &x.value));
            if rows
                .iter()
                .any(|r| r.1.get(c).map(|x| &x.name) != Some(&col.name))
            {
                return Err(Error::new_err(format!(
                    "internal error: the designs' columns differ at {} (a bug; please report it)",
                    col.name
                )));
            }
            let text = cells().any(|v| matches!(v, Some(Cell::Text(_))));
            if text {
                let column: Vec<String> = cells()
                    .map(|v| match v {
                        Some(Cell::Text(t)) => t.clone(),
                        _ => String::new(),
                    })
                    .collect();
                out.set_item(&col.name, column)?;
            } else {
                let column: Vec<f64> = cells()
                    .map(|v| match v {
                        Some(Cell::Num(x)) => *x,
                        Some(Cell::Int(i)) => *i as f64,
                        _ => f64::NAN,
                    })
                    .collect();
                out.set_item(&col.name, column.into_pyarray(py))?;
            }
        }
    }
    Ok(out)
}

/// The library's speed rule, in this module's parameter name.
fn check_speed(speed_m_s: f64) -> PyResult<()> {
    ridelab::road::check_rms_speed(speed_m_s).map_err(|e| match e {
        ridelab::Error::InvalidArgument { value, rule, .. } => {
            Error::new_err(format!("speed_m_s = {value}: {rule}"))
        }
        other => err(other),
    })
}

fn one_class(road: &str) -> PyResult<char> {
    let mut chars = road.chars();
    match (chars.next(), chars.next()) {
        (Some(c), None) => Ok(c),
        _ => Err(Error::new_err(format!(
            "road = {road}: must be one ISO 8608 class letter A..H"
        ))),
    }
}

#[pymodule]
fn _ridelab(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Model>()?;
    m.add_class::<StateSpace>()?;
    m.add_function(wrap_pyfunction!(freqresp, m)?)?;
    m.add_function(wrap_pyfunction!(modes, m)?)?;
    m.add_function(wrap_pyfunction!(rms, m)?)?;
    m.add_function(wrap_pyfunction!(sweep, m)?)?;
    m.add_function(wrap_pyfunction!(optimize, m)?)?;
    m.add_function(wrap_pyfunction!(pareto, m)?)?;
    m.add("Error", m.py().get_type::<Error>())?;
    Ok(())
}
