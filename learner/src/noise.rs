//! The noise generator of eq. 3, in grid units.
//!
//! ```text
//! N^b_t   = (1 - sigma) N^n_{t-1} + sigma N^rand          N^rand: each component uniform in [-1, 1)
//! N^n_t   = N^b_t / |N^b_t|  if |N^b_t| > 1,  else N^b_t
//! N_t     = N^n_t * N^max
//! EP^r_n  = A * EP^r_d + (1 - A) * N_t                    EP^r_d = EP_d - J_{t-1}
//! EP_n    = EP^r_n + J_{t-1}                              then clamped to the joint ranges
//! ```
//!
//! J_{t-1}, "the previous joint angles", is the posture given to the current step: the
//! plant state produced by the previous plant step, the newest posture the learner has.
//! So with A = 1 the muscles get EP_d, with A = 0 they get the current posture plus noise.
//! The buffer N^n carries over from trial to trial (the paper does not reset it) and
//! starts at (0, 0). Two uniforms are drawn every step (shoulder component first), also
//! when A = 1 or the EP is clamped, so the random stream does not depend on A.

use crate::rng::Xoshiro256;

/// Readings of eq. 3's buffer update (the `noise_buffer` parameter). The printed form keeps
/// |N^b| under about 0.35 for sigma = 0.05, so its normalisation clause never fires and the
/// noise stays far below N^max (docs/calibration.md); the others are the readings tried against it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NoiseReading {
    /// 0: as printed, N^b = (1 - sigma) N^n + sigma N^rand, N^rand uniform in [-1, 1]^2.
    Printed,
    /// 1: N^rand a uniformly random direction of length sqrt((2 - sigma) / sigma), so that
    /// without the clip E|N^b|^2 = 1 in the stationary state.
    UnitPower,
    /// 2: accumulating, N^b = N^n + sigma N^rand (a random walk clipped to the unit disc).
    Accumulating,
    /// 3: the printed update, then always N^n = N^b / |N^b| (size 1, the direction drifts).
    UnitLength,
}

impl NoiseReading {
    /// The reading with this `noise_buffer` number.
    pub fn from_index(i: u32) -> Option<Self> {
        match i {
            0 => Some(Self::Printed),
            1 => Some(Self::UnitPower),
            2 => Some(Self::Accumulating),
            3 => Some(Self::UnitLength),
            _ => None,
        }
    }
}

/// One buffer update in the given reading: `u` are the step's two uniforms in [-1, 1).
#[inline]
pub fn buffer_update_reading(prev: [f64; 2], u: [f64; 2], sigma: f64, reading: NoiseReading) -> [f64; 2] {
    match reading {
        NoiseReading::Printed => buffer_update(prev, u, sigma),
        NoiseReading::UnitPower => {
            // the first uniform gives the direction; the second is drawn but unused, so the
            // random stream is the same in every reading
            let len = ((2.0 - sigma) / sigma).sqrt();
            let (s, c) = (std::f64::consts::PI * u[0]).sin_cos();
            buffer_update(prev, [len * c, len * s], sigma)
        }
        NoiseReading::Accumulating => {
            let b = [prev[0] + sigma * u[0], prev[1] + sigma * u[1]];
            clip_to_unit_disc(b)
        }
        NoiseReading::UnitLength => {
            let b = [(1.0 - sigma) * prev[0] + sigma * u[0], (1.0 - sigma) * prev[1] + sigma * u[1]];
            let norm = (b[0] * b[0] + b[1] * b[1]).sqrt();
            if norm > 0.0 {
                [b[0] / norm, b[1] / norm]
            } else {
                b
            }
        }
    }
}

/// State of the noise generator: the normalised buffer N^n_{t-1} and the random generator.
#[derive(Clone, Debug, PartialEq)]
pub struct NoiseGenerator {
    /// N^n of the previous step (grid units / N^max, norm <= 1).
    pub buffer: [f64; 2],
    /// Source of N^rand.
    pub rng: Xoshiro256,
}

/// One update of the buffer (first two lines of eq. 3): returns N^n_t.
#[inline]
pub fn buffer_update(prev: [f64; 2], rand: [f64; 2], sigma: f64) -> [f64; 2] {
    let b = [(1.0 - sigma) * prev[0] + sigma * rand[0], (1.0 - sigma) * prev[1] + sigma * rand[1]];
    clip_to_unit_disc(b)
}

/// `b / max(1, |b|)`: `b` itself inside the unit disc (x / 1 is exact), else its direction.
#[inline]
fn clip_to_unit_disc(b: [f64; 2]) -> [f64; 2] {
    let scale = (b[0] * b[0] + b[1] * b[1]).sqrt().max(1.0);
    [b[0] / scale, b[1] / scale]
}

/// Last two lines of eq. 3: the noisy EP in grid units (not yet clamped).
/// `ep_d` and `j_prev` are grid coordinates, `noise` is N_t (grid units).
#[inline]
pub fn blend(ep_d: [f64; 2], j_prev: [f64; 2], noise: [f64; 2], ability: f64) -> [f64; 2] {
    let mut out = [0.0; 2];
    for k in 0..2 {
        let ep_d_rel = ep_d[k] - j_prev[k];
        let ep_n_rel = ability * ep_d_rel + (1.0 - ability) * noise[k];
        out[k] = ep_n_rel + j_prev[k];
    }
    out
}

impl NoiseGenerator {
    /// A generator with an empty buffer, seeded from `seed`.
    pub fn new(seed: u64) -> Self {
        NoiseGenerator { buffer: [0.0; 2], rng: Xoshiro256::seed_from_u64(seed) }
    }

    /// Draw N^rand, update the buffer and return N_t = N^n_t * N^max (grid units).
    pub fn next(&mut self, sigma: f64, noise_max: f64) -> [f64; 2] {
        self.next_reading(sigma, noise_max, NoiseReading::Printed)
    }

    /// [`Self::next`] in one of the readings of eq. 3 (the same two uniforms per step).
    pub fn next_reading(&mut self, sigma: f64, noise_max: f64, reading: NoiseReading) -> [f64; 2] {
        let rand = [self.rng.uniform_pm1(), self.rng.uniform_pm1()];
        self.buffer = buffer_update_reading(self.buffer, rand, sigma, reading);
        [self.buffer[0] * noise_max, self.buffer[1] * noise_max]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn buffer_blends_and_normalises() {
        // No normalisation: (0.95*(0.2, -0.4) + 0.05*(1, -1)) = (0.24, -0.43), norm 0.49 <= 1.
        let n = buffer_update([0.2, -0.4], [1.0, -1.0], 0.05);
        assert!((n[0] - 0.24).abs() < 1e-15 && (n[1] + 0.43).abs() < 1e-15);
        // Normalisation: sigma = 1 -> b = rand = (0.9, 0.9), norm 1.2728 > 1 -> (1/sqrt2, 1/sqrt2).
        let n = buffer_update([0.0, 0.0], [0.9, 0.9], 1.0);
        let h = std::f64::consts::FRAC_1_SQRT_2;
        assert!((n[0] - h).abs() < 1e-15 && (n[1] - h).abs() < 1e-15);
        // Exactly norm 1 is kept as is (the rule is "if 1 < |N^b|").
        let n = buffer_update([0.6, 0.8], [0.6, 0.8], 0.5);
        assert_eq!(n, [0.6, 0.8]);
    }

    fn close(a: [f64; 2], b: [f64; 2]) -> bool {
        (a[0] - b[0]).abs() < 1e-15 && (a[1] - b[1]).abs() < 1e-15
    }

    #[test]
    fn each_reading_of_the_buffer_by_hand() {
        use NoiseReading::*;
        let (prev, u, s) = ([0.2, -0.4], [0.5, -1.0], 0.05);
        // Printed: 0.95 * (0.2, -0.4) + 0.05 * (0.5, -1) = (0.215, -0.43).
        assert!(close(buffer_update_reading(prev, u, s, Printed), [0.215, -0.43]));
        // Unit power: N^rand = sqrt((2 - 0.05) / 0.05) (cos(pi/2), sin(pi/2)) = (0, sqrt 39);
        // the second uniform is not used.
        let want = [0.95 * 0.2, 0.95 * -0.4 + 0.05 * 39f64.sqrt()];
        assert!(close(buffer_update_reading(prev, u, s, UnitPower), want));
        assert!(close(buffer_update_reading(prev, [0.5, 0.3], s, UnitPower), want));
        // u0 = -1/3: direction -60 degrees, (1/2, -sqrt(3)/2).
        let want = [0.95 * 0.2 + 0.05 * 39f64.sqrt() * 0.5, 0.95 * -0.4 - 0.05 * 39f64.sqrt() * 3f64.sqrt() / 2.0];
        let got = buffer_update_reading(prev, [-1.0 / 3.0, 0.0], s, UnitPower);
        assert!(close(got, want), "{got:?} {want:?}");
        // Accumulating: (0.2, -0.4) + 0.05 * (0.5, -1) = (0.225, -0.45), inside the disc...
        assert!(close(buffer_update_reading(prev, u, s, Accumulating), [0.225, -0.45]));
        // ... and (0.8, 0.6) + 0.05 * (0.5, 0.5) = (0.825, 0.625), norm 1.035, back onto it.
        let b = [0.825, 0.625];
        let n = (0.825f64 * 0.825 + 0.625 * 0.625).sqrt();
        assert!(close(buffer_update_reading([0.8, 0.6], [0.5, 0.5], s, Accumulating), [b[0] / n, b[1] / n]));
        // Exactly on the circle stays (0.6, 0.8) + 0 = itself.
        assert_eq!(buffer_update_reading([0.6, 0.8], [0.0, 0.0], s, Accumulating), [0.6, 0.8]);
        // Unit length: the printed update, divided by its norm.
        let n = (0.215f64 * 0.215 + 0.43 * 0.43).sqrt();
        assert!(close(buffer_update_reading(prev, u, s, UnitLength), [0.215 / n, -0.43 / n]));
        // ... except the zero vector, which has no direction and stays 0.
        assert_eq!(buffer_update_reading([0.0, 0.0], [0.0, 0.0], s, UnitLength), [0.0, 0.0]);
    }

    #[test]
    fn noise_is_scaled_by_noise_max() {
        let mut g = NoiseGenerator::new(7);
        let mut r = g.rng.clone();
        let rand = [r.uniform_pm1(), r.uniform_pm1()];
        let n = g.next(0.05, 10.0);
        // from an empty buffer: N = 10 * 0.05 * rand (norm <= 0.0707, no normalisation)
        assert!((n[0] - 10.0 * 0.05 * rand[0]).abs() < 1e-15);
        assert!((n[1] - 10.0 * 0.05 * rand[1]).abs() < 1e-15);
        assert_eq!(g.buffer, [0.05 * rand[0], 0.05 * rand[1]]);
    }

    #[test]
    fn blend_is_relative_to_previous_posture() {
        // EP_d = (12, 5), J = (10, 6), N = (4, -2), A = 0.25:
        // EP^r_d = (2, -1); EP^r_n = 0.25*(2,-1) + 0.75*(4,-2) = (3.5, -1.75); EP_n = (13.5, 4.25)
        let e = blend([12.0, 5.0], [10.0, 6.0], [4.0, -2.0], 0.25);
        assert_eq!(e, [13.5, 4.25]);
        // A = 1: exactly EP_d; A = 0: posture + noise.
        assert_eq!(blend([12.0, 5.0], [10.0, 6.0], [4.0, -2.0], 1.0), [12.0, 5.0]);
        assert_eq!(blend([12.0, 5.0], [10.0, 6.0], [4.0, -2.0], 0.0), [14.0, 4.0]);
    }
}
