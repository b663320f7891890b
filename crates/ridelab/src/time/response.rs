//! A time response as plain data: the sample times and one named series per channel, with how it
//! was computed. CSV/JSON rendering lives in `report::time_table`, pictures in `plot::time_series`.

use serde::Serialize;

use crate::channel::{names, Channel};
use crate::error::{Error, Result};

/// Output samples on a uniform time grid `t_k = k·dt`.
#[derive(Debug, Clone, Serialize)]
#[non_exhaustive]
pub struct TimeResponse {
    /// The sample times, s.
    pub time_s: Vec<f64>,
    /// The channels, in the order of `values`.
    pub channels: Vec<Channel>,
    /// `values[c][k]`: channel c at time k.
    pub values: Vec<Vec<f64>>,
    /// `exact_foh`, `exact_zoh` or `dormand_prince`, with what it guarantees.
    pub method: String,
    /// Integrator statistics for adaptive runs (steps, rejections, events); zero for exact runs.
    pub stats: SolverStats,
}

/// What an adaptive run cost.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
pub struct SolverStats {
    /// The scheme that integrated (empty for exact stepping).
    #[serde(skip_serializing_if = "str::is_empty")]
    pub method: &'static str,
    /// Steps kept.
    pub accepted_steps: usize,
    /// Steps retried smaller.
    pub rejected_steps: usize,
    /// Right-hand-side evaluations.
    pub rhs_evaluations: usize,
    /// Located switching events (unsampled rules).
    pub switching_events: usize,
    /// Controller decisions at sample instants.
    pub controller_samples: usize,
}

/// Where a time response goes as it is computed: the channels first, then blocks of samples
/// (`values` row-major `[sample][channel]`). `block` returns false to stop the run early.
pub trait TimeSink {
    /// The channels and how they are computed, before any block.
    fn start(&mut self, channels: &[Channel], method: &str) -> Result<()>;
    /// One block of samples; false stops the run.
    fn block(&mut self, time_s: &[f64], values: &[f64]) -> Result<bool>;
    /// True when the sink keeps every value (8 bytes each): the run checks the memory first.
    fn holds_values(&self) -> bool {
        false
    }
    /// The run is complete; what it cost.
    fn finish(&mut self, _stats: SolverStats) -> Result<()> {
        Ok(())
    }
}

/// Collects a streamed run into a [`TimeResponse`].
#[derive(Debug, Default)]
pub struct Collect {
    response: Option<TimeResponse>,
    /// Samples to make room for up front: grown by doubling, a held response would pass
    /// through twice its size on the way.
    samples: usize,
}

impl Collect {
    /// An empty collector.
    pub fn new() -> Self {
        Collect::default()
    }

    /// An empty collector with room for `samples` samples of every channel.
    pub fn with_capacity(samples: usize) -> Self {
        Collect {
            response: None,
            samples,
        }
    }

    /// The response (empty if the run never started).
    pub fn into_response(self) -> TimeResponse {
        self.response.unwrap_or(TimeResponse {
            time_s: vec![],
            channels: vec![],
            values: vec![],
            method: String::new(),
            stats: SolverStats::default(),
        })
    }
}

impl TimeSink for Collect {
    fn holds_values(&self) -> bool {
        true
    }

    fn finish(&mut self, stats: SolverStats) -> Result<()> {
        if let Some(r) = self.response.as_mut() {
            r.stats = stats;
        }
        Ok(())
    }

    fn start(&mut self, channels: &[Channel], method: &str) -> Result<()> {
        self.response = Some(TimeResponse {
            time_s: Vec::with_capacity(self.samples),
            channels: channels.to_vec(),
            values: (0..channels.len())
                .map(|_| Vec::with_capacity(self.samples))
                .collect(),
            method: method.to_string(),
            stats: SolverStats::default(),
        });
        Ok(())
    }

    fn block(&mut self, time_s: &[f64], values: &[f64]) -> Result<bool> {
        let r = self
            .response
            .as_mut()
            .ok_or_else(|| Error::Numerical("a block before the channels".into()))?;
        r.time_s.extend_from_slice(time_s);
        let ny = r.channels.len();
        if ny > 0 {
            for row in values.chunks_exact(ny) {
                for (out, v) in r.values.iter_mut().zip(row) {
                    out.push(*v);
                }
            }
        }
        Ok(true)
    }
}

impl TimeResponse {
    /// Hands the response to `sink` in blocks of [`crate::time::linear::TIME_BLOCK`] samples.
    pub fn feed(&self, sink: &mut dyn TimeSink) -> Result<()> {
        sink.start(&self.channels, &self.method)?;
        let ny = self.channels.len();
        let mut block = Vec::with_capacity(crate::time::linear::TIME_BLOCK * ny);
        for (first, times) in self
            .time_s
            .chunks(crate::time::linear::TIME_BLOCK)
            .enumerate()
        {
            let start = first * crate::time::linear::TIME_BLOCK;
            block.clear();
            for k in start..start + times.len() {
                block.extend(self.values.iter().map(|v| v[k]));
            }
            if !sink.block(times, &block)? {
                break;
            }
        }
        sink.finish(self.stats)
    }

    /// The position of the channel named `name`, or an error listing the channels.
    pub fn channel_index(&self, name: &str) -> Result<usize> {
        self.channels
            .iter()
            .position(|c| c.name == name)
            .ok_or_else(|| Error::UnknownChannel {
                kind: "output",
                name: name.to_string(),
                available: names(&self.channels),
            })
    }

    /// The samples of one channel.
    pub fn series(&self, name: &str) -> Result<&[f64]> {
        Ok(&self.values[self.channel_index(name)?])
    }

    /// Keeps the named channels, in the order given.
    pub fn select<S: AsRef<str>>(&self, keep: &[S]) -> Result<TimeResponse> {
        let idx: Vec<usize> = keep
            .iter()
            .map(|s| self.channel_index(s.as_ref()))
            .collect::<Result<_>>()?;
        Ok(TimeResponse {
            time_s: self.time_s.clone(),
            channels: idx.iter().map(|&i| self.channels[i].clone()).collect(),
            values: idx.iter().map(|&i| self.values[i].clone()).collect(),
            method: self.method.clone(),
            stats: self.stats,
        })
    }

    /// Refuses a response holding NaN or ±inf, naming the channel and time.
    pub fn check_finite(&self) -> Result<()> {
        for (c, v) in self.channels.iter().zip(&self.values) {
            if let Some(k) = v.iter().position(|x| !x.is_finite()) {
                return Err(Error::Numerical(format!(
                    "output '{}' is not finite at t = {} s (the run diverged)",
                    c.name, self.time_s[k]
                )));
            }
        }
        Ok(())
    }
}

/// `t_k = k·dt` for k = 0..=n with n·dt the first multiple of dt at or after `duration_s`.
pub fn time_grid(duration_s: f64, dt_s: f64) -> Result<Vec<f64>> {
    if !(duration_s.is_finite() && duration_s > 0.0) {
        return Err(Error::argument(
            "`duration_s`",
            duration_s,
            "must be a positive number of seconds",
        ));
    }
    if !(dt_s.is_finite() && dt_s > 0.0) {
        return Err(Error::argument(
            "`dt_s`",
            dt_s,
            "must be a positive number of seconds",
        ));
    }
    if dt_s > duration_s {
        return Err(Error::argument(
            "`dt_s`",
            dt_s,
            format!("must not exceed `duration_s` ({duration_s} s)"),
        ));
    }
    let n = (duration_s / dt_s - 1e-9).ceil() as usize;
    // the grid holds n + 1 samples (both ends)
    const MAX_SAMPLES: usize = 20_000_000;
    if n >= MAX_SAMPLES {
        return Err(Error::argument(
            "`dt_s`",
            dt_s,
            format!(
                "gives {} samples over {duration_s} s; at most {MAX_SAMPLES} are allowed",
                n.saturating_add(1)
            ),
        ));
    }
    Ok((0..=n).map(|k| k as f64 * dt_s).collect())
}
