//! Linear time-invariant systems: state space with named channels, feedback, frequency grids and
//! frequency responses. Physical models come from `model`; interpretation lives in `analysis`.

pub(crate) mod condition;
pub(crate) mod damp;
pub(crate) mod direct;
pub mod discretize;
pub mod eigen;
pub(crate) mod expm;
pub mod fast_freqresp;
pub(crate) mod feedback;
pub mod freqresp;
pub(crate) mod grid;
pub(crate) mod hessenberg;
pub(crate) mod lyapunov;
pub mod modal;
pub mod random_system;
mod realize;
pub use realize::Realised;
pub(crate) mod scaling;
pub(crate) mod sigma;
pub mod state_space;
pub(crate) mod transfer_function;
pub(crate) mod zeros;

use faer::c64;
use serde::Serialize;

pub use damp::{damp, DampReport, Damping};
pub use fast_freqresp::{
    freqresp_blocks, freqresp_fast, freqresp_with, ResponsePath, ResponsePlan, Threads,
};
pub use feedback::close_static_loop;
pub use freqresp::{evaluate_at, freqresp, FrequencyResponse, ResponseAccuracy};
pub use grid::{FrequencyGrid, FrequencyUnit, Spacing};
pub use sigma::{sigma, SingularValues};
pub use state_space::{realisations, StateSpace};
pub use transfer_function::TransferFunction;
pub use zeros::{transmission_zeros, Zeros};

/// Eigenvalues of A are known to about ε·‖A‖; a real part smaller than this in magnitude is
/// indistinguishable from 0 (an undamped mode, not a decaying or growing one).
pub fn eigenvalue_resolution(a: &faer::Mat<f64>) -> f64 {
    64.0 * f64::EPSILON * a.norm_l2()
}

/// The entries of `mat` row by row (the `[output][input]` layout of the response kernels).
pub(crate) fn row_major(mat: &faer::Mat<f64>) -> Vec<f64> {
    (0..mat.nrows())
        .flat_map(|i| (0..mat.ncols()).map(move |j| mat[(i, j)]))
        .collect()
}

/// A complex number as JSON `{"re": .., "im": ..}`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ComplexValue {
    /// Real part.
    pub re: f64,
    /// Imaginary part.
    pub im: f64,
}

impl From<c64> for ComplexValue {
    fn from(z: c64) -> Self {
        ComplexValue { re: z.re, im: z.im }
    }
}
