//! The checksum that ends the serialized FMU states of the learner (`reach-learner`'s state
//! format) and of the export layer's snapshots (`fmi-export-layer`): one definition, so the two
//! formats can never disagree on it.
//!
//! Byte-wise FNV-1a (the `fnv` crate) costs a multiply per byte; a learner state is 3.2 MB
//! and is hashed on every `fmi2SerializeFMUstate`, so this variant feeds FNV-1a 8 bytes at
//! a time.

#![forbid(unsafe_code)]

const OFFSET: u64 = 0xcbf2_9ce4_8422_2325;
const PRIME: u64 = 0x0000_0100_0000_01b3;

/// FNV-1a 64 over little-endian 8-byte words, then the remaining bytes one by one, then the
/// length. Each step `h = (h ^ word) * prime` is a bijection of `h`, so any change confined
/// to one word always changes the sum, like byte-wise FNV-1a, at an eighth of the steps;
/// the length at the end tells a truncation from the original.
pub fn fnv1a_words(bytes: &[u8]) -> u64 {
    let mut h = OFFSET;
    let words = bytes.chunks_exact(8);
    let tail = words.remainder();
    for w in words {
        h = (h ^ u64::from_le_bytes(w.try_into().expect("8 bytes"))).wrapping_mul(PRIME);
    }
    for &b in tail {
        h = (h ^ b as u64).wrapping_mul(PRIME);
    }
    (h ^ bytes.len() as u64).wrapping_mul(PRIME)
}

#[cfg(test)]
mod tests {
    use super::fnv1a_words;

    #[test]
    fn hand_computed_values() {
        // empty: (offset ^ 0) * prime
        assert_eq!(fnv1a_words(&[]), 0xaf63_bd4c_8601_b7df);
        // one word 01..08, one tail byte 09, then the length 9 (computed by hand in Python)
        assert_eq!(fnv1a_words(&[1, 2, 3, 4, 5, 6, 7, 8, 9]), 0xc7cd_cd2a_ec6a_95a2);
    }

    #[test]
    fn every_single_byte_change_is_detected() {
        let base: Vec<u8> = (0..203u32).map(|i| (i * 37 % 251) as u8).collect();
        let s0 = fnv1a_words(&base);
        for i in 0..base.len() {
            for flip in [1u8, 0x80, 0xff] {
                let mut v = base.clone();
                v[i] ^= flip;
                assert_ne!(fnv1a_words(&v), s0, "byte {i} ^ {flip:#x}");
            }
        }
        assert_ne!(fnv1a_words(&base[..202]), s0, "truncation");
        // a zero byte appended changes the length, hence the sum
        let mut longer = base.clone();
        longer.push(0);
        assert_ne!(fnv1a_words(&longer), s0, "extension");
    }
}
