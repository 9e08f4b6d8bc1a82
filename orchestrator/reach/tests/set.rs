//! `--set COMPONENT.NAME=VALUE`: parameter overrides on the command line, through the
//! built FMUs (target/fmu, see tests/common).

mod common;

use common::*;

/// The first data row of a `reach run` output CSV, as (header, values).
fn first_row(csv: &std::path::Path) -> (Vec<String>, Vec<f64>) {
    let text = std::fs::read_to_string(csv).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(|s| s.trim_matches('"').to_owned()).collect();
    let values = lines.next().unwrap().split(',').map(|s| s.parse().unwrap()).collect();
    (header, values)
}

fn shoulder_at_start(extra: &[&str]) -> f64 {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("o.csv");
    let system = repo_root().join("systems/paper/SystemStructure.ssd");
    let mut args =
        vec!["run", system.to_str().unwrap(), "--stop-time", "0.05", "--output", out.to_str().unwrap(), "--plant"];
    let plant = fmu("ArmPlant");
    let learner = fmu("ReachLearner");
    args.push(plant.to_str().unwrap());
    args.push("--learner");
    args.push(learner.to_str().unwrap());
    args.extend_from_slice(extra);
    let o = run(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    let (h, v) = first_row(&out);
    let i = h.iter().position(|n| n == "plant.shoulder").expect("plant.shoulder column");
    v[i]
}

#[test]
fn set_overrides_a_plant_parameter_in_reach_run() {
    let default = shoulder_at_start(&[]);
    // The plant starts at shoulder_start: 0.5 rad given, f32 physics.
    let set = shoulder_at_start(&["--set", "plant.shoulder_start=0.5"]);
    assert!((set - 0.5).abs() < 1e-6, "{set}");
    assert!((default - 0.5).abs() > 0.1, "the default start {default} should differ");
    // Two overrides of one parameter: the last wins.
    let last = shoulder_at_start(&["--set", "plant.shoulder_start=0.5", "--set", "plant.shoulder_start=0.7"]);
    assert!((last - 0.7).abs() < 1e-6, "{last}");
}

#[test]
fn set_errors_name_what_was_wrong() {
    let system = repo_root().join("systems/paper/SystemStructure.ssd");
    let sys = system.to_str().unwrap();
    let base = ["run", sys, "--stop-time", "0.02", "--output", "/dev/null"];
    let with = |s: &str| {
        let mut a = base.to_vec();
        a.extend_from_slice(&["--set", s]);
        run(&a)
    };
    assert_fails(&with("plant.no_such_variable=1"), &["plant.no_such_variable", "no variable 'no_such_variable'"]);
    assert_fails(&with("cupboard.kp=1"), &["no component 'cupboard'", "learner, plant"]);
    // A malformed argument is a usage error (clap: exit code 2), caught before any FMU loads.
    let o = with("kp=1");
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--set kp=1") && stderr(&o).contains("COMPONENT.NAME=VALUE"), "{}", stderr(&o));
    assert_fails(&with("learner.eta=fast"), &["learner.eta", "String value fast"]);
    // Commands that would ignore it do not have it: a usage error (exit code 2).
    let o = run(&["report", "/nonexistent", "--set", "learner.eta=0.1"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("unexpected argument '--set'"), "{}", stderr(&o));
}

#[test]
fn train_records_overrides_and_resume_keeps_them() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("run");
    train_ok(&out, &["--no-report", "--cycles", "600", "--set", "learner.eta=0.03"]);
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(out.join("run.json")).unwrap()).unwrap();
    assert_eq!(v["config"]["set"], serde_json::json!(["learner.eta=0.03"]));
    // --resume takes its settings from the run; a new --set is refused, not ignored.
    let o = run(&["train", "--quiet", "--resume", out.to_str().unwrap(), "--set", "learner.eta=0.1"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(e.contains("--resume") && e.contains("cannot be used with") && e.contains("--set"), "{e}");
}

#[test]
fn a_resumed_run_trains_with_the_recorded_override() {
    use reach::protocol::checkpoint::{CHECKPOINT, CHECKPOINT_PREV};
    let d = tempfile::tempdir().unwrap();
    let args = ["--no-report", "--cycles", "600", "--checkpoint-every", "200"];
    let with = d.path().join("with");
    let mut a = args.to_vec();
    a.extend_from_slice(&["--set", "learner.eta=0.03"]);
    train_ok(&with, &a);
    let without = d.path().join("without");
    train_ok(&without, &args);
    let read = |dir: &std::path::Path, f: &str| std::fs::read(dir.join(f)).unwrap();
    // the override changes the training (eta scales every update of the learner's weights)
    assert!(
        read(&with, "learner_state.bin") != read(&without, "learner_state.bin"),
        "eta=0.03 did not change the trained learner"
    );
    // Resume a copy from the previous checkpoint (checkpoint.bin gone): it retrains the
    // last cycles with the run's recorded settings, so it ends where the run ended.
    let resumed = d.path().join("resumed");
    std::fs::create_dir_all(&resumed).unwrap();
    for e in std::fs::read_dir(&with).unwrap() {
        let e = e.unwrap();
        std::fs::copy(e.path(), resumed.join(e.file_name())).unwrap();
    }
    assert!(resumed.join(CHECKPOINT_PREV).is_file());
    std::fs::remove_file(resumed.join(CHECKPOINT)).unwrap();
    // (the final results are written again by the resumed run)
    for f in ["learner_state.bin", "eval.json"] {
        std::fs::remove_file(resumed.join(f)).unwrap();
    }
    let o = run(&["train", "--quiet", "--no-report", "--resume", resumed.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("resuming from the previous checkpoint"), "{}", stderr(&o));
    for f in ["trials.csv", "learner_state.bin", "eval.json", CHECKPOINT] {
        assert!(read(&resumed, f) == read(&with, f), "{f} of the resumed run differs from the run's own");
    }
    let v: serde_json::Value = serde_json::from_str(&String::from_utf8(read(&resumed, "run.json")).unwrap()).unwrap();
    assert_eq!(v["config"]["set"], serde_json::json!(["learner.eta=0.03"]));
}
