//! The actor's output map: activations, the pseudo-activation of eq. 6, and the per-unit
//! coefficient that carries eq. 6's case choice.
//!
//! a_j = max(0, tanh(y_j)), y_j = sum_i w_ji x_i (the sum is accumulated in f32 in
//! increasing i; tanh by a portable f32 rational approximation, relative error < 1e-6). The pseudo-activation of unit j for the issued EP is
//! aEP_j = exp(-|EP_n - p_j|^2 / 2) in grid units, computed separably like the encoding.

use crate::maps::{profile, SIDE, STRIDE, UNITS};
use crate::traces::new_coef;

/// a_j = max(0, tanh(y_j)) for the 441 output units (`y`, `scratch`: STRIDE values).
/// tanh is [`crate::kernels::tanh_f32`], a portable f32 approximation (relative error < 1e-6).
#[inline]
pub fn activations(y: &[f32], scratch: &mut [f32], a: &mut [f64]) {
    crate::kernels::positive_tanh(y, scratch);
    for (a, &v) in a[..UNITS].iter_mut().zip(&scratch[..UNITS]) {
        *a = v as f64;
    }
}

/// The population code of a grid point (used for the pseudo-activation and for the
/// clamped output map): `out[j] = exp(-|p - p_j|^2 / 2)`, no cutoff.
#[inline]
pub fn gaussian_code(p: [f64; 2], out: &mut [f64]) {
    let p1 = profile(p[0], 0.0);
    let p2 = profile(p[1], 0.0);
    for k1 in 0..SIDE {
        for k2 in 0..SIDE {
            out[k1 * SIDE + k2] = p1[k1] * p2[k2];
        }
    }
}

/// The per-unit coefficients c_j of eq. 6 (`c` has STRIDE entries; padding is 0):
/// c_j = aEP_j - a_j if s >= 0, else aEP_j a_j (f32, flushed).
#[inline]
pub fn coefficients(s: f64, a_ep: &[f64], a: &[f64], c: &mut [f32]) {
    for j in 0..UNITS {
        c[j] = new_coef(s, a_ep[j], a[j]);
    }
    c[UNITS..STRIDE].fill(0.0);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn activation_is_positive_part_of_tanh() {
        let mut y = vec![0.0f32; STRIDE];
        y[0] = 0.5;
        y[1] = -0.5;
        y[2] = 3.0;
        let mut a = vec![9.0; UNITS];
        let mut scratch = vec![0.0f32; STRIDE];
        activations(&y, &mut scratch, &mut a);
        assert!((a[0] - 0.462_117_157_260_009_8).abs() < 1e-7); // tanh(0.5)
        assert_eq!(a[1], 0.0);
        assert!((a[2] - 0.995_054_753_686_730_4).abs() < 1e-7); // tanh(3)
        assert_eq!(a[3], 0.0);
    }

    #[test]
    fn pseudo_activation_is_unit_gaussian_in_grid_units() {
        let mut g = vec![0.0; UNITS];
        gaussian_code([10.0, 11.25], &mut g);
        assert_eq!(g[10 * SIDE + 11], (-0.5f64 * 0.0625).exp());
        // unit (12, 10): d^2 = 4 + 1.5625 = 5.5625 -> exp(-2.78125) = 0.061958...
        assert!((g[12 * SIDE + 10] - (-2.78125f64).exp()).abs() < 1e-16);
    }
}
