//! A transmissibility panel: one index of a design comparison as an SVG, every design overlaid
//! (Zhang et al.'s Fig. 7 panels are drawn in the `ridelab-studies` crate).

use crate::analysis::coupling::IndexSpec;

/// One rendered panel: the index it shows and its SVG text.
#[derive(Debug, Clone)]
pub struct Panel {
    /// The index shown.
    pub spec: IndexSpec,
    /// The SVG's file name without `.svg`.
    pub file_stem: String,
    /// The SVG text.
    pub svg: String,
}
