//! Spectral estimation and random response: Welch PSD ([`welch`]), the PSD and ISO 8608 class of a
//! road profile ([`roughness`]), response of a model to a random road ([`random`], and exactly on
//! white-velocity roads, [`covariance`]).

pub mod covariance;
pub mod random;
pub mod roughness;
pub mod welch;
