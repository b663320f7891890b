//! Frequency grids, given in Hz or in rad/s: linear (0 allowed), logarithmic, or an explicit
//! list. Every response is evaluated in Hz (`freq_hz`); a grid given in rad/s keeps its values
//! exactly for the caller (`freq_rad_s`). Validation lives here so that every caller (CLI,
//! library, report) refuses the same bad grids.

use crate::error::{Error, Result};

/// How points are spread between `fmin` and `fmax`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Spacing {
    /// Evenly spaced.
    Linear,
    /// Evenly spaced in log f.
    Log,
}

/// The most points one grid may hold (a guard against a typo asking for 10^12 points).
pub const MAX_POINTS: usize = 10_000_000;

/// The unit a grid was given in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FrequencyUnit {
    /// Cycles per second (ridelab's user-facing unit).
    Hz,
    /// Radians per second (python-control's and MATLAB's `omega`).
    RadPerS,
}

/// A validated list of frequencies (finite, ≥ 0), given in Hz or rad/s.
///
/// ```
/// use ridelab::lti::{FrequencyGrid, FrequencyUnit};
/// let w = FrequencyGrid::list_rad_s(vec![1.0, 10.0])?;
/// assert_eq!(w.unit(), FrequencyUnit::RadPerS);
/// assert_eq!(w.freq_rad_s(), vec![1.0, 10.0]); // exactly as given
/// assert!((w.freq_hz()[1] - 10.0 / std::f64::consts::TAU).abs() < 1e-15);
/// # Ok::<(), ridelab::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct FrequencyGrid {
    freq_hz: Vec<f64>,
    /// The values as given, when they were given in rad/s.
    rad_s: Option<Vec<f64>>,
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
        let mut grid = FrequencyGrid {
            freq_hz,
            rad_s: None,
        };
        // Pin the end points exactly: users compare against fmax_hz.
        grid.freq_hz[0] = fmin_hz;
        grid.freq_hz[points - 1] = fmax_hz;
        Ok(grid)
    }

    /// `points` evenly spaced frequencies, Hz (0 allowed).
    ///
    /// # Errors
    /// [`Error::InvalidArgument`] for a non-finite or negative end, `fmin_hz > fmax_hz`, or a
    /// count outside 1 to the most a grid holds.
    pub fn linear(fmin_hz: f64, fmax_hz: f64, points: usize) -> Result<Self> {
        Self::spaced(fmin_hz, fmax_hz, points, Spacing::Linear)
    }

    /// `points` logarithmically spaced frequencies, Hz (fmin_hz > 0).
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
        Ok(FrequencyGrid {
            freq_hz,
            rad_s: None,
        })
    }

    /// `points` frequencies from `wmin_rad_s` to `wmax_rad_s` inclusive, in rad/s.
    pub fn spaced_rad_s(
        wmin_rad_s: f64,
        wmax_rad_s: f64,
        points: usize,
        spacing: Spacing,
    ) -> Result<Self> {
        let hz = |w: f64| w / std::f64::consts::TAU;
        let grid = Self::spaced(hz(wmin_rad_s), hz(wmax_rad_s), points, spacing)
            .map_err(|e| in_rad_s(e, "wmin_rad_s / wmax_rad_s"))?;
        let mut w: Vec<f64> = grid
            .freq_hz
            .iter()
            .map(|f| f * std::f64::consts::TAU)
            .collect();
        w[0] = wmin_rad_s;
        w[points - 1] = wmax_rad_s;
        Ok(FrequencyGrid {
            freq_hz: grid.freq_hz,
            rad_s: Some(w),
        })
    }

    /// An explicit list in rad/s, kept in the order given.
    pub fn list_rad_s(w_rad_s: Vec<f64>) -> Result<Self> {
        let hz: Vec<f64> = w_rad_s.iter().map(|w| w / std::f64::consts::TAU).collect();
        let grid = Self::list(hz).map_err(|e| in_rad_s(e, "w_rad_s"))?;
        Ok(FrequencyGrid {
            freq_hz: grid.freq_hz,
            rad_s: Some(w_rad_s),
        })
    }

    /// The unit the grid was given in.
    pub fn unit(&self) -> FrequencyUnit {
        if self.rad_s.is_some() {
            FrequencyUnit::RadPerS
        } else {
            FrequencyUnit::Hz
        }
    }

    /// The frequencies in Hz (what responses are evaluated at).
    pub fn freq_hz(&self) -> &[f64] {
        &self.freq_hz
    }

    /// The frequencies in rad/s: exactly as given for a grid given in rad/s, else 2π f.
    pub fn freq_rad_s(&self) -> Vec<f64> {
        match &self.rad_s {
            Some(w) => w.clone(),
            None => self
                .freq_hz
                .iter()
                .map(|f| f * std::f64::consts::TAU)
                .collect(),
        }
    }

    /// The frequencies in the unit they were given in.
    pub fn values(&self) -> &[f64] {
        self.rad_s.as_deref().unwrap_or(&self.freq_hz)
    }

    /// How many frequencies.
    pub fn len(&self) -> usize {
        self.freq_hz.len()
    }

    /// Never true for a grid that was built (grids hold at least one point).
    pub fn is_empty(&self) -> bool {
        self.freq_hz.is_empty()
    }
}

/// An error about the Hz form of a rad/s grid, restated for the values the caller gave.
fn in_rad_s(e: Error, names: &str) -> Error {
    match e {
        Error::InvalidArgument { name, value, rule } => Error::InvalidArgument {
            name: format!("{names} (as {name})"),
            value,
            rule: format!("{rule} (the grid was given in rad/s: f = w / 2π)"),
        },
        other => other,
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
