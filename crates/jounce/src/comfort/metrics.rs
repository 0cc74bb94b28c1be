//! ISO 2631-1 metrics of a weighted acceleration signal, accumulated sample by sample (memory
//! independent of the record length):
//!
//! - `a_w = √(mean a_w²)` (basic method);
//! - running RMS over τ (default 1 s): linear, `√(1/τ ∫_{t−τ}^{t} a_w² dt)` (ISO 2631-1 eq. 4),
//!   and exponential, `√(1/τ ∫ a_w²(ξ)·e^{(ξ−t)/τ} dξ)` (ISO 8041); MTVV = the maximum;
//! - `VDV = (∫ a_w⁴ dt)^¼` in m/s^1.75;
//! - crest factor = max |a_w| / a_w, of the *weighted* signal.
//!
//! A settling time may be skipped: those samples pass through the filter but are not counted.

use serde::Serialize;

use super::filter::WeightingFilter;

/// Results for one axis.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct AxisMetrics {
    /// Weighted RMS, m/s².
    pub a_w: f64,
    /// Vibration dose value, m/s^1.75.
    pub vdv: f64,
    /// Maximum transient vibration value (linear running RMS), m/s².
    pub mtvv: f64,
    /// MTVV with the exponential running RMS, m/s².
    pub mtvv_exponential: f64,
    /// Peak |a_w| / a_w.
    pub crest_factor: f64,
    /// Peak |a_w|, m/s².
    pub peak: f64,
    /// MTVV / a_w (additional method advised above 1.5).
    pub mtvv_ratio: f64,
    /// VDV / (a_w·T^¼) (additional method advised above 1.75).
    pub vdv_ratio: f64,
    /// Duration counted, s.
    pub duration_s: f64,
}

/// Streaming accumulator: filter + metrics for one axis. Samples go in one at a time
/// ([`Accumulator::push`]) or a block at a time ([`Accumulator::push_block`]: the filter runs
/// section by section over the block, then the metrics over it); both do the same arithmetic in
/// the same order, so the results are identical however the record is cut.
#[derive(Debug, Clone)]
pub struct Accumulator {
    filter: WeightingFilter,
    dt: f64,
    skip: usize,
    seen: usize,
    n: usize,
    sum2: f64,
    sum4: f64,
    peak: f64,
    /// The last `window_len` squared samples, a ring once full (`head` is the oldest).
    window: Vec<f64>,
    head: usize,
    window_len: usize,
    window_sum: f64,
    /// Largest window sum of a full window (MTVV² · window_len).
    window_max: f64,
    exp_state: f64,
    exp_alpha: f64,
    /// Largest exponential mean square.
    exp_max: f64,
    /// The weighted block of [`Accumulator::push_block`].
    out: Vec<f64>,
}

/// The running window is re-summed every this many counted samples.
const RESUM: usize = 1 << 20;

impl Accumulator {
    /// A new accumulator; `tau` is the running-RMS time constant (s), `skip` the settling time (s).
    pub fn new(filter: WeightingFilter, tau: f64, skip: f64) -> Self {
        let dt = 1.0 / filter.fs;
        let window_len = ((tau / dt).round() as usize).max(1);
        Accumulator {
            filter,
            dt,
            skip: (skip / dt).round() as usize,
            seen: 0,
            n: 0,
            sum2: 0.0,
            sum4: 0.0,
            peak: 0.0,
            window: Vec::with_capacity(window_len.min(1 << 16)),
            head: 0,
            window_len,
            window_sum: 0.0,
            window_max: f64::NEG_INFINITY,
            exp_state: 0.0,
            exp_alpha: dt / tau,
            exp_max: 0.0,
            out: Vec::new(),
        }
    }

    /// Push one unweighted acceleration sample (m/s²); returns the weighted value.
    pub fn push(&mut self, a: f64) -> f64 {
        let y = self.filter.process(a);
        self.seen += 1;
        if self.seen > self.skip {
            self.count(&[y]);
        }
        y
    }

    /// Push a block of unweighted acceleration samples (m/s²); returns the weighted block.
    pub fn push_block(&mut self, a: &[f64]) -> &[f64] {
        let mut out = std::mem::take(&mut self.out);
        out.clear();
        out.extend_from_slice(a);
        self.filter.process_block(&mut out);
        let skipped = self.skip.saturating_sub(self.seen).min(out.len());
        self.seen += out.len();
        self.count(&out[skipped..]);
        self.out = out;
        &self.out
    }

    /// Count weighted samples into the metrics, in order.
    fn count(&mut self, ys: &[f64]) {
        let (mut n, mut sum2, mut sum4, mut peak) = (self.n, self.sum2, self.sum4, self.peak);
        let (mut ws, mut wmax, mut head) = (self.window_sum, self.window_max, self.head);
        let (mut ex, mut exmax, alpha) = (self.exp_state, self.exp_max, self.exp_alpha);
        let wl = self.window_len;
        for &y in ys {
            let y2 = y * y;
            n += 1;
            sum2 += y2;
            sum4 += y2 * y2;
            peak = peak.max(y.abs());
            // Linear running RMS over the last τ: exact running sum, re-summed periodically to
            // keep round-off from accumulating over very long records.
            ws += y2;
            if self.window.len() < wl {
                self.window.push(y2);
            } else {
                let old = std::mem::replace(&mut self.window[head], y2);
                ws -= old;
                head += 1;
                if head == wl {
                    head = 0;
                }
            }
            if n.is_multiple_of(RESUM) {
                let (newer, older) = self.window.split_at(head);
                ws = older.iter().chain(newer).sum();
            }
            if self.window.len() == wl {
                // √ is monotone: the largest sum gives the largest running RMS.
                wmax = wmax.max(ws);
            }
            // Exponential: dx/dt = (y² − x)/τ.
            ex += alpha * (y2 - ex);
            exmax = exmax.max(ex);
        }
        (self.n, self.sum2, self.sum4, self.peak) = (n, sum2, sum4, peak);
        (self.window_sum, self.window_max, self.head) = (ws, wmax, head);
        (self.exp_state, self.exp_max) = (ex, exmax);
    }

    /// The current exponential running RMS, m/s².
    pub fn running_rms_exponential(&self) -> f64 {
        self.exp_state.sqrt()
    }

    /// Metrics so far.
    pub fn finish(&self) -> AxisMetrics {
        let t = self.n as f64 * self.dt;
        let a_w = (self.sum2 / self.n.max(1) as f64).sqrt();
        let vdv = (self.sum4 * self.dt).powf(0.25);
        let mtvv = if self.window_max > f64::NEG_INFINITY {
            (self.window_max.max(0.0) / self.window_len as f64).sqrt()
        } else {
            0.0
        };
        AxisMetrics {
            a_w,
            vdv,
            mtvv,
            mtvv_exponential: self.exp_max.sqrt(),
            crest_factor: if a_w > 0.0 { self.peak / a_w } else { 0.0 },
            peak: self.peak,
            mtvv_ratio: if a_w > 0.0 { mtvv / a_w } else { 0.0 },
            vdv_ratio: if a_w > 0.0 && t > 0.0 {
                vdv / (a_w * t.powf(0.25))
            } else {
                0.0
            },
            duration_s: t,
        }
    }
}

/// How many accumulators [`push_lanes`] runs side by side: four `f64` lanes, one AVX register.
pub const LANES: usize = 4;

/// Push rows of unweighted samples through up to [`LANES`] accumulators side by side: lane `l`
/// of every row into `accs[l]` (lanes past `accs.len()` are ignored).
///
/// Every lane does the arithmetic of [`Accumulator::push`] in the same order, so the metrics are
/// those of the accumulators fed one sample at a time, bit for bit. What changes is the speed:
/// a weighting cascade and the running metrics are chains of dependent multiply–adds, each
/// waiting on the one before; the lanes' chains run in one vector instruction each, and the
/// filter and the metrics in one pass without storing the weighted signal, so a row of four
/// axes costs about what one axis did. Accumulators that are not in step (a different number
/// of samples seen, settling time or window) are fed one at a time instead.
pub fn push_lanes(accs: &mut [Accumulator], rows: &[[f64; LANES]]) {
    push_lanes_with(accs, rows.len(), |i| rows[i]);
}

/// [`push_lanes`] of the `n` rows `row(0)`, …, `row(n − 1)`, made as the kernel takes them (a
/// block's rows need not be gathered into lanes first): the same bits.
#[inline]
pub fn push_lanes_with(accs: &mut [Accumulator], n: usize, row: impl Fn(usize) -> [f64; LANES]) {
    assert!(
        accs.len() <= LANES,
        "at most {LANES} accumulators side by side"
    );
    let Some(first) = accs.first() else { return };
    let in_step = accs.iter().all(|a| {
        a.seen == first.seen
            && a.skip == first.skip
            && a.n == first.n
            && a.window_len == first.window_len
            && a.window.len() == first.window.len()
            && a.head == first.head
    });
    let sections = accs
        .iter()
        .map(|a| a.filter.sections.len())
        .max()
        .unwrap_or(0);
    // Until the settling time has passed and the running window is full, one at a time.
    let prefix = if in_step && (1..=6).contains(&sections) {
        (first.skip.saturating_sub(first.seen) + (first.window_len - first.window.len())).min(n)
    } else {
        n
    };
    for (l, acc) in accs.iter_mut().enumerate() {
        for i in 0..prefix {
            acc.push(row(i)[l]);
        }
    }
    if prefix == n {
        return;
    }
    let rows = prefix..n;
    match sections {
        1 => lanes::<1>(accs, rows, row),
        2 => lanes::<2>(accs, rows, row),
        3 => lanes::<3>(accs, rows, row),
        4 => lanes::<4>(accs, rows, row),
        5 => lanes::<5>(accs, rows, row),
        _ => lanes::<6>(accs, rows, row),
    }
}

/// The state of [`push_lanes`]' kernel: the filters' coefficients and states and the metrics,
/// lane by lane (lanes without an accumulator, and sections past a lane's own cascade, are
/// identity sections whose results are not kept).
struct Lanes<const N: usize> {
    coef: [[[f64; LANES]; 5]; N],
    state: [[[f64; LANES]; 2]; N],
    n: usize,
    head: usize,
    sum2: [f64; LANES],
    sum4: [f64; LANES],
    peak: [f64; LANES],
    ws: [f64; LANES],
    wmax: [f64; LANES],
    ex: [f64; LANES],
    exmax: [f64; LANES],
    alpha: [f64; LANES],
    /// The running windows, lane by lane in one ring.
    ring: Vec<[f64; LANES]>,
}

/// The kernel of [`push_lanes`] for cascades of at most `N` sections, on rows past the settling
/// time with full running windows.
fn lanes<const N: usize>(
    accs: &mut [Accumulator],
    rows: std::ops::Range<usize>,
    row: impl Fn(usize) -> [f64; LANES],
) {
    let first = &accs[0];
    let mut k = Lanes::<N> {
        coef: [[
            [1.0; LANES],
            [0.0; LANES],
            [0.0; LANES],
            [0.0; LANES],
            [0.0; LANES],
        ]; N],
        state: [[[0.0; LANES]; 2]; N],
        n: first.n,
        head: first.head,
        sum2: [0.0; LANES],
        sum4: [0.0; LANES],
        peak: [0.0; LANES],
        ws: [0.0; LANES],
        wmax: [0.0; LANES],
        ex: [0.0; LANES],
        exmax: [0.0; LANES],
        alpha: [0.0; LANES],
        ring: vec![[0.0; LANES]; first.window_len],
    };
    for (l, a) in accs.iter().enumerate() {
        for (j, (s, st)) in a.filter.sections.iter().zip(&a.filter.state).enumerate() {
            let c = [s.b[0], s.b[1], s.b[2], s.a[0], s.a[1]];
            for (dst, v) in k.coef[j].iter_mut().zip(c) {
                dst[l] = v;
            }
            k.state[j][0][l] = st[0];
            k.state[j][1][l] = st[1];
        }
        k.sum2[l] = a.sum2;
        k.sum4[l] = a.sum4;
        k.peak[l] = a.peak;
        k.ws[l] = a.window_sum;
        k.wmax[l] = a.window_max;
        k.ex[l] = a.exp_state;
        k.exmax[l] = a.exp_max;
        k.alpha[l] = a.exp_alpha;
        for (r, v) in k.ring.iter_mut().zip(&a.window) {
            r[l] = *v;
        }
    }
    #[cfg(target_arch = "x86_64")]
    if crate::linalg::simd::has_avx2_fma() {
        // SAFETY: the CPU has AVX2 (checked at run time).
        unsafe { k.run_avx2(rows.clone(), row) };
    } else {
        k.run(rows.clone(), row);
    }
    #[cfg(not(target_arch = "x86_64"))]
    k.run(rows.clone(), row);
    for (l, a) in accs.iter_mut().enumerate() {
        for (j, st) in a.filter.state.iter_mut().enumerate() {
            *st = [k.state[j][0][l], k.state[j][1][l]];
        }
        a.seen += rows.len();
        a.n = k.n;
        a.head = k.head;
        a.sum2 = k.sum2[l];
        a.sum4 = k.sum4[l];
        a.peak = k.peak[l];
        a.window_sum = k.ws[l];
        a.window_max = k.wmax[l];
        a.exp_state = k.ex[l];
        a.exp_max = k.exmax[l];
        for (v, r) in a.window.iter_mut().zip(&k.ring) {
            *v = r[l];
        }
    }
}

impl<const N: usize> Lanes<N> {
    /// [`Lanes::run`] compiled for AVX2 (plain multiplies and adds, no fused ones: the lanes'
    /// results stay those of the scalar code).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn run_avx2(
        &mut self,
        rows: std::ops::Range<usize>,
        row: impl Fn(usize) -> [f64; LANES],
    ) {
        self.run(rows, row)
    }

    /// Filter and count the rows `row(i)`, `i` in `rows`, the operations of
    /// [`Accumulator::push`] lane by lane.
    #[inline(always)]
    fn run(&mut self, rows: std::ops::Range<usize>, row: impl Fn(usize) -> [f64; LANES]) {
        let coef = self.coef;
        let mut st = self.state;
        let (mut n, mut head, wl) = (self.n, self.head, self.ring.len());
        let (mut sum2, mut sum4, mut peak) = (self.sum2, self.sum4, self.peak);
        let (mut ws, mut wmax) = (self.ws, self.wmax);
        let (mut ex, mut exmax, alpha) = (self.ex, self.exmax, self.alpha);
        let ring = &mut self.ring[..];
        for i in rows {
            let mut x = row(i);
            for (c, s) in coef.iter().zip(st.iter_mut()) {
                let [b0, b1, b2, a1, a2] = c;
                let mut out = [0.0; LANES];
                for l in 0..LANES {
                    out[l] = b0[l] * x[l] + s[0][l];
                    s[0][l] = b1[l] * x[l] - a1[l] * out[l] + s[1][l];
                    s[1][l] = b2[l] * x[l] - a2[l] * out[l];
                }
                x = out;
            }
            n += 1;
            let old = ring[head];
            let mut y2 = [0.0; LANES];
            for l in 0..LANES {
                y2[l] = x[l] * x[l];
                sum2[l] += y2[l];
                sum4[l] += y2[l] * y2[l];
                peak[l] = peak[l].max(x[l].abs());
                ws[l] += y2[l];
                ws[l] -= old[l];
            }
            ring[head] = y2;
            head += 1;
            if head == wl {
                head = 0;
            }
            if n.is_multiple_of(RESUM) {
                let (newer, older) = ring.split_at(head);
                for (l, w) in ws.iter_mut().enumerate() {
                    *w = older.iter().chain(newer).map(|r| r[l]).sum();
                }
            }
            for l in 0..LANES {
                wmax[l] = wmax[l].max(ws[l]);
                ex[l] += alpha[l] * (y2[l] - ex[l]);
                exmax[l] = exmax[l].max(ex[l]);
            }
        }
        self.state = st;
        (self.n, self.head) = (n, head);
        (self.sum2, self.sum4, self.peak) = (sum2, sum4, peak);
        (self.ws, self.wmax) = (ws, wmax);
        (self.ex, self.exmax) = (ex, exmax);
    }
}

/// Vector sum `√(Σ (kᵢ·aᵢ)²)` (ISO 2631-1 eq. 10).
pub fn vector_sum(values: &[(f64, f64)]) -> f64 {
    values
        .iter()
        .map(|(k, a)| (k * a).powi(2))
        .sum::<f64>()
        .sqrt()
}

#[cfg(test)]
mod tests {
    use std::f64::consts::PI;

    use super::*;
    use crate::comfort::weighting::Weighting;

    #[test]
    fn sine_at_a_band_centre() {
        // 4 Hz, amplitude 1 m/s², 1 kHz, 60 s after 10 s settling.
        let (fs, f, a) = (1000.0, 4.0, 1.0);
        let w = Weighting::Wk;
        let mut acc = Accumulator::new(WeightingFilter::new(w, fs).unwrap(), 1.0, 10.0);
        let n = (70.0 * fs) as usize;
        for i in 0..n {
            acc.push(a * (2.0 * PI * f * i as f64 / fs).sin());
        }
        let m = acc.finish();
        let wd = WeightingFilter::new(w, fs).unwrap().response(f).norm();
        let amp = wd * a;
        assert!(
            (m.a_w / (amp / 2f64.sqrt()) - 1.0).abs() < 1e-4,
            "{}",
            m.a_w
        );
        let t: f64 = 60.0;
        assert!(
            (m.vdv / (amp * (3.0 * t / 8.0).powf(0.25)) - 1.0).abs() < 1e-4,
            "{}",
            m.vdv
        );
        assert!(
            (m.crest_factor / 2f64.sqrt() - 1.0).abs() < 1e-4,
            "{}",
            m.crest_factor
        );
        assert!((m.mtvv / m.a_w - 1.0).abs() < 1e-3);
        // The digital filter is within 0.2 % of the analog weighting at 4 Hz.
        assert!((wd / w.magnitude(f) - 1.0).abs() < 2e-3);
    }

    #[test]
    fn exponential_running_rms_decays_to_10_percent() {
        // After switch-off, x(t) = x0·e^{−t/τ}, RMS ∝ e^{−t/(2τ)}: 10 % at t = 2τ·ln 10.
        let fs = 1000.0;
        let tau = 1.0;
        let mut acc = Accumulator::new(WeightingFilter::new(Weighting::Wk, fs).unwrap(), tau, 0.0);
        for i in 0..(30.0 * fs) as usize {
            acc.push((2.0 * PI * 6.3 * i as f64 / fs).sin());
        }
        let r0 = acc.running_rms_exponential();
        let t10 = 2.0 * tau * 10f64.ln();
        let mut t = 0.0;
        let mut crossed = None;
        while t < 10.0 {
            acc.push(0.0);
            t += 1.0 / fs;
            if crossed.is_none() && acc.running_rms_exponential() <= 0.1 * r0 {
                crossed = Some(t);
            }
        }
        let tc = crossed.unwrap();
        // The filter's own ring-down delays it slightly.
        assert!((tc - t10).abs() < 0.05, "{tc} vs {t10}");
    }

    /// The metrics of two results side by side.
    fn metric_pairs(a: &AxisMetrics, b: &AxisMetrics) -> [(f64, f64); 6] {
        [
            (a.a_w, b.a_w),
            (a.vdv, b.vdv),
            (a.mtvv, b.mtvv),
            (a.mtvv_exponential, b.mtvv_exponential),
            (a.peak, b.peak),
            (a.duration_s, b.duration_s),
        ]
    }

    /// Blocks of uneven sizes (with a settling time ending inside one, and past the periodic
    /// re-summing of the window at 2²⁰ samples) give the metrics of one sample at a time to
    /// 1e-12; the MTVV equals the largest 1 s window of the weighted signal summed directly.
    #[test]
    fn blocks_equal_samples_one_at_a_time() {
        let fs = 1000.0;
        let x: Vec<f64> = (0..1_100_000usize)
            .map(|i| {
                let t = i as f64 / fs;
                (2.0 * PI * 5.0 * t).sin() * (1.0 + (0.05 * t).sin())
                    + ((i * 7919) % 97) as f64 / 300.0
            })
            .collect();
        for w in [Weighting::Wk, Weighting::Wd] {
            let make = || Accumulator::new(WeightingFilter::new(w, fs).unwrap(), 1.0, 2.5);
            let mut one = make();
            let y: Vec<f64> = x.iter().map(|&v| one.push(v)).collect();
            let mut blk = make();
            let mut start = 0;
            for len in [1000, 1700, 4096, 1, 333].iter().cycle() {
                if start == x.len() {
                    break;
                }
                let end = (start + len).min(x.len());
                blk.push_block(&x[start..end]);
                start = end;
            }
            let (a, b) = (one.finish(), blk.finish());
            let rel = |p: f64, q: f64| (p - q).abs() / q.abs();
            for (p, q) in metric_pairs(&a, &b) {
                assert!(rel(p, q) <= 1e-12, "{}: {p} vs {q}", w.name());
            }
            // The largest mean square over 1,000 counted samples, from prefix sums.
            let counted = &y[2500..];
            let mut c = vec![0.0];
            for v in counted {
                c.push(c.last().unwrap() + v * v);
            }
            let brute = (1000..c.len())
                .map(|k| ((c[k] - c[k - 1000]) / 1000.0).sqrt())
                .fold(0.0, f64::max);
            assert!(
                rel(b.mtvv, brute) < 1e-9,
                "{}: {} vs {brute}",
                w.name(),
                b.mtvv
            );
            assert!((b.duration_s - (1_100_000 - 2500) as f64 / fs).abs() < 1e-9);
        }
    }

    /// Up to four accumulators side by side (cascades of different lengths, a settling time that
    /// ends inside a block, the window's re-summing at 2²⁰ samples, blocks of uneven sizes) give
    /// every metric of the same accumulators fed one sample at a time, bit for bit; so do
    /// accumulators that are out of step (fed one at a time by `push_lanes` itself).
    #[test]
    fn lanes_equal_accumulators_one_sample_at_a_time() {
        let fs = 1000.0;
        let n = (1usize << 20) + 40_000;
        let signal = |lane: usize, i: usize| {
            let t = i as f64 / fs;
            (2.0 * PI * (1.0 + lane as f64) * t).sin() * (1.0 + (0.05 * t).sin())
                + ((i * 7919 + lane * 31) % 97) as f64 / 300.0
        };
        let sets: [&[Weighting]; 4] = [
            &[Weighting::Wd, Weighting::Wd, Weighting::Wk, Weighting::Wf],
            &[Weighting::Wb, Weighting::Wc, Weighting::We],
            &[Weighting::Wj],
            &[Weighting::Wk, Weighting::Wf],
        ];
        for (set, ws) in sets.iter().enumerate() {
            let make = || -> Vec<Accumulator> {
                ws.iter()
                    .map(|w| Accumulator::new(WeightingFilter::new(*w, fs).unwrap(), 1.0, 2.5))
                    .collect()
            };
            // Set 3 is out of step: its first accumulator has seen one sample before the rows.
            let lead = usize::from(set == 3);
            let mut one = make();
            for (l, acc) in one.iter_mut().enumerate() {
                let m = if l == 0 { n } else { n - lead };
                for i in 0..m {
                    acc.push(signal(l, i));
                }
            }
            let rows: Vec<[f64; LANES]> = (0..n - lead)
                .map(|i| {
                    std::array::from_fn(|l| match l {
                        0 => signal(0, i + lead),
                        l if l < ws.len() => signal(l, i),
                        _ => 7.0,
                    })
                })
                .collect();
            let mut lanes = make();
            if lead == 1 {
                lanes[0].push(signal(0, 0));
            }
            let mut start = 0;
            for len in [1000, 1700, 65_536, 1, 333, 250_000].iter().cycle() {
                if start == rows.len() {
                    break;
                }
                let end = (start + len).min(rows.len());
                push_lanes(&mut lanes, &rows[start..end]);
                start = end;
            }
            for (w, (a, b)) in ws.iter().zip(one.iter().zip(&lanes)) {
                let (a, b) = (a.finish(), b.finish());
                for (p, q) in metric_pairs(&a, &b) {
                    assert_eq!(
                        p.to_bits(),
                        q.to_bits(),
                        "set {set}, {}: {p} vs {q}",
                        w.name()
                    );
                }
            }
        }
    }

    #[test]
    fn vector_sum_example() {
        let v = vector_sum(&[(1.4, 0.35), (1.4, 0.28), (1.0, 0.62)]);
        assert!((v - 0.882).abs() < 5e-4, "{v}");
    }
}
