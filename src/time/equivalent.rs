//! Equivalent transmissibility of a nonlinear or switched suspension: drive one road input with a
//! harmonic at each frequency, let the transient die, and take output/input amplitude over whole
//! periods — the fundamental (by a one-bin DFT), the peak ((max − min)/2) and the RMS. For a
//! linear system all three equal |H(jω)|; the linear transmissibility lives in
//! `analysis::transmissibility`.

use rayon::prelude::*;
use serde::Serialize;

use crate::error::{Error, Result};
use crate::lti::StateSpace;
use crate::model::Model;
use crate::time::control::ControllerSpec;
use crate::time::controlled::ControlledVehicle;
use crate::time::scenario::{simulate_system, Suspension};
use crate::time::RoadSignal;

/// What a harmonic test drives: a linear system, or a closed loop with its controller.
#[allow(clippy::large_enum_variant)] // one per test, built once
enum Runner {
    Linear(StateSpace),
    Controlled(ControlledVehicle),
}

/// How each frequency is run.
#[derive(Debug, Clone, Copy)]
pub struct HarmonicTest {
    /// The road amplitude X, m.
    pub amp_m: f64,
    /// Which road input is driven (0 = front / the only wheel); the others stay flat.
    pub input: usize,
    /// Time allowed for the transient, s (at least 10 periods are used).
    pub settle_s: f64,
    /// Whole periods measured after settling.
    pub periods: usize,
    /// Samples per period (the DFT bin is exact for harmonics below half of this).
    pub samples_per_period: usize,
    /// Run a controller through the adaptive integrator even where it could be stepped exactly
    /// (a second route: a linear law's test must then lie on its closed-loop |H|).
    pub integrate: bool,
}

impl Default for HarmonicTest {
    fn default() -> Self {
        HarmonicTest {
            amp_m: 0.025,
            input: 0,
            settle_s: 4.0,
            periods: 4,
            samples_per_period: 200,
            integrate: false,
        }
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
pub struct EquivalentTransmissibility {
    /// The test frequencies, Hz.
    pub freq_hz: Vec<f64>,
    /// The road amplitude, m.
    pub amp_m: f64,
    /// One curve per output.
    pub curves: Vec<EquivalentCurve>,
}

/// Runs the harmonic test at every frequency (in parallel) for the named outputs.
pub fn equivalent_transmissibility(
    model: &Model,
    suspension: &Suspension,
    outputs: &[&str],
    freq_hz: &[f64],
    test: &HarmonicTest,
) -> Result<EquivalentTransmissibility> {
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
    let rows: Vec<Vec<[f64; 3]>> = freq_hz
        .par_iter()
        .map(|&f| {
            let period = 1.0 / f;
            let dt = period / test.samples_per_period as f64;
            let settle_periods = (test.settle_s / period).ceil().max(10.0) as usize;
            let total = settle_periods + test.periods;
            let time_s: Vec<f64> = (0..=total * test.samples_per_period)
                .map(|k| k as f64 * dt)
                .collect();
            let mut roads = vec![RoadSignal::Flat; n_inputs];
            roads[test.input] = RoadSignal::Sine {
                amp_m: test.amp_m,
                freq_hz: f,
                phase_rad: 0.0,
                start_s: 0.0,
            };
            let r = match &runner {
                Runner::Linear(sys) => simulate_system(sys, roads, &time_s)?,
                Runner::Controlled(cv) if test.integrate => {
                    cv.with_roads(roads)?.simulate_integrated(&time_s, None)?
                }
                Runner::Controlled(cv) => cv.with_roads(roads)?.simulate(&time_s, None)?,
            };
            let start = settle_periods * test.samples_per_period;
            let n = test.periods * test.samples_per_period;
            let w = 2.0 * std::f64::consts::PI * f;
            outputs
                .iter()
                .map(|name| {
                    let y = &r.series(name)?[start..start + n];
                    let t = &time_s[start..start + n];
                    let (mut re, mut im) = (0.0, 0.0);
                    for (yk, tk) in y.iter().zip(t) {
                        let (s, c) = (w * tk).sin_cos();
                        re += yk * c;
                        im -= yk * s;
                    }
                    let fund = 2.0 * re.hypot(im) / n as f64;
                    let (lo, hi) = y
                        .iter()
                        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                            (a.min(*v), b.max(*v))
                        });
                    let rms = (y.iter().map(|v| v * v).sum::<f64>() / n as f64).sqrt();
                    Ok([
                        fund / test.amp_m,
                        0.5 * (hi - lo) / test.amp_m,
                        rms / (test.amp_m / std::f64::consts::SQRT_2),
                    ])
                })
                .collect::<Result<Vec<_>>>()
        })
        .collect::<Result<Vec<_>>>()?;
    let curves = outputs
        .iter()
        .enumerate()
        .map(|(i, name)| EquivalentCurve {
            output: name.to_string(),
            fundamental: rows.iter().map(|r| r[i][0]).collect(),
            peak: rows.iter().map(|r| r[i][1]).collect(),
            rms: rows.iter().map(|r| r[i][2]).collect(),
        })
        .collect();
    Ok(EquivalentTransmissibility {
        freq_hz: freq_hz.to_vec(),
        amp_m: test.amp_m,
        curves,
    })
}

/// Refuses a harmonic test that would not fit before any run starts: the samples over all runs
/// (at most [`crate::budget::MAX_TOTAL_SAMPLES`]) and the memory of the runs held at once (one
/// per thread). `linear` is the model's default design (its outputs size a run).
pub fn check_size(linear: &crate::StateSpace, freq_hz: &[f64], test: &HarmonicTest) -> Result<()> {
    let run_samples = |f: f64| {
        let settle = (test.settle_s * f).ceil().max(10.0);
        (settle + test.periods as f64) * test.samples_per_period as f64 + 1.0
    };
    let total: f64 = freq_hz.iter().map(|&f| run_samples(f)).sum();
    let option = "--settle-s / --freq-hz";
    let value = format!(
        "{} s / up to {} Hz",
        test.settle_s,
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
