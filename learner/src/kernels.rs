//! Inner loops over one 448-wide row of the actor's matrices, compiled three times: for
//! the baseline target (SSE2 on x86-64) and, selected at run time by CPU feature
//! detection, for AVX2 and for AVX-512F (no `-C target-cpu=native` needed).
//!
//! Every loop is element-wise (no reductions across j, no fused multiply-add: Rust never
//! contracts `a * b + c`), so all versions give bit-identical results; the wider ones
//! only process more elements per instruction. The host's floating-point environment
//! (rounding mode, FTZ/DAZ) is never touched.

use crate::maps::STRIDE;
use crate::traces::actor_rule;
use std::sync::atomic::{AtomicBool, Ordering};

static SIMD_DISABLED: AtomicBool = AtomicBool::new(false);

static AVX512_DISABLED: AtomicBool = AtomicBool::new(false);

/// Disable (or re-enable) the AVX2 and AVX-512 versions process-wide; for tests and
/// benchmarks that check that all versions agree bit for bit.
pub fn set_simd_enabled(enabled: bool) {
    SIMD_DISABLED.store(!enabled, Ordering::Relaxed);
}

/// Disable (or re-enable) only the AVX-512 versions (AVX2 is then used if available).
pub fn set_avx512_enabled(enabled: bool) {
    AVX512_DISABLED.store(!enabled, Ordering::Relaxed);
}

/// Which version of the kernels runs: "avx512f", "avx2" or "baseline".
pub fn simd_level() -> &'static str {
    if avx512_in_use() {
        "avx512f"
    } else if simd_in_use() {
        "avx2"
    } else {
        "baseline"
    }
}

/// Whether the AVX2 versions may be used.
#[inline]
pub fn simd_in_use() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        !SIMD_DISABLED.load(Ordering::Relaxed) && std::arch::is_x86_feature_detected!("avx2")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// Whether the AVX-512F versions are used.
#[inline]
pub fn avx512_in_use() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        simd_in_use() && !AVX512_DISABLED.load(Ordering::Relaxed) && std::arch::is_x86_feature_detected!("avx512f")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

macro_rules! kernel {
    ($(#[$m:meta])* pub fn $name:ident($($arg:ident : $ty:ty),* $(,)?) $body:block) => {
        $(#[$m])*
        #[inline]
        pub fn $name($($arg: $ty),*) {
            #[inline(always)]
            fn body($($arg: $ty),*) $body
            #[cfg(target_arch = "x86_64")]
            {
                #[target_feature(enable = "avx2")]
                unsafe fn avx2($($arg: $ty),*) {
                    body($($arg),*)
                }
                #[target_feature(enable = "avx512f,avx2")]
                unsafe fn avx512($($arg: $ty),*) {
                    body($($arg),*)
                }
                if avx512_in_use() {
                    // SAFETY: the CPU supports AVX-512F and AVX2 (checked at run time).
                    return unsafe { avx512($($arg),*) };
                }
                if simd_in_use() {
                    // SAFETY: the CPU supports AVX2 (checked at run time just above).
                    return unsafe { avx2($($arg),*) };
                }
            }
            body($($arg),*)
        }
    };
}

#[inline(always)]
fn row(s: &[f32]) -> &[f32; STRIDE] {
    s.try_into().expect("row of STRIDE")
}
#[inline(always)]
fn row_mut(s: &mut [f32]) -> &mut [f32; STRIDE] {
    s.try_into().expect("row of STRIDE")
}

kernel! {
    /// y += x_i * w (the input sum of one row).
    pub fn accumulate(w: &[f32], xi: f32, y: &mut [f32]) {
        let (w, y) = (row(w), row_mut(y));
        for j in 0..STRIDE {
            y[j] += xi * w[j];
        }
    }
}

kernel! {
    /// w += coef * e; then y += x_i * w (weight update of eq. 6, then the input sum).
    pub fn update_accumulate(w: &mut [f32], e: &[f32], coef: f32, xi: f32, y: &mut [f32]) {
        let (w, e, y) = (row_mut(w), row(e), row_mut(y));
        for j in 0..STRIDE {
            let wj = w[j] + coef * e[j];
            w[j] = wj;
            y[j] += xi * wj;
        }
    }
}

kernel! {
    /// w += coef * e.
    pub fn update(w: &mut [f32], e: &[f32], coef: f32) {
        let (w, e) = (row_mut(w), row(e));
        for j in 0..STRIDE {
            w[j] += coef * e[j];
        }
    }
}

kernel! {
    /// e = actor_rule(e, decay, c_j * x_i): the trace update of eq. 6 for one input row.
    pub fn trace(e: &mut [f32], c: &[f32], xi: f32, decay: f32) {
        let (e, c) = (row_mut(e), row(c));
        for j in 0..STRIDE {
            e[j] = actor_rule(e[j], decay, c[j] * xi);
        }
    }
}

kernel! {
    /// e = actor_rule(e, decay, 0) scaled: pure decay by `decay`, flushed (an idle row).
    pub fn decay(e: &mut [f32], decay: f32) {
        let e = row_mut(e);
        for j in 0..STRIDE {
            e[j] = actor_rule(e[j], decay, 0.0);
        }
    }
}

/// Elements of a row processed together by [`replay`] (a multiple of every vector width).
const CHUNK: usize = 16;

kernel! {
    /// The k-step replay of an idle row in one pass: for each coefficient c in order,
    /// w += c * e (skipped when c is 0, as [`update`] is not called then), then
    /// e = actor_rule(e, decay, 0). The same per-element operations in the same order as
    /// calling [`update`] and [`decay`] k times, so bit-identical, but each chunk of the
    /// row is loaded and stored once instead of 2k times.
    pub fn replay(w: &mut [f32], e: &mut [f32], coefs: &[f32], decay: f32) {
        let (w, e) = (row_mut(w), row_mut(e));
        for (wc, ec) in w.chunks_exact_mut(CHUNK).zip(e.chunks_exact_mut(CHUNK)) {
            let mut wl = [0f32; CHUNK];
            let mut el = [0f32; CHUNK];
            wl.copy_from_slice(wc);
            el.copy_from_slice(ec);
            for &c in coefs {
                if c != 0.0 {
                    for l in 0..CHUNK {
                        wl[l] += c * el[l];
                    }
                }
                for l in 0..CHUNK {
                    el[l] = actor_rule(el[l], decay, 0.0);
                }
            }
            wc.copy_from_slice(&wl);
            ec.copy_from_slice(&el);
        }
    }
}

kernel! {
    /// The dense pass for one row with a deferred trace update: e = actor_rule(e, decay,
    /// pc_j * px_i) (the previous step's eq. 6), w += coef * e (this step's update, if
    /// `learn`), y += x_i * w.
    pub fn dense_fused(w: &mut [f32], e: &mut [f32], pc: &[f32], pxi: f32, coef: f32, learn: bool, xi: f32, decay: f32, y: &mut [f32]) {
        let (w, e, pc, y) = (row_mut(w), row_mut(e), row(pc), row_mut(y));
        if learn {
            for j in 0..STRIDE {
                let ej = actor_rule(e[j], decay, pc[j] * pxi);
                e[j] = ej;
                let wj = w[j] + coef * ej;
                w[j] = wj;
                y[j] += xi * wj;
            }
        } else {
            for j in 0..STRIDE {
                e[j] = actor_rule(e[j], decay, pc[j] * pxi);
                y[j] += xi * w[j];
            }
        }
    }
}

/// tanh in f32 by the odd 13/6 rational minimax approximation used by Eigen, XLA and
/// ONNX Runtime (|error| below a few f32 ulp; exactly +-1 rounding beyond |x| = 7.9053).
/// Pure f32 arithmetic, so it gives the same bits on every platform and vectorises.
#[inline(always)]
pub fn tanh_f32(x: f32) -> f32 {
    const CLAMP: f32 = 7.905_311_107_635_498;
    let xc = x.clamp(-CLAMP, CLAMP);
    let x2 = xc * xc;
    let mut p = x2 * -2.760_768_477_423_55e-16 + 2.000_187_904_824_77e-13;
    p = x2 * p + -8.604_671_522_137_35e-11;
    p = x2 * p + 5.122_297_090_371_14e-8;
    p = x2 * p + 1.485_722_357_179_79e-5;
    p = x2 * p + 6.372_619_288_754_36e-4;
    p = x2 * p + 4.893_524_558_917_86e-3;
    p *= xc;
    let mut q = x2 * 1.198_258_394_667_02e-6 + 1.185_347_056_866_54e-4;
    q = x2 * q + 2.268_434_632_439_00e-3;
    q = x2 * q + 4.893_525_185_543_85e-3;
    let r = p / q;
    if x.abs() < 0.0004 {
        x
    } else {
        r
    }
}

kernel! {
    /// a_j = max(0, tanh(y_j)) over one STRIDE-wide vector.
    pub fn positive_tanh(y: &[f32], a: &mut [f32]) {
        let (y, a) = (row(y), row_mut(a));
        for j in 0..STRIDE {
            let v = y[j];
            a[j] = if v > 0.0 { tanh_f32(v) } else { 0.0 };
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// [`replay`] is [`update`] (when c != 0) then [`decay`], k times, bit for bit: over
    /// rows with signed zeros, values near the flush threshold and ordinary values, and
    /// coefficient lists with zeros, of every length 0..=33, in every kernel version.
    #[test]
    fn replay_equals_update_then_decay() {
        let mut seed = 0x2545_f491_4f6c_dd1du64;
        let mut next = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            seed
        };
        let special = [0.0f32, -0.0, 1e-20, -1.07e-20, 2e-20, 1.0, -1.0, 0.5];
        for simd in [true, false] {
            set_simd_enabled(simd);
            for k in 0..=33usize {
                let mut w = [0f32; STRIDE];
                let mut e = [0f32; STRIDE];
                for j in 0..STRIDE {
                    let r = next();
                    w[j] = if r % 5 == 0 {
                        special[(r >> 8) as usize % 8]
                    } else {
                        ((r >> 11) as f32 / (1u64 << 53) as f32) * 2.0 - 1.0
                    };
                    let r = next();
                    let mag = 10f32.powf(-(((r >> 40) % 22) as f32));
                    e[j] = if r % 7 == 0 {
                        special[(r >> 8) as usize % 8]
                    } else {
                        mag * if r % 2 == 0 { 1.0 } else { -1.0 }
                    };
                }
                let coefs: Vec<f32> = (0..k)
                    .map(|_| {
                        let r = next();
                        if r % 3 == 0 {
                            0.0
                        } else {
                            ((r >> 20) % 2000) as f32 * 1e-4 - 0.1
                        }
                    })
                    .collect();
                let (mut w1, mut e1) = (w, e);
                for &c in &coefs {
                    if c != 0.0 {
                        update(&mut w1, &e1, c);
                    }
                    decay(&mut e1, 0.9306);
                }
                let (mut w2, mut e2) = (w, e);
                replay(&mut w2, &mut e2, &coefs, 0.9306);
                for j in 0..STRIDE {
                    assert_eq!(w1[j].to_bits(), w2[j].to_bits(), "w[{j}] k {k} simd {simd}");
                    assert_eq!(e1[j].to_bits(), e2[j].to_bits(), "e[{j}] k {k} simd {simd}");
                }
            }
        }
        set_simd_enabled(true);
    }

    #[test]
    fn tanh_approximation_is_accurate() {
        let mut worst = 0.0f64;
        for k in 0..200_000 {
            let x = k as f32 * 1e-4; // 0 .. 20
            let exact = (x as f64).tanh();
            let err = (tanh_f32(x) as f64 - exact).abs() / exact.max(1e-30);
            worst = worst.max(if x == 0.0 { 0.0 } else { err });
            assert_eq!(tanh_f32(-x), -tanh_f32(x));
        }
        assert!(worst < 1e-6, "worst relative error {worst}");
        assert_eq!(tanh_f32(0.0), 0.0);
        assert!(tanh_f32(30.0) <= 1.0 && tanh_f32(30.0) > 0.99999);
    }

    #[test]
    fn tanh_of_small_arguments_is_correctly_rounded() {
        // Below |x| = 0.0004 tanh(x) = x - x^3/3 rounds to x in f32 (x^2/3 < 2^-24); the
        // rational form is an ulp off there, hence the branch. From 0.0004 on the rational
        // form is used, within its error bound.
        let mut x = 1e-30f32;
        while x < 0.0004 {
            for v in [x, -x] {
                assert_eq!(tanh_f32(v), (v as f64).tanh() as f32, "tanh({v:e})");
            }
            x *= 1.37;
        }
        for v in [0.0004f32, 0.00040001, 0.0005] {
            let exact = (v as f64).tanh();
            assert!((tanh_f32(v) as f64 - exact).abs() < 1e-6 * exact, "tanh({v:e})");
            assert!(tanh_f32(v) < v);
        }
    }
}
