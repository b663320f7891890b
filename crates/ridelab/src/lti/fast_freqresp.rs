//! The fast frequency-response engine: picks the modal path (`lti::modal`) when the eigenvector
//! basis is well conditioned and the Hessenberg path (`lti::hessenberg`) otherwise, evaluates
//! frequencies in chunks with per-chunk scratch (nothing allocates per frequency), and spreads
//! chunks over rayon's threads when the work pays for it. The reference path, one complex LU per
//! frequency, stays in `lti::freqresp` and is what the tests compare against.

use faer::c64;
use rayon::prelude::*;
use serde::Serialize;

use crate::error::{Error, Result};
use crate::lti::freqresp::{FrequencyResponse, ResponseAccuracy};
use crate::lti::hessenberg::HessenbergForm;
use crate::lti::modal::ModalForm;
use crate::lti::state_space::StateSpace;

pub use crate::lti::eigen::MODAL_CONDITION_LIMIT;

/// How a response is computed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ResponsePath {
    /// Modal if well conditioned and cheaper, else Hessenberg.
    Auto,
    /// Diagonalised A: O(n) per frequency and output-input pair (gated by κ(V) and residuals).
    Modal,
    /// Upper Hessenberg A: one O(n²) solve per frequency, any A.
    Hessenberg,
    /// A dense complex LU of jωI − A per frequency.
    Lu,
    /// The direct solve of the mechanical system, (K − ω²M + jωC) Q = (K_i + jωC_i) U: the
    /// reference wherever the system came from one (`lti::direct`).
    SecondOrder,
}

impl ResponsePath {
    /// The path's name as the CLI and JSON spell it.
    pub fn name(self) -> &'static str {
        match self {
            ResponsePath::Auto => "auto",
            ResponsePath::Modal => "modal",
            ResponsePath::Hessenberg => "hessenberg",
            ResponsePath::Lu => "lu",
            ResponsePath::SecondOrder => "second_order",
        }
    }
}

/// Whether to use rayon across frequency chunks.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Threads {
    /// Parallel when the grid is big enough to pay for it.
    Auto,
    /// One thread (e.g. inside a parallel sweep over designs).
    Single,
}

/// A factorised system, ready to be evaluated on any grid.
#[derive(Debug, Clone)]
pub enum ResponsePlan {
    /// By the modal form.
    Modal(ModalForm),
    /// By the Hessenberg form.
    Hessenberg(HessenbergForm),
}

/// Below this relative pivot the Hessenberg path looks the poles up and applies the reference
/// rule. A pivot relative to ‖jωI − H‖ is about |jω − λ|/‖A‖ for a well-conditioned eigenvalue,
/// so 1e-6 leaves six decades of margin over the 1e-12 rule.
const SUSPECT_PIVOT: f64 = 1e-6;

/// Frequencies per work item: large enough to amortise scheduling, small enough to balance.
const CHUNK: usize = crate::lti::modal::MODAL_CHUNK;

impl ResponsePlan {
    /// Factorises `sys` for `path` (`Auto` decides, `Lu` is refused: it has no plan).
    ///
    /// `Auto` rule, from a cost model calibrated on this project's benchmarks (units ≈ 0.05 ns
    /// each on the 2-core reference machine): modal ≈ 25 n³ (eigenvectors, sequential) +
    /// f·4 n n_y n_u, Hessenberg ≈ 5 n³ + f·(8 (1 + n_u) n² / threads + 4 n n_y n_u) for `f`
    /// frequencies. The modal path is tried when it is the cheaper one and kept only if
    /// κ₁(V) ≤ [`MODAL_CONDITION_LIMIT`].
    pub fn new(sys: &StateSpace, path: ResponsePath, n_freq: usize) -> Result<ResponsePlan> {
        match path {
            ResponsePath::Modal => Ok(ResponsePlan::Modal(ModalForm::new(sys)?)),
            ResponsePath::Hessenberg => Ok(ResponsePlan::Hessenberg(HessenbergForm::new(sys)?)),
            ResponsePath::Lu | ResponsePath::SecondOrder => Err(Error::Numerical(
                "the LU and second-order paths are evaluated by lti::freqresp, not planned".into(),
            )),
            ResponsePath::Auto => {
                let n = sys.n_states() as f64;
                let (ny, nu) = (sys.outputs.len() as f64, sys.inputs.len() as f64);
                let f = n_freq as f64;
                let threads = rayon::current_num_threads().max(1) as f64;
                let output = 4.0 * n * ny * nu;
                let hess_cost = 5.0 * n.powi(3) + f * (8.0 * (1.0 + nu) * n * n / threads + output);
                let modal_cost = 25.0 * n.powi(3) + f * output;
                if modal_cost <= hess_cost {
                    // ModalForm refuses itself unless κ(V), the residual and the probes agree.
                    if let Ok(m) = ModalForm::new(sys) {
                        return Ok(ResponsePlan::Modal(m));
                    }
                }
                Ok(ResponsePlan::Hessenberg(HessenbergForm::new(sys)?))
            }
        }
    }

    /// The path this plan evaluates by.
    pub fn path(&self) -> ResponsePath {
        match self {
            ResponsePlan::Modal(_) => ResponsePath::Modal,
            ResponsePlan::Hessenberg(_) => ResponsePath::Hessenberg,
        }
    }

    fn shape(sys: &StateSpace) -> (usize, usize) {
        (sys.outputs.len(), sys.inputs.len())
    }

    /// Evaluates the plan on `freq_hz` into `out` (`len × outputs × inputs`, row-major), refusing
    /// a frequency on a pole as the reference path does. Returns the accuracy evidence.
    pub fn evaluate_into(
        &self,
        sys: &StateSpace,
        freq_hz: &[f64],
        out: &mut [c64],
        threads: Threads,
    ) -> Result<ResponseAccuracy> {
        let (ny, nu) = Self::shape(sys);
        let m = ny * nu;
        assert_eq!(out.len(), freq_hz.len() * m, "output buffer size");
        let n = sys.n_states();
        let per_point = match self {
            ResponsePlan::Modal(_) => 4 * n * m,
            ResponsePlan::Hessenberg(_) => (2 + nu) * n * n,
        };
        let parallel = threads == Threads::Auto
            && freq_hz.len() > CHUNK
            && per_point * freq_hz.len() > 2_000_000;
        // Checks run inside the chunks, so they are parallel too.
        let report = match self {
            ResponsePlan::Modal(form) => {
                let pole_tol = crate::lti::freqresp::pole_tolerance(sys);
                for_each_chunk(freq_hz, out, m, parallel, |omega, o| {
                    if let Some(k) = omega
                        .iter()
                        .position(|&w| form.distance_to_poles(w) <= pole_tol)
                    {
                        return ChunkReport::pole(k);
                    }
                    let mut acc = vec![0.0; form.scratch_len()];
                    if form.evaluate_into(omega, o, &mut acc) {
                        ChunkReport::CLEAN
                    } else {
                        ChunkReport::checked(o, m, f64::INFINITY)
                    }
                })
            }
            ResponsePlan::Hessenberg(form) => {
                let r = for_each_chunk(freq_hz, out, m, parallel, |omega, o| {
                    let mut work = form.workspace();
                    form.evaluate_into(omega, o, &mut work);
                    ChunkReport::checked(o, m, work.min_relative_pivot)
                });
                // A small pivot means jω may be near an eigenvalue: then the reference path's
                // rule decides (|jω − λ| ≤ 1e-12 (1 + ‖A‖max) refuses), so the paths agree.
                if r.min_pivot <= SUSPECT_PIVOT || r.first_nonfinite.is_some() {
                    crate::lti::freqresp::refuse_poles_on_grid(sys, freq_hz)?;
                }
                r
            }
        };
        if let Some(k) = report.first_pole {
            return Err(pole_on_grid(sys, freq_hz[k]));
        }
        if let Some(k) = report.first_nonfinite {
            return Err(Error::Numerical(format!(
                "non-finite response at {} Hz on the {} path",
                freq_hz[k],
                self.path().name()
            )));
        }
        let min_pivot = matches!(self, ResponsePlan::Hessenberg(_)).then_some(report.min_pivot);
        Ok(match self {
            ResponsePlan::Modal(form) => ResponseAccuracy {
                path: ResponsePath::Modal,
                max_relative_residual: form.eigen_residual,
                eigenvector_condition: Some(form.eigenvector_condition),
                min_relative_pivot: None,
            },
            ResponsePlan::Hessenberg(form) => ResponseAccuracy {
                path: ResponsePath::Hessenberg,
                max_relative_residual: form.reduction_residual,
                eigenvector_condition: None,
                min_relative_pivot: min_pivot,
            },
        })
    }
}

/// What one chunk of frequencies found; indices are frequency indices.
#[derive(Debug, Clone, Copy)]
struct ChunkReport {
    min_pivot: f64,
    first_pole: Option<usize>,
    first_nonfinite: Option<usize>,
}

impl ChunkReport {
    fn pole(k: usize) -> ChunkReport {
        ChunkReport {
            min_pivot: f64::INFINITY,
            first_pole: Some(k),
            first_nonfinite: None,
        }
    }

    fn checked(out: &[c64], m: usize, min_pivot: f64) -> ChunkReport {
        ChunkReport {
            min_pivot,
            first_pole: None,
            first_nonfinite: out
                .iter()
                .position(|z| !is_finite(*z))
                .map(|i| i / m.max(1)),
        }
    }

    fn offset(self, by: usize) -> ChunkReport {
        ChunkReport {
            first_pole: self.first_pole.map(|k| k + by),
            first_nonfinite: self.first_nonfinite.map(|k| k + by),
            ..self
        }
    }

    fn merge(self, other: ChunkReport) -> ChunkReport {
        let first = |a: Option<usize>, b: Option<usize>| match (a, b) {
            (Some(x), Some(y)) => Some(x.min(y)),
            (x, y) => x.or(y),
        };
        ChunkReport {
            min_pivot: self.min_pivot.min(other.min_pivot),
            first_pole: first(self.first_pole, other.first_pole),
            first_nonfinite: first(self.first_nonfinite, other.first_nonfinite),
        }
    }

    const CLEAN: ChunkReport = ChunkReport {
        min_pivot: f64::INFINITY,
        first_pole: None,
        first_nonfinite: None,
    };
}

/// Runs `eval(omega_rad_s, out_chunk)` over chunks of [`CHUNK`] frequencies, on rayon's threads
/// if `parallel`; scratch is per chunk, never per frequency. Reports are merged in grid order.
fn for_each_chunk<F>(
    freq_hz: &[f64],
    out: &mut [c64],
    m: usize,
    parallel: bool,
    eval: F,
) -> ChunkReport
where
    F: Fn(&[f64], &mut [c64]) -> ChunkReport + Sync,
{
    let run = |(c, (fs, o)): (usize, (&[f64], &mut [c64]))| {
        let omega: Vec<f64> = fs.iter().map(|f| 2.0 * std::f64::consts::PI * f).collect();
        eval(&omega, o).offset(c * CHUNK)
    };
    if parallel {
        freq_hz
            .par_chunks(CHUNK)
            .zip(out.par_chunks_mut(CHUNK * m))
            .enumerate()
            .map(run)
            .reduce(|| ChunkReport::CLEAN, ChunkReport::merge)
    } else {
        freq_hz
            .chunks(CHUNK)
            .zip(out.chunks_mut(CHUNK * m))
            .enumerate()
            .map(run)
            .fold(ChunkReport::CLEAN, ChunkReport::merge)
    }
}

fn is_finite(z: c64) -> bool {
    z.re.is_finite() && z.im.is_finite()
}

fn pole_on_grid(sys: &StateSpace, f: f64) -> Error {
    let w = 2.0 * std::f64::consts::PI * f;
    let nearest = sys.poles().ok().and_then(|p| {
        p.into_iter().min_by(|a, b| {
            let da = (c64::new(0.0, w) - a).norm();
            let db = (c64::new(0.0, w) - b).norm();
            da.total_cmp(&db)
        })
    });
    match nearest {
        Some(p) => Error::PoleOnGrid {
            freq_hz: f,
            pole_re: p.re,
            pole_im: p.im,
        },
        None => Error::Numerical(format!("jωI − A is singular at {f} Hz")),
    }
}

/// The frequency response on the chosen path (`Lu` = the reference `lti::freqresp`).
pub fn freqresp_with(
    sys: &StateSpace,
    freq_hz: &[f64],
    path: ResponsePath,
) -> Result<FrequencyResponse> {
    if let Some(reference) = reference_route(sys, path)? {
        return reference.response(freq_hz);
    }
    // H is the same in any coordinates; a stiff model is evaluated in the well-scaled ones.
    let scaled = crate::lti::scaling::coordinates_for_stiff(sys).map(|s| s.apply(sys));
    let sys = scaled.as_ref().unwrap_or(sys);
    let plan = ResponsePlan::new(sys, path, freq_hz.len())?;
    check_forced_path(sys, &plan, freq_hz)?;
    let (ny, nu) = ResponsePlan::shape(sys);
    let mut values = vec![c64::new(0.0, 0.0); freq_hz.len() * ny * nu];
    let accuracy = plan.evaluate_into(sys, freq_hz, &mut values, Threads::Auto)?;
    Ok(FrequencyResponse::from_parts(
        sys, freq_hz, accuracy, values,
    ))
}

/// What the Hessenberg path promises on a model file's vehicle: this fraction of the largest
/// response in the output's unit.
pub const HESSENBERG_TOLERANCE: f64 = 1e-4;

/// A Hessenberg plan on a system that carries its second-order form (a model file's vehicle,
/// where the path was asked for by name) is checked before anything is delivered: at up to 8
/// frequencies of the grid and at the damped frequency of every mode inside it, against the
/// direct second-order solve. Off by more than [`HESSENBERG_TOLERANCE`] of the largest response
/// in the output's unit, the path is refused with where and by how much (random lightly damped
/// vehicles: 6e-4 leaked into a channel no input reaches); `auto` answers such a model.
fn check_forced_path(sys: &StateSpace, plan: &ResponsePlan, freq_hz: &[f64]) -> Result<()> {
    let (ResponsePlan::Hessenberg(_), Some(_)) = (plan, &sys.second_order) else {
        return Ok(());
    };
    if freq_hz.is_empty() {
        return Ok(());
    }
    // a grid point on a pole is refused by the one pole rule, before any probing
    crate::lti::freqresp::refuse_poles_on_grid(sys, freq_hz)?;
    let (lo, hi) = freq_hz
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(a, b), &f| (a.min(f), b.max(f)));
    let last = freq_hz.len() - 1;
    let mut probes: Vec<f64> = (0..8).map(|k| freq_hz[k * last / 7]).collect();
    probes.extend(
        sys.poles()?
            .iter()
            .map(|p| p.im / std::f64::consts::TAU)
            .filter(|&f| f > 0.0 && (lo..=hi).contains(&f))
            // beside a mode with (almost) no damping, not on it
            .filter(|&f| crate::lti::freqresp::refuse_poles_on_grid(sys, &[f]).is_ok()),
    );
    probes.sort_by(f64::total_cmp);
    probes.dedup();
    let (ny, nu) = ResponsePlan::shape(sys);
    let mut got = vec![c64::new(0.0, 0.0); probes.len() * ny * nu];
    plan.evaluate_into(sys, &probes, &mut got, Threads::Single)?;
    let want = crate::lti::freqresp::PreparedResponse::new(sys)?.values(&probes)?;
    let at = |v: &[c64], k: usize, i: usize, j: usize| v[(k * ny + i) * nu + j];
    // the largest response of each unit over the probes (an output nothing reaches is judged
    // against its unit's)
    let unit_of = |i: usize| sys.outputs[i].unit.to_string();
    let mut scale: Vec<(String, f64)> = Vec::new();
    for i in 0..ny {
        let m = (0..probes.len())
            .flat_map(|k| (0..nu).map(move |j| (k, j)))
            .map(|(k, j)| at(&want, k, i, j).norm())
            .fold(0.0, f64::max);
        match scale.iter_mut().find(|(u, _)| *u == unit_of(i)) {
            Some((_, s)) => *s = s.max(m),
            None => scale.push((unit_of(i), m)),
        }
    }
    let any = scale.iter().map(|(_, s)| *s).fold(0.0, f64::max);
    for (k, &f) in probes.iter().enumerate() {
        for i in 0..ny {
            let unit = unit_of(i);
            let s = scale
                .iter()
                .find(|(u, _)| *u == unit)
                .map_or(any, |(_, s)| if *s > 0.0 { *s } else { any });
            for j in 0..nu {
                let off = (at(&got, k, i, j) - at(&want, k, i, j)).norm();
                if off > HESSENBERG_TOLERANCE * s {
                    let how = if s > 0.0 {
                        format!("is off by {:.1e} of the largest {unit} response", off / s)
                    } else {
                        format!("gives {off:.2e} {unit} where every response is 0")
                    };
                    return Err(Error::argument(
                        "path",
                        "hessenberg",
                        format!(
                            "{how} at {f:.4e} Hz ({} per {}) against the second-order solve, \
                             above the {HESSENBERG_TOLERANCE:.0e} it promises: the auto path \
                             answers this model",
                            sys.outputs[i].name, sys.inputs[j].name,
                        ),
                    ));
                }
            }
        }
    }
    Ok(())
}

/// The per-frequency LU route `path` asks for, prepared: `Lu` (the state-space LU),
/// `SecondOrder` (refused for a system without a mechanical origin), and `Auto` wherever the
/// system carries its second-order form — the direct solve is both the accurate route (no
/// cancellation of a feedthrough against C(jωI − A)⁻¹B at low frequency, no M⁻¹) and, at a
/// vehicle's size, a cheap one (a DOF-sized LU). `None`: a fast plan evaluates it.
fn reference_route(
    sys: &StateSpace,
    path: ResponsePath,
) -> Result<Option<crate::lti::freqresp::PreparedResponse>> {
    use crate::lti::freqresp::PreparedResponse;
    match path {
        ResponsePath::Lu => Ok(Some(PreparedResponse::state_space_lu(sys)?)),
        ResponsePath::SecondOrder if sys.second_order.is_none() => Err(Error::argument(
            "path",
            "second_order",
            "needs a system realised from a mechanical model (this one was built from \
             matrices or closed by feedback): use auto, hessenberg, modal or lu",
        )),
        ResponsePath::SecondOrder => Ok(Some(PreparedResponse::new(sys)?)),
        ResponsePath::Auto if sys.second_order.is_some() => Ok(Some(PreparedResponse::new(sys)?)),
        _ => Ok(None),
    }
}

/// Frequencies per block of [`freqresp_blocks`]: 16 chunks, enough for every thread.
pub const STREAM_BLOCK: usize = 16 * CHUNK;

/// The response on `freq_hz` delivered block by block (at most [`STREAM_BLOCK`] frequencies
/// each, fewer when a block would not fit the memory budget), so that an output of any length needs memory for one block: the system is factorised
/// once and `emit(block_freq_hz, values)` receives each block's values (row-major
/// `[frequency][output][input]`) in grid order; it returns `false` to stop early (a reader
/// went away). Every frequency is checked against the poles before the first block, so a grid
/// point on a pole is refused before anything is emitted. Returns the accuracy evidence over
/// all blocks (the worst of each measure).
pub fn freqresp_blocks<F>(
    sys: &StateSpace,
    freq_hz: &[f64],
    path: ResponsePath,
    mut emit: F,
) -> Result<ResponseAccuracy>
where
    F: FnMut(&[f64], &[c64]) -> Result<bool>,
{
    crate::budget::check_bytes(
        &format!(
            "the working copies of a system of {} states, {} outputs and {} inputs",
            sys.n_states(),
            sys.outputs.len(),
            sys.inputs.len()
        ),
        working_set_bytes(sys),
    )?;
    let scaled = crate::lti::scaling::coordinates_for_stiff(sys).map(|s| s.apply(sys));
    let sys = scaled.as_ref().unwrap_or(sys);
    crate::lti::freqresp::refuse_poles_on_grid(sys, freq_hz)?;
    let reference = reference_route(sys, path)?;
    let plan = match &reference {
        Some(_) => None,
        None => Some(ResponsePlan::new(sys, path, freq_hz.len())?),
    };
    if let Some(p) = &plan {
        check_forced_path(sys, p, freq_hz)?;
    }
    let (ny, nu) = ResponsePlan::shape(sys);
    // A block's values, and what the caller makes of one frequency at a time, fit in the
    // memory budget: a wide model gets shorter blocks, not an abort. A frequency's CSV text is
    // up to three times its values and a growing string holds up to twice its text: six.
    let per_freq = 16 * ny * nu;
    let fits = (crate::budget::memory_limit_bytes() / per_freq as f64 - 6.0).max(0.0) as usize;
    if fits == 0 {
        crate::budget::check_bytes(
            &format!("one frequency of {ny} outputs x {nu} inputs (with its text)"),
            7 * per_freq,
        )?;
    }
    let block_len = STREAM_BLOCK.min(fits.max(1));
    // one buffer for every block: the plan writes into it, the reference route appends to it
    let mut values: Vec<c64> = Vec::with_capacity(block_len.min(freq_hz.len()) * ny * nu);
    let mut worst: Option<ResponseAccuracy> = None;
    for block in freq_hz.chunks(block_len) {
        values.clear();
        let accuracy = match &plan {
            Some(p) => {
                values.resize(block.len() * ny * nu, c64::new(0.0, 0.0));
                p.evaluate_into(sys, block, &mut values, Threads::Auto)?
            }
            None => reference
                .as_ref()
                .expect("a block without a plan has a reference route")
                .response_into(block, &mut values)?,
        };
        worst = Some(match worst {
            None => accuracy,
            Some(w) => w.worst(accuracy),
        });
        if !emit(block, &values)? {
            break;
        }
    }
    worst.ok_or_else(|| Error::argument("freq_hz", "[]", "needs at least one frequency"))
}

/// What a streamed response holds whatever its grid, over the system itself: two copies of
/// the system (the scaled coordinates, and the prepared route's own), the route's complex
/// input and output matrices, and its per-frequency buffers (an output row per DOF and per
/// input, twice over for the refinement). For the widest legal model (240 states, 4096
/// outputs, 64 inputs) about 90 MB; 70 MB measured.
fn working_set_bytes(sys: &StateSpace) -> usize {
    let (n, ny, nu) = (sys.n_states(), sys.outputs.len(), sys.inputs.len());
    let state_space = 8 * (n * n + n * nu + ny * n + 2 * ny * nu);
    let (second_order, nd) = match &sys.second_order {
        Some(f) => {
            let nd = f.n_dofs();
            (
                8 * (3 * nd * nd + 2 * nd * nu + 3 * ny * nd + 2 * ny * nu),
                nd,
            )
        }
        None => (0, n),
    };
    let complex_io = 16 * (n * nu + ny * n);
    let buffers = 2 * 16 * (ny * nd + 2 * ny * nu + 3 * nd * nu);
    2 * (state_space + second_order) + complex_io + buffers
}

/// The frequency response on the automatically chosen fast path.
pub fn freqresp_fast(sys: &StateSpace, freq_hz: &[f64]) -> Result<FrequencyResponse> {
    freqresp_with(sys, freq_hz, ResponsePath::Auto)
}
