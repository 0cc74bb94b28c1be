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
    /// The PSD estimate of a profile failed.
    #[error(transparent)]
    Welch(#[from] crate::spectral::welch::WelchError),
    /// The IRI of a profile failed.
    #[error(transparent)]
    Iri(#[from] iri::IriError),
}
