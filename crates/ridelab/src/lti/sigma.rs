//! Singular values of H(j2πf) over a grid — the MIMO gain envelope (MATLAB's `sigma`): the
//! largest is the worst-case gain over all input directions, the smallest the best. One-channel
//! magnitudes live in `analysis::transmissibility`.

use faer::{c64, Mat};
use serde::Serialize;

use crate::error::{Error, Result};
use crate::lti::{freqresp, StateSpace};

/// σ₁ ≥ σ₂ ≥ … of H at every grid frequency.
#[derive(Debug, Clone, Serialize)]
pub struct SingularValues {
    /// The grid, Hz.
    pub freq_hz: Vec<f64>,
    /// `[frequency][k]`, min(outputs, inputs) values each, non-increasing, in output units per
    /// input unit (the channels should share units for the envelope to mean something).
    pub values: Vec<Vec<f64>>,
}

/// The singular values of `sys`'s frequency response on `freq_hz` (one complex SVD per point).
///
/// ```
/// use ridelab::{faer::mat, lti::sigma, StateSpace};
/// // two decoupled first-order lags 1/(s+1) and 3/(s+2): at 0 Hz σ = (1.5, 1)
/// let sys = StateSpace::new(mat![[-1.0, 0.0], [0.0, -2.0]], mat![[1.0, 0.0], [0.0, 3.0]],
///                           mat![[1.0, 0.0], [0.0, 1.0]], mat![[0.0, 0.0], [0.0, 0.0]])?;
/// let s = sigma(&sys, &[0.0])?;
/// assert!((s.values[0][0] - 1.5).abs() < 1e-14 && (s.values[0][1] - 1.0).abs() < 1e-14);
/// # Ok::<(), ridelab::Error>(())
/// ```
pub fn sigma(sys: &StateSpace, freq_hz: &[f64]) -> Result<SingularValues> {
    let fr = freqresp(sys, freq_hz)?;
    let (ny, nu) = (sys.outputs.len(), sys.inputs.len());
    let values = (0..freq_hz.len())
        .map(|k| {
            let h = Mat::<c64>::from_fn(ny, nu, |i, j| fr.at(k, i, j));
            h.singular_values()
                .map_err(|e| Error::decomposition(format!("the SVD of H at {} Hz", freq_hz[k]), e))
        })
        .collect::<Result<Vec<_>>>()?;
    Ok(SingularValues {
        freq_hz: freq_hz.to_vec(),
        values,
    })
}
