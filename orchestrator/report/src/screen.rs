//! The training-free screen of a world (docs/calibration.md, objective v3, v3.2): what needs
//! no training, computed exactly as the full pipeline computes it, in a few seconds. With
//! the world check of [`crate::world`] (once per setting), one screened seed is
//!
//! - the untrained evaluation: the 64-start evaluation of a fresh learner at the schedule's
//!   first ability, the same trials as `reach train`'s "before" evaluation of that seed;
//! - Fig. 7: the exploration test with EP_d clamped at 90/90 deg at A = 0.1, 0.3, 0.6, 0.9,
//!   the same co-simulation as the report's, summarised by the arm-map cells visited and the
//!   RMS spread of the fingertip.
//!
//! `reach sweep --screen` (a sweep whose `mode` is `screen`) writes one `screen.json` per
//! run; the optimizer of the study (scripts/calibration/study.py) reads the sweep's
//! `screen.csv`.

use std::path::Path;

use anyhow::Result;
use serde::{Deserialize, Serialize};

use crate::analysis;
use crate::protocol::probes;
use crate::protocol::{contract, Rig, RunConfig};
use crate::report::phenomena;
use crate::runfolder::{read_json, write_json, Condition};

/// The file of a screened seed, in its run folder.
pub const SCREEN_FILE: &str = "screen.json";

/// screen.json.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ScreenFile {
    pub seed: u64,
    /// The untrained evaluation (as eval.json's `before`).
    pub before: Condition,
    /// Fig. 7: (ability, arm-map cells visited of 441) (empty: the learner cannot clamp EP_d).
    pub fig7_cells: Vec<(f64, u32)>,
    /// Fig. 7: (ability, RMS spread of the fingertip around its mean, m).
    pub fig7_spread_m: Vec<(f64, f64)>,
    /// The system's bindings after `--set` (as run.json's `parameters`).
    pub parameters: crate::claims::protocol::Parameters,
}

impl ScreenFile {
    pub fn read(dir: &Path) -> Result<ScreenFile> {
        read_json(&dir.join(SCREEN_FILE))
    }

    pub fn write(&self, dir: &Path) -> Result<()> {
        write_json(&dir.join(SCREEN_FILE), self)
    }

    /// Fig. 7's cells at ability `a` (`None`: not measured).
    pub fn cells_at(&self, a: f64) -> Option<u32> {
        crate::claims::at_ability(&self.fig7_cells, a)
    }

    /// Fig. 7's spread at A = 0.9 over A = 0.1's (`None`: not measured; C4's,
    /// [`crate::claims::spread_ratio`]).
    pub fn spread_ratio(&self) -> Option<f64> {
        crate::claims::spread_ratio(&self.fig7_spread_m)
    }
}

/// Fig. 7's measures: (ability, cells visited) and (ability, RMS spread, m).
pub type Fig7Measures = (Vec<(f64, u32)>, Vec<(f64, f64)>);

/// Fig. 7 of a run's settings: (ability, cells visited) and (ability, RMS spread), both
/// empty when the learner cannot clamp EP_d.
pub fn fig7_measures(cfg: &RunConfig) -> Result<Fig7Measures> {
    let mut rig = Rig::new(cfg)?;
    let can_clamp = contract::has_all(rig.learner(), &probes::CLAMP_VARS);
    let ranges = rig.ranges;
    rig.terminate()?;
    if !can_clamp {
        return Ok((Vec::new(), Vec::new()));
    }
    let runs = probes::fig7(cfg)?;
    let cells = phenomena::fig7_cells(&runs, &ranges);
    let spread = runs
        .iter()
        .map(|(a, rows)| {
            (*a, analysis::rms_spread(&rows.iter().skip(1).map(|r| (r.tip[0], r.tip[1])).collect::<Vec<_>>()))
        })
        .collect();
    Ok((cells, spread))
}

/// Screen one seed of a world: the untrained evaluation and Fig. 7.
pub fn run(cfg: &RunConfig) -> Result<ScreenFile> {
    let mut rig = Rig::new(cfg)?;
    let parameters = crate::protocol::trainer::bound_parameters(&rig);
    let before = rig.evaluate(cfg.ability_start, cfg.timeout_cycles, None)?;
    rig.terminate()?;
    let (fig7_cells, fig7_spread_m) = fig7_measures(cfg)?;
    Ok(ScreenFile { seed: cfg.seed, before, fig7_cells, fig7_spread_m, parameters })
}
