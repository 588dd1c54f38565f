//! The one run-time check of the instruction set the grid loops are compiled for.
//!
//! The grid loops ([`super::fused`] and the per-form loop of [`super::simulator`]) use
//! fused multiply-adds (`f64::mul_add`). On a CPU with AVX-512, or AVX2 and FMA, they
//! run a copy compiled for those (vector lanes, one instruction per fused
//! multiply-add); elsewhere the baseline copy, where a fused multiply-add is a call to
//! the C library's exactly rounded `fma`. All give the same numbers bit for bit, only
//! the speed differs.

/// An instruction set the CPU has been checked to have. Only [`InstructionSet::widest`]
/// and [`InstructionSet::available`] make one, after the check, so holding one is what
/// makes calling a loop compiled for it sound.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct InstructionSet(Kind);

/// The instruction sets the loops are compiled for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Kind {
    /// The crate's compile target (SSE2 on x86-64): fused multiply-adds in software.
    Baseline,
    /// AVX2 and FMA: 4 lanes.
    #[cfg(target_arch = "x86_64")]
    Avx2Fma,
    /// AVX-512 F, DQ and VL, with AVX2 and FMA: 8 lanes.
    #[cfg(target_arch = "x86_64")]
    Avx512,
}

impl InstructionSet {
    /// The widest instruction set the CPU has.
    #[inline]
    pub fn widest() -> Self {
        #[cfg(target_arch = "x86_64")]
        {
            if has_avx512() {
                return InstructionSet(Kind::Avx512);
            }
            if has_avx2_fma() {
                return InstructionSet(Kind::Avx2Fma);
            }
        }
        InstructionSet(Kind::Baseline)
    }

    /// Every instruction set the CPU has, the baseline first (tests compare them).
    #[cfg(test)]
    pub fn available() -> Vec<Self> {
        let mut sets = vec![InstructionSet(Kind::Baseline)];
        #[cfg(target_arch = "x86_64")]
        {
            if has_avx2_fma() {
                sets.push(InstructionSet(Kind::Avx2Fma));
            }
            if has_avx512() {
                sets.push(InstructionSet(Kind::Avx512));
            }
        }
        sets
    }

    pub fn kind(self) -> Kind {
        self.0
    }
}

/// Whether the CPU has AVX2 and FMA (the standard library caches the answer).
#[cfg(target_arch = "x86_64")]
#[inline]
fn has_avx2_fma() -> bool {
    std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
}

/// Whether the CPU has the AVX-512 subsets the 8-lane loop uses (F, DQ, VL), AVX2 and
/// FMA. `MFDE_FMU_NO_AVX512` set (to anything) in the environment turns the 8-lane loop
/// off, for comparisons.
#[cfg(target_arch = "x86_64")]
fn has_avx512() -> bool {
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

/// A local that needs 32-byte alignment, see [`align_frame`].
#[repr(C, align(32))]
struct Aligned32([u8; 32]);

/// Makes the frame of the function it is inlined into 32-byte aligned, so that the
/// 256-bit registers the compiler keeps on the stack never straddle a 32-byte boundary.
/// The x86-64 ABI aligns a frame to 16 bytes only, and the loader's randomised stack
/// then decides: the AVX2 grid loop with the filter took 13.0-13.4 ns a step in one
/// half of the frame alignments and 17.4-17.8 ns in the other, and 12.9-13.2 ns in all
/// with this (a Zen 3 host, ASLR off and the stack shifted by 0, 16, 32 and 48 bytes).
#[inline(always)]
pub(crate) fn align_frame() {
    let mut local = Aligned32([0; 32]);
    std::hint::black_box(&mut local);
}
