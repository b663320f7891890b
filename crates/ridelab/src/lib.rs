//! ridelab: frequency-domain analysis of vehicle suspensions.
//!
//! A model (a quarter, half or full car, or any vehicle as bodies, springs and contacts) becomes
//! M, C and K, then a state space with named inputs and outputs; from there come frequency
//! responses and transmissibility, modes, and RMS on ISO 8608 random roads with ISO 2631-1
//! comfort. The five things people do, each runnable as it stands:
//!
//! **1. Load or build a model.** A model file, or its text (the format is in the repository's
//! `docs/model-files.md`); every value is checked, and an error names the field, the value and
//! the rule.
//!
//! ```
//! use ridelab::Model;
//! let text = r#"{"name": "my car", "quarter_car": {"sprung_mass_kg": 300, "unsprung_mass_kg": 40,
//!   "spring_stiffness_n_per_m": 2e4, "damping_n_s_per_m": 1500, "tyre_stiffness_n_per_m": 2e5}}"#;
//! let model = Model::from_json_str(text, "my_car.json")?; // or Model::from_file(path)
//! assert_eq!(model.kind(), "quarter car");
//! let zhang = Model::zhang2016(); // the built-in Table 1 half car of Zhang et al. (2016)
//! # Ok::<(), ridelab::Error>(())
//! ```
//!
//! **2. A design's state space**, with named channels (`Model::design_names` lists them).
//!
//! ```
//! let model = ridelab::Model::zhang2016();
//! let sys = model.state_space(Some("dual_damper"))?;
//! assert!(sys.inputs().iter().any(|c| c.name == "road_front"));
//! # Ok::<(), ridelab::Error>(())
//! ```
//!
//! **3. Frequency response and transmissibility**, complex H(j2πf) by a direct solve, never
//! through polynomials.
//!
//! ```
//! use ridelab::{freqresp, FrequencyGrid, Input, Model, Output};
//! let sys = Model::zhang2016().state_space(Some("coupled"))?;
//! let grid = FrequencyGrid::linear(0.0, 20.0, 401)?; // Hz
//! let h = freqresp(&sys, grid.freq_hz())?;
//! let t = h.channel(Output("body_disp"), Input("road_front"))?;
//! assert!(t[0].norm() > 0.0 && t[0].norm() < 1.0); // at 0 Hz the centre rises by part of the front road
//! # Ok::<(), ridelab::Error>(())
//! ```
//!
//! **4. Modes**: natural and damped frequencies, damping ratios, named by what moves.
//!
//! ```
//! use ridelab::analysis::modes::modes;
//! let model = ridelab::Model::zhang2016();
//! let sys = model.state_space(Some("coupled"))?;
//! let m = modes(&sys, &model.modal_coordinates(), model.axle_distances_m())?;
//! assert!(m.iter().any(|x| x.oscillatory && x.natural_freq_hz > 1.0 && x.natural_freq_hz < 1.5));
//! # Ok::<(), ridelab::Error>(())
//! ```
//!
//! **5. Random-road RMS and comfort** (ISO 8608 road at a speed, exact Lyapunov or spectral
//! route, ISO 2631-1 weighting):
//!
//! ```
//! use ridelab::analysis::random_response::{RoadExcitation, RoadModel};
//! use ridelab::analysis::ride::{rms, Method};
//! use ridelab::road::{RoadClass, RoadSpectrum};
//! let model = ridelab::Model::zhang2016();
//! let sys = model.state_space(Some("coupled"))?;
//! // each wheel on its own class C road at 20 m/s (RoadModel::default(): the rear follows the front)
//! let road = RoadSpectrum::iso8608(RoadClass::C);
//! let exc = RoadExcitation::for_model(&model, road, 20.0, RoadModel::Independent)?;
//! let r = rms(&model, &sys, &exc, Method::Auto, 1e-8)?;
//! assert!(r.rms("body_accel").is_some_and(|a| a > 0.1 && a < 10.0));
//! assert!(r.comfort.is_some());
//! # Ok::<(), ridelab::Error>(())
//! ```
//!
//! [`prelude`] imports all of the above at once.
//!
//! Data flows one way: [`model`] (model file → vehicle → M, C, K) → [`lti`] (state space,
//! frequency response) → [`analysis`] (transmissibility, modes, random roads, comfort) →
//! [`plot`] and [`report`] (SVG, JSON/CSV, Markdown, HTML); [`time`] (time responses,
//! controllers, the MR damper) sits beside [`analysis`], both reading roads from [`road`]
//! (ISO 8608 spectra); [`sweep`] evaluates both over a grid of designs. Errors name the library's own
//! parameters (`` `duration_s` ``), never a command-line flag; limits such as the memory budget
//! are [`settings`] the caller sets. The seed papers' reproductions live in the
//! `ridelab-studies` crate and the command line in `ridelab-cli`; nothing here depends on them.
//!
//! Features: `report` (default) brings [`report`] and, through `plot`, [`plot`]. A program that
//! only wants numbers depends on `ridelab` with `default-features = false` and builds without
//! the SVG and Markdown/HTML crates (the Python module does).
// Every public item says what it is: a library user reads these, not the code.
#![deny(missing_docs)]

pub mod analysis;
pub mod atomic;
pub mod budget;
pub mod channel;
pub mod decouple;
pub mod error;
pub mod lti;
pub mod model;
pub mod optimize;
#[cfg(feature = "plot")]
pub mod plot;
#[cfg(feature = "report")]
pub mod report;
mod rng;
pub mod road;
pub mod second_order;
pub mod settings;
pub mod sweep;
pub mod time;

pub use channel::{Channel, Input, Output};
pub use error::{Error, Result};
/// faer, the linear algebra the library is built on: a [`StateSpace`] is built from, and gives,
/// `faer::Mat`s of this version.
pub use faer;
pub use faer::c64;
pub use lti::{freqresp, FrequencyGrid, FrequencyResponse, StateSpace};
pub use model::half_car::Corner;
pub use model::{FullCar, HalfCar, HalfCarDesign, Model, Multibody, QuarterCar, Vehicle};

/// The front API in one import: models, systems, frequency responses, modes, roads and RMS,
/// controllers. Everything else is reachable by its module path.
///
/// ```
/// use ridelab::prelude::*;
/// let model = Model::zhang2016();
/// let sys = model.state_space(None)?;
/// let h = freqresp(&sys, FrequencyGrid::linear(0.5, 20.0, 40)?.freq_hz())?;
/// let road = RoadSpectrum::iso8608(RoadClass::B);
/// let exc = RoadExcitation::for_model(&model, road, 25.0, RoadModel::default())?;
/// let r = rms(&model, &sys, &exc, Method::Auto, 1e-8)?;
/// assert!(h.channel(Output("body_accel"), Input("road_front"))?.len() == 40);
/// assert!(r.rms("body_accel").is_some());
/// # Ok::<(), Error>(())
/// ```
pub mod prelude {
    pub use crate::analysis::modes::modes;
    pub use crate::analysis::random_response::{RoadExcitation, RoadModel, Tracks};
    pub use crate::analysis::ride::{rms, Method};
    pub use crate::lti::{freqresp, FrequencyGrid, FrequencyResponse, StateSpace};
    pub use crate::road::{Coherence, RoadClass, RoadSpectrum};
    pub use crate::time::control::{ControllerSpec, SemiActive};
    pub use crate::{c64, Error, Input, Model, Output, Result, Vehicle};
}

/// The README's Rust examples, run by `cargo test` as doc-tests.
#[cfg(doctest)]
#[doc = include_str!("../../../README.md")]
pub struct ReadmeDoctests;

/// docs/library.md's Rust example, run as a doc-test like the README's.
#[cfg(doctest)]
#[doc = include_str!("../../../docs/library.md")]
pub struct LibraryDocDoctests;
