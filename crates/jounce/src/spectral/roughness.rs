//! Roughness of a road profile: PSD, octave-band means, ISO 8608 class, RMS elevation (the
//! profile's spectral analysis, above the road input layer).

use serde::Serialize;

use super::welch::{welch, Detrend, WelchError, WelchPsd};
use crate::road::psd::{iso8608_class_of, ISO8608_N0};

/// ISO 8608 classification band, cycles/m.
pub const CLASS_BAND: (f64, f64) = (0.011, 2.83);

/// Result of classifying a profile.
#[derive(Debug, Clone, Serialize)]
pub struct Classification {
    /// ISO 8608 class letter from Gd(n0) with w = 2.
    pub class: char,
    /// Fitted Gd(n0), m³, with w fixed at 2 (the basis of the class).
    pub gd_n0: f64,
    /// Free fit in log–log: Gd(n0) and waviness w.
    pub gd_n0_free: f64,
    /// Fitted waviness (for information; ISO classes assume 2).
    pub w_free: f64,
    /// Band actually used (limited by the record length and spacing), cycles/m.
    pub band: (f64, f64),
    /// Octave bands used: (centre cycles/m, mean PSD m³).
    pub octaves: Vec<(f64, f64)>,
    /// RMS elevation of the detrended profile (all wavelengths), m.
    pub rms_m: f64,
    /// RMS elevation inside the band used, from the PSD, m.
    pub rms_band_m: f64,
    /// The PSD estimate.
    pub psd: WelchPsd,
}

/// Mean of `psd` over each octave band [c/√2, c·√2] inside `band`, centres 2^k·n0.
pub fn octave_means(psd: &WelchPsd, band: (f64, f64)) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    for k in -8..=6 {
        let c = ISO8608_N0 * 2f64.powi(k);
        let (lo, hi) = (c / 2f64.sqrt(), c * 2f64.sqrt());
        if lo < band.0 * 0.999 || hi > band.1 * 1.001 {
            continue;
        }
        let vals: Vec<f64> = psd
            .frequency
            .iter()
            .zip(&psd.psd)
            .filter(|(n, _)| **n >= lo && **n < hi)
            .map(|(_, p)| *p)
            .collect();
        if vals.len() >= 2 {
            out.push((c, vals.iter().sum::<f64>() / vals.len() as f64));
        }
    }
    out
}

/// Welch segment length for a profile of `samples` at spacing `dx`: long enough to reach the
/// ISO 8608 band's lower end (one segment ≥ 1/0.011 m ≈ 91 m) when the record allows, and at most
/// half the record so that at least three segments are averaged.
pub fn segment_length(samples: usize, dx: f64) -> usize {
    let want = (1.0 / (CLASS_BAND.0 * dx)).ceil() as usize;
    let mut cap = 1usize;
    while cap * 2 <= samples / 2 {
        cap *= 2;
    }
    want.next_power_of_two().min(cap).max(64).min(samples)
}

/// Classify a uniformly sampled profile (spacing `dx`, m).
pub fn classify(z: &[f64], dx: f64) -> Result<Classification, WelchError> {
    let length = z.len() as f64 * dx;
    let nper = segment_length(z.len(), dx);
    let psd = welch(z, 1.0 / dx, nper, Detrend::Linear)?;
    // Octave averages need at least two bins per octave: lower edge ≥ 2 bins.
    let lo = CLASS_BAND.0.max(2.0 / (nper as f64 * dx));
    let hi = CLASS_BAND.1.min(0.4 / dx);
    if hi <= lo * 2.0 {
        return Err(WelchError(format!(
            "the profile ({length:.1} m at {dx} m spacing) covers too little of the ISO 8608 band {}–{} cycles/m",
            CLASS_BAND.0, CLASS_BAND.1
        )));
    }
    let octaves = octave_means(&psd, (lo, hi));
    if octaves.is_empty() {
        return Err(WelchError(
            "no complete octave band inside the record's range".into(),
        ));
    }
    // w = 2 fixed: log Gd(n0) = mean over octaves of log(P·(n/n0)²).
    let m = octaves.len() as f64;
    let gd_n0 = (octaves
        .iter()
        .map(|(n, p)| (p * (n / ISO8608_N0).powi(2)).ln())
        .sum::<f64>()
        / m)
        .exp();
    // Free fit: ln P = ln G0 − w·ln(n/n0).
    let xs: Vec<f64> = octaves.iter().map(|(n, _)| (n / ISO8608_N0).ln()).collect();
    let ys: Vec<f64> = octaves.iter().map(|(_, p)| p.ln()).collect();
    let (xm, ym) = (xs.iter().sum::<f64>() / m, ys.iter().sum::<f64>() / m);
    let sxx: f64 = xs.iter().map(|x| (x - xm).powi(2)).sum();
    let sxy: f64 = xs.iter().zip(&ys).map(|(x, y)| (x - xm) * (y - ym)).sum();
    let slope = if sxx > 0.0 { sxy / sxx } else { -2.0 };
    let rms_m = {
        let n = z.len() as f64;
        let mean = z.iter().sum::<f64>() / n;
        let tm = (n - 1.0) / 2.0;
        let stt: f64 = (0..z.len()).map(|i| (i as f64 - tm).powi(2)).sum();
        let b = z
            .iter()
            .enumerate()
            .map(|(i, v)| (v - mean) * (i as f64 - tm))
            .sum::<f64>()
            / stt;
        (z.iter()
            .enumerate()
            .map(|(i, v)| (v - mean - b * (i as f64 - tm)).powi(2))
            .sum::<f64>()
            / n)
            .sqrt()
    };
    let df = psd.frequency[1] - psd.frequency[0];
    let rms_band_m = psd
        .frequency
        .iter()
        .zip(&psd.psd)
        .filter(|(n, _)| **n >= lo && **n <= hi)
        .map(|(_, p)| p * df)
        .sum::<f64>()
        .sqrt();
    Ok(Classification {
        rms_band_m,
        class: iso8608_class_of(gd_n0),
        gd_n0,
        gd_n0_free: (ym - slope * xm).exp(),
        w_free: -slope,
        band: (lo, hi),
        octaves,
        rms_m,
        psd,
    })
}
