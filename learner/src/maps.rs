//! Neural maps and their Gaussian population codes.
//!
//! A map is a 21 x 21 grid of units over a 2-D range. Unit (k1, k2) prefers the point
//! (k1, k2) in grid units; grid coordinate g = 20 (angle - min) / (max - min), so the
//! grid includes both ends of each range. Units are stored first-coordinate-major:
//! index = k1 * 21 + k2 (arm map: shoulder-major; gaze map: pan-major).
//!
//! Encoding a point p: x_k = exp(-d_k^2 / 2), d_k = |p - k| in grid units. It is
//! computed separably as exp(-(g1-k1)^2/2) * exp(-(g2-k2)^2/2) (mathematically the same
//! number; 42 exponentials instead of 441), then values below
//! max(`input_cutoff`, [`X_FLOOR`]) are set to exactly 0.

/// Units along one side of a map.
pub const SIDE: usize = 21;
/// Units in one map (21 x 21).
pub const UNITS: usize = SIDE * SIDE;
/// Actor inputs: the arm map followed by the gaze map.
pub const INPUTS: usize = 2 * UNITS;
/// Row stride of the actor's weight and trace matrices (441 outputs padded to a multiple of 16).
pub const STRIDE: usize = 448;
/// Grid intervals along one side (20).
pub const INTERVALS: f64 = (SIDE - 1) as f64;
/// Activations below this floor are always zeroed, whatever `input_cutoff` is: it keeps
/// products of activations and coefficients out of the subnormal range (see `traces`).
pub const X_FLOOR: f64 = 1e-9;

/// A 1-D range mapped onto the 21-unit grid.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Axis {
    /// Angle of grid coordinate 0, rad.
    pub min: f64,
    /// Angle of grid coordinate 20, rad.
    pub max: f64,
}

impl Axis {
    /// Grid coordinate of an angle (not clamped).
    #[inline]
    pub fn to_grid(&self, angle: f64) -> f64 {
        (angle - self.min) / (self.max - self.min) * INTERVALS
    }
    /// Angle of a grid coordinate.
    #[inline]
    pub fn from_grid(&self, g: f64) -> f64 {
        self.min + g * (self.max - self.min) / INTERVALS
    }
}

/// Gaussian tuning profile along one axis: `p[k] = exp(-(g - k)^2 / 2)`, with `p[k] = 0` where
/// it would be below `floor` (the exponential is skipped there).
#[inline]
pub fn profile(g: f64, floor: f64) -> [f64; SIDE] {
    // exp(-d^2/2) < floor  <=>  d^2 > -2 ln(floor); skip those (they would be zeroed anyway,
    // since the other factor is <= 1).
    // floor <= 0 (no cut): ln 0 = -inf, so d2_max = +inf.
    let d2_max = -2.0 * floor.max(0.0).ln();
    let mut p = [0.0; SIDE];
    for (k, pk) in p.iter_mut().enumerate() {
        let d = g - k as f64;
        let d2 = d * d;
        if d2 <= d2_max {
            *pk = (-0.5 * d2).exp();
        }
    }
    p
}

/// Encode the grid point (g1, g2) into `out` (441 values): `out[k1*21+k2] = p1[k1] * p2[k2]`,
/// zeroed below `floor`. Pushes the indices of the non-zero units, plus `offset`, to `active`
/// in increasing order.
pub fn encode(g1: f64, g2: f64, floor: f64, out: &mut [f32], offset: usize, active: &mut Vec<u32>) {
    debug_assert_eq!(out.len(), UNITS);
    let p1 = profile(g1, floor);
    let p2 = profile(g2, floor);
    out.fill(0.0);
    // Only the window where both profiles are non-zero can hold non-zero units.
    let window = |p: &[f64; SIDE]| {
        let lo = p.iter().position(|&v| v > 0.0).unwrap_or(SIDE);
        let hi = p.iter().rposition(|&v| v > 0.0).map_or(0, |h| h + 1);
        (lo, hi.max(lo))
    };
    let (lo1, hi1) = window(&p1);
    let (lo2, hi2) = window(&p2);
    for k1 in lo1..hi1 {
        for k2 in lo2..hi2 {
            let v = p1[k1] * p2[k2];
            // With floor = 0 a product can be positive in f64 and still round to 0 in f32:
            // such a unit is not active.
            let v32 = v as f32;
            if v >= floor && v32 > 0.0 {
                out[k1 * SIDE + k2] = v32;
                active.push((offset + k1 * SIDE + k2) as u32);
            }
        }
    }
}

/// Population-code readout: the activation-weighted mean of the preferred points, in grid
/// units, or `None` if every activation is 0 (the caller then uses the current posture).
pub fn readout(a: &[f64]) -> Option<[f64; 2]> {
    debug_assert_eq!(a.len(), UNITS);
    let (mut sum, mut s1, mut s2) = (0.0f64, 0.0f64, 0.0f64);
    for k1 in 0..SIDE {
        let row = &a[k1 * SIDE..(k1 + 1) * SIDE];
        let mut rs = 0.0;
        let mut r2 = 0.0;
        for (k2, &v) in row.iter().enumerate() {
            rs += v;
            r2 += v * k2 as f64;
        }
        sum += rs;
        s1 += rs * k1 as f64;
        s2 += r2;
    }
    if sum > 0.0 {
        Some([s1 / sum, s2 / sum])
    } else {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn encoding_matches_hand_computed_gaussians() {
        // Point (3.5, 10) in grid units, no cutoff.
        let mut x = vec![0.0f32; UNITS];
        let mut act = Vec::new();
        encode(3.5, 10.0, 0.0, &mut x, 0, &mut act);
        // unit (3, 10): d^2 = 0.25 -> exp(-0.125) = 0.882496902584595
        assert!((x[3 * SIDE + 10] as f64 - 0.882_496_902_584_595).abs() < 1e-7);
        // unit (4, 11): d^2 = 0.25 + 1 -> exp(-0.625) = 0.535261428518990
        assert!((x[4 * SIDE + 11] as f64 - 0.535_261_428_518_990).abs() < 1e-7);
        // unit (1, 12): d^2 = 6.25 + 4 = 10.25 -> exp(-5.125) = 0.005946217356472
        assert!((x[SIDE + 12] as f64 - 0.005_946_217_356_472_094).abs() < 1e-9);
        // maximum is 1 at a grid point
        let mut y = vec![0.0f32; UNITS];
        act.clear();
        encode(0.0, 20.0, 0.0, &mut y, 0, &mut act);
        assert_eq!(y[20], 1.0);
        // cutoff: d^2 = 10.25 gives 0.0059 >= 1e-3 kept; d^2 = 16.25 gives 2.96e-4 < 1e-3 dropped
        let mut z = vec![0.0f32; UNITS];
        act.clear();
        encode(3.5, 10.0, 1e-3, &mut z, 441, &mut act);
        assert!(z[SIDE + 12] > 0.0);
        assert_eq!(z[3 * SIDE + 14], 0.0); // d^2 = 0.25 + 16
        assert!(act.iter().all(|&i| i >= 441 && z[i as usize - 441] > 0.0));
        assert_eq!(act.len(), z.iter().filter(|&&v| v > 0.0).count());
        assert!(act.windows(2).all(|w| w[0] < w[1]));
    }

    #[test]
    fn axis_round_trip() {
        let ax = Axis { min: 0.0, max: std::f64::consts::PI };
        assert!((ax.to_grid(std::f64::consts::FRAC_PI_2) - 10.0).abs() < 1e-12);
        assert!((ax.from_grid(20.0) - std::f64::consts::PI).abs() < 1e-15);
    }

    #[test]
    fn readout_weighted_mean_and_all_zero() {
        let mut a = vec![0.0; UNITS];
        a[2 * SIDE + 4] = 0.5; // (2, 4)
        a[6 * SIDE + 8] = 0.25; // (6, 8)
                                // mean = (0.5*(2,4) + 0.25*(6,8)) / 0.75 = (10/3, 16/3)
        let r = readout(&a).unwrap();
        assert!((r[0] - 10.0 / 3.0).abs() < 1e-12 && (r[1] - 16.0 / 3.0).abs() < 1e-12);
        assert_eq!(readout(&vec![0.0; UNITS]), None);
        // uniform activations read out the centre of the map
        let r = readout(&vec![0.3; UNITS]).unwrap();
        assert!((r[0] - 10.0).abs() < 1e-12 && (r[1] - 10.0).abs() < 1e-12);
    }
}
