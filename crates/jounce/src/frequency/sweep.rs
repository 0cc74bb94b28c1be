//! A sinusoidal road swept through speed (seeds S1/S4): road `z = A·sin(2πx/λ)`, vehicle speed V,
//! excitation frequency `f = V/λ`. Each contact sees the road delayed by its distance behind the
//! front contact; for a fixed wavelength that is a fixed phase `2π·Δx/λ`, whatever the speed.
//! The steady-state amplitude of an output is `|H(f)|·A`, its RMS `|H(f)|·A/√2`.

use serde::Serialize;

use super::{Excitation, FrequencyResponse, FrfError, Method, RoadSpeed, TrackCoupling};
use crate::model::Channel;

/// Statistics of one output over the sweep (as in S1's Table 3).
#[derive(Debug, Clone, Copy, Serialize)]
pub struct SweepStats {
    /// Smallest amplitude.
    pub min: f64,
    /// Largest amplitude.
    pub max: f64,
    /// Mean amplitude over the speed points.
    pub mean: f64,
    /// max − min.
    pub range: f64,
    /// Speed of the largest amplitude, m/s.
    pub speed_at_max_m_per_s: f64,
}

/// One output over the sweep.
#[derive(Debug, Clone, Serialize)]
pub struct SweepOutput {
    /// Channel name.
    pub name: String,
    /// Unit of the amplitude (the channel's unit).
    pub unit: String,
    /// Steady-state amplitude per speed.
    pub amplitude: Vec<f64>,
    /// Phase relative to the road under the front contact, degrees.
    pub phase_deg: Vec<f64>,
    /// RMS per speed (amplitude/√2).
    pub rms: Vec<f64>,
    /// Statistics over the sweep.
    pub stats: SweepStats,
}

/// The whole sweep.
#[derive(Debug, Clone, Serialize)]
pub struct SweepResult {
    /// Road wavelength, m.
    pub wavelength_m: f64,
    /// Road amplitude, m.
    pub amplitude_m: f64,
    /// Speeds, m/s.
    pub speed_m_per_s: Vec<f64>,
    /// Excitation frequencies V/λ, Hz.
    pub frequency_hz: Vec<f64>,
    /// Outputs.
    pub outputs: Vec<SweepOutput>,
}

/// Steady-state response to `z = amplitude·sin(2πx/wavelength)` at each speed.
pub fn sinusoidal_road(
    frf: &FrequencyResponse,
    wavelength: f64,
    amplitude: f64,
    speeds: &[f64],
    tracks: TrackCoupling,
    outputs: &[&Channel],
) -> Result<SweepResult, FrfError> {
    let freqs: Vec<f64> = speeds.iter().map(|v| v / wavelength).collect();
    let exc = Excitation::Road {
        speed: RoadSpeed::Wavelength(wavelength),
        tracks,
    };
    let r = frf.response(&exc, outputs, &freqs, Method::Auto)?;
    let outs = (0..outputs.len())
        .map(|o| {
            let amp: Vec<f64> = r.magnitude(o).iter().map(|m| m * amplitude).collect();
            let (mut min, mut max, mut sum, mut at) = (f64::INFINITY, f64::NEG_INFINITY, 0.0, 0);
            for (i, a) in amp.iter().enumerate() {
                min = min.min(*a);
                if *a > max {
                    max = *a;
                    at = i;
                }
                sum += a;
            }
            SweepOutput {
                name: outputs[o].name.clone(),
                unit: outputs[o].unit.to_string(),
                rms: amp.iter().map(|a| a / std::f64::consts::SQRT_2).collect(),
                phase_deg: r.phase_deg(o),
                stats: SweepStats {
                    min,
                    max,
                    mean: sum / amp.len().max(1) as f64,
                    range: max - min,
                    speed_at_max_m_per_s: speeds.get(at).copied().unwrap_or(f64::NAN),
                },
                amplitude: amp,
            }
        })
        .collect();
    Ok(SweepResult {
        wavelength_m: wavelength,
        amplitude_m: amplitude,
        speed_m_per_s: speeds.to_vec(),
        frequency_hz: freqs,
        outputs: outs,
    })
}
