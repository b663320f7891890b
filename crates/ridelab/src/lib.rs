//! ridelab: frequency-domain analysis of vehicle suspensions.
//!
//! Data flows one way: [`model`] (model file → vehicle → M, C, K) → [`lti`] (state space,
//! frequency response) → [`analysis`] (transmissibility, peaks, design comparison) →
//! [`plot`] and [`report`] (SVG, JSON/CSV, Markdown, HTML). The `ridelab` binary is thin glue
//! over this library; nothing here knows about the command line.
// Every public item says what it is: a library user reads these, not the code.
#![deny(missing_docs)]

pub mod analysis;
pub mod atomic;
pub mod budget;
pub mod channel;
pub mod error;
pub mod lti;
pub mod model;
pub mod plot;
pub mod report;
pub mod second_order;
pub mod settings;
pub mod time;

pub use channel::{Channel, Input, Output};
pub use error::{Error, Result};
pub use faer;
pub use faer::c64;
pub use lti::{freqresp, FrequencyGrid, FrequencyResponse, StateSpace};
pub use model::half_car::Corner;
pub use model::{FullCar, HalfCar, HalfCarDesign, Model, Multibody, QuarterCar, Vehicle};

/// The README's Rust examples, run by `cargo test` as doc-tests.
#[cfg(doctest)]
#[doc = include_str!("../../../README.md")]
pub struct ReadmeDoctests;
