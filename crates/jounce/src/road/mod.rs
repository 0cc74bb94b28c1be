//! Roads, the input layer: roughness spectra ([`psd`]), random profile synthesis ([`synth`]),
//! profiles ([`profile`]), measured sample profiles ([`samples`]) and shapes ([`shapes`]). Conventions for PSDs (one-sided, cycles/m) are
//! stated in [`psd`] and `docs/roads.md`. Analyses of a profile live above this layer: its
//! PSD and ISO 8608 class in `spectral::roughness`, its IRI (a vehicle on it) in `ride::iri`.

pub mod profile;
pub mod psd;
pub mod samples;
pub mod shapes;
pub mod synth;

pub use psd::RoadPsd;

/// A failure of the road layer: a spectrum, a synthesis, a shape, a profile or its analysis.
/// Each keeps the message of the function that failed; [`crate::Error::Road`] carries it.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum RoadError {
    /// A road spectrum is invalid.
    #[error(transparent)]
    Psd(#[from] psd::PsdError),
    /// A synthesis cannot run.
    #[error(transparent)]
    Synth(#[from] synth::SynthError),
    /// The two-track model cannot be read.
    #[error(transparent)]
    Tracks(#[from] synth::TrackModelError),
    /// A deterministic shape is invalid.
    #[error(transparent)]
    Shape(#[from] shapes::ShapeError),
    /// A profile is unusable (too short, not increasing, not finite).
    #[error(transparent)]
    Profile(#[from] profile::ProfileError),
}
