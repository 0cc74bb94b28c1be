//! Excitations other than the road: force pulses ([`pulses`]) and the on-board sources of seed S2,
//! one file per kind — tire/wheel nonuniformity and imbalance ([`tire`]), the driveline
//! ([`driveline`]: driveshaft imbalance, universal joints), the engine ([`engine`]: firing;
//! [`powertrain`]: the powertrain on mounts) —,
//! the speeds that drive them ([`speed`]) and [`Source`], their text form and their harmonic
//! generalized forces at an operating point ([`source`]).

pub mod driveline;
pub mod engine;
pub mod powertrain;
pub mod pulses;
pub mod source;
pub mod speed;
pub mod tire;

pub use source::{Harmonic, Load, Operating, Source};
