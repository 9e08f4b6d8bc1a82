//! The measurements of the closed loop and its parts, all through FMI.

use std::time::Instant;

use anyhow::{anyhow, bail, Result};
use rayon::prelude::*;
use serde::Serialize;

use ssp::Value;

use super::ScalingOptions;
use crate::output::Output;
use crate::protocol::places::PlaceSource;
use crate::protocol::postures::PostureSource;
use crate::protocol::trial::{Recorder, Timer, TrialObserver};
use crate::protocol::{Drive, Rig, RunConfig, TrialSpec, DT};

/// The closed loop and the two FMUs alone, in one process.
#[derive(Debug, Clone, Serialize)]
pub struct LoopNumbers {
    /// Master cycles of the closed loop (trials, resets; evaluations off).
    pub cycles: u64,
    pub trials: u64,
    pub cycles_per_s: f64,
    /// Per master cycle of the closed loop, us.
    pub loop_us: f64,
    /// Plant alone, replaying the closed loop's trials (start postures and EPs): set
    /// inputs + doStep + get outputs, us (resets excluded).
    pub plant_us: f64,
    /// Learner alone (fast path) replaying the closed loop's trials from its state before
    /// the loop (the plant outputs it saw, trial starts, the ability schedule): set +
    /// doStep + get, us.
    pub learner_us: f64,
    /// fmi2Reset + parameters + initialization of the plant, us.
    pub plant_reset_init_us: f64,
    /// loop_us minus the plant, the learner and the resets' share, us.
    pub master_overhead_us: f64,
    /// Inside the closed loop, per cycle: the learner's steps (set + doStep + get), us.
    pub loop_learner_us: f64,
    /// Inside the closed loop, per cycle: the plant's steps (set + doStep + get), us.
    pub loop_plant_us: f64,
    /// Inside the closed loop, per cycle: everything else (the protocol, plant resets at
    /// trial starts, the trajectory record, the four clock reads of this split), us.
    pub loop_master_us: f64,
    /// With `--cup-region`: the cost of a trial start at a new cup place and at an unchanged
    /// one (absent without).
    #[serde(flatten, skip_serializing_if = "Option::is_none")]
    pub places: Option<PlaceResets>,
}

/// What a new cup place costs a trial's start (`reach bench --cup-region`), through FMI.
#[derive(Debug, Clone, Serialize)]
pub struct PlaceResets {
    /// The region the places are drawn from.
    pub cup_region: String,
    /// fmi2Reset + parameters + initialization with the cup at the region's next place, us.
    pub plant_reset_place_us: f64,
    /// A trial's start at the region's next place: the reset as above, then [`START_STEPS`]
    /// plant steps holding the start posture (the eye foveates the cup in them), us.
    pub trial_start_new_place_us: f64,
    /// The same at an unchanged place (the last one), us: the difference is what a new place
    /// adds to a trial.
    pub trial_start_same_place_us: f64,
}

/// Plant steps of a trial's start in [`PlaceResets`].
pub const START_STEPS: u32 = 30;

/// The learner instantiated with `dense_updates = true`.
#[derive(Debug, Clone, Serialize)]
pub struct DenseNumbers {
    pub steps: u64,
    pub learner_dense_us: f64,
}

#[derive(Debug, Clone, Serialize)]
pub struct ScalingRow {
    pub threads: usize,
    pub seeds: u64,
    pub cycles_per_seed: u64,
    pub wall_s: f64,
    pub seeds_per_s: f64,
    /// Closed-loop cycles per second over all seeds.
    pub cycles_per_s: f64,
    /// seeds_per_s / seeds_per_s with one thread.
    pub speedup: f64,
    /// speedup / threads.
    pub efficiency: f64,
}

/// One trial of the closed loop as the plant and the learner saw it: the start posture,
/// the EP of every plant step, the plant outputs the learner saw at every step and the
/// ability at the trial's first cycle.
struct TrialRecord {
    start: (f64, f64),
    eps: Vec<[f64; 2]>,
    rows: Vec<crate::runfolder::TrajRow>,
    first_cycle: u64,
    /// The cup's place (a run with a cup region).
    place: Option<(f64, f64)>,
}

/// Run the closed training loop (the protocol of `reach train`: random start postures,
/// trials of up to `timeout_cycles`, ability schedule over `cycles`; no evaluations, no
/// files) for `cycles` cycles on an initialized rig. Returns the number of trials and
/// the record of each (the per-cycle record costs a push per cycle, well under 1 %), with `obs` beside
/// the loop.
fn closed_loop(
    rig: &mut Rig,
    cfg: &RunConfig,
    cycles: u64,
    obs: &mut impl TrialObserver,
) -> Result<(u64, Vec<TrialRecord>)> {
    let mut postures = PostureSource::random(cfg.seed, rig.ranges);
    let mut places = cfg.cup_region.clone().map(|r| PlaceSource::new(cfg.seed, r));
    let schedule = crate::protocol::Schedule::new(cfg.ability_start, cfg.ability_end, cycles);
    let mut done = 0u64;
    let mut trials = 0u64;
    let mut invalid = 0u64;
    let mut records = Vec::new();
    while done < cycles {
        if let Some(p) = places.as_mut() {
            rig.place = Some(p.next_place());
        }
        let Some(start) = rig.start_next(&mut postures, &mut invalid)? else {
            break;
        };
        let first_cycle = done;
        let mut rec = Recorder::with_capacity(cfg.timeout_cycles as usize + 2);
        rig.run_trial(
            TrialSpec {
                drive: Drive::Training { schedule, cycles_done: &mut done },
                timeout: cfg.timeout_cycles,
                stop_on_reward: true,
            },
            (&mut *obs, &mut rec),
        )?;
        records.push(TrialRecord { start, eps: rec.eps(), rows: rec.rows, first_cycle, place: rig.place });
        trials += 1;
    }
    rig.place = None;
    Ok((trials, records))
}

/// The costs of [`PlaceResets`]: `n` trial starts at the region's successive places and `n`
/// at one place, alternately timed, from the middle of the joint ranges.
fn place_resets(rig: &mut Rig, cfg: &RunConfig, region: &crate::protocol::places::CupRegion) -> Result<PlaceResets> {
    let n = 200;
    let mid = rig.ranges.centre();
    let mut src = PlaceSource::new(cfg.seed.wrapping_add(1), region.clone());
    let start = |rig: &mut Rig, place, steps: u32| -> Result<f64> {
        rig.place = Some(place);
        let t = Instant::now();
        rig.start_plant(mid.0, mid.1)?;
        for k in 0..steps {
            rig.step_plant_with(k, [mid.0, mid.1])?;
        }
        Ok(t.elapsed().as_secs_f64())
    };
    let (mut reset, mut new, mut same) = (0.0, 0.0, 0.0);
    for _ in 0..n {
        reset += start(rig, src.next_place(), 0)?;
    }
    for _ in 0..n {
        new += start(rig, src.next_place(), START_STEPS)?;
        let here = rig.place.expect("set above");
        same += start(rig, here, START_STEPS)?;
    }
    rig.place = None;
    let us = |s: f64| s * 1e6 / n as f64;
    Ok(PlaceResets {
        cup_region: region.to_string(),
        plant_reset_place_us: us(reset),
        trial_start_new_place_us: us(new),
        trial_start_same_place_us: us(same),
    })
}

/// Times a replay of recorded trials: `f(r, None)` prepares trial `r` (not timed),
/// `f(r, Some(k))` runs its step k (timed); stops after `max_steps` steps. us per step.
fn timed_replay(
    records: &[TrialRecord],
    max_steps: u64,
    len: impl Fn(&TrialRecord) -> usize,
    mut f: impl FnMut(&TrialRecord, Option<usize>) -> Result<()>,
) -> Result<f64> {
    let (mut steps, mut secs) = (0u64, 0.0f64);
    'trials: for r in records {
        f(r, None)?;
        let t = Instant::now();
        for k in 0..len(r) {
            f(r, Some(k))?;
            steps += 1;
            if steps >= max_steps {
                secs += t.elapsed().as_secs_f64();
                break 'trials;
            }
        }
        secs += t.elapsed().as_secs_f64();
    }
    Ok(secs * 1e6 / steps.max(1) as f64)
}

/// The plant alone, replaying the closed loop's trials (same start postures, same EPs,
/// so as many steps on the cup as in training): us per plant step, resets excluded.
fn plant_replay(rig: &mut Rig, records: &[TrialRecord], max_steps: u64) -> Result<f64> {
    timed_replay(
        records,
        max_steps,
        |r| r.eps.len(),
        |r, k| match k {
            None => {
                rig.place = r.place;
                rig.start_plant(r.start.0, r.start.1).map(drop)
            }
            Some(k) => rig.step_plant_with(k as u32, r.eps[k]),
        },
    )
}

/// The learner alone for `steps` steps, inputs as the plant left them, us per step (the
/// dense path's measure: replaying needs the same learner instance as the loop).
fn learner_alone(rig: &mut Rig, steps: u64) -> Result<f64> {
    let l = rig.system().index("learner").ok_or_else(|| anyhow!("the system has no component 'learner'"))?;
    let tl = Instant::now();
    for _ in 0..steps {
        let t = rig.learner_time();
        rig.system_mut().step(l, t, DT)?;
        rig.learner_steps += 1;
    }
    Ok(tl.elapsed().as_secs_f64() * 1e6 / steps.max(1) as f64)
}

/// The learner alone replaying the closed loop's own trials (the plant outputs it saw,
/// trial starts, the ability schedule, learning on), after restoring its state from
/// before the loop: the same active map rows and updates as in training. us per step.
fn learner_replay(rig: &mut Rig, cfg: &RunConfig, records: &[TrialRecord], cycles: u64, max_steps: u64) -> Result<f64> {
    let schedule = crate::protocol::Schedule::new(cfg.ability_start, cfg.ability_end, cycles);
    timed_replay(
        records,
        max_steps,
        |r| r.rows.len(),
        |r, k| match k {
            None => Ok(()),
            Some(k) => {
                let c = (r.first_cycle + k as u64).min(cycles);
                rig.step_learner_with(&r.rows[k], k == 0, schedule.at(c))
            }
        },
    )
}

/// The closed loop for `cycles` cycles, then the plant and the learner alone.
pub fn measure_loop(rig: &mut Rig, cfg: &RunConfig, cycles: u64) -> Result<LoopNumbers> {
    if cycles == 0 {
        bail!("--cycles must be at least 1");
    }
    let l = rig.system().index("learner").ok_or_else(|| anyhow!("the system has no component 'learner'"))?;
    let t_before = rig.learner_time();
    let steps_before = rig.learner_steps;
    rig.system_mut().fmu_mut(l).save_state(2, t_before)?;
    let t = Instant::now();
    let mut timer = Timer::default();
    let (trials, records) = closed_loop(rig, cfg, cycles, &mut timer)?;
    let total = t.elapsed().as_secs_f64();
    let split = timer.split;
    let m = cycles.clamp(100, 20_000);
    let mid = rig.ranges.centre();
    let tr = Instant::now();
    let resets = 50;
    for _ in 0..resets {
        rig.start_plant(mid.0, mid.1)?;
    }
    let reset_us = tr.elapsed().as_secs_f64() * 1e6 / resets as f64;
    let places = match &cfg.cup_region {
        Some(r) => Some(place_resets(rig, cfg, r)?),
        None => None,
    };
    // Plant alone on the closed loop's own trials.
    let plant_us = plant_replay(rig, &records, m)?;
    rig.place = None;
    // The learner from where the loop started it, replaying the loop's inputs.
    let t_end = rig.learner_time();
    rig.system_mut().fmu_mut(l).restore_state(2, t_end)?;
    rig.learner_steps = steps_before;
    let learner_us = learner_replay(rig, cfg, &records, cycles, m)?;
    let loop_us = total * 1e6 / cycles as f64;
    let per_trial_reset = reset_us * trials as f64 / cycles as f64;
    Ok(LoopNumbers {
        cycles,
        trials,
        cycles_per_s: cycles as f64 / total,
        loop_us,
        plant_us,
        learner_us,
        plant_reset_init_us: reset_us,
        master_overhead_us: loop_us - plant_us - learner_us - per_trial_reset,
        loop_learner_us: split.learner_s * 1e6 / cycles as f64,
        loop_plant_us: split.plant_s * 1e6 / cycles as f64,
        loop_master_us: (total - split.learner_s - split.plant_s) * 1e6 / cycles as f64,
        places,
    })
}

/// Dense learner steps for a bench of `cycles` cycles: a tenth, 100 to 2,000 (about
/// 170 us each).
pub fn dense_steps(cycles: u64) -> u64 {
    (cycles / 10).clamp(100, 2_000)
}

/// A second rig whose learner has `dense_updates = true`: one short training trial (so
/// that traces and weights are not at their start values), then `steps` learner steps
/// alone. `Ok(Err(reason))` if the learner FMU has no `dense_updates` parameter.
pub fn measure_dense(cfg: &RunConfig, steps: u64) -> Result<std::result::Result<DenseNumbers, String>> {
    let mut rig = Rig::new(cfg)?;
    let has = rig.learner().var("dense_updates").is_some_and(|v| v.ty == fmu_host::VarType::Boolean);
    rig.terminate()?;
    drop(rig);
    if !has {
        return Ok(Err("the learner FMU has no Boolean parameter dense_updates".into()));
    }
    let mut rig = Rig::new_with(cfg, &[("dense_updates", Value::Boolean(true))])?;
    closed_loop(&mut rig, cfg, 100, &mut ())?;
    let us = learner_alone(&mut rig, steps)?;
    rig.terminate()?;
    Ok(Ok(DenseNumbers { steps, learner_dense_us: us }))
}

/// Thread counts for the scaling measurement: 1, 2, 4, ... below `cores`, and `cores`.
pub fn default_thread_counts(cores: usize) -> Vec<usize> {
    let mut v = vec![1];
    let mut t = 2;
    while t < cores {
        v.push(t);
        t *= 2;
    }
    if cores > 1 {
        v.push(cores);
    }
    v
}

/// One seed as `reach train --seeds` runs it (its own FMU instances: load, instantiate,
/// initialize, the closed training loop, terminate), without the evaluations and files.
fn one_seed(cfg: &RunConfig, cycles: u64) -> Result<()> {
    let mut rig = Rig::new(cfg)?;
    closed_loop(&mut rig, cfg, cycles, &mut ())?;
    rig.terminate()?;
    Ok(())
}

/// `seeds` seeds of `cycles` cycles with each thread count in a rayon pool (as
/// `reach train --seeds --threads T`).
pub fn measure_scaling(cfg: &RunConfig, cycles: u64, opts: &ScalingOptions, out: Output) -> Result<Vec<ScalingRow>> {
    if opts.seeds == 0 {
        bail!("--seeds must be at least 1");
    }
    let seeds: Vec<u64> = (0..opts.seeds).map(|k| cfg.seed + k).collect();
    let mut rows: Vec<ScalingRow> = Vec::new();
    for &threads in &opts.threads {
        let threads = threads.max(1);
        out.say(format_args!(
            "scaling: {} seeds x {cycles} cycles on {threads} thread{} ...",
            opts.seeds,
            if threads == 1 { "" } else { "s" }
        ));
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .map_err(|e| anyhow!("cannot start {threads} threads: {e}"))?;
        let t0 = Instant::now();
        pool.install(|| {
            seeds
                .par_iter()
                .map(|&s| {
                    let mut c = cfg.clone();
                    c.seed = s;
                    one_seed(&c, cycles).map_err(|e| e.context(format!("seed {s}")))
                })
                .collect::<Result<Vec<()>>>()
        })?;
        let wall = t0.elapsed().as_secs_f64();
        let sps = opts.seeds as f64 / wall;
        let base = rows.iter().find(|r| r.threads == 1).map(|r| r.seeds_per_s);
        let speedup = base.map(|b| sps / b).unwrap_or(f64::NAN);
        rows.push(ScalingRow {
            threads,
            seeds: opts.seeds,
            cycles_per_seed: cycles,
            wall_s: wall,
            seeds_per_s: sps,
            cycles_per_s: (opts.seeds * cycles) as f64 / wall,
            speedup: if threads == 1 { 1.0 } else { speedup },
            efficiency: if threads == 1 { 1.0 } else { speedup / threads as f64 },
        });
    }
    Ok(rows)
}
