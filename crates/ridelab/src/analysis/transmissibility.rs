//! Transmissibility and harmonic RMS as Zhang et al. 2016 §5.2 define them, and resonance peaks
//! located to a tolerance rather than to the grid spacing. The raw complex responses come from
//! `lti::freqresp::PreparedResponse` (the reference LU path, prepared once per channel).

use crate::channel::{Input, Output};
use serde::Serialize;

use crate::error::{Error, Result};
use crate::lti::freqresp::PreparedResponse;
use crate::lti::StateSpace;

/// |H(j2πf)| of one channel at the given frequencies.
pub fn magnitude(
    sys: &StateSpace,
    Output(output): Output,
    Input(input): Input,
    freq_hz: &[f64],
) -> Result<Vec<f64>> {
    let one = PreparedResponse::new(&sys.select(&[input], &[output])?)?;
    Ok(one.values(freq_hz)?.iter().map(|h| h.norm()).collect())
}

/// RMS of a steady harmonic response to an input of amplitude `amplitude`: |H|·X/√2.
pub fn harmonic_rms(magnitude: &[f64], amplitude: f64) -> Vec<f64> {
    magnitude
        .iter()
        .map(|m| m * amplitude / std::f64::consts::SQRT_2)
        .collect()
}

/// The largest value of a curve and where it occurs.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[non_exhaustive]
pub struct Peak {
    /// The largest value.
    pub value: f64,
    /// Where it is, Hz.
    pub freq_hz: f64,
}

/// The largest grid value of `values` (ties: the lowest frequency).
pub fn grid_peak(freq_hz: &[f64], values: &[f64]) -> Peak {
    let mut best = Peak {
        value: f64::NEG_INFINITY,
        freq_hz: f64::NAN,
    };
    for (&f, &v) in freq_hz.iter().zip(values) {
        if v > best.value {
            best = Peak {
                value: v,
                freq_hz: f,
            };
        }
    }
    best
}

/// Tolerance on the peak frequency, Hz: far below any grid spacing a report uses.
pub const PEAK_FREQ_TOL_HZ: f64 = 1e-7;

/// The peak of |H| for one channel within `[f_lo, f_hi]`: the grid maximum, then a
/// golden-section search in the two grid cells around it until the bracket is below
/// [`PEAK_FREQ_TOL_HZ`]. A peak on the band edge stays there. A curve that is zero everywhere
/// (a channel the design cuts off) has peak 0 at the first frequency.
pub fn refined_peak(
    sys: &StateSpace,
    Output(output): Output,
    Input(input): Input,
    freq_hz: &[f64],
) -> Result<Peak> {
    if freq_hz.len() < 2 || freq_hz.windows(2).any(|w| w[1] <= w[0]) {
        return Err(Error::argument(
            "freq_hz",
            format!("{} values", freq_hz.len()),
            "a peak search needs an increasing grid of at least 2 points",
        ));
    }
    let one = PreparedResponse::new(&sys.select(&[input], &[output])?)?;
    let mag = |f: f64| -> Result<f64> { Ok(one.values(&[f])?[0].norm()) };
    let values: Vec<f64> = one.values(freq_hz)?.iter().map(|h| h.norm()).collect();
    let k = values
        .iter()
        .enumerate()
        .fold(0, |best, (i, v)| if *v > values[best] { i } else { best });
    let mut best = Peak {
        value: values[k],
        freq_hz: freq_hz[k],
    };
    if best.value == 0.0 {
        return Ok(best);
    }
    let (mut lo, mut hi) = (
        freq_hz[k.saturating_sub(1)],
        freq_hz[(k + 1).min(freq_hz.len() - 1)],
    );
    let phi = (5f64.sqrt() - 1.0) / 2.0;
    let (mut x1, mut x2) = (hi - phi * (hi - lo), lo + phi * (hi - lo));
    let (mut m1, mut m2) = (mag(x1)?, mag(x2)?);
    while hi - lo > PEAK_FREQ_TOL_HZ {
        if m1 > m2 {
            hi = x2;
            (x2, m2) = (x1, m1);
            x1 = hi - phi * (hi - lo);
            m1 = mag(x1)?;
        } else {
            lo = x1;
            (x1, m1) = (x2, m2);
            x2 = lo + phi * (hi - lo);
            m2 = mag(x2)?;
        }
    }
    let f = 0.5 * (lo + hi);
    let m = mag(f)?;
    if m > best.value {
        best = Peak {
            value: m,
            freq_hz: f,
        };
    }
    Ok(best)
}
