//! Everything that determines a run.

use std::path::PathBuf;

use serde::{Deserialize, Serialize};
use ssp::SetArg;

/// The settings of a training run, saved in run.json and in every checkpoint, so that
/// `--resume` continues it with exactly these.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct RunConfig {
    /// Training cycles of [`super::DT`] (the paper: 400,000).
    pub cycles: u64,
    /// Seed of the master RNG (start postures) and the learner's `seed` parameter.
    pub seed: u64,
    /// `None`: the default system (systems/paper/SystemStructure.ssd).
    pub system: Option<PathBuf>,
    /// Replaces the system's `plant` component.
    pub plant: Option<PathBuf>,
    /// Replaces the system's `learner` component.
    pub learner: Option<PathBuf>,
    /// A checkpoint at the first trial end after every this many cycles.
    pub checkpoint_every: u64,
    /// Start postures from this file instead of random draws.
    pub postures: Option<PathBuf>,
    /// Also write trace.csv (one line per training cycle).
    pub trace: bool,
    /// Cycles after which a trial ends without reward (the paper: 600).
    pub timeout_cycles: u32,
    /// The ability A at cycle 0 (the paper: 0.1).
    pub ability_start: f64,
    /// The ability A at the last cycle (the paper: 0.9).
    pub ability_end: f64,
    /// Instantiate FMUs with loggingOn = true.
    pub fmu_logging: bool,
    /// Parameter overrides `COMPONENT.NAME=VALUE` (`--set`), applied after the system's
    /// own parameter bindings, in order.
    #[serde(default, with = "set_args")]
    pub set: Vec<SetArg>,
    /// The 64 evaluation starts: the 8 x 8 grid's cell centres (the default) or its vertices
    /// (`--eval-grid`; absent in older run.json files: centres).
    #[serde(default, skip_serializing_if = "EvalGrid::is_centres")]
    pub eval_grid: EvalGrid,
    /// Start from this saved learner (`learner_state.bin` with its .json, or a checkpoint)
    /// instead of a fresh one (`--init-learner`: continuing a run past its schedule).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub init_learner: Option<PathBuf>,
    /// Save the learner every this many cycles (at the first trial end after each multiple)
    /// into `snapshots/`; 0 (the default) saves none (`--snapshot-every`, for `reach dynamics`).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub snapshot_every: u64,
    /// Where the cup stands in each training trial (`--cup-region`; beyond the paper,
    /// docs/generalization.md). `None` (absent in run.json): the system's one place, the paper's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cup_region: Option<super::region::CupRegion>,
    /// The evaluation over cup places at the end of training (`--eval-places`; `None`: the
    /// region's default set, [`super::region::CupRegion::default_eval`], or none without a
    /// region).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub eval_places: Option<super::region::PlaceSet>,
}

fn is_zero(x: &u64) -> bool {
    *x == 0
}

/// Where the evaluations start (docs/design.md, "The protocol"): the paper's "8 x 8 vertexes
/// of a regular grid overlapped with the joint space" read as the cell centres of an 8 x 8
/// grid over the ranges, min + (k + 1/2)(max - min)/8 (the default: no start on a range's
/// end), or as 8 x 8 vertices from end to end, min + k (max - min)/7.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum EvalGrid {
    #[default]
    Centres,
    Vertices,
}

impl EvalGrid {
    fn is_centres(&self) -> bool {
        *self == EvalGrid::Centres
    }
}

impl RunConfig {
    /// The paper's protocol for `cycles` cycles and a seed, on the default system.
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
            eval_grid: EvalGrid::Centres,
            init_learner: None,
            snapshot_every: 0,
            cup_region: None,
            eval_places: None,
        }
    }

    /// The ability schedule of this run.
    pub fn schedule(&self) -> super::Schedule {
        super::Schedule::new(self.ability_start, self.ability_end, self.cycles)
    }
}

/// `--set` arguments in files (run.json, checkpoints, sweep.toml): each the string the
/// user wrote, parsed when read.
pub mod set_args {
    use serde::de::Error as _;
    use serde::{Deserialize, Deserializer, Serializer};
    use ssp::SetArg;

    pub fn serialize<S: Serializer>(v: &[SetArg], s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(v.iter().map(SetArg::as_str))
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<SetArg>, D::Error> {
        let v: Vec<String> = Vec::deserialize(d)?;
        v.iter().map(|s| SetArg::parse(s).map_err(D::Error::custom)).collect()
    }
}
