//! The `reach` command line.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{anyhow, bail, Result};
use clap::{Args, Parser, Subcommand};

use reach::train::{self, RunConfig, Trainer};
use reach::{bench, cosim, locate, logcap, report, simulate, sweep};

/// FMI 2.0 co-simulation master for the reaching experiment (Caligiore et al.):
/// trains the ReachLearner FMU on the ArmPlant FMU (or any FMU with the same
/// variables) through FMI only.
#[derive(Parser, Debug)]
#[command(name = "reach", version, about, long_about = None)]
struct Cli {
    #[command(flatten)]
    common: Common,
    #[command(subcommand)]
    command: Command,
}

/// Options every run understands.
#[derive(Args, Debug, Clone)]
struct Common {
    /// Training cycles of 0.01 s (the paper: 400,000; `reach bench` runs 20,000 unless
    /// --cycles is given)
    #[arg(long, global = true, default_value_t = 400_000)]
    cycles: u64,
    /// Seed of the master RNG (start postures) and of the learner's noise (its `seed` parameter)
    #[arg(long, global = true, default_value_t = 1)]
    seed: u64,
    /// Output folder (default: runs/<command>-<UTC time>)
    #[arg(long, global = true, value_name = "DIR")]
    out: Option<PathBuf>,
    /// SSP system structure (default: systems/paper/SystemStructure.ssd of the repository)
    #[arg(long, global = true, value_name = "FILE.ssd")]
    system: Option<PathBuf>,
    /// Replace the system's `plant` component by this FMU
    #[arg(long, global = true, value_name = "FILE.fmu")]
    plant: Option<PathBuf>,
    /// Replace the system's `learner` component by this FMU
    #[arg(long, global = true, value_name = "FILE.fmu")]
    learner: Option<PathBuf>,
    /// No progress bar and no messages except errors
    #[arg(long, short, global = true)]
    quiet: bool,
    /// More log output (-v: info, -vv: debug); RUST_LOG overrides
    #[arg(long, short, global = true, action = clap::ArgAction::Count)]
    verbose: u8,
    /// Instantiate FMUs with loggingOn = true (their debug messages go to the log)
    #[arg(long, global = true)]
    fmu_log: bool,
    /// Override a parameter of the system, e.g. `--set learner.eta=0.05` or
    /// `--set plant.finger_joints=4` (repeatable; after the system's own parameter
    /// bindings; recorded in run.json, so `--resume` keeps it)
    #[arg(long = "set", global = true, value_name = "COMPONENT.NAME=VALUE", value_parser = parse_set_arg)]
    set: Vec<String>,
}

/// Checks a `--set` argument's shape at parse time (clap reports the error with usage).
fn parse_set_arg(s: &str) -> Result<String, String> {
    reach::ssp::parse_set(s).map(|_| s.to_owned())
}

#[derive(Subcommand, Debug)]
enum Command {
    /// The paper's experiment: evaluation before learning, training with ability
    /// 0.1 -> 0.9, evaluation after the third contact and after training
    Train(TrainArgs),
    /// The 64-trial evaluation of a saved learner state (learner_state.bin or checkpoint.bin)
    Evaluate(EvaluateArgs),
    /// Simulate one FMU from an input CSV to an output CSV (like `fmpy simulate`)
    Simulate(SimulateArgs),
    /// Plain co-simulation of an .ssd or .ssp (no trials) to a CSV
    Run(RunArgs),
    /// Measure the cost per master cycle, plant step and learner step (fast and dense),
    /// peak memory, the speedup over the NumPy+fmpy reference loop and (--scaling) the
    /// multi-seed scaling
    Bench(BenchArgs),
    /// Write the system (FMUs, .ssd, .ssv with every parameter) as an .ssp archive
    ExportSsp(ExportArgs),
    /// Regenerate the figures (PNG, SVG, CSV) and report.md/report.html of a train run
    Report(ReportArgs),
}

#[derive(Args, Debug)]
struct ReportArgs {
    /// The run folder (written by `reach train`)
    dir: PathBuf,
}

#[derive(Args, Debug)]
struct TrainArgs {
    /// Continue the run in DIR from its last checkpoint (its settings are reused)
    #[arg(long, value_name = "DIR")]
    resume: Option<PathBuf>,
    /// Fixed start postures instead of random ones: CSV with start_shoulder,start_elbow
    /// (or shoulder,elbow) in degrees, used in order; training stops when they run out
    #[arg(long, value_name = "FILE")]
    postures: Option<PathBuf>,
    /// Write a checkpoint at the first trial end after every N cycles
    #[arg(long, value_name = "N", default_value_t = 20_000)]
    checkpoint_every: u64,
    /// Also write trace.csv: one line per training cycle (ability, reward, contacts, EPs)
    #[arg(long)]
    trace: bool,
    /// Run N seeds (--seed, --seed + 1, ...) in parallel, one per core, each into
    /// OUT/seed-<s>/, and report the mean and 95% confidence interval per condition
    #[arg(long, value_name = "N")]
    seeds: Option<u64>,
    /// With --seeds: at most this many seeds at a time (default: one per core)
    #[arg(long, value_name = "N", default_value_t = 0)]
    threads: usize,
    /// Skip the figures and the report
    #[arg(long)]
    no_report: bool,
}

#[derive(Args, Debug)]
struct EvaluateArgs {
    /// Learner state: learner_state.bin of a run, or its checkpoint.bin
    #[arg(long, value_name = "FILE")]
    state: PathBuf,
    /// Ability during the evaluation
    #[arg(long, default_value_t = 0.9)]
    ability: f64,
    /// Condition name in eval.json
    #[arg(long, default_value = "trained")]
    name: String,
}

#[derive(Args, Debug)]
struct SimulateArgs {
    /// The FMU
    fmu: PathBuf,
    /// Input CSV: time first, then columns named like the FMU's inputs
    #[arg(long, value_name = "IN.csv")]
    input: Option<PathBuf>,
    /// Output CSV: time first, then the FMU's outputs (or --record)
    #[arg(long, value_name = "OUT.csv")]
    output: PathBuf,
    /// Stop time, s
    #[arg(long, value_name = "T")]
    stop_time: f64,
    /// Communication step (fmpy's output interval), s
    #[arg(long, default_value_t = 0.01)]
    step: f64,
    /// Start time (default: the FMU's default experiment, else 0)
    #[arg(long)]
    start_time: Option<f64>,
    /// Start value name=value (repeatable)
    #[arg(long = "start", value_name = "NAME=VALUE")]
    start: Vec<String>,
    /// Record these variables instead of all outputs (repeatable)
    #[arg(long, value_name = "NAME")]
    record: Vec<String>,
}

#[derive(Args, Debug)]
struct RunArgs {
    /// SYSTEM.ssd or SYSTEM.ssp
    system_file: PathBuf,
    /// Stop time, s
    #[arg(long, value_name = "T")]
    stop_time: f64,
    /// Output CSV: time, then every declared connector as component.connector
    #[arg(long, value_name = "OUT.csv")]
    output: PathBuf,
    /// Communication step, s
    #[arg(long, default_value_t = 0.01)]
    step: f64,
    /// Jacobi instead of Gauss-Seidel (all inputs from the previous step, like fmpy's SSP runner)
    #[arg(long)]
    jacobi: bool,
    /// Compute what fmpy's SSP runner computes: Jacobi, every connector starting at 0,
    /// input connectors showing their source's value, rows labelled with the time
    /// before the step, no row for the start time
    #[arg(long)]
    fmpy_like: bool,
}

#[derive(Args, Debug)]
struct BenchArgs {
    /// One JSON object instead of the table
    #[arg(long)]
    json: bool,
    /// Skip the NumPy+fmpy reference loop (benches/reference/numpy_loop.py)
    #[arg(long)]
    no_reference: bool,
    /// Cycles of the reference loop (it takes a few milliseconds per cycle)
    #[arg(long, value_name = "N", default_value_t = 2_000)]
    reference_cycles: u64,
    /// Python for the reference loop, with fmpy and NumPy (default: $REACH_PYTHON, else
    /// the repository's .venv/bin/python, else python3)
    #[arg(long, value_name = "PYTHON")]
    python: Option<PathBuf>,
    /// Also measure multi-seed scaling: --seeds seeds of --cycles cycles each (the closed
    /// training loop with its own FMU instances per seed, no evaluations), with 1 thread
    /// and then with every core
    #[arg(long)]
    scaling: bool,
    /// Seeds per thread count for --scaling (implies it; default: one per core, at least 2)
    #[arg(long, value_name = "N")]
    seeds: Option<u64>,
}

#[derive(Args, Debug)]
struct ExportArgs {
    /// The .ssp to write
    output: PathBuf,
    /// Also write the flat parameter set as this .ssv
    #[arg(long, value_name = "FILE.ssv")]
    ssv: Option<PathBuf>,
}

fn utc_stamp() -> String {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_secs())
        .unwrap_or(0) as i64;
    let days = secs.div_euclid(86_400);
    let rem = secs.rem_euclid(86_400);
    // civil from days (H. Hinnant)
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let y = yoe + era * 400;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = if m <= 2 { y + 1 } else { y };
    format!(
        "{y:04}{m:02}{d:02}-{:02}{:02}{:02}",
        rem / 3600,
        (rem / 60) % 60,
        rem % 60
    )
}

fn absolute(p: &Path) -> PathBuf {
    std::path::absolute(p).unwrap_or_else(|_| p.to_owned())
}

fn config(c: &Common) -> RunConfig {
    let mut cfg = RunConfig::paper(c.cycles, c.seed);
    cfg.system = c.system.as_deref().map(absolute);
    cfg.plant = c.plant.as_deref().map(absolute);
    cfg.learner = c.learner.as_deref().map(absolute);
    cfg.fmu_logging = c.fmu_log;
    cfg.set = c.set.clone();
    cfg
}

fn overrides(c: &Common) -> BTreeMap<String, PathBuf> {
    let mut m = BTreeMap::new();
    if let Some(p) = &c.plant {
        m.insert("plant".to_owned(), p.clone());
    }
    if let Some(p) = &c.learner {
        m.insert("learner".to_owned(), p.clone());
    }
    m
}

fn print_summary(s: &train::Summary, out: &Path) {
    eprintln!(
        "trained {} cycles in {} trials ({} contacts, {} invalid start postures redrawn) in {:.1} s ({:.1} s of it evaluating): {:.0} training cycles/s",
        s.cycles, s.trials, s.contacts, s.invalid_draws, s.elapsed_s, s.evaluation_s, s.cycles_per_s
    );
    for e in &s.evaluations {
        eprintln!(
            "  {:<17} ability {:.3} at cycle {:>7}: mean time to reach {:.2} s, {} of {} valid postures hit the cup",
            e.condition, e.ability, e.at_cycle, e.mean_time_s, e.cup_hits, e.valid_postures
        );
    }
    if s.reward_without_handle_contact > 0 {
        eprintln!(
            "  warning: {} steps had reward != handle_contact",
            s.reward_without_handle_contact
        );
    }
    eprintln!("results in {}", out.display());
}

fn print_report(md: &Path, html: &Path, quiet: bool) {
    if !quiet {
        eprintln!("report: {} (and {})", md.display(), html.display());
    } else {
        // The one line a quiet run prints: where the report is.
        println!("{}", md.display());
    }
}

fn run(cli: Cli) -> Result<()> {
    let c = &cli.common;
    // `--set` is global for clap; refuse it where it would be ignored.
    let no_set = match &cli.command {
        Command::Simulate(_) => Some("simulate (one FMU: use --start NAME=VALUE)"),
        Command::Report(_) => Some("report (it redraws a run with the run's own settings)"),
        Command::ExportSsp(_) => Some("export-ssp (pass the parameters with --ssv FILE)"),
        _ => None,
    };
    if let (Some(cmd), false) = (no_set, c.set.is_empty()) {
        bail!("--set does not apply to {cmd}; it applies to train, evaluate, bench and run");
    }
    match cli.command {
        Command::Train(t) => {
            if let Some(dir) = &t.resume {
                if c.out.is_some() || t.postures.is_some() || !c.set.is_empty() {
                    bail!(
                        "--resume continues a run with its own settings (its run.json): drop --out, --postures and --set"
                    );
                }
                let trainer = Trainer::resume(dir, c.quiet)?;
                if !c.quiet {
                    eprintln!("resuming {}", dir.display());
                }
                let s = trainer.run()?;
                if !c.quiet {
                    print_summary(&s, dir);
                }
                if !t.no_report {
                    let cfg = report::run_config(dir)?;
                    let r = report::write_report(&cfg, dir)?;
                    print_report(&r.markdown, &r.html, c.quiet);
                }
                return Ok(());
            }
            let mut cfg = config(c);
            cfg.postures = t.postures.as_deref().map(absolute);
            cfg.checkpoint_every = t.checkpoint_every;
            cfg.trace = t.trace;
            if let Some(n) = t.seeds {
                let out = c
                    .out
                    .clone()
                    .unwrap_or_else(|| PathBuf::from(format!("runs/sweep-{}", utc_stamp())));
                let r = sweep::run(&cfg, n, &out, t.threads, c.quiet)?;
                print_report(&r.markdown, &r.html, c.quiet);
                return Ok(());
            }
            let out = c
                .out
                .clone()
                .unwrap_or_else(|| PathBuf::from(format!("runs/train-{}", utc_stamp())));
            if !c.quiet {
                eprintln!(
                    "reach train: {} cycles, seed {}, into {}",
                    cfg.cycles,
                    cfg.seed,
                    out.display()
                );
            }
            let trainer = Trainer::start(cfg.clone(), &out, c.quiet)?;
            let s = trainer.run()?;
            if !c.quiet {
                print_summary(&s, &out);
            }
            if !t.no_report {
                if !c.quiet {
                    eprintln!("drawing the figures (and the Fig. 7/8 co-simulations) ...");
                }
                let r = report::write_report(&cfg, &out)?;
                print_report(&r.markdown, &r.html, c.quiet);
            }
        }
        Command::Evaluate(e) => {
            let cfg = config(c);
            let out = c
                .out
                .clone()
                .unwrap_or_else(|| PathBuf::from(format!("runs/evaluate-{}", utc_stamp())));
            let cond = train::evaluate_state(&cfg, &e.state, &out, e.ability, &e.name)?;
            if !c.quiet {
                eprintln!(
                    "evaluation '{}' (ability {}): mean time to reach {:.2} s, {} cup hits, {} valid postures; results in {}",
                    e.name,
                    e.ability,
                    cond.mean_time_s,
                    cond.cup_hits,
                    cond.valid_postures,
                    out.display()
                );
            }
        }
        Command::Simulate(s) => {
            let mut starts = Vec::new();
            for kv in &s.start {
                let (k, v) = kv
                    .split_once('=')
                    .ok_or_else(|| anyhow!("--start {kv}: expected NAME=VALUE"))?;
                starts.push((k.trim().to_owned(), v.trim().to_owned()));
            }
            let rows = simulate::simulate(&simulate::SimulateArgs {
                fmu: s.fmu,
                input: s.input,
                output: s.output.clone(),
                stop_time: s.stop_time,
                step: s.step,
                start_time: s.start_time,
                start_values: starts,
                record: s.record,
                logging_on: c.fmu_log,
            })?;
            if !c.quiet {
                eprintln!("wrote {} rows to {}", rows, s.output.display());
            }
        }
        Command::Run(r) => {
            let rows = cosim::run(&cosim::RunArgs {
                system: r.system_file,
                stop_time: r.stop_time,
                step: r.step,
                output: r.output.clone(),
                jacobi: r.jacobi,
                fmpy_like: r.fmpy_like,
                overrides: overrides(c),
                set: c.set.clone(),
                logging_on: c.fmu_log,
            })?;
            if !c.quiet {
                eprintln!("wrote {} rows to {}", rows, r.output.display());
            }
        }
        Command::Bench(b) => {
            let mut cfg = config(c);
            // A benchmark needs no 400,000 cycles unless asked for.
            let n = if std::env::args().any(|a| a == "--cycles" || a.starts_with("--cycles=")) {
                c.cycles
            } else {
                20_000
            };
            cfg.cycles = n;
            let cores = std::thread::available_parallelism()
                .map(|c| c.get())
                .unwrap_or(1);
            let scaling = (b.scaling || b.seeds.is_some()).then(|| bench::ScalingOptions {
                seeds: b.seeds.unwrap_or(cores.max(2) as u64),
                threads: bench::default_thread_counts(cores),
            });
            let opts = bench::Options {
                cycles: n,
                reference: (!b.no_reference).then(|| bench::ReferenceOptions {
                    cycles: b.reference_cycles,
                    python: b.python.clone(),
                }),
                scaling,
                verbose: !c.quiet,
            };
            let r = bench::run(&cfg, &opts)?;
            if let Some(why) = &r.reference_missing {
                if !c.quiet && !b.no_reference {
                    eprintln!("reference loop not measured: {why}");
                }
            }
            if b.json {
                println!("{}", serde_json::to_string(&r)?);
            } else {
                print!("{}", r.table());
            }
        }
        Command::Report(r) => {
            let cfg = report::run_config(&r.dir)?;
            let out = report::write_report(&cfg, &r.dir)?;
            print_report(&out.markdown, &out.html, c.quiet);
        }
        Command::ExportSsp(e) => {
            let system = match &c.system {
                Some(p) => p.clone(),
                None => locate::default_system()?,
            };
            cosim::export_ssp(&system, &overrides(c), &e.output)?;
            if let Some(ssv) = &e.ssv {
                cosim::write_ssv(&system, ssv)?;
            }
            if !c.quiet {
                eprintln!("wrote {}", e.output.display());
            }
        }
    }
    Ok(())
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    logcap::init(cli.common.verbose);
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
