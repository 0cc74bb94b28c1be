//! Welch's averaged-periodogram PSD estimate, one-sided, in (units²)/(cycle per unit) — i.e. for a
//! profile sampled every `dx` metres the result is in m²/(cycle/m), comparable to ISO 8608's Gd(n).
//!
//! Segments of `nperseg` samples with a Hann window and 50 % overlap; each segment is detrended
//! (mean or linear) before windowing. Scaling: `P(n) = 2·|X(n)|² / (fs·Σw²)` (DC and Nyquist not
//! doubled), the same "density" convention as `scipy.signal.welch`.

use std::f64::consts::PI;

use realfft::RealFftPlanner;
use serde::Serialize;

/// Segment detrending.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Detrend {
    /// Subtract the segment mean.
    Constant,
    /// Subtract the least-squares line.
    Linear,
}

/// A PSD estimate with its statistics.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WelchPsd {
    /// Frequencies (cycles per unit of the sample spacing).
    pub frequency: Vec<f64>,
    /// One-sided PSD.
    pub psd: Vec<f64>,
    /// Equivalent noise bandwidth of one bin: `fs·Σw²/(Σw)²`.
    pub resolution: f64,
    /// Number of segments averaged.
    pub segments: usize,
    /// Equivalent degrees of freedom of each estimate (Welch, Hann at 50 % overlap).
    pub dof: f64,
    /// 90 % confidence factors: the true PSD lies in `[psd·lower, psd·upper]`.
    pub confidence_90: (f64, f64),
}

/// Why an estimate cannot be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct WelchError(pub String);

fn hann(n: usize) -> Vec<f64> {
    // Periodic Hann (as scipy's default `get_window('hann', n)`).
    (0..n)
        .map(|i| 0.5 - 0.5 * (2.0 * PI * i as f64 / n as f64).cos())
        .collect()
}

/// Chi-square quantile by the Wilson–Hilferty approximation (accurate to ~1 % for ν ≥ 5).
fn chi2_quantile(p: f64, nu: f64) -> f64 {
    // Standard normal quantile (Acklam's rational approximation would be more exact; for the
    // two values used here a table is enough).
    let z = if (p - 0.05).abs() < 1e-12 {
        -1.644_853_626_951_472_2
    } else if (p - 0.95).abs() < 1e-12 {
        1.644_853_626_951_472_2
    } else {
        panic!("only the 5 % and 95 % points are tabulated")
    };
    let a = 2.0 / (9.0 * nu);
    nu * (1.0 - a + z * a.sqrt()).powi(3)
}

/// Welch PSD of `x` sampled at rate `fs` (samples per unit).
pub fn welch(x: &[f64], fs: f64, nperseg: usize, detrend: Detrend) -> Result<WelchPsd, WelchError> {
    if nperseg < 8 {
        return Err(WelchError(
            "segment length must be at least 8 samples".into(),
        ));
    }
    if x.len() < nperseg {
        return Err(WelchError(format!(
            "the record has {} samples, fewer than one segment of {nperseg}",
            x.len()
        )));
    }
    if x.iter().any(|v| !v.is_finite()) {
        return Err(WelchError(
            "the record contains NaN or infinite values".into(),
        ));
    }
    let w = hann(nperseg);
    let s1: f64 = w.iter().sum();
    let s2: f64 = w.iter().map(|v| v * v).sum();
    let step = nperseg / 2;
    let segments = (x.len() - nperseg) / step + 1;
    let mut planner = RealFftPlanner::<f64>::new();
    let fft = planner.plan_fft_forward(nperseg);
    let mut buf = fft.make_input_vec();
    let mut spec = fft.make_output_vec();
    let nbins = nperseg / 2 + 1;
    let mut acc = vec![0.0; nbins];
    let t: Vec<f64> = (0..nperseg).map(|i| i as f64).collect();
    let tm = (nperseg as f64 - 1.0) / 2.0;
    let stt: f64 = t.iter().map(|v| (v - tm) * (v - tm)).sum();
    for s in 0..segments {
        let seg = &x[s * step..s * step + nperseg];
        let mean = mean(seg);
        let slope = match detrend {
            Detrend::Constant => 0.0,
            Detrend::Linear => {
                seg.iter()
                    .zip(&t)
                    .map(|(v, ti)| (v - mean) * (ti - tm))
                    .sum::<f64>()
                    / stt
            }
        };
        for i in 0..nperseg {
            buf[i] = (seg[i] - mean - slope * (t[i] - tm)) * w[i];
        }
        fft.process(&mut buf, &mut spec)
            .expect("sizes from the plan");
        for (a, z) in acc.iter_mut().zip(&spec) {
            *a += z.norm_sqr();
        }
    }
    let (frequency, psd) = one_sided_density(&acc, fs, s2, segments, nperseg);
    // Welch (1967): ν = 2K / (1 + 2ρ²), ρ = 0.167 for Hann at 50 % overlap (K ≥ 2).
    let k = segments as f64;
    let dof = if segments == 1 {
        2.0
    } else {
        2.0 * k / (1.0 + 2.0 * 0.167f64.powi(2) * (k - 1.0) / k)
    };
    let confidence_90 = (
        dof / chi2_quantile(0.95, dof),
        dof / chi2_quantile(0.05, dof),
    );
    Ok(WelchPsd {
        frequency,
        psd,
        resolution: fs * s2 / (s1 * s1),
        segments,
        dof,
        confidence_90,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sine_power_and_parseval() {
        // A sine of amplitude A has variance A²/2; the PSD integrates to it.
        let fs = 100.0;
        let n = 1 << 14;
        let a = 0.3;
        let x: Vec<f64> = (0..n)
            .map(|i| a * (2.0 * PI * 12.5 * i as f64 / fs).sin())
            .collect();
        let r = welch(&x, fs, 1024, Detrend::Constant).unwrap();
        let df = fs / 1024.0;
        let total: f64 = r.psd.iter().sum::<f64>() * df;
        assert!((total - a * a / 2.0).abs() < 1e-3 * a * a, "{total}");
        let peak = r
            .psd
            .iter()
            .cloned()
            .enumerate()
            .max_by(|x, y| x.1.total_cmp(&y.1))
            .unwrap()
            .0;
        assert!((r.frequency[peak] - 12.5).abs() < df);
        assert!((r.resolution - 1.5 * df).abs() < 1e-9 * df);
    }

    #[test]
    fn linear_detrend_removes_a_ramp() {
        let x: Vec<f64> = (0..4096).map(|i| 3.0 + 0.01 * i as f64).collect();
        let r = welch(&x, 1.0, 256, Detrend::Linear).unwrap();
        assert!(r.psd.iter().all(|p| *p < 1e-20));
        assert!(welch(
            &[1.0, f64::NAN, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0],
            1.0,
            8,
            Detrend::Linear
        )
        .is_err());
    }

    #[test]
    fn confidence_interval_brackets_one() {
        let x: Vec<f64> = (0..8192).map(|i| ((i * 7919) % 104729) as f64).collect();
        let r = welch(&x, 1.0, 512, Detrend::Linear).unwrap();
        assert!(r.confidence_90.0 < 1.0 && r.confidence_90.1 > 1.0);
        assert_eq!(r.segments, 31);
    }
}

/// The mean of a segment, summed in eight interleaved partial sums (the batch and the streaming
/// estimate share it, so they round alike): a sum of one running total waits four cycles per
/// sample, which on a 16 s segment at 1 kHz cost more than its FFT's share.
fn mean(seg: &[f64]) -> f64 {
    mean_split(&[], seg)
}

/// [`mean`] of the segment `a` then `b` (`a.len()` a multiple of 8, so that the partial sums take
/// the samples of `b` in the lanes they have in the whole segment): the same bits.
#[inline(always)]
fn mean_split(a: &[f64], b: &[f64]) -> f64 {
    debug_assert!(a.len().is_multiple_of(8));
    let mut part = [0.0; 8];
    for c in a.chunks_exact(8) {
        for (p, v) in part.iter_mut().zip(c) {
            *p += v;
        }
    }
    let chunks = b.chunks_exact(8);
    let rest: f64 = chunks.remainder().iter().sum();
    for c in chunks {
        for (p, v) in part.iter_mut().zip(c) {
            *p += v;
        }
    }
    (part.iter().sum::<f64>() + rest) / (a.len() + b.len()).max(1) as f64
}

/// What the estimators of one rate and segment length share ([`StreamingWelch::sibling`]): the
/// window, its power and the FFT plan, made at the first full segment.
struct Plan {
    window: Vec<f64>,
    s2: f64,
    fft: std::sync::Arc<dyn realfft::RealToComplex<f64>>,
    /// For a length that is a multiple of 4 (at least 8): the complex FFT of half the length
    /// that realfft's transform runs, and realfft's twiddles, so that its post-processing and
    /// the power sums are one pass ([`add_real_norms`]).
    half: Option<HalfFft>,
}

/// The complex FFT of half a segment and realfft's twiddles (see [`Plan`]).
type HalfFft = (std::sync::Arc<dyn rustfft::Fft<f64>>, Vec<Complex<f64>>);

impl Plan {
    fn new(n: usize) -> Plan {
        let window = hann(n);
        let s2 = window.iter().map(|v| v * v).sum();
        let fft = RealFftPlanner::<f64>::new().plan_fft_forward(n);
        // As realfft 3.5's `RealToComplexEven::new` plans and scales them.
        let half = (n >= 8 && n.is_multiple_of(4)).then(|| {
            let twiddles = (1..n / 4)
                .map(|i| {
                    let constant = -2f64 * PI / n as f64;
                    let angle = constant * i as f64;
                    Complex::new(angle.cos(), angle.sin()) * 0.5
                })
                .collect();
            let fft = rustfft::FftPlanner::<f64>::new().plan_fft_forward(n / 2);
            (fft, twiddles)
        });
        Plan {
            window,
            s2,
            fft,
            half,
        }
    }
}

type Complex<T> = realfft::num_complex::Complex<T>;

/// Welch's estimate accumulated sample by sample (memory: one segment), for records too long to
/// hold. Hann window, 50 % overlap, mean removed per segment, density scaling as [`welch`].
/// Buffers are allocated as samples arrive and the FFT is planned at the first full segment, so
/// a short record never pays for a long segment (memory follows the data, not `nperseg`).
///
/// The segment lives in a ring (the samples kept for the overlap are not moved); its mean and
/// window are taken from the ring's two parts in the segment's order, so the estimate has the
/// bits of a contiguous segment.
pub struct StreamingWelch {
    fs: f64,
    nperseg: usize,
    plan: std::sync::Arc<std::sync::OnceLock<Plan>>,
    /// The ring: the segment is `buf[head..]` then `buf[..head]`, `len` samples of it so far
    /// (before the first segment `buf` grows to `nperseg`, `head` is 0).
    buf: Vec<f64>,
    head: usize,
    len: usize,
    acc: Vec<f64>,
    segments: usize,
    scratch_in: Vec<f64>,
    scratch_out: Vec<realfft::num_complex::Complex<f64>>,
    scratch_fft: Vec<realfft::num_complex::Complex<f64>>,
}

impl StreamingWelch {
    /// A new estimator at sample rate `fs` with segments of `nperseg` samples (at least 2).
    pub fn new(fs: f64, nperseg: usize) -> Self {
        StreamingWelch {
            fs,
            nperseg: nperseg.max(2),
            plan: Default::default(),
            buf: Vec::new(),
            head: 0,
            len: 0,
            acc: Vec::new(),
            segments: 0,
            scratch_in: Vec::new(),
            scratch_out: Vec::new(),
            scratch_fft: Vec::new(),
        }
    }

    /// A new, empty estimator of the same rate and segment length that shares this one's window
    /// and FFT plan (one copy in the caches for several axes; planned once).
    pub fn sibling(&self) -> Self {
        StreamingWelch {
            plan: self.plan.clone(),
            ..StreamingWelch::new(self.fs, self.nperseg)
        }
    }

    /// Add one sample.
    pub fn push(&mut self, x: f64) {
        self.push_map(&[x], |v| *v);
    }

    /// Add a block of samples (the same as [`StreamingWelch::push`] on each, in order).
    pub fn push_block(&mut self, xs: &[f64]) {
        self.push_map(xs, |v| *v);
    }

    /// Add `f` of each item of `xs`, in order (the same as [`StreamingWelch::push`] on each):
    /// one column of rows, for instance.
    pub fn push_map<T>(&mut self, xs: &[T], f: impl Fn(&T) -> f64) {
        self.push_with(xs.len(), |i| f(&xs[i]));
    }

    /// Add `values[offset + i·stride]·scale` for every `i` in range, in order: one column of a
    /// row-major block, in another unit. Returns the largest magnitude added (0 for none; NaN
    /// ignored, as by `f64::max`), which a caller checking its input's range would otherwise
    /// read the column again for.
    pub fn push_column(&mut self, values: &[f64], stride: usize, offset: usize, scale: f64) -> f64 {
        let stride = stride.max(1);
        // The column is `values[offset + stride·i]` for `i < left`; `at` the next one's index.
        let mut left = values.len().saturating_sub(offset).div_ceil(stride);
        let mut at = offset;
        // `big.max(|v|)` (big is never NaN; a NaN |v| is not greater), without `max`'s NaN blend,
        // in four chains (the largest of a set does not depend on the order it is found in).
        let mut big = [0.0f64; 4];
        loop {
            let room = self.room(left);
            if room.is_empty() {
                return big.into_iter().fold(0.0, |m, b| if b > m { b } else { m });
            }
            let take = room.len();
            let mut fours = room.chunks_exact_mut(4);
            for d in &mut fours {
                for (l, (d, b)) in d.iter_mut().zip(&mut big).enumerate() {
                    // SAFETY: `at + stride·l` indexes one of the `left` samples still to come
                    // (`take <= left`), all within `values`.
                    let v = unsafe { *values.get_unchecked(at + stride * l) } * scale;
                    let a = v.abs();
                    *b = if a > *b { a } else { *b };
                    *d = v;
                }
                at += 4 * stride;
            }
            for d in fours.into_remainder() {
                // SAFETY: as above.
                let v = unsafe { *values.get_unchecked(at) } * scale;
                let a = v.abs();
                big[0] = if a > big[0] { a } else { big[0] };
                *d = v;
                at += stride;
            }
            left -= take;
            self.filled(take);
        }
    }

    /// Add `get(i)` for `i` in `0..n`, in order.
    #[inline(always)]
    fn push_with(&mut self, n: usize, get: impl Fn(usize) -> f64) {
        let mut i = 0;
        while i < n {
            let room = self.room(n - i);
            let take = room.len();
            for (k, d) in room.iter_mut().enumerate() {
                *d = get(i + k);
            }
            i += take;
            self.filled(take);
        }
    }

    /// The ring's next free places in order, at most `want` (fewer where the ring wraps or the
    /// segment fills); [`StreamingWelch::filled`] says how many were written.
    #[inline(always)]
    fn room(&mut self, want: usize) -> &mut [f64] {
        let size = self.nperseg;
        if self.buf.len() < size {
            let from = self.buf.len();
            let take = (size - from).min(want);
            self.buf.resize(from + take, 0.0);
            &mut self.buf[from..]
        } else {
            let at = (self.head + self.len) % size;
            let take = (size - self.len).min(want).min(size - at);
            &mut self.buf[at..at + take]
        }
    }

    /// `n` samples written into [`StreamingWelch::room`]; a full segment goes into the average.
    #[inline(always)]
    fn filled(&mut self, n: usize) {
        self.len += n;
        if self.len == self.nperseg {
            self.segment();
        }
    }

    /// The full ring as one segment into the average; the start moved by half a segment (50 %
    /// overlap: the second half is kept where it is).
    fn segment(&mut self) {
        let n = self.nperseg;
        let plan = self.plan.get_or_init(|| Plan::new(n));
        if self.acc.is_empty() {
            self.scratch_in = plan.fft.make_input_vec();
            self.scratch_out = plan.fft.make_output_vec();
            self.scratch_fft = match &plan.half {
                Some((fft, _)) => vec![Complex::default(); fft.get_outofplace_scratch_len()],
                None => plan.fft.make_scratch_vec(),
            };
            self.acc = vec![0.0; n / 2 + 1];
        }
        let (a, b) = (&self.buf[self.head..], &self.buf[..self.head]);
        let mean = if a.len().is_multiple_of(8) {
            mean_split(a, b)
        } else {
            self.scratch_in[..a.len()].copy_from_slice(a);
            self.scratch_in[a.len()..].copy_from_slice(b);
            mean(&self.scratch_in)
        };
        window_into(&mut self.scratch_in, a, b, mean, &plan.window);
        match &plan.half {
            Some((fft, twiddles)) => {
                // realfft's transform: the samples as n/2 complex numbers (re, im pairs), their
                // complex FFT; then its post-processing, fused with the power sums.
                let pairs = self.scratch_in.as_mut_ptr().cast::<Complex<f64>>();
                // SAFETY: `Complex<f64>` is `repr(C)` (two f64), `scratch_in` holds `n` (even)
                // f64, so `n / 2` complex numbers; nothing else borrows it meanwhile.
                let input = unsafe { std::slice::from_raw_parts_mut(pairs, n / 2) };
                let z = &mut self.scratch_out[..n / 2];
                fft.process_outofplace_with_scratch(input, z, &mut self.scratch_fft);
                add_real_norms(&mut self.acc, z, twiddles);
            }
            None => {
                plan.fft
                    .process_with_scratch(
                        &mut self.scratch_in,
                        &mut self.scratch_out,
                        &mut self.scratch_fft,
                    )
                    .expect("sizes from the plan");
                add_norms(&mut self.acc, &self.scratch_out);
            }
        }
        self.segments += 1;
        let half = n / 2;
        self.head = (self.head + half) % n;
        self.len = n - half;
    }

    /// `(frequencies, one-sided PSD)` so far (empty before the first full segment).
    pub fn finish(&self) -> (Vec<f64>, Vec<f64>) {
        let Some(plan) = self.plan.get().filter(|_| self.segments > 0) else {
            return (Vec::new(), Vec::new());
        };
        one_sided_density(&self.acc, self.fs, plan.s2, self.segments, self.nperseg)
    }
}

/// `(frequencies, one-sided PSD)` from the sums `acc` of `|X_k|²` over `segments` segments of
/// `nperseg` samples windowed by a window of `Σw² = s2`: every bin but DC (and Nyquist for an
/// even `nperseg`) doubled, all scaled by `1 / (fs · s2 · segments)`.
fn one_sided_density(
    acc: &[f64],
    fs: f64,
    s2: f64,
    segments: usize,
    nperseg: usize,
) -> (Vec<f64>, Vec<f64>) {
    let nb = acc.len();
    let scale = 1.0 / (fs * s2 * segments as f64);
    let psd = acc
        .iter()
        .enumerate()
        .map(|(k, a)| {
            let one = if k == 0 || (nperseg.is_multiple_of(2) && k == nb - 1) {
                1.0
            } else {
                2.0
            };
            a * scale * one
        })
        .collect();
    let f = (0..nb).map(|k| k as f64 * fs / nperseg as f64).collect();
    (f, psd)
}

/// `out = (a ++ b − mean)·window`, sample by sample (AVX where the CPU has it: the same
/// operations, so the same bits).
fn window_into(out: &mut [f64], a: &[f64], b: &[f64], mean: f64, window: &[f64]) {
    #[inline(always)]
    fn body(out: &mut [f64], a: &[f64], b: &[f64], mean: f64, window: &[f64]) {
        let (oa, ob) = out.split_at_mut(a.len());
        let (wa, wb) = window.split_at(a.len());
        for ((d, s), w) in oa.iter_mut().zip(a).zip(wa) {
            *d = (s - mean) * w;
        }
        for ((d, s), w) in ob.iter_mut().zip(b).zip(wb) {
            *d = (s - mean) * w;
        }
    }
    #[cfg(target_arch = "x86_64")]
    if crate::linalg::simd::has_avx2_fma() {
        #[target_feature(enable = "avx2")]
        fn avx(out: &mut [f64], a: &[f64], b: &[f64], mean: f64, window: &[f64]) {
            body(out, a, b, mean, window)
        }
        // SAFETY: the CPU has AVX2 (checked above).
        return unsafe { avx(out, a, b, mean, window) };
    }
    body(out, a, b, mean, window)
}

/// `acc[k] += |X[k]|²` for the spectrum `X` (`n/2 + 1` bins) of `n` real samples whose complex
/// FFT as `n/2` pairs is `z` (`n` a multiple of 4): realfft 3.5's post-processing of
/// `RealToComplexEven` (`twiddles` as it makes them), the same operations in the same order,
/// each bin's power added as it is made instead of stored (AVX where the CPU has it: the same
/// operations, so the same bits).
fn add_real_norms(acc: &mut [f64], z: &[Complex<f64>], twiddles: &[Complex<f64>]) {
    let h = z.len();
    assert!(h >= 4 && h.is_multiple_of(2) && acc.len() == h + 1 && twiddles.len() == h / 2 - 1);
    // The first and last bins: the sum and difference of the first value's parts.
    let f = z[0];
    acc[0] += Complex::new(f.re + f.im, 0.0).norm_sqr();
    acc[h] += Complex::new(f.re - f.im, 0.0).norm_sqr();
    // The centre bin: conjugated (the same power).
    let c = z[h / 2];
    acc[h / 2] += Complex::new(c.re, -c.im).norm_sqr();
    let mut k = 1;
    #[cfg(target_arch = "x86_64")]
    if crate::linalg::simd::has_avx2_fma() {
        // SAFETY: the CPU has AVX2 (checked above); the sizes are asserted above.
        k = unsafe { real_norms_avx(acc, z, twiddles) };
    }
    while k < h / 2 {
        let (a, b) = real_pair(z[k], z[h - k], twiddles[k - 1]);
        acc[k] += a.norm_sqr();
        acc[h - k] += b.norm_sqr();
        k += 1;
    }
}

/// Bins `k` and `h − k` of the real spectrum from the complex FFT's `out = z[k]`,
/// `rev = z[h − k]` and the twiddle of `k`: realfft 3.5's loop body, verbatim.
#[inline(always)]
fn real_pair(
    out: Complex<f64>,
    rev: Complex<f64>,
    twiddle: Complex<f64>,
) -> (Complex<f64>, Complex<f64>) {
    let sum = out + rev;
    let diff = out - rev;
    let half = 0.5;
    let twiddled_re_sum = sum * twiddle.re;
    let twiddled_im_sum = sum * twiddle.im;
    let twiddled_re_diff = diff * twiddle.re;
    let twiddled_im_diff = diff * twiddle.im;
    let half_sum_re = half * sum.re;
    let half_diff_im = half * diff.im;
    let output_twiddled_real = twiddled_re_sum.im + twiddled_im_diff.re;
    let output_twiddled_im = twiddled_im_sum.im - twiddled_re_diff.re;
    (
        Complex::new(
            half_sum_re + output_twiddled_real,
            half_diff_im + output_twiddled_im,
        ),
        Complex::new(
            half_sum_re - output_twiddled_real,
            output_twiddled_im - half_diff_im,
        ),
    )
}

/// [`add_real_norms`]' pairs two at a time (`k`, `k + 1` and their mirrors) in AVX registers,
/// each operation of [`real_pair`] and of `norm_sqr` on the same operands: the bins `1..k` (the
/// `k` returned) done.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn real_norms_avx(acc: &mut [f64], z: &[Complex<f64>], twiddles: &[Complex<f64>]) -> usize {
    use std::arch::x86_64::*;
    let h = z.len();
    let mut k = 1;
    let zp = z.as_ptr().cast::<f64>();
    let tp = twiddles.as_ptr().cast::<f64>();
    let half = _mm256_set1_pd(0.5);
    while k + 1 < h / 2 {
        // SAFETY: k + 1 < h/2 and h − k − 1 > h/2: every read is inside `z` (h pairs) and
        // `twiddles` (h/2 − 1 pairs, read at k − 1 and k).
        let (o, r, t) = unsafe {
            let o = _mm256_loadu_pd(zp.add(2 * k)); // out(k), out(k+1)
            let r = _mm256_loadu_pd(zp.add(2 * (h - k - 1))); // z[h-k-1], z[h-k]
            let t = _mm256_loadu_pd(tp.add(2 * (k - 1))); // tw(k), tw(k+1)
            (o, _mm256_permute2f128_pd::<1>(r, r), t)
        };
        let sum = _mm256_add_pd(o, r);
        let diff = _mm256_sub_pd(o, r);
        // [sum.im·tw.re, sum.im·tw.im] and [diff.re·tw.im, diff.re·tw.re] per pair.
        let a = _mm256_mul_pd(_mm256_permute_pd::<0b1111>(sum), t);
        let b = _mm256_mul_pd(
            _mm256_permute_pd::<0b0000>(diff),
            _mm256_permute_pd::<0b0101>(t),
        );
        // [output_twiddled_real, output_twiddled_im]
        let ot = _mm256_blend_pd::<0b1010>(_mm256_add_pd(a, b), _mm256_sub_pd(a, b));
        // [half_sum_re, half_diff_im]
        let hs = _mm256_mul_pd(half, _mm256_blend_pd::<0b1010>(sum, diff));
        let new_out = _mm256_add_pd(hs, ot);
        let new_rev = _mm256_blend_pd::<0b1010>(_mm256_sub_pd(hs, ot), _mm256_sub_pd(ot, hs));
        // [|out(k)|², |rev(k)|², |out(k+1)|², |rev(k+1)|²], each re·re + im·im.
        let n = _mm256_hadd_pd(
            _mm256_mul_pd(new_out, new_out),
            _mm256_mul_pd(new_rev, new_rev),
        );
        let mut p = [0.0; 4];
        // SAFETY: `p` holds four f64.
        unsafe { _mm256_storeu_pd(p.as_mut_ptr(), n) };
        acc[k] += p[0];
        acc[h - k] += p[1];
        acc[k + 1] += p[2];
        acc[h - k - 1] += p[3];
        k += 2;
    }
    k
}

/// `acc[k] += |z[k]|²` (AVX where the CPU has it: the same operations, so the same bits).
fn add_norms(acc: &mut [f64], z: &[realfft::num_complex::Complex<f64>]) {
    #[inline(always)]
    fn body(acc: &mut [f64], z: &[realfft::num_complex::Complex<f64>]) {
        for (a, z) in acc.iter_mut().zip(z) {
            *a += z.norm_sqr();
        }
    }
    #[cfg(target_arch = "x86_64")]
    if crate::linalg::simd::has_avx2_fma() {
        #[target_feature(enable = "avx2")]
        fn avx(acc: &mut [f64], z: &[realfft::num_complex::Complex<f64>]) {
            body(acc, z)
        }
        // SAFETY: the CPU has AVX2 (checked above).
        return unsafe { avx(acc, z) };
    }
    body(acc, z)
}

#[cfg(test)]
mod streaming_tests {
    use super::*;

    #[test]
    fn streaming_equals_batch_with_constant_detrend() {
        let x: Vec<f64> = (0..20_000)
            .map(|i| (i as f64 * 0.37).sin() + 0.3 * ((i * 7919 % 1013) as f64 / 1013.0))
            .collect();
        let batch = welch(&x, 50.0, 1024, Detrend::Constant).unwrap();
        let mut s = StreamingWelch::new(50.0, 1024);
        for v in &x {
            s.push(*v);
        }
        let (f, p) = s.finish();
        assert_eq!(f.len(), batch.frequency.len());
        for (a, b) in p.iter().zip(&batch.psd) {
            assert!((a - b).abs() <= 1e-12 * b.abs().max(1e-12));
        }
    }

    /// The estimate as it was computed before the ring (a contiguous buffer, its first half
    /// drained after each segment; its own window and plan; `process`): the reference the ring
    /// must equal bit for bit.
    fn drained(fs: f64, nperseg: usize, x: &[f64]) -> (Vec<f64>, Vec<f64>) {
        let window = hann(nperseg);
        let s2: f64 = window.iter().map(|v| v * v).sum();
        let fft = RealFftPlanner::<f64>::new().plan_fft_forward(nperseg);
        let (mut input, mut out) = (fft.make_input_vec(), fft.make_output_vec());
        let mut acc = vec![0.0; nperseg / 2 + 1];
        let (mut buf, mut segments) = (Vec::new(), 0);
        for &v in x {
            buf.push(v);
            if buf.len() == nperseg {
                let m = mean(&buf);
                for ((d, s), w) in input.iter_mut().zip(&buf).zip(&window) {
                    *d = (s - m) * w;
                }
                fft.process(&mut input, &mut out).unwrap();
                for (a, z) in acc.iter_mut().zip(&out) {
                    *a += z.norm_sqr();
                }
                segments += 1;
                buf.drain(..nperseg / 2);
            }
        }
        if segments == 0 {
            return (Vec::new(), Vec::new());
        }
        one_sided_density(&acc, fs, s2, segments, nperseg)
    }

    /// The ring (segments of every parity and alignment: a multiple of 16, a half not a multiple
    /// of 8, odd; blocks of every size, through `push_block`, `push_map`, `push_column`; two
    /// siblings sharing a plan) gives the bits of the drained contiguous segment.
    #[test]
    fn ring_equals_the_drained_segment() {
        let x: Vec<f64> = (0..12_345)
            .map(|i| 1.5 + (i as f64 * 0.37).sin() + 0.3 * ((i * 7919 % 1013) as f64 / 1013.0))
            .collect();
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        for nper in [512usize, 1000, 777, 96, 2, 8, 998, 4096] {
            let (f0, p0) = drained(100.0, nper, &x);
            assert!(!p0.is_empty(), "{nper}");
            let mut a = StreamingWelch::new(100.0, nper);
            let mut b = a.sibling();
            let mut c = a.sibling();
            let mut rest = &x[..];
            let rows: Vec<[f64; 2]> = x.iter().map(|v| [-1.0, *v]).collect();
            let mut at = 0;
            for n in [1usize, 100, 511, 2_000, 37, 7].iter().cycle() {
                if rest.is_empty() {
                    break;
                }
                let (head, tail) = rest.split_at((*n).min(rest.len()));
                a.push_block(head);
                b.push_map(&rows[at..at + head.len()], |r| r[1]);
                let flat: Vec<f64> = rows[at..at + head.len()]
                    .iter()
                    .flatten()
                    .copied()
                    .collect();
                let big = c.push_column(&flat, 2, 1, 1.0);
                let want = head.iter().fold(0.0f64, |m, v| m.max(v.abs()));
                assert_eq!(big, want);
                at += head.len();
                rest = tail;
            }
            for (name, s) in [("block", &a), ("map", &b), ("column", &c)] {
                let (f, p) = s.finish();
                assert_eq!(bits(&f), bits(&f0), "{nper} {name}");
                assert_eq!(bits(&p), bits(&p0), "{nper} {name}");
            }
        }
        // Columns of three (the last row short by one value, so that column 2 ends a sample
        // early), in blocks of every size: the samples `step_by` reads, and their largest |x|.
        for offset in 0..3 {
            for n in [1usize, 2, 3, 5, 8, 13, 700] {
                let flat = &x[..3 * n - 1];
                let column: Vec<f64> = flat[offset..].iter().step_by(3).copied().collect();
                let mut g = StreamingWelch::new(10.0, 4);
                let mut h = StreamingWelch::new(10.0, 4);
                let big = g.push_column(flat, 3, offset, -2.0);
                h.push_block(&column.iter().map(|v| v * -2.0).collect::<Vec<_>>());
                assert_eq!(g.finish(), h.finish(), "{offset} {n}");
                let want = column.iter().fold(0.0f64, |m, v| m.max((v * -2.0).abs()));
                assert_eq!(big, want, "{offset} {n}");
            }
        }
        // A scale is applied to the column: the same as pushing the scaled samples.
        let mut g = StreamingWelch::new(10.0, 64);
        let mut h = StreamingWelch::new(10.0, 64);
        g.push_column(&x[..1000], 1, 0, 9.80665);
        h.push_block(&x[..1000].iter().map(|v| v * 9.80665).collect::<Vec<_>>());
        assert_eq!(g.finish(), h.finish());
        assert!(!g.finish().1.is_empty());
    }

    /// Blocks of any sizes (shorter and longer than a segment) give the bits of sample-by-sample
    /// pushes.
    #[test]
    fn blocks_equal_samples() {
        let x: Vec<f64> = (0..9_000).map(|i| (i as f64 * 0.11).cos()).collect();
        let mut one = StreamingWelch::new(100.0, 512);
        x.iter().for_each(|v| one.push(*v));
        let mut blocks = StreamingWelch::new(100.0, 512);
        let mut rest = &x[..];
        for n in [1, 100, 511, 2_000, 37].iter().cycle() {
            if rest.is_empty() {
                break;
            }
            let (a, b) = rest.split_at((*n).min(rest.len()));
            blocks.push_block(a);
            rest = b;
        }
        assert_eq!(one.finish(), blocks.finish());
    }
}
