//! Roads, the input layer: roughness spectra ([`psd`]), random profile synthesis ([`synth`]),
//! profiles ([`profile`]) and shapes ([`shapes`]). Conventions for PSDs (one-sided, cycles/m) are
//! stated in [`psd`] and `docs/roads.md`. Analyses of a profile live above this layer: its
//! PSD and ISO 8608 class in `spectral::roughness`, its IRI (a vehicle on it) in `ride::iri`.

pub mod profile;
pub mod psd;
pub mod shapes;
pub mod synth;

pub use psd::RoadPsd;
