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
    let psd = Weighted::new(f, s, &wts, &w2);
    let total = |lo, hi, weighted| psd.total(lo, hi, weighted);
    PsdComfort {
        a_w: total(f64::NEG_INFINITY, f64::INFINITY, true),
        rms: total(f64::NEG_INFINITY, f64::INFINITY, false),
        absorbed_power_w: if dir == Direction::Vertical {
            absorbed_power_psd(f, s)
        } else {
            0.0
        },
        bands: bands(&psd, dir),
    }
}

/// The one-third-octave bands of [`psd_comfort`] alone (the same bits), |W|² evaluated only at
/// the frequencies within the bands (1–80 Hz: a fifth of a 1 kHz recording's spectrum).
pub fn psd_bands(f: &[f64], s: &[f64], weighting: Weighting, dir: Direction) -> Vec<Band> {
    let wts = trapezoid_weights(f);
    let (lo, hi) = BANDS
        .map(band_edges)
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), (l, h)| {
            (lo.min(l), hi.max(h))
        });
    // A band reads |W|² only at its own frequencies (`band_total`'s filter).
    let w2: Vec<f64> = f
        .iter()
        .map(|&x| {
            if x >= lo && x < hi {
                weighting.magnitude(x).powi(2)
            } else {
                0.0
            }
        })
        .collect();
    bands(&Weighted::new(f, s, &wts, &w2), dir)
}

/// The bands' indices `k`: centres `10^(k/10)` Hz, 1–80 Hz.
const BANDS: std::ops::RangeInclusive<i32> = 0..=19;

/// The centre and edges `[lo, hi)` of band `k`.
fn band_edges(k: i32) -> (f64, f64) {
    let c = 10f64.powf(k as f64 / 10.0);
    (c * 10f64.powf(-0.05), c * 10f64.powf(0.05))
}

/// The one-third-octave bands of a weighted PSD.
fn bands(psd: &Weighted, dir: Direction) -> Vec<Band> {
    BANDS
        .map(|k| {
            let c = 10f64.powf(k as f64 / 10.0);
            let (lo, hi) = band_edges(k);
            let rms = psd.total(lo, hi, false);
            Band {
                centre_hz: c,
                rms,
                a_w: psd.total(lo, hi, true),
                fdp_exceeded: exceeded(Boundary::Fdp, dir, c, rms),
            }
        })
        .collect()
}

/// A PSD `s` on the grid `f` with its trapezoid weights `wts` and |W|² `w2`.
struct Weighted<'a> {
    f: &'a [f64],
    s: &'a [f64],
    wts: &'a [f64],
    w2: &'a [f64],
    /// `f` ascending (a spectrum's grid) and `s` as long.
    ascending: bool,
}

impl<'a> Weighted<'a> {
    fn new(f: &'a [f64], s: &'a [f64], wts: &'a [f64], w2: &'a [f64]) -> Self {
        let ascending = s.len() >= f.len() && f.windows(2).all(|p| p[0] <= p[1]);
        Weighted {
            f,
            s,
            wts,
            w2,
            ascending,
        }
    }

    /// `√Σ s·w (·|W|²)` over the frequencies in `[lo, hi)`, in the order of `f`. On an
    /// ascending grid only the run of frequencies in the band is visited: the same terms in the
    /// same order, so the same sum.
    fn total(&self, lo: f64, hi: f64, weighted: bool) -> f64 {
        let f = self.f;
        let (a, b) = if self.ascending {
            (
                f.partition_point(|x| *x < lo),
                f.partition_point(|x| *x < hi),
            )
        } else {
            (0, f.len())
        };
        f[a..b]
            .iter()
            .zip(&self.s[a.min(self.s.len())..])
            .zip(&self.wts[a..b])
            .zip(&self.w2[a..b])
            .filter(|(((fi, _), _), _)| **fi >= lo && **fi < hi)
            .map(|(((_, si), wi), w2i)| si * wi * if weighted { *w2i } else { 1.0 })
            .sum::<f64>()
            .sqrt()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The bands of `psd_bands` and of `psd_comfort` are the sums over every frequency of the
    /// grid filtered by band (the formula before the runs of an ascending grid), to the bit: on
    /// a Welch grid (0–500 Hz, 8,193 bins), on an uneven ascending grid, and on a grid out of
    /// order (every frequency visited).
    #[test]
    fn band_runs_are_the_filtered_sums() {
        let welch: Vec<f64> = (0..8193).map(|i| i as f64 * (500.0 / 8192.0)).collect();
        let uneven: Vec<f64> = (0..3000).map(|i| 0.05 * (i as f64).powf(1.3)).collect();
        let mut shuffled = uneven.clone();
        shuffled.reverse();
        shuffled.swap(10, 2000);
        for f in [welch, uneven, shuffled] {
            let s: Vec<f64> = f
                .iter()
                .map(|x| 0.01 / (1.0 + (x - 7.0).powi(2)) + 1e-4 * (x * 0.37).sin().abs())
                .collect();
            for (w, dir) in [
                (Weighting::Wk, Direction::Vertical),
                (Weighting::Wd, Direction::Horizontal),
            ] {
                let wts = trapezoid_weights(&f);
                let w2: Vec<f64> = f.iter().map(|x| w.magnitude(*x).powi(2)).collect();
                let sum = |lo: f64, hi: f64, weighted: bool| {
                    f.iter()
                        .zip(&s)
                        .zip(&wts)
                        .zip(&w2)
                        .filter(|(((fi, _), _), _)| **fi >= lo && **fi < hi)
                        .map(|(((_, si), wi), w2i)| si * wi * if weighted { *w2i } else { 1.0 })
                        .sum::<f64>()
                        .sqrt()
                };
                let full = psd_comfort(&f, &s, w, dir);
                let only = psd_bands(&f, &s, w, dir);
                assert_eq!(
                    full.a_w.to_bits(),
                    sum(f64::NEG_INFINITY, f64::INFINITY, true).to_bits()
                );
                assert_eq!(full.bands.len(), 20);
                for (k, (a, b)) in full.bands.iter().zip(&only).enumerate() {
                    let c = 10f64.powf(k as f64 / 10.0);
                    let (lo, hi) = (c * 10f64.powf(-0.05), c * 10f64.powf(0.05));
                    assert_eq!(a.rms.to_bits(), sum(lo, hi, false).to_bits(), "band {k}");
                    assert_eq!(a.a_w.to_bits(), sum(lo, hi, true).to_bits(), "band {k}");
                    assert_eq!(
                        (a.centre_hz.to_bits(), a.rms.to_bits(), a.a_w.to_bits()),
                        (b.centre_hz.to_bits(), b.rms.to_bits(), b.a_w.to_bits()),
                        "band {k}"
                    );
                    assert_eq!(a.fdp_exceeded, b.fdp_exceeded);
                }
            }
        }
    }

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
