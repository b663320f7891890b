//! A time response as plain data: the sample times and one named series per channel, with how it
//! was computed. CSV/JSON rendering lives in `report::time_table`, pictures in `plot::time_series`.

use serde::Serialize;

use crate::channel::{names, Channel};
use crate::error::{Error, Result};

/// Output samples on a uniform time grid `t_k = k·dt`.
#[derive(Debug, Clone, Serialize)]
pub struct TimeResponse {
    pub time_s: Vec<f64>,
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
    pub accepted_steps: usize,
    pub rejected_steps: usize,
    pub rhs_evaluations: usize,
    pub switching_events: usize,
    pub controller_samples: usize,
}

impl TimeResponse {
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
            "--duration-s",
            duration_s,
            "must be a positive number of seconds",
        ));
    }
    if !(dt_s.is_finite() && dt_s > 0.0) {
        return Err(Error::argument(
            "--dt-s",
            dt_s,
            "must be a positive number of seconds",
        ));
    }
    if dt_s > duration_s {
        return Err(Error::argument(
            "--dt-s",
            dt_s,
            &format!("must not exceed --duration-s ({duration_s} s)"),
        ));
    }
    let n = (duration_s / dt_s - 1e-9).ceil() as usize;
    const MAX_SAMPLES: usize = 20_000_000;
    if n >= MAX_SAMPLES {
        return Err(Error::argument(
            "--dt-s",
            dt_s,
            &format!("gives {n} samples over {duration_s} s; at most {MAX_SAMPLES} are allowed"),
        ));
    }
    Ok((0..=n).map(|k| k as f64 * dt_s).collect())
}
