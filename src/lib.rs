//! # stormlife
//!
//! Monte Carlo life-cycle fatigue reliability of existing long-span steel bridges under traffic,
//! everyday wind and non-stationary hurricane wind, with corrosion (Zhang, Cai, Pan & Zhang 2014,
//! JWEIA; the method is in `docs/METHOD.md`).
//!
//! Data flow, one module per stage: [`study`] → [`sampler`] → [`fields`] (road, wind) →
//! [`structure`] + [`vehicles`] + [`aero`] → [`dynamics`] → [`fatigue`] → [`lifecycle`] →
//! [`output`]. [`pipeline`] is the one module that knows the whole chain; kernels never see
//! paths, study types or threads. [`random`] is the only place that builds random generators.

// Errors are on the cold path and carry the file, key and value a user needs; their size does
// not matter, so the large-error lint is off for the crate.
#![allow(clippy::result_large_err)]

pub mod aero;
pub mod dynamics;
pub mod error;
pub mod fatigue;
pub mod fields;
pub mod input;
pub mod lifecycle;
pub mod output;
pub mod pipeline;
pub mod random;
pub mod sampler;
pub mod scene;
pub mod structure;
pub mod study;
pub mod vehicles;

pub use error::{Error, Result};

/// Standard acceleration of gravity (m/s²; 3rd CGPM 1901, ISO 80000-3).
pub const G_MPS2: f64 = 9.80665;
