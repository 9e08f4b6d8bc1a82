//! Result files of a run: eval.json conditions, trajectories, atomic writes and
//! checkpoints.

use std::fs::File;
use std::io::{Read, Write};
use std::path::Path;

use anyhow::{bail, Context, Result};
use serde::{Deserialize, Serialize};

/// One evaluation trial (angles in degrees).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EvalTrial {
    pub start_shoulder: f64,
    pub start_elbow: f64,
    pub cycles: u32,
    pub reached: bool,
    pub cup_hit: bool,
    /// false: the posture touched the cup (or the handle) right after initialization and
    /// was skipped (then cycles = 0).
    pub valid: bool,
}

/// One evaluation condition of eval.json.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Condition {
    /// Mean time to reach over the valid postures, cycles x 0.01 s (a timeout counts 6 s).
    pub mean_time_s: f64,
    pub cup_hits: u32,
    pub valid_postures: u32,
    pub trials: Vec<EvalTrial>,
}

impl Condition {
    pub fn from_trials(trials: Vec<EvalTrial>, dt: f64) -> Condition {
        let valid: Vec<&EvalTrial> = trials.iter().filter(|t| t.valid).collect();
        let n = valid.len() as u32;
        let mean = if n == 0 {
            f64::NAN
        } else {
            valid.iter().map(|t| t.cycles as f64 * dt).sum::<f64>() / n as f64
        };
        Condition {
            mean_time_s: mean,
            cup_hits: valid.iter().filter(|t| t.cup_hit).count() as u32,
            valid_postures: n,
            trials,
        }
    }
}

/// eval.json: `{"conditions": {"before": C, "after_3_contacts": C, "trained": C}}`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EvalFile {
    pub conditions: serde_json::Map<String, serde_json::Value>,
}

/// Write a file atomically: a temporary file in the same folder, fsync, rename.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let dir = path.parent().unwrap_or(Path::new("."));
    let fname = path
        .file_name()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "file".into());
    let tmp = dir.join(format!(".{fname}.tmp"));
    {
        let mut f =
            File::create(&tmp).with_context(|| format!("cannot write {}", tmp.display()))?;
        f.write_all(bytes)
            .with_context(|| format!("cannot write {}", tmp.display()))?;
        f.sync_all()
            .with_context(|| format!("cannot write {}", tmp.display()))?;
    }
    std::fs::rename(&tmp, path)
        .with_context(|| format!("cannot rename {} to {}", tmp.display(), path.display()))?;
    if let Ok(d) = File::open(dir) {
        let _ = d.sync_all();
    }
    Ok(())
}

/// Checkpoint files of a run folder: the latest and the one before it.
pub const CHECKPOINT: &str = "checkpoint.bin";
pub const CHECKPOINT_PREV: &str = "checkpoint.prev.bin";

/// Test hook (for `orchestrator/tests/kill.rs`, not a user setting): with
/// `REACH_TEST_CHECKPOINT_DELAY_MS=N`, [`write_checkpoint`] writes the temp file in 4
/// chunks with an N ms sleep after each, and sleeps N ms between keeping the previous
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
            bail!(
                "{p} is truncated ({} bytes, inside the magic line)",
                bytes.len()
            );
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
    let end = s0
        .checked_add(sl)
        .ok_or_else(|| anyhow::anyhow!("{p} is corrupt (impossible state length {sl})"))?;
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
    let ms: u64 = std::env::var(TEST_CHECKPOINT_DELAY_ENV)
        .ok()?
        .trim()
        .parse()
        .ok()?;
    (ms > 0).then(|| std::time::Duration::from_millis(ms))
}

fn sync_dir(dir: &Path) {
    if let Ok(d) = File::open(dir) {
        let _ = d.sync_all();
    }
}

/// Write `bytes` to `path` and fsync it; with the test delay, in 4 slow chunks.
fn write_synced(path: &Path, bytes: &[u8], delay: Option<std::time::Duration>) -> Result<()> {
    let ctx = || format!("cannot write {}", path.display());
    let mut f = File::create(path).with_context(ctx)?;
    match delay {
        None => f.write_all(bytes).with_context(ctx)?,
        Some(d) => {
            for chunk in bytes.chunks(bytes.len().div_ceil(4).max(1)) {
                f.write_all(chunk).with_context(ctx)?;
                f.flush().with_context(ctx)?;
                std::thread::sleep(d);
            }
        }
    }
    f.sync_all().with_context(ctx)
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
    let cur = dir.join(CHECKPOINT);
    let prev = dir.join(CHECKPOINT_PREV);
    let tmp = dir.join(format!(".{CHECKPOINT}.tmp"));
    let delay = test_delay();
    write_synced(&tmp, bytes, delay)?;
    if let Ok(old) = std::fs::read(&cur) {
        match decode_checkpoint_bytes(&cur, &old) {
            Ok(_) => {
                let ptmp = dir.join(format!(".{CHECKPOINT_PREV}.tmp"));
                let _ = std::fs::remove_file(&ptmp);
                if std::fs::hard_link(&cur, &ptmp).is_err() {
                    write_synced(&ptmp, &old, None)?;
                }
                std::fs::rename(&ptmp, &prev).with_context(|| {
                    format!("cannot rename {} to {}", ptmp.display(), prev.display())
                })?;
                sync_dir(dir);
            }
            Err(e) => log::warn!("{e:#}: not kept as the previous checkpoint"),
        }
    }
    if let Some(d) = delay {
        std::thread::sleep(d);
    }
    std::fs::rename(&tmp, &cur)
        .with_context(|| format!("cannot rename {} to {}", tmp.display(), cur.display()))?;
    sync_dir(dir);
    Ok(())
}

/// One row of an evaluation trajectory (a plant sample and the EPs issued at it).
#[derive(Debug, Clone, Copy)]
pub struct TrajRow {
    pub time: f64,
    pub shoulder: f64,
    pub elbow: f64,
    pub tip: [f64; 3],
    pub ep: [f64; 2],
    pub ep_desired: [f64; 2],
    pub cup_contact: bool,
    pub handle_contact: bool,
    pub reward: f64,
}

pub const TRAJ_HEADER: &str = "trial,start_shoulder_deg,start_elbow_deg,time,shoulder,elbow,fingertip_x,fingertip_y,fingertip_z,ep_shoulder,ep_elbow,ep_desired_shoulder,ep_desired_elbow,cup_contact,handle_contact,reward";

fn num(x: f64) -> String {
    if x.is_nan() {
        String::new()
    } else {
        format!("{x}")
    }
}

/// Append the rows of one trial to a trajectory CSV text.
pub fn traj_rows(out: &mut String, trial: usize, start_deg: (f64, f64), rows: &[TrajRow]) {
    use std::fmt::Write as _;
    for r in rows {
        let _ = writeln!(
            out,
            "{trial},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            start_deg.0,
            start_deg.1,
            num(r.time),
            num(r.shoulder),
            num(r.elbow),
            num(r.tip[0]),
            num(r.tip[1]),
            num(r.tip[2]),
            num(r.ep[0]),
            num(r.ep[1]),
            num(r.ep_desired[0]),
            num(r.ep_desired[1]),
            r.cup_contact as u8,
            r.handle_contact as u8,
            num(r.reward)
        );
    }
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
        assert_eq!(
            decode_checkpoint_bytes(p, &bytes).unwrap(),
            (h.clone(), state.clone())
        );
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
            let e = decode_checkpoint_bytes(p, &bytes[..n])
                .unwrap_err()
                .to_string();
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
