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

const MAGIC: &[u8] = b"REACH-CHECKPOINT 1\n";

/// A checkpoint file: magic line, u64-LE length + JSON header, u64-LE length + the
/// learner's serialized FMU state.
pub fn encode_checkpoint(header: &serde_json::Value, state: &[u8]) -> Vec<u8> {
    let json = serde_json::to_vec_pretty(header).expect("checkpoint header serializes");
    let mut out = Vec::with_capacity(MAGIC.len() + 16 + json.len() + state.len());
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&(json.len() as u64).to_le_bytes());
    out.extend_from_slice(&json);
    out.extend_from_slice(&(state.len() as u64).to_le_bytes());
    out.extend_from_slice(state);
    out
}

pub fn is_checkpoint(bytes: &[u8]) -> bool {
    bytes.starts_with(MAGIC)
}

pub fn decode_checkpoint(path: &Path) -> Result<(serde_json::Value, Vec<u8>)> {
    let mut bytes = Vec::new();
    File::open(path)
        .and_then(|mut f| f.read_to_end(&mut bytes))
        .with_context(|| format!("cannot read checkpoint {}", path.display()))?;
    decode_checkpoint_bytes(path, &bytes)
}

pub fn decode_checkpoint_bytes(path: &Path, bytes: &[u8]) -> Result<(serde_json::Value, Vec<u8>)> {
    if !is_checkpoint(bytes) {
        bail!("{} is not a reach checkpoint", path.display());
    }
    let mut at = MAGIC.len();
    let mut take = |n: usize| -> Result<&[u8]> {
        if at + n > bytes.len() {
            bail!("{} is truncated", path.display());
        }
        let s = &bytes[at..at + n];
        at += n;
        Ok(s)
    };
    let jl = u64::from_le_bytes(take(8)?.try_into().unwrap()) as usize;
    let json: serde_json::Value = serde_json::from_slice(take(jl)?)
        .with_context(|| format!("{}: corrupt header", path.display()))?;
    let sl = u64::from_le_bytes(take(8)?.try_into().unwrap()) as usize;
    let state = take(sl)?.to_vec();
    Ok((json, state))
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
