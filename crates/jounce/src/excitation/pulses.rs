//! Force pulses `F(t)` (newtons), as in seed S3's Duffing study: half sine, quarter cosine,
//! exponential decay, step, and sums of them.
//!
//! Text form: `sine:force=1kN,duration=0.2s` (half sine), `cosine:…` (quarter cosine from F to
//! 0), `exp:force=1kN,tau=0.1s`, `step:force=1kN`, `harmonic:force=200N,frequency=12Hz` (a
//! steady sinusoid `F·sin(2πf·s)`, e.g. a wheel imbalance) (each with optional `at=`), joined by
//! `+`.

use std::f64::consts::PI;

use serde::Serialize;

use crate::road::shapes::{check_keys, get, params, parse_sum, ShapeError};
use crate::units::Dimension;

/// A force pulse.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Pulse {
    /// Half sine `F·sin(π·s/T)` on s = t − at ∈ [0, T].
    Sine {
        /// N.
        force: f64,
        /// s.
        duration: f64,
        /// Start, s.
        at: f64,
    },
    /// Quarter cosine `F·cos(π·s/(2T))` on [0, T]: starts at F, ends at 0.
    Cosine {
        /// N.
        force: f64,
        /// s.
        duration: f64,
        /// Start, s.
        at: f64,
    },
    /// `F·e^{−s/τ}` for s ≥ 0.
    Exponential {
        /// N.
        force: f64,
        /// Time constant, s.
        tau: f64,
        /// Start, s.
        at: f64,
    },
    /// `F` for s ≥ 0.
    Step {
        /// N.
        force: f64,
        /// Start, s.
        at: f64,
    },
    /// `F·sin(2π·f·s)` for s ≥ 0 (a harmonic excitation such as an imbalance).
    Harmonic {
        /// Amplitude, N.
        force: f64,
        /// Frequency, Hz.
        frequency: f64,
        /// Start, s.
        at: f64,
    },
    /// Sum of pulses.
    Sum(Vec<Pulse>),
}

impl Pulse {
    /// Parse the text form (see the module docs).
    pub fn parse(text: &str) -> Result<Pulse, ShapeError> {
        if let Some(parts) = parse_sum(text, Pulse::parse) {
            return parts.map(Pulse::Sum);
        }
        let (kind, args) = text.split_once(':').unwrap_or((text, ""));
        let kv = params(args);
        let (fo, ti) = (Dimension::Force, Dimension::Time);
        let pulse = match kind {
            "sine" | "cosine" => {
                check_keys(text, &kv, &["force", "duration", "at"])?;
                let (force, duration, at) = (
                    get(text, &kv, "force", fo, None)?,
                    get(text, &kv, "duration", ti, None)?,
                    get(text, &kv, "at", ti, Some(0.0))?,
                );
                if duration <= 0.0 {
                    return Err(ShapeError(format!("`{text}`: duration must be positive")));
                }
                if kind == "sine" {
                    Pulse::Sine {
                        force,
                        duration,
                        at,
                    }
                } else {
                    Pulse::Cosine {
                        force,
                        duration,
                        at,
                    }
                }
            }
            "exp" => {
                check_keys(text, &kv, &["force", "tau", "at"])?;
                let tau = get(text, &kv, "tau", ti, None)?;
                if tau <= 0.0 {
                    return Err(ShapeError(format!("`{text}`: tau must be positive")));
                }
                Pulse::Exponential {
                    force: get(text, &kv, "force", fo, None)?,
                    tau,
                    at: get(text, &kv, "at", ti, Some(0.0))?,
                }
            }
            "step" => {
                check_keys(text, &kv, &["force", "at"])?;
                Pulse::Step {
                    force: get(text, &kv, "force", fo, None)?,
                    at: get(text, &kv, "at", ti, Some(0.0))?,
                }
            }
            "harmonic" => {
                check_keys(text, &kv, &["force", "frequency", "at"])?;
                let frequency = get(text, &kv, "frequency", Dimension::Frequency, None)?;
                if frequency <= 0.0 {
                    return Err(ShapeError(format!("`{text}`: frequency must be positive")));
                }
                Pulse::Harmonic {
                    force: get(text, &kv, "force", fo, None)?,
                    frequency,
                    at: get(text, &kv, "at", ti, Some(0.0))?,
                }
            }
            _ => {
                return Err(ShapeError(format!(
                "unknown pulse `{text}`; use sine:, cosine:, exp:, step:, harmonic: (join with +)"
            )))
            }
        };
        Ok(pulse)
    }

    /// Shortest time over which the force changes appreciably (s), and the times where it or its
    /// slope jumps (for adaptive integrators).
    pub fn features(&self) -> (f64, Vec<f64>) {
        match self {
            Pulse::Sine { duration, at, .. } | Pulse::Cosine { duration, at, .. } => {
                (duration / 8.0, vec![*at, at + duration])
            }
            Pulse::Exponential { tau, at, .. } => (tau / 4.0, vec![*at]),
            Pulse::Step { at, .. } => (f64::INFINITY, vec![*at]),
            Pulse::Harmonic { frequency, at, .. } => (1.0 / (10.0 * frequency), vec![*at]),
            Pulse::Sum(v) => v.iter().fold((f64::INFINITY, vec![]), |(l, mut b), p| {
                let (lp, bp) = p.features();
                b.extend(bp);
                (l.min(lp), b)
            }),
        }
    }

    /// Force at time `t`, N.
    pub fn force(&self, t: f64) -> f64 {
        match self {
            Pulse::Sine {
                force,
                duration,
                at,
            } => {
                let s = t - at;
                if (0.0..=*duration).contains(&s) {
                    force * (PI * s / duration).sin()
                } else {
                    0.0
                }
            }
            Pulse::Cosine {
                force,
                duration,
                at,
            } => {
                let s = t - at;
                if (0.0..=*duration).contains(&s) {
                    force * (PI * s / (2.0 * duration)).cos()
                } else {
                    0.0
                }
            }
            Pulse::Exponential { force, tau, at } => {
                let s = t - at;
                if s >= 0.0 {
                    force * (-s / tau).exp()
                } else {
                    0.0
                }
            }
            Pulse::Step { force, at } => {
                if t >= *at {
                    *force
                } else {
                    0.0
                }
            }
            Pulse::Harmonic {
                force,
                frequency,
                at,
            } => {
                if t >= *at {
                    force * (2.0 * PI * frequency * (t - at)).sin()
                } else {
                    0.0
                }
            }
            Pulse::Sum(v) => v.iter().map(|p| p.force(t)).sum(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn integral(f: impl Fn(f64) -> f64, a: f64, b: f64) -> f64 {
        let n = 200_000;
        let h = (b - a) / n as f64;
        (0..n).map(|i| f(a + (i as f64 + 0.5) * h) * h).sum()
    }

    #[test]
    fn pulse_values_and_impulses() {
        let s = Pulse::parse("sine:force=1kN,duration=0.2s").unwrap();
        assert!((integral(|t| s.force(t), -1.0, 1.0) - 2.0 * 1000.0 * 0.2 / PI).abs() < 1e-6);
        let c = Pulse::parse("cosine:force=1kN,duration=0.2s").unwrap();
        assert!((c.force(0.0) - 1000.0).abs() < 1e-12 && c.force(0.2).abs() < 1e-9);
        let e = Pulse::parse("exp:force=500N,tau=0.1s,at=1s").unwrap();
        assert!((e.force(1.1) - 500.0 * (-1.0f64).exp()).abs() < 1e-12 && e.force(0.9) == 0.0);
        let combo = Pulse::parse("step:force=100N + exp:force=500N,tau=0.1s,at=1s").unwrap();
        assert!((combo.force(1.1) - 100.0 - e.force(1.1)).abs() < 1e-12);
    }

    #[test]
    fn bad_pulses() {
        assert!(Pulse::parse("sine:force=1kN")
            .unwrap_err()
            .0
            .contains("duration"));
        assert!(Pulse::parse("exp:force=1kN,tau=1kg").is_err());
    }
}
