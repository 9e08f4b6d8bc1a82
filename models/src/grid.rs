//! The protocol's grid of evaluation postures over the joint ranges.

use crate::{ELBOW_MAX, ELBOW_MIN, SHOULDER_MAX, SHOULDER_MIN};

/// The 64 evaluation postures of docs/design.md: 8 x 8 cell centres over the joint ranges,
/// shoulder-major (`(shoulder, elbow)` in rad).
pub fn evaluation_postures() -> Vec<(f64, f64)> {
    let mut v = Vec::with_capacity(64);
    for i in 0..8 {
        let s = SHOULDER_MIN + (i as f64 + 0.5) * (SHOULDER_MAX - SHOULDER_MIN) / 8.0;
        for j in 0..8 {
            let e = ELBOW_MIN + (j as f64 + 0.5) * (ELBOW_MAX - ELBOW_MIN) / 8.0;
            v.push((s, e));
        }
    }
    v
}
