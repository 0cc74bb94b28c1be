//! CPU-feature dispatch, in one place. The hand-vectorised kernels (the fused frequency-response
//! sum in `frequency/fused.rs`, the exact time step and the modal step in `time/`, the channel
//! statistics) are compiled with `#[target_feature(enable = "avx2,fma")]` and called only when
//! [`has_avx2_fma`] is true; every other build and CPU runs the portable loops, with the same
//! results to rounding. No other module calls `is_x86_feature_detected!`.

/// Does the CPU have AVX2 and FMA (checked once)? The hand-vectorised kernels (the fused
/// frequency-response sum, the exact time step, the channel statistics) are chosen by it.
pub(crate) fn has_avx2_fma() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        use std::sync::OnceLock;
        static FMA: OnceLock<bool> = OnceLock::new();
        *FMA.get_or_init(|| {
            std::arch::is_x86_feature_detected!("avx2")
                && std::arch::is_x86_feature_detected!("fma")
        })
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}
