//! The paper's protocol over a plant FMU and a learner FMU: training trials from random
//! collision-free postures, the ability schedule, the three 64-posture evaluations,
//! results, checkpoints and resume.

use std::fs::{File, OpenOptions};
use std::io::{BufWriter, IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{anyhow, bail, Context, Result};
use indicatif::{ProgressBar, ProgressStyle};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::fmu::{Fmu, VarType};
use crate::locate;
use crate::results::{self, Condition, EvalTrial, TrajRow};
use crate::ssp::{SystemStructure, Value};
use crate::system::{contract_mismatches, learner_contract, plant_contract, Slot, Sources, System};

/// Master step, s.
pub const DT: f64 = 0.01;
/// Grid of the evaluation (8 x 8).
pub const GRID: usize = 8;

const EVAL_SLOT: usize = 0;
const CKPT_SLOT: usize = 1;
const CHECKPOINT_FORMAT: u32 = 1;
const MAX_INVALID_IN_A_ROW: u64 = 10_000;

/// Everything that determines a training run (saved in run.json and in checkpoints).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct RunConfig {
    pub cycles: u64,
    pub seed: u64,
    /// `None`: the default system (systems/paper/SystemStructure.ssd).
    pub system: Option<PathBuf>,
    pub plant: Option<PathBuf>,
    pub learner: Option<PathBuf>,
    pub checkpoint_every: u64,
    pub postures: Option<PathBuf>,
    pub trace: bool,
    pub timeout_cycles: u32,
    pub ability_start: f64,
    pub ability_end: f64,
    pub fmu_logging: bool,
    /// Parameter overrides `COMPONENT.NAME=VALUE` (`--set`), applied after the system's
    /// own parameter bindings, in order.
    #[serde(default)]
    pub set: Vec<String>,
}

impl RunConfig {
    pub fn paper(cycles: u64, seed: u64) -> RunConfig {
        RunConfig {
            cycles,
            seed,
            system: None,
            plant: None,
            learner: None,
            checkpoint_every: 20_000,
            postures: None,
            trace: false,
            timeout_cycles: 600,
            ability_start: 0.1,
            ability_end: 0.9,
            fmu_logging: false,
            set: Vec::new(),
        }
    }
}

/// Joint ranges (rad) of the arm map, for random postures and the evaluation grid.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq)]
pub struct Ranges {
    pub shoulder: (f64, f64),
    pub elbow: (f64, f64),
}

/// Store slots and value references the protocol uses, resolved once.
struct Io {
    plant: usize,
    learner: usize,
    reward: usize,
    handle: usize,
    cup: usize,
    shoulder: usize,
    elbow: usize,
    tip: [usize; 3],
    ep: [usize; 2],
    ep_desired: [usize; 2],
    l_ability: u32,
    l_flags: [u32; 2], // trial_start, learning
}

#[derive(Debug, Clone, Copy)]
pub(crate) enum Mode {
    Train,
    Eval { ability: f64 },
}

#[derive(Debug, Clone, Copy)]
pub struct TrialOut {
    pub cycles: u32,
    pub reached: bool,
    pub cup_hit: bool,
}

/// The FMUs wired for the protocol.
pub struct Rig {
    pub sys: System,
    io: Io,
    pub ranges: Ranges,
    plant_initialized: bool,
    /// Learner steps so far: its communication point is `learner_steps * DT`.
    pub learner_steps: u64,
    pub reward_mismatch: u64,
    traj: Vec<TrajRow>,
    /// When set (by `reach bench`), [`Rig::run_trial`] adds the wall time of each learner
    /// and each plant step (set + doStep + get) here, in seconds.
    pub split: Option<StepSplit>,
}

/// Wall time inside the FMU steps of [`Rig::run_trial`], seconds.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct StepSplit {
    pub learner_s: f64,
    pub plant_s: f64,
}

fn real_slot(sys: &System, c: usize, v: &str) -> Result<usize> {
    match sys.slot(c, v) {
        Some(Slot::Real(i)) => Ok(i),
        _ => Err(anyhow!("{} must be Real", sys.describe(c, v))),
    }
}
fn bool_slot(sys: &System, c: usize, v: &str) -> Result<usize> {
    match sys.slot(c, v) {
        Some(Slot::Boolean(i)) => Ok(i),
        _ => Err(anyhow!("{} must be Boolean", sys.describe(c, v))),
    }
}

fn range_param(sys: &System, l: usize, name: &str, default: f64) -> f64 {
    if let Some((_, v)) = sys.params[l].iter().find(|(n, _)| n == name) {
        if let Some(x) = v.as_f64() {
            return x;
        }
    }
    match sys.comps[l].var(name).and_then(|v| v.start.clone()) {
        Some(Value::Real(x)) => x,
        _ => default,
    }
}

/// Check an FMU against a contract: every mismatch, one per line.
pub fn check_contract(role: &str, f: &Fmu) -> Result<()> {
    let contract = if role == "plant" {
        plant_contract()
    } else {
        learner_contract()
    };
    let m = contract_mismatches(f, &contract);
    if !m.is_empty() {
        bail!(
            "{} ({}) does not satisfy the {} contract of DESIGN.md:\n  - {}",
            role,
            f.file,
            if role == "plant" {
                "ArmPlant"
            } else {
                "ReachLearner"
            },
            m.join("\n  - ")
        );
    }
    Ok(())
}

impl Rig {
    /// Load the system, check both FMUs, wire them and initialize the learner.
    pub fn new(cfg: &RunConfig) -> Result<Rig> {
        Rig::new_with(cfg, &[])
    }

    /// [`Rig::new`] with extra learner parameters set at its initialization (after the
    /// system's), e.g. `clamp_desired` for the Fig. 7 exploration test.
    pub fn new_with(cfg: &RunConfig, learner_extra: &[(&str, Value)]) -> Result<Rig> {
        let ssd = match &cfg.system {
            Some(p) => p.clone(),
            None => locate::default_system()?,
        };
        let mut ss = if ssd.extension().is_some_and(|e| e == "ssp") {
            bail!(
                "{}: training reads a .ssd; unpack the .ssp or use `reach run` for archives",
                ssd.display()
            );
        } else {
            SystemStructure::read(&ssd)?
        };
        ss.apply_set_args(&cfg.set)?;
        let names: Vec<&str> = ss.components.iter().map(|c| c.name.as_str()).collect();
        if ss.components.len() != 2
            || ss.component("plant").is_none()
            || ss.component("learner").is_none()
        {
            bail!(
                "{}: the protocol needs exactly two components named 'plant' and 'learner' (found: {})",
                ss.path.display(),
                names.join(", ")
            );
        }
        for c in &ss.connections {
            if c.end.element.as_deref() == Some("learner")
                && ["trial_start", "ability", "learning"].contains(&c.end.connector.as_str())
            {
                bail!(
                    "{}: learner.{} is set by the protocol and must not be connected",
                    ss.path.display(),
                    c.end.connector
                );
            }
        }
        let mut sources = Sources {
            fallback_dirs: locate::fmu_dirs(),
            ..Default::default()
        };
        if let Some(p) = &cfg.plant {
            sources.overrides.insert("plant".into(), p.clone());
        }
        if let Some(p) = &cfg.learner {
            sources.overrides.insert("learner".into(), p.clone());
        }
        // Contract check before wiring, so a wrong plant is refused with every mismatch.
        let monitor: Vec<(&str, &str)> = vec![
            ("plant", "shoulder"),
            ("plant", "elbow"),
            ("plant", "gaze_pan"),
            ("plant", "gaze_tilt"),
            ("plant", "fingertip_x"),
            ("plant", "fingertip_y"),
            ("plant", "fingertip_z"),
            ("plant", "reward"),
            ("plant", "handle_contact"),
            ("plant", "cup_contact"),
            ("learner", "ep_shoulder"),
            ("learner", "ep_elbow"),
            ("learner", "ep_desired_shoulder"),
            ("learner", "ep_desired_elbow"),
        ];
        let sys = System::build_checked(ss, &sources, &monitor, cfg.fmu_logging, &|name, f| {
            check_contract(name, f)?;
            if name == "learner" {
                f.require_states(true).map_err(|e| anyhow!(e))?;
            }
            Ok(())
        })?;
        let p = sys.index("plant").unwrap();
        let l = sys.index("learner").unwrap();
        let lf = &sys.comps[l];
        let l_ability = lf.var("ability").unwrap().vr;
        let l_flags = [
            lf.var("trial_start").unwrap().vr,
            lf.var("learning").unwrap().vr,
        ];
        let io = Io {
            plant: p,
            learner: l,
            reward: real_slot(&sys, p, "reward")?,
            handle: bool_slot(&sys, p, "handle_contact")?,
            cup: bool_slot(&sys, p, "cup_contact")?,
            shoulder: real_slot(&sys, p, "shoulder")?,
            elbow: real_slot(&sys, p, "elbow")?,
            tip: [
                real_slot(&sys, p, "fingertip_x")?,
                real_slot(&sys, p, "fingertip_y")?,
                real_slot(&sys, p, "fingertip_z")?,
            ],
            ep: [
                real_slot(&sys, l, "ep_shoulder")?,
                real_slot(&sys, l, "ep_elbow")?,
            ],
            ep_desired: [
                real_slot(&sys, l, "ep_desired_shoulder")?,
                real_slot(&sys, l, "ep_desired_elbow")?,
            ],
            l_ability,
            l_flags,
        };
        let ranges = Ranges {
            shoulder: (
                range_param(&sys, l, "shoulder_min", 0.0),
                range_param(&sys, l, "shoulder_max", 180f64.to_radians()),
            ),
            elbow: (
                range_param(&sys, l, "elbow_min", 0.0),
                range_param(&sys, l, "elbow_max", 160f64.to_radians()),
            ),
        };
        let mut rig = Rig {
            sys,
            io,
            ranges,
            plant_initialized: false,
            learner_steps: 0,
            reward_mismatch: 0,
            traj: Vec::with_capacity(cfg.timeout_cycles as usize + 2),
            split: None,
        };
        // The learner: instantiated and initialized once, never reset.
        let mut extra: Vec<(&str, Value)> = Vec::new();
        if let Some(v) = rig.sys.comps[l].var("seed") {
            if v.ty == VarType::Integer {
                extra.push((
                    "seed",
                    Value::Integer((cfg.seed % (i32::MAX as u64)) as i64),
                ));
            }
        }
        extra.extend(learner_extra.iter().cloned());
        rig.sys.initialize(l, 0.0, &extra)?;
        Ok(rig)
    }

    pub fn plant(&self) -> &Fmu {
        &self.sys.comps[self.io.plant]
    }
    pub fn learner(&self) -> &Fmu {
        &self.sys.comps[self.io.learner]
    }
    pub fn learner_time(&self) -> f64 {
        self.learner_steps as f64 * DT
    }

    /// Reset and initialize the plant at a posture. Returns false if the posture is
    /// invalid (cup or handle contact right after initialization).
    pub fn start_plant(&mut self, shoulder: f64, elbow: f64) -> Result<bool> {
        let p = self.io.plant;
        let extra = [
            ("shoulder_start", Value::Real(shoulder)),
            ("elbow_start", Value::Real(elbow)),
        ];
        if self.plant_initialized {
            self.sys.reinitialize(p, 0.0, &extra)?;
        } else {
            self.sys.initialize(p, 0.0, &extra)?;
            self.plant_initialized = true;
        }
        Ok(self.sys.boolean[self.io.cup] == 0
            && self.sys.boolean[self.io.handle] == 0
            && self.sys.real[self.io.reward] < 0.5)
    }

    /// The EPs the plant was stepped with in the last trial run with `record` (one per
    /// plant step, in order): for replaying the plant alone (`reach bench`).
    pub(crate) fn recorded_eps(&self) -> Vec<[f64; 2]> {
        let n = self.traj.len().saturating_sub(1);
        self.traj[..n].iter().map(|r| r.ep).collect()
    }

    /// One plant step at cycle `k` of a trial with these EPs in the learner's output slots
    /// (which the plant's inputs are connected to), the learner not stepped.
    pub(crate) fn step_plant_with(&mut self, k: u32, ep: [f64; 2]) -> Result<()> {
        self.sys.real[self.io.ep[0]] = ep[0];
        self.sys.real[self.io.ep[1]] = ep[1];
        self.sys.step(self.io.plant, k as f64 * DT, DT)?;
        Ok(())
    }

    /// The plant's current outputs as trajectory row `k` (EPs not yet known: NaN).
    #[inline]
    pub fn sample(&self, k: u32) -> TrajRow {
        let s = &self.sys;
        TrajRow {
            time: k as f64 * DT,
            shoulder: s.real[self.io.shoulder],
            elbow: s.real[self.io.elbow],
            tip: [
                s.real[self.io.tip[0]],
                s.real[self.io.tip[1]],
                s.real[self.io.tip[2]],
            ],
            ep: [f64::NAN; 2],
            ep_desired: [f64::NAN; 2],
            cup_contact: s.boolean[self.io.cup] != 0,
            handle_contact: s.boolean[self.io.handle] != 0,
            reward: s.real[self.io.reward],
        }
    }

    /// One trial from an initialized plant. `budget`: training cycles still allowed;
    /// `ability(c)` for training is the schedule at global cycle `c`.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn run_trial(
        &mut self,
        mode: Mode,
        timeout: u32,
        cycles_done: &mut u64,
        budget_end: u64,
        schedule: (f64, f64, u64),
        record: bool,
        mut trace: Option<(&mut BufWriter<File>, u64)>,
    ) -> Result<TrialOut> {
        let (p, l) = (self.io.plant, self.io.learner);
        let learning = matches!(mode, Mode::Train);
        let mut cycles: u32 = 0;
        let mut reached = false;
        let mut cup_hit = false;
        if record {
            self.traj.clear();
            let r = self.sample(0);
            self.traj.push(r);
        }
        loop {
            if !reached {
                if cycles >= timeout {
                    break;
                }
                if learning && *cycles_done >= budget_end {
                    break;
                }
            }
            let ability = match mode {
                Mode::Train => {
                    let (a0, a1, n) = schedule;
                    a0 + (a1 - a0) * (*cycles_done as f64) / (n as f64)
                }
                Mode::Eval { ability } => ability,
            };
            let tl = self.learner_steps as f64 * DT;
            {
                let f = &mut self.sys.comps[l];
                f.set_real(&[self.io.l_ability], &[ability], tl)?;
                f.set_boolean(
                    &self.io.l_flags,
                    &[(cycles == 0) as i32, learning as i32],
                    tl,
                )?;
            }
            let t0 = self.split.is_some().then(std::time::Instant::now);
            self.sys.step(l, tl, DT)?;
            if let (Some(t0), Some(sp)) = (t0, self.split.as_mut()) {
                sp.learner_s += t0.elapsed().as_secs_f64();
            }
            self.learner_steps += 1;
            if record {
                let s = &self.sys;
                if let Some(last) = self.traj.last_mut() {
                    last.ep = [s.real[self.io.ep[0]], s.real[self.io.ep[1]]];
                    last.ep_desired =
                        [s.real[self.io.ep_desired[0]], s.real[self.io.ep_desired[1]]];
                }
            }
            if reached {
                break;
            }
            let tp = cycles as f64 * DT;
            let t0 = self.split.is_some().then(std::time::Instant::now);
            self.sys.step(p, tp, DT)?;
            if let (Some(t0), Some(sp)) = (t0, self.split.as_mut()) {
                sp.plant_s += t0.elapsed().as_secs_f64();
            }
            cycles += 1;
            if learning {
                *cycles_done += 1;
            }
            let reward = self.sys.real[self.io.reward] > 0.5;
            let handle = self.sys.boolean[self.io.handle] != 0;
            let cup = self.sys.boolean[self.io.cup] != 0;
            if reward != handle {
                self.reward_mismatch += 1;
            }
            if let Some((w, trial)) = trace.as_mut() {
                writeln!(
                    w,
                    "{},{},{},{},{},{},{},{}",
                    *cycles_done,
                    trial,
                    ability,
                    self.sys.real[self.io.reward],
                    handle as u8,
                    cup as u8,
                    self.sys.real[self.io.ep[0]],
                    self.sys.real[self.io.ep[1]]
                )?;
            }
            if record {
                let r = self.sample(cycles);
                self.traj.push(r);
            }
            if reward {
                reached = true;
            } else if cup {
                cup_hit = true;
            }
        }
        Ok(TrialOut {
            cycles,
            reached,
            cup_hit,
        })
    }

    /// Run learner and plant from an initialized plant for up to `max_cycles` cycles
    /// with learning off at a fixed `ability`, recording every sample (as in the
    /// evaluation trajectories). With `stop_on_reward` the run ends like a trial
    /// (the learner sees the rewarded step); otherwise contacts are ignored and it
    /// runs all cycles (the Fig. 7 exploration test).
    pub fn run_open(
        &mut self,
        ability: f64,
        max_cycles: u32,
        stop_on_reward: bool,
    ) -> Result<Vec<TrajRow>> {
        let (p, l) = (self.io.plant, self.io.learner);
        let mut rows = Vec::with_capacity(max_cycles as usize + 1);
        rows.push(self.sample(0));
        let mut reached = false;
        let mut k: u32 = 0;
        loop {
            if !reached && k >= max_cycles {
                break;
            }
            let tl = self.learner_steps as f64 * DT;
            {
                let f = &mut self.sys.comps[l];
                f.set_real(&[self.io.l_ability], &[ability], tl)?;
                f.set_boolean(&self.io.l_flags, &[(k == 0) as i32, 0], tl)?;
            }
            self.sys.step(l, tl, DT)?;
            self.learner_steps += 1;
            if let Some(last) = rows.last_mut() {
                last.ep = [self.sys.real[self.io.ep[0]], self.sys.real[self.io.ep[1]]];
                last.ep_desired = [
                    self.sys.real[self.io.ep_desired[0]],
                    self.sys.real[self.io.ep_desired[1]],
                ];
            }
            if reached {
                break;
            }
            self.sys.step(p, k as f64 * DT, DT)?;
            k += 1;
            rows.push(self.sample(k));
            if stop_on_reward && self.sys.real[self.io.reward] > 0.5 {
                reached = true;
            }
        }
        Ok(rows)
    }

    /// The evaluation grid: cell centres, shoulder-major (rad).
    pub fn grid(&self) -> Vec<(f64, f64)> {
        let (s0, s1) = self.ranges.shoulder;
        let (e0, e1) = self.ranges.elbow;
        let mut g = Vec::with_capacity(GRID * GRID);
        for i in 0..GRID {
            for j in 0..GRID {
                g.push((
                    s0 + (i as f64 + 0.5) * (s1 - s0) / GRID as f64,
                    e0 + (j as f64 + 0.5) * (e1 - e0) / GRID as f64,
                ));
            }
        }
        g
    }

    /// The 64-trial evaluation with learning off at `ability`; the learner's state is
    /// saved before and restored after. Writes the trajectories to `traj_path`.
    pub fn evaluate(
        &mut self,
        ability: f64,
        timeout: u32,
        traj_path: Option<&Path>,
    ) -> Result<Condition> {
        let l = self.io.learner;
        let t = self.learner_time();
        self.sys.comps[l].save_state(EVAL_SLOT, t)?;
        let saved_steps = self.learner_steps;
        let mut trials = Vec::with_capacity(GRID * GRID);
        let mut text = String::new();
        if traj_path.is_some() {
            text.push_str(results::TRAJ_HEADER);
            text.push('\n');
        }
        let mut dummy = 0u64;
        for (k, (s, e)) in self.grid().into_iter().enumerate() {
            let deg = (s.to_degrees(), e.to_degrees());
            if !self.start_plant(s, e)? {
                trials.push(EvalTrial {
                    start_shoulder: deg.0,
                    start_elbow: deg.1,
                    cycles: 0,
                    reached: false,
                    cup_hit: true,
                    valid: false,
                });
                continue;
            }
            let out = self.run_trial(
                Mode::Eval { ability },
                timeout,
                &mut dummy,
                u64::MAX,
                (ability, ability, 1),
                traj_path.is_some(),
                None,
            )?;
            if traj_path.is_some() {
                results::traj_rows(&mut text, k, deg, &self.traj);
            }
            trials.push(EvalTrial {
                start_shoulder: deg.0,
                start_elbow: deg.1,
                cycles: out.cycles,
                reached: out.reached,
                cup_hit: out.cup_hit,
                valid: true,
            });
        }
        let t_end = self.learner_time();
        self.sys.comps[l].restore_state(EVAL_SLOT, t_end)?;
        self.learner_steps = saved_steps;
        if let Some(p) = traj_path {
            results::write_atomic(p, text.as_bytes())?;
        }
        Ok(Condition::from_trials(trials, DT))
    }

    /// Serialize the learner's current state.
    pub fn learner_state(&mut self) -> Result<Vec<u8>> {
        let l = self.io.learner;
        let t = self.learner_time();
        self.sys.comps[l].save_state(CKPT_SLOT, t)?;
        Ok(self.sys.comps[l].serialize_state(CKPT_SLOT, t)?)
    }

    /// Replace the learner's state by serialized bytes.
    pub fn set_learner_state(&mut self, bytes: &[u8]) -> Result<()> {
        let l = self.io.learner;
        let t = self.learner_time();
        Ok(self.sys.comps[l].load_serialized_state(bytes, t)?)
    }

    pub fn terminate(&mut self) -> Result<()> {
        let t = self.learner_time();
        if self.plant_initialized {
            self.sys.comps[self.io.plant].terminate(0.0)?;
        }
        self.sys.comps[self.io.learner].terminate(t)?;
        Ok(())
    }
}

/// Counters and evaluation results carried by checkpoints.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct Progress {
    cycles_done: u64,
    trials_done: u64,
    contacts: u64,
    invalid_draws: u64,
    reward_mismatch: u64,
    learner_steps: u64,
    /// ChaCha8 word position of the master RNG (decimal u128).
    rng_word_pos: String,
    posture_index: usize,
    trials_csv_len: u64,
    trace_len: u64,
    next_checkpoint: u64,
    before: Option<Condition>,
    after_3_contacts: Option<Condition>,
    /// (name, ability, cycle) of each evaluation done.
    evaluations: Vec<(String, f64, u64)>,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
struct CheckpointHeader {
    format: u32,
    config: RunConfig,
    plant_guid: String,
    learner_guid: String,
    progress: Progress,
}

/// Decode and check one checkpoint file of run folder `dir`.
fn read_checkpoint(dir: &Path, ck: &Path) -> Result<(CheckpointHeader, Vec<u8>)> {
    let (json, state) = results::decode_checkpoint(ck)?;
    let header: CheckpointHeader = serde_json::from_value(json)
        .with_context(|| format!("{}: unreadable checkpoint header", ck.display()))?;
    if header.format != CHECKPOINT_FORMAT {
        bail!(
            "{}: checkpoint format {} is not supported",
            ck.display(),
            header.format
        );
    }
    // Resume cuts the result files back to these lengths: they must be at least as long.
    let mut files = vec![("trials.csv", header.progress.trials_csv_len)];
    if header.config.trace {
        files.push(("trace.csv", header.progress.trace_len));
    }
    for (name, len) in files {
        let p = dir.join(name);
        let have = std::fs::metadata(&p)
            .with_context(|| format!("cannot read {} (needed by {})", p.display(), ck.display()))?
            .len();
        if have < len {
            bail!(
                "{} records {} bytes of {name}, but {} has only {have}",
                ck.display(),
                len,
                p.display()
            );
        }
    }
    Ok((header, state))
}

/// The checkpoint to resume from: `checkpoint.bin`, or, if it is missing, truncated or
/// corrupt, `checkpoint.prev.bin` (with a warning on stderr naming the file and fault).
fn load_checkpoint(dir: &Path) -> Result<(PathBuf, CheckpointHeader, Vec<u8>)> {
    let cur = dir.join(results::CHECKPOINT);
    let prev = dir.join(results::CHECKPOINT_PREV);
    if !cur.exists() && !prev.exists() {
        bail!(
            "{}: no {} (nor {}) to resume from",
            dir.display(),
            results::CHECKPOINT,
            results::CHECKPOINT_PREV
        );
    }
    let mut faults = Vec::new();
    for ck in [&cur, &prev] {
        if !ck.exists() {
            eprintln!("warning: {} is missing", ck.display());
            faults.push(format!("{} is missing", ck.display()));
            continue;
        }
        match read_checkpoint(dir, ck) {
            Ok((h, state)) => {
                if !faults.is_empty() {
                    eprintln!(
                        "warning: resuming from the previous checkpoint {} (cycle {}) instead",
                        ck.display(),
                        h.progress.cycles_done
                    );
                }
                return Ok((ck.clone(), h, state));
            }
            Err(e) => {
                eprintln!("warning: {e:#}");
                faults.push(format!("{e:#}"));
            }
        }
    }
    bail!(
        "cannot resume {}: no usable checkpoint:\n  - {}",
        dir.display(),
        faults.join("\n  - ")
    )
}

/// Read a postures file: CSV with columns `start_shoulder,start_elbow` or
/// `shoulder,elbow`, in degrees.
pub fn read_postures(path: &Path) -> Result<Vec<(f64, f64)>> {
    let mut rdr = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_path(path)
        .with_context(|| format!("cannot read postures file {}", path.display()))?;
    let headers = rdr
        .headers()
        .with_context(|| format!("{}: no header line", path.display()))?
        .clone();
    let find = |names: &[&str]| headers.iter().position(|h| names.contains(&h));
    let (Some(si), Some(ei)) = (
        find(&["start_shoulder", "shoulder"]),
        find(&["start_elbow", "elbow"]),
    ) else {
        bail!(
            "{}: needs columns start_shoulder,start_elbow (or shoulder,elbow) in degrees; found {:?}",
            path.display(),
            headers.iter().collect::<Vec<_>>()
        );
    };
    let mut out = Vec::new();
    for (i, rec) in rdr.records().enumerate() {
        let rec = rec.with_context(|| format!("{}: line {}", path.display(), i + 2))?;
        let get = |k: usize| -> Result<f64> {
            let s = rec.get(k).unwrap_or("");
            s.parse::<f64>()
                .map_err(|_| anyhow!("{}: line {}: '{s}' is not a number", path.display(), i + 2))
        };
        out.push((get(si)?.to_radians(), get(ei)?.to_radians()));
    }
    if out.is_empty() {
        bail!("{}: no postures", path.display());
    }
    Ok(out)
}

fn progress_bar(total: u64, quiet: bool) -> ProgressBar {
    if quiet || !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let pb = ProgressBar::new(total);
    pb.set_style(
        ProgressStyle::with_template(
            "{spinner} [{elapsed_precise}] {bar:30} {human_pos}/{human_len} cycles · ETA {eta} · {msg}",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    pb
}

/// Summary printed and written at the end of `train`.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Summary {
    pub cycles: u64,
    pub trials: u64,
    pub contacts: u64,
    pub invalid_draws: u64,
    pub reward_without_handle_contact: u64,
    pub learner_steps: u64,
    pub elapsed_s: f64,
    /// Seconds spent in the evaluations (included in elapsed_s).
    pub evaluation_s: f64,
    /// Training cycles per second of training time (evaluations excluded; on resume,
    /// only the cycles of this process).
    pub cycles_per_s: f64,
    pub evaluations: Vec<EvalMoment>,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct EvalMoment {
    pub condition: String,
    pub ability: f64,
    pub at_cycle: u64,
    pub mean_time_s: f64,
    pub cup_hits: u32,
    pub valid_postures: u32,
}

/// Training state while running.
pub struct Trainer {
    rig: Rig,
    cfg: RunConfig,
    out: PathBuf,
    rng: ChaCha8Rng,
    postures: Option<Vec<(f64, f64)>>,
    prog: Progress,
    trials_csv: BufWriter<File>,
    trace: Option<BufWriter<File>>,
    quiet: bool,
    eval_time: f64,
}

const TRIALS_HEADER: &str = "trial,start_shoulder,start_elbow,cycles,reached,cup_hit\n";
const TRACE_HEADER: &str =
    "cycle,trial,ability,reward,handle_contact,cup_contact,ep_shoulder,ep_elbow\n";

impl Trainer {
    /// A fresh run into `out` (created; must be empty or absent).
    pub fn start(cfg: RunConfig, out: &Path, quiet: bool) -> Result<Trainer> {
        Self::start_in(cfg, out, quiet, false)
    }

    /// [`Self::start`]; with `restart`, in a run folder that exists already (a run killed
    /// before its first checkpoint: its files are rewritten from cycle 0).
    fn start_in(cfg: RunConfig, out: &Path, quiet: bool, restart: bool) -> Result<Trainer> {
        if cfg.cycles == 0 {
            bail!("--cycles must be at least 1");
        }
        if cfg.checkpoint_every == 0 {
            bail!("--checkpoint-every must be at least 1");
        }
        if !restart
            && out.exists()
            && std::fs::read_dir(out)
                .map(|mut d| d.next().is_some())
                .unwrap_or(true)
        {
            bail!(
                "output folder {} exists and is not empty (use `reach train --resume {}` to continue it, or another --out)",
                out.display(),
                out.display()
            );
        }
        let postures = match &cfg.postures {
            Some(p) => Some(read_postures(p)?),
            None => None,
        };
        let rig = Rig::new(&cfg)?;
        std::fs::create_dir_all(out)
            .with_context(|| format!("cannot create output folder {}", out.display()))?;
        write_run_json(out, &cfg, &rig)?;
        let mut trials_csv = BufWriter::new(
            File::create(out.join("trials.csv"))
                .with_context(|| format!("cannot write {}", out.join("trials.csv").display()))?,
        );
        trials_csv.write_all(TRIALS_HEADER.as_bytes())?;
        let trace = if cfg.trace {
            let mut w = BufWriter::new(File::create(out.join("trace.csv"))?);
            w.write_all(TRACE_HEADER.as_bytes())?;
            Some(w)
        } else {
            None
        };
        let rng = ChaCha8Rng::seed_from_u64(cfg.seed);
        let prog = Progress {
            cycles_done: 0,
            trials_done: 0,
            contacts: 0,
            invalid_draws: 0,
            reward_mismatch: 0,
            learner_steps: 0,
            rng_word_pos: "0".into(),
            posture_index: 0,
            trials_csv_len: 0,
            trace_len: 0,
            next_checkpoint: cfg.checkpoint_every,
            before: None,
            after_3_contacts: None,
            evaluations: Vec::new(),
        };
        let mut t = Trainer {
            rig,
            cfg,
            out: out.to_owned(),
            rng,
            postures,
            prog,
            trials_csv,
            trace,
            quiet,
            eval_time: 0.0,
        };
        // A checkpoint at cycle 0, so that a run killed during its first evaluation
        // can be resumed too.
        t.checkpoint()?;
        Ok(t)
    }

    /// Continue the run in `dir` from its checkpoint.
    pub fn resume(dir: &Path, quiet: bool) -> Result<Trainer> {
        let run_json = dir.join("run.json");
        if !dir.join(results::CHECKPOINT).exists()
            && !dir.join(results::CHECKPOINT_PREV).exists()
            && run_json.is_file()
        {
            // Killed between creating the folder and the cycle-0 checkpoint: nothing was
            // computed yet, so starting again with the recorded settings is the same run.
            let v: serde_json::Value = serde_json::from_slice(
                &std::fs::read(&run_json)
                    .with_context(|| format!("cannot read {}", run_json.display()))?,
            )
            .with_context(|| format!("{}: not JSON", run_json.display()))?;
            let cfg: RunConfig = serde_json::from_value(v["config"].clone())
                .with_context(|| format!("{}: unreadable run settings", run_json.display()))?;
            eprintln!(
                "warning: {} has no checkpoint (the run stopped before its first one): starting it again from cycle 0",
                dir.display()
            );
            return Self::start_in(cfg, dir, quiet, true);
        }
        let (ck, header, state) = load_checkpoint(dir)?;
        let cfg = header.config.clone();
        let postures = match &cfg.postures {
            Some(p) => Some(read_postures(p)?),
            None => None,
        };
        let mut rig = Rig::new(&cfg)?;
        if rig.plant().guid != header.plant_guid {
            bail!(
                "the plant FMU {} changed since the checkpoint (GUID {} now, {} then)",
                rig.plant().file,
                rig.plant().guid,
                header.plant_guid
            );
        }
        if rig.learner().guid != header.learner_guid {
            bail!(
                "the learner FMU {} changed since the checkpoint (GUID {} now, {} then)",
                rig.learner().file,
                rig.learner().guid,
                header.learner_guid
            );
        }
        let prog = header.progress;
        rig.learner_steps = prog.learner_steps;
        rig.reward_mismatch = prog.reward_mismatch;
        rig.set_learner_state(&state)?;
        let mut rng = ChaCha8Rng::seed_from_u64(cfg.seed);
        let pos: u128 = prog
            .rng_word_pos
            .parse()
            .map_err(|_| anyhow!("{}: bad RNG position", ck.display()))?;
        rng.set_word_pos(pos);
        let truncate = |name: &str, len: u64| -> Result<BufWriter<File>> {
            let p = dir.join(name);
            let f = OpenOptions::new()
                .write(true)
                .open(&p)
                .with_context(|| format!("cannot open {} to resume", p.display()))?;
            f.set_len(len)?;
            let mut f = OpenOptions::new().append(true).open(&p)?;
            f.flush()?;
            Ok(BufWriter::new(f))
        };
        let trials_csv = truncate("trials.csv", prog.trials_csv_len)?;
        let trace = if cfg.trace {
            Some(truncate("trace.csv", prog.trace_len)?)
        } else {
            None
        };
        Ok(Trainer {
            rig,
            cfg,
            out: dir.to_owned(),
            rng,
            postures,
            prog,
            trials_csv,
            trace,
            quiet,
            eval_time: 0.0,
        })
    }

    fn ability_at(&self, c: u64) -> f64 {
        self.cfg.ability_start
            + (self.cfg.ability_end - self.cfg.ability_start) * (c as f64)
                / (self.cfg.cycles as f64)
    }

    fn checkpoint(&mut self) -> Result<()> {
        // The files whose lengths the checkpoint records reach the disk before it.
        self.trials_csv.flush()?;
        self.trials_csv.get_ref().sync_data()?;
        self.prog.trials_csv_len = self.trials_csv.get_ref().metadata()?.len();
        if let Some(t) = self.trace.as_mut() {
            t.flush()?;
            t.get_ref().sync_data()?;
            self.prog.trace_len = t.get_ref().metadata()?.len();
        }
        self.prog.learner_steps = self.rig.learner_steps;
        self.prog.reward_mismatch = self.rig.reward_mismatch;
        self.prog.rng_word_pos = self.rng.get_word_pos().to_string();
        let state = self.rig.learner_state()?;
        let header = CheckpointHeader {
            format: CHECKPOINT_FORMAT,
            config: self.cfg.clone(),
            plant_guid: self.rig.plant().guid.clone(),
            learner_guid: self.rig.learner().guid.clone(),
            progress: self.prog.clone(),
        };
        let bytes = results::encode_checkpoint(&serde_json::to_value(&header)?, &state);
        results::write_checkpoint(&self.out, &bytes)?;
        log::info!("checkpoint at cycle {}", self.prog.cycles_done);
        Ok(())
    }

    fn eval(&mut self, name: &str, ability: f64) -> Result<Condition> {
        let traj = self.out.join(format!("eval_{name}.csv"));
        let t0 = Instant::now();
        let c = self
            .rig
            .evaluate(ability, self.cfg.timeout_cycles, Some(&traj))?;
        self.eval_time += t0.elapsed().as_secs_f64();
        if name != "trained" {
            // The learner at this moment, for the report's 3 x 3 grid figures
            // (Fig. 3b, Fig. 6a); the trained one is learner_state.bin.
            let state = self.rig.learner_state()?;
            results::write_atomic(&self.out.join(format!("learner_{name}.bin")), &state)?;
            let side = serde_json::json!({
                "learner_guid": self.rig.learner().guid,
                "learner_steps": self.rig.learner_steps,
                "time_s": self.rig.learner_time(),
            });
            results::write_atomic(
                &self.out.join(format!("learner_{name}.json")),
                serde_json::to_string_pretty(&side)?.as_bytes(),
            )?;
        }
        self.prog
            .evaluations
            .push((name.to_owned(), ability, self.prog.cycles_done));
        if !self.quiet {
            eprintln!(
                "evaluation '{name}' (ability {ability:.3}, cycle {}): mean time {:.2} s, {} cup hits, {} valid postures",
                self.prog.cycles_done, c.mean_time_s, c.cup_hits, c.valid_postures
            );
        }
        Ok(c)
    }

    /// The next start posture (rad), or None when a postures file is exhausted.
    fn next_posture(&mut self) -> Option<(f64, f64)> {
        match &self.postures {
            Some(list) => {
                let p = list.get(self.prog.posture_index).copied();
                if p.is_some() {
                    self.prog.posture_index += 1;
                }
                p
            }
            None => {
                let (s0, s1) = self.rig.ranges.shoulder;
                let (e0, e1) = self.rig.ranges.elbow;
                let u: f64 = self.rng.random();
                let v: f64 = self.rng.random();
                Some((s0 + u * (s1 - s0), e0 + v * (e1 - e0)))
            }
        }
    }

    /// Run to the end: evaluations, training, results.
    pub fn run(mut self) -> Result<Summary> {
        let t0 = Instant::now();
        let start_cycles = self.prog.cycles_done;
        if self.prog.before.is_none() {
            let a = self.ability_at(0);
            let c = self.eval("before", a)?;
            self.prog.before = Some(c);
            self.checkpoint()?;
        }
        let pb = progress_bar(self.cfg.cycles, self.quiet);
        pb.set_position(self.prog.cycles_done);
        pb.reset_eta();
        let bar_t0 = Instant::now();
        let bar_c0 = self.prog.cycles_done;
        let bar_e0 = self.eval_time;
        let mut invalid_in_a_row = 0u64;
        let mut recent: std::collections::VecDeque<bool> = std::collections::VecDeque::new();
        let n = self.cfg.cycles;
        while self.prog.cycles_done < n {
            let Some((s, e)) = self.next_posture() else {
                log::warn!(
                    "postures file exhausted after {} postures",
                    self.prog.posture_index
                );
                if !self.quiet {
                    eprintln!(
                        "the postures file is exhausted: training stops at cycle {}",
                        self.prog.cycles_done
                    );
                }
                break;
            };
            if !self.rig.start_plant(s, e)? {
                self.prog.invalid_draws += 1;
                invalid_in_a_row += 1;
                if invalid_in_a_row >= MAX_INVALID_IN_A_ROW {
                    bail!(
                        "{MAX_INVALID_IN_A_ROW} start postures in a row touch the cup or handle right after initialization: check the plant's geometry"
                    );
                }
                continue;
            }
            invalid_in_a_row = 0;
            let trial_no = self.prog.trials_done + 1;
            let schedule = (self.cfg.ability_start, self.cfg.ability_end, n);
            let trace = self.trace.as_mut().map(|w| (w, trial_no));
            let out = self.rig.run_trial(
                Mode::Train,
                self.cfg.timeout_cycles,
                &mut self.prog.cycles_done,
                n,
                schedule,
                false,
                trace,
            )?;
            self.prog.trials_done = trial_no;
            writeln!(
                self.trials_csv,
                "{trial_no},{},{},{},{},{}",
                s.to_degrees(),
                e.to_degrees(),
                out.cycles,
                out.reached as u8,
                out.cup_hit as u8
            )?;
            if out.reached {
                self.prog.contacts += 1;
            }
            recent.push_back(out.reached);
            if recent.len() > 100 {
                recent.pop_front();
            }
            if !pb.is_hidden() {
                let rate = recent.iter().filter(|r| **r).count() as f64 / recent.len() as f64;
                pb.set_position(self.prog.cycles_done);
                let secs = (bar_t0.elapsed().as_secs_f64() - (self.eval_time - bar_e0)).max(1e-9);
                pb.set_message(format!(
                    "{:.0} cycles/s · trial {} · success {:.0}% (last 100) · contacts {}",
                    (self.prog.cycles_done - bar_c0) as f64 / secs,
                    trial_no,
                    rate * 100.0,
                    self.prog.contacts
                ));
            }
            if out.reached && self.prog.contacts == 3 && self.prog.after_3_contacts.is_none() {
                let a = self.ability_at(self.prog.cycles_done);
                pb.suspend(|| -> Result<()> {
                    let c = self.eval("after_3_contacts", a)?;
                    self.prog.after_3_contacts = Some(c);
                    Ok(())
                })?;
            }
            if self.prog.cycles_done >= self.prog.next_checkpoint && self.prog.cycles_done < n {
                while self.prog.next_checkpoint <= self.prog.cycles_done {
                    self.prog.next_checkpoint += self.cfg.checkpoint_every;
                }
                self.checkpoint()?;
            }
        }
        pb.finish_and_clear();
        let a = self.ability_at(n);
        let trained = self.eval("trained", a)?;
        self.trials_csv.flush()?;
        if let Some(t) = self.trace.as_mut() {
            t.flush()?;
        }
        // eval.json
        let mut conds = serde_json::Map::new();
        conds.insert("before".into(), serde_json::to_value(&self.prog.before)?);
        conds.insert(
            "after_3_contacts".into(),
            serde_json::to_value(&self.prog.after_3_contacts)?,
        );
        conds.insert("trained".into(), serde_json::to_value(&trained)?);
        let eval = serde_json::json!({ "conditions": conds });
        results::write_atomic(
            &self.out.join("eval.json"),
            serde_json::to_string_pretty(&eval)?.as_bytes(),
        )?;
        let state = self.rig.learner_state()?;
        results::write_atomic(&self.out.join("learner_state.bin"), &state)?;
        let side = serde_json::json!({
            "learner_guid": self.rig.learner().guid,
            "learner_steps": self.rig.learner_steps,
            "time_s": self.rig.learner_time(),
        });
        results::write_atomic(
            &self.out.join("learner_state.json"),
            serde_json::to_string_pretty(&side)?.as_bytes(),
        )?;
        let elapsed = t0.elapsed().as_secs_f64();
        let lookup = |name: &str| -> Option<&Condition> {
            match name {
                "before" => self.prog.before.as_ref(),
                "after_3_contacts" => self.prog.after_3_contacts.as_ref(),
                "trained" => Some(&trained),
                _ => None,
            }
        };
        let evaluations = self
            .prog
            .evaluations
            .iter()
            .filter_map(|(name, ability, at)| {
                lookup(name).map(|c| EvalMoment {
                    condition: name.clone(),
                    ability: *ability,
                    at_cycle: *at,
                    mean_time_s: c.mean_time_s,
                    cup_hits: c.cup_hits,
                    valid_postures: c.valid_postures,
                })
            })
            .collect();
        let summary = Summary {
            cycles: self.prog.cycles_done,
            trials: self.prog.trials_done,
            contacts: self.prog.contacts,
            invalid_draws: self.prog.invalid_draws,
            reward_without_handle_contact: self.rig.reward_mismatch,
            learner_steps: self.rig.learner_steps,
            elapsed_s: elapsed,
            evaluation_s: self.eval_time,
            cycles_per_s: (self.prog.cycles_done - start_cycles) as f64
                / (elapsed - self.eval_time).max(1e-9),
            evaluations,
        };
        results::write_atomic(
            &self.out.join("summary.json"),
            serde_json::to_string_pretty(&summary)?.as_bytes(),
        )?;
        self.rig.terminate()?;
        Ok(summary)
    }
}

fn write_run_json(out: &Path, cfg: &RunConfig, rig: &Rig) -> Result<()> {
    let fmu = |f: &Fmu| {
        serde_json::json!({
            "file": f.file,
            "guid": f.guid,
            "model_identifier": f.model_identifier,
        })
    };
    let v = serde_json::json!({
        "config": cfg,
        "system": rig.sys.structure.path,
        "plant": fmu(rig.plant()),
        "learner": fmu(rig.learner()),
        "ranges_rad": rig.ranges,
        "step_s": DT,
        "reach_version": env!("CARGO_PKG_VERSION"),
    });
    results::write_atomic(
        &out.join("run.json"),
        serde_json::to_string_pretty(&v)?.as_bytes(),
    )
}

/// `reach evaluate`: the 64-trial evaluation of a saved learner state.
pub fn evaluate_state(
    cfg: &RunConfig,
    state_file: &Path,
    out: &Path,
    ability: f64,
    name: &str,
) -> Result<Condition> {
    let bytes = std::fs::read(state_file)
        .with_context(|| format!("cannot read learner state {}", state_file.display()))?;
    // The learner's time at the state: the master must continue from it.
    let (state, steps) = if results::is_checkpoint(&bytes) {
        let (h, st) = results::decode_checkpoint_bytes(state_file, &bytes)?;
        let steps = h["progress"]["learner_steps"]
            .as_u64()
            .ok_or_else(|| anyhow!("{}: no learner_steps in the header", state_file.display()))?;
        (st, steps)
    } else {
        let side = state_file.with_extension("json");
        let text = std::fs::read_to_string(&side).with_context(|| {
            format!(
                "cannot read {} (the learner's time at {}; written beside learner_state.bin by `reach train`)",
                side.display(),
                state_file.display()
            )
        })?;
        let v: serde_json::Value =
            serde_json::from_str(&text).with_context(|| format!("{}: not JSON", side.display()))?;
        let steps = v["learner_steps"]
            .as_u64()
            .ok_or_else(|| anyhow!("{}: no learner_steps", side.display()))?;
        (bytes, steps)
    };
    let mut rig = Rig::new(cfg)?;
    rig.learner_steps = steps;
    rig.set_learner_state(&state).with_context(|| {
        format!(
            "{} is not a state of {}",
            state_file.display(),
            rig.learner().file
        )
    })?;
    std::fs::create_dir_all(out)
        .with_context(|| format!("cannot create output folder {}", out.display()))?;
    let c = rig.evaluate(
        ability,
        cfg.timeout_cycles,
        Some(&out.join(format!("eval_{name}.csv"))),
    )?;
    let mut conds = serde_json::Map::new();
    conds.insert(name.to_owned(), serde_json::to_value(&c)?);
    let eval = serde_json::json!({ "conditions": conds });
    results::write_atomic(
        &out.join("eval.json"),
        serde_json::to_string_pretty(&eval)?.as_bytes(),
    )?;
    rig.terminate()?;
    Ok(c)
}
