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
//! [`TrialSpec`]. The loop does nothing but step: what is done beside it (the bench's
//! timing, the trace rows, the recorded trajectory) is a [`TrialObserver`].

use std::io::Write;
use std::time::Instant;

use anyhow::Result;

use super::rig::{Rig, StepSplit};
use super::schedule::Schedule;
use super::DT;
use crate::runfolder::{Touch, TrajRow};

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
}

impl TrialSpec<'_> {
    /// An evaluation trial: learning off at `ability`, ends on the reward or the timeout.
    pub fn frozen(ability: f64, timeout: u32) -> TrialSpec<'static> {
        TrialSpec { drive: Drive::Frozen { ability }, timeout, stop_on_reward: true }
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

/// Which FMU a step is of.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Part {
    Learner,
    Plant,
}

/// One plant step as the loop saw it.
#[derive(Debug, Clone, Copy)]
pub struct PlantStep {
    /// Plant steps of this trial so far (this one included).
    pub cycles: u32,
    /// The global training cycle after this step (0 when frozen).
    pub cycles_done: u64,
    /// The ability the learner was given for this cycle.
    pub ability: f64,
    pub reward: f64,
    pub handle: bool,
    pub cup: bool,
}

/// What is done beside the trial loop; every hook sees the rig read-only. The defaults
/// do nothing, so an observer implements only what it needs.
pub trait TrialObserver {
    /// Before the first learner step, with the plant at the start posture.
    fn on_start(&mut self, _rig: &Rig) {}
    /// Just before the doStep of `part` (set + doStep + get follow).
    fn before_step(&mut self, _part: Part) {}
    /// Just after the doStep of `part`.
    fn after_step(&mut self, _part: Part) {}
    /// After each learner step (its outputs are in the store).
    fn on_learner(&mut self, _rig: &Rig) {}
    /// After each plant step (its outputs are in the store).
    fn on_plant(&mut self, _rig: &Rig, _step: &PlantStep) -> Result<()> {
        Ok(())
    }
    /// When the trial has ended.
    fn on_end(&mut self, _rig: &Rig, _out: &TrialOut) {}
}

/// Nothing beside the loop.
impl TrialObserver for () {}

impl<O: TrialObserver + ?Sized> TrialObserver for &mut O {
    fn on_start(&mut self, rig: &Rig) {
        (**self).on_start(rig)
    }
    fn before_step(&mut self, part: Part) {
        (**self).before_step(part)
    }
    fn after_step(&mut self, part: Part) {
        (**self).after_step(part)
    }
    fn on_learner(&mut self, rig: &Rig) {
        (**self).on_learner(rig)
    }
    fn on_plant(&mut self, rig: &Rig, step: &PlantStep) -> Result<()> {
        (**self).on_plant(rig, step)
    }
    fn on_end(&mut self, rig: &Rig, out: &TrialOut) {
        (**self).on_end(rig, out)
    }
}

impl<O: TrialObserver> TrialObserver for Option<O> {
    fn on_start(&mut self, rig: &Rig) {
        if let Some(o) = self {
            o.on_start(rig)
        }
    }
    fn before_step(&mut self, part: Part) {
        if let Some(o) = self {
            o.before_step(part)
        }
    }
    fn after_step(&mut self, part: Part) {
        if let Some(o) = self {
            o.after_step(part)
        }
    }
    fn on_learner(&mut self, rig: &Rig) {
        if let Some(o) = self {
            o.on_learner(rig)
        }
    }
    fn on_plant(&mut self, rig: &Rig, step: &PlantStep) -> Result<()> {
        match self {
            Some(o) => o.on_plant(rig, step),
            None => Ok(()),
        }
    }
    fn on_end(&mut self, rig: &Rig, out: &TrialOut) {
        if let Some(o) = self {
            o.on_end(rig, out)
        }
    }
}

/// Both observers, the first one's hooks first.
impl<A: TrialObserver, B: TrialObserver> TrialObserver for (A, B) {
    fn on_start(&mut self, rig: &Rig) {
        self.0.on_start(rig);
        self.1.on_start(rig);
    }
    fn before_step(&mut self, part: Part) {
        self.0.before_step(part);
        self.1.before_step(part);
    }
    fn after_step(&mut self, part: Part) {
        self.0.after_step(part);
        self.1.after_step(part);
    }
    fn on_learner(&mut self, rig: &Rig) {
        self.0.on_learner(rig);
        self.1.on_learner(rig);
    }
    fn on_plant(&mut self, rig: &Rig, step: &PlantStep) -> Result<()> {
        self.0.on_plant(rig, step)?;
        self.1.on_plant(rig, step)
    }
    fn on_end(&mut self, rig: &Rig, out: &TrialOut) {
        self.0.on_end(rig, out);
        self.1.on_end(rig, out);
    }
}

/// The trajectory of a trial: one sample per plant output, the first at the start
/// posture; each row carries the EPs the learner issued at it (the last one none, NaN,
/// unless the trial ended on a reward). Cleared at each trial's start.
#[derive(Debug, Default)]
pub struct Recorder {
    pub rows: Vec<TrajRow>,
}

impl Recorder {
    pub fn with_capacity(n: usize) -> Recorder {
        Recorder { rows: Vec::with_capacity(n) }
    }

    /// The EPs the plant was stepped with (one per plant step, in order): for replaying
    /// the plant alone (`reach bench`).
    pub fn eps(&self) -> Vec<[f64; 2]> {
        let n = self.rows.len().saturating_sub(1);
        self.rows[..n].iter().map(|r| r.ep).collect()
    }
}

impl TrialObserver for Recorder {
    fn on_start(&mut self, rig: &Rig) {
        self.rows.clear();
        self.rows.push(rig.sample(0));
    }
    fn on_learner(&mut self, rig: &Rig) {
        if let Some(last) = self.rows.last_mut() {
            (last.ep, last.ep_desired) = rig.eps();
        }
    }
    fn on_plant(&mut self, rig: &Rig, step: &PlantStep) -> Result<()> {
        self.rows.push(rig.sample(step.cycles));
        Ok(())
    }
}

/// One trace.csv line per plant step (see `runfolder::TRACE_HEADER`).
pub struct Tracer<'a> {
    pub out: &'a mut dyn Write,
    /// The trial number written on each line.
    pub trial: u64,
}

impl TrialObserver for Tracer<'_> {
    fn on_plant(&mut self, rig: &Rig, s: &PlantStep) -> Result<()> {
        let (ep, _) = rig.eps();
        writeln!(
            self.out,
            "{},{},{},{},{},{},{},{}",
            s.cycles_done, self.trial, s.ability, s.reward, s.handle as u8, s.cup as u8, ep[0], ep[1]
        )?;
        Ok(())
    }
}

/// The wall time inside the FMU steps (set + doStep + get), summed over trials (`reach
/// bench`).
#[derive(Debug, Default)]
pub struct Timer {
    pub split: StepSplit,
    t0: Option<Instant>,
}

impl TrialObserver for Timer {
    #[inline]
    fn before_step(&mut self, _part: Part) {
        self.t0 = Some(Instant::now());
    }
    #[inline]
    fn after_step(&mut self, part: Part) {
        if let Some(t0) = self.t0.take() {
            let s = t0.elapsed().as_secs_f64();
            match part {
                Part::Learner => self.split.learner_s += s,
                Part::Plant => self.split.plant_s += s,
            }
        }
    }
}

impl Rig {
    /// Run one trial from an initialized plant (see [`Rig::start_plant`]), with `obs`
    /// beside the loop.
    pub fn run_trial(&mut self, mut spec: TrialSpec<'_>, mut obs: impl TrialObserver) -> Result<TrialOut> {
        let (p, l) = (self.io.plant, self.io.learner);
        let learning = matches!(spec.drive, Drive::Training { .. });
        let mut cycles: u32 = 0;
        let mut reached = false;
        let mut cup_hit = false;
        let mut touch = None;
        obs.on_start(self);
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
            obs.before_step(Part::Learner);
            self.sys.step(l, tl, DT)?;
            obs.after_step(Part::Learner);
            self.learner_steps += 1;
            obs.on_learner(self);
            if reached {
                break;
            }
            obs.before_step(Part::Plant);
            self.sys.step(p, cycles as f64 * DT, DT)?;
            obs.after_step(Part::Plant);
            cycles += 1;
            let cycles_done = match &mut spec.drive {
                Drive::Training { cycles_done, .. } => {
                    **cycles_done += 1;
                    **cycles_done
                }
                Drive::Frozen { .. } => 0,
            };
            let reward_value = self.sys.real(self.io.reward);
            let reward = reward_value > 0.5;
            let handle = self.sys.boolean(self.io.handle);
            let cup = self.sys.boolean(self.io.cup);
            if reward != handle {
                self.reward_mismatch += 1;
            }
            let step = PlantStep { cycles, cycles_done, ability, reward: reward_value, handle, cup };
            obs.on_plant(self, &step)?;
            if reward && spec.stop_on_reward {
                reached = true;
                touch = self.handle_touch(cycles)?;
            } else if cup && !reward {
                cup_hit = true;
            }
        }
        let out = TrialOut { cycles, reached, cup_hit, touch };
        obs.on_end(self, &out);
        Ok(out)
    }
}
