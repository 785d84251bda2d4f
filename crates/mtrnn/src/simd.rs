//! Run-time choice of the instruction set for the engine's elementwise loops.
//!
//! The engine is compiled twice: for the baseline x86-64 (SSE2) and, inside functions with
//! `#[target_feature(enable = "avx2,fma")]`, for AVX2. Both run the same operations in the same
//! order (Rust never fuses a multiply and an add on its own, and the loops hold no reordered
//! reductions), so the results are bit-identical; only the speed differs.
//! `MTRNN_SIMD=baseline` in the environment forces the baseline (for comparisons and tests).

use std::sync::atomic::{AtomicU8, Ordering};

/// 0 = not decided yet, 1 = baseline, 2 = AVX2 + FMA.
static CHOICE: AtomicU8 = AtomicU8::new(0);

/// Whether the engine's AVX2 version runs: the CPU has AVX2 and FMA, and `MTRNN_SIMD` is not
/// `baseline`. Decided once per process.
#[inline]
pub fn avx2() -> bool {
    match CHOICE.load(Ordering::Relaxed) {
        1 => false,
        2 => true,
        _ => {
            let yes = detect();
            CHOICE.store(if yes { 2 } else { 1 }, Ordering::Relaxed);
            yes
        }
    }
}

fn detect() -> bool {
    if std::env::var("MTRNN_SIMD").is_ok_and(|v| v == "baseline") {
        return false;
    }
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// The instruction set the engine uses in this process: "avx2" or "baseline".
pub fn instruction_set() -> &'static str {
    if avx2() {
        "avx2"
    } else {
        "baseline"
    }
}
