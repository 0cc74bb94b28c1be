//! Spectral estimation and random response: Welch PSD ([`welch`]), response of a model to a
//! random road ([`random`]).

pub mod covariance;
pub mod random;
pub mod welch;
