//! `reach sweep`: parameter grids x seeds, resumable, on every core or as a Slurm job
//! array. A run's results depend only on its settings and seed, not on the backend, the
//! chunking or the thread count.
//!
//! | module | concept |
//! | --- | --- |
//! | [`spec`] | the sweep (`sweep.toml`): grid, seeds, fixed overrides, backend |
//! | [`plan`] | its runs in order, their folders, the array's chunks |
//! | [`exec`] | one run: start, resume or skip; its record |
//! | [`local`] | every core of this machine |
//! | [`slurm`] | the job array script, `sbatch` |
//! | [`collect`] | sweep.csv, summary.csv |
//! | [`doc`] | sweep.md / sweep.html and the figures |
//! | [`places`] | the runs' evaluations over cup places: places.csv, places_summary.csv, places.md |

pub mod collect;
pub mod doc;
pub mod exec;
pub mod local;
pub mod places;
pub mod plan;
pub mod slurm;
pub mod spec;

use std::path::{Path, PathBuf};

use anyhow::{anyhow, bail, Context, Result};

use plan::Plan;
use spec::{BackendKind, Mode, SweepSpec};

use crate::locate::{self, absolute};
use crate::output::Output;
use crate::protocol::Rig;
use crate::runfolder::{write_atomic, write_json};

/// The spec file of a sweep folder.
pub const SPEC_FILE: &str = "sweep.toml";

/// Checks that need the FMUs, made once before any run starts: the fixed overrides
/// (through building the rig), and every grid value: its component and variable exist,
/// the variable is a parameter that can be set, and the value has its type and lies
/// within its declared min/max.
fn check_against_fmus(spec: &SweepSpec, plan: &Plan) -> Result<()> {
    let cfg = plan.config(spec, &plan.runs[0]).map_err(anyhow::Error::msg)?;
    let mut base = cfg.clone();
    base.set = spec.set.clone();
    let mut rig = Rig::new(&base)?;
    for region in spec::regions_of(spec)? {
        crate::protocol::places::check_region(&mut rig, &region)?;
    }
    for axis in &spec.grid {
        if axis.name == crate::protocol::places::AXIS {
            continue;
        }
        let (comp, name, _) = ssp::parse_set(&format!("{}=0", axis.name)).map_err(anyhow::Error::msg)?;
        let c = rig.system().index(&comp).ok_or_else(|| {
            anyhow!("--grid {}: the system has no component '{comp}' (it has: plant, learner)", axis.name)
        })?;
        let f = rig.system().fmu(c);
        let v = f
            .var(&name)
            .ok_or_else(|| anyhow!("--grid {}: {} ({}) has no variable '{name}'", axis.name, comp, f.file))?;
        if !v.settable_in_instantiated() || v.causality != fmu_host::Causality::Parameter {
            bail!("--grid {}: {comp}.{name} is {}, not a parameter that can be set", axis.name, v.describe());
        }
        for value in &axis.values {
            let (_, _, typed) =
                ssp::parse_set(&format!("{}={}", axis.name, value.spelling())).map_err(anyhow::Error::msg)?;
            v.check(&typed).map_err(|e| anyhow!("--grid {}: {comp}.{e}", axis.name))?;
        }
    }
    rig.terminate()?;
    Ok(())
}

/// Create the sweep in `dir` (or check that `dir` holds the same sweep): `sweep.toml`,
/// a `settings.json` per setting folder. Returns the plan.
pub fn prepare(mut spec: SweepSpec, dir: &Path, submit: bool) -> Result<(SweepSpec, Plan)> {
    spec.check()?;
    if spec.system.is_none() {
        spec.system = Some(locate::default_system()?);
    }
    for p in [&mut spec.system, &mut spec.plant, &mut spec.learner].into_iter().flatten() {
        *p = absolute(p);
    }
    let spec_path = dir.join(SPEC_FILE);
    if spec_path.is_file() {
        let old = SweepSpec::read(&spec_path)?;
        let d = spec.differences(&old);
        if !d.is_empty() {
            bail!(
                "{} holds another sweep; use another --out, or the same settings to resume it:\n  - {}",
                dir.display(),
                d.join("\n  - ")
            );
        }
    } else if dir.exists() && std::fs::read_dir(dir).map(|mut e| e.next().is_some()).unwrap_or(true) {
        bail!("output folder {} exists, is not empty and holds no {SPEC_FILE}", dir.display());
    }
    if submit {
        slurm::check_sbatch()?;
    }
    let plan = Plan::new(&spec, dir);
    check_against_fmus(&spec, &plan)?;
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    write_atomic(&spec_path, spec.to_toml().as_bytes())?;
    for (k, s) in plan.settings.iter().enumerate() {
        let sd = plan.setting_dir(k);
        std::fs::create_dir_all(&sd).with_context(|| format!("cannot create {}", sd.display()))?;
        write_json(
            &sd.join("settings.json"),
            &serde_json::json!({"label": s.label(), "values": s.values, "set": spec.set.iter().map(ssp::SetArg::as_str).collect::<Vec<_>>()}),
        )?;
    }
    Ok((spec, plan))
}

/// What `reach sweep` did.
pub enum Outcome {
    /// All runs ran here and were collected.
    Collected(Collected),
    /// The Slurm script was written (and submitted: the job id).
    Slurm { script: PathBuf, job: Option<String> },
}

/// Run a sweep with its backend.
pub fn run(spec: SweepSpec, dir: &Path, submit: bool, out: Output) -> Result<Outcome> {
    let (spec, plan) = prepare(spec, dir, submit)?;
    match spec.backend.kind {
        BackendKind::Local => {
            out.say(format_args!(
                "reach sweep: {} settings x {} seeds = {} runs of {} cycles into {}",
                plan.settings.len(),
                spec.seeds,
                plan.runs.len(),
                spec.cycles,
                dir.display()
            ));
            local::run(&spec, &plan, &plan.runs, spec.backend.threads, out)?;
            let c = collect_all(&spec, &plan, dir)?;
            check_collected(&spec, &plan, dir, &c)?;
            Ok(Outcome::Collected(c))
        }
        BackendKind::Slurm => {
            let script = slurm::write(&spec, &plan, dir)?;
            let job = if submit { Some(slurm::submit(&script, dir)?) } else { None };
            Ok(Outcome::Slurm { script, job })
        }
    }
}

fn check_collected(spec: &SweepSpec, plan: &Plan, dir: &Path, c: &Collected) -> Result<()> {
    let (failed, missing) = (c.count("failed"), c.count("missing"));
    if failed + missing > 0 {
        let list = doc::problems(spec, plan, &c.rows, dir);
        let more = list.len().saturating_sub(20);
        bail!(
            "{failed} run(s) failed and {missing} did not run, of {} (sweep.csv and {} list them):\n  - {}{}",
            c.rows.len(),
            c.markdown.display(),
            list[..list.len().min(20)].join("\n  - "),
            if more > 0 { format!("\n  ... and {more} more") } else { String::new() }
        );
    }
    Ok(())
}

/// `reach sweep --task K DIR`: the runs of array task `k` of the sweep in `dir`, with
/// `$SLURM_CPUS_PER_TASK` (else the spec's cpus_per_task) of them at a time.
pub fn task(dir: &Path, k: usize, out: Output) -> Result<()> {
    let spec = SweepSpec::read(&dir.join(SPEC_FILE))?;
    let plan = Plan::new(&spec, dir);
    let (tasks, _) = plan.chunks(spec.backend.max_array);
    if k >= tasks {
        bail!("--task {k}: the sweep in {} has tasks 0..{}", dir.display(), tasks - 1);
    }
    let threads =
        std::env::var("SLURM_CPUS_PER_TASK").ok().and_then(|s| s.parse().ok()).unwrap_or(spec.backend.cpus_per_task);
    let runs = plan.task_runs(spec.backend.max_array, k);
    let records = local::run(&spec, &plan, runs, threads, out)?;
    let failed: Vec<String> = runs
        .iter()
        .zip(&records)
        .filter(|(_, r)| r.status == exec::Status::Failed)
        .map(|(run, r)| {
            format!("{} seed {}: {}", plan.settings[run.setting].label(), run.seed, r.error.as_deref().unwrap_or(""))
        })
        .collect();
    for (run, r) in runs.iter().zip(&records) {
        let status = if r.status == exec::Status::Ok { "ok" } else { "failed" };
        out.say(format_args!(
            "task {k}: {} seed {}: {status} in {:.1} s",
            plan.settings[run.setting].label(),
            run.seed,
            r.wall_s
        ));
    }
    if !failed.is_empty() {
        bail!("task {k}: {} of {} runs failed:\n  - {}", failed.len(), runs.len(), failed.join("\n  - "));
    }
    Ok(())
}

/// `reach sweep --collect DIR`: the tables and report of the sweep in `dir` from its run
/// folders; an error lists the runs that failed or are missing (with their Slurm log).
pub fn collect_dir(dir: &Path) -> Result<Collected> {
    let spec = SweepSpec::read(&dir.join(SPEC_FILE))?;
    let plan = Plan::new(&spec, dir);
    let c = collect_all(&spec, &plan, dir)?;
    check_collected(&spec, &plan, dir, &c)?;
    Ok(c)
}

/// What `collect` found.
pub struct Collected {
    pub rows: Vec<collect::RunRow>,
    pub markdown: PathBuf,
}

impl Collected {
    pub fn count(&self, status: &str) -> usize {
        self.rows.iter().filter(|r| r.status == status).count()
    }
}

/// Read every run of the sweep in `dir` and write its tables, figures and report.
pub fn collect_all(spec: &SweepSpec, plan: &Plan, dir: &Path) -> Result<Collected> {
    let rows: Vec<collect::RunRow> = plan.runs.iter().map(|r| collect::read_run(spec, plan, r)).collect();
    write_atomic(&dir.join("sweep.csv"), collect::sweep_csv(spec, plan, &rows).as_bytes())?;
    let sums = collect::summaries(spec, plan, &rows);
    write_atomic(&dir.join("summary.csv"), collect::summary_csv(spec, plan, &sums).as_bytes())?;
    if spec.mode == Mode::Screen {
        write_atomic(&dir.join("ranking.csv"), collect::screen_ranking_csv(plan, &rows).0.as_bytes())?;
    }
    places::collect(plan, dir)?;
    let markdown = doc::write(spec, plan, dir, &rows, &sums)?;
    Ok(Collected { rows, markdown })
}
