//! Comfort of model results: an acceleration channel's response to a sinusoidal road swept
//! through speed, or its PSD on a random road, judged by ISO 2631-1 weighting, the ISO 2631:1985
//! boundaries (per frequency or per one-third-octave band), Janeway and absorbed power.

use std::f64::consts::PI;

use serde::Serialize;

use super::iso2631_1985::{
    absorbed_power_psd, absorbed_power_sine, exceeded, janeway_ratio, Boundary, Direction,
};
use super::weighting::Weighting;

/// One speed of a sinusoidal-road sweep.
#[derive(Debug, Clone, Serialize)]
pub struct SinePoint {
    /// Speed, m/s.
    pub speed_m_per_s: f64,
    /// Excitation frequency, Hz.
    pub frequency_hz: f64,
    /// Unweighted RMS acceleration, m/s².
    pub rms: f64,
    /// Weighted RMS a_w, m/s².
    pub a_w: f64,
    /// Exposures whose 1985 FDP boundary the unweighted RMS exceeds.
    pub fdp_exceeded: Vec<&'static str>,
    /// Janeway ratio (> 1 fails), if 1–60 Hz.
    pub janeway: Option<f64>,
    /// Absorbed power, W (vertical channels).
    pub absorbed_power_w: f64,
}

/// Evaluate a sweep: `amplitude[i]` is the steady acceleration amplitude (m/s²) at `freq[i]`.
pub fn sine_sweep(
    speeds: &[f64],
    freqs: &[f64],
    amplitude: &[f64],
    weighting: Weighting,
    dir: Direction,
) -> Vec<SinePoint> {
    speeds
        .iter()
        .zip(freqs)
        .zip(amplitude)
        .map(|((v, f), a)| {
            let rms = a / 2f64.sqrt();
            let w = 2.0 * PI * f;
            SinePoint {
                speed_m_per_s: *v,
                frequency_hz: *f,
                rms,
                a_w: weighting.magnitude(*f) * rms,
                fdp_exceeded: exceeded(Boundary::Fdp, dir, *f, rms),
                janeway: if *f > 0.0 {
                    janeway_ratio(*f, a / (w * w))
                } else {
                    None
                },
                absorbed_power_w: if dir == Direction::Vertical {
                    absorbed_power_sine(*f, *a)
                } else {
                    0.0
                },
            }
        })
        .collect()
}

/// One-third-octave band result.
#[derive(Debug, Clone, Serialize)]
pub struct Band {
    /// Exact centre 10^(k/10) Hz.
    pub centre_hz: f64,
    /// Unweighted band RMS, m/s².
    pub rms: f64,
    /// Weighted band RMS, m/s².
    pub a_w: f64,
    /// Exposures whose 1985 FDP boundary the band RMS exceeds (at the band centre).
    pub fdp_exceeded: Vec<&'static str>,
}

/// Comfort of an acceleration PSD.
#[derive(Debug, Clone, Serialize)]
pub struct PsdComfort {
    /// Weighted RMS over the grid, m/s².
    pub a_w: f64,
    /// Unweighted RMS, m/s².
    pub rms: f64,
    /// Absorbed power, W (vertical).
    pub absorbed_power_w: f64,
    /// One-third-octave bands 1–80 Hz.
    pub bands: Vec<Band>,
}

fn trapezoid_weights(x: &[f64]) -> Vec<f64> {
    let n = x.len();
    (0..n)
        .map(|i| {
            let l = if i > 0 { x[i] - x[i - 1] } else { 0.0 };
            let r = if i + 1 < n { x[i + 1] - x[i] } else { 0.0 };
            0.5 * (l + r)
        })
        .collect()
}

/// Evaluate a one-sided acceleration PSD `(f, s)` in (m/s²)²/Hz.
pub fn psd_comfort(f: &[f64], s: &[f64], weighting: Weighting, dir: Direction) -> PsdComfort {
    let wts = trapezoid_weights(f);
    let w2: Vec<f64> = f.iter().map(|x| weighting.magnitude(*x).powi(2)).collect();
    let total = |lo: f64, hi: f64, weighted: bool| -> f64 {
        f.iter()
            .zip(s)
            .zip(&wts)
            .zip(&w2)
            .filter(|(((fi, _), _), _)| **fi >= lo && **fi < hi)
            .map(|(((_, si), wi), w2i)| si * wi * if weighted { *w2i } else { 1.0 })
            .sum::<f64>()
            .sqrt()
    };
    let bands = (0..=19)
        .map(|k| {
            let c = 10f64.powf(k as f64 / 10.0);
            let (lo, hi) = (c * 10f64.powf(-0.05), c * 10f64.powf(0.05));
            let rms = total(lo, hi, false);
            Band {
                centre_hz: c,
                rms,
                a_w: total(lo, hi, true),
                fdp_exceeded: exceeded(Boundary::Fdp, dir, c, rms),
            }
        })
        .collect();
    PsdComfort {
        a_w: total(f64::NEG_INFINITY, f64::INFINITY, true),
        rms: total(f64::NEG_INFINITY, f64::INFINITY, false),
        absorbed_power_w: if dir == Direction::Vertical {
            absorbed_power_psd(f, s)
        } else {
            0.0
        },
        bands,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn white_psd_weighted_rms_and_bands() {
        // White acceleration PSD S0 on 0.1–100 Hz: a_w² = S0·∫|W|² df, and the bands add up.
        let f: Vec<f64> = (0..=200_000)
            .map(|i| 0.1 + i as f64 * (99.9 / 200_000.0))
            .collect();
        let s = vec![0.01; f.len()];
        let r = psd_comfort(&f, &s, Weighting::Wk, Direction::Vertical);
        let mut int = 0.0;
        for i in 1..f.len() {
            let (a, b) = (
                Weighting::Wk.magnitude(f[i - 1]),
                Weighting::Wk.magnitude(f[i]),
            );
            int += 0.5 * (a * a + b * b) * (f[i] - f[i - 1]);
        }
        assert!((r.a_w / (0.01 * int).sqrt() - 1.0).abs() < 1e-6);
        assert!((r.rms - (0.01f64 * 99.9).sqrt()).abs() < 1e-9);
        // Band RMS of a white PSD: √(S0·bandwidth).
        let b10 = r
            .bands
            .iter()
            .find(|b| (b.centre_hz - 10.0).abs() < 1e-9)
            .unwrap();
        let bw = 10.0 * (10f64.powf(0.05) - 10f64.powf(-0.05));
        assert!((b10.rms / (0.01 * bw).sqrt() - 1.0).abs() < 1e-3);
    }

    #[test]
    fn sine_points() {
        let p = &sine_sweep(&[10.0], &[4.0], &[1.0], Weighting::Wk, Direction::Vertical)[0];
        assert!((p.rms - 1.0 / 2f64.sqrt()).abs() < 1e-15);
        assert!((p.a_w - Weighting::Wk.magnitude(4.0) / 2f64.sqrt()).abs() < 1e-15);
        // 0.707 m/s² at 4 Hz exceeds the FDP plateau for 2.5 h (0.71)? No: 0.7071 < 0.71.
        assert_eq!(p.fdp_exceeded, vec!["24 h", "16 h", "8 h", "4 h"]);
        assert!((p.janeway.unwrap() - 2.0 * PI * 4.0 / 12.6).abs() < 1e-12);
    }
}
