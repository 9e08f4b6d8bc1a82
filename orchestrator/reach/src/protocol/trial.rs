//! The trial loop: one master cycle after another from an initialized plant, in the
//! step order of docs/design.md ("One master step"):
//!
//! 1. the learner's inputs: plant outputs at t (through the connections), `ability`,
//!    `trial_start` (first cycle only) and `learning` from the protocol;
//! 2. learner doStep: it learns from the surprise and issues EP_n;
//! 3. plant doStep with the learner's EPs.
//!
//! A trial ends on the reward (after one last learner step that shows it the rewarded
//! step), at the timeout, or when the training budget is spent. Training, evaluations,
//! the report's co-simulations and the bench all run this one loop; what differs is the
//! [`TrialSpec`].

use std::io::Write;

use anyhow::Result;

use super::rig::Rig;
use super::schedule::Schedule;
use super::DT;
use crate::runfolder::Touch;

/// How the learner is driven during a trial.
pub enum Drive<'a> {
    /// Learning on; the ability follows the schedule at the global training cycle
    /// `cycles_done`, which each plant step advances; the trial also ends when
    /// `cycles_done` reaches the schedule's cycles (the training budget).
    Training { schedule: Schedule, cycles_done: &'a mut u64 },
    /// Learning off at a fixed ability (evaluations, the report's co-simulations).
    Frozen { ability: f64 },
}

/// What a trial does.
pub struct TrialSpec<'a> {
    pub drive: Drive<'a>,
    /// Plant steps after which the trial ends without reward.
    pub timeout: u32,
    /// End on the reward (a trial); `false` runs all `timeout` cycles and ignores the
    /// reward (the Fig. 7 exploration test).
    pub stop_on_reward: bool,
    /// Keep every sample in [`Rig::trajectory`].
    pub record: bool,
    /// Write one line per cycle (trace.csv) with this trial number.
    pub trace: Option<(&'a mut dyn Write, u64)>,
}

impl TrialSpec<'_> {
    /// An evaluation trial: learning off at `ability`, ends on the reward or the timeout.
    pub fn frozen(ability: f64, timeout: u32, record: bool) -> TrialSpec<'static> {
        TrialSpec { drive: Drive::Frozen { ability }, timeout, stop_on_reward: true, record, trace: None }
    }
}

/// How a trial ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TrialOut {
    /// Plant steps (the time to reach is cycles x 0.01 s).
    pub cycles: u32,
    /// The handle was touched (reward 1).
    pub reached: bool,
    /// `cup_contact` on a plant step before the rewarded one.
    pub cup_hit: bool,
    /// Which hand part touched the handle on the rewarded step, when the plant says so.
    pub touch: Option<Touch>,
}

impl Rig {
    /// Run one trial from an initialized plant (see [`Rig::start_plant`]).
    pub fn run_trial(&mut self, mut spec: TrialSpec<'_>) -> Result<TrialOut> {
        let (p, l) = (self.io.plant, self.io.learner);
        let learning = matches!(spec.drive, Drive::Training { .. });
        let mut cycles: u32 = 0;
        let mut reached = false;
        let mut cup_hit = false;
        let mut touch = None;
        if spec.record {
            self.traj.clear();
            let r = self.sample(0);
            self.traj.push(r);
        }
        loop {
            if !reached {
                if cycles >= spec.timeout {
                    break;
                }
                if let Drive::Training { schedule, cycles_done } = &spec.drive {
                    if **cycles_done >= schedule.cycles {
                        break;
                    }
                }
            }
            let ability = match &spec.drive {
                Drive::Training { schedule, cycles_done } => schedule.at(**cycles_done),
                Drive::Frozen { ability } => *ability,
            };
            let tl = self.learner_steps as f64 * DT;
            {
                let f = self.sys.fmu_mut(l);
                f.set_real(&[self.io.l_ability], &[ability], tl)?;
                f.set_boolean(&self.io.l_flags, &[(cycles == 0) as i32, learning as i32], tl)?;
            }
            let t0 = self.split.is_some().then(std::time::Instant::now);
            self.sys.step(l, tl, DT)?;
            if let (Some(t0), Some(sp)) = (t0, self.split.as_mut()) {
                sp.learner_s += t0.elapsed().as_secs_f64();
            }
            self.learner_steps += 1;
            if spec.record {
                let s = &self.sys;
                if let Some(last) = self.traj.last_mut() {
                    last.ep = [s.real(self.io.ep[0]), s.real(self.io.ep[1])];
                    last.ep_desired = [s.real(self.io.ep_desired[0]), s.real(self.io.ep_desired[1])];
                }
            }
            if reached {
                break;
            }
            let t0 = self.split.is_some().then(std::time::Instant::now);
            self.sys.step(p, cycles as f64 * DT, DT)?;
            if let (Some(t0), Some(sp)) = (t0, self.split.as_mut()) {
                sp.plant_s += t0.elapsed().as_secs_f64();
            }
            cycles += 1;
            if let Drive::Training { cycles_done, .. } = &mut spec.drive {
                **cycles_done += 1;
            }
            let reward = self.sys.real(self.io.reward) > 0.5;
            let handle = self.sys.boolean(self.io.handle);
            let cup = self.sys.boolean(self.io.cup);
            if reward != handle {
                self.reward_mismatch += 1;
            }
            if let Some((w, trial)) = spec.trace.as_mut() {
                let done = match &spec.drive {
                    Drive::Training { cycles_done, .. } => **cycles_done,
                    Drive::Frozen { .. } => 0,
                };
                writeln!(
                    w,
                    "{},{},{},{},{},{},{},{}",
                    done,
                    trial,
                    ability,
                    self.sys.real(self.io.reward),
                    handle as u8,
                    cup as u8,
                    self.sys.real(self.io.ep[0]),
                    self.sys.real(self.io.ep[1])
                )?;
            }
            if spec.record {
                let r = self.sample(cycles);
                self.traj.push(r);
            }
            if reward && spec.stop_on_reward {
                reached = true;
                touch = self.handle_touch(cycles)?;
            } else if cup && !reward {
                cup_hit = true;
            }
        }
        Ok(TrialOut { cycles, reached, cup_hit, touch })
    }
}
