//! The modal-superposition kernel with the output sum fused into the loop over modal
//! coordinates, for CPUs with AVX2 and FMA (checked at run time; other CPUs use the
//! matrix-product kernel in `mod.rs`, and a test checks that the two agree).
//!
//! Every output is written in pole–residue form,
//!
//! ```text
//! Y_o(ω) = Σ_k Q_ok η_k(ω) + Σ_t φ_t(ω)·(c0_ot + jω c1_ot + (jω)² c2_ot),
//! η_k = u_k / (jω − λ_k),   u_k = Σ_t φ_t(ω)·(G k_t + jω G c_t)_k,
//! ```
//!
//! using `jω η_k = u_k + λ_k η_k` to move the velocity and acceleration parts of a channel
//! (`jω·P_v η`, `−ω²·P_a η`) into `Q = P + λ P_v + λ² P_a` and a low-order polynomial in `jω`.
//! So each output costs the same per mode and frequency whatever its kind. Three things make it
//! fast:
//!
//! - **Conjugate pairs.** The state matrix is real, so its complex modes come in pairs
//!   `(λ, λ̄)` whose output gains are conjugate. `Q η_k + Q̄ η_k̄ = Re Q·σ + j Im Q·δ` with
//!   `σ = η_k + η_k̄`, `δ = η_k − η_k̄`: two real multiply–adds per output and frequency for the
//!   pair instead of eight. The pair also shares one division.
//! - **Fusion.** The modal coordinates of a block of 64 frequencies stay in L1 cache while all
//!   outputs are summed (the matrix-product kernel reads them from memory once per output).
//! - **Combined terms.** Terms whose phase does not depend on frequency (a sinusoidal road swept
//!   through speed, one contact, a force) are summed into one input before the loop.

use std::mem::MaybeUninit;

use faer::c64;

use super::excitation::Term;
use super::ModalPrep;

/// Frequencies per block: the block's operands (slots × 4 × BLOCK × 8 bytes, 18 KB for the
/// 10-DOF car) stay in L1.
const BLOCK: usize = 64;
/// Largest number of outputs summed in one pass (two 256-bit accumulators each, in registers).
const GROUP: usize = 6;

/// The kernel's coefficients, derived from the modal preparation once per call.
pub(super) struct FusedPrep {
    lambda: Vec<c64>,
    /// Input of each mode from all constant-phase terms combined: `a_k + jω c_k`.
    const_a: Vec<c64>,
    const_c: Vec<c64>,
    /// Terms whose phase varies with frequency, and their modal inputs (`t * modes + k`).
    varying: Vec<usize>,
    var_gk: Vec<c64>,
    var_gc: Vec<c64>,
    /// The accumulation runs over slots: a conjugate pair of modes `(k, k̄)` (whose output
    /// gains are conjugate, `Q_k̄ = conj Q_k`, so `Q_k η_k + Q_k̄ η_k̄ = Re Q·(η_k + η_k̄) +
    /// j Im Q·(η_k − η_k̄)`: half the multiplications) or a single mode (real eigenvalue).
    slots: Vec<(usize, Option<usize>)>,
    /// Per (slot, output), slot-major: `[Re Q; 4]` and `[−Im Q, Im Q, −Im Q, Im Q]`, the
    /// broadcast operands of the multiply–adds on two interleaved complex numbers.
    table: Vec<[f64; 4]>,
    no: usize,
    /// Polynomial part per output: `None` for the constant-phase terms (phase folded in),
    /// `Some(v)` for the `v`-th varying term; coefficients of 1, jω, (jω)².
    poly: Vec<Vec<(Option<usize>, [c64; 3])>>,
}

/// Per-thread buffers.
#[derive(Default)]
pub(super) struct FusedScratch {
    w: Vec<f64>,
    ph_re: Vec<Vec<f64>>,
    ph_im: Vec<Vec<f64>>,
    ur: Vec<f64>,
    ui: Vec<f64>,
    /// Per slot over the block: Re σ, Im σ, Im δ, Re δ (see `slot_operands`).
    ab: Vec<f64>,
}

/// Does this CPU run the fused kernel?
pub(super) fn available() -> bool {
    crate::linalg::simd::has_avx2_fma()
}

impl FusedPrep {
    pub(super) fn new(prep: &ModalPrep, terms: &[Term]) -> Self {
        let m = prep.lambda.len();
        let zero = c64::new(0.0, 0.0);
        let at = |v: &Vec<c64>, k: usize| v.get(k).copied().unwrap_or(zero);
        let constant: Vec<Option<c64>> = terms.iter().map(Term::constant_phase).collect();
        let mut const_a = vec![zero; m];
        let mut const_c = vec![zero; m];
        let mut varying = Vec::new();
        let (mut var_gk, mut var_gc) = (Vec::new(), Vec::new());
        for (t, ph) in constant.iter().enumerate() {
            let (gk, gc) = (&prep.gk[t * m..(t + 1) * m], &prep.gc[t * m..(t + 1) * m]);
            match ph {
                Some(p) => {
                    for k in 0..m {
                        const_a[k] += gk[k] * p;
                        const_c[k] += gc[k] * p;
                    }
                }
                None => {
                    varying.push(t);
                    var_gk.extend_from_slice(gk);
                    var_gc.extend_from_slice(gc);
                }
            }
        }
        let no = prep.outs.len();
        let gains: Vec<Vec<c64>> = (0..m)
            .map(|k| {
                let l = prep.lambda[k];
                prep.outs
                    .iter()
                    .map(|om| at(&om.p, k) + l * at(&om.pv, k) + l * l * at(&om.pa, k))
                    .collect()
            })
            .collect();
        let slots = pair_modes(&prep.lambda, &gains);
        let mut table = Vec::with_capacity(2 * slots.len() * no);
        for &(k, _) in &slots {
            for q in &gains[k] {
                table.push([q.re; 4]);
                table.push([-q.im, q.im, -q.im, q.im]);
            }
        }
        let poly = prep
            .outs
            .iter()
            .map(|om| {
                let mut fixed = [zero; 3];
                let mut out = Vec::new();
                for (t, ph) in constant.iter().enumerate() {
                    let (gk, gc) = (&prep.gk[t * m..(t + 1) * m], &prep.gc[t * m..(t + 1) * m]);
                    let mut c = [zero; 3];
                    for k in 0..m {
                        let l = prep.lambda[k];
                        let v1 = at(&om.pv, k) + l * at(&om.pa, k);
                        let v2 = at(&om.pa, k);
                        c[0] += v1 * gk[k];
                        c[1] += v1 * gc[k] + v2 * gk[k];
                        c[2] += v2 * gc[k];
                    }
                    let (d, e) = om.feed[t];
                    c[0] += d;
                    c[1] += e;
                    match ph {
                        Some(p) => {
                            for (f, ci) in fixed.iter_mut().zip(c) {
                                *f += ci * p;
                            }
                        }
                        None => {
                            if c.iter().any(|z| *z != zero) {
                                let v = varying.iter().position(|&x| x == t).expect("listed");
                                out.push((Some(v), c));
                            }
                        }
                    }
                }
                if fixed.iter().any(|z| *z != zero) {
                    out.push((None, fixed));
                }
                out
            })
            .collect();
        FusedPrep {
            lambda: prep.lambda.clone(),
            const_a,
            const_c,
            varying,
            var_gk,
            var_gc,
            slots,
            table,
            no,
            poly,
        }
    }
}

#[cfg(test)]
impl FusedPrep {
    /// Number of conjugate pairs found.
    pub(super) fn pairs(&self) -> usize {
        self.slots.iter().filter(|s| s.1.is_some()).count()
    }
}

/// Group modes into conjugate pairs `(k, Some(k̄))` whose eigenvalues and output gains are
/// conjugate to rounding; every other mode is a slot of its own.
fn pair_modes(lambda: &[c64], gains: &[Vec<c64>]) -> Vec<(usize, Option<usize>)> {
    let m = lambda.len();
    let scale = gains
        .iter()
        .flatten()
        .map(|q| q.norm())
        .fold(0.0, f64::max)
        .max(f64::MIN_POSITIVE);
    let mut used = vec![false; m];
    let mut slots = Vec::with_capacity(m);
    for k in 0..m {
        if used[k] {
            continue;
        }
        used[k] = true;
        let l = lambda[k];
        let partner = (k + 1..m).find(|&j| {
            !used[j]
                && l.im != 0.0
                && (lambda[j] - l.conj()).norm() <= 1e-12 * l.norm()
                && gains[j]
                    .iter()
                    .zip(&gains[k])
                    .all(|(a, b)| (a - b.conj()).norm() <= 1e-13 * scale)
        });
        if let Some(j) = partner {
            used[j] = true;
        }
        slots.push((k, partner));
    }
    slots
}

/// One chunk of frequencies: `out[o][..freqs.len()]` for every output.
///
/// Every element of `out[o][..freqs.len()]` is stored (by `accumulate`) before it is read (by
/// the polynomial part), so `out` may be uninitialised memory.
pub(super) fn kernel(
    fp: &FusedPrep,
    terms: &[Term],
    freqs: &[f64],
    out: &mut [&mut [MaybeUninit<c64>]],
    s: &mut FusedScratch,
) {
    assert!(available(), "the fused kernel needs AVX2 and FMA");
    let two_pi = 2.0 * std::f64::consts::PI;
    let m = fp.lambda.len();
    s.ph_re.resize(fp.varying.len(), Vec::new());
    s.ph_im.resize(fp.varying.len(), Vec::new());
    s.ab.resize(fp.slots.len() * 4 * BLOCK, 0.0);
    s.ur.resize(m * BLOCK, 0.0);
    s.ui.resize(m * BLOCK, 0.0);
    for (b, fs) in freqs.chunks(BLOCK).enumerate() {
        let off = b * BLOCK;
        let len = fs.len();
        s.w.clear();
        s.w.extend(fs.iter().map(|f| two_pi * f));
        for (v, &t) in fp.varying.iter().enumerate() {
            let (re, im) = (&mut s.ph_re[v], &mut s.ph_im[v]);
            re.clear();
            im.clear();
            for &x in &s.w {
                let p = terms[t].phasor(x);
                re.push(p.re);
                im.push(p.im);
            }
        }
        #[cfg(target_arch = "x86_64")]
        // SAFETY: `available()` (asserted above) checked AVX2 and FMA; the scratch is sized
        // above (`ab` slots × 4·BLOCK, `ur`/`ui` modes × BLOCK), `out` rows hold the chunk, and
        // `accumulate` checks both.
        unsafe {
            avx::fill_eta(fp, s, len);
            // Balanced groups: 10 outputs as 5 + 5 rather than 6 + 4.
            let groups = fp.no.div_ceil(GROUP);
            let mut g0 = 0;
            for g in 0..groups {
                let n = (fp.no - g0).div_ceil(groups - g);
                avx::accumulate(fp, &s.ab, len, g0, n, out, off);
                g0 += n;
            }
        }
        for (o, terms_o) in fp.poly.iter().enumerate() {
            for &(v, c) in terms_o {
                let dst = &mut out[o][off..off + len];
                for (i, (y, &w)) in dst.iter_mut().zip(&s.w).enumerate() {
                    // SAFETY: `accumulate` stored this element above.
                    let y = unsafe { y.assume_init_mut() };
                    let p = c[0] + c64::new(-w * w, 0.0) * c[2] + c64::new(0.0, w) * c[1];
                    *y += match v {
                        None => p,
                        Some(v) => p * c64::new(s.ph_re[v][i], s.ph_im[v][i]),
                    };
                }
            }
        }
    }
}

/// η for every mode over one block (real and imaginary parts split so the loops vectorise),
/// then each slot's two operand vectors in the order the accumulation reads them.
#[inline(always)]
fn fill_eta_generic(fp: &FusedPrep, s: &mut FusedScratch, len: usize) {
    if fp.varying.is_empty() {
        // u = a + jω c: computed where it is used (no pass over u).
        slot_operands::<true>(fp, s, len);
        return;
    }
    let m = fp.lambda.len();
    let w = &s.w[..len];
    for k in 0..m {
        let (ur, ui) = (
            &mut s.ur[k * BLOCK..k * BLOCK + len],
            &mut s.ui[k * BLOCK..k * BLOCK + len],
        );
        let (a, c) = (fp.const_a[k], fp.const_c[k]);
        for ((r, i), wb) in ur.iter_mut().zip(ui.iter_mut()).zip(w) {
            *r = a.re - wb * c.im;
            *i = a.im + wb * c.re;
        }
        for v in 0..fp.varying.len() {
            let (a, g) = (fp.var_gk[v * m + k], fp.var_gc[v * m + k]);
            let (pr, pi) = (&s.ph_re[v][..len], &s.ph_im[v][..len]);
            for ((((r, i), wb), pr), pi) in ur.iter_mut().zip(ui.iter_mut()).zip(w).zip(pr).zip(pi)
            {
                let cr = a.re - wb * g.im;
                let ci = a.im + wb * g.re;
                *r += cr * pr - ci * pi;
                *i += cr * pi + ci * pr;
            }
        }
    }
    slot_operands::<false>(fp, s, len);
}

/// η = u / (jω − λ) = u·(−λ.re − j(ω − λ.im)) / |jω − λ|², then each slot's operands (a pair
/// shares one division: 1/(n₁n₂) times n₂ and n₁; the product only underflows when a mode is
/// undamped and ω sits on it, where the response is infinite anyway). Slot p's operands at `p·4·BLOCK`, BLOCK
/// values each: Re σ, Im σ, Im δ, Re δ with `σ = η_k + η_k̄`, `δ = η_k − η_k̄` (a single mode:
/// σ = δ = η). `CONST`: u is `a + jω c` (no varying terms) and computed here.
#[inline(always)]
fn slot_operands<const CONST: bool>(fp: &FusedPrep, s: &mut FusedScratch, len: usize) {
    let w = &s.w[..len];
    let u = |k: usize| -> (&[f64], &[f64]) {
        if CONST {
            (w, w) // not read
        } else {
            (
                &s.ur[k * BLOCK..k * BLOCK + len],
                &s.ui[k * BLOCK..k * BLOCK + len],
            )
        }
    };
    let uk = |k: usize, wb: f64, r: f64, i: f64| -> (f64, f64) {
        if CONST {
            let (a, c) = (fp.const_a[k], fp.const_c[k]);
            (a.re - wb * c.im, a.im + wb * c.re)
        } else {
            (r, i)
        }
    };
    for (p, &(a, b)) in fp.slots.iter().enumerate() {
        let la = fp.lambda[a];
        let (ura, uia) = u(a);
        let (sr, rest) = s.ab[p * 4 * BLOCK..(p + 1) * 4 * BLOCK].split_at_mut(BLOCK);
        let (si, rest) = rest.split_at_mut(BLOCK);
        let (di, dr) = rest.split_at_mut(BLOCK);
        let outs = sr[..len]
            .iter_mut()
            .zip(&mut si[..len])
            .zip(&mut di[..len])
            .zip(&mut dr[..len]);
        match b {
            Some(b) => {
                let lb = fp.lambda[b];
                let (urb, uib) = u(b);
                for ((((((((sr, si), di), dr), wb), r1), i1), r2), i2) in
                    outs.zip(w).zip(ura).zip(uia).zip(urb).zip(uib)
                {
                    let (dr1, di1) = (-la.re, wb - la.im);
                    let (dr2, di2) = (-lb.re, wb - lb.im);
                    let n1 = dr1 * dr1 + di1 * di1;
                    let n2 = dr2 * dr2 + di2 * di2;
                    let r = 1.0 / (n1 * n2);
                    let (inv1, inv2) = (r * n2, r * n1);
                    let (r1, i1) = uk(a, *wb, *r1, *i1);
                    let (r2, i2) = uk(b, *wb, *r2, *i2);
                    let (pr, pi) = ((r1 * dr1 + i1 * di1) * inv1, (i1 * dr1 - r1 * di1) * inv1);
                    let (qr, qi) = ((r2 * dr2 + i2 * di2) * inv2, (i2 * dr2 - r2 * di2) * inv2);
                    *sr = pr + qr;
                    *si = pi + qi;
                    *di = pi - qi;
                    *dr = pr - qr;
                }
            }
            None => {
                for ((((((sr, si), di), dr), wb), r1), i1) in outs.zip(w).zip(ura).zip(uia) {
                    let (dre, dim) = (-la.re, wb - la.im);
                    let inv = 1.0 / (dre * dre + dim * dim);
                    let (r1, i1) = uk(a, *wb, *r1, *i1);
                    let (pr, pi) = ((r1 * dre + i1 * dim) * inv, (i1 * dre - r1 * dim) * inv);
                    *sr = pr;
                    *si = pi;
                    *di = pi;
                    *dr = pr;
                }
            }
        }
    }
}

#[cfg(target_arch = "x86_64")]
mod avx {
    use std::arch::x86_64::*;

    use super::{c64, fill_eta_generic, FusedPrep, FusedScratch, MaybeUninit, BLOCK, GROUP};

    #[target_feature(enable = "avx2,fma")]
    pub(super) unsafe fn fill_eta(fp: &FusedPrep, s: &mut FusedScratch, len: usize) {
        fill_eta_generic(fp, s, len)
    }

    /// `out[g0 + o][off..off + len] = Σ_slots (Re Q·A + Im Q·B)` for `o < n ≤ GROUP`.
    #[target_feature(enable = "avx2,fma")]
    pub(super) unsafe fn accumulate(
        fp: &FusedPrep,
        ab: &[f64],
        len: usize,
        g0: usize,
        n: usize,
        out: &mut [&mut [MaybeUninit<c64>]],
        off: usize,
    ) {
        macro_rules! sizes {
            ($($n:literal)*) => {
                match n {
                    $($n => group::<$n>(fp, ab, len, g0, out, off),)*
                    _ => unreachable!("groups hold 1..=GROUP outputs"),
                }
            };
        }
        const _: () = assert!(GROUP == 6);
        sizes!(1 2 3 4 5 6)
    }

    #[target_feature(enable = "avx2,fma")]
    #[inline]
    unsafe fn group<const N: usize>(
        fp: &FusedPrep,
        ab: &[f64],
        len: usize,
        g0: usize,
        out: &mut [&mut [MaybeUninit<c64>]],
        off: usize,
    ) {
        let ns = fp.slots.len();
        let no = fp.no;
        let table = fp.table.as_ptr() as *const f64;
        assert!(fp.table.len() >= 2 * ns * no && g0 + N <= no && out.len() >= no);
        assert!(ab.len() >= ns * 4 * BLOCK && len <= BLOCK);
        let mut dst: [*mut f64; N] = [std::ptr::null_mut(); N];
        for (o, d) in dst.iter_mut().enumerate() {
            let row = &mut out[g0 + o];
            assert!(row.len() >= off + len);
            *d = row.as_mut_ptr().add(off) as *mut f64;
        }
        let e = ab.as_ptr();
        let mut f = 0;
        // Four frequencies per step: the in-lane unpacks of [Re σ₀..₃] and [Im σ₀..₃] give
        // [re₀, im₀, re₂, im₂] and [re₁, im₁, re₃, im₃], two interleaved complex outputs per
        // 256-bit register; each table entry loaded serves both.
        while f + 4 <= len {
            let mut lo = [_mm256_setzero_pd(); N];
            let mut hi = [_mm256_setzero_pd(); N];
            for p in 0..ns {
                let base = e.add(p * 4 * BLOCK + f);
                let sr = _mm256_loadu_pd(base);
                let si = _mm256_loadu_pd(base.add(BLOCK));
                let di = _mm256_loadu_pd(base.add(2 * BLOCK));
                let dr = _mm256_loadu_pd(base.add(3 * BLOCK));
                let (a0, b0) = (_mm256_unpacklo_pd(sr, si), _mm256_unpacklo_pd(di, dr));
                let (a1, b1) = (_mm256_unpackhi_pd(sr, si), _mm256_unpackhi_pd(di, dr));
                let t = table.add(8 * (p * no + g0));
                for o in 0..N {
                    let (qr, qi) = (
                        _mm256_loadu_pd(t.add(8 * o)),
                        _mm256_loadu_pd(t.add(8 * o + 4)),
                    );
                    lo[o] = _mm256_fmadd_pd(qr, a0, lo[o]);
                    hi[o] = _mm256_fmadd_pd(qr, a1, hi[o]);
                    lo[o] = _mm256_fmadd_pd(qi, b0, lo[o]);
                    hi[o] = _mm256_fmadd_pd(qi, b1, hi[o]);
                }
            }
            for o in 0..N {
                let d = dst[o].add(2 * f);
                _mm256_storeu_pd(d, _mm256_permute2f128_pd(lo[o], hi[o], 0x20));
                _mm256_storeu_pd(d.add(4), _mm256_permute2f128_pd(lo[o], hi[o], 0x31));
            }
            f += 4;
        }
        while f < len {
            for (o, d) in dst.iter().enumerate() {
                let (mut re, mut im) = (0.0, 0.0);
                for p in 0..ns {
                    let t = &fp.table[2 * (p * no + g0 + o)..];
                    let v = &ab[p * 4 * BLOCK + f..];
                    // y += Re Q·σ + j Im Q·δ
                    re += t[0][0] * v[0] + t[1][0] * v[2 * BLOCK];
                    im += t[0][1] * v[BLOCK] + t[1][1] * v[3 * BLOCK];
                }
                *d.add(2 * f) = re;
                *d.add(2 * f + 1) = im;
            }
            f += 1;
        }
    }
}
