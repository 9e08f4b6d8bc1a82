//! What the report reads of a run folder, through the run folder's types: a missing or
//! mistyped field is an error naming the file and the field.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use anyhow::Result;

use crate::runfolder::trajectory::{self, Sample};
use crate::runfolder::{self, Condition, EvalFile, RunFile, Summary, TrialRow};

/// The files of a finished training run.
pub struct RunInputs {
    pub dir: PathBuf,
    pub run: RunFile,
    pub summary: Summary,
    /// The evaluation conditions that happened.
    pub conds: BTreeMap<String, Condition>,
    /// (ability, cycle) of each evaluation.
    pub moments: BTreeMap<String, (f64, u64)>,
    pub trials: Vec<TrialRow>,
    /// eval_trained.csv (empty if absent).
    pub trained_rows: Vec<Sample>,
    /// eval_before.csv (empty if absent).
    pub before_rows: Vec<Sample>,
}

impl RunInputs {
    /// Read run.json, summary.json, eval.json, trials.csv, eval_trained.csv and
    /// eval_before.csv of `dir`.
    pub fn load(dir: &Path) -> Result<RunInputs> {
        let run = RunFile::read(dir)?;
        let summary = Summary::read(dir)?;
        let conds = EvalFile::read(dir)?.present();
        let moments = summary.moments();
        let trials = runfolder::read_trials(dir)?;
        let t = dir.join("eval_trained.csv");
        let trained_rows = if t.is_file() { trajectory::read(&t)? } else { Vec::new() };
        let b = dir.join("eval_before.csv");
        let before_rows = if b.is_file() { trajectory::read(&b)? } else { Vec::new() };
        Ok(RunInputs { dir: dir.to_owned(), run, summary, conds, moments, trials, trained_rows, before_rows })
    }

    /// The trained trajectories by trial.
    pub fn trained_by_trial(&self) -> BTreeMap<usize, Vec<Sample>> {
        let mut m: BTreeMap<usize, Vec<Sample>> = BTreeMap::new();
        for r in &self.trained_rows {
            m.entry(r.trial).or_default().push(*r);
        }
        m
    }

    /// (cup hit, reached) of trained trial `k` by eval.json.
    pub fn trained_outcome(&self, k: usize) -> (bool, bool) {
        self.conds
            .get("trained")
            .and_then(|c| c.trials.get(k))
            .map(|t| (t.cup_hit, t.reached))
            .unwrap_or((false, false))
    }
}
