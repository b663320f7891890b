//! Linear time-invariant systems: state space with named channels, feedback, frequency grids and
//! frequency responses. Physical models come from `model`; interpretation lives in `analysis`.

pub mod feedback;
pub mod freqresp;
pub mod grid;
pub mod state_space;

pub use feedback::close_static_loop;
pub use freqresp::{freqresp, FrequencyResponse};
pub use grid::{FrequencyGrid, Spacing};
pub use state_space::StateSpace;
