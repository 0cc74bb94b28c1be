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
    let scale = 1.0 / (fs * s2 * segments as f64);
    let psd: Vec<f64> = acc
        .iter()
        .enumerate()
        .map(|(k, a)| {
            let one_sided = if k == 0 || (nperseg.is_multiple_of(2) && k == nbins - 1) {
                1.0
            } else {
                2.0
            };
            a * scale * one_sided
        })
        .collect();
    let frequency = (0..nbins).map(|k| k as f64 * fs / nperseg as f64).collect();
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
    let mut part = [0.0; 8];
    let chunks = seg.chunks_exact(8);
    let rest: f64 = chunks.remainder().iter().sum();
    for c in chunks {
        for (p, v) in part.iter_mut().zip(c) {
            *p += v;
        }
    }
    (part.iter().sum::<f64>() + rest) / seg.len().max(1) as f64
}

/// Welch's estimate accumulated sample by sample (memory: one segment), for records too long to
/// hold. Hann window, 50 % overlap, mean removed per segment, density scaling as [`welch`].
/// Buffers are allocated as samples arrive and the FFT is planned at the first full segment, so
/// a short record never pays for a long segment (memory follows the data, not `nperseg`).
pub struct StreamingWelch {
    fs: f64,
    nperseg: usize,
    window: Vec<f64>,
    s2: f64,
    buf: Vec<f64>,
    acc: Vec<f64>,
    segments: usize,
    fft: Option<std::sync::Arc<dyn realfft::RealToComplex<f64>>>,
    scratch_in: Vec<f64>,
    scratch_out: Vec<realfft::num_complex::Complex<f64>>,
}

impl StreamingWelch {
    /// A new estimator at sample rate `fs` with segments of `nperseg` samples (at least 2).
    pub fn new(fs: f64, nperseg: usize) -> Self {
        StreamingWelch {
            fs,
            nperseg: nperseg.max(2),
            window: Vec::new(),
            s2: 0.0,
            buf: Vec::new(),
            acc: Vec::new(),
            segments: 0,
            fft: None,
            scratch_in: Vec::new(),
            scratch_out: Vec::new(),
        }
    }

    /// Add one sample.
    pub fn push(&mut self, x: f64) {
        self.buf.push(x);
        if self.buf.len() == self.nperseg {
            self.segment();
        }
    }

    /// Add a block of samples (the same as [`StreamingWelch::push`] on each, in order).
    pub fn push_block(&mut self, xs: &[f64]) {
        self.push_map(xs, |v| *v);
    }

    /// Add `f` of each item of `xs`, in order (the same as [`StreamingWelch::push`] on each):
    /// one column of rows, for instance.
    pub fn push_map<T>(&mut self, mut xs: &[T], f: impl Fn(&T) -> f64) {
        while !xs.is_empty() {
            let take = (self.nperseg - self.buf.len()).min(xs.len());
            self.buf.extend(xs[..take].iter().map(&f));
            xs = &xs[take..];
            if self.buf.len() == self.nperseg {
                self.segment();
            }
        }
    }

    /// The full buffer as one segment into the average; its second half kept (50 % overlap).
    fn segment(&mut self) {
        let fft = match &self.fft {
            Some(f) => f.clone(),
            None => {
                self.window = hann(self.nperseg);
                self.s2 = self.window.iter().map(|v| v * v).sum();
                let f = RealFftPlanner::<f64>::new().plan_fft_forward(self.nperseg);
                self.scratch_in = f.make_input_vec();
                self.scratch_out = f.make_output_vec();
                self.acc = vec![0.0; self.nperseg / 2 + 1];
                self.fft = Some(f.clone());
                f
            }
        };
        let mean = mean(&self.buf);
        for ((d, s), w) in self.scratch_in.iter_mut().zip(&self.buf).zip(&self.window) {
            *d = (s - mean) * w;
        }
        fft.process(&mut self.scratch_in, &mut self.scratch_out)
            .expect("sizes from the plan");
        for (a, z) in self.acc.iter_mut().zip(&self.scratch_out) {
            *a += z.norm_sqr();
        }
        self.segments += 1;
        let half = self.nperseg / 2;
        self.buf.drain(..half);
    }

    /// `(frequencies, one-sided PSD)` so far (empty before the first full segment).
    pub fn finish(&self) -> (Vec<f64>, Vec<f64>) {
        if self.segments == 0 {
            return (Vec::new(), Vec::new());
        }
        let nb = self.acc.len();
        let scale = 1.0 / (self.fs * self.s2 * self.segments as f64);
        let psd = self
            .acc
            .iter()
            .enumerate()
            .map(|(k, a)| {
                let one = if k == 0 || (self.nperseg.is_multiple_of(2) && k == nb - 1) {
                    1.0
                } else {
                    2.0
                };
                a * scale * one
            })
            .collect();
        let f = (0..nb)
            .map(|k| k as f64 * self.fs / self.nperseg as f64)
            .collect();
        (f, psd)
    }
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
