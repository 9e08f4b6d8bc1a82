//! One run of a sweep: a training run in its folder (started, resumed from its
//! checkpoint, or skipped when finished), the Fig. 8 leads of the trained learner, the
//! report with `report`, and its record `sweep-run.json` (status, error, wall time),
//! which the collection reads.

use std::path::Path;
use std::time::Instant;

use anyhow::Result;
use serde::{Deserialize, Serialize};

use super::plan::{Plan, Run};
use super::spec::SweepSpec;
use crate::protocol::checkpoint::{CHECKPOINT, CHECKPOINT_PREV};
use crate::protocol::{Rig, RunConfig, Trainer};
use crate::report::{cosims, fig8};
use crate::runfolder::{read_json, write_json};

/// The record of a run, in its folder.
pub const RECORD: &str = "sweep-run.json";

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Status {
    Ok,
    Failed,
}

/// How a run went.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunRecord {
    pub status: Status,
    pub error: Option<String>,
    /// Wall time of the last attempt (of its resumed part, after an interruption), s.
    pub wall_s: f64,
    /// Fig. 8 inversion leads (shoulder, elbow), s.
    pub inversion_lead_s: [Option<f64>; 2],
}

impl RunRecord {
    pub fn read(dir: &Path) -> Option<RunRecord> {
        read_json(&dir.join(RECORD)).ok()
    }
}

/// The Fig. 8 inversion leads of the trained learner in `dir`.
fn leads(cfg: &RunConfig, dir: &Path) -> Result<[Option<f64>; 2]> {
    let mut rig = Rig::new(cfg)?;
    let rows = cosims::fig8_trial(&mut rig, dir, cfg.ability_end, cfg.timeout_cycles)?;
    rig.terminate()?;
    Ok(rows.map(|r| fig8::leads(&r).inversion_s).unwrap_or([None, None]))
}

fn train(cfg: RunConfig, dir: &Path) -> Result<()> {
    let started = dir.join("run.json").is_file() || dir.join(CHECKPOINT).exists() || dir.join(CHECKPOINT_PREV).exists();
    let trainer = if started {
        Trainer::resume(dir, true)?
    } else {
        // A failed attempt may have left an empty or partial folder without run.json.
        if dir.exists() {
            std::fs::remove_dir_all(dir)?;
        }
        Trainer::start(cfg, dir, true)?
    };
    trainer.run()?;
    Ok(())
}

/// Run `run` unless it finished before; returns its record (also written into its
/// folder). A failure is recorded, not returned: the other runs go on.
pub fn execute(plan: &Plan, spec: &SweepSpec, run: &Run) -> Result<RunRecord> {
    let dir = plan.run_dir(run);
    if let Some(r) = RunRecord::read(&dir) {
        if r.status == Status::Ok {
            return Ok(r);
        }
        std::fs::remove_file(dir.join(RECORD))?;
    }
    let t0 = Instant::now();
    let cfg = plan.config(spec, run);
    let result = (|| -> Result<[Option<f64>; 2]> {
        train(cfg.clone(), &dir)?;
        let l = leads(&cfg, &dir)?;
        if spec.report {
            crate::report::write_report(&dir)?;
        }
        Ok(l)
    })();
    let record = match result {
        Ok(l) => RunRecord {
            status: Status::Ok,
            error: None,
            wall_s: t0.elapsed().as_secs_f64(),
            inversion_lead_s: l,
        },
        Err(e) => RunRecord {
            status: Status::Failed,
            error: Some(format!("{e:#}")),
            wall_s: t0.elapsed().as_secs_f64(),
            inversion_lead_s: [None, None],
        },
    };
    std::fs::create_dir_all(&dir)?;
    write_json(&dir.join(RECORD), &record)?;
    Ok(record)
}
