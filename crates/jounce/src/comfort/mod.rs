//! Ride comfort and human vibration: ISO 2631-1 frequency weightings ([`weighting`]). Metrics,
//! the 1985 exposure boundaries, Janeway and absorbed power are planned.

pub mod assessment;
pub mod filter;
pub mod iso2631_1985;
pub mod metrics;
pub mod model;
pub mod weighting;
