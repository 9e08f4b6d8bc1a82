//! One small function per subcommand: turn the parsed options into the library's
//! settings, run, print what a user needs to know.

use std::path::{Path, PathBuf};

use anyhow::{anyhow, Result};

use fmu_host::{cosim, simulate, Sources};

use crate::bench;
use crate::cli::{
    BenchArgs, Cli, Command, DynamicsArgs, EvaluateArgs, ExportArgs, FmuArgs, ReportArgs, RunArgs, SimulateArgs,
    SweepArgs, SystemArgs, TrainArgs, WorldArgs,
};
use crate::locate::{self, absolute};
use crate::output::{Ctx, Output};
use crate::protocol::rig;
use crate::protocol::trainer::evaluate_state;
use crate::protocol::{RunConfig, Trainer};
use crate::report;
use crate::runfolder::Summary;
use crate::sweep::{self, spec::SweepSpec};

pub use crate::protocol::PAPER_CYCLES;
/// `reach bench`'s closed-loop cycles.
pub const BENCH_CYCLES: u64 = 20_000;

/// Run a parsed command line.
pub fn run(cli: Cli) -> Result<()> {
    // The one place the output sink is chosen.
    let ctx = cli.ctx();
    match cli.command {
        Command::Train(a) => train(a, ctx),
        Command::Evaluate(a) => evaluate(a, ctx),
        Command::Simulate(a) => simulate_one(a, ctx),
        Command::Run(a) => run_system(a, ctx),
        Command::Bench(a) => bench_run(a, ctx),
        Command::ExportSsp(a) => export_ssp(a, ctx.out),
        Command::Report(a) => report_run(a, ctx.out),
        Command::Sweep(a) => sweep_run(a, ctx.out),
        Command::World(a) => world_check(a, ctx),
        Command::Dynamics(a) => dynamics(a, ctx.out),
        Command::Contract => {
            println!("{}", serde_json::to_string_pretty(&crate::protocol::contract::to_json())?);
            Ok(())
        }
    }
}

fn world_check(a: WorldArgs, ctx: Ctx) -> Result<()> {
    if !(a.resolution.is_finite() && a.resolution >= 0.1 && a.resolution <= 20.0) {
        return Err(anyhow!("--resolution {}: must lie in 0.1..20 deg", a.resolution));
    }
    let mut cfg = config(&a.system, 0, 1, ctx.fmu_log);
    cfg.eval_grid = a.eval_grid.unwrap_or_default();
    let mut rig = crate::protocol::Rig::new(&cfg)?;
    let out = default_out(&a.out, "world");
    let w = crate::world::check(&mut rig, a.resolution)?;
    rig.terminate()?;
    crate::world::write(&w, &out)?;
    for l in crate::world::summary(&w) {
        ctx.out.result(&l, &l);
    }
    ctx.out.say(format_args!("world.json and world.png in {}", out.display()));
    Ok(())
}

/// A UTC time stamp `YYYYMMDD-HHMMSS` for default output folders.
pub fn utc_stamp() -> String {
    jiff::Timestamp::now().strftime("%Y%m%d-%H%M%S").to_string()
}

fn default_out(out: &Option<PathBuf>, kind: &str) -> PathBuf {
    out.clone().unwrap_or_else(|| PathBuf::from(format!("runs/{kind}-{}", utc_stamp())))
}

/// The run settings from the system options.
fn config(sys: &SystemArgs, cycles: u64, seed: u64, fmu_log: bool) -> RunConfig {
    let mut cfg = RunConfig::paper(cycles, seed);
    cfg.system = sys.system.as_deref().map(absolute);
    cfg.plant = sys.fmus.plant.as_deref().map(absolute);
    cfg.learner = sys.fmus.learner.as_deref().map(absolute);
    cfg.fmu_logging = fmu_log;
    cfg.set = sys.set.set.clone();
    cfg
}

/// FMU sources with `--plant` / `--learner` replacements.
fn sources(f: &FmuArgs) -> Sources {
    rig::sources(f.plant.as_deref(), f.learner.as_deref())
}

fn print_summary(s: &Summary, dir: &Path, out: Output) {
    out.say(format_args!(
        "trained {} cycles in {} trials ({} contacts, {} invalid start postures redrawn) in {:.1} s ({:.1} s of it evaluating): {:.0} training cycles/s",
        s.cycles, s.trials, s.contacts, s.invalid_draws, s.elapsed_s, s.evaluation_s, s.cycles_per_s
    ));
    for e in &s.evaluations {
        out.say(format_args!(
            "  {:<17} ability {:.3} at cycle {:>7}: mean time to reach {:.2} s, {} of {} valid postures hit the cup",
            e.condition, e.ability, e.at_cycle, e.mean_time_s, e.cup_hits, e.valid_postures
        ));
    }
    if s.reward_without_handle_contact > 0 {
        out.warn(format_args!("{} steps had reward != handle_contact", s.reward_without_handle_contact));
    }
    out.say(format_args!("results in {}", dir.display()));
}

fn print_report(md: &Path, html: &Path, out: Output) {
    // The one line a quiet run prints: where the report is.
    out.result(format_args!("report: {} (and {})", md.display(), html.display()), md.display());
}

fn report_of(dir: &Path, out: Output) -> Result<()> {
    out.say("drawing the figures (and the Fig. 7/8 co-simulations) ...");
    let r = report::write_report(dir)?;
    print_report(&r.markdown, &r.html, out);
    Ok(())
}

fn train(a: TrainArgs, ctx: Ctx) -> Result<()> {
    if let Some(dir) = &a.resume {
        let trainer = Trainer::resume(dir, ctx.out)?;
        ctx.out.say(format_args!("resuming {}", dir.display()));
        let s = trainer.run()?;
        print_summary(&s, dir, ctx.out);
        return if a.no_report { Ok(()) } else { report_of(dir, ctx.out) };
    }
    let mut cfg = config(&a.system, a.cycles.unwrap_or(PAPER_CYCLES), a.seed.unwrap_or(1), ctx.fmu_log);
    cfg.eval_grid = a.eval_grid.unwrap_or_default();
    cfg.postures = a.postures.as_deref().map(absolute);
    cfg.checkpoint_every = a.checkpoint_every;
    cfg.trace = a.trace;
    cfg.ability_start = a.ability_start.unwrap_or(cfg.ability_start);
    cfg.ability_end = a.ability_end.unwrap_or(cfg.ability_end);
    cfg.init_learner = a.init_learner.as_deref().map(absolute);
    cfg.snapshot_every = a.snapshot_every.unwrap_or(0);
    cfg.cup_region = a.places.cup_region.clone();
    cfg.eval_places = a.places.eval_places.clone();
    if let Some(n) = a.seeds {
        // N seeds are a sweep without a grid: one setting, its runs in OUT/seed-<s>/.
        let spec = SweepSpec {
            format: sweep::spec::SPEC_FORMAT,
            seeds: n,
            seed: cfg.seed,
            cycles: cfg.cycles,
            system: cfg.system,
            plant: cfg.plant,
            learner: cfg.learner,
            set: cfg.set,
            report: !a.no_report,
            grid: Vec::new(),
            points: Vec::new(),
            mode: Default::default(),
            eval_grid: cfg.eval_grid,
            backend: sweep::spec::Backend { threads: a.threads.unwrap_or(0), ..Default::default() },
            cup_region: cfg.cup_region,
            eval_places: cfg.eval_places,
        };
        let out = default_out(&a.out, "seeds");
        return match sweep::run(spec, &out, false, ctx.out)? {
            sweep::Outcome::Collected(c) => {
                print_report(&c.markdown, &c.markdown.with_extension("html"), ctx.out);
                Ok(())
            }
            sweep::Outcome::Slurm { .. } => unreachable!("train --seeds runs on this machine"),
        };
    }
    let out = default_out(&a.out, "train");
    ctx.out.say(format_args!("reach train: {} cycles, seed {}, into {}", cfg.cycles, cfg.seed, out.display()));
    let s = Trainer::start(cfg, &out, ctx.out)?.run()?;
    print_summary(&s, &out, ctx.out);
    if a.no_report {
        Ok(())
    } else {
        report_of(&out, ctx.out)
    }
}

fn evaluate(a: EvaluateArgs, ctx: Ctx) -> Result<()> {
    let mut cfg = config(&a.system, PAPER_CYCLES, 1, ctx.fmu_log);
    cfg.eval_grid = a.eval_grid.unwrap_or_default();
    let out = default_out(&a.out, "evaluate");
    let c = evaluate_state(&cfg, &a.state, &out, a.ability, &a.name)?;
    ctx.out.say(format_args!(
        "evaluation '{}' (ability {}): mean time to reach {:.2} s, {} cup hits, {} valid postures; results in {}",
        a.name,
        a.ability,
        c.mean_time_s,
        c.cup_hits,
        c.valid_postures,
        out.display()
    ));
    Ok(())
}

fn simulate_one(a: SimulateArgs, ctx: Ctx) -> Result<()> {
    let mut starts = Vec::new();
    for kv in &a.start {
        let (k, v) = kv.split_once('=').ok_or_else(|| anyhow!("--start {kv}: expected NAME=VALUE"))?;
        starts.push((k.trim().to_owned(), v.trim().to_owned()));
    }
    let r = simulate::simulate(&simulate::SimulateArgs {
        fmu: a.fmu.clone(),
        input: a.input,
        output: a.output.clone(),
        stop_time: a.stop_time,
        step: a.step,
        start_time: a.start_time,
        start_values: starts,
        record: a.record,
        logging_on: ctx.fmu_log,
    })?;
    if let Some(t) = r.ended_at {
        ctx.out.say(format_args!("note: {} ended the simulation at t = {t} s (before the stop time)", a.fmu.display()));
    }
    ctx.out.say(format_args!("wrote {} rows to {}", r.rows, a.output.display()));
    Ok(())
}

fn run_system(a: RunArgs, ctx: Ctx) -> Result<()> {
    let opened = ssp::archive::open(&a.system_file)?;
    let mut structure = opened.structure.clone();
    structure.apply_set(&a.set.set)?;
    let r = cosim::run(cosim::RunArgs {
        structure,
        sources: sources(&a.fmus),
        stop_time: a.stop_time,
        step: a.step,
        output: a.output.clone(),
        jacobi: a.jacobi,
        fmpy_like: a.fmpy_like,
        logging_on: ctx.fmu_log,
    })?;
    drop(opened);
    if let Some((c, t)) = &r.ended {
        ctx.out.say(format_args!(
            "note: component '{c}' ended the simulation in the step from t = {t} s; the rows up to t = {t} s are written"
        ));
    }
    ctx.out.say(format_args!("wrote {} rows to {}", r.rows, a.output.display()));
    Ok(())
}

fn bench_run(a: BenchArgs, ctx: Ctx) -> Result<()> {
    let cycles = a.cycles.unwrap_or(BENCH_CYCLES);
    let mut cfg = config(&a.system, cycles, a.seed.unwrap_or(1), ctx.fmu_log);
    cfg.cup_region = a.cup_region.clone();
    let cores = std::thread::available_parallelism().map(|c| c.get()).unwrap_or(1);
    let scaling = (a.scaling || a.scaling_runs.is_some()).then(|| bench::ScalingOptions {
        seeds: a.scaling_runs.unwrap_or(cores.max(2) as u64),
        threads: bench::default_thread_counts(cores),
    });
    let opts = bench::Options {
        cycles,
        reference: (!a.no_reference)
            .then(|| bench::ReferenceOptions { cycles: a.reference_cycles, python: a.python.clone() }),
        scaling,
        out: ctx.out,
    };
    let r = bench::run(&cfg, &opts)?;
    if let Some(why) = &r.reference_missing {
        if !a.no_reference {
            ctx.out.say(format_args!("reference loop not measured: {why}"));
        }
    }
    if a.json {
        println!("{}", serde_json::to_string(&r)?);
    } else {
        print!("{}", r.table());
    }
    Ok(())
}

fn export_ssp(a: ExportArgs, out: Output) -> Result<()> {
    let system = match &a.system.system {
        Some(p) => p.clone(),
        None => locate::default_system()?,
    };
    let mut ss = ssp::SystemStructure::read(&system)?;
    ss.apply_set(&a.system.set.set)?;
    cosim::export_ssp(&ss, &sources(&a.system.fmus), &a.output)?;
    if let Some(ssv) = &a.ssv {
        cosim::write_ssv(&ss, ssv)?;
    }
    out.say(format_args!("wrote {}", a.output.display()));
    Ok(())
}

fn dynamics(a: DynamicsArgs, out: Output) -> Result<()> {
    out.say(format_args!("measuring the saved learners of {} ...", a.dir.display()));
    let rows = report::dynamics::measure(&a.dir)?;
    report::dynamics::write(&a.dir, &rows)?;
    for r in &rows {
        out.say(format_args!(
            "cycle {:>8}: evaluation at A = {} {:.2} s, {} cup hits, {} timeouts, {} learned detours; value mean {:.3}, max {:.3}; EP_d spread {:.1} / {:.1} deg",
            r.cycle,
            report::dynamics::EVAL_ABILITY,
            r.eval_time_s,
            r.eval_cup_hits,
            r.eval_timeouts,
            r.eval_detours.map(|d| d.to_string()).unwrap_or_else(|| "-".into()),
            r.value_mean,
            r.value_max,
            r.ep_sd_deg[0],
            r.ep_sd_deg[1]
        ));
    }
    out.result(
        format_args!("dynamics: {}", a.dir.join("dynamics.csv").display()),
        a.dir.join("dynamics.csv").display(),
    );
    Ok(())
}

fn report_run(a: ReportArgs, out: Output) -> Result<()> {
    let r = report::write_report(&a.dir)?;
    print_report(&r.markdown, &r.html, out);
    Ok(())
}

/// The sweep of `reach sweep`'s options (or its `--spec` file), backend options applied.
fn sweep_spec(a: &SweepArgs) -> Result<SweepSpec> {
    let mut spec = match &a.spec {
        // paths in a spec file are relative to the file (as an .ssd's are)
        Some(p) => {
            let mut s = SweepSpec::read(p)?;
            let base = p.parent().unwrap_or(Path::new("."));
            for f in [&mut s.system, &mut s.plant, &mut s.learner].into_iter().flatten() {
                if f.is_relative() {
                    *f = base.join(&*f);
                }
            }
            s
        }
        None => SweepSpec {
            format: sweep::spec::SPEC_FORMAT,
            seeds: a.seeds.ok_or_else(|| anyhow!("reach sweep needs --seeds N (or --spec FILE.toml)"))?,
            seed: a.seed.unwrap_or(1),
            cycles: a.cycles.unwrap_or(PAPER_CYCLES),
            system: a.system.system.clone(),
            plant: a.system.fmus.plant.clone(),
            learner: a.system.fmus.learner.clone(),
            set: a.system.set.set.clone(),
            report: a.report,
            grid: a.grid.clone(),
            points: Vec::new(),
            mode: if a.screen { sweep::spec::Mode::Screen } else { sweep::spec::Mode::Train },
            eval_grid: a.eval_grid.unwrap_or_default(),
            backend: Default::default(),
            cup_region: a.places.cup_region.clone(),
            eval_places: a.places.eval_places.clone(),
        },
    };
    let b = &mut spec.backend;
    if let Some(k) = a.backend {
        b.kind = k;
    }
    if let Some(t) = a.threads {
        b.threads = t;
    }
    if let Some(m) = a.max_array {
        b.max_array = m;
    }
    if let Some(c) = a.cpus_per_task {
        b.cpus_per_task = c;
    }
    for (dst, src) in [(&mut b.partition, &a.partition), (&mut b.time, &a.time), (&mut b.mem, &a.mem)] {
        if src.is_some() {
            dst.clone_from(src);
        }
    }
    Ok(spec)
}

fn sweep_run(a: SweepArgs, out: Output) -> Result<()> {
    if let Some(dir) = &a.collect {
        let c = sweep::collect_dir(dir)?;
        print_report(&c.markdown, &c.markdown.with_extension("html"), out);
        return Ok(());
    }
    if let (Some(k), Some(dir)) = (a.task, &a.dir) {
        return sweep::task(dir, k, out);
    }
    if a.dir.is_some() {
        anyhow::bail!("a sweep folder is given with --out DIR (a positional DIR goes with --task K)");
    }
    let spec = sweep_spec(&a)?;
    if a.submit && spec.backend.kind != sweep::spec::BackendKind::Slurm {
        anyhow::bail!("--submit goes with --backend slurm");
    }
    let dir = default_out(&a.out, "sweep");
    match sweep::run(spec, &dir, a.submit, out)? {
        sweep::Outcome::Collected(c) => print_report(&c.markdown, &c.markdown.with_extension("html"), out),
        sweep::Outcome::Slurm { script, job } => match job {
            Some(id) => println!(
                "submitted job {id} ({}); when it is done: reach sweep --collect {}",
                script.display(),
                dir.display()
            ),
            None => println!(
                "wrote {}; submit it with `sbatch {}`, then `reach sweep --collect {}`",
                script.display(),
                script.display(),
                dir.display()
            ),
        },
    }
    Ok(())
}
