//! Evaluations: trials from a list of postures with learning off at a fixed ability,
//! the learner's state saved before and restored after (so an evaluation leaves a
//! training run unchanged). The paper's evaluation is the 8 x 8 grid of cell centres
//! (Fig. 3a); the report runs the 3 x 3 grid and single trials the same way.

use std::path::Path;

use anyhow::Result;

use super::rig::{Rig, EVAL_SLOT};
use super::trial::{Recorder, TrialOut, TrialSpec};
use super::{DT, GRID};
use crate::runfolder::{self, Condition, EvalTrial, TrajRow};

/// One trial of an evaluation.
#[derive(Debug, Clone)]
pub struct EvalRun {
    /// The start posture, rad.
    pub start: (f64, f64),
    /// `None`: the posture touched the cup right after initialization and was skipped.
    pub out: Option<TrialOut>,
    /// The samples (with `record`; empty for a skipped posture).
    pub rows: Vec<TrajRow>,
}

impl EvalRun {
    /// As a row of eval.json (angles in degrees).
    pub fn eval_trial(&self) -> EvalTrial {
        let out = self.out.unwrap_or(TrialOut { cycles: 0, reached: false, cup_hit: true, touch: None });
        EvalTrial {
            start_shoulder: self.start.0.to_degrees(),
            start_elbow: self.start.1.to_degrees(),
            cycles: out.cycles,
            reached: out.reached,
            cup_hit: out.cup_hit,
            valid: self.out.is_some(),
            touch_part: out.touch.map(|t| t.part.to_string()),
            touch_fingertip: out.touch.map(|t| t.fingertip),
        }
    }
}

impl Rig {
    /// A trial from each posture in order, learning off at `ability`, each ending on the
    /// reward or after `timeout` cycles; postures touching the cup are skipped. The
    /// learner's state and step count are restored afterwards.
    pub fn evaluate_postures(
        &mut self,
        postures: &[(f64, f64)],
        ability: f64,
        timeout: u32,
        record: bool,
    ) -> Result<Vec<EvalRun>> {
        let l = self.io.learner;
        let t = self.learner_time();
        self.sys.fmu_mut(l).save_state(EVAL_SLOT, t)?;
        let saved_steps = self.learner_steps;
        let mut runs = Vec::with_capacity(postures.len());
        let mut rec = record.then(|| Recorder::with_capacity(timeout as usize + 2));
        for &(s, e) in postures {
            if !self.start_plant(s, e)? {
                runs.push(EvalRun { start: (s, e), out: None, rows: Vec::new() });
                continue;
            }
            let out = self.run_trial(TrialSpec::frozen(ability, timeout), rec.as_mut())?;
            runs.push(EvalRun {
                start: (s, e),
                out: Some(out),
                rows: rec.as_ref().map_or_else(Vec::new, |r| r.rows.clone()),
            });
        }
        let t_end = self.learner_time();
        self.sys.fmu_mut(l).restore_state(EVAL_SLOT, t_end)?;
        self.learner_steps = saved_steps;
        Ok(runs)
    }

    /// The paper's evaluation: the 64 trials of the 8 x 8 grid. Writes the trajectories
    /// to `traj_path` (see [`runfolder::trajectory`]).
    pub fn evaluate(&mut self, ability: f64, timeout: u32, traj_path: Option<&Path>) -> Result<Condition> {
        let grid = self.ranges.evaluation(GRID, self.eval_grid);
        let runs = self.evaluate_postures(&grid, ability, timeout, traj_path.is_some())?;
        if let Some(p) = traj_path {
            runfolder::trajectory::write(p, runs.iter().map(|r| (r.start, &r.rows[..])))?;
        }
        Ok(Condition::from_trials(runs.iter().map(EvalRun::eval_trial).collect(), DT))
    }
}
