//! Checkpoints: the learner's serialized FMU state and the trainer's progress, so that
//! `reach train --resume DIR` continues a killed run to the same result as an
//! uninterrupted one.
//!
//! File format 2: the magic line `REACH-CHECKPOINT 2`, a u64-LE length and the JSON
//! header ([`CheckpointHeader`]), a u64-LE length and the learner's state bytes, and a
//! u64-LE FNV-1a 64 checksum of everything before it. Format 1 (no checksum) is read.
//! Writing keeps the previous good checkpoint as `checkpoint.prev.bin`
//! ([`write_checkpoint`]); resuming falls back to it when the latest is damaged
//! ([`load_checkpoint`]).

use std::fs::File;
use std::io::Read;
use std::path::{Path, PathBuf};

use fmu_host::files;

use anyhow::{bail, Context, Result};
use serde::{Deserialize, Serialize};

use crate::output::Output;

use super::config::RunConfig;
use crate::runfolder::Condition;

/// The header format inside the file (the JSON's `format`).
pub const HEADER_FORMAT: u32 = 1;

/// Checkpoint files of a run folder: the latest and the one before it.
pub const CHECKPOINT: &str = "checkpoint.bin";
pub const CHECKPOINT_PREV: &str = "checkpoint.prev.bin";

/// Test hook (for `orchestrator/reach/tests/kill.rs`, not a user setting): with
/// `REACH_TEST_CHECKPOINT_DELAY_MS=N`, [`write_checkpoint`] sleeps 4 N ms after writing the
/// temp file, and N ms between keeping the previous
/// checkpoint and renaming the new one into place, so that a test can kill the process
/// inside every phase of a checkpoint write.
pub const TEST_CHECKPOINT_DELAY_ENV: &str = "REACH_TEST_CHECKPOINT_DELAY_MS";

/// Format 1 (no checksum) is still read.
const MAGIC_V1: &[u8] = b"REACH-CHECKPOINT 1\n";
const MAGIC: &[u8] = b"REACH-CHECKPOINT 2\n";

/// FNV-1a 64 (the `fnv` crate): any single changed byte changes it.
fn fnv1a(bytes: &[u8]) -> u64 {
    use std::hash::Hasher as _;
    let mut h = fnv::FnvHasher::default();
    h.write(bytes);
    h.finish()
}

/// A checkpoint file (format 2): magic line, u64-LE length + JSON header, u64-LE length +
/// the learner's serialized FMU state, u64-LE FNV-1a 64 checksum of all bytes before it.
pub fn encode_checkpoint(header: &serde_json::Value, state: &[u8]) -> Vec<u8> {
    let json = serde_json::to_vec_pretty(header).expect("checkpoint header serializes");
    let mut out = Vec::with_capacity(MAGIC.len() + 24 + json.len() + state.len());
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&(json.len() as u64).to_le_bytes());
    out.extend_from_slice(&json);
    out.extend_from_slice(&(state.len() as u64).to_le_bytes());
    out.extend_from_slice(state);
    let sum = fnv1a(&out);
    out.extend_from_slice(&sum.to_le_bytes());
    out
}

pub fn is_checkpoint(bytes: &[u8]) -> bool {
    bytes.starts_with(MAGIC) || bytes.starts_with(MAGIC_V1)
}

pub fn decode_checkpoint(path: &Path) -> Result<(serde_json::Value, Vec<u8>)> {
    let mut bytes = Vec::new();
    File::open(path)
        .and_then(|mut f| f.read_to_end(&mut bytes))
        .with_context(|| format!("cannot read checkpoint {}", path.display()))?;
    decode_checkpoint_bytes(path, &bytes)
}

/// Decode a checkpoint, naming the fault: not a checkpoint, truncated (with the length
/// its length fields announce), corrupt (checksum mismatch, extra bytes, bad header).
pub fn decode_checkpoint_bytes(path: &Path, bytes: &[u8]) -> Result<(serde_json::Value, Vec<u8>)> {
    let p = path.display();
    let v2 = bytes.starts_with(MAGIC);
    if !v2 && !bytes.starts_with(MAGIC_V1) {
        if bytes.is_empty() {
            bail!("{p} is truncated (empty file)");
        }
        if MAGIC.starts_with(bytes) {
            bail!("{p} is truncated ({} bytes, inside the magic line)", bytes.len());
        }
        bail!("{p} is not a reach checkpoint (no REACH-CHECKPOINT magic line)");
    }
    let n = bytes.len();
    let len_at = |at: usize| -> Result<usize> {
        match bytes.get(at..at + 8) {
            Some(b) => Ok(u64::from_le_bytes(b.try_into().unwrap()) as usize),
            None => bail!("{p} is truncated ({n} bytes, ends inside a length field at byte {at})"),
        }
    };
    let j0 = MAGIC.len() + 8;
    let jl = len_at(MAGIC.len())?;
    let s0 = j0
        .checked_add(jl)
        .and_then(|x| x.checked_add(8))
        .ok_or_else(|| anyhow::anyhow!("{p} is corrupt (impossible header length {jl})"))?;
    if s0 > n {
        bail!("{p} is truncated ({n} bytes; the header alone announces {s0})");
    }
    let sl = len_at(s0 - 8)?;
    let end = s0.checked_add(sl).ok_or_else(|| anyhow::anyhow!("{p} is corrupt (impossible state length {sl})"))?;
    let total = if v2 { end.checked_add(8) } else { Some(end) }
        .ok_or_else(|| anyhow::anyhow!("{p} is corrupt (impossible state length {sl})"))?;
    if n < total {
        bail!("{p} is truncated ({n} bytes; its length fields announce {total})");
    }
    if n > total {
        bail!("{p} is corrupt ({n} bytes; its length fields announce {total})");
    }
    if v2 {
        let stored = u64::from_le_bytes(bytes[end..].try_into().unwrap());
        let computed = fnv1a(&bytes[..end]);
        if stored != computed {
            bail!("{p} is corrupt (checksum mismatch: stored {stored:016x}, computed {computed:016x})");
        }
    }
    let json: serde_json::Value = serde_json::from_slice(&bytes[j0..j0 + jl])
        .with_context(|| format!("{p} is corrupt (the header is not JSON)"))?;
    Ok((json, bytes[s0..end].to_vec()))
}

fn test_delay() -> Option<std::time::Duration> {
    let ms: u64 = std::env::var(TEST_CHECKPOINT_DELAY_ENV).ok()?.trim().parse().ok()?;
    (ms > 0).then(|| std::time::Duration::from_millis(ms))
}

/// Write a checkpoint into run folder `dir`, keeping the previous good one.
///
/// 1. the new bytes go to `.checkpoint.bin.tmp`, fsynced;
/// 2. if `checkpoint.bin` decodes (checksum and lengths), it becomes
///    `checkpoint.prev.bin` (hard link to `.checkpoint.prev.bin.tmp`, or a synced copy if
///    the file system has no hard links, then rename); a bad one is not kept;
/// 3. the temp file is renamed to `checkpoint.bin`; the folder is fsynced.
///
/// Every rename replaces a complete file by a complete file, so at every instant after
/// the first checkpoint `checkpoint.bin` is a complete, good checkpoint, and after the
/// second `checkpoint.prev.bin` is one too (the latest but one, or the latest while step
/// 3 is pending).
pub fn write_checkpoint(dir: &Path, bytes: &[u8]) -> Result<()> {
    write_checkpoint_after(dir, bytes, None)
}

/// [`write_checkpoint`] when the caller knows the current `checkpoint.bin`: `Some(true)`
/// if this process wrote it (so it is good, and it is kept without being read again),
/// `None` to read and check it.
pub fn write_checkpoint_after(dir: &Path, bytes: &[u8], current_good: Option<bool>) -> Result<()> {
    let cur = dir.join(CHECKPOINT);
    let prev = dir.join(CHECKPOINT_PREV);
    let delay = test_delay();
    let mut keep_previous = || -> Result<()> {
        if let Some(d) = delay {
            // the temp file written slowly (the kill tests stop the process in this phase)
            std::thread::sleep(d * 4);
        }
        let keep = match current_good {
            Some(good) => good.then_some(None),
            None => match std::fs::read(&cur) {
                Ok(old) => match decode_checkpoint_bytes(&cur, &old) {
                    Ok(_) => Some(Some(old)),
                    Err(e) => {
                        log::warn!("{e:#}: not kept as the previous checkpoint");
                        None
                    }
                },
                Err(_) => None,
            },
        };
        if let Some(old) = keep {
            let ptmp = files::temp_path(&prev);
            let _ = std::fs::remove_file(&ptmp);
            if std::fs::hard_link(&cur, &ptmp).is_err() {
                let old = match old {
                    Some(b) => b,
                    None => std::fs::read(&cur).with_context(|| format!("cannot read {}", cur.display()))?,
                };
                files::write_synced(&ptmp, &old)?;
            }
            std::fs::rename(&ptmp, &prev)
                .with_context(|| format!("cannot rename {} to {}", ptmp.display(), prev.display()))?;
            files::sync_dir(dir);
        }
        if let Some(d) = delay {
            std::thread::sleep(d);
        }
        Ok(())
    };
    files::write_atomic_then(&cur, bytes, &mut keep_previous)
}

/// Counters and evaluation results carried by checkpoints.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Progress {
    pub cycles_done: u64,
    pub trials_done: u64,
    pub contacts: u64,
    pub invalid_draws: u64,
    pub reward_mismatch: u64,
    pub learner_steps: u64,
    /// ChaCha8 word position of the master RNG (decimal u128).
    pub rng_word_pos: String,
    pub posture_index: usize,
    pub trials_csv_len: u64,
    pub trace_len: u64,
    pub next_checkpoint: u64,
    pub before: Option<Condition>,
    pub after_3_contacts: Option<Condition>,
    /// (name, ability, cycle) of each evaluation done.
    pub evaluations: Vec<(String, f64, u64)>,
    /// A run with a cup region: the ChaCha8 word position of the place stream (decimal u128).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub place_word_pos: Option<String>,
    /// A run with a cup region: the length of trial_places.csv.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub trial_places_len: Option<u64>,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct CheckpointHeader {
    pub format: u32,
    pub config: RunConfig,
    pub plant_guid: String,
    pub learner_guid: String,
    pub progress: Progress,
}

/// Decode a checkpoint's bytes into its typed header and the learner's state; a header
/// field that is missing or mistyped is named.
pub fn decode_header(path: &Path, bytes: &[u8]) -> Result<(CheckpointHeader, Vec<u8>)> {
    let (json, state) = decode_checkpoint_bytes(path, bytes)?;
    let header: CheckpointHeader = serde_path_to_error::deserialize(json).map_err(|e| {
        anyhow::anyhow!("{}: unreadable checkpoint header: field `{}`: {}", path.display(), e.path(), e.inner())
    })?;
    Ok((header, state))
}

/// Decode and check one checkpoint file of run folder `dir`: its header format, and that
/// the result files it records are at least as long as it says.
pub fn read_checkpoint(dir: &Path, ck: &Path) -> Result<(CheckpointHeader, Vec<u8>)> {
    let mut bytes = Vec::new();
    File::open(ck)
        .and_then(|mut f| f.read_to_end(&mut bytes))
        .with_context(|| format!("cannot read checkpoint {}", ck.display()))?;
    let (header, state) = decode_header(ck, &bytes)?;
    if header.format != HEADER_FORMAT {
        bail!("{}: checkpoint format {} is not supported", ck.display(), header.format);
    }
    // Resume cuts the result files back to these lengths: they must be at least as long.
    let mut files = vec![("trials.csv", header.progress.trials_csv_len)];
    if header.config.trace {
        files.push(("trace.csv", header.progress.trace_len));
    }
    if let Some(len) = header.progress.trial_places_len {
        files.push((super::places::TRIAL_PLACES_CSV, len));
    }
    for (name, len) in files {
        let p = dir.join(name);
        let have = std::fs::metadata(&p)
            .with_context(|| format!("cannot read {} (needed by {})", p.display(), ck.display()))?
            .len();
        if have < len {
            bail!("{} records {} bytes of {name}, but {} has only {have}", ck.display(), len, p.display());
        }
    }
    Ok((header, state))
}

/// The checkpoint to resume from: `checkpoint.bin`, or, if it is missing, truncated or
/// corrupt, `checkpoint.prev.bin` (with a warning to `sink` naming the file and fault).
pub fn load_checkpoint(dir: &Path, sink: Output) -> Result<(PathBuf, CheckpointHeader, Vec<u8>)> {
    let cur = dir.join(CHECKPOINT);
    let prev = dir.join(CHECKPOINT_PREV);
    if !cur.exists() && !prev.exists() {
        bail!("{}: no {} (nor {}) to resume from", dir.display(), CHECKPOINT, CHECKPOINT_PREV);
    }
    let mut faults = Vec::new();
    for ck in [&cur, &prev] {
        if !ck.exists() {
            sink.warn(format_args!("{} is missing", ck.display()));
            faults.push(format!("{} is missing", ck.display()));
            continue;
        }
        match read_checkpoint(dir, ck) {
            Ok((h, state)) => {
                if !faults.is_empty() {
                    sink.warn(format_args!(
                        "resuming from the previous checkpoint {} (cycle {}) instead",
                        ck.display(),
                        h.progress.cycles_done
                    ));
                }
                return Ok((ck.clone(), h, state));
            }
            Err(e) => {
                sink.warn(format_args!("{e:#}"));
                faults.push(format!("{e:#}"));
            }
        }
    }
    bail!("cannot resume {}: no usable checkpoint:\n  - {}", dir.display(), faults.join("\n  - "))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> (serde_json::Value, Vec<u8>, Vec<u8>) {
        let h = serde_json::json!({"format": 1, "progress": {"cycles_done": 1234}});
        let state: Vec<u8> = (0..200u32).map(|i| (i * 7 % 251) as u8).collect();
        let bytes = encode_checkpoint(&h, &state);
        (h, state, bytes)
    }

    #[test]
    fn checkpoint_round_trip_and_v1() {
        let (h, state, bytes) = sample();
        let p = Path::new("x/checkpoint.bin");
        assert!(is_checkpoint(&bytes));
        assert_eq!(decode_checkpoint_bytes(p, &bytes).unwrap(), (h.clone(), state.clone()));
        // format 1 (no checksum) is still read
        let mut v1 = bytes[..bytes.len() - 8].to_vec();
        v1[..MAGIC_V1.len()].copy_from_slice(MAGIC_V1);
        assert!(is_checkpoint(&v1));
        assert_eq!(decode_checkpoint_bytes(p, &v1).unwrap(), (h, state));
    }

    #[test]
    fn every_truncation_and_every_changed_byte_is_refused() {
        let (_, _, bytes) = sample();
        let p = Path::new("x/checkpoint.bin");
        for n in 0..bytes.len() {
            let e = decode_checkpoint_bytes(p, &bytes[..n]).unwrap_err().to_string();
            assert!(e.starts_with("x/checkpoint.bin is truncated ("), "{n}: {e}");
        }
        for i in 0..bytes.len() {
            for bit in [0x01u8, 0x80] {
                let mut b = bytes.clone();
                b[i] ^= bit;
                let e = decode_checkpoint_bytes(p, &b).unwrap_err().to_string();
                assert!(e.starts_with("x/checkpoint.bin "), "{i}: {e}");
                if i >= MAGIC.len() + 8 {
                    assert!(e.contains("truncated") || e.contains("corrupt"), "{i}: {e}");
                }
            }
        }
        let mut long = bytes.clone();
        long.push(0);
        let e = decode_checkpoint_bytes(p, &long).unwrap_err().to_string();
        assert!(e.contains("is corrupt"), "{e}");
    }

    #[test]
    fn a_known_current_checkpoint_is_kept_or_dropped_without_reading_it() {
        let d = tempfile::tempdir().unwrap();
        let (cur, prev) = (d.path().join(CHECKPOINT), d.path().join(CHECKPOINT_PREV));
        let ck = |n: u64| encode_checkpoint(&serde_json::json!({"n": n}), &[n as u8; 64]);
        write_checkpoint_after(d.path(), &ck(1), None).unwrap();
        // Some(false): the current one is not kept (e.g. a caller that knows it is stale)
        write_checkpoint_after(d.path(), &ck(2), Some(false)).unwrap();
        assert!(!prev.exists());
        // Some(true): kept as is, even bytes the checker would refuse (it is not read)
        std::fs::write(&cur, b"written by this process").unwrap();
        write_checkpoint_after(d.path(), &ck(3), Some(true)).unwrap();
        assert_eq!(std::fs::read(&prev).unwrap(), b"written by this process");
        assert_eq!(decode_checkpoint(&cur).unwrap().0["n"], 3);
    }

    #[test]
    fn write_checkpoint_keeps_the_previous_good_one() {
        let d = tempfile::tempdir().unwrap();
        let (cur, prev) = (d.path().join(CHECKPOINT), d.path().join(CHECKPOINT_PREV));
        let ck = |n: u64| encode_checkpoint(&serde_json::json!({"n": n}), &[n as u8; 64]);
        let n_of = |p: &Path| decode_checkpoint(p).unwrap().0["n"].as_u64().unwrap();
        write_checkpoint(d.path(), &ck(1)).unwrap();
        assert_eq!(n_of(&cur), 1);
        assert!(!prev.exists());
        write_checkpoint(d.path(), &ck(2)).unwrap();
        assert_eq!((n_of(&cur), n_of(&prev)), (2, 1));
        write_checkpoint(d.path(), &ck(3)).unwrap();
        assert_eq!((n_of(&cur), n_of(&prev)), (3, 2));
        // a damaged checkpoint.bin is not rotated over the good previous one
        std::fs::write(&cur, &ck(4)[..50]).unwrap();
        write_checkpoint(d.path(), &ck(5)).unwrap();
        assert_eq!((n_of(&cur), n_of(&prev)), (5, 2));
        let names: Vec<String> = std::fs::read_dir(d.path())
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        assert_eq!(names.len(), 2, "{names:?}");
    }
}
