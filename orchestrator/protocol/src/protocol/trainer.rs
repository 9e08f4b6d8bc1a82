//! A training run (the paper's Sect. III-A): the evaluation before learning, training
//! trials from random collision-free postures with the ability rising over the cycles,
//! the evaluation after the third contact and after training; the run folder's files
//! and checkpoints, and resuming a killed run.

use std::fs::{File, OpenOptions};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{bail, Context, Result};
use indicatif::ProgressBar;

use super::checkpoint::{self, CheckpointHeader, Progress, HEADER_FORMAT};
use super::config::RunConfig;
use super::places::{self, Place, PlaceSource};
use super::postures::{read_postures, PostureSource};
use super::rig::Rig;
use super::trial::{Drive, Tracer, TrialSpec};
use super::DT;
use crate::output::Output;
use crate::runfolder::{
    self, Condition, EvalFile, EvalMoment, FmuRecord, LearnerMoment, RunFile, Summary, RUN_FORMAT, TRACE_HEADER,
    TRIALS_HEADER,
};

/// The folder of a run's learner snapshots (`--snapshot-every`).
pub const SNAPSHOTS: &str = "snapshots";

/// A saved learner's state and its learner steps: a run's `learner_*.bin` (with the .json
/// beside it) or a checkpoint.
pub fn read_learner_state(state_file: &Path) -> Result<(Vec<u8>, u64)> {
    let bytes =
        std::fs::read(state_file).with_context(|| format!("cannot read learner state {}", state_file.display()))?;
    // The learner's time at the state: the master must continue from it.
    if checkpoint::is_checkpoint(&bytes) {
        let (h, st) = checkpoint::decode_header(state_file, &bytes)?;
        Ok((st, h.progress.learner_steps))
    } else {
        let side = LearnerMoment::read(state_file).with_context(|| {
            format!(
                "the learner's time at {} is read from the .json beside it, written by `reach train`",
                state_file.display()
            )
        })?;
        Ok((bytes, side.learner_steps))
    }
}

/// Training state while running.
pub struct Trainer {
    rig: Rig,
    cfg: RunConfig,
    out: PathBuf,
    postures: PostureSource,
    prog: Progress,
    trials_csv: BufWriter<File>,
    trace: Option<BufWriter<File>>,
    /// Where messages and the progress bar go.
    sink: Output,
    eval_time: f64,
    /// This process wrote the current checkpoint.bin (it need not be read to be kept).
    wrote_checkpoint: bool,
    /// A run with a cup region: the training trials' places, the system's place (where the
    /// paper's evaluations put the cup) and trial_places.csv.
    places: Option<Placed>,
}

/// The places of a run with a cup region.
struct Placed {
    source: PlaceSource,
    home: Place,
    csv: BufWriter<File>,
}

fn fmu_record(f: &fmu_host::Fmu) -> FmuRecord {
    FmuRecord { file: f.file.clone(), guid: f.guid.clone(), model_identifier: f.model_identifier.clone() }
}

/// The run.json of a run on this rig.
fn run_file(cfg: &RunConfig, rig: &Rig) -> RunFile {
    RunFile {
        format: RUN_FORMAT,
        config: cfg.clone(),
        system: rig.sys.structure().path.clone(),
        plant: fmu_record(rig.plant()),
        learner: fmu_record(rig.learner()),
        ranges_rad: rig.ranges,
        step_s: DT,
        reach_version: env!("CARGO_PKG_VERSION").to_owned(),
        parameters: bound_parameters(rig),
    }
}

/// The system's parameter bindings (after `--set`) by component, as JSON values (run.json's
/// `parameters`).
pub fn bound_parameters(
    rig: &Rig,
) -> std::collections::BTreeMap<String, std::collections::BTreeMap<String, serde_json::Value>> {
    let sys = &rig.sys;
    sys.structure()
        .components
        .iter()
        .enumerate()
        .map(|(ci, c)| {
            let params = sys.params(ci);
            let values = params
                .iter()
                .map(|(name, v)| {
                    let j = match v {
                        ssp::Value::Real(x) => serde_json::json!(x),
                        ssp::Value::Integer(i) => serde_json::json!(i),
                        ssp::Value::Boolean(b) => serde_json::json!(b),
                        ssp::Value::String(s) => serde_json::json!(s),
                    };
                    (name.clone(), j)
                })
                .collect();
            (c.name.clone(), values)
        })
        .collect()
}

/// The posture source of a run: its postures file, else random draws from its seed.
fn posture_source(cfg: &RunConfig, rig: &Rig) -> Result<PostureSource> {
    Ok(match &cfg.postures {
        Some(p) => PostureSource::List { postures: read_postures(p)?, next: 0 },
        None => PostureSource::random(cfg.seed, rig.ranges),
    })
}

/// The checks of a run's places before it starts: a region's probe places through the world
/// check ([`places::check_region`]); evaluation places need the plant's cup parameters.
/// Returns the system's place when the run has a region or evaluation places.
fn check_places(cfg: &RunConfig, rig: &mut Rig) -> Result<Option<Place>> {
    if let Some(region) = &cfg.cup_region {
        places::check_region(rig, region)?;
    }
    if cfg.cup_region.is_none() && cfg.eval_places.is_none() {
        return Ok(None);
    }
    let home = places::home(rig)?;
    if home.is_none() {
        bail!("--eval-places: the plant {} has no cup_x / cup_y parameters to put the cup there", rig.plant().file);
    }
    Ok(home)
}

/// The moment's side file beside a saved learner state.
fn learner_moment(rig: &Rig) -> LearnerMoment {
    LearnerMoment {
        learner_guid: rig.learner().guid.clone(),
        learner_steps: rig.learner_steps,
        time_s: rig.learner_time(),
    }
}

fn is_nonempty_dir(p: &Path) -> bool {
    p.exists() && std::fs::read_dir(p).map(|mut d| d.next().is_some()).unwrap_or(true)
}

impl Trainer {
    fn with(
        rig: Rig,
        cfg: RunConfig,
        out: &Path,
        postures: PostureSource,
        prog: Progress,
        files: (BufWriter<File>, Option<BufWriter<File>>),
        sink: Output,
    ) -> Trainer {
        Trainer {
            rig,
            cfg,
            out: out.to_owned(),
            postures,
            prog,
            trials_csv: files.0,
            trace: files.1,
            sink,
            eval_time: 0.0,
            wrote_checkpoint: false,
            places: None,
        }
    }

    /// A fresh run into `out` (created; must be empty or absent).
    pub fn start(cfg: RunConfig, out: &Path, sink: Output) -> Result<Trainer> {
        Self::start_in(cfg, out, sink, false)
    }

    /// [`Self::start`]; with `restart`, in a run folder that exists already (a run killed
    /// before its first checkpoint: its files are rewritten from cycle 0).
    fn start_in(cfg: RunConfig, out: &Path, sink: Output, restart: bool) -> Result<Trainer> {
        if cfg.cycles == 0 {
            bail!("--cycles must be at least 1");
        }
        if cfg.checkpoint_every == 0 {
            bail!("--checkpoint-every must be at least 1");
        }
        if !restart && is_nonempty_dir(out) {
            bail!(
                "output folder {} exists and is not empty (use `reach train --resume {}` to continue it, or another --out)",
                out.display(),
                out.display()
            );
        }
        if !(0.0..=1.0).contains(&cfg.ability_start) || !(0.0..=1.0).contains(&cfg.ability_end) {
            bail!("--ability-start {} and --ability-end {} must lie in [0, 1]", cfg.ability_start, cfg.ability_end);
        }
        let mut rig = Rig::new(&cfg)?;
        if let Some(init) = &cfg.init_learner {
            let (state, steps) = read_learner_state(init)?;
            rig.load_learner(&state, steps).with_context(|| {
                format!("--init-learner {} is not a state of {}", init.display(), rig.learner().file)
            })?;
        }
        let postures = posture_source(&cfg, &rig)?;
        let home = check_places(&cfg, &mut rig)?;
        std::fs::create_dir_all(out).with_context(|| format!("cannot create output folder {}", out.display()))?;
        run_file(&cfg, &rig).write(out)?;
        let create = |name: &str, header: &str| -> Result<BufWriter<File>> {
            let p = out.join(name);
            let mut w = BufWriter::new(File::create(&p).with_context(|| format!("cannot write {}", p.display()))?);
            w.write_all(header.as_bytes())?;
            Ok(w)
        };
        let trials_csv = create("trials.csv", TRIALS_HEADER)?;
        let trace = if cfg.trace { Some(create("trace.csv", TRACE_HEADER)?) } else { None };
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
            place_word_pos: None,
            trial_places_len: None,
        };
        let placed = match (&cfg.cup_region, home) {
            (Some(region), Some(home)) => Some(Placed {
                source: PlaceSource::new(cfg.seed, region.clone()),
                home,
                csv: create(places::TRIAL_PLACES_CSV, places::TRIAL_PLACES_HEADER)?,
            }),
            _ => None,
        };
        let mut t = Trainer::with(rig, cfg, out, postures, prog, (trials_csv, trace), sink);
        t.set_places(placed);
        // A checkpoint at cycle 0, so that a run killed during its first evaluation
        // can be resumed too.
        t.checkpoint()?;
        Ok(t)
    }

    /// Continue the run in `dir` from its checkpoint.
    pub fn resume(dir: &Path, sink: Output) -> Result<Trainer> {
        if !dir.join(checkpoint::CHECKPOINT).exists()
            && !dir.join(checkpoint::CHECKPOINT_PREV).exists()
            && dir.join("run.json").is_file()
        {
            // Killed between creating the folder and the cycle-0 checkpoint: nothing was
            // computed yet, so starting again with the recorded settings is the same run.
            let cfg = RunFile::read(dir)?.config;
            sink.warn(format_args!(
                "{} has no checkpoint (the run stopped before its first one): starting it again from cycle 0",
                dir.display()
            ));
            return Self::start_in(cfg, dir, sink, true);
        }
        let (ck, header, state) = checkpoint::load_checkpoint(dir, sink)?;
        let cfg = header.config.clone();
        let mut rig = Rig::new(&cfg)?;
        for (role, f, then) in
            [("plant", rig.plant(), &header.plant_guid), ("learner", rig.learner(), &header.learner_guid)]
        {
            if f.guid != *then {
                bail!("the {role} FMU {} changed since the checkpoint (GUID {} now, {then} then)", f.file, f.guid);
            }
        }
        let prog = header.progress;
        rig.reward_mismatch = prog.reward_mismatch;
        rig.load_learner(&state, prog.learner_steps)?;
        let mut postures = posture_source(&cfg, &rig)?;
        postures.seek(&prog.rng_word_pos, prog.posture_index).with_context(|| format!("{}", ck.display()))?;
        let reopen = |name: &str, len: u64| -> Result<BufWriter<File>> {
            let p = dir.join(name);
            let f = OpenOptions::new()
                .write(true)
                .open(&p)
                .with_context(|| format!("cannot open {} to resume", p.display()))?;
            f.set_len(len)?;
            let f = OpenOptions::new().append(true).open(&p)?;
            Ok(BufWriter::new(f))
        };
        let trials_csv = reopen("trials.csv", prog.trials_csv_len)?;
        let trace = if cfg.trace { Some(reopen("trace.csv", prog.trace_len)?) } else { None };
        let placed = match &cfg.cup_region {
            Some(region) => {
                let home = places::home(&mut rig)?
                    .ok_or_else(|| anyhow::anyhow!("--cup-region: the plant has no cup_x / cup_y parameters"))?;
                let mut source = PlaceSource::new(cfg.seed, region.clone());
                let at = prog.place_word_pos.as_deref().unwrap_or("0");
                source.seek(at).with_context(|| format!("{}", ck.display()))?;
                let csv = reopen(places::TRIAL_PLACES_CSV, prog.trial_places_len.unwrap_or(0))?;
                Some(Placed { source, home, csv })
            }
            None => None,
        };
        let mut t = Trainer::with(rig, cfg, dir, postures, prog, (trials_csv, trace), sink);
        t.set_places(placed);
        Ok(t)
    }

    /// The run's places (with a region): the paper's evaluations at the system's place.
    fn set_places(&mut self, placed: Option<Placed>) {
        self.rig.place = placed.as_ref().map(|p| p.home);
        self.places = placed;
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
        let (word_pos, index) = self.postures.position();
        self.prog.rng_word_pos = word_pos;
        self.prog.posture_index = index;
        if let Some(p) = self.places.as_mut() {
            p.csv.flush()?;
            p.csv.get_ref().sync_data()?;
            self.prog.trial_places_len = Some(p.csv.get_ref().metadata()?.len());
            self.prog.place_word_pos = Some(p.source.position());
        }
        let state = self.rig.learner_state()?;
        let header = CheckpointHeader {
            format: HEADER_FORMAT,
            config: self.cfg.clone(),
            plant_guid: self.rig.plant().guid.clone(),
            learner_guid: self.rig.learner().guid.clone(),
            progress: self.prog.clone(),
        };
        let bytes = checkpoint::encode_checkpoint(&serde_json::to_value(&header)?, &state);
        let known = self.wrote_checkpoint.then_some(true);
        checkpoint::write_checkpoint_after(&self.out, &bytes, known)?;
        self.wrote_checkpoint = true;
        log::info!("checkpoint at cycle {}", self.prog.cycles_done);
        Ok(())
    }

    /// The 64-trial evaluation `name` now; the learner at this moment is saved beside it
    /// (for the report's 3 x 3 grid figures; the trained one is learner_state.bin).
    fn eval(&mut self, name: &str, ability: f64) -> Result<Condition> {
        let traj = self.out.join(format!("eval_{name}.csv"));
        let t0 = Instant::now();
        let c = self.rig.evaluate(ability, self.cfg.timeout_cycles, Some(&traj))?;
        self.eval_time += t0.elapsed().as_secs_f64();
        if name != "trained" {
            self.save_learner(&format!("learner_{name}.bin"))?;
        }
        self.prog.evaluations.push((name.to_owned(), ability, self.prog.cycles_done));
        self.sink.say(format_args!(
            "evaluation '{name}' (ability {ability:.3}, cycle {}): mean time {:.2} s, {} cup hits, {} valid postures",
            self.prog.cycles_done, c.mean_time_s, c.cup_hits, c.valid_postures
        ));
        Ok(c)
    }

    fn save_learner(&mut self, file: &str) -> Result<()> {
        let bin = self.out.join(file);
        let state = self.rig.learner_state()?;
        runfolder::write_atomic(&bin, &state)?;
        learner_moment(&self.rig).write(&bin)
    }

    /// One training trial from the next valid posture. `false` when the postures file is
    /// exhausted.
    fn train_one(&mut self) -> Result<bool> {
        let place = self.places.as_mut().map(|p| p.source.next_place());
        if place.is_some() {
            self.rig.place = place;
        }
        let mut started = self.rig.start_next(&mut self.postures, &mut self.prog.invalid_draws);
        if let Some(p) = place {
            started = started.with_context(|| format!("with the cup at ({}, {}) m", p.0, p.1));
        }
        let Some((s, e)) = started? else {
            log::warn!("postures file exhausted after {} postures", self.postures.position().1);
            self.sink
                .say(format_args!("the postures file is exhausted: training stops at cycle {}", self.prog.cycles_done));
            return Ok(false);
        };
        let trial_no = self.prog.trials_done + 1;
        let schedule = self.cfg.schedule();
        let cycles_before = self.prog.cycles_done;
        let out = self.rig.run_trial(
            TrialSpec {
                drive: Drive::Training { schedule, cycles_done: &mut self.prog.cycles_done },
                timeout: self.cfg.timeout_cycles,
                stop_on_reward: true,
            },
            self.trace.as_mut().map(|w| Tracer { out: w as &mut dyn Write, trial: trial_no }),
        )?;
        self.prog.trials_done = trial_no;
        if let (Some(p), Some((x, y))) = (self.places.as_mut(), place) {
            writeln!(p.csv, "{trial_no},{x},{y}")?;
            self.rig.place = Some(p.home);
        }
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
        let every = self.cfg.snapshot_every;
        if every > 0 && self.prog.cycles_done / every > cycles_before / every {
            let dir = self.out.join(SNAPSHOTS);
            std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
            self.save_learner(&format!("{SNAPSHOTS}/learner_{:08}.bin", self.prog.cycles_done))?;
        }
        Ok(true)
    }

    /// Run to the end: evaluations, training, results.
    pub fn run(mut self) -> Result<Summary> {
        let t0 = Instant::now();
        let start_cycles = self.prog.cycles_done;
        let schedule = self.cfg.schedule();
        if self.prog.before.is_none() {
            let c = self.eval("before", schedule.at(0))?;
            self.prog.before = Some(c);
            self.checkpoint()?;
        }
        let mut bar = Bar::new(self.cfg.cycles, self.prog.cycles_done, self.eval_time, self.sink);
        let n = self.cfg.cycles;
        while self.prog.cycles_done < n {
            let contacts = self.prog.contacts;
            if !self.train_one()? {
                break;
            }
            let reached = self.prog.contacts > contacts;
            bar.trial(&self.prog, reached, self.eval_time);
            if reached && self.prog.contacts == 3 && self.prog.after_3_contacts.is_none() {
                let a = schedule.at(self.prog.cycles_done);
                let c = bar.pb.suspend(|| self.eval("after_3_contacts", a))?;
                self.prog.after_3_contacts = Some(c);
            }
            if self.prog.cycles_done >= self.prog.next_checkpoint && self.prog.cycles_done < n {
                while self.prog.next_checkpoint <= self.prog.cycles_done {
                    self.prog.next_checkpoint += self.cfg.checkpoint_every;
                }
                self.checkpoint()?;
            }
        }
        bar.pb.finish_and_clear();
        let trained = self.eval("trained", schedule.at(n))?;
        self.finish(trained, t0, start_cycles)
    }

    /// eval.json, the trained learner, summary.json; terminate the FMUs.
    fn finish(mut self, trained: Condition, t0: Instant, start_cycles: u64) -> Result<Summary> {
        self.trials_csv.flush()?;
        if let Some(t) = self.trace.as_mut() {
            t.flush()?;
        }
        if let Some(p) = self.places.as_mut() {
            p.csv.flush()?;
        }
        let mut conditions = std::collections::BTreeMap::new();
        conditions.insert("before".to_owned(), self.prog.before.clone());
        conditions.insert("after_3_contacts".to_owned(), self.prog.after_3_contacts.clone());
        conditions.insert("trained".to_owned(), Some(trained.clone()));
        EvalFile { conditions }.write(&self.out)?;
        self.save_learner("learner_state.bin")?;
        if let Some(set) = places::eval_set(&self.cfg) {
            let n = set.places().len();
            self.sink.say(format_args!("evaluation over {n} cup places (before and after training) ..."));
            let t1 = Instant::now();
            let schedule = self.cfg.schedule();
            let f = places::evaluate_run(
                &mut self.rig,
                &self.cfg,
                &self.out,
                (schedule.at(0), schedule.at(self.cfg.cycles)),
            )?;
            self.eval_time += t1.elapsed().as_secs_f64();
            let t = |x: Option<f64>| x.map_or("n/a".to_owned(), |x| format!("{x:.2} s"));
            self.sink.say(format_args!(
                "over places, mean time after training: {} at {} trained places, {} at {} held-out places",
                t(f.trained_places.after_s),
                f.trained_places.places,
                t(f.held_out_places.after_s),
                f.held_out_places.places
            ));
        }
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
            cycles_per_s: (self.prog.cycles_done - start_cycles) as f64 / (elapsed - self.eval_time).max(1e-9),
            evaluations,
        };
        summary.write(&self.out)?;
        self.rig.terminate()?;
        Ok(summary)
    }
}

/// The progress bar of a training run (hidden when quiet or not on a terminal): cycles,
/// ETA, training speed (evaluations excluded), success rate of the last 100 trials.
struct Bar {
    pb: ProgressBar,
    t0: Instant,
    c0: u64,
    e0: f64,
    recent: std::collections::VecDeque<bool>,
}

impl Bar {
    fn new(total: u64, done: u64, eval_time: f64, sink: Output) -> Bar {
        let pb = sink
            .bar(total, "{spinner} [{elapsed_precise}] {bar:30} {human_pos}/{human_len} cycles · ETA {eta} · {msg}");
        pb.set_position(done);
        pb.reset_eta();
        Bar { pb, t0: Instant::now(), c0: done, e0: eval_time, recent: Default::default() }
    }

    fn trial(&mut self, prog: &Progress, reached: bool, eval_time: f64) {
        self.recent.push_back(reached);
        if self.recent.len() > 100 {
            self.recent.pop_front();
        }
        if self.pb.is_hidden() {
            return;
        }
        let rate = self.recent.iter().filter(|r| **r).count() as f64 / self.recent.len() as f64;
        self.pb.set_position(prog.cycles_done);
        let secs = (self.t0.elapsed().as_secs_f64() - (eval_time - self.e0)).max(1e-9);
        self.pb.set_message(format!(
            "{:.0} cycles/s · trial {} · success {:.0}% (last 100) · contacts {}",
            (prog.cycles_done - self.c0) as f64 / secs,
            prog.trials_done,
            rate * 100.0,
            prog.contacts
        ));
    }
}

/// `reach evaluate`: the 64-trial evaluation of a saved learner state (a run's
/// learner_*.bin with its .json, or a checkpoint) into `out` as condition `name`.
pub fn evaluate_state(cfg: &RunConfig, state_file: &Path, out: &Path, ability: f64, name: &str) -> Result<Condition> {
    let (state, steps) = read_learner_state(state_file)?;
    let mut rig = Rig::new(cfg)?;
    rig.load_learner(&state, steps)
        .with_context(|| format!("{} is not a state of {}", state_file.display(), rig.learner().file))?;
    std::fs::create_dir_all(out).with_context(|| format!("cannot create output folder {}", out.display()))?;
    let c = rig.evaluate(ability, cfg.timeout_cycles, Some(&out.join(format!("eval_{name}.csv"))))?;
    let mut conditions = std::collections::BTreeMap::new();
    conditions.insert(name.to_owned(), Some(c.clone()));
    EvalFile { conditions }.write(out)?;
    rig.terminate()?;
    Ok(c)
}
