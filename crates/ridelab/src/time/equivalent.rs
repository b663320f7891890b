//! Equivalent transmissibility of a nonlinear or switched suspension: drive one road input with a
//! harmonic at each frequency, let the transient die, and take output/input amplitude over whole
//! periods — the fundamental (by a one-bin DFT), the peak ((max − min)/2) and the RMS. For a
//! linear system all three equal |H(jω)|; the linear transmissibility lives in
//! `analysis::transmissibility`.
//!
//! How long to settle is measured, not assumed: the run is cut into blocks of whole periods, and
//! it stops once the change from block to block, extrapolated as the geometric tail it is for a
//! decaying transient, says less than the tolerance is left in every ratio.

use rayon::prelude::*;
use serde::Serialize;

use crate::channel::Channel;
use crate::error::{Error, Result};
use crate::lti::StateSpace;
use crate::model::Model;
use crate::time::control::ControllerSpec;
use crate::time::controlled::ControlledVehicle;
use crate::time::response::{SolverStats, TimeSink};
use crate::time::scenario::{simulate_system_into, Suspension};
use crate::time::RoadSignal;

/// What a harmonic test drives: a linear system, or a closed loop with its controller.
#[allow(clippy::large_enum_variant)] // one per test, built once
enum Runner {
    Linear(StateSpace),
    Controlled(ControlledVehicle),
}

/// How long each frequency's transient is given.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Settle {
    /// Blocks of whole periods, each at least [`BLOCK_S`] long, until the transient left in
    /// every ratio is estimated below `tolerance` × the ratio (or 1e-6 absolute), for at most
    /// `max_s`; the last block is the one measured.
    Converged {
        /// Relative transient left in each ratio.
        tolerance: f64,
        /// The longest settling allowed, s; a frequency still moving then is flagged.
        max_s: f64,
    },
    /// At least `settle_s` and 10 periods, then [`HarmonicTest::periods`] periods measured.
    Fixed {
        /// Seconds of settling.
        settle_s: f64,
    },
}

impl Settle {
    /// The relative tolerance of a converged test; `None` for a fixed settle.
    pub fn tolerance(&self) -> Option<f64> {
        match *self {
            Settle::Converged { tolerance, .. } => Some(tolerance),
            Settle::Fixed { .. } => None,
        }
    }
}

/// A converged test's blocks span at least this, s: long enough to average the controller's
/// sampling against the period, short enough that a block-to-block change is a large share of
/// the transient (e^(−σ·0.5 s) ≈ 0.4 for the slowest body modes, σ ≈ 2 s⁻¹).
pub const BLOCK_S: f64 = 0.5;

/// Ratios below this (output units per metre of road) count as zero when judging convergence.
pub const CONVERGENCE_FLOOR: f64 = 1e-6;

/// How each frequency is run.
#[derive(Debug, Clone, Copy)]
pub struct HarmonicTest {
    /// The road amplitude X, m.
    pub amp_m: f64,
    /// Which road input is driven (0 = front / the only wheel); the others stay flat.
    pub input: usize,
    /// How long the transient is given.
    pub settle: Settle,
    /// Whole periods measured after a fixed settle ([`Settle::Fixed`]).
    pub periods: usize,
    /// Samples per period (the DFT bin is exact for harmonics below half of this).
    pub samples_per_period: usize,
    /// Run a controller through the adaptive integrator even where it could be stepped exactly
    /// (a second route: a linear law's test must then lie on its closed-loop |H|).
    pub integrate: bool,
    /// Integrate a loop that names stiff states (the MR damper) with the Rosenbrock-W scheme at
    /// [`HarmonicTest::stiff_rtol`]; false: Dormand–Prince at its default rtol 1e-7 (a second
    /// route, about 3.5× slower for the MR car).
    pub stiff_scheme: bool,
}

impl Default for HarmonicTest {
    fn default() -> Self {
        HarmonicTest {
            amp_m: 0.025,
            input: 0,
            settle: Settle::Converged {
                tolerance: 1e-3,
                max_s: 40.0,
            },
            periods: 4,
            samples_per_period: 200,
            integrate: false,
            stiff_scheme: true,
        }
    }
}

impl HarmonicTest {
    /// Refuses a test that cannot be run as asked, naming the field, the value and the rule
    /// ([`equivalent_transmissibility`] and [`check_size`] call it first).
    ///
    /// # Errors
    /// [`Error::InvalidArgument`] for an amplitude that is not a positive number of metres up
    /// to 1000, a negative or non-finite settle, a tolerance outside (0, 1), a longest settle
    /// that is not positive, no whole period measured, or fewer than 4 samples per period.
    pub fn check(&self) -> Result<()> {
        let bad = |name: &str, v: f64, rule: &str| Err(Error::argument(name, v, rule));
        if !(self.amp_m.is_finite() && self.amp_m > 0.0 && self.amp_m <= 1e3) {
            return bad(
                "`amp_m`",
                self.amp_m,
                "must be a positive number of metres, at most 1000",
            );
        }
        match self.settle {
            Settle::Fixed { settle_s } if !(settle_s.is_finite() && settle_s >= 0.0) => {
                return bad(
                    "`settle.settle_s`",
                    settle_s,
                    "must be zero or a positive number of seconds",
                )
            }
            Settle::Converged { tolerance, .. }
                if !(tolerance.is_finite() && tolerance > 0.0 && tolerance < 1.0) =>
            {
                return bad(
                    "`settle.tolerance`",
                    tolerance,
                    "must be a relative tolerance in (0, 1), e.g. 1e-3",
                )
            }
            Settle::Converged { max_s, .. } if !(max_s.is_finite() && max_s > 0.0) => {
                return bad(
                    "`settle.max_s`",
                    max_s,
                    "must be a positive number of seconds",
                )
            }
            _ => {}
        }
        if self.periods == 0 {
            return bad("`periods`", 0.0, "must be at least one whole period");
        }
        if self.samples_per_period < 4 {
            return bad(
                "`samples_per_period`",
                self.samples_per_period as f64,
                "must be at least 4 (the fundamental below half the sampling rate)",
            );
        }
        Ok(())
    }

    /// The relative integration tolerance of a stiff loop's runs (the Rosenbrock-W scheme): a
    /// tenth of the settling tolerance, at most 1e-4 (the MR car's 21 report frequencies then
    /// lie within 8e-7 of Dormand–Prince at rtol 1e-10), 1e-7 under a fixed settle.
    pub fn stiff_rtol(&self) -> f64 {
        self.settle
            .tolerance()
            .map_or(1e-7, |t| (0.1 * t).clamp(1e-10, 1e-4))
    }

    /// Periods per block at `f` Hz, and the blocks one run may need (the first `skip` periods of
    /// a fixed settle are not measured).
    fn plan(&self, f: f64) -> Plan {
        let period = 1.0 / f;
        match self.settle {
            Settle::Converged { max_s, .. } => {
                let block_periods = (BLOCK_S / period).ceil().max(1.0) as usize;
                let block_s = block_periods as f64 * period;
                Plan {
                    skip_periods: 0,
                    block_periods,
                    max_blocks: (max_s / block_s).ceil() as usize + 1,
                }
            }
            Settle::Fixed { settle_s } => Plan {
                skip_periods: (settle_s / period).ceil().max(10.0) as usize,
                block_periods: self.periods,
                max_blocks: 1,
            },
        }
    }
}

/// One frequency's run, in whole periods.
#[derive(Debug, Clone, Copy)]
struct Plan {
    skip_periods: usize,
    block_periods: usize,
    max_blocks: usize,
}

impl Plan {
    fn periods(&self) -> usize {
        self.skip_periods + self.block_periods * self.max_blocks
    }
}

/// One output's equivalent transmissibility on a grid.
#[derive(Debug, Clone, Serialize)]
pub struct EquivalentCurve {
    /// The output.
    pub output: String,
    /// |fundamental of y| / X.
    pub fundamental: Vec<f64>,
    /// (max − min)/2 / X.
    pub peak: Vec<f64>,
    /// RMS(y) / (X/√2).
    pub rms: Vec<f64>,
}

/// The harmonic tests of a (nonlinear) controlled car on a grid: its equivalent |H|.
#[derive(Debug, Clone, Serialize)]
#[non_exhaustive]
pub struct EquivalentTransmissibility {
    /// The test frequencies, Hz.
    pub freq_hz: Vec<f64>,
    /// The road amplitude, m.
    pub amp_m: f64,
    /// The relative transient allowed in each ratio (a converged test; absent for a fixed one).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tolerance: Option<f64>,
    /// One curve per output.
    pub curves: Vec<EquivalentCurve>,
    /// Per frequency: how it settled.
    pub settling: Vec<Settling>,
    /// How the runs were integrated, summed over frequencies (absent for exact stepping).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub solver: Option<HarmonicSolver>,
}

/// The integrator behind a harmonic test, and what its runs cost together.
#[derive(Debug, Clone, Serialize)]
pub struct HarmonicSolver {
    /// The scheme (`solver_stats.method` of a single run).
    pub method: &'static str,
    /// Its relative tolerance.
    pub rtol: f64,
    /// How many of the frequencies it integrated (the others were stepped exactly: their grid
    /// met the controller's samples).
    pub integrated_runs: usize,
    /// Steps kept, over all frequencies.
    pub accepted_steps: usize,
    /// Steps retried smaller.
    pub rejected_steps: usize,
    /// Right-hand-side evaluations.
    pub rhs_evaluations: usize,
}

/// How one frequency's run settled and what was measured.
#[derive(Debug, Clone, Serialize)]
#[non_exhaustive]
pub struct Settling {
    /// When the measured periods began, s.
    pub settle_s: f64,
    /// How long was measured, s.
    pub measured_s: f64,
    /// The transient estimated left in the measured ratios, relative to each (the largest over
    /// outputs and ratios); absent, with `reason`, where it could not be estimated.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub transient_estimate: Option<f64>,
    /// Whether the estimate met the tolerance (a converged test only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub converged: Option<bool>,
    /// Why there is no estimate, or why it is above the tolerance.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reason: Option<String>,
}

impl EquivalentTransmissibility {
    /// One sentence on how the runs settled, for a report.
    pub fn protocol(&self) -> String {
        let (lo, hi) = self
            .settling
            .iter()
            .fold((f64::INFINITY, 0.0f64), |(a, b), s| {
                (a.min(s.settle_s), b.max(s.settle_s))
            });
        let Some(tol) = self.tolerance else {
            return format!("a fixed settle of {lo:.1}–{hi:.1} s, then whole periods measured");
        };
        let worst = self
            .settling
            .iter()
            .filter_map(|s| s.transient_estimate)
            .fold(0.0, f64::max);
        let unsettled = self.unconverged_hz();
        let verdict = if unsettled.is_empty() {
            format!("every frequency settled, the largest estimate {worst:.0e}")
        } else {
            format!(
                "not settled at {} Hz (see `settling` in the data)",
                unsettled
                    .iter()
                    .map(|f| f.to_string())
                    .collect::<Vec<_>>()
                    .join(", ")
            )
        };
        let integrated = match &self.solver {
            Some(s) => format!(
                "; {} integrated by {} at rtol {:.0e}",
                if s.integrated_runs == self.freq_hz.len() {
                    "every run".to_string()
                } else {
                    format!(
                        "{} of {} runs (the others stepped exactly)",
                        s.integrated_runs,
                        self.freq_hz.len()
                    )
                },
                match s.method {
                    "rosenbrock-w-ros34pw2" =>
                        "the Rosenbrock-W scheme ROS34PW2 (linearly implicit in the stiff states)",
                    _ => "Dormand–Prince 5(4)",
                },
                s.rtol
            ),
            None => String::new(),
        };
        format!(
            "each run settled until the transient left in every ratio was estimated below {tol:.0e} \
             of it, from block-to-block changes over blocks of whole periods of at least {BLOCK_S} s, \
             and the last block measured: {lo:.1}–{hi:.1} s of settling, {verdict}{integrated}"
        )
    }

    /// The frequencies whose transient had not met the tolerance by the longest settle.
    pub fn unconverged_hz(&self) -> Vec<f64> {
        self.freq_hz
            .iter()
            .zip(&self.settling)
            .filter(|(_, s)| s.converged == Some(false))
            .map(|(f, _)| *f)
            .collect()
    }
}

/// Runs the harmonic test at every frequency (in parallel) for the named outputs.
pub fn equivalent_transmissibility(
    model: &Model,
    suspension: &Suspension,
    outputs: &[&str],
    freq_hz: &[f64],
    test: &HarmonicTest,
) -> Result<EquivalentTransmissibility> {
    test.check()?;
    if let Some(f) = freq_hz.iter().find(|f| !(f.is_finite() && **f > 0.0)) {
        return Err(Error::argument(
            "freq_hz",
            f,
            "equivalent transmissibility needs frequencies > 0",
        ));
    }
    let linear = model.state_space(None)?;
    let n_inputs = linear.inputs.len();
    check_size(&linear, freq_hz, test)?;
    // the system or closed loop is built once; each frequency only changes its roads
    let runner = match suspension {
        Suspension::Design(Some(d)) => Runner::Linear(model.state_space(Some(d))?),
        Suspension::Design(None) | Suspension::Controller(ControllerSpec::Passive) => {
            Runner::Linear(linear)
        }
        Suspension::Controller(spec) => Runner::Controlled(ControlledVehicle::new(
            model,
            spec,
            vec![RoadSignal::Flat; n_inputs],
        )?),
    };
    let names: Vec<String> = outputs.iter().map(|s| s.to_string()).collect();
    let runs: Vec<(Measured, SolverStats, Option<f64>)> = freq_hz
        .par_iter()
        .map(|&f| {
            let plan = test.plan(f);
            let dt = 1.0 / (f * test.samples_per_period as f64);
            let time_s: Vec<f64> = (0..=plan.periods() * test.samples_per_period)
                .map(|k| k as f64 * dt)
                .collect();
            let mut roads = vec![RoadSignal::Flat; n_inputs];
            roads[test.input] = RoadSignal::Sine {
                amp_m: test.amp_m,
                freq_hz: f,
                phase_rad: 0.0,
                start_s: 0.0,
            };
            let mut sink = PeriodBlocks::new(f, test, plan);
            let mut rtol = None;
            match &runner {
                Runner::Linear(sys) => {
                    simulate_system_into(sys, &roads, &time_s, &names, &mut sink)?
                }
                Runner::Controlled(cv) => {
                    let cv = cv.with_roads(roads)?;
                    if !test.integrate && cv.exact_schedule_for(&time_s).is_ok() {
                        cv.simulate_exact_into(&time_s, &names, &mut sink)?
                    } else {
                        let tol = cv
                            .stiff_tolerances(test.stiff_rtol())
                            .filter(|_| test.stiff_scheme);
                        rtol = Some(tol.as_ref().map_or(1e-7, |t| t.rtol));
                        cv.simulate_integrated_into(&time_s, tol, &names, &mut sink)?
                    }
                }
            }
            let stats = sink.stats;
            Ok((sink.result()?, stats, rtol))
        })
        .collect::<Result<Vec<_>>>()?;
    let solver = runs.iter().find_map(|(_, stats, rtol)| {
        rtol.map(|rtol| HarmonicSolver {
            method: stats.method,
            rtol,
            integrated_runs: runs.iter().filter(|r| r.2.is_some()).count(),
            accepted_steps: runs.iter().map(|r| r.1.accepted_steps).sum(),
            rejected_steps: runs.iter().map(|r| r.1.rejected_steps).sum(),
            rhs_evaluations: runs.iter().map(|r| r.1.rhs_evaluations).sum(),
        })
    });
    let runs: Vec<Measured> = runs.into_iter().map(|r| r.0).collect();
    let curves = outputs
        .iter()
        .enumerate()
        .map(|(i, name)| EquivalentCurve {
            output: name.to_string(),
            fundamental: runs.iter().map(|r| r.ratios[i][0]).collect(),
            peak: runs.iter().map(|r| r.ratios[i][1]).collect(),
            rms: runs.iter().map(|r| r.ratios[i][2]).collect(),
        })
        .collect();
    Ok(EquivalentTransmissibility {
        freq_hz: freq_hz.to_vec(),
        amp_m: test.amp_m,
        tolerance: test.settle.tolerance(),
        curves,
        settling: runs.into_iter().map(|r| r.settling).collect(),
        solver,
    })
}

/// A relative block-to-block change this small is rounding, not a transient (about 500 ε).
const ROUNDING_CHANGE: f64 = 1e-13;

/// The decay estimate compares windows of blocks spanning at least this, s.
const WINDOW_S: f64 = 1.5;
/// A non-settling response is averaged over this many blocks (2 s of at least [`BLOCK_S`]).
const STALL_BLOCKS: usize = 4;
/// Changes whose envelope shrank by less than this factor from one window to the next have
/// stopped decaying: a transient at the slowest body modes' σ ≈ 1.5 s⁻¹ shrinks by
/// e^(−1.5·1.5) ≈ 0.1 over a window.
const STALL_RATIO: f64 = 0.5;
/// No response is judged non-settling before this, s (a young transient beats too).
const STALL_AFTER_S: f64 = 6.0;

/// The largest change of any ratio from `was` to `now`, relative to the output's largest ratio
/// (at least [`CONVERGENCE_FLOOR`]).
fn relative_change(now: &[[f64; 3]], was: &[[f64; 3]]) -> f64 {
    now.iter()
        .zip(was)
        .flat_map(|(n, w)| {
            let scale = n.iter().fold(CONVERGENCE_FLOOR, |m, v| m.max(v.abs()));
            (0..3).map(move |j| (n[j] - w[j]).abs() / scale)
        })
        .fold(0.0, f64::max)
}

/// One frequency's outcome: per output [fundamental, peak, RMS] ratios of the measured block.
struct Measured {
    ratios: Vec<[f64; 3]>,
    settling: Settling,
}

/// Takes a harmonic run's samples, block by block of whole periods, and ends the run once the
/// transient is judged gone ([`Settle`]).
struct PeriodBlocks {
    omega: f64,
    amp_m: f64,
    dt: f64,
    tolerance: Option<f64>,
    skip: usize,
    block: usize,
    max_blocks: usize,
    /// The next sample's index.
    k: usize,
    /// Per output: Σ y cos ωt, Σ y sin ωt, min, max, Σ y² over the current block.
    sums: Vec<[f64; 5]>,
    blocks_done: usize,
    /// The last [`STALL_BLOCKS`] blocks' ratios, newest last.
    last: Vec<Vec<[f64; 3]>>,
    /// Every block-to-block change (relative), newest last.
    changes: Vec<f64>,
    done: Option<Measured>,
    /// What the run cost (an integrated run's).
    stats: SolverStats,
}

impl PeriodBlocks {
    fn new(f: f64, test: &HarmonicTest, plan: Plan) -> Self {
        PeriodBlocks {
            omega: 2.0 * std::f64::consts::PI * f,
            amp_m: test.amp_m,
            dt: 1.0 / (f * test.samples_per_period as f64),
            tolerance: test.settle.tolerance(),
            skip: plan.skip_periods * test.samples_per_period,
            block: plan.block_periods * test.samples_per_period,
            max_blocks: plan.max_blocks,
            k: 0,
            sums: Vec::new(),
            blocks_done: 0,
            last: Vec::new(),
            changes: Vec::new(),
            done: None,
            stats: SolverStats::default(),
        }
    }

    fn reset_sums(&mut self) {
        for s in &mut self.sums {
            *s = [0.0, 0.0, f64::INFINITY, f64::NEG_INFINITY, 0.0];
        }
    }

    /// Closes the block that just ended; true when the run can stop.
    fn close_block(&mut self) -> bool {
        let n = self.block as f64;
        let ratios: Vec<[f64; 3]> = self
            .sums
            .iter()
            .map(|&[re, im, lo, hi, sq]| {
                [
                    2.0 * re.hypot(im) / n / self.amp_m,
                    0.5 * (hi - lo) / self.amp_m,
                    (sq / n).sqrt() / (self.amp_m / std::f64::consts::SQRT_2),
                ]
            })
            .collect();
        self.blocks_done += 1;
        let block_s = self.block as f64 * self.dt;
        let end_s = (self.skip as f64 * self.dt) + self.blocks_done as f64 * block_s;
        if let Some(prev) = self.last.last() {
            self.changes.push(relative_change(&ratios, prev));
        }
        self.last.push(ratios);
        if self.last.len() > STALL_BLOCKS {
            self.last.remove(0);
        }
        let settle_s = end_s - block_s;
        let Some(tol) = self.tolerance else {
            return self.finish_with(Settling {
                settle_s,
                measured_s: block_s,
                transient_estimate: None,
                converged: None,
                reason: Some("a fixed settle: the transient is not estimated".into()),
            });
        };
        let estimate = self.tail_estimate();
        if estimate.is_some_and(|e| e <= tol) {
            return self.finish_with(Settling {
                settle_s,
                measured_s: block_s,
                transient_estimate: estimate,
                converged: Some(true),
                reason: None,
            });
        }
        // A block that repeated the one before to rounding (a quasi-static run at 1e-6 Hz,
        // whose block is one period) has settled, however few blocks there are to judge a decay.
        if let Some(&c) = self.changes.last().filter(|c| **c <= ROUNDING_CHANGE) {
            return self.finish_with(Settling {
                settle_s,
                measured_s: block_s,
                transient_estimate: Some(c),
                converged: Some(true),
                reason: None,
            });
        }
        // Changes that have stopped shrinking over the last blocks: not a transient any more
        // but a response that does not repeat (a sampled on–off rule beating with the forcing)
        // or a mode too lightly damped to wait for. Its mean over those blocks is measured,
        // with how far the blocks spread about it.
        let stalled = self.stalled();
        if stalled || self.blocks_done >= self.max_blocks {
            let k = self.last.len();
            let mean: Vec<[f64; 3]> = (0..self.last[0].len())
                .map(|o| {
                    std::array::from_fn(|j| {
                        self.last.iter().map(|b| b[o][j]).sum::<f64>() / k as f64
                    })
                })
                .collect();
            let spread = self
                .last
                .iter()
                .map(|b| relative_change(b, &mean))
                .fold(0.0, f64::max);
            let recent: Vec<String> = self.changes[self.changes.len().saturating_sub(3)..]
                .iter()
                .map(|d| format!("{d:.1e}"))
                .collect();
            let reason = format!(
                "not settled to a periodic response within {tol:.0e} after {settle_s:.1} s: the \
                 ratios still change by {} from block to block (a response that does not repeat, \
                 such as a sampled on-off rule beating with the forcing, or a barely damped \
                 mode); the values are the mean of the last {k} blocks ({:.2} s), which spread \
                 about it by {spread:.1e} (relative){}",
                recent.join(", "),
                k as f64 * block_s,
                if stalled {
                    ""
                } else {
                    "; a longer `settle.max_s` may settle it"
                }
            );
            self.last = vec![mean];
            return self.finish_with(Settling {
                settle_s: end_s - k as f64 * block_s,
                measured_s: k as f64 * block_s,
                transient_estimate: Some(spread.max(estimate.unwrap_or(0.0))),
                converged: Some(false),
                reason: Some(reason),
            });
        }
        self.reset_sums();
        false
    }

    fn finish_with(&mut self, settling: Settling) -> bool {
        self.done = Some(Measured {
            ratios: self.last.last().cloned().unwrap_or_default(),
            settling,
        });
        true
    }

    /// Blocks per window of the decay estimate: windows of at least [`WINDOW_S`].
    fn window(&self) -> usize {
        let block_s = self.block as f64 * self.dt;
        (WINDOW_S / block_s).ceil().max(1.0) as usize
    }

    /// The transient left in the newest block. The block-to-block changes of a decaying
    /// transient shrink geometrically but not monotonically (its modes beat against the block
    /// length), so their envelope is taken: the largest change over the last window and over
    /// the window before give the decay per block r, and the tail from the newest block is
    /// at most envelope × r/(1 − r). `None` until two windows are in, or while they do not
    /// shrink (r ≥ 0.8 per block: no decay seen yet).
    fn tail_estimate(&self) -> Option<f64> {
        let (now, before) = self.envelopes()?;
        let w = self.window();
        // Changes at rounding level (a run at 1e-6 Hz changes by 3e-16 from block to block)
        // have nothing left to settle: they neither shrink nor mean a transient.
        if now <= ROUNDING_CHANGE {
            return Some(now);
        }
        let r = (now / before).powf(1.0 / w as f64).max(0.1);
        (r < 0.8).then(|| now * r / (1.0 - r))
    }

    /// Changes that have stopped shrinking after [`STALL_AFTER_S`]: two windows whose envelopes
    /// are within [`STALL_RATIO`].
    fn stalled(&self) -> bool {
        let elapsed = self.blocks_done as f64 * self.block as f64 * self.dt;
        elapsed >= STALL_AFTER_S
            && self
                .envelopes()
                .is_some_and(|(now, before)| now >= STALL_RATIO * before)
    }

    /// The largest change over the last window and over the window before it, once both are in.
    fn envelopes(&self) -> Option<(f64, f64)> {
        let (w, n) = (self.window(), self.changes.len());
        let envelope = |d: &[f64]| d.iter().fold(0.0, |m: f64, v| m.max(*v));
        (n >= 2 * w).then(|| {
            (
                envelope(&self.changes[n - w..]),
                envelope(&self.changes[n - 2 * w..n - w]),
            )
        })
    }

    fn result(self) -> Result<Measured> {
        self.done.ok_or_else(|| {
            Error::Numerical("a harmonic run ended before its first measured block".into())
        })
    }
}

impl TimeSink for PeriodBlocks {
    fn start(&mut self, channels: &[Channel], _method: &str) -> Result<()> {
        self.sums = vec![[0.0; 5]; channels.len()];
        self.reset_sums();
        Ok(())
    }

    fn block(&mut self, time_s: &[f64], values: &[f64]) -> Result<bool> {
        let ny = self.sums.len();
        for (t, row) in time_s.iter().zip(values.chunks_exact(ny.max(1))) {
            let k = self.k;
            self.k += 1;
            if k < self.skip {
                continue;
            }
            if k > self.skip && (k - self.skip).is_multiple_of(self.block) && self.close_block() {
                return Ok(false);
            }
            let (s, c) = (self.omega * t).sin_cos();
            for (acc, y) in self.sums.iter_mut().zip(row) {
                acc[0] += y * c;
                acc[1] -= y * s;
                acc[2] = acc[2].min(*y);
                acc[3] = acc[3].max(*y);
                acc[4] += y * y;
            }
        }
        Ok(true)
    }

    fn finish(&mut self, stats: SolverStats) -> Result<()> {
        self.stats = stats;
        // the grid's last sample opens a block no run reaches: the one before it is complete
        if self.done.is_none()
            && self.k > self.skip
            && (self.k - 1 - self.skip).is_multiple_of(self.block)
        {
            self.close_block();
        }
        Ok(())
    }
}

/// Refuses a harmonic test that would not fit before any run starts: the samples over all runs
/// (at most [`crate::budget::MAX_TOTAL_SAMPLES`]) and the memory of the runs held at once (one
/// per thread). `linear` is the model's default design (its outputs size a run).
pub fn check_size(linear: &crate::StateSpace, freq_hz: &[f64], test: &HarmonicTest) -> Result<()> {
    test.check()?;
    let run_samples = |f: f64| (test.plan(f).periods() * test.samples_per_period) as f64 + 1.0;
    let total: f64 = freq_hz.iter().map(|&f| run_samples(f)).sum();
    let (option, settle_s) = match test.settle {
        Settle::Converged { max_s, .. } => ("`settle.max_s` / `freq_hz`", max_s),
        Settle::Fixed { settle_s } => ("`settle.settle_s` / `freq_hz`", settle_s),
    };
    let value = format!(
        "{settle_s} s / up to {} Hz",
        freq_hz.iter().fold(0.0, |a: f64, &b| a.max(b))
    );
    crate::budget::check_count(
        "time samples over all harmonic runs",
        total,
        crate::budget::MAX_TOTAL_SAMPLES,
        option,
        &value,
    )?;
    let largest = freq_hz.iter().map(|&f| run_samples(f)).fold(0.0, f64::max);
    let held = rayon::current_num_threads().min(freq_hz.len()).max(1) as f64;
    // every output of the model (a controller adds a few) and the time axis, per sample
    let per_sample = 8.0 * (linear.outputs.len() + 16) as f64;
    crate::budget::check_memory(
        "the harmonic runs held at once",
        largest * per_sample * held,
        option,
        &value,
    )?;
    Ok(())
}
