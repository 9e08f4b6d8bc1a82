//! The frame around a plant model's serialized state (shared by [`crate::ArmPlant`] and
//! [`crate::analytic::ArmPlantAnalytic`]): 8-byte magic, u32-LE format version, u64-LE
//! fingerprint of the configuration, u64-LE payload length, u64-LE FNV-1a 64 checksum of
//! the payload, then the payload. A state is read back only by a model of the same kind,
//! format version and configuration; anything else is a [`ModelError::BadState`] naming
//! what differs.

use crate::{ArmConfig, ModelError};
use bincode::Options as _;
use std::hash::Hasher as _;

/// Bytes before the payload.
const HEADER: usize = 8 + 4 + 8 + 8 + 8;

/// The fixed-width little-endian bincode options of every model state.
pub(crate) fn bincode_opts() -> impl bincode::Options {
    bincode::DefaultOptions::new().with_fixint_encoding().with_little_endian()
}

/// FNV-1a 64 over the bytes (any single changed byte changes it).
fn fnv1a(bytes: &[u8]) -> u64 {
    let mut h = fnv::FnvHasher::default();
    h.write(bytes);
    h.finish()
}

/// FNV-1a 64 of the configuration's bincode encoding: two configurations that differ in
/// any field give different states.
pub(crate) fn config_fingerprint(cfg: &ArmConfig) -> u64 {
    fnv1a(&bincode_opts().serialize(cfg).expect("config serializes"))
}

/// Header + `payload`.
pub(crate) fn frame(magic: &[u8; 8], version: u32, cfg: &ArmConfig, payload: &[u8]) -> Vec<u8> {
    let mut out = Vec::with_capacity(HEADER + payload.len());
    out.extend_from_slice(magic);
    out.extend_from_slice(&version.to_le_bytes());
    out.extend_from_slice(&config_fingerprint(cfg).to_le_bytes());
    out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    out.extend_from_slice(&fnv1a(payload).to_le_bytes());
    out.extend_from_slice(payload);
    out
}

/// The payload of a framed state of `model` (its name, for messages), after checking the
/// magic, version, configuration fingerprint, length and checksum.
pub(crate) fn unframe<'a>(
    model: &str,
    magic: &[u8; 8],
    version: u32,
    cfg: &ArmConfig,
    bytes: &'a [u8],
) -> Result<&'a [u8], ModelError> {
    let bad = |m: String| ModelError::BadState(m);
    if bytes.len() < HEADER || &bytes[0..8] != magic {
        return Err(bad(format!("not an {model} state (bad magic)")));
    }
    let u64_at = |i: usize| u64::from_le_bytes(bytes[i..i + 8].try_into().expect("8 bytes"));
    let found = u32::from_le_bytes(bytes[8..12].try_into().expect("4 bytes"));
    if found != version {
        return Err(bad(format!("state format version {found}, this build reads version {version}")));
    }
    if u64_at(12) != config_fingerprint(cfg) {
        return Err(bad("the state was saved by a plant with a different configuration".into()));
    }
    let payload = &bytes[HEADER..];
    if u64_at(20) != payload.len() as u64 {
        return Err(bad("truncated or padded state (length mismatch)".into()));
    }
    if fnv1a(payload) != u64_at(28) {
        return Err(bad("corrupted state (checksum mismatch)".into()));
    }
    Ok(payload)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fnv1a_matches_the_published_test_vectors() {
        // FNV-1a 64 reference values (draft-eastlake-fnv): "" and "a", "foobar".
        assert_eq!(fnv1a(b""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(fnv1a(b"a"), 0xaf63_dc4c_8601_ec8c);
        assert_eq!(fnv1a(b"foobar"), 0x8594_4171_f739_67e8);
    }

    #[test]
    fn frame_round_trip_and_every_fault_named() {
        let cfg = ArmConfig::default();
        let payload = b"some state bytes".to_vec();
        let f = frame(b"TESTSTAT", 3, &cfg, &payload);
        assert_eq!(f.len(), HEADER + payload.len());
        assert_eq!(unframe("Test", b"TESTSTAT", 3, &cfg, &f).unwrap(), &payload[..]);
        let err = |bytes: &[u8], version: u32, cfg: &ArmConfig| match unframe("Test", b"TESTSTAT", version, cfg, bytes)
        {
            Err(ModelError::BadState(m)) => m,
            other => panic!("{other:?}"),
        };
        assert!(err(b"short", 3, &cfg).contains("bad magic"));
        assert!(err(&f, 4, &cfg).contains("version 3, this build reads version 4"));
        let other = ArmConfig { kp: cfg.kp + 1.0, ..cfg.clone() };
        assert!(err(&f, 3, &other).contains("different configuration"));
        assert!(err(&f[..f.len() - 1], 3, &cfg).contains("length mismatch"));
        let mut flipped = f.clone();
        *flipped.last_mut().unwrap() ^= 1;
        assert!(err(&flipped, 3, &cfg).contains("checksum mismatch"));
    }
}
