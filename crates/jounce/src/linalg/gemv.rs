//! `y = bias + W·z` with `W` column-major: the dense kernel of the exact time step, with an
//! AVX2/FMA variant chosen at run time ([`super::simd::has_avx2_fma`]).

/// `y = W·z` with `W` column-major (`y.len()` rows): a sum of column axpys, which vectorises
/// (a row-wise dot product would not: Rust keeps floating-point sums in order). Uses AVX2+FMA
/// when the CPU has them (checked once, at run time), plain SSE2 otherwise.
pub(crate) fn gemv_columns(w: &[f64], z: &[f64], bias: &[f64], y: &mut [f64]) {
    #[cfg(target_arch = "x86_64")]
    {
        if crate::linalg::simd::has_avx2_fma() {
            // SAFETY: the CPU supports AVX2 and FMA (checked above).
            unsafe { gemv_columns_fma(w, z, bias, y) };
            return;
        }
    }
    if gemv_sized(w, z, bias, y, false) {
        return;
    }
    let s = y.len();
    y.copy_from_slice(bias);
    for (j, zj) in z.iter().enumerate() {
        let col = &w[j * s..(j + 1) * s];
        for (yi, ci) in y.iter_mut().zip(col) {
            *yi += ci * zj;
        }
    }
}

/// The kernel for a state of compile-time size `S`: accumulators stay in registers.
#[inline(always)]
fn gemv_fixed<const S: usize>(w: &[f64], z: &[f64], bias: &[f64], y: &mut [f64], fma: bool) {
    let mut a = [0.0f64; S];
    let mut b = [0.0f64; S];
    a.copy_from_slice(&bias[..S]);
    let cols = w.chunks_exact(S);
    let mut it = cols.zip(z.iter());
    while let Some((c0, z0)) = it.next() {
        for (ai, x) in a.iter_mut().zip(c0) {
            *ai = if fma {
                x.mul_add(*z0, *ai)
            } else {
                *ai + x * z0
            };
        }
        let Some((c1, z1)) = it.next() else { break };
        for (bi, x) in b.iter_mut().zip(c1) {
            *bi = if fma {
                x.mul_add(*z1, *bi)
            } else {
                *bi + x * z1
            };
        }
    }
    for ((yi, ai), bi) in y.iter_mut().zip(a.iter()).zip(b.iter()) {
        *yi = ai + bi;
    }
}

macro_rules! dispatch_sizes {
    ($s:expr, $w:expr, $z:expr, $bias:expr, $y:expr, $fma:expr; $($n:literal)*) => {
        match $s {
            $($n => { gemv_fixed::<$n>($w, $z, $bias, $y, $fma); true })*
            _ => false,
        }
    };
}

#[inline(always)]
fn gemv_sized(w: &[f64], z: &[f64], bias: &[f64], y: &mut [f64], fma: bool) -> bool {
    dispatch_sizes!(y.len(), w, z, bias, y, fma; 2 4 6 8 10 12 14 16 18 20 22 24 26 28 30 32)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn gemv_columns_fma(w: &[f64], z: &[f64], bias: &[f64], y: &mut [f64]) {
    if gemv_sized(w, z, bias, y, true) {
        return;
    }
    let s = y.len();
    y.copy_from_slice(bias);
    for (j, zj) in z.iter().enumerate() {
        for (yi, ci) in y.iter_mut().zip(&w[j * s..(j + 1) * s]) {
            *yi = ci.mul_add(*zj, *yi);
        }
    }
}
