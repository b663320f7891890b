//! What the responses mean: transmissibility, harmonic RMS, resonance peaks and the coupled vs
//! decoupled comparison. Raw responses come from `lti`; pictures and documents from `plot` and
//! `report`, which consume these results as plain data.

pub mod bode;
pub mod coupling;
pub mod modes;
pub mod transmissibility;

pub use coupling::{
    compare_designs, CouplingMetrics, DesignComparison, ZHANG_AMPLITUDE_M, ZHANG_INDEXES,
};
pub use transmissibility::{grid_peak, harmonic_rms, magnitude, refined_peak, Peak};
