//! The one run-time check of the instruction set the grid loops are compiled for.
//!
//! The grid loops ([`super::fused`] and the per-form loop of [`super::simulator`]) use
//! fused multiply-adds (`f64::mul_add`). On a CPU with AVX2 and FMA they run a copy
//! compiled for those (vector lanes, one instruction per fused multiply-add); elsewhere
//! the baseline copy, where a fused multiply-add is a call to the C library's exactly
//! rounded `fma`. Both give the same numbers bit for bit, only the speed differs.

/// Whether the CPU has AVX2 and FMA (the standard library caches the answer).
#[cfg(target_arch = "x86_64")]
#[inline]
pub(crate) fn has_avx2_fma() -> bool {
    std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
}

/// Whether the CPU has the AVX-512 subsets the 8-lane loop uses (F, DQ, VL), AVX2 and
/// FMA. `MFDE_FMU_NO_AVX512` set (to anything) in the environment turns the 8-lane loop
/// off, for comparisons.
#[cfg(target_arch = "x86_64")]
pub(crate) fn has_avx512() -> bool {
    use std::sync::OnceLock;
    static AVAILABLE: OnceLock<bool> = OnceLock::new();
    *AVAILABLE.get_or_init(|| {
        std::env::var_os("MFDE_FMU_NO_AVX512").is_none()
            && std::arch::is_x86_feature_detected!("avx512f")
            && std::arch::is_x86_feature_detected!("avx512dq")
            && std::arch::is_x86_feature_detected!("avx512vl")
            && has_avx2_fma()
    })
}
