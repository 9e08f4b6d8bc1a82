//! Helpers of the `reach` integration tests: the `reach` binary and its `train` runs;
//! the FMUs and the rest come from `reach-testkit`.
#![allow(dead_code)]

use std::path::Path;
use std::process::{Command, Output};

pub use reach_testkit::*;

pub fn reach() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_reach"));
    c.current_dir(repo_root());
    c.env_remove("RUST_LOG");
    c
}

/// `systems/paper-stated/SystemStructure.ssd`: only the paper's stated values, every open
/// choice at the FMUs' start values (the default system binds calibrated ones).
pub fn stated_system() -> std::path::PathBuf {
    repo_root().join("systems/paper-stated/SystemStructure.ssd")
}

/// The arguments of `reach train --quiet` on the built FMUs into `out`, then `extra`.
pub fn train_args(out: &Path, extra: &[&str]) -> Vec<String> {
    let plant = fmu("ArmPlant");
    let learner = fmu("ReachLearner");
    let mut args: Vec<String> = ["train", "--quiet", "--plant"].map(String::from).to_vec();
    args.push(plant.display().to_string());
    args.push("--learner".into());
    args.push(learner.display().to_string());
    args.push("--out".into());
    args.push(out.display().to_string());
    args.extend(extra.iter().map(|s| s.to_string()));
    args
}

/// Run `reach train` (see [`train_args`]); fails the test with reach's stderr unless it
/// succeeds.
pub fn train_ok(out: &Path, extra: &[&str]) -> Output {
    let o = reach().args(train_args(out, extra)).output().expect("cannot run reach");
    assert!(o.status.success(), "reach train failed:\n{}", stderr(&o));
    o
}

/// Run reach with args; returns (status ok, stderr).
pub fn run(args: &[&str]) -> Output {
    reach().args(args).output().expect("cannot run reach")
}
