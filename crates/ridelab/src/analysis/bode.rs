//! Bode data of one channel: magnitude (absolute and dB) and unwrapped phase in degrees over a
//! Hz grid, from the state-space frequency response. Drawing it is `plot::bode`'s job.

use serde::Serialize;

use crate::channel::{ratio_unit, Input, Output};
use crate::error::{Error, Result};
use crate::lti::{freqresp, StateSpace};

/// Bode data of one channel on a Hz grid.
#[derive(Debug, Clone, Serialize)]
#[non_exhaustive]
pub struct BodeData {
    /// The input's name.
    pub input: String,
    /// The output's name.
    pub output: String,
    /// Output unit per input unit.
    pub unit: String,
    /// The grid, Hz.
    pub freq_hz: Vec<f64>,
    /// |H|, in `unit`.
    pub magnitude: Vec<f64>,
    /// 20 log10 |H|, dB.
    pub magnitude_db: Vec<f64>,
    /// Unwrapped along the grid (no jumps above 180°), on the branch [`PhaseBranch`] chose.
    pub phase_deg: Vec<f64>,
    /// Grid points left out because the response is exactly 0 there (an acceleration at 0 Hz).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub omitted_freq_hz: Vec<f64>,
    /// Why [`BodeData::omitted_freq_hz`] are left out.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub omitted_reason: Option<String>,
}

/// Which multiple of 360° the unwrapped phase starts on.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PhaseBranch {
    /// Near the low-frequency asymptote −90°·(poles − zeros at s = 0), turned half a turn
    /// towards 0° for a negative gain: 1/s² starts at −180°, s² at +180°, −s² at 0°, as MATLAB
    /// draws them.
    Auto,
    /// The first point's principal value, in (−180°, 180°].
    Principal,
    /// The branch whose first point is nearest this angle, degrees (a tie keeps the principal).
    Near(f64),
}

/// Bode data of `output / input` with the phase on [`PhaseBranch::Auto`]'s branch. A magnitude
/// that is exactly zero has no dB value: the point is left out and listed in `omitted_freq_hz`
/// (a channel zero at every point is refused with the frequency named) rather than written
/// as −inf.
///
/// ```
/// use ridelab::{analysis::bode::bode, Input, Model, Output};
/// let sys = Model::zhang2016().state_space(Some("coupled"))?;
/// let b = bode(&sys, Output("body_disp"), Input("road_front"), &[0.1, 1.0, 10.0])?;
/// assert_eq!(b.magnitude_db.len(), 3);
/// assert!(b.phase_deg[0].abs() < 10.0); // the body follows the road at low frequency
/// # Ok::<(), ridelab::Error>(())
/// ```
pub fn bode(sys: &StateSpace, output: Output, input: Input, freq_hz: &[f64]) -> Result<BodeData> {
    bode_with(sys, output, input, freq_hz, PhaseBranch::Auto)
}

/// [`bode`] with the phase branch chosen.
pub fn bode_with(
    sys: &StateSpace,
    Output(output): Output,
    Input(input): Input,
    freq_hz: &[f64],
    branch: PhaseBranch,
) -> Result<BodeData> {
    let one = sys.select(&[input], &[output])?;
    let fr = freqresp(&one, freq_hz)?;
    let all: Vec<_> = (0..freq_hz.len()).map(|k| fr.at(k, 0, 0)).collect();
    // An exact zero has no dB value (an acceleration at 0 Hz, which the second-order route
    // gives as exactly 0): such points leave the curve and are listed; a channel that is zero
    // at every point is refused.
    let keep: Vec<usize> = (0..all.len()).filter(|&k| all[k].norm() != 0.0).collect();
    let omitted_freq_hz: Vec<f64> = (0..all.len())
        .filter(|&k| all[k].norm() == 0.0)
        .map(|k| freq_hz[k])
        .collect();
    let h: Vec<_> = keep.iter().map(|&k| all[k]).collect();
    let kept_hz: Vec<f64> = keep.iter().map(|&k| freq_hz[k]).collect();
    if let (true, Some(k)) = (keep.is_empty(), all.iter().position(|z| z.norm() == 0.0)) {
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
    let mut phase_deg = unwrap_deg(&h.iter().map(|z| z.arg().to_degrees()).collect::<Vec<_>>());
    let target = match branch {
        PhaseBranch::Principal => None,
        PhaseBranch::Near(deg) => Some(deg),
        PhaseBranch::Auto => Some(asymptotic_phase_deg(&one)?),
    };
    if let (Some(target), Some(&first)) = (target, phase_deg.first()) {
        let turns = ((first - target) / 360.0).round();
        // a tie (exactly 180° away) keeps the principal value
        if (first - target).abs() > 180.0 {
            for p in &mut phase_deg {
                *p -= 360.0 * turns;
            }
        }
    }
    Ok(BodeData {
        input: input.into(),
        output: output.into(),
        unit: ratio_unit(&one.outputs[0], &one.inputs[0]),
        freq_hz: kept_hz,
        magnitude_db: magnitude.iter().map(|m| 20.0 * m.log10()).collect(),
        magnitude,
        phase_deg,
        omitted_reason: (!omitted_freq_hz.is_empty())
            .then(|| "the response is exactly 0 there: no dB value or phase".to_string()),
        omitted_freq_hz,
    })
}

/// −90°·(poles − zeros at s = 0) of a one-channel system, turned half a turn towards 0° when
/// H(s)·s^k tends to a negative real number as s → 0 (k poles minus zeros at the origin). "At the origin" is within
/// the eigenvalue resolution of A.
fn asymptotic_phase_deg(one: &StateSpace) -> Result<f64> {
    let resolution = one.eigenvalue_resolution().max(f64::MIN_POSITIVE);
    let at_origin = |v: &[faer::c64]| v.iter().filter(|z| z.norm() <= resolution).count() as i64;
    let poles = one.poles()?;
    let zeros = crate::lti::transmission_zeros(one)?;
    let k = at_origin(&poles) - at_origin(&zeros.finite);
    // the sign of the low-frequency gain: H(s)·s^k at a small real s (the nearest non-origin
    // pole or zero sets the scale)
    let scale = poles
        .iter()
        .chain(&zeros.finite)
        .map(|z| z.norm())
        .filter(|&r| r > resolution)
        .fold(f64::INFINITY, f64::min);
    let s = if scale.is_finite() { 1e-3 * scale } else { 1.0 };
    let h = crate::lti::evaluate_at(one, faer::c64::new(s, 0.0))?[(0, 0)] * s.powi(k as i32);
    let base = -90.0 * k as f64;
    // a negative gain turns the asymptote half a turn towards 0° (−1/s² at 0°, −1/s at +90°,
    // −s at −90°, −1 at +180°)
    Ok(match (h.re < 0.0, base > 0.0) {
        (false, _) => base,
        (true, true) => base - 180.0,
        (true, false) => base + 180.0,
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
