//! Summary statistics of a recorded channel: min, max, mean, RMS (one vectorised pass),
//! peak-to-peak, peak time, overshoot and settling time.

use serde::Serialize;

/// Summary of one channel.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ChannelStats {
    /// Smallest value.
    pub min: f64,
    /// Largest value.
    pub max: f64,
    /// Mean.
    pub mean: f64,
    /// Root mean square (about zero, i.e. about the static equilibrium).
    pub rms: f64,
    /// max − min.
    pub peak_to_peak: f64,
    /// Value at the end.
    pub final_value: f64,
    /// Time of the largest |value|, s.
    pub peak_time: f64,
    /// Overshoot beyond the final value as a percentage of the change from the initial value
    /// (None when the channel returns to its initial value, e.g. after a bump, or has not
    /// settled by the end of the run).
    pub overshoot_percent: Option<f64>,
    /// Last time the channel is outside the settling band around its final value, s (the band is
    /// `settling_band` × the change, or × the peak excursion when there is no net change); None
    /// if it is still outside the band in the last 5 % of the run (not settled).
    pub settling_time: Option<f64>,
}

/// Min, max, sum and sum of squares in one pass.
#[inline(always)]
fn moments_generic(y: &[f64]) -> (f64, f64, f64, f64) {
    // Eight independent accumulators: the sums are latency-bound otherwise. (`if` rather than
    // `f64::min`: the comparison form vectorises; the values are finite here or the run has
    // been refused as diverged.)
    const L: usize = 8;
    let (mut mn, mut mx, mut su, mut sq2) = (
        [f64::INFINITY; L],
        [f64::NEG_INFINITY; L],
        [0.0; L],
        [0.0; L],
    );
    let mut chunks = y.chunks_exact(L);
    for c in &mut chunks {
        for l in 0..L {
            mn[l] = if c[l] < mn[l] { c[l] } else { mn[l] };
            mx[l] = if c[l] > mx[l] { c[l] } else { mx[l] };
            su[l] += c[l];
            sq2[l] += c[l] * c[l];
        }
    }
    for (l, v) in chunks.remainder().iter().enumerate() {
        mn[l] = mn[l].min(*v);
        mx[l] = mx[l].max(*v);
        su[l] += v;
        sq2[l] += v * v;
    }
    (
        mn.iter().copied().fold(f64::INFINITY, f64::min),
        mx.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        su.iter().sum(),
        sq2.iter().sum(),
    )
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn moments_avx2(y: &[f64]) -> (f64, f64, f64, f64) {
    use std::arch::x86_64::*;
    let n8 = y.len() / 8 * 8;
    let p = y.as_ptr();
    let (mut mn0, mut mn1) = (_mm256_set1_pd(f64::INFINITY), _mm256_set1_pd(f64::INFINITY));
    let (mut mx0, mut mx1) = (
        _mm256_set1_pd(f64::NEG_INFINITY),
        _mm256_set1_pd(f64::NEG_INFINITY),
    );
    let (mut s0, mut s1, mut q0, mut q1) = (
        _mm256_setzero_pd(),
        _mm256_setzero_pd(),
        _mm256_setzero_pd(),
        _mm256_setzero_pd(),
    );
    let mut i = 0;
    while i < n8 {
        let a = _mm256_loadu_pd(p.add(i));
        let b = _mm256_loadu_pd(p.add(i + 4));
        mn0 = _mm256_min_pd(mn0, a);
        mn1 = _mm256_min_pd(mn1, b);
        mx0 = _mm256_max_pd(mx0, a);
        mx1 = _mm256_max_pd(mx1, b);
        s0 = _mm256_add_pd(s0, a);
        s1 = _mm256_add_pd(s1, b);
        q0 = _mm256_fmadd_pd(a, a, q0);
        q1 = _mm256_fmadd_pd(b, b, q1);
        i += 8;
    }
    let lanes = |v: __m256d| -> [f64; 4] { std::mem::transmute(v) };
    let (mut mn, mut mx, mut su, mut sq) = (f64::INFINITY, f64::NEG_INFINITY, 0.0, 0.0);
    for l in 0..4 {
        mn = mn.min(lanes(mn0)[l]).min(lanes(mn1)[l]);
        mx = mx.max(lanes(mx0)[l]).max(lanes(mx1)[l]);
        su += lanes(s0)[l] + lanes(s1)[l];
        sq += lanes(q0)[l] + lanes(q1)[l];
    }
    for v in &y[n8..] {
        mn = mn.min(*v);
        mx = mx.max(*v);
        su += v;
        sq += v * v;
    }
    (mn, mx, su, sq)
}

fn moments(y: &[f64]) -> (f64, f64, f64, f64) {
    #[cfg(target_arch = "x86_64")]
    {
        if crate::linalg::simd::has_avx2_fma() {
            // SAFETY: the CPU has AVX2 and FMA (checked at run time).
            return unsafe { moments_avx2(y) };
        }
    }
    moments_generic(y)
}

/// Summary statistics of a sampled channel.
pub fn channel_stats(time: &[f64], y: &[f64], band: f64) -> ChannelStats {
    let n = y.len().max(1) as f64;
    let (min, max, sum, sq) = moments(y);
    let peak = max.abs().max(min.abs());
    let peak_time = time
        .iter()
        .zip(y)
        .find(|(_, v)| v.abs() == peak)
        .map_or(0.0, |(t, _)| *t);
    let y0 = y.first().copied().unwrap_or(0.0);
    let yf = y.last().copied().unwrap_or(0.0);
    let change = yf - y0;
    let excursion = (max - yf).max(yf - min);
    let net = change.abs() > 1e-6 * excursion.max(f64::MIN_POSITIVE);
    let width = band * if net { change.abs() } else { excursion };
    let t_first = time.first().copied().unwrap_or(0.0);
    let t_last = time.last().copied().unwrap_or(0.0);
    let last_out = time
        .iter()
        .zip(y)
        .rev()
        .find(|(_, v)| (*v - yf).abs() > width)
        .map_or(t_first, |(t, _)| *t);
    let settled = last_out <= t_last - 0.05 * (t_last - t_first);
    let settling_time = settled.then_some(last_out);
    let overshoot_percent = (net && settled).then(|| {
        let beyond = if change > 0.0 { max - yf } else { yf - min };
        100.0 * beyond.max(0.0) / change.abs()
    });
    ChannelStats {
        min,
        max,
        mean: sum / n,
        rms: (sq / n).sqrt(),
        peak_to_peak: max - min,
        final_value: yf,
        peak_time,
        overshoot_percent,
        settling_time,
    }
}
