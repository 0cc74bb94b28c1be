//! Digital weighting filters: each analog second-order section of a [`Weighting`] mapped to the z
//! domain by the bilinear transform, pre-warped at the section's own corner frequency so that
//! corner is exact; run as a cascade of second-order sections (transposed direct form II),
//! sample by sample ([`WeightingFilter::process`]) or a block at a time with the cascade's
//! coefficients and states in registers ([`WeightingFilter::process_block`], the same arithmetic
//! in the same order), so memory does not grow with the record.

use std::f64::consts::PI;

use faer::c64;

use super::weighting::Weighting;

/// One digital second-order section `(b0 + b1 z⁻¹ + b2 z⁻²)/(1 + a1 z⁻¹ + a2 z⁻²)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Biquad {
    /// Numerator.
    pub b: [f64; 3],
    /// Denominator (a0 = 1).
    pub a: [f64; 2],
}

/// An analog section `(n2 s² + n1 s + n0)/(d2 s² + d1 s + d0)` and its pre-warping frequency.
struct Analog {
    n: [f64; 3],
    d: [f64; 3],
    warp: f64,
}

fn sections(w: Weighting) -> Vec<Analog> {
    let p = w.params();
    let q12 = 1.0 / 2f64.sqrt();
    let om = |f: f64| 2.0 * PI * f;
    let mut v = Vec::new();
    if p.f1.is_finite() {
        let w1 = om(p.f1);
        v.push(Analog {
            n: [0.0, 0.0, 1.0],
            d: [w1 * w1, w1 / q12, 1.0],
            warp: w1,
        });
    }
    if p.f2.is_finite() {
        let w2 = om(p.f2);
        v.push(Analog {
            n: [w2 * w2, 0.0, 0.0],
            d: [w2 * w2, w2 / q12, 1.0],
            warp: w2,
        });
    }
    if p.f4.is_finite() {
        let w4 = om(p.f4);
        // (1 + s/ω3)/(1 + s/(Q4ω4) + s²/ω4²)
        let n = if p.f3.is_finite() {
            [1.0, 1.0 / om(p.f3), 0.0]
        } else {
            [1.0, 0.0, 0.0]
        };
        v.push(Analog {
            n,
            d: [1.0, 1.0 / (p.q4 * w4), 1.0 / (w4 * w4)],
            warp: w4,
        });
    }
    if p.f5.is_finite() && p.f6.is_finite() {
        let (w5, w6) = (om(p.f5), om(p.f6));
        v.push(Analog {
            n: [w5 * w5, w5 / p.q5, 1.0],
            d: [w6 * w6, w6 / p.q6, 1.0],
            warp: (w5 * w6).sqrt(),
        });
    }
    if let Some(first) = v.first_mut() {
        for c in &mut first.n {
            *c *= p.k;
        }
    }
    v
}

fn bilinear(s: &Analog, fs: f64) -> Biquad {
    // s = K (1 − z⁻¹)/(1 + z⁻¹) with K = ω/tan(ω/(2fs)): exact at ω.
    let k = s.warp / (s.warp / (2.0 * fs)).tan();
    let map = |c: [f64; 3]| {
        let (c0, c1, c2) = (c[0], c[1] * k, c[2] * k * k);
        [c2 + c1 + c0, 2.0 * (c0 - c2), c2 - c1 + c0]
    };
    let b = map(s.n);
    let a = map(s.d);
    Biquad {
        b: [b[0] / a[0], b[1] / a[0], b[2] / a[0]],
        a: [a[1] / a[0], a[2] / a[0]],
    }
}

/// A weighting filter at a sample rate, with its state.
#[derive(Debug, Clone)]
pub struct WeightingFilter {
    /// Sections.
    pub sections: Vec<Biquad>,
    /// The sections' states (transposed direct form II), read and written by the lane kernel
    /// of [`crate::comfort::metrics::push_lanes`].
    pub(crate) state: Vec<[f64; 2]>,
    /// Sample rate, Hz.
    pub fs: f64,
}

/// The lowest corner a digital section may have, in radians per sample (see [`WeightingFilter::new`]).
const MIN_CORNER_PER_SAMPLE: f64 = 1e-5;

/// Why a filter cannot be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct FilterError(pub String);

impl WeightingFilter {
    /// Design `w` for sample rate `fs` (must exceed twice every corner frequency).
    pub fn new(w: Weighting, fs: f64) -> Result<Self, FilterError> {
        if !(fs > 0.0 && fs.is_finite()) {
            return Err(FilterError("the sample rate must be positive".into()));
        }
        let secs = sections(w);
        if let Some(s) = secs.iter().find(|s| s.warp / (2.0 * PI) >= 0.5 * fs) {
            return Err(FilterError(format!(
                "sample rate {fs} Hz is too low for {}: a corner at {:.1} Hz needs more than {:.1} Hz",
                w.name(),
                s.warp / (2.0 * PI),
                s.warp / PI
            )));
        }
        // Far above its corners a section's poles sit within ω/fs of z = 1 and its coefficients
        // differ from (1, −2, 1) only in the (ω/fs)² term: below ω/fs = 1e-5 (about 5 digits
        // left) the filter is rounding, not a weighting (at fs = 1e20 Hz it was exactly
        // (1, −2, 1) and its response NaN).
        if let Some(s) = secs.iter().find(|s| s.warp / fs < MIN_CORNER_PER_SAMPLE) {
            let corner = s.warp / (2.0 * PI);
            return Err(FilterError(format!(
                "sample rate {fs} Hz is too high for {}: its corner at {corner:.3} Hz is below what a digital filter resolves in double precision; resample to at most {:.3e} Hz",
                w.name(),
                s.warp / MIN_CORNER_PER_SAMPLE
            )));
        }
        let sections: Vec<Biquad> = secs.iter().map(|s| bilinear(s, fs)).collect();
        let state = vec![[0.0; 2]; sections.len()];
        Ok(WeightingFilter {
            sections,
            state,
            fs,
        })
    }

    /// Filter one sample.
    #[inline]
    pub fn process(&mut self, x: f64) -> f64 {
        let mut y = x;
        for (s, st) in self.sections.iter().zip(self.state.iter_mut()) {
            let out = s.b[0] * y + st[0];
            st[0] = s.b[1] * y - s.a[0] * out + st[1];
            st[1] = s.b[2] * y - s.a[1] * out;
            y = out;
        }
        y
    }

    /// Filter a block in place. The whole cascade runs sample by sample with its coefficients
    /// and states in registers (for up to six sections, every weighting of ISO 8041), so the
    /// sections' recurrences overlap in the pipeline instead of each waiting on its own
    /// multiply–add chain one after another. Every sample sees the same operations in the same
    /// order as through [`WeightingFilter::process`], so the output is identical to filtering
    /// the samples one at a time.
    pub fn process_block(&mut self, block: &mut [f64]) {
        match self.sections.len() {
            0 => {}
            1 => self.cascade::<1>(block),
            2 => self.cascade::<2>(block),
            3 => self.cascade::<3>(block),
            4 => self.cascade::<4>(block),
            5 => self.cascade::<5>(block),
            6 => self.cascade::<6>(block),
            _ => block.iter_mut().for_each(|y| *y = self.process(*y)),
        }
    }

    /// [`WeightingFilter::process_block`] for a cascade of `N` sections.
    #[inline]
    fn cascade<const N: usize>(&mut self, block: &mut [f64]) {
        let mut c = [[0.0; 5]; N];
        let mut st = [[0.0; 2]; N];
        for k in 0..N {
            let s = &self.sections[k];
            c[k] = [s.b[0], s.b[1], s.b[2], s.a[0], s.a[1]];
            st[k] = self.state[k];
        }
        for y in block.iter_mut() {
            let mut x = *y;
            for k in 0..N {
                let [b0, b1, b2, a1, a2] = c[k];
                let out = b0 * x + st[k][0];
                st[k][0] = b1 * x - a1 * out + st[k][1];
                st[k][1] = b2 * x - a2 * out;
                x = out;
            }
            *y = x;
        }
        self.state[..N].copy_from_slice(&st);
    }

    /// Complex response of the digital filter at `f` Hz.
    pub fn response(&self, f: f64) -> c64 {
        let w = 2.0 * PI * f / self.fs;
        let z1 = c64::new(w.cos(), -w.sin()); // z⁻¹
        let z2 = z1 * z1;
        self.sections.iter().fold(c64::new(1.0, 0.0), |acc, s| {
            let num = c64::new(s.b[0], 0.0) + z1 * s.b[1] + z2 * s.b[2];
            let den = c64::new(1.0, 0.0) + z1 * s.a[0] + z2 * s.a[1];
            acc * num / den
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Worst |digital/analog − 1| over 0.5–80 Hz and whether all weightings stay inside ISO 8041.
    fn worst_and_pass(fs: f64) -> (f64, bool) {
        let mut worst: f64 = 0.0;
        let mut ok = true;
        for w in [
            Weighting::Wk,
            Weighting::Wd,
            Weighting::Wc,
            Weighting::We,
            Weighting::Wj,
            Weighting::Wb,
        ] {
            let filt = WeightingFilter::new(w, fs).unwrap();
            for i in 0..=400 {
                let f = 0.5 * (160.0f64).powf(i as f64 / 400.0);
                let r = filt.response(f).norm() / w.magnitude(f);
                worst = worst.max((r - 1.0).abs());
                ok &= r < 1.12 && r > 0.89;
            }
        }
        (worst, ok)
    }

    /// ISO 8041 instrument tolerance between the inner transition frequencies is +12 % / −11 %,
    /// checked over 0.5–80 Hz for Wk, Wd, Wc, We, Wj, Wb. At 1 kHz the digital filters stay
    /// within 1.5 % of the analog weightings; the lowest of the rates 350, 400 Hz that keeps every
    /// weighting within tolerance is 400 Hz (worst 9 %); at 350 Hz the 80 Hz end leaves the band.
    #[test]
    fn lowest_sample_rate_within_iso_8041() {
        let (w400, ok400) = worst_and_pass(400.0);
        let (_, ok350) = worst_and_pass(350.0);
        assert!(ok400 && !ok350, "400 Hz: {w400}");
        let (w1k, ok1k) = worst_and_pass(1000.0);
        assert!(ok1k && w1k < 0.015, "1 kHz: {w1k}");
    }

    /// A block through the cascade equals the samples one at a time through it, bit for bit,
    /// across block boundaries of uneven sizes.
    #[test]
    fn a_block_equals_the_samples_one_at_a_time() {
        for w in [Weighting::Wk, Weighting::Wd, Weighting::Wf] {
            let mut one = WeightingFilter::new(w, 1000.0).unwrap();
            let mut blk = one.clone();
            let x: Vec<f64> = (0..10_000)
                .map(|i| (i as f64 * 0.0371).sin() + ((i * 7919) % 101) as f64 / 50.0 - 1.0)
                .collect();
            let want: Vec<f64> = x.iter().map(|&v| one.process(v)).collect();
            let mut got = x.clone();
            let mut start = 0;
            for len in [1, 4096, 333, 4096, 0, 10_000] {
                let end = (start + len).min(got.len());
                blk.process_block(&mut got[start..end]);
                start = end;
            }
            assert_eq!(start, x.len());
            assert_eq!(got, want, "{}", w.name());
        }
    }

    #[test]
    fn too_low_a_sample_rate_is_refused() {
        assert!(WeightingFilter::new(Weighting::Wk, 150.0)
            .unwrap_err()
            .0
            .contains("too low"));
    }

    /// Far above its corners the bilinear sections round to (1, −2, 1) and respond NaN: such a
    /// rate is refused with the highest usable one (Wk's lowest corner 0.4 Hz: 2π·0.4/1e-5).
    #[test]
    fn a_sample_rate_beyond_double_precision_is_refused() {
        let e = WeightingFilter::new(Weighting::Wk, 1e20).unwrap_err();
        assert!(e.0.contains("too high for wk"), "{}", e.0);
        let f = WeightingFilter::new(Weighting::Wk, 1e5).unwrap();
        let want = Weighting::Wk.magnitude(10.0);
        assert!((f.response(10.0).norm() - want).abs() < 1e-4 * want);
    }
}
