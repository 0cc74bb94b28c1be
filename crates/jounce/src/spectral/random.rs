//! Response of a model to a random road: output PSDs, RMS and spectral moments.
//!
//! The road under the left and right tracks has elevation PSD `G(f) = Gd(f/V)/V` each and
//! coherence `γ(f/V)` between the tracks; every contact sees its track delayed by its distance
//! behind the front contact. With `H_L`, `H_R` the responses to the left and right tracks (the
//! frequency responses of [`crate::frequency`], wheelbase delays included), the output PSD is
//!
//! ```text
//! S_y(f) = G(f)·[ |H_L|² + |H_R|² + 2·γ·Re(H_L·H_R*) ]
//! ```
//!
//! (identical tracks: `|H_L + H_R|²·G`; independent: `(|H_L|² + |H_R|²)·G`). A single-track model
//! (all contacts on the centre line) gets `|H|²·G`. RMS over the grid by the trapezoidal rule.

use serde::Serialize;

use crate::frequency::{Excitation, FrequencyResponse, FrfError, Method, RoadSpeed, TrackCoupling};
use crate::model::{Channel, Track};
use crate::road::psd::RoadPsd;
use crate::road::synth::TrackModel;

/// A random road at a speed.
#[derive(Debug, Clone, Serialize)]
pub struct RandomRoad {
    /// Elevation spectrum of each track.
    pub psd: RoadPsd,
    /// Speed, m/s.
    pub speed: f64,
    /// Relation between the tracks.
    pub tracks: TrackModel,
}

/// One output's statistics.
#[derive(Debug, Clone, Serialize)]
pub struct RandomOutput {
    /// Channel name.
    pub name: String,
    /// Channel unit (PSD unit is unit²/Hz).
    pub unit: String,
    /// One-sided PSD per frequency, unit²/Hz.
    pub psd: Vec<f64>,
    /// RMS over the frequency grid.
    pub rms: f64,
    /// Spectral moments `m_k = ∫ f^k S(f) df` for k = 0, 2, 4 (f in Hz).
    pub moments: [f64; 3],
    /// Expected zero up-crossing rate √(m2/m0), Hz.
    pub zero_crossing_hz: f64,
}

/// Result of a random-response analysis.
#[derive(Debug, Clone, Serialize)]
pub struct RandomResult {
    /// Frequencies, Hz.
    pub frequency_hz: Vec<f64>,
    /// Road elevation PSD at each frequency, m²/Hz (one track).
    pub road_psd: Vec<f64>,
    /// Outputs.
    pub outputs: Vec<RandomOutput>,
}

/// Trapezoidal-rule weights: `∫ y dx ≈ Σ wᵢ yᵢ`.
fn trapezoid_weights(x: &[f64]) -> Vec<f64> {
    let n = x.len();
    (0..n)
        .map(|i| {
            let left = if i > 0 { x[i] - x[i - 1] } else { 0.0 };
            let right = if i + 1 < n { x[i + 1] - x[i] } else { 0.0 };
            0.5 * (left + right)
        })
        .collect()
}

/// Output PSDs and RMS values of `outputs` on the road.
pub fn random_response(
    frf: &FrequencyResponse,
    road: &RandomRoad,
    outputs: &[&Channel],
    frequency_hz: &[f64],
) -> Result<RandomResult, FrfError> {
    let v = road.speed;
    let g: Vec<f64> = frequency_hz
        .iter()
        .map(|f| road.psd.temporal(*f, v))
        .collect();
    let two_track = frf
        .model()
        .contacts
        .iter()
        .any(|c| c.track != Track::Center);
    let psd: Vec<Vec<f64>> = if two_track {
        let side = |t| Excitation::Road {
            speed: RoadSpeed::Fixed(v),
            tracks: t,
        };
        let hl = frf.response(
            &side(TrackCoupling::LeftOnly),
            outputs,
            frequency_hz,
            Method::Auto,
        )?;
        let hr = frf.response(
            &side(TrackCoupling::RightOnly),
            outputs,
            frequency_hz,
            Method::Auto,
        )?;
        (0..outputs.len())
            .map(|o| {
                (0..frequency_hz.len())
                    .map(|i| {
                        let (a, b) = (hl.values[o][i], hr.values[o][i]);
                        let gamma = road.tracks.coherence(frequency_hz[i] / v);
                        // = |a|² + |b|² + 2γ·Re(a·b*), written so it stays ≥ 0 in floating point.
                        g[i] * ((1.0 - gamma) * (a.norm_sqr() + b.norm_sqr())
                            + gamma * (a + b).norm_sqr())
                    })
                    .collect()
            })
            .collect()
    } else {
        let exc = Excitation::Road {
            speed: RoadSpeed::Fixed(v),
            tracks: TrackCoupling::InPhase,
        };
        let h = frf.response(&exc, outputs, frequency_hz, Method::Auto)?;
        (0..outputs.len())
            .map(|o| {
                h.values[o]
                    .iter()
                    .zip(&g)
                    .map(|(z, gi)| z.norm_sqr() * gi)
                    .collect()
            })
            .collect()
    };
    let wts = trapezoid_weights(frequency_hz);
    let outs = outputs
        .iter()
        .zip(psd)
        .map(|(ch, s)| {
            let mut moments = [0.0; 3];
            for ((w, f), si) in wts.iter().zip(frequency_hz).zip(&s) {
                let a = w * si;
                let f2 = f * f;
                moments[0] += a;
                moments[1] += a * f2;
                moments[2] += a * f2 * f2;
            }
            RandomOutput {
                name: ch.name.clone(),
                unit: ch.unit.to_string(),
                rms: moments[0].sqrt(),
                zero_crossing_hz: (moments[1] / moments[0]).sqrt(),
                moments,
                psd: s,
            }
        })
        .collect();
    Ok(RandomResult {
        frequency_hz: frequency_hz.to_vec(),
        road_psd: g,
        outputs: outs,
    })
}
