//! Roads: roughness spectra ([`psd`]), random profile synthesis ([`synth`]) and profile analysis
//! ([`analysis`]). Conventions for PSDs (one-sided, cycles/m) are stated in [`psd`] and
//! `docs/roads.md`.

pub mod analysis;
pub mod iri;
pub mod profile;
pub mod psd;
pub mod shapes;
pub mod synth;

pub use psd::RoadPsd;
