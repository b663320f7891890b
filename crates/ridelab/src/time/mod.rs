//! Time responses: road signals (`road`, random profiles in `random_road`), exact linear simulation (`linear`), adaptive
//! integration with switching events (`ode`: Dormand–Prince, and a Rosenbrock-W scheme for the
//! MR damper's stiff states), the seeds' controlled suspensions
//! (`control`, `mr_damper`, `controlled`) and the equivalent transmissibility of nonlinear
//! designs (`equivalent`); a sink on a second thread (`pipeline`). Frequency-domain work lives in `lti` and `analysis`.

pub mod control;
pub mod controlled;
pub mod equivalent;
pub mod lift_off;
pub mod linear;
pub mod metrics;
pub mod mr_damper;
pub mod ode;
pub mod pipeline;
pub mod random_road;
pub mod response;
pub mod road;
pub mod scenario;

pub use linear::simulate_linear;
pub use response::{time_grid, SolverStats, TimeResponse};
pub use road::RoadSignal;
