//! Workload W5 of BENCHMARKS.md: ISO 2631-1 metrics of a long three-axis recording, streamed.

use jounce::comfort::filter::WeightingFilter;
use jounce::comfort::metrics::Accumulator;
use jounce::comfort::weighting::Weighting;
use serde_json::json;

use crate::print_json;

/// The W5 signal: a sum of sines plus uniform noise, generated on the fly (no storage).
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

/// W5: 3 axes × `points` samples (default 8 h at 1 kHz = 28.8 M when `points` is the w1
/// default), Wd on x, y and Wk on z, a_w, VDV, MTVV (1 s), crest factor; prints time and peak
/// memory.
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
    for i in 0..n {
        for (k, acc) in accs.iter_mut().enumerate() {
            acc.push(w5_sample(k, i, fs, &mut noise[k]));
        }
    }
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
