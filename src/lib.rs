//! **ae**: aerospace vehicle modelling and simulation in Rust, re-creating the EASY5
//! Aerospace (AE) library with compiled models and exact Jacobians.
//!
//! - [`component!`]: declare a component (parameters, inputs, states, switch states,
//!   outputs, equations); the macro differentiates the equations at compile time.
//! - [`model!`]: declare a model's instances and connections; it flattens into one
//!   state-derivative function and one sparse Jacobian ([`runtime::Model`]).
//! - [`components`]: the AE library components (LL, LD, LO, LA, GU, UN, ...).
//! - [`runtime`]: integrators (Gear/BDF, Dormand-Prince, RK4), linear analysis,
//!   EASY5 file formats and results output.
//!
//! The README follows (its examples are tested).
#![doc = ""]
#![doc = include_str!("../README.md")]
// The demos are library code too: bad input is an error, never a panic.
#![cfg_attr(
    not(test),
    deny(clippy::unwrap_used, clippy::expect_used, clippy::panic)
)]

pub use ae_components as components;
pub use ae_macros::{component, library, model};
#[doc(hidden)]
pub use ae_macros::__flatten;
pub use ae_runtime as runtime;

pub mod demos;
