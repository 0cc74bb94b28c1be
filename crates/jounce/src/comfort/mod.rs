//! Ride comfort and human vibration: ISO 2631-1 frequency weightings ([`weighting`]) and their
//! digital filters ([`filter`]), metrics ([`metrics`]), health and comfort assessment
//! ([`assessment`]), the 1985 exposure boundaries, Janeway and absorbed power
//! ([`iso2631_1985`]), comfort of model responses ([`model`]) and the streamed reader of
//! recordings ([`recording`]). The studies built on them are in [`crate::study::comfort`].

pub mod assessment;
mod fast_csv;
pub mod filter;
pub mod iso2631_1985;
pub mod metrics;
pub mod model;
pub mod recording;
pub mod weighting;
