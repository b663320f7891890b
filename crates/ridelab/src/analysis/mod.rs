//! What the responses mean: transmissibility, harmonic RMS, resonance peaks and the coupled vs
//! decoupled comparison. Raw responses come from `lti`; pictures and documents from `plot` and
//! `report`, which consume these results as plain data.

pub mod bode;
pub mod comfort;
pub mod coupling;
pub mod modes;
pub mod quadrature;
pub mod random_response;
pub mod ride;
pub mod transmissibility;

pub use coupling::{
    compare_designs, CouplingMetrics, DesignComparison, COUPLING_AMPLITUDE_M, COUPLING_INDEXES,
};
pub use transmissibility::{grid_peak, harmonic_rms, magnitude, refined_peak, Peak};
