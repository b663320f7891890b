#![allow(dead_code)]
//! Independent reference (test oracle) for `multibody` models, written from the
//! model-file specification only: random legal vehicles (`generate`), an
//! energy-method assembler with direct second-order frequency responses
//! (`reference`) and random-road RMS by adaptive quadrature (`quadrature`).
pub mod generate;
pub mod quadrature;
pub mod reference;
