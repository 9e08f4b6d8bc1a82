//! Element-wise eligibility-trace rules of eqs. 5 and 6, and the flush thresholds that keep
//! every f32 value out of the subnormal range.
//!
//! Eq. 5 (critic, replacing traces): e_t = max(gamma lambda e_{t-1}, x_t).
//!
//! Eq. 6 (actor): e_d = gamma lambda e_{t-1}; the new eligibility is
//! e_ps = (aEP_j - a_j) x_i if s_t >= 0 and e_ns = aEP_j a_j x_i if s_t < 0, and
//! e_t = e_d if |e_d| >= |new|, else new. The learner folds the case choice into one
//! coefficient per output unit, c_j = aEP_j - a_j (s_t >= 0) or aEP_j a_j (s_t < 0), so
//! new = c_j x_i and the four cases become one select.
//!
//! Subnormals: idle f32 traces decay geometrically and would reach the subnormal range,
//! where x86 arithmetic is 10-100x slower. Instead of setting FTZ/DAZ (that would change
//! the floating-point environment of the host process of an FMU), values are flushed
//! explicitly, identically in the dense and the sparse implementation:
//! - an actor trace below [`TRACE_FLUSH`] (1e-20) in magnitude becomes 0;
//! - an update coefficient eta s (f32) below [`COEF_FLUSH`] (1e-17) becomes 0, so
//!   coefficient x trace >= 1e-37 stays normal (a change below 1e-17 per step is far below
//!   the f32 resolution of any weight that matters);
//! - a new-eligibility coefficient c_j below [`C_FLUSH`] (1e-9) becomes 0, and inputs
//!   are at least 1e-9 or exactly 0 ([`crate::maps::X_FLOOR`]), so c_j x_i >= 1e-18 stays normal.
//!
//! With these, every product and every decayed trace is either exactly 0 or >= ~1e-37.
//! The critic is f64 and flushes its traces below [`CRITIC_FLUSH`].

/// Actor traces below this magnitude are set to 0.
pub const TRACE_FLUSH: f32 = 1e-20;
/// Actor weight-update coefficients eta * s below this magnitude are set to 0.
pub const COEF_FLUSH: f32 = 1e-17;
/// New-eligibility coefficients c_j below this magnitude are set to 0.
pub const C_FLUSH: f32 = 1e-9;
/// Critic traces below this value are set to 0 (f64; far above the subnormal range).
pub const CRITIC_FLUSH: f64 = 1e-200;

/// The actor's weight-update coefficient eta * s_t as f32, flushed.
#[inline]
pub fn coef32(c: f64) -> f32 {
    if c.abs() < COEF_FLUSH as f64 {
        0.0
    } else {
        c as f32
    }
}

/// The new-eligibility coefficient of eq. 6 for one output unit, as f32, flushed.
#[inline]
pub fn new_coef(s: f64, a_ep: f64, a: f64) -> f32 {
    let c = if s >= 0.0 { a_ep - a } else { a_ep * a };
    let c32 = c as f32;
    if c32.abs() < C_FLUSH {
        0.0
    } else {
        c32
    }
}

/// The smallest non-zero magnitude of a new eligibility c_j x_i: |c_j| >= [`C_FLUSH`] and
/// x_i >= [`crate::maps::X_FLOOR`] (1e-9 each), less f32 rounding. It exceeds
/// [`TRACE_FLUSH`] by a factor of about 100, which [`actor_rule`] relies on.
pub const NEW_MIN: f32 = 0.99e-18;

/// Eq. 6 for one trace: keep the decayed trace if |e_d| >= |new|, else take `new`; flush.
/// With `new` = +-0 (input 0) this is pure decay, since |e_d| >= 0 always holds.
///
/// `new` is +0 or at least [`NEW_MIN`] in magnitude (the learner's c_j are flushed to +0
/// or at least C_FLUSH, never -0, and its x_i are 0 or at least X_FLOOR). Then "select,
/// then flush the selection" equals one select: e_d if |e_d| >= max(|new|, TRACE_FLUSH),
/// else `new`. (If |e_d| >= |new| but |e_d| < TRACE_FLUSH, then
/// |new| < TRACE_FLUSH < NEW_MIN, so `new` is 0, the flushed value; a selected non-zero
/// `new` is never flushed.) Seven vector instructions per 16 traces instead of nine in the
/// kernels, which are bound by arithmetic; `tests::one_select_equals_select_then_flush`
/// checks the identity over every case, bit for bit.
#[inline(always)]
pub fn actor_rule(e_prev: f32, decay: f32, new: f32) -> f32 {
    let ed = decay * e_prev;
    if ed.abs() >= new.abs().max(TRACE_FLUSH) {
        ed
    } else {
        new
    }
}

/// Eq. 5 for one critic trace: max(decay * e, x), flushed.
#[inline(always)]
pub fn critic_rule(e_prev: f64, decay: f64, x: f64) -> f64 {
    let ed = decay * e_prev;
    let e = if ed >= x { ed } else { x };
    if e < CRITIC_FLUSH {
        0.0
    } else {
        e
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eq5_replacing_trace() {
        let d = 0.99 * 0.94; // 0.9306
                             // decayed 0.9306 * 0.5 = 0.4653 < x = 0.6 -> replaced by x
        assert_eq!(critic_rule(0.5, d, 0.6), 0.6);
        // decayed 0.9306 * 0.8 = 0.74448 > x = 0.6 -> kept
        assert!((critic_rule(0.8, d, 0.6) - 0.74448).abs() < 1e-15);
        // no input: pure decay; tiny values flushed
        assert!((critic_rule(0.8, d, 0.0) - 0.74448).abs() < 1e-15);
        assert_eq!(critic_rule(1e-201, d, 0.0), 0.0);
    }

    #[test]
    fn eq6_four_cases() {
        let d = 0.9306f32;
        // x = 0.5, aEP = 0.8, a = 0.3; e_prev = 0.4 -> e_d = 0.37224
        // s >= 0: e_ps = (0.8 - 0.3) * 0.5 = 0.25; |e_d| >= |e_ps| -> e_d       (case 1)
        let c = new_coef(0.1, 0.8, 0.3);
        assert!((c - 0.5).abs() < 1e-7);
        assert!((actor_rule(0.4, d, c * 0.5) - 0.37224).abs() < 1e-6);
        // s >= 0 with e_prev = 0.2 -> e_d = 0.18612 < 0.25 -> e_ps            (case 2)
        assert!((actor_rule(0.2, d, c * 0.5) - 0.25).abs() < 1e-7);
        // s < 0: e_ns = 0.8 * 0.3 * 0.5 = 0.12; e_prev = -0.2 -> |e_d| = 0.18612 >= 0.12 -> e_d (case 3)
        let c = new_coef(-0.1, 0.8, 0.3);
        assert!((c - 0.24).abs() < 1e-7);
        assert!((actor_rule(-0.2, d, c * 0.5) + 0.18612).abs() < 1e-6);
        // s < 0 with e_prev = 0.1 -> e_d = 0.09306 < 0.12 -> e_ns             (case 4)
        assert!((actor_rule(0.1, d, c * 0.5) - 0.12).abs() < 1e-7);
        // magnitudes, not signed values, are compared: e_ps = (0.1-0.9)*1 = -0.8 beats e_d = 0.465
        let c = new_coef(0.0, 0.1, 0.9);
        assert!((actor_rule(0.5, d, c) + 0.8).abs() < 1e-7);
        // s = 0 counts as s >= 0
        assert!((new_coef(0.0, 0.8, 0.3) - 0.5).abs() < 1e-7);
    }

    /// The rule as eq. 6 states it, select then flush, for the identity test.
    fn select_then_flush(e_prev: f32, decay: f32, new: f32) -> f32 {
        let ed = decay * e_prev;
        let e = if ed.abs() >= new.abs() { ed } else { new };
        if e.abs() < TRACE_FLUSH {
            0.0
        } else {
            e
        }
    }

    #[test]
    fn one_select_equals_select_then_flush() {
        // Traces of every magnitude class (around the flush threshold, subnormal-free
        // normals, ties with `new`), both signs and signed zeros; `new` +0, the smallest
        // allowed magnitude and ordinary values.
        let mut es: Vec<f32> =
            vec![0.0, -0.0, 1.0, -1.0, 0.5, 1e-19, 1.07e-20, 1e-20, 9.9e-21, 5e-21, 1e-30, 1e-18, 2e-18];
        for k in 0..2000 {
            let x = 10f32.powf(-(k as f32) * 0.02) * if k % 2 == 0 { 1.0 } else { -1.0 };
            es.push(x);
        }
        // (-0 is no possible `new`: it would come out as -0 where eq. 6 says +0.)
        let mut news: Vec<f32> = vec![0.0, NEW_MIN, -NEW_MIN, 1e-18, 0.25, -0.8, 1.0];
        for k in 0..400 {
            news.push(10f32.powf(-(k as f32) * 0.045) * if k % 3 == 0 { -1.0 } else { 1.0 });
        }
        news.retain(|n| *n == 0.0 || n.abs() >= NEW_MIN);
        for d in [0.9306f32, 0.5, 1.0, 0.01] {
            for &e in &es {
                for &n in &news {
                    let a = actor_rule(e, d, n);
                    let b = select_then_flush(e, d, n);
                    assert_eq!(a.to_bits(), b.to_bits(), "e {e:e} d {d} new {n:e}: {a:e} vs {b:e}");
                }
                // ties: |decay e| == |new| exactly, both signs
                let ed = d * e;
                for n in [ed, -ed] {
                    if (n == 0.0 && n.is_sign_positive()) || n.abs() >= NEW_MIN {
                        assert_eq!(
                            actor_rule(e, d, n).to_bits(),
                            select_then_flush(e, d, n).to_bits(),
                            "tie e {e:e} new {n:e}"
                        );
                    }
                }
            }
        }
        // The smallest product the learner can form is above NEW_MIN.
        let smallest = C_FLUSH * crate::maps::X_FLOOR as f32;
        assert!(smallest >= NEW_MIN && NEW_MIN > 50.0 * TRACE_FLUSH, "{smallest:e}");
    }

    #[test]
    fn flushes() {
        assert_eq!(actor_rule(1e-20, 0.9306, 0.0), 0.0);
        assert_eq!(coef32(1e-18), 0.0);
        // "Below" COEF_FLUSH: the value itself is kept, the next smaller one is not, either sign.
        let at = COEF_FLUSH as f64;
        let below = f64::from_bits(at.to_bits() - 1);
        assert_eq!((coef32(at), coef32(-at)), (COEF_FLUSH, -COEF_FLUSH));
        assert_eq!((coef32(below), coef32(-below)), (0.0, 0.0));
        assert_eq!(coef32(0.25), 0.25);
        // The same for the new eligibility (|c| below C_FLUSH) and the critic's traces.
        let c = C_FLUSH as f64;
        assert_eq!(new_coef(1.0, c, 0.0), C_FLUSH);
        assert_eq!(new_coef(1.0, 0.0, c), -C_FLUSH);
        assert_eq!(new_coef(1.0, f64::from(f32::from_bits(C_FLUSH.to_bits() - 1)), 0.0), 0.0);
        assert_eq!(critic_rule(0.0, 0.9, CRITIC_FLUSH), CRITIC_FLUSH);
        assert_eq!(critic_rule(0.0, 0.9, f64::from_bits(CRITIC_FLUSH.to_bits() - 1)), 0.0);
        assert_eq!(new_coef(1.0, 0.3, 0.3 + 1e-12), 0.0);
    }
}
