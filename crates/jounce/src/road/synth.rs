//! Random road profiles with a given PSD.
//!
//! Both methods draw one uniform random phase per harmonic from ChaCha8 seeded with the user's
//! seed (bit-reproducible on every platform: phases come from `next_u64`, not from a
//! floating-point distribution), with amplitudes `A_k = √(2·Gd(n_k)·Δn)` so that the expected
//! one-sided PSD is `Gd`:
//! - **inverse FFT** (default): harmonics on the FFT grid `n_k = k/L`, one real inverse FFT;
//! - **harmonic superposition**: the same sum evaluated directly (O(samples × harmonics)), a
//!   check on the FFT path and usable for non-uniform x.
//!
//! Two tracks: identical, independent, or partly coherent with `γ(n) = exp(−n·a)`: the right
//! track's harmonic is `γ·(left harmonic) + √(1−γ²)·(independent harmonic)`, which keeps its PSD
//! equal to the left's and gives coherence γ(n) between them. The same construction serves the
//! track-width model [`TrackModel::Width`], whose coherence depends on `n·T` (S2's roll input).

use std::f64::consts::PI;

use rand::rngs::ChaCha8Rng;
use rand::{Rng, SeedableRng};
use realfft::RealFftPlanner;
use serde::Serialize;

use super::psd::RoadPsd;

/// Relation of the right track to the left.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum TrackModel {
    /// Right = left.
    Identical,
    /// Right independent of left (same PSD).
    Independent,
    /// Coherence `γ(n) = exp(−n·a)` with `a` in metres (n in cycles/m).
    Exponential {
        /// Decay length a, m (0 = identical).
        a: f64,
    },
    /// Coherence that depends on wavenumber times track width (S2's roll input): with
    /// `u = (n·T/half)^power`, `γ(n) = 1/(1 + 2u)`, i.e. the normalized roll-to-bounce PSD ratio
    /// `G_φ·(T/2)²/G_z = (1 − γ)/(1 + γ) = u/(1 + u)` rises from 0 (long waves, the tracks move
    /// together) through ½ at `n·T = half` to 1 (short waves, independent tracks). The defaults
    /// `half = 0.25`, `power = 3` reproduce S2's two statements on a 1.5 m track (roll amplitude
    /// ≈ 10 % of the vertical at 0.011 cycle/ft, about equal at 0.1 cycle/ft); see
    /// `docs/excitation.md`.
    Width {
        /// Track width T, m (> 0).
        track: f64,
        /// The value of `n·T` (n in cycles/m, T in m) at which the roll PSD ratio is ½ (> 0).
        half: f64,
        /// Exponent of `n·T` (> 0).
        power: f64,
    },
}

/// Default `half` of [`TrackModel::Width`].
pub const WIDTH_HALF: f64 = 0.25;
/// Default `power` of [`TrackModel::Width`].
pub const WIDTH_POWER: f64 = 3.0;

impl TrackModel {
    /// Coherence between the tracks at `n` cycles/m.
    pub fn coherence(self, n: f64) -> f64 {
        match self {
            TrackModel::Identical => 1.0,
            TrackModel::Independent => 0.0,
            TrackModel::Exponential { a } => (-n * a).exp(),
            TrackModel::Width { track, half, power } => {
                1.0 / (1.0 + 2.0 * (n.abs() * track / half).powf(power))
            }
        }
    }

    /// Normalized roll input at `n` cycles/m: the ratio `G_φ·(T/2)²/G_z` of the roll PSD
    /// (roll `φ = (z_L − z_R)/T`) scaled by the half track to the bounce PSD (`z = (z_L + z_R)/2`)
    /// for two tracks of equal PSD and coherence γ: `(1 − γ)/(1 + γ)`. Its square root is the
    /// amplitude ratio S2 speaks of.
    pub fn roll_ratio(self, n: f64) -> f64 {
        let g = self.coherence(n);
        (1.0 - g) / (1.0 + g)
    }
}

/// Why a track-model description cannot be read.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct TrackModelError(pub String);

impl std::str::FromStr for TrackModel {
    type Err = TrackModelError;

    /// `identical`, `independent`, `coherent:a=LENGTH` (coherence `exp(−n·a)`, a ≥ 0, with a
    /// length unit: `coherent:a=0.5m`) or `width:t=LENGTH[,half=0.25][,power=3]` (the
    /// track-width model [`TrackModel::Width`]: `width:t=1.5m`).
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "identical" => Ok(TrackModel::Identical),
            "independent" => Ok(TrackModel::Independent),
            _ if s.starts_with("width:") => parse_width(&s["width:".len()..]),
            _ => {
                let v = s.strip_prefix("coherent:a=").ok_or_else(|| {
                    TrackModelError(format!(
                        "`{s}`: use identical, independent, coherent:a=METRES or width:t=METRES"
                    ))
                })?;
                let a = crate::units::parse_quantity(v, crate::units::Dimension::Length)
                    .map_err(|e| TrackModelError(e.to_string()))?;
                if a < 0.0 {
                    return Err(TrackModelError("coherent:a= must be ≥ 0".into()));
                }
                Ok(TrackModel::Exponential { a })
            }
        }
    }
}

/// `t=LENGTH[,half=X][,power=X]` of the track-width model.
fn parse_width(body: &str) -> Result<TrackModel, TrackModelError> {
    let (mut track, mut half, mut power) = (None, WIDTH_HALF, WIDTH_POWER);
    for item in body.split(',').filter(|i| !i.trim().is_empty()) {
        let (k, v) = item.split_once('=').ok_or_else(|| {
            TrackModelError(format!(
                "width: `{item}` is not KEY=VALUE; keys: t (track width, with a unit), half, power"
            ))
        })?;
        let (k, v) = (k.trim(), v.trim());
        let number = |name: &str| -> Result<f64, TrackModelError> {
            match v.parse::<f64>() {
                Ok(x) if x.is_finite() && x > 0.0 => Ok(x),
                _ => Err(TrackModelError(format!(
                    "width.{name}: `{v}` must be a positive number"
                ))),
            }
        };
        match k {
            "t" | "track" => {
                let t = crate::units::parse_quantity(v, crate::units::Dimension::Length)
                    .map_err(|e| TrackModelError(format!("width.t: {e}")))?;
                if !(t.is_finite() && t > 0.0) {
                    return Err(TrackModelError(format!(
                        "width.t: the track width must be > 0, got `{v}`"
                    )));
                }
                track = Some(t);
            }
            "half" => half = number("half")?,
            "power" => power = number("power")?,
            _ => {
                return Err(TrackModelError(format!(
                    "width: unknown key `{k}`; keys: t (track width, with a unit), half, power"
                )))
            }
        }
    }
    let track = track.ok_or_else(|| {
        TrackModelError("width: the track width t= is required (e.g. width:t=1.5m)".into())
    })?;
    Ok(TrackModel::Width { track, half, power })
}

impl std::fmt::Display for TrackModel {
    /// The form [`TrackModel`]'s `FromStr` reads (`coherent:a=0.5m`).
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            TrackModel::Identical => f.write_str("identical"),
            TrackModel::Independent => f.write_str("independent"),
            TrackModel::Exponential { a } => write!(f, "coherent:a={a}m"),
            TrackModel::Width { track, half, power } => {
                write!(f, "width:t={track}m,half={half},power={power}")
            }
        }
    }
}

/// Synthesis method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SynthMethod {
    /// One inverse real FFT.
    InverseFft,
    /// Direct sum of cosines.
    Harmonic,
}

impl std::str::FromStr for SynthMethod {
    type Err = SynthError;

    /// `fft` or `harmonic`.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "fft" => Ok(SynthMethod::InverseFft),
            "harmonic" => Ok(SynthMethod::Harmonic),
            m => Err(SynthError(format!("`{m}`: use fft or harmonic"))),
        }
    }
}

/// A synthesised two-track profile on a uniform grid.
#[derive(Debug, Clone, Serialize)]
pub struct Profile2 {
    /// Positions, m (0, dx, 2dx, …).
    pub x: Vec<f64>,
    /// Left-track elevation, m.
    pub left: Vec<f64>,
    /// Right-track elevation, m.
    pub right: Vec<f64>,
}

impl From<Profile2> for super::profile::UniformProfile {
    /// The two tracks as a profile the profile studies take (tracks `left` and `right`, the
    /// labels of a two-track profile read without a header).
    fn from(p: Profile2) -> Self {
        let dx = if p.x.len() > 1 { p.x[1] - p.x[0] } else { 0.0 };
        super::profile::UniformProfile {
            x: p.x,
            tracks: vec![("left".into(), p.left), ("right".into(), p.right)],
            dx,
        }
    }
}

/// Parameters of a synthesis.
#[derive(Debug, Clone, Copy)]
pub struct SynthSpec {
    /// Profile length, m.
    pub length: f64,
    /// Sample spacing, m.
    pub dx: f64,
    /// Band of harmonics, cycles/m (ISO 8608 band 0.011–2.83 by default).
    pub band: (f64, f64),
    /// Random seed.
    pub seed: u64,
    /// Track relation.
    pub tracks: TrackModel,
    /// Method.
    pub method: SynthMethod,
}

/// Why a synthesis cannot run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct SynthError(pub String);

fn uniform(rng: &mut ChaCha8Rng) -> f64 {
    (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// Synthesise a profile.
pub fn synthesize(psd: &RoadPsd, spec: &SynthSpec) -> Result<Profile2, SynthError> {
    let SynthSpec {
        length,
        dx,
        band: (n1, n2),
        seed,
        tracks,
        method,
    } = *spec;
    if !(length > 0.0 && dx > 0.0 && dx < length) {
        return Err(SynthError(format!(
            "need 0 < dx < length, got dx = {dx} m, length = {length} m"
        )));
    }
    if !(n1 >= 0.0 && n2 > n1) {
        return Err(SynthError(format!("invalid band {n1}…{n2} cycles/m")));
    }
    let nyquist = 0.5 / dx;
    if n2 > nyquist {
        return Err(SynthError(format!(
            "the band reaches {n2} cycles/m but dx = {dx} m resolves only up to {nyquist} cycles/m; use dx ≤ {} m",
            0.5 / n2
        )));
    }
    // The profile is one period of the harmonic sum: N = L/dx intervals, harmonics k/L, so its
    // variance is exactly Σ A_k²/2 and the last sample (x = L) repeats the first.
    let nfft = ((length / dx).round() as usize).max(2);
    let samples = nfft + 1;
    let dn = 1.0 / (nfft as f64 * dx);
    // Harmonics strictly below the Nyquist bin (k < N/2).
    let kmax = nfft.div_ceil(2);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    // For each harmonic: amplitude, left phase, independent phase (drawn for every k so the left
    // track does not depend on the track model).
    let mut amp = vec![0.0; kmax];
    let mut phi = vec![0.0; kmax];
    let mut psi = vec![0.0; kmax];
    for k in 1..kmax {
        let n = k as f64 * dn;
        phi[k] = 2.0 * PI * uniform(&mut rng);
        psi[k] = 2.0 * PI * uniform(&mut rng);
        if n >= n1 && n <= n2 {
            amp[k] = (2.0 * psd.spatial(n) * dn).sqrt();
        }
    }
    let gamma: Vec<f64> = (0..kmax).map(|k| tracks.coherence(k as f64 * dn)).collect();
    let x: Vec<f64> = (0..samples).map(|i| i as f64 * dx).collect();
    let (left, right) = match method {
        SynthMethod::InverseFft => {
            let mut planner = RealFftPlanner::<f64>::new();
            let inv = planner.plan_fft_inverse(nfft);
            let track = |coef: &dyn Fn(usize) -> (f64, f64)| -> Vec<f64> {
                let mut spec = inv.make_input_vec();
                for (k, s) in spec.iter_mut().enumerate().take(kmax).skip(1) {
                    let (re, im) = coef(k);
                    *s = realfft::num_complex::Complex::new(re / 2.0, im / 2.0);
                }
                let mut out = inv.make_output_vec();
                inv.process(&mut spec, &mut out)
                    .expect("sizes from the plan");
                out.push(out[0]);
                out
            };
            let left = track(&|k| (amp[k] * phi[k].cos(), amp[k] * phi[k].sin()));
            let right = track(&|k| {
                let g = gamma[k];
                let h = (1.0 - g * g).max(0.0).sqrt();
                (
                    amp[k] * (g * phi[k].cos() + h * psi[k].cos()),
                    amp[k] * (g * phi[k].sin() + h * psi[k].sin()),
                )
            });
            (left, right)
        }
        SynthMethod::Harmonic => {
            let active: Vec<usize> = (1..kmax).filter(|&k| amp[k] > 0.0).collect();
            let sum = |xi: f64, right: bool| -> f64 {
                active
                    .iter()
                    .map(|&k| {
                        let th = 2.0 * PI * k as f64 * dn * xi;
                        if right {
                            let g = gamma[k];
                            let h = (1.0 - g * g).max(0.0).sqrt();
                            amp[k] * (g * (th + phi[k]).cos() + h * (th + psi[k]).cos())
                        } else {
                            amp[k] * (th + phi[k]).cos()
                        }
                    })
                    .sum()
            };
            use crate::par::prelude::*;
            let left = x.par_iter().map(|&xi| sum(xi, false)).collect();
            let right = x.par_iter().map(|&xi| sum(xi, true)).collect();
            (left, right)
        }
    };
    Ok(Profile2 { x, left, right })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::road::profile::{ProfileData, UniformProfile};

    #[test]
    fn a_synthesis_as_a_profile_equals_its_text_read_back() {
        let spec = SynthSpec {
            length: 20.0,
            dx: 0.1,
            band: (0.011, 2.83),
            seed: 5,
            tracks: TrackModel::Independent,
            method: SynthMethod::InverseFft,
        };
        let p = synthesize(&RoadPsd::iso8608_class('D').unwrap(), &spec).unwrap();
        let text: String = (0..p.x.len())
            .map(|i| format!("{},{},{}\n", p.x[i], p.left[i], p.right[i]))
            .collect();
        let read = ProfileData::parse(&text).unwrap().uniform(None).unwrap();
        let u = UniformProfile::from(p);
        assert_eq!((&u.x, &u.tracks), (&read.x, &read.tracks));
        assert!((u.dx - 0.1).abs() < 1e-12 && (read.dx - 0.1).abs() < 1e-12);
    }
}
