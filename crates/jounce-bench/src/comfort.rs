//! Workload W5 of BENCHMARKS.md: ISO 2631-1 metrics of a long three-axis recording, streamed.

use jounce::comfort::filter::WeightingFilter;
use jounce::comfort::metrics::Accumulator;
use jounce::comfort::weighting::Weighting;
use serde_json::json;

use crate::print_json;

/// The W5 signal: a sum of sines plus uniform noise, generated on the fly (no storage). The
/// definition that [`w5_block`] computes faster (its test compares the two).
#[cfg_attr(not(test), allow(dead_code))]
pub fn w5_sample(axis: usize, i: usize, fs: f64, noise: &mut u64) -> f64 {
    let t = i as f64 / fs;
    // xorshift64: cheap, deterministic noise in [−0.5, 0.5).
    *noise ^= *noise << 13;
    *noise ^= *noise >> 7;
    *noise ^= *noise << 17;
    let u = (*noise >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
    let tau = 2.0 * std::f64::consts::PI;
    let (a1, f1, a2, f2) = [
        (0.3, 1.1, 0.2, 6.3),
        (0.25, 0.8, 0.15, 5.0),
        (0.8, 4.0, 0.4, 12.5),
    ][axis];
    a1 * (tau * f1 * t).sin() + a2 * (tau * f2 * t).sin() + 0.2 * u
}

/// W5 signal of one axis for samples `start..start + out.len()` into `out`: the same signal as
/// [`w5_sample`] with the sines stepped by rotation from their exact values at the block start.
pub fn w5_block(axis: usize, start: usize, fs: f64, noise: &mut u64, out: &mut [f64]) {
    let tau = 2.0 * std::f64::consts::PI;
    let (a1, f1, a2, f2) = [
        (0.3, 1.1, 0.2, 6.3),
        (0.25, 0.8, 0.15, 5.0),
        (0.8, 4.0, 0.4, 12.5),
    ][axis];
    let t0 = start as f64 / fs;
    let (mut s1, mut c1) = (tau * f1 * t0).sin_cos();
    let (mut s2, mut c2) = (tau * f2 * t0).sin_cos();
    let (d1, e1) = (tau * f1 / fs).sin_cos();
    let (d2, e2) = (tau * f2 / fs).sin_cos();
    for v in out.iter_mut() {
        *noise ^= *noise << 13;
        *noise ^= *noise >> 7;
        *noise ^= *noise << 17;
        let u = (*noise >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
        *v = a1 * s1 + a2 * s2 + 0.2 * u;
        (s1, c1) = (s1 * e1 + c1 * d1, c1 * e1 - s1 * d1);
        (s2, c2) = (s2 * e2 + c2 * d2, c2 * e2 - s2 * d2);
    }
}

/// W5: 3 axes × `points` samples (default 8 h at 1 kHz = 28.8 M when `points` is the w1
/// default), Wd on x, y and Wk on z, a_w, VDV, MTVV (1 s), crest factor; prints time and peak
/// memory. Streamed in blocks of 16,384 samples (generated, then filtered section by section),
/// one thread per axis.
pub fn w5(points: usize) -> Result<(), String> {
    let fs = 1000.0;
    let n = if points == 100_000 {
        8 * 3600 * 1000
    } else {
        points
    };
    let ws = [Weighting::Wd, Weighting::Wd, Weighting::Wk];
    let t = std::time::Instant::now();
    let mut accs: Vec<Accumulator> = ws
        .iter()
        .map(|w| {
            Accumulator::new(
                WeightingFilter::new(*w, fs).expect("1 kHz is enough"),
                1.0,
                0.0,
            )
        })
        .collect();
    let mut noise = [
        0x9E37_79B9_7F4A_7C15u64,
        0xD1B5_4A32_D192_ED03,
        0x8CB9_2BA7_2F3D_8DD7,
    ];
    std::thread::scope(|s| {
        for (k, (acc, noise)) in accs.iter_mut().zip(noise.iter_mut()).enumerate() {
            s.spawn(move || {
                let mut buf = vec![0.0; 1 << 14];
                let mut start = 0;
                while start < n {
                    let len = buf.len().min(n - start);
                    w5_block(k, start, fs, noise, &mut buf[..len]);
                    acc.push_block(&buf[..len]);
                    start += len;
                }
            });
        }
    });
    let metrics: Vec<_> = accs.iter().map(|a| a.finish()).collect();
    let secs = t.elapsed().as_secs_f64();
    let rss = std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines().find(|l| l.starts_with("VmHWM:")).and_then(|l| {
                l.split_whitespace()
                    .nth(1)
                    .and_then(|v| v.parse::<u64>().ok())
            })
        });
    print_json(&json!({
        "workload": "w5",
        "samples_per_axis": n,
        "seconds": secs,
        "peak_rss_kib": rss,
        "a_w": metrics.iter().map(|m| m.a_w).collect::<Vec<_>>(),
        "vdv": metrics.iter().map(|m| m.vdv).collect::<Vec<_>>(),
        "mtvv": metrics.iter().map(|m| m.mtvv).collect::<Vec<_>>(),
        "crest_factor": metrics.iter().map(|m| m.crest_factor).collect::<Vec<_>>(),
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The rotated sines stay within 1e-9 of the sample-by-sample signal over a block.
    #[test]
    fn blocks_are_the_w5_signal() {
        for axis in 0..3 {
            let (mut n1, mut n2) = (7u64, 7u64);
            let mut out = vec![0.0; 1 << 14];
            w5_block(axis, 123_456, 1000.0, &mut n1, &mut out);
            for (i, v) in out.iter().enumerate() {
                let want = w5_sample(axis, 123_456 + i, 1000.0, &mut n2);
                assert!((v - want).abs() < 1e-9, "{axis} {i}: {v} {want}");
            }
        }
    }
}
