//! Bode data of one channel: magnitude (absolute and dB) and unwrapped phase in degrees over a
//! Hz grid, from the state-space frequency response. Drawing it is `plot::bode`'s job.

use crate::channel::{Input, Output};
use serde::Serialize;

use crate::channel::ratio_unit;
use crate::error::{Error, Result};
use crate::lti::{freqresp, StateSpace};

#[derive(Debug, Clone, Serialize)]
pub struct BodeData {
    pub input: String,
    pub output: String,
    pub unit: String,
    pub freq_hz: Vec<f64>,
    pub magnitude: Vec<f64>,
    pub magnitude_db: Vec<f64>,
    /// Unwrapped along the grid (no jumps above 180°), starting from the principal value.
    pub phase_deg: Vec<f64>,
}

/// Bode data of `output / input`. A magnitude that is exactly zero has no dB value: refused
/// with the frequency named rather than written as −inf.
pub fn bode(
    sys: &StateSpace,
    Output(output): Output,
    Input(input): Input,
    freq_hz: &[f64],
) -> Result<BodeData> {
    let one = sys.select(&[input], &[output])?;
    let fr = freqresp(&one, freq_hz)?;
    let h: Vec<_> = (0..freq_hz.len()).map(|k| fr.at(k, 0, 0)).collect();
    if let Some(k) = h.iter().position(|z| z.norm() == 0.0) {
        return Err(Error::argument(
            "channel",
            format!("{output}/{input}"),
            format!(
                "is exactly 0 at {} Hz, so it has no dB value (is the channel identically zero?)",
                freq_hz[k]
            ),
        ));
    }
    let magnitude: Vec<f64> = h.iter().map(|z| z.norm()).collect();
    Ok(BodeData {
        input: input.into(),
        output: output.into(),
        unit: ratio_unit(&one.outputs[0], &one.inputs[0]),
        freq_hz: freq_hz.to_vec(),
        magnitude_db: magnitude.iter().map(|m| 20.0 * m.log10()).collect(),
        magnitude,
        phase_deg: unwrap_deg(&h.iter().map(|z| z.arg().to_degrees()).collect::<Vec<_>>()),
    })
}

/// Removes 360° jumps between consecutive samples.
pub fn unwrap_deg(phase: &[f64]) -> Vec<f64> {
    let mut out = Vec::with_capacity(phase.len());
    let mut offset = 0.0;
    for (k, &p) in phase.iter().enumerate() {
        if k > 0 {
            let prev = phase[k - 1];
            let jump = p - prev;
            offset -= 360.0 * (jump / 360.0).round();
        }
        out.push(p + offset);
    }
    out
}
