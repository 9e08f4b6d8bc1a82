//! Running a sweep's runs on this machine: a rayon pool (one run per thread; each run
//! its own FMU instances), a progress bar over runs with an ETA.

use std::sync::atomic::{AtomicUsize, Ordering};

use anyhow::{anyhow, Result};
use rayon::prelude::*;

use super::exec::{self, RunRecord, Status};
use super::plan::{Plan, Run};
use super::spec::SweepSpec;
use crate::output::Output;

/// Run `runs` with `threads` at a time (0: one per core). Returns the records in order.
pub fn run(spec: &SweepSpec, plan: &Plan, runs: &[Run], threads: usize, out: Output) -> Result<Vec<RunRecord>> {
    let cores = std::thread::available_parallelism().map(|c| c.get()).unwrap_or(1);
    let threads = if threads == 0 { cores } else { threads }.min(runs.len().max(1));
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| anyhow!("cannot start {threads} threads: {e}"))?;
    let pb = out.bar(runs.len() as u64, "{spinner} [{elapsed_precise}] {bar:30} {pos}/{len} runs · ETA {eta} · {msg}");
    let failed = AtomicUsize::new(0);
    let records = pool.install(|| {
        runs.par_iter()
            .map(|r| {
                let rec = exec::execute(plan, spec, r)?;
                if rec.status == Status::Failed {
                    failed.fetch_add(1, Ordering::Relaxed);
                    pb.suspend(|| {
                        out.warn(format_args!(
                            "run {} seed {} failed: {}",
                            plan.settings[r.setting].label(),
                            r.seed,
                            rec.error.as_deref().unwrap_or("")
                        ))
                    });
                }
                pb.inc(1);
                pb.set_message(format!("{threads} at a time · {} failed", failed.load(Ordering::Relaxed)));
                Ok(rec)
            })
            .collect::<Result<Vec<_>>>()
    });
    pb.finish_and_clear();
    records
}
