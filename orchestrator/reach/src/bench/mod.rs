//! `reach bench`: the cost per master cycle of the closed training loop, per plant step
//! and per learner step (fast and dense path), the peak memory of the process, the
//! NumPy+fmpy reference loop (`benches/reference/numpy_loop.py`, run as a child process
//! on the same plant FMU) and, with `--scaling`, how multi-seed runs scale with threads.
//!
//! Every number is measured; a measurement that cannot be made (no Python with fmpy and
//! NumPy, a learner FMU without `dense_updates`, no /proc) is `null` in the JSON with the
//! reason beside it, never a stand-in value.
//!
//! | module | concept |
//! | --- | --- |
//! | [`measure`] | the closed loop, the plant replaying it, the learner alone, the dense path, multi-seed scaling |
//! | [`mod@reference`] | the NumPy+fmpy reference loop as a child process |
//! | [`mod@machine`] | the machine and the process: CPU, cores, peak RSS, the learner's SIMD level |
//! | [`table`] | the printed table |

pub mod machine;
pub mod measure;
pub mod reference;
pub mod table;

use std::path::Path;

use anyhow::Result;
use serde::Serialize;

use crate::output::Output;
use crate::protocol::{Rig, RunConfig};

pub use machine::{kernels_simd, machine, peak_rss_mb, Machine};
pub use measure::{
    default_thread_counts, dense_steps, measure_dense, measure_loop, measure_scaling, DenseNumbers, LoopNumbers,
    ScalingRow,
};
pub use reference::{run_reference, Reference, ReferenceOptions, REFERENCE_SCRIPT};

/// What to measure.
#[derive(Debug, Clone)]
pub struct Options {
    /// Cycles of the closed loop (and per seed of the scaling runs).
    pub cycles: u64,
    /// `None`: skip the reference loop (`--no-reference`).
    pub reference: Option<ReferenceOptions>,
    /// `None`: no scaling measurement.
    pub scaling: Option<ScalingOptions>,
    /// Where the progress messages go.
    pub out: Output,
}

#[derive(Debug, Clone)]
pub struct ScalingOptions {
    /// Seeds per thread count (seed, seed + 1, ...).
    pub seeds: u64,
    /// Thread counts to run with (default: [`default_thread_counts`]).
    pub threads: Vec<usize>,
}

/// An FMU the bench ran.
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

/// The rig's effective parameters (the system's bindings after `--set`) that the reference
/// loop does not compute ([`reference::not_built_in`]).
fn reference_mismatch(rig: &Rig) -> Vec<String> {
    let mut bound = Vec::new();
    for comp in ["plant", "learner"] {
        let Some(c) = rig.system().index(comp) else { continue };
        for (name, value) in rig.system().params(c) {
            let (x, written) = match value {
                ssp::Value::Real(x) => (Some(*x), x.to_string()),
                ssp::Value::Integer(i) => (None, i.to_string()),
                ssp::Value::Boolean(b) => (None, b.to_string()),
                ssp::Value::String(t) => (None, t.clone()),
            };
            bound.push((comp, name.as_str(), x, written));
        }
    }
    reference::not_built_in(bound)
}

/// The whole bench.
pub fn run(cfg: &RunConfig, opts: &Options) -> Result<Report> {
    let out = opts.out;
    let mut rig = Rig::new(cfg)?;
    let canonical = |p: &Path| std::fs::canonicalize(p).unwrap_or_else(|_| p.to_owned());
    let plant_path = canonical(&rig.plant().path);
    let fmus = Fmus {
        plant: FmuInfo { file: plant_path.display().to_string(), guid: rig.plant().guid.clone() },
        learner: FmuInfo {
            file: canonical(&rig.learner().path).display().to_string(),
            guid: rig.learner().guid.clone(),
        },
    };
    out.say(format_args!("closed loop: {} cycles ...", opts.cycles));
    let unlike_reference = reference_mismatch(&rig);
    let run = measure_loop(&mut rig, cfg, opts.cycles)?;
    rig.terminate()?;
    drop(rig);
    let steps = dense_steps(opts.cycles);
    out.say(format_args!("dense learner (dense_updates=true): {steps} steps ..."));
    let (dense_us, dense_steps_done, dense_missing) = match measure_dense(cfg, steps)? {
        Ok(d) => (Some(d.learner_dense_us), Some(d.steps), None),
        Err(why) => (None, None, Some(why)),
    };
    let scaling = match &opts.scaling {
        Some(s) => Some(measure_scaling(cfg, opts.cycles, s, out)?),
        None => None,
    };
    let peak = peak_rss_mb();
    let (reference, reference_missing) = match &opts.reference {
        None => (None, Some("skipped (--no-reference)".to_owned())),
        // The reference loop has the paper's stated parameters built in: a system (or a
        // --set) that binds others would not compute the same experiment in both loops.
        Some(_) if !unlike_reference.is_empty() => (
            None,
            Some(format!(
                "not comparable: the system binds {} that the reference loop does not compute \
                 (it runs the stated values only: compare with --system {})",
                unlike_reference.join(", "),
                crate::locate::STATED_SYSTEM
            )),
        ),
        Some(r) => match run_reference(r, &plant_path, cfg.seed, out) {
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
        set: cfg.set.iter().map(ToString::to_string).collect(),
    })
}
