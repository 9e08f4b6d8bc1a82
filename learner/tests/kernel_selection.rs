//! The run-time choice of the kernels' version: the switches that tests and benchmarks use
//! to compare the versions really switch (otherwise "SIMD and baseline agree bit for bit"
//! would compare a version with itself). One test, in its own process: the switches are
//! process-wide.

use reach_learner::kernels::{avx512_in_use, set_avx512_enabled, set_simd_enabled, simd_in_use, simd_level};

#[test]
fn the_switches_select_the_version_the_cpu_allows() {
    #[cfg(target_arch = "x86_64")]
    let (avx2, avx512) = (std::arch::is_x86_feature_detected!("avx2"), std::arch::is_x86_feature_detected!("avx512f"));
    #[cfg(not(target_arch = "x86_64"))]
    let (avx2, avx512) = (false, false);
    let best = if avx2 && avx512 {
        "avx512f"
    } else if avx2 {
        "avx2"
    } else {
        "baseline"
    };

    // By default the best the CPU has.
    assert_eq!((simd_in_use(), avx512_in_use(), simd_level()), (avx2, avx2 && avx512, best));

    // All SIMD off: the baseline, whatever the AVX-512 switch says.
    set_simd_enabled(false);
    assert_eq!((simd_in_use(), avx512_in_use(), simd_level()), (false, false, "baseline"));
    set_avx512_enabled(true);
    assert_eq!(simd_level(), "baseline");

    // SIMD on, AVX-512 off: AVX2 if the CPU has it.
    set_simd_enabled(true);
    set_avx512_enabled(false);
    let no512 = if avx2 { "avx2" } else { "baseline" };
    assert_eq!((simd_in_use(), avx512_in_use(), simd_level()), (avx2, false, no512));

    // Both back on: the best again.
    set_avx512_enabled(true);
    assert_eq!((simd_in_use(), avx512_in_use(), simd_level()), (avx2, avx2 && avx512, best));
}
