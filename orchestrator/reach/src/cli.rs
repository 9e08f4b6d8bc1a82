//! The command line, parsed with clap: each subcommand carries the options it uses, so
//! every `reach <command> --help` is true. Defaults that differ between subcommands
//! (`--cycles`) are applied by the subcommand (the fields are `Option`s).

// The doc comments of this module are `--help` text (clap): `<DIR>`-style placeholders are meant
// literally there, not HTML.
#![allow(rustdoc::invalid_html_tags)]

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand};

/// FMI 2.0 and 3.0 co-simulation master for the reaching experiment (Caligiore et al. 2010):
/// trains the ReachLearner FMU on the ArmPlant FMU (or any FMU with the same
/// variables) through FMI only.
#[derive(Parser, Debug)]
#[command(name = "reach", version, about, long_about = None)]
pub struct Cli {
    /// No progress bar and no messages except errors (and warnings of the log)
    #[arg(long, short, global = true)]
    pub quiet: bool,
    /// More log output (-v: info, -vv: debug); RUST_LOG overrides
    #[arg(long, short, global = true, action = clap::ArgAction::Count)]
    pub verbose: u8,
    /// Instantiate FMUs with loggingOn = true (their debug messages go to the log)
    #[arg(long, global = true)]
    pub fmu_log: bool,
    #[command(subcommand)]
    pub command: Command,
}

impl Cli {
    /// What every command is given: the output sink and the FMUs' logging, chosen once here.
    pub fn ctx(&self) -> crate::output::Ctx {
        crate::output::Ctx { out: crate::output::Output::new(self.quiet), fmu_log: self.fmu_log }
    }
}

#[derive(Subcommand, Debug)]
pub enum Command {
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
    /// Parameter grids x seeds: every combination for every seed, resumable, on every
    /// core (--backend local) or as a Slurm job array (--backend slurm); sweep.csv,
    /// summary.csv (mean and 95% CI per setting), sweep.md with figures
    Sweep(SweepArgs),
    /// The world check without training: the plant's joint space (which postures touch the
    /// cup or the handle), the evaluation starts that are forced or need a curve, and
    /// whether the world is the paper's (docs/calibration.md, C1); world.json, world.png
    World(WorldArgs),
    /// What the learner knows and does over a training run, from the learner states saved
    /// by `reach train --snapshot-every N`: the critic's value and the actor's EP_d over the
    /// arm map and the 64-start evaluation at A = 0.9, per state; dynamics.csv and
    /// dynamics.png in the run folder
    Dynamics(DynamicsArgs),
    /// The interface contract as JSON on stdout: each role's (plant, learner) required
    /// variables and its optional ones, with causality and type (docs/design.md, section 2)
    Contract,
}

#[derive(Args, Debug)]
pub struct WorldArgs {
    #[command(flatten)]
    pub system: SystemArgs,
    /// Grid resolution over the joint space, deg
    #[arg(long, value_name = "DEG", default_value_t = crate::world::RESOLUTION_DEG)]
    pub resolution: f64,
    /// Output folder for world.json and world.png (default: runs/world-<UTC time>)
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Where the 64 evaluations start: the 8 x 8 grid's cell centres or its vertices (from
    /// end to end of the joint ranges)
    #[arg(long, value_enum, value_name = "GRID")]
    pub eval_grid: Option<crate::protocol::EvalGrid>,
}

/// Which FMUs: the system, and replacements for its components.
#[derive(Args, Debug, Clone, Default)]
pub struct FmuArgs {
    /// Replace the system's `plant` component by this FMU
    #[arg(long, value_name = "FILE.fmu")]
    pub plant: Option<PathBuf>,
    /// Replace the system's `learner` component by this FMU
    #[arg(long, value_name = "FILE.fmu")]
    pub learner: Option<PathBuf>,
}

/// The system of a run and its parameters.
#[derive(Args, Debug, Clone, Default)]
pub struct SystemArgs {
    /// SSP system structure (default: systems/paper/SystemStructure.ssd of the repository)
    #[arg(long, value_name = "FILE.ssd")]
    pub system: Option<PathBuf>,
    #[command(flatten)]
    pub fmus: FmuArgs,
    #[command(flatten)]
    pub set: SetArgs,
}

/// Parameter overrides.
#[derive(Args, Debug, Clone, Default)]
pub struct SetArgs {
    /// Override a parameter of the system, e.g. `--set learner.eta=0.05` or
    /// `--set plant.finger_joints=4` (repeatable; after the system's own parameter
    /// bindings; recorded in run.json)
    // Parsed once, here: clap reports a malformed one with the usage.
    #[arg(long = "set", value_name = "COMPONENT.NAME=VALUE", value_parser = ssp::SetArg::parse)]
    pub set: Vec<ssp::SetArg>,
}

#[derive(Args, Debug)]
pub struct TrainArgs {
    #[command(flatten)]
    pub system: SystemArgs,
    /// Training cycles of 0.01 s [default: 400000, the paper's]
    #[arg(long, value_name = "N")]
    pub cycles: Option<u64>,
    /// Seed of the master RNG (start postures) and of the learner's noise (its `seed`
    /// parameter) [default: 1]
    #[arg(long, value_name = "S")]
    pub seed: Option<u64>,
    /// Output folder (default: runs/train-<UTC time>, or runs/seeds-<UTC time> with --seeds)
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Continue the run in DIR from its last checkpoint, with the settings of its
    /// run.json (so it takes none of the run options)
    #[arg(long, value_name = "DIR", conflicts_with_all = ["system", "plant", "learner", "set", "cycles", "seed", "out", "postures", "checkpoint_every", "trace", "seeds", "threads", "eval_grid", "ability_start", "ability_end", "init_learner", "snapshot_every", "cup_region", "eval_places"])]
    pub resume: Option<PathBuf>,
    /// Fixed start postures instead of random ones: CSV with start_shoulder,start_elbow
    /// (or shoulder,elbow) in degrees, used in order; training stops when they run out
    #[arg(long, value_name = "FILE")]
    pub postures: Option<PathBuf>,
    /// Write a checkpoint at the first trial end after every N cycles
    #[arg(long, value_name = "N", default_value_t = 20_000)]
    pub checkpoint_every: u64,
    /// Also write trace.csv: one line per training cycle (ability, reward, contacts, EPs)
    #[arg(long)]
    pub trace: bool,
    /// Run N seeds (--seed, --seed + 1, ...) in parallel, one per core, each into
    /// OUT/seed-<s>/: a sweep without a grid (`reach sweep --seeds N`), its sweep.csv,
    /// summary.csv and sweep.md with the mean and 95% confidence interval of each measure;
    /// the same command again resumes it
    #[arg(long, value_name = "N", conflicts_with_all = ["postures", "trace", "checkpoint_every", "ability_start", "ability_end", "init_learner"])]
    pub seeds: Option<u64>,
    /// With --seeds: at most this many seeds at a time [default: one per core]
    #[arg(long, value_name = "N", requires = "seeds")]
    pub threads: Option<usize>,
    /// Skip the figures and the report
    #[arg(long)]
    pub no_report: bool,
    /// Where the 64 evaluations start: the 8 x 8 grid's cell centres or its vertices (from
    /// end to end of the joint ranges)
    #[arg(long, value_enum, value_name = "GRID")]
    pub eval_grid: Option<crate::protocol::EvalGrid>,
    /// The ability A at cycle 0 [default: 0.1, the paper's]
    #[arg(long, value_name = "A")]
    pub ability_start: Option<f64>,
    /// The ability A at the last cycle (A rises linearly in between) [default: 0.9]
    #[arg(long, value_name = "A")]
    pub ability_end: Option<f64>,
    /// Start from this saved learner instead of a fresh one: a run's learner_state.bin
    /// (with its .json) or checkpoint.bin (continuing training past the schedule; the
    /// "before" evaluation then evaluates it)
    #[arg(long, value_name = "FILE")]
    pub init_learner: Option<PathBuf>,
    /// Also save the learner every N cycles into snapshots/ (for `reach dynamics`)
    #[arg(long, value_name = "N", conflicts_with = "seeds")]
    pub snapshot_every: Option<u64>,
    #[command(flatten)]
    pub places: PlacesArgs,
}

/// Beyond the paper: the cup's place per training trial and the evaluation over places
/// (docs/generalization.md).
#[derive(Args, Debug, Clone, Default)]
pub struct PlacesArgs {
    /// Draw the cup's place of every training trial from this region of the table (m, world
    /// frame; the handle stays at the system's angle): disc:X,Y,R, rect:X0,Y0,X1,Y1 or
    /// places:X,Y;X,Y;... (its probe places are world-checked first); the paper's evaluations
    /// stay at the system's place, and the evaluation over places (places.json) is added
    #[arg(long, value_name = "REGION", value_parser = crate::protocol::places::CupRegion::parse)]
    pub cup_region: Option<crate::protocol::places::CupRegion>,
    /// The evaluation over cup places at the end of training: grid:X0,Y0,X1,Y1,NX,NY or
    /// places:X,Y;... [default with --cup-region: a 5 x 5 grid over the region's bounding
    /// box widened by half its size on each side]; without --cup-region it evaluates a
    /// one-place run at other places
    #[arg(long, value_name = "PLACES", value_parser = crate::protocol::places::PlaceSet::parse)]
    pub eval_places: Option<crate::protocol::places::PlaceSet>,
}

#[derive(Args, Debug)]
pub struct EvaluateArgs {
    #[command(flatten)]
    pub system: SystemArgs,
    /// Learner state: learner_state.bin of a run (with learner_state.json beside it), or
    /// its checkpoint.bin
    #[arg(long, value_name = "FILE")]
    pub state: PathBuf,
    /// Ability during the evaluation
    #[arg(long, default_value_t = 0.9)]
    pub ability: f64,
    /// Condition name in eval.json
    #[arg(long, default_value = "trained")]
    pub name: String,
    /// Where the 64 evaluations start: the 8 x 8 grid's cell centres or its vertices (from
    /// end to end of the joint ranges)
    #[arg(long, value_enum, value_name = "GRID")]
    pub eval_grid: Option<crate::protocol::EvalGrid>,
    /// Output folder (default: runs/evaluate-<UTC time>)
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
}

#[derive(Args, Debug)]
pub struct SimulateArgs {
    /// The FMU
    pub fmu: PathBuf,
    /// Input CSV: time first, then columns named like the FMU's inputs
    #[arg(long, value_name = "IN.csv")]
    pub input: Option<PathBuf>,
    /// Output CSV: time first, then the FMU's outputs (or --record)
    #[arg(long, value_name = "OUT.csv")]
    pub output: PathBuf,
    /// Stop time, s
    #[arg(long, value_name = "T")]
    pub stop_time: f64,
    /// Communication step (fmpy's output interval), s
    #[arg(long, default_value_t = 0.01)]
    pub step: f64,
    /// Start time (default: the FMU's default experiment, else 0)
    #[arg(long)]
    pub start_time: Option<f64>,
    /// Start value NAME=VALUE (repeatable)
    #[arg(long = "start", value_name = "NAME=VALUE")]
    pub start: Vec<String>,
    /// Record these variables instead of all outputs (repeatable)
    #[arg(long, value_name = "NAME")]
    pub record: Vec<String>,
}

#[derive(Args, Debug)]
pub struct RunArgs {
    /// SYSTEM.ssd or SYSTEM.ssp
    pub system_file: PathBuf,
    #[command(flatten)]
    pub fmus: FmuArgs,
    #[command(flatten)]
    pub set: SetArgs,
    /// Stop time, s
    #[arg(long, value_name = "T")]
    pub stop_time: f64,
    /// Output CSV: time, then every declared connector as component.connector
    #[arg(long, value_name = "OUT.csv")]
    pub output: PathBuf,
    /// Communication step, s
    #[arg(long, default_value_t = 0.01)]
    pub step: f64,
    /// Jacobi instead of Gauss-Seidel (all inputs from the previous step, like fmpy's SSP runner)
    #[arg(long)]
    pub jacobi: bool,
    /// Compute what fmpy's SSP runner computes: Jacobi, every connector starting at 0,
    /// input connectors showing their source's value, rows labelled with the time
    /// before the step, no row for the start time
    #[arg(long)]
    pub fmpy_like: bool,
}

#[derive(Args, Debug)]
pub struct BenchArgs {
    #[command(flatten)]
    pub system: SystemArgs,
    /// Cycles of the closed loop (and per seed with --scaling) [default: 20000]
    #[arg(long, value_name = "N")]
    pub cycles: Option<u64>,
    /// Seed of the closed loop's start postures and the learner's noise [default: 1]
    #[arg(long, value_name = "S")]
    pub seed: Option<u64>,
    /// One JSON object instead of the table
    #[arg(long)]
    pub json: bool,
    /// Skip the NumPy+fmpy reference loop (benches/reference/numpy_loop.py)
    #[arg(long)]
    pub no_reference: bool,
    /// Cycles of the reference loop (it takes a few milliseconds per cycle)
    #[arg(long, value_name = "N", default_value_t = 2_000)]
    pub reference_cycles: u64,
    /// Python for the reference loop, with fmpy and NumPy (default: $REACH_PYTHON, else
    /// the repository's .venv/bin/python, else python3)
    #[arg(long, value_name = "PYTHON")]
    pub python: Option<PathBuf>,
    /// Also measure multi-seed scaling: --scaling-runs seeds of --cycles cycles each (the closed
    /// training loop with its own FMU instances per seed, no evaluations), with 1 thread
    /// and then with every core
    #[arg(long)]
    pub scaling: bool,
    /// Runs (seeds) per thread count for --scaling (implies it) [default: one per core, at
    /// least 2]; `--seeds` is an old name
    #[arg(long, value_name = "N", alias = "seeds")]
    pub scaling_runs: Option<u64>,
    /// The closed loop with the cup's place of every trial drawn from this region (as
    /// `reach train --cup-region`), and the cost of a plant reset at a new place
    #[arg(long, value_name = "REGION", value_parser = crate::protocol::places::CupRegion::parse)]
    pub cup_region: Option<crate::protocol::places::CupRegion>,
}

#[derive(Args, Debug)]
pub struct ExportArgs {
    /// The .ssp to write
    pub output: PathBuf,
    /// The system to export, its FMUs and parameter overrides (--set values are written
    /// into the .ssv)
    #[command(flatten)]
    pub system: SystemArgs,
    /// Also write the flat parameter set as this .ssv
    #[arg(long, value_name = "FILE.ssv")]
    pub ssv: Option<PathBuf>,
}

#[derive(Args, Debug)]
pub struct DynamicsArgs {
    /// The run folder (of `reach train --snapshot-every N`)
    #[arg(value_name = "DIR")]
    pub dir: PathBuf,
}

#[derive(Args, Debug)]
pub struct ReportArgs {
    /// The run folder (written by `reach train`)
    pub dir: PathBuf,
}

#[derive(Args, Debug)]
#[command(group(clap::ArgGroup::new("mode").args(["task", "collect"]).multiple(false)))]
pub struct SweepArgs {
    /// A grid axis: the parameter and its values (repeatable; the sweep is the cartesian
    /// product of the axes, the first slowest)
    #[arg(long = "grid", value_name = "COMPONENT.NAME=V1,V2,...", value_parser = crate::sweep::spec::parse_grid_arg)]
    pub grid: Vec<crate::sweep::spec::Axis>,
    #[command(flatten)]
    pub system: SystemArgs,
    /// Seeds per setting: --seed .. --seed + N - 1 (as `reach train --seeds`)
    #[arg(long, value_name = "N")]
    pub seeds: Option<u64>,
    /// The first seed [default: 1]
    #[arg(long, value_name = "S")]
    pub seed: Option<u64>,
    /// Training cycles per run [default: 400000]
    #[arg(long, value_name = "N")]
    pub cycles: Option<u64>,
    /// The sweep as a TOML file (grid, set, seeds, seed, cycles, report, backend; see
    /// docs/design.md); backend options given here override the file's
    #[arg(long, value_name = "FILE.toml", conflicts_with_all = ["grid", "system", "plant", "learner", "set", "seeds", "seed", "cycles", "report", "eval_grid", "cup_region", "eval_places"])]
    pub spec: Option<PathBuf>,
    /// The sweep folder: DIR/sweep.toml, DIR/runs/<setting>/seed-<s>/, the tables
    /// (default: runs/sweep-<UTC time>); the same command again resumes it
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Also draw each run's figures and report
    #[arg(long)]
    pub report: bool,
    /// Screen instead of training: per setting and seed the world check, the untrained
    /// evaluation and Fig. 7, in a few seconds, no training (docs/calibration.md v3.2;
    /// `mode = "screen"` in a spec file); the folder gains ranking.csv
    #[arg(long, conflicts_with = "spec")]
    pub screen: bool,
    /// Where the 64 evaluations start: the 8 x 8 grid's cell centres or its vertices (from
    /// end to end of the joint ranges)
    #[arg(long, value_enum, value_name = "GRID")]
    pub eval_grid: Option<crate::protocol::EvalGrid>,
    #[command(flatten)]
    pub places: PlacesArgs,
    /// Where the runs execute
    #[arg(long, value_enum)]
    pub backend: Option<crate::sweep::spec::BackendKind>,
    /// Local: runs at a time [default: one per core]
    #[arg(long, value_name = "N")]
    pub threads: Option<usize>,
    /// Slurm: at most this many array tasks (runs are chunked to fit) [default: 1000]
    #[arg(long, value_name = "N")]
    pub max_array: Option<usize>,
    /// Slurm: CPUs per task; a task runs that many of its runs at a time [default: 1]
    #[arg(long, value_name = "N")]
    pub cpus_per_task: Option<usize>,
    /// Slurm: the partition (sbatch --partition)
    #[arg(long)]
    pub partition: Option<String>,
    /// Slurm: the time limit per task (sbatch --time, e.g. 02:00:00)
    #[arg(long)]
    pub time: Option<String>,
    /// Slurm: memory per node (sbatch --mem, e.g. 1G)
    #[arg(long)]
    pub mem: Option<String>,
    /// Slurm: submit the job array with sbatch and print the job id
    #[arg(long)]
    pub submit: bool,
    /// Run array task K of the sweep in DIR (what the Slurm script calls)
    #[arg(long, value_name = "K", requires = "dir")]
    pub task: Option<usize>,
    /// Write the tables and report of the sweep in DIR from its run folders (runs done
    /// elsewhere); lists the runs that failed or are missing
    #[arg(long, value_name = "DIR")]
    pub collect: Option<PathBuf>,
    /// The sweep folder of --task
    #[arg(value_name = "DIR")]
    pub dir: Option<PathBuf>,
}
