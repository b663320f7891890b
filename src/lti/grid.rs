//! Frequency grids in Hz: linear (0 Hz allowed), logarithmic, or an explicit list. Validation
//! lives here so that every caller (CLI, library, report) refuses the same bad grids.

use crate::error::{Error, Result};

/// How points are spread between `fmin` and `fmax`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Spacing {
    Linear,
    Log,
}

/// The most points one grid may hold (a guard against a typo asking for 10^12 points).
pub const MAX_POINTS: usize = 10_000_000;

/// A validated list of frequencies in Hz (finite, ≥ 0).
#[derive(Debug, Clone, PartialEq)]
pub struct FrequencyGrid {
    freq_hz: Vec<f64>,
}

impl FrequencyGrid {
    /// `points` frequencies from `fmin_hz` to `fmax_hz` inclusive.
    pub fn spaced(fmin_hz: f64, fmax_hz: f64, points: usize, spacing: Spacing) -> Result<Self> {
        check_value("fmin_hz", fmin_hz)?;
        check_value("fmax_hz", fmax_hz)?;
        if fmax_hz <= fmin_hz {
            return Err(Error::argument(
                "fmax_hz",
                fmax_hz,
                format!("must be greater than fmin_hz = {fmin_hz}"),
            ));
        }
        if !(2..=MAX_POINTS).contains(&points) {
            return Err(Error::argument(
                "points",
                points,
                format!("must be between 2 and {MAX_POINTS}"),
            ));
        }
        let last = (points - 1) as f64;
        let freq_hz = match spacing {
            Spacing::Linear => (0..points)
                .map(|k| fmin_hz + (fmax_hz - fmin_hz) * k as f64 / last)
                .collect(),
            Spacing::Log => {
                if fmin_hz <= 0.0 {
                    return Err(Error::argument(
                        "fmin_hz",
                        fmin_hz,
                        "must be > 0 for a logarithmic grid",
                    ));
                }
                let (l0, l1) = (fmin_hz.ln(), fmax_hz.ln());
                (0..points)
                    .map(|k| (l0 + (l1 - l0) * k as f64 / last).exp())
                    .collect()
            }
        };
        let mut grid = FrequencyGrid { freq_hz };
        // Pin the end points exactly: users compare against fmax_hz.
        grid.freq_hz[0] = fmin_hz;
        grid.freq_hz[points - 1] = fmax_hz;
        Ok(grid)
    }

    pub fn linear(fmin_hz: f64, fmax_hz: f64, points: usize) -> Result<Self> {
        Self::spaced(fmin_hz, fmax_hz, points, Spacing::Linear)
    }

    pub fn log(fmin_hz: f64, fmax_hz: f64, points: usize) -> Result<Self> {
        Self::spaced(fmin_hz, fmax_hz, points, Spacing::Log)
    }

    /// An explicit list, kept in the order given.
    pub fn list(freq_hz: Vec<f64>) -> Result<Self> {
        if freq_hz.is_empty() {
            return Err(Error::argument(
                "freq_hz",
                "[]",
                "needs at least one frequency",
            ));
        }
        if freq_hz.len() > MAX_POINTS {
            return Err(Error::argument(
                "freq_hz",
                format!("{} values", freq_hz.len()),
                format!("at most {MAX_POINTS} frequencies"),
            ));
        }
        for (k, &f) in freq_hz.iter().enumerate() {
            check_value(&format!("freq_hz[{k}]"), f)?;
        }
        Ok(FrequencyGrid { freq_hz })
    }

    pub fn freq_hz(&self) -> &[f64] {
        &self.freq_hz
    }

    pub fn len(&self) -> usize {
        self.freq_hz.len()
    }

    pub fn is_empty(&self) -> bool {
        self.freq_hz.is_empty()
    }
}

/// The highest frequency ridelab evaluates: far above any vehicle mode, and low enough that
/// jω − λ stays representable next to the largest legal model's ‖A‖ (1e300 Hz overflowed the
/// solves into an internal error).
pub const MAX_FREQ_HZ: f64 = 1e9;

fn check_value(name: &str, f: f64) -> Result<()> {
    if !f.is_finite() {
        return Err(Error::argument(name, f, "must be a finite number"));
    }
    if f < 0.0 {
        return Err(Error::argument(name, f, "must be >= 0 Hz"));
    }
    if f > MAX_FREQ_HZ {
        return Err(Error::argument(
            name,
            format!("{f:e}"),
            "must be at most 1e9 Hz (far above any vehicle mode)",
        ));
    }
    Ok(())
}
