//! Time-domain metrics of one design for sweeps: RMS and peak |y| of simulated outputs over a
//! seeded road, after a settling time, and where a measured tyre would have left the road, for a linear design or a controller (whose SPEC keys a
//! sweep may vary as `controller.KEY`). Runs stream through a sink that keeps only the sums, so
//! a design costs its stepping and no memory per sample. Frequency-domain metrics live in
//! `sweep`.

use crate::channel::Channel;
use crate::error::{Error, Result};
use crate::model::{Model, Vehicle};
use crate::time::control::ControllerSpec;
use crate::time::lift_off::{LiftOff, WatchLiftOff};
use crate::time::response::{time_grid, SolverStats, TimeSink};
use crate::time::road::RoadSignal;
use crate::time::scenario::{road_inputs, simulate_into, RearRoad, Suspension};

/// The prefix of sweep keys that set a controller SPEC's keys (`controller.c_max`).
pub const CONTROLLER_KEY_PREFIX: &str = "controller.";

/// What every design of a sweep is simulated on.
#[derive(Debug, Clone)]
pub struct TimeMetricOptions {
    /// A controller acting on each design's passive car (`None`: the sweep's linear design,
    /// stepped exactly); a sweep sets its `controller.KEY` parameters per design
    /// ([`ControllerSpec::with_parameters`]).
    pub controller: Option<ControllerSpec>,
    /// The road under the front wheel (prepared once, shared by every design).
    pub road: RoadSignal,
    /// The rear wheel follows the front on one track (delayed by wheelbase/speed).
    pub rear_delayed: bool,
    /// Simulated before the metrics start, s (the start from rest on a road that is not at 0).
    pub settle_s: f64,
    /// Measured, s.
    pub duration_s: f64,
    /// Sample interval, s.
    pub dt_s: f64,
    /// Outputs measured (empty: [`default_time_outputs`]).
    pub outputs: Vec<String>,
}

/// What engineers read first: body and pitch acceleration, travel, tyre load.
pub fn default_time_outputs(model: &Model) -> Vec<String> {
    let names: &[&str] = match &model.vehicle {
        Vehicle::QuarterCar(_) => &["body_accel", "travel", "tyre_deflection", "tyre_load"],
        Vehicle::HalfCar(_) => &[
            "body_accel",
            "pitch_accel",
            "front_travel",
            "rear_travel",
            "front_tyre_load",
            "rear_tyre_load",
        ],
        Vehicle::FullCar(f) => {
            let mut v: Vec<String> = [
                "body_accel",
                "pitch_accel",
                "roll_accel",
                "front_left_travel",
                "front_right_travel",
                "rear_left_travel",
                "rear_right_travel",
                "front_left_tyre_load",
                "rear_left_tyre_load",
            ]
            .map(String::from)
            .to_vec();
            if f.seat.is_some() {
                v.push("seat_accel".into());
            }
            return v;
        }
        Vehicle::Multibody(m) => {
            return m
                .modal_coordinates()
                .into_iter()
                .map(|c| format!("{}_accel", c.output))
                .chain(m.contacts.iter().map(|c| format!("{}_force", c.name)))
                .collect()
        }
    };
    names.iter().map(|s| s.to_string()).collect()
}

/// RMS and peak |y| per output over t ≥ settle.
#[derive(Debug, Clone, PartialEq)]
pub struct TimeMetrics {
    /// The outputs measured.
    pub channels: Vec<Channel>,
    /// RMS of each over the measured window.
    pub rms: Vec<f64>,
    /// Largest |y| of each.
    pub peak_abs: Vec<f64>,
    /// The time of each peak, s.
    pub peak_time_s: Vec<f64>,
    /// Samples in the measured window.
    pub samples: usize,
    /// How the run was computed.
    pub method: String,
    /// What the run cost (adaptive runs).
    pub stats: SolverStats,
    /// The measured tyre loads that fell below zero in total at some instant of the run
    /// (settling included): the wheel would have left the road, which a linear tyre does not
    /// represent. Empty when every measured tyre stayed on the road.
    pub lift_off: Vec<LiftOff>,
}

/// A [`TimeSink`] keeping Σy², max |y| and where, from `settle_s` on.
#[derive(Debug)]
struct Accumulate {
    settle_s: f64,
    out: TimeMetrics,
    sum_sq: Vec<f64>,
}

impl TimeSink for Accumulate {
    fn start(&mut self, channels: &[Channel], method: &str) -> Result<()> {
        let n = channels.len();
        self.out.channels = channels.to_vec();
        self.out.method = method.to_string();
        self.out.peak_abs = vec![0.0; n];
        self.out.peak_time_s = vec![f64::NAN; n];
        self.sum_sq = vec![0.0; n];
        Ok(())
    }

    fn block(&mut self, time_s: &[f64], values: &[f64]) -> Result<bool> {
        let n = self.out.channels.len();
        for (k, &t) in time_s.iter().enumerate() {
            // half a step of slack: t = k·dt lands on settle_s up to rounding
            if t < self.settle_s - 1e-9 {
                continue;
            }
            self.out.samples += 1;
            for i in 0..n {
                let y = values[k * n + i];
                self.sum_sq[i] += y * y;
                if y.abs() > self.out.peak_abs[i] || self.out.peak_time_s[i].is_nan() {
                    self.out.peak_abs[i] = y.abs();
                    self.out.peak_time_s[i] = t;
                }
            }
        }
        Ok(true)
    }

    fn finish(&mut self, stats: SolverStats) -> Result<()> {
        self.out.stats = stats;
        let m = self.out.samples.max(1) as f64;
        self.out.rms = self.sum_sq.iter().map(|s| (s / m).sqrt()).collect();
        Ok(())
    }
}

/// Simulates `model` (with `controller`, already specialised to the design) and measures.
pub fn time_metrics(
    model: &Model,
    design: Option<&str>,
    controller: Option<&ControllerSpec>,
    opts: &TimeMetricOptions,
) -> Result<TimeMetrics> {
    let suspension = match controller {
        Some(spec) => Suspension::Controller(spec.clone()),
        None => Suspension::Design(design.map(str::to_string)),
    };
    let rear = if opts.rear_delayed && matches!(model.vehicle, Vehicle::HalfCar(_)) {
        RearRoad::Delayed { speed_m_s: None }
    } else {
        RearRoad::Flat
    };
    let roads = road_inputs(model, opts.road.clone(), rear)?;
    let time_s = time_grid(opts.settle_s + opts.duration_s, opts.dt_s)?;
    let outputs = if opts.outputs.is_empty() {
        default_time_outputs(model)
    } else {
        opts.outputs.clone()
    };
    let mut acc = Accumulate {
        settle_s: opts.settle_s,
        out: TimeMetrics {
            channels: vec![],
            rms: vec![],
            peak_abs: vec![],
            peak_time_s: vec![],
            samples: 0,
            method: String::new(),
            stats: SolverStats::default(),
            lift_off: vec![],
        },
        sum_sq: vec![],
    };
    let lifted = {
        let mut watch = WatchLiftOff::new(&mut acc, model.static_tyre_loads_n());
        simulate_into(model, &suspension, roads, &time_s, &outputs, &mut watch)?;
        watch.lift_offs()
    };
    acc.out.lift_off = lifted;
    if acc.out.samples == 0 {
        return Err(Error::argument(
            "`settle_s`",
            opts.settle_s,
            "leaves no samples to measure",
        ));
    }
    Ok(acc.out)
}
