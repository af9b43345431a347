//! Which instruction set this process computes with: whether the CPU has AVX-512F, whether
//! `POLEBENCH_NO_AVX512` hides it (see [`super::kernels`]' module docs), decided once per
//! process, and the name of the instruction set as far as it changes rounding.

/// The environment variable that hides AVX-512 from this process (see [`super::kernels`]' module docs).
pub const NO_AVX512_VAR: &str = "POLEBENCH_NO_AVX512";

/// Whether the CPU has AVX-512F, whatever [`NO_AVX512_VAR`] says (tests use it to exercise the
/// AVX-512 kernels directly next to the dispatched path).
pub fn avx512_detected() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx512f")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// Whether [`NO_AVX512_VAR`] asks to run without AVX-512: set to anything but empty or `0`.
fn avx512_disabled_by_env() -> bool {
    std::env::var_os(NO_AVX512_VAR).is_some_and(|v| !v.is_empty() && v != "0")
}

/// Whether the AVX-512 code paths are used: the CPU has AVX-512F and [`NO_AVX512_VAR`] is not
/// set. Decided once per process, so one run never mixes instruction sets.
pub fn avx512_available() -> bool {
    static USE: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    *USE.get_or_init(|| avx512_detected() && !avx512_disabled_by_env())
}

/// The instruction set the default f32 arithmetic runs on, as far as it changes rounding:
/// `"avx512f"` (this module's kernels), else the kernel `matrixmultiply` picks for this CPU —
/// `"avx2+fma"`, `"avx"` or `"sse2"` on x86-64 — or the target architecture elsewhere. Results
/// are bit-for-bit reproducible between machines with the same answer.
pub fn isa() -> &'static str {
    if avx512_available() {
        return "avx512f";
    }
    #[cfg(target_arch = "x86_64")]
    {
        // matrixmultiply's own order of preference for sgemm (sgemm_kernel.rs, `detect`).
        if is_x86_feature_detected!("fma") && is_x86_feature_detected!("avx2") {
            "avx2+fma"
        } else if is_x86_feature_detected!("avx") {
            "avx"
        } else {
            "sse2"
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        std::env::consts::ARCH
    }
}
