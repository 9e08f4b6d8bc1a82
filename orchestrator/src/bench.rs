//! `reach bench`: the cost per master cycle of the closed training loop, per plant step
//! and per learner step (fast and dense path), the peak memory of the process, the
//! NumPy+fmpy reference loop (`benches/reference/numpy_loop.py`, run as a child process
//! on the same plant FMU) and, with `--scaling`, how multi-seed runs scale with threads.
//!
//! Every number is measured; a measurement that cannot be made (no Python with fmpy and
//! NumPy, a learner FMU without `dense_updates`, no /proc) is `null` in the JSON with the
//! reason beside it, never a stand-in value.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Instant;

use anyhow::{anyhow, bail, Result};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::Serialize;

use crate::ssp::Value;
use crate::train::{Mode, Rig, RunConfig, DT};

/// The reference loop, relative to the repository root.
pub const REFERENCE_SCRIPT: &str = "benches/reference/numpy_loop.py";

/// Start postures in a row that touch the cup or handle before the bench gives up.
const MAX_INVALID_IN_A_ROW: u64 = 10_000;

/// What to measure.
#[derive(Debug, Clone)]
pub struct Options {
    /// Cycles of the closed loop (and per seed of the scaling runs).
    pub cycles: u64,
    /// `None`: skip the reference loop (`--no-reference`).
    pub reference: Option<ReferenceOptions>,
    /// `None`: no scaling measurement.
    pub scaling: Option<ScalingOptions>,
    /// Progress messages on stderr.
    pub verbose: bool,
}

#[derive(Debug, Clone)]
pub struct ReferenceOptions {
    /// Cycles of the reference loop (it costs milliseconds per cycle).
    pub cycles: u64,
    /// The interpreter given with `--python`; else `$REACH_PYTHON`, the repository's
    /// `.venv/bin/python`, `python3`.
    pub python: Option<PathBuf>,
}

#[derive(Debug, Clone)]
pub struct ScalingOptions {
    /// Seeds per thread count (seed, seed + 1, ...).
    pub seeds: u64,
    /// Thread counts to run with (default: [`default_thread_counts`]).
    pub threads: Vec<usize>,
}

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
    /// Learner alone (fast path) after the loop, inputs as the plant left them: set +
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
}

/// The learner instantiated with `dense_updates = true`.
#[derive(Debug, Clone, Serialize)]
pub struct DenseNumbers {
    pub steps: u64,
    pub learner_dense_us: f64,
}

/// What `numpy_loop.py --json` reported.
#[derive(Debug, Clone, Serialize)]
pub struct Reference {
    pub cycles: u64,
    pub reference_us: f64,
    pub learner_us: Option<f64>,
    pub plant_us: Option<f64>,
    pub trials: Option<u64>,
    pub dtype: Option<String>,
    pub python: String,
    pub python_version: Option<String>,
    pub numpy: Option<String>,
    pub fmpy: Option<String>,
    pub wall_s: f64,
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

#[derive(Debug, Clone, Serialize)]
pub struct Machine {
    pub cpu: Option<String>,
    /// Threads this process may run at once (what `--seeds` uses).
    pub cores: usize,
    pub arch: &'static str,
    pub os: &'static str,
}

#[derive(Debug, Clone, Serialize)]
pub struct FmuInfo {
    pub file: String,
    pub guid: String,
}

#[derive(Debug, Clone, Serialize)]
pub struct Fmus {
    pub plant: FmuInfo,
    pub learner: FmuInfo,
}

/// Everything `reach bench` prints.
#[derive(Debug, Clone, Serialize)]
pub struct Report {
    pub reach_version: &'static str,
    #[serde(flatten)]
    pub run: LoopNumbers,
    /// Earlier names of loop_us, plant_us and learner_us (kept for older readers).
    pub cycle_us: f64,
    pub plant_step_us: f64,
    pub learner_step_us: f64,
    pub learner_dense_us: Option<f64>,
    pub learner_dense_steps: Option<u64>,
    /// Why learner_dense_us is null.
    pub learner_dense_missing: Option<String>,
    /// VmHWM of this process after the runs (the reference loop is another process), MB.
    pub peak_rss_mb: Option<f64>,
    pub reference_us: Option<f64>,
    /// reference_us / loop_us.
    pub speedup: Option<f64>,
    /// Cycles asked of the reference loop (0 with --no-reference).
    pub reference_cycles: u64,
    pub reference: Option<Reference>,
    /// Why reference_us is null.
    pub reference_missing: Option<String>,
    pub scaling: Option<Vec<ScalingRow>>,
    pub machine: Machine,
    /// The learner's kernel version on this CPU by its own run-time rule (AVX-512F, else
    /// AVX2, else baseline); the FMU does not report it.
    pub kernels_simd: &'static str,
    pub fmus: Fmus,
    /// The `--set` parameter overrides of this run (empty: the system's own parameters).
    pub set: Vec<String>,
}

/// One trial of the closed loop as the plant saw it: start posture and the EP of every
/// plant step.
struct TrialRecord {
    start: (f64, f64),
    eps: Vec<[f64; 2]>,
}

/// Run the closed training loop (the protocol of `reach train`: random start postures,
/// trials of up to `timeout_cycles`, ability schedule over `cycles`; no evaluations, no
/// files) for `cycles` cycles on an initialized rig. Returns the number of trials and
/// the record of each (the per-cycle record costs a push per cycle, well under 1 %).
fn closed_loop(rig: &mut Rig, cfg: &RunConfig, cycles: u64) -> Result<(u64, Vec<TrialRecord>)> {
    let mut rng = ChaCha8Rng::seed_from_u64(cfg.seed);
    let (s0, s1) = rig.ranges.shoulder;
    let (e0, e1) = rig.ranges.elbow;
    let schedule = (cfg.ability_start, cfg.ability_end, cycles.max(1));
    let mut done = 0u64;
    let mut trials = 0u64;
    let mut invalid = 0u64;
    let mut records = Vec::new();
    while done < cycles {
        let u: f64 = rng.random();
        let v: f64 = rng.random();
        let start = (s0 + u * (s1 - s0), e0 + v * (e1 - e0));
        if !rig.start_plant(start.0, start.1)? {
            invalid += 1;
            if invalid >= MAX_INVALID_IN_A_ROW {
                bail!("{MAX_INVALID_IN_A_ROW} start postures in a row touch the cup or handle right after initialization");
            }
            continue;
        }
        invalid = 0;
        rig.run_trial(
            Mode::Train,
            cfg.timeout_cycles,
            &mut done,
            cycles,
            schedule,
            true,
            None,
        )?;
        records.push(TrialRecord {
            start,
            eps: rig.recorded_eps(),
        });
        trials += 1;
    }
    Ok((trials, records))
}

/// The plant alone, replaying the closed loop's trials (same start postures, same EPs,
/// so as many steps on the cup as in training): us per plant step, resets excluded.
fn plant_replay(rig: &mut Rig, records: &[TrialRecord], max_steps: u64) -> Result<f64> {
    let (mut steps, mut secs) = (0u64, 0.0f64);
    'trials: for r in records {
        rig.start_plant(r.start.0, r.start.1)?;
        let t = Instant::now();
        for (k, &ep) in r.eps.iter().enumerate() {
            rig.step_plant_with(k as u32, ep)?;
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

fn index(rig: &Rig, name: &str) -> Result<usize> {
    rig.sys
        .index(name)
        .ok_or_else(|| anyhow!("the system has no component '{name}'"))
}

/// The learner alone for `steps` steps, inputs as the plant left them, us per step.
fn learner_alone(rig: &mut Rig, steps: u64) -> Result<f64> {
    let l = index(rig, "learner")?;
    let tl = Instant::now();
    for _ in 0..steps {
        let t = rig.learner_time();
        rig.sys.step(l, t, DT)?;
        rig.learner_steps += 1;
    }
    Ok(tl.elapsed().as_secs_f64() * 1e6 / steps.max(1) as f64)
}

/// The closed loop for `cycles` cycles, then the plant and the learner alone.
pub fn measure_loop(rig: &mut Rig, cfg: &RunConfig, cycles: u64) -> Result<LoopNumbers> {
    if cycles == 0 {
        bail!("--cycles must be at least 1");
    }
    rig.split = Some(Default::default());
    let t = Instant::now();
    let (trials, records) = closed_loop(rig, cfg, cycles)?;
    let total = t.elapsed().as_secs_f64();
    let split = rig.split.take().unwrap_or_default();
    let m = cycles.clamp(100, 20_000);
    let (s0, s1) = rig.ranges.shoulder;
    let (e0, e1) = rig.ranges.elbow;
    let mid = ((s0 + s1) / 2.0, (e0 + e1) / 2.0);
    let tr = Instant::now();
    let resets = 50;
    for _ in 0..resets {
        rig.start_plant(mid.0, mid.1)?;
    }
    let reset_us = tr.elapsed().as_secs_f64() * 1e6 / resets as f64;
    // Plant alone on the closed loop's own trials.
    let plant_us = plant_replay(rig, &records, m)?;
    let learner_us = learner_alone(rig, m)?;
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
pub fn measure_dense(
    cfg: &RunConfig,
    steps: u64,
) -> Result<std::result::Result<DenseNumbers, String>> {
    let mut rig = Rig::new(cfg)?;
    let has = rig
        .learner()
        .var("dense_updates")
        .is_some_and(|v| v.ty == crate::fmu::VarType::Boolean);
    rig.terminate()?;
    drop(rig);
    if !has {
        return Ok(Err(
            "the learner FMU has no Boolean parameter dense_updates".into(),
        ));
    }
    let mut rig = Rig::new_with(cfg, &[("dense_updates", Value::Boolean(true))])?;
    closed_loop(&mut rig, cfg, 100)?;
    let us = learner_alone(&mut rig, steps)?;
    rig.terminate()?;
    Ok(Ok(DenseNumbers {
        steps,
        learner_dense_us: us,
    }))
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
    closed_loop(&mut rig, cfg, cycles)?;
    rig.terminate()?;
    Ok(())
}

/// `seeds` seeds of `cycles` cycles with each thread count in a rayon pool (as
/// `reach train --seeds --threads T`).
pub fn measure_scaling(
    cfg: &RunConfig,
    cycles: u64,
    opts: &ScalingOptions,
    verbose: bool,
) -> Result<Vec<ScalingRow>> {
    if opts.seeds == 0 {
        bail!("--seeds must be at least 1");
    }
    let seeds: Vec<u64> = (0..opts.seeds).map(|k| cfg.seed + k).collect();
    let mut rows: Vec<ScalingRow> = Vec::new();
    for &threads in &opts.threads {
        let threads = threads.max(1);
        if verbose {
            eprintln!(
                "scaling: {} seeds x {cycles} cycles on {threads} thread{} ...",
                opts.seeds,
                if threads == 1 { "" } else { "s" }
            );
        }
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
            efficiency: if threads == 1 {
                1.0
            } else {
                speedup / threads as f64
            },
        });
    }
    Ok(rows)
}

/// VmHWM of this process, MB (Linux).
pub fn peak_rss_mb() -> Option<f64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: f64 = line
        .trim_start_matches("VmHWM:")
        .trim()
        .trim_end_matches("kB")
        .trim()
        .parse()
        .ok()?;
    Some(kb / 1024.0)
}

pub fn machine() -> Machine {
    let cpu = std::fs::read_to_string("/proc/cpuinfo").ok().and_then(|s| {
        s.lines()
            .find(|l| {
                l.starts_with("model name") || l.starts_with("Hardware") || l.starts_with("Model")
            })
            .and_then(|l| l.split_once(':'))
            .map(|(_, v)| v.trim().to_owned())
            .filter(|v| !v.is_empty())
    });
    Machine {
        cpu,
        cores: std::thread::available_parallelism()
            .map(|c| c.get())
            .unwrap_or(1),
        arch: std::env::consts::ARCH,
        os: std::env::consts::OS,
    }
}

/// The learner's kernel selection rule (learner/src/kernels.rs) applied to this CPU.
pub fn kernels_simd() -> &'static str {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx2") {
            if std::arch::is_x86_feature_detected!("avx512f") {
                return "avx512f";
            }
            return "avx2";
        }
    }
    "baseline"
}

fn find_upwards(rel: &str) -> Option<PathBuf> {
    let mut starts = Vec::new();
    if let Ok(cwd) = std::env::current_dir() {
        starts.push(cwd);
    }
    if let Ok(exe) = std::env::current_exe() {
        if let Some(d) = exe.parent() {
            starts.push(d.to_owned());
        }
    }
    starts
        .iter()
        .flat_map(|s| s.ancestors().map(|a| a.join(rel)).collect::<Vec<_>>())
        .find(|p| p.is_file())
}

/// The interpreter for the reference: `--python`, `$REACH_PYTHON`, the repository's
/// `.venv/bin/python`, `python3`.
fn python(explicit: Option<&Path>, repo: Option<&Path>) -> PathBuf {
    if let Some(p) = explicit {
        return p.to_owned();
    }
    if let Some(p) = std::env::var_os("REACH_PYTHON").filter(|p| !p.is_empty()) {
        return PathBuf::from(p);
    }
    if let Some(r) = repo {
        let v = r.join(".venv/bin/python");
        if v.exists() {
            return v;
        }
    }
    PathBuf::from("python3")
}

fn short(s: &str) -> String {
    let s = s.trim();
    if s.chars().count() > 300 {
        format!("{}...", s.chars().take(300).collect::<String>())
    } else {
        s.to_owned()
    }
}

/// Run `numpy_loop.py --json` on `plant`; `Err(reason)` if it cannot be measured.
pub fn run_reference(
    opts: &ReferenceOptions,
    plant: &Path,
    seed: u64,
    verbose: bool,
) -> std::result::Result<Reference, String> {
    if opts.cycles == 0 {
        return Err("--reference-cycles is 0".into());
    }
    let script = find_upwards(REFERENCE_SCRIPT).ok_or_else(|| {
        format!("{REFERENCE_SCRIPT} not found above the current folder or the reach executable")
    })?;
    let repo = script.ancestors().nth(3).map(Path::to_owned);
    let py = python(opts.python.as_deref(), repo.as_deref());
    if verbose {
        eprintln!(
            "reference: {} {} cycles with {} (a few ms per cycle) ...",
            REFERENCE_SCRIPT,
            opts.cycles,
            py.display()
        );
    }
    let t0 = Instant::now();
    let out = Command::new(&py)
        .arg(&script)
        .arg("--fmu")
        .arg(plant)
        .args(["--cycles", &opts.cycles.to_string()])
        .args(["--seed", &seed.to_string()])
        .arg("--json")
        .stdin(Stdio::null())
        .output()
        .map_err(|e| format!("cannot run {}: {e}", py.display()))?;
    let wall = t0.elapsed().as_secs_f64();
    if !out.status.success() {
        let err = String::from_utf8_lossy(&out.stderr);
        let last = err
            .lines()
            .rev()
            .find(|l| !l.trim().is_empty())
            .unwrap_or("");
        return Err(format!(
            "{} {REFERENCE_SCRIPT} failed ({}){}{}",
            py.display(),
            out.status,
            if last.is_empty() { "" } else { ": " },
            short(last)
        ));
    }
    let text = String::from_utf8_lossy(&out.stdout);
    let line = text
        .lines()
        .rev()
        .find(|l| l.trim_start().starts_with('{'))
        .unwrap_or("");
    let v: serde_json::Value = serde_json::from_str(line).map_err(|e| {
        format!(
            "{REFERENCE_SCRIPT} printed no JSON object ({e}): {}",
            short(&text)
        )
    })?;
    let num = |k: &str| v.get(k).and_then(|x| x.as_f64()).filter(|x| x.is_finite());
    let string = |k: &str| v.get(k).and_then(|x| x.as_str()).map(str::to_owned);
    let reference_us = num("reference_us").filter(|x| *x > 0.0).ok_or_else(|| {
        format!(
            "{REFERENCE_SCRIPT} reported no positive reference_us: {}",
            short(line)
        )
    })?;
    Ok(Reference {
        cycles: v
            .get("cycles")
            .and_then(|x| x.as_u64())
            .unwrap_or(opts.cycles),
        reference_us,
        learner_us: num("learner_us"),
        plant_us: num("plant_us"),
        trials: v.get("trials").and_then(|x| x.as_u64()),
        dtype: string("dtype"),
        python: py.display().to_string(),
        python_version: string("python"),
        numpy: string("numpy"),
        fmpy: string("fmpy"),
        wall_s: wall,
    })
}

/// The whole bench.
pub fn run(cfg: &RunConfig, opts: &Options) -> Result<Report> {
    let verbose = opts.verbose;
    let mut rig = Rig::new(cfg)?;
    let canonical = |p: &Path| std::fs::canonicalize(p).unwrap_or_else(|_| p.to_owned());
    let plant_path = canonical(&rig.plant().path);
    let fmus = Fmus {
        plant: FmuInfo {
            file: plant_path.display().to_string(),
            guid: rig.plant().guid.clone(),
        },
        learner: FmuInfo {
            file: canonical(&rig.learner().path).display().to_string(),
            guid: rig.learner().guid.clone(),
        },
    };
    if verbose {
        eprintln!("closed loop: {} cycles ...", opts.cycles);
    }
    let run = measure_loop(&mut rig, cfg, opts.cycles)?;
    rig.terminate()?;
    drop(rig);
    let steps = dense_steps(opts.cycles);
    if verbose {
        eprintln!("dense learner (dense_updates=true): {steps} steps ...");
    }
    let (dense_us, dense_steps_done, dense_missing) = match measure_dense(cfg, steps)? {
        Ok(d) => (Some(d.learner_dense_us), Some(d.steps), None),
        Err(why) => (None, None, Some(why)),
    };
    let scaling = match &opts.scaling {
        Some(s) => Some(measure_scaling(cfg, opts.cycles, s, verbose)?),
        None => None,
    };
    let peak = peak_rss_mb();
    let (reference, reference_missing) = match &opts.reference {
        None => (None, Some("skipped (--no-reference)".to_owned())),
        // The reference loop has the paper's parameters built in: with overrides the two
        // loops would not compute the same experiment.
        Some(_) if !cfg.set.is_empty() => (
            None,
            Some(format!(
                "not comparable: --set {} changes parameters the reference loop has built in",
                cfg.set.join(" --set ")
            )),
        ),
        Some(r) => match run_reference(r, &plant_path, cfg.seed, verbose) {
            Ok(x) => (Some(x), None),
            Err(why) => (None, Some(why)),
        },
    };
    let reference_us = reference.as_ref().map(|r| r.reference_us);
    Ok(Report {
        reach_version: env!("CARGO_PKG_VERSION"),
        cycle_us: run.loop_us,
        plant_step_us: run.plant_us,
        learner_step_us: run.learner_us,
        speedup: reference_us.map(|r| r / run.loop_us),
        run,
        learner_dense_us: dense_us,
        learner_dense_steps: dense_steps_done,
        learner_dense_missing: dense_missing,
        peak_rss_mb: peak,
        reference_us,
        reference_cycles: opts.reference.as_ref().map(|r| r.cycles).unwrap_or(0),
        reference,
        reference_missing,
        scaling,
        machine: machine(),
        kernels_simd: kernels_simd(),
        fmus,
        set: cfg.set.clone(),
    })
}

impl Report {
    /// The markdown tables and context lines of `reach bench`.
    pub fn table(&self) -> String {
        let r = &self.run;
        let mut s = String::new();
        let mut row = |k: &str, v: String| {
            let _ = writeln!(s, "| {k} | {v} |");
        };
        row("measure", "value".into());
        row("---", "---".into());
        row(
            "master cycles (trials, resets, evaluation off)",
            format!("{}", r.cycles),
        );
        row("cycles per second", format!("{:.0}", r.cycles_per_s));
        row(
            "time per cycle (closed loop)",
            format!("{:.2} us", r.loop_us),
        );
        row(
            "  of it: learner / plant / master (timed inside the loop)",
            format!(
                "{:.2} / {:.2} / {:.2} us",
                r.loop_learner_us, r.loop_plant_us, r.loop_master_us
            ),
        );
        row(
            "plant step alone, replaying the loop's trials (set + doStep + get)",
            format!("{:.2} us", r.plant_us),
        );
        row(
            "learner step alone, inputs held (set + doStep + get)",
            format!("{:.2} us", r.learner_us),
        );
        row(
            "learner step, dense reference path (dense_updates=true)",
            match (self.learner_dense_us, self.learner_dense_steps) {
                (Some(u), Some(n)) => format!("{u:.2} us ({n} steps)"),
                _ => format!(
                    "not measured: {}",
                    self.learner_dense_missing.as_deref().unwrap_or("?")
                ),
            },
        );
        row(
            "plant reset + initialization",
            format!("{:.2} us", r.plant_reset_init_us),
        );
        row(
            "loop minus the FMUs alone and the resets",
            format!("{:.3} us", r.master_overhead_us),
        );
        row(
            "peak RSS of reach (VmHWM)",
            self.peak_rss_mb
                .map(|m| format!("{m:.1} MB"))
                .unwrap_or_else(|| "not available".into()),
        );
        match (&self.reference, self.speedup) {
            (Some(x), Some(sp)) => {
                row(
                    &format!("NumPy+fmpy reference loop, per cycle ({} cycles)", x.cycles),
                    format!("{:.1} us", x.reference_us),
                );
                row("speedup over the reference", format!("{sp:.1}x"));
            }
            _ => {
                row(
                    "NumPy+fmpy reference loop, per cycle",
                    format!(
                        "not measured: {}",
                        self.reference_missing.as_deref().unwrap_or("?")
                    ),
                );
                row("speedup over the reference", "-".into());
            }
        }
        if let Some(rows) = &self.scaling {
            s.push('\n');
            s.push_str("| threads | seeds x cycles | wall | seeds/s | cycles/s | speedup | parallel efficiency |\n");
            s.push_str("| --- | --- | --- | --- | --- | --- | --- |\n");
            for x in rows {
                let _ = writeln!(
                    s,
                    "| {} | {} x {} | {:.2} s | {:.3} | {:.0} | {:.2}x | {:.0} % |",
                    x.threads,
                    x.seeds,
                    x.cycles_per_seed,
                    x.wall_s,
                    x.seeds_per_s,
                    x.cycles_per_s,
                    x.speedup,
                    x.efficiency * 100.0
                );
            }
        }
        s.push('\n');
        let m = &self.machine;
        let _ = writeln!(
            s,
            "reach {} on {} ({} cores, {}-{}), learner kernels {}",
            self.reach_version,
            m.cpu.as_deref().unwrap_or("an unknown CPU"),
            m.cores,
            m.arch,
            m.os,
            self.kernels_simd
        );
        let _ = writeln!(s, "plant {}", self.fmus.plant.file);
        let _ = writeln!(s, "learner {}", self.fmus.learner.file);
        if !self.set.is_empty() {
            let _ = writeln!(s, "parameter overrides: --set {}", self.set.join(" --set "));
        }
        if let Some(x) = &self.reference {
            let _ = writeln!(
                s,
                "reference: Python {}, NumPy {}, fmpy {}, {} actor ({})",
                x.python_version.as_deref().unwrap_or("?"),
                x.numpy.as_deref().unwrap_or("?"),
                x.fmpy.as_deref().unwrap_or("?"),
                x.dtype.as_deref().unwrap_or("?"),
                x.python
            );
        }
        s
    }
}
