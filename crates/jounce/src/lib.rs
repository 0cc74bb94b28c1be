//! # jounce
//!
//! Vehicle ride and vibration analysis. Vehicles are data: a TOML description of bodies, points and
//! force elements ([`model::VehicleSpec`]) is validated and assembled into one linear
//! [`model::Model`] (`M q̈ + C q̇ + K q = Kᵤ w + Cᵤ ẇ`) that every analysis works on.
//!
//! ```
//! let model = jounce::model::presets::load("quarter-car").unwrap().unwrap();
//! let modal = jounce::modal::modes(&model).unwrap();
//! assert_eq!(modal.modes.len(), 2);
//! assert!((modal.modes[0].undamped_hz - 1.0436).abs() < 1e-3);
//! ```
//!
//! The library does no I/O and prints nothing; front ends (the `jounce` CLI, later Python and
//! WebAssembly) do that.

#![warn(missing_docs)]

pub mod comfort;
pub mod error;
pub mod excitation;
pub mod frequency;
pub mod linalg;
pub mod modal;
pub mod model;
pub mod road;
pub mod spectral;
pub mod time;
pub mod units;

pub use error::ModelError;
pub use model::Model;
