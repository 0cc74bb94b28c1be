//! The exact discretisation of a linear model in real modal coordinates.
//!
//! With `A = T Λ_r T⁻¹` (`T` the real modal basis: `[Re v, Im v]` for each complex pair of
//! eigenvectors, `v` for a real one), the step `x⁺ = Φx + G₀u₀ + G₁u₁ + b` becomes, for
//! `z = T⁻¹x`, `z⁺ = Φ_z z + T⁻¹G₀u₀ + T⁻¹G₁u₁ + T⁻¹b` with `Φ_z = T⁻¹ΦT` block-diagonal (2×2
//! blocks `e^{σh}[[cos ωh, sin ωh], [−sin ωh, cos ωh]]`, 1×1 blocks `e^{λh}`). A step then costs
//! O(states × inputs) instead of O(states²), and the states of a block of steps are turned into
//! the requested outputs by one product with `C·T` afterwards, which vectorises over time
//! instead of being a chain of dependent steps.
//!
//! `Φ_z` is computed as `T⁻¹ΦT` from the same `Φ` the dense method uses (not from the
//! eigenvalues), and the form is only used when `T` is well conditioned and the off-block
//! entries of `T⁻¹ΦT` are at rounding level; otherwise the dense kernel runs.

use faer::linalg::solvers::DenseSolveCore;
use faer::Mat;

/// Largest condition number of the modal basis accepted.
const CONDITION_LIMIT: f64 = 1e6;

/// Real block-diagonal form of an exact (FOH) discretisation.
#[derive(Debug, Clone)]
pub struct ModalForm {
    /// State size, and padded to even (`sp`) so every state has a partner `i ^ 1`.
    s: usize,
    sp: usize,
    /// Inputs per step.
    m: usize,
    /// `x = T z` (s × s; the padding coordinate, if any, is not part of it).
    t: Mat<f64>,
    tinv: Mat<f64>,
    /// `Φ_z`: diagonal and the entry coupling `i` to its partner `i ^ 1` (zero for a real mode).
    diag: Vec<f64>,
    off: Vec<f64>,
    /// `T⁻¹G₀`, `T⁻¹G₁` column-major (sp per input), `T⁻¹b`.
    g0: Vec<f64>,
    g1: Vec<f64>,
    bias: Vec<f64>,
}

impl ModalForm {
    /// From the state matrix `a` and the dense step `w = [Φ | G₀ | G₁]` (column-major, s rows,
    /// `m` inputs) with `bias`; None when the real modal basis is ill-conditioned or does not
    /// block-diagonalise `Φ` to rounding.
    pub fn new(a: &Mat<f64>, w: &[f64], bias: &[f64], m: usize) -> Option<ModalForm> {
        let s = a.nrows();
        if s == 0 || w.len() != s * (s + 2 * m) {
            return None;
        }
        let evd = a.eigen().ok()?;
        let (u, lam) = (evd.U(), evd.S().column_vector());
        let scale = lam.iter().map(|l| l.norm()).fold(1.0, f64::max);
        // Columns of T: complex pairs (from the member with positive imaginary part) first,
        // then real modes.
        let mut cols: Vec<Vec<f64>> = Vec::with_capacity(s);
        let (mut pos, mut neg) = (0, 0);
        let mut reals = Vec::new();
        for k in 0..s {
            let l = lam[k];
            let v: Vec<faer::c64> = (0..s).map(|i| u[(i, k)]).collect();
            if l.im.abs() <= 1e-12 * scale {
                // A real eigenvector, possibly returned with a complex phase.
                let re: f64 = v.iter().map(|z| z.re * z.re).sum();
                let im: f64 = v.iter().map(|z| z.im * z.im).sum();
                reals.push(
                    v.iter()
                        .map(|z| if re >= im { z.re } else { z.im })
                        .collect(),
                );
            } else if l.im > 0.0 {
                pos += 1;
                cols.push(v.iter().map(|z| z.re).collect());
                cols.push(v.iter().map(|z| z.im).collect());
            } else {
                neg += 1;
            }
        }
        if pos != neg {
            return None;
        }
        let pairs = cols.len();
        cols.extend(reals);
        if cols.len() != s {
            return None;
        }
        let tm = Mat::<f64>::from_fn(s, s, |i, j| cols[j][i]);
        let tinv = tm.partial_piv_lu().inverse();
        let cond = tm.norm_l2() * tinv.norm_l2();
        if !(cond.is_finite() && cond <= CONDITION_LIMIT) {
            return None;
        }
        let phi = Mat::<f64>::from_fn(s, s, |i, j| w[j * s + i]);
        let phz = &tinv * &phi * &tm;
        let sp = s + s % 2;
        let block = |i: usize, j: usize| i == j || (i < pairs && j < pairs && i / 2 == j / 2);
        let mut big: f64 = 0.0;
        let mut stray: f64 = 0.0;
        for j in 0..s {
            for i in 0..s {
                let x = phz[(i, j)].abs();
                big = big.max(x);
                if !block(i, j) {
                    stray = stray.max(x);
                }
            }
        }
        if stray.is_nan() || stray > 1e-10 * big {
            return None;
        }
        let mut diag = vec![0.0; sp];
        let mut off = vec![0.0; sp];
        for i in 0..s {
            diag[i] = phz[(i, i)];
            if i < pairs {
                off[i] = phz[(i, i ^ 1)];
            }
        }
        let project = |col: &dyn Fn(usize) -> f64| -> Vec<f64> {
            let mut out = vec![0.0; sp];
            for (i, o) in out.iter_mut().enumerate().take(s) {
                *o = (0..s).map(|j| tinv[(i, j)] * col(j)).sum();
            }
            out
        };
        let mut g0 = Vec::with_capacity(sp * m);
        let mut g1 = Vec::with_capacity(sp * m);
        for c in 0..m {
            g0.extend(project(&|j| w[(s + c) * s + j]));
            g1.extend(project(&|j| w[(s + m + c) * s + j]));
        }
        let bias = project(&|j| bias[j]);
        Some(ModalForm {
            s,
            sp,
            m,
            t: tm,
            tinv,
            diag,
            off,
            g0,
            g1,
            bias,
        })
    }

    /// Modal coordinates per state (the padded size).
    pub fn len(&self) -> usize {
        self.sp
    }

    /// Always false: a form exists only for a non-empty state.
    pub fn is_empty(&self) -> bool {
        self.sp == 0
    }

    /// `z = T⁻¹ x` (the padding coordinate zero).
    pub fn to_modal(&self, x: &[f64], z: &mut [f64]) {
        z.fill(0.0);
        for (i, zi) in z.iter_mut().enumerate().take(self.s) {
            *zi = (0..self.s).map(|j| self.tinv[(i, j)] * x[j]).sum();
        }
    }

    /// `c·T` for an output row `c` over the states (length s): the row over the modal
    /// coordinates (length `len()`).
    pub fn output_row(&self, c: &[f64]) -> Vec<f64> {
        let mut out = vec![0.0; self.sp];
        for (j, o) in out.iter_mut().enumerate().take(self.s) {
            *o = (0..self.s).map(|i| c[i] * self.t[(i, j)]).sum();
        }
        out
    }

    /// `steps` steps from `z` with the inputs `u` (row-major, `steps + 1` rows of `m`: the
    /// values at the start of the first step, then at the end of each); the state after every
    /// `every`-th step goes to row `(i + 1) / every − 1` of `zs` (row-major, `len()` values per
    /// row).
    pub fn run(&self, z: &mut [f64], u: &[f64], steps: usize, every: usize, zs: &mut [f64]) {
        assert!(z.len() == self.sp && u.len() >= (steps + 1) * self.m && every >= 1);
        assert!(zs.len() >= self.sp * (steps / every));
        #[cfg(target_arch = "x86_64")]
        {
            if crate::linalg::simd::has_avx2_fma() {
                // SAFETY: the CPU has AVX2 and FMA (checked at run time).
                unsafe { self.run_fma(z, u, steps, every, zs) };
                return;
            }
        }
        self.run_generic(z, u, steps, every, zs)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    unsafe fn run_fma(&self, z: &mut [f64], u: &[f64], steps: usize, every: usize, zs: &mut [f64]) {
        self.run_generic(z, u, steps, every, zs)
    }

    #[inline(always)]
    fn run_generic(&self, z: &mut [f64], u: &[f64], steps: usize, every: usize, zs: &mut [f64]) {
        macro_rules! sizes {
            ($($n:literal)*) => {
                match self.sp {
                    $($n => return self.run_fixed::<$n>(z, u, steps, every, zs),)*
                    _ => {}
                }
            };
        }
        sizes!(2 4 6 8 10 12 14 16 18 20 22 24 26 28 30 32 34 36 38 40);
        self.run_any(z, u, steps, every, zs)
    }

    /// The step for a compile-time size: the state stays in registers.
    #[inline(always)]
    fn run_fixed<const S: usize>(
        &self,
        z: &mut [f64],
        u: &[f64],
        steps: usize,
        every: usize,
        zs: &mut [f64],
    ) {
        let m = self.m;
        let arr = |v: &[f64]| -> [f64; S] { v[..S].try_into().expect("length S") };
        let (bias, diag, off) = (arr(&self.bias), arr(&self.diag), arr(&self.off));
        let mut x = arr(z);
        let mut count = 0;
        let mut col = 0;
        for i in 0..steps {
            let (u0, u1) = (&u[i * m..(i + 1) * m], &u[(i + 1) * m..(i + 2) * m]);
            let mut nx = bias;
            for c in 0..m {
                let (a, b) = (u0[c], u1[c]);
                let g0 = arr(&self.g0[c * S..]);
                let g1 = arr(&self.g1[c * S..]);
                for k in 0..S {
                    nx[k] += g0[k] * a + g1[k] * b;
                }
            }
            for k in (0..S).step_by(2) {
                nx[k] += diag[k] * x[k] + off[k] * x[k + 1];
                nx[k + 1] += diag[k + 1] * x[k + 1] + off[k + 1] * x[k];
            }
            x = nx;
            count += 1;
            if count == every {
                count = 0;
                zs[col * S..(col + 1) * S].copy_from_slice(&x);
                col += 1;
            }
        }
        z.copy_from_slice(&x);
    }

    fn run_any(&self, z: &mut [f64], u: &[f64], steps: usize, every: usize, zs: &mut [f64]) {
        let (sp, m) = (self.sp, self.m);
        let mut next = vec![0.0; sp];
        for i in 0..steps {
            let (u0, u1) = (&u[i * m..(i + 1) * m], &u[(i + 1) * m..(i + 2) * m]);
            next.copy_from_slice(&self.bias);
            for c in 0..m {
                let (a, b) = (u0[c], u1[c]);
                let (g0, g1) = (
                    &self.g0[c * sp..(c + 1) * sp],
                    &self.g1[c * sp..(c + 1) * sp],
                );
                for ((n, x), y) in next.iter_mut().zip(g0).zip(g1) {
                    *n += x * a + y * b;
                }
            }
            let pairs = next
                .chunks_exact_mut(2)
                .zip(z.chunks_exact(2))
                .zip(self.diag.chunks_exact(2).zip(self.off.chunks_exact(2)));
            for ((n, zz), (d, o)) in pairs {
                n[0] += d[0] * zz[0] + o[0] * zz[1];
                n[1] += d[1] * zz[1] + o[1] * zz[0];
            }
            z.copy_from_slice(&next);
            if (i + 1) % every == 0 {
                let col = (i + 1) / every - 1;
                zs[col * sp..(col + 1) * sp].copy_from_slice(z);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::model::presets;
    use crate::time::inputs::Inputs;
    use crate::time::integrators::Exact;
    use crate::time::system::System;

    /// Every linear preset has a well-conditioned real modal basis, so the exact method takes
    /// the block-diagonal path on all of them (the equality of the two paths is tested in
    /// `tests/time_domain.rs`).
    #[test]
    fn every_linear_preset_has_a_modal_form() {
        for name in presets::names() {
            let m = presets::load(name).unwrap().unwrap();
            if m.is_nonlinear() {
                continue;
            }
            let inputs = Inputs::chirp_road(0.01, 0.5, 10.0, 10.0, 20.0, 0.8);
            let sys = System::new(&m, &inputs).unwrap();
            let e = Exact::new(&sys, 1e-3, &[]).unwrap();
            assert!(e.modal_form().is_some(), "{name}: no modal form");
        }
    }
}
