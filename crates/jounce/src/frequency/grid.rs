//! Frequency grids.

use serde::Serialize;

/// A set of frequencies, Hz.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum FrequencyGrid {
    /// `points` evenly spaced from `from` to `to` inclusive.
    Linear {
        /// First frequency, Hz.
        from: f64,
        /// Last frequency, Hz.
        to: f64,
        /// Number of points (≥ 1).
        points: usize,
    },
    /// `points` logarithmically spaced from `from` to `to` inclusive (both > 0).
    Log {
        /// First frequency, Hz.
        from: f64,
        /// Last frequency, Hz.
        to: f64,
        /// Number of points (≥ 1).
        points: usize,
    },
    /// Given frequencies.
    Explicit(Vec<f64>),
}

/// Why a grid is invalid.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct GridError(pub String);

impl FrequencyGrid {
    /// The frequencies, validated: finite, non-negative, and for a log grid positive.
    pub fn frequencies(&self) -> Result<Vec<f64>, GridError> {
        let v = match *self {
            FrequencyGrid::Linear { from, to, points }
            | FrequencyGrid::Log { from, to, points } => {
                if points == 0 {
                    return Err(GridError("a grid needs at least one point".into()));
                }
                if !(from.is_finite() && to.is_finite() && from >= 0.0 && to >= from) {
                    return Err(GridError(format!(
                        "frequency range {from} … {to} Hz is invalid: need 0 ≤ from ≤ to"
                    )));
                }
                let log = matches!(self, FrequencyGrid::Log { .. });
                if log && from <= 0.0 {
                    return Err(GridError(
                        "a logarithmic grid must start above 0 Hz (use a linear grid to include 0)"
                            .into(),
                    ));
                }
                if points == 1 {
                    return Ok(vec![from]);
                }
                let last = (points - 1) as f64;
                (0..points)
                    .map(|i| {
                        let t = i as f64 / last;
                        if log {
                            from * (to / from).powf(t)
                        } else {
                            from + (to - from) * t
                        }
                    })
                    .collect()
            }
            FrequencyGrid::Explicit(ref f) => f.clone(),
        };
        if let Some(bad) = v.iter().find(|f| !(f.is_finite() && **f >= 0.0)) {
            return Err(GridError(format!(
                "frequency {bad} Hz is not a finite non-negative number"
            )));
        }
        Ok(v)
    }
}
