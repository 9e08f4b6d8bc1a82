//! The noise generator's random numbers: xoshiro256** (Blackman and Vigna), its 256-bit
//! state seeded from the u64 `seed` by four SplitMix64 outputs, as the authors recommend.
//!
//! Both are pure integer arithmetic (wrapping multiplies, shifts, rotations), so they give
//! the same numbers on every platform. Uniform numbers: u = (next_u64 >> 11) * 2^-53 in
//! [0, 1) (53 random bits, exact in f64), and N^rand components are 2u - 1 in [-1, 1).

/// SplitMix64 (Vigna's `splitmix64.c`): used only to expand the seed.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SplitMix64 {
    /// The generator's 64-bit state.
    pub state: u64,
}

impl SplitMix64 {
    /// Next 64-bit output.
    #[inline]
    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
}

/// xoshiro256** 1.0 (Blackman and Vigna, `xoshiro256starstar.c`).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Xoshiro256 {
    /// The generator's 256-bit state (never all zero).
    pub s: [u64; 4],
}

impl Xoshiro256 {
    /// Seed from a u64 through four SplitMix64 outputs.
    pub fn seed_from_u64(seed: u64) -> Self {
        let mut sm = SplitMix64 { state: seed };
        let s = [sm.next_u64(), sm.next_u64(), sm.next_u64(), sm.next_u64()];
        Self::from_state(s)
    }

    /// Use a raw state (the all-zero state, a fixed point, is replaced by SplitMix64(0)'s).
    pub fn from_state(s: [u64; 4]) -> Self {
        if s == [0; 4] {
            return Self::seed_from_u64(0);
        }
        Xoshiro256 { s }
    }

    /// Next 64-bit output.
    #[inline]
    pub fn next_u64(&mut self) -> u64 {
        let s = &mut self.s;
        let result = s[1].wrapping_mul(5).rotate_left(7).wrapping_mul(9);
        let t = s[1] << 17;
        s[2] ^= s[0];
        s[3] ^= s[1];
        s[1] ^= s[2];
        s[0] ^= s[3];
        s[2] ^= t;
        s[3] = s[3].rotate_left(45);
        result
    }

    /// Uniform in [0, 1) with 53 random bits.
    #[inline]
    pub fn uniform01(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Uniform in [-1, 1): 2u - 1.
    #[inline]
    pub fn uniform_pm1(&mut self) -> f64 {
        2.0 * self.uniform01() - 1.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn splitmix64_matches_reference_outputs() {
        // splitmix64.c from seed 0 and from seed 1234567 (published reference outputs).
        let mut a = SplitMix64 { state: 0 };
        let got: Vec<u64> = (0..4).map(|_| a.next_u64()).collect();
        assert_eq!(got, [16294208416658607535, 7960286522194355700, 487617019471545679, 17909611376780542444]);
        let mut b = SplitMix64 { state: 1234567 };
        let got: Vec<u64> = (0..5).map(|_| b.next_u64()).collect();
        assert_eq!(
            got,
            [6457827717110365317, 3203168211198807973, 9817491932198370423, 4593380528125082431, 16408922859458223821]
        );
    }

    #[test]
    fn xoshiro256starstar_matches_reference_outputs() {
        // Reference implementation's outputs from the state {1, 2, 3, 4} (also the test
        // vector of the rand_xoshiro crate).
        let mut r = Xoshiro256::from_state([1, 2, 3, 4]);
        let got: Vec<u64> = (0..10).map(|_| r.next_u64()).collect();
        assert_eq!(
            got,
            [
                11520,
                0,
                1509978240,
                1215971899390074240,
                1216172134540287360,
                607988272756665600,
                16172922978634559625,
                8476171486693032832,
                10595114339597558777,
                2904607092377533576
            ]
        );
    }

    #[test]
    fn seeding_and_uniforms_are_pinned() {
        // Seed 0 -> state = the first four SplitMix64(0) outputs.
        let r = Xoshiro256::seed_from_u64(0);
        assert_eq!(r.s, [16294208416658607535, 7960286522194355700, 487617019471545679, 17909611376780542444]);
        // u = (11520 >> 11) * 2^-53 = 5 * 2^-53; second output 0 -> u = 0 -> -1.
        let mut q = Xoshiro256::from_state([1, 2, 3, 4]);
        assert_eq!(q.uniform01(), 5.0 / 9007199254740992.0);
        assert_eq!(q.uniform_pm1(), -1.0);
        // The default seed 1 (computed independently from the reference algorithms):
        let mut d = Xoshiro256::seed_from_u64(1);
        assert_eq!(d.s, [10451216379200822465, 13757245211066428519, 17911839290282890590, 8196980753821780235]);
        let first: Vec<f64> = (0..4).map(|_| d.uniform_pm1()).collect();
        assert_eq!(first, [0.40584366631770097, 0.04087323987771385, 0.148211400039445, -0.2173427959161911]);
        // 1509978240 >> 11 = 737294 -> 2 * 737294 * 2^-53 - 1
        assert_eq!(q.uniform_pm1(), 2.0 * (737294.0 / 9007199254740992.0) - 1.0);
    }
}
