//! The paper's protocol over a plant FMU and a learner FMU, driven through FMI only.
//!
//! | module | concept |
//! | --- | --- |
//! | [`config`] | [`RunConfig`]: everything that determines a run |
//! | [`contract`] | what the protocol and the report need of each FMU |
//! | [`rig`] | [`Rig`]: the two FMUs wired, the plant started at a posture, the learner's state |
//! | [`trial`] | the one trial loop; training, evaluation, the report's co-simulations and the bench differ only in the [`TrialSpec`] and the [`trial::TrialObserver`] (timing, trace rows, recording) handed to it |
//! | [`schedule`] | the ability schedule A(c) |
//! | [`postures`] | start postures: random draws with the invalid-posture guard, a postures file, the grids of cell centres |
//! | [`evaluation`] | the 64-posture evaluation (and any list of postures) with learning off |
//! | [`probes`] | the co-simulation probes the report, world check, screen and sweep share: the cup's geometry, a saved learner loaded, the Fig. 7 and Fig. 8 trials |
//! | [`checkpoint`] | the checkpoint file format and its crash-safe writing |
//! | [`region`] | beyond the paper: cup regions and place sets (their spellings) and the training trials' place draws |
//! | [`places`] | beyond the paper: the region checked by the world check, the evaluation over places (`places.json`) |
//! | [`trainer`] | a training run: evaluations, trials, run files, checkpoints, resume |

pub mod checkpoint;
pub mod config;
pub mod contract;
pub mod evaluation;
pub mod places;
pub mod postures;
pub mod probes;
pub mod region;
pub mod rig;
pub mod schedule;
pub mod trainer;
pub mod trial;

pub use config::{EvalGrid, RunConfig};
pub use postures::Ranges;
pub use rig::Rig;
pub use schedule::Schedule;
pub use trainer::Trainer;
pub use trial::{Drive, TrialOut, TrialSpec};

/// The paper's training cycles.
pub const PAPER_CYCLES: u64 = 400_000;
/// Master step, s (the paper's 0.01 s).
pub const DT: f64 = 0.01;
/// The evaluation grid is GRID x GRID cell centres of the joint ranges (the paper's 8 x 8).
pub const GRID: usize = 8;
