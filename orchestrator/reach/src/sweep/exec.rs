//! One run of a sweep: a training run in its folder (started, resumed from its
//! checkpoint, or skipped when finished), the Fig. 8 leads of the trained learner and
//! whether its trial passes south of the cup, the Fig. 7 exploration, the EP measures of the
//! trained evaluation (`claims::ep`), the report with `report`, and its record
//! `sweep-run.json` (status, error, wall time), which the collection reads; in a screen
//! (`mode = "screen"`), the screen of [`crate::screen`] instead of training (`screen.json`);
//! once per setting, the world check (`world.json` in the setting's folder).

use std::path::Path;
use std::time::Instant;

use anyhow::Result;

use crate::output::Output;
use serde::{Deserialize, Serialize};

use super::plan::{Plan, Run};
use super::spec::{Mode, SweepSpec};
use crate::claims::ep;
use crate::protocol::checkpoint::{CHECKPOINT, CHECKPOINT_PREV};
use crate::protocol::probes;
use crate::protocol::{Rig, RunConfig, Trainer};
use crate::report::fig8;
use crate::runfolder::{read_json, trajectory, write_json};
use crate::{screen, world};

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
    /// The Fig. 8 trial (trained, from 90/90 deg) passes south of the cup before it touches
    /// the handle (`None`: no such trial, or no cup).
    #[serde(default)]
    pub fig8_south: Option<bool>,
    /// Arm-map cells the Fig. 7 exploration visits at A = 0.1 (`None`: not measured).
    #[serde(default)]
    pub fig7_cells_a01: Option<u32>,
    /// Fig. 7's RMS spread of the fingertip at A = 0.1, 0.3, 0.6, 0.9, m (empty: not measured).
    #[serde(default)]
    pub fig7_spread_m: Vec<f64>,
    /// The EP measures of the trained evaluation (`None`: not measured, or a record written
    /// before objective v3).
    #[serde(default)]
    pub ep: Option<ep::EpMeasures>,
}

/// What a run adds to its training, for the record.
#[derive(Debug, Clone, Default)]
struct Measures {
    leads: [Option<f64>; 2],
    south: Option<bool>,
    cells: Option<u32>,
    spread: Vec<f64>,
    ep: Option<ep::EpMeasures>,
}

impl RunRecord {
    pub fn read(dir: &Path) -> Option<RunRecord> {
        read_json(&dir.join(RECORD)).ok()
    }
}

/// Fig. 8 (leads, south pass) of the trained learner in `dir`, Fig. 7 (cells visited at
/// A = 0.1, spreads) and the EP measures of the trained evaluation.
fn measures(cfg: &RunConfig, dir: &Path) -> Result<Measures> {
    let mut rig = Rig::new(cfg)?;
    let rows = probes::fig8_trial(&mut rig, dir, cfg.ability_end, cfg.timeout_cycles)?;
    let geometry = probes::geometry(&mut rig)?;
    rig.terminate()?;
    let (cells, spread) = screen::fig7_measures(cfg)?;
    let trained = dir.join("eval_trained.csv");
    let ep = if trained.is_file() { ep::measure(&trajectory::read(&trained)?) } else { None };
    Ok(Measures {
        leads: rows.as_ref().map(|r| fig8::leads(r).inversion_s).unwrap_or([None, None]),
        south: rows.as_ref().zip(geometry.as_ref()).map(|(r, g)| fig8::passes_south(r, g)),
        cells: crate::claims::at_ability(&cells, crate::claims::C4_ABILITIES.0),
        spread: spread.iter().map(|s| s.1).collect(),
        ep,
    })
}

/// The world check of a run's setting, once: `world.json` in the setting's folder.
fn world_of(cfg: &RunConfig, setting_dir: &Path) -> Result<()> {
    if setting_dir.join(world::WORLD_FILE).is_file() {
        return Ok(());
    }
    let mut rig = Rig::new(cfg)?;
    let w = world::check(&mut rig, world::RESOLUTION_DEG)?;
    rig.terminate()?;
    world::write(&w, setting_dir)
}

fn train(cfg: RunConfig, dir: &Path) -> Result<()> {
    let started = dir.join("run.json").is_file() || dir.join(CHECKPOINT).exists() || dir.join(CHECKPOINT_PREV).exists();
    let trainer = if started {
        Trainer::resume(dir, Output::Quiet)?
    } else {
        // A failed attempt may have left an empty or partial folder without run.json.
        if dir.exists() {
            std::fs::remove_dir_all(dir)?;
        }
        Trainer::start(cfg, dir, Output::Quiet)?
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
    let result = (|| -> Result<Measures> {
        let cfg = plan.config(spec, run).map_err(anyhow::Error::msg)?;
        world_of(&cfg, &plan.setting_dir(run.setting))?;
        if spec.mode == Mode::Screen {
            std::fs::create_dir_all(&dir)?;
            screen::run(&cfg)?.write(&dir)?;
            return Ok(Measures::default());
        }
        train(cfg.clone(), &dir)?;
        let m = measures(&cfg, &dir)?;
        if spec.report {
            crate::report::write_report(&dir)?;
        }
        Ok(m)
    })();
    let record = match result {
        Ok(m) => RunRecord {
            status: Status::Ok,
            error: None,
            wall_s: t0.elapsed().as_secs_f64(),
            inversion_lead_s: m.leads,
            fig8_south: m.south,
            fig7_cells_a01: m.cells,
            fig7_spread_m: m.spread,
            ep: m.ep,
        },
        Err(e) => RunRecord {
            status: Status::Failed,
            error: Some(format!("{e:#}")),
            wall_s: t0.elapsed().as_secs_f64(),
            inversion_lead_s: [None, None],
            fig8_south: None,
            fig7_cells_a01: None,
            fig7_spread_m: Vec::new(),
            ep: None,
        },
    };
    std::fs::create_dir_all(&dir)?;
    write_json(&dir.join(RECORD), &record)?;
    Ok(record)
}
