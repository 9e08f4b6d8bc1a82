//! Evaluation trajectories (`eval_<condition>.csv`): one row per plant sample of every
//! valid trial, with the EPs the learner issued at it.

use std::fmt::Write as _;
use std::path::Path;

use anyhow::{anyhow, Context, Result};

use super::cells::number;
use super::write_atomic;

/// One sample of a trial: the plant's outputs and the EPs issued at them (NaN where none
/// was issued: the last sample of a trial that timed out).
#[derive(Debug, Clone, Copy)]
pub struct TrajRow {
    pub time: f64,
    pub shoulder: f64,
    pub elbow: f64,
    pub tip: [f64; 3],
    /// The eye's pan and tilt (not written to the CSV).
    pub gaze: [f64; 2],
    pub ep: [f64; 2],
    pub ep_desired: [f64; 2],
    pub cup_contact: bool,
    pub handle_contact: bool,
    pub reward: f64,
}

/// The CSV header (angles in rad except the start posture's).
pub const HEADER: &str = "trial,start_shoulder_deg,start_elbow_deg,time,shoulder,elbow,fingertip_x,fingertip_y,fingertip_z,ep_shoulder,ep_elbow,ep_desired_shoulder,ep_desired_elbow,cup_contact,handle_contact,reward";

/// Append the rows of trial `trial` to CSV text.
pub fn push_rows(out: &mut String, trial: usize, start_deg: (f64, f64), rows: &[TrajRow]) {
    for r in rows {
        let _ = writeln!(
            out,
            "{trial},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            start_deg.0,
            start_deg.1,
            number(r.time),
            number(r.shoulder),
            number(r.elbow),
            number(r.tip[0]),
            number(r.tip[1]),
            number(r.tip[2]),
            number(r.ep[0]),
            number(r.ep[1]),
            number(r.ep_desired[0]),
            number(r.ep_desired[1]),
            r.cup_contact as u8,
            r.handle_contact as u8,
            number(r.reward)
        );
    }
}

/// Write the trajectories of an evaluation: each trial's start posture (rad) and rows
/// (trial k = the k-th posture; skipped postures have no rows).
pub fn write<'a>(path: &Path, runs: impl IntoIterator<Item = ((f64, f64), &'a [TrajRow])>) -> Result<()> {
    let mut text = String::from(HEADER);
    text.push('\n');
    for (k, (start, rows)) in runs.into_iter().enumerate() {
        push_rows(&mut text, k, (start.0.to_degrees(), start.1.to_degrees()), rows);
    }
    write_atomic(path, text.as_bytes())
}

/// One row read back (what the report uses of it).
#[derive(Debug, Clone, Copy)]
pub struct Sample {
    pub trial: usize,
    /// Start posture, deg.
    pub start: (f64, f64),
    pub time: f64,
    /// Fingertip, m.
    pub x: f64,
    pub y: f64,
    /// EP_d, rad (NaN where none was issued).
    pub epd: (f64, f64),
    /// Shoulder and elbow angles, rad.
    pub joints: (f64, f64),
    /// `handle_contact` at this sample.
    pub handle_contact: bool,
}

/// Read an `eval_<condition>.csv`; a missing column is an error naming it.
pub fn read(path: &Path) -> Result<Vec<Sample>> {
    let mut rdr = csv::Reader::from_path(path).with_context(|| format!("cannot read {}", path.display()))?;
    let h = rdr.headers()?.clone();
    let col = |n: &str| h.iter().position(|c| c == n).ok_or_else(|| anyhow!("{}: no column {n}", path.display()));
    let c = [
        col("trial")?,
        col("start_shoulder_deg")?,
        col("start_elbow_deg")?,
        col("time")?,
        col("fingertip_x")?,
        col("fingertip_y")?,
        col("ep_desired_shoulder")?,
        col("ep_desired_elbow")?,
        col("shoulder")?,
        col("elbow")?,
        col("handle_contact")?,
    ];
    let mut out = Vec::new();
    for rec in rdr.records() {
        let rec = rec.with_context(|| format!("{}: unreadable row", path.display()))?;
        let f = |k: usize| -> f64 { rec.get(c[k]).and_then(|s| s.parse().ok()).unwrap_or(f64::NAN) };
        out.push(Sample {
            trial: f(0) as usize,
            start: (f(1), f(2)),
            time: f(3),
            x: f(4),
            y: f(5),
            epd: (f(6), f(7)),
            joints: (f(8), f(9)),
            handle_contact: f(10) == 1.0,
        });
    }
    Ok(out)
}
