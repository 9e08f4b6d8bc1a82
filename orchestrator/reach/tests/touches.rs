//! Which hand part touched the handle (the paper's Fig. 6), decided through FMI: the run's
//! eval.json records ArmPlant's `handle_touch_part` / `handle_touch_fingertip` outputs on
//! every reached evaluation trial; `touches replay` (the model crate, no FMI) replays the same
//! trajectories through the plant and decides the part again, both from the model's own
//! report and from the geometry after the touching step (the deepest part in the handle, the
//! handle centre projected onto the finger). All three agree on every trial. A plant without
//! the outputs records none, and the report says so.

mod common;
use common::*;

use std::collections::BTreeSet;
use std::path::Path;

fn json(p: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))).unwrap()
}

/// The replay's rows: (first_part, fingertip, geometric_part, geometric_fingertip, substeps)
/// per trial, in the evaluation's order of valid postures.
fn replay(touches: &Path, run: &Path, condition: &str) -> Vec<[String; 5]> {
    let o = std::process::Command::new(touches).args(["replay"]).arg(run).arg(condition).output().unwrap();
    assert!(o.status.success(), "touches replay: {}", stderr(&o));
    let err = stderr(&o);
    assert!(err.contains("replay max angle error 0.00e0 rad"), "the replay must be exact: {err}");
    let text = String::from_utf8(o.stdout).unwrap();
    let mut lines = text.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |n: &str| head.iter().position(|h| *h == n).unwrap_or_else(|| panic!("column {n} in {head:?}"));
    let cols = ["first_part", "fingertip", "geometric_part", "geometric_fingertip", "substeps"].map(col);
    lines
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            cols.map(|c| f[c].to_owned())
        })
        .collect()
}

#[test]
fn the_plant_reports_the_part_touches_replay_finds() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("run");
    // the stated world: the hand meets the handle with the palm and with fingers
    let system = stated_system();
    train_ok(&out, &["--cycles", "30000", "--seed", "2", "--no-report", "--system", system.to_str().unwrap()]);
    let cargo = std::process::Command::new(env!("CARGO"))
        .args(["build", "--release", "--quiet", "-p", "reach-models", "--example", "touches"])
        .current_dir(repo_root())
        .output()
        .unwrap();
    assert!(cargo.status.success(), "{}", stderr(&cargo));
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|| repo_root().join("target"));
    let touches = target.join("release").join("examples").join("touches");
    let eval = json(&out.join("eval.json"));
    let (mut parts, mut compared, mut single) = (BTreeSet::new(), 0, 0);
    for condition in ["before", "after_3_contacts", "trained"] {
        let Some(trials) = eval["conditions"][condition]["trials"].as_array() else { continue };
        let valid: Vec<&serde_json::Value> = trials.iter().filter(|t| t["valid"] == true).collect();
        let rows = replay(&touches, &out, condition);
        assert_eq!(rows.len(), valid.len(), "{condition}: one replayed trial per valid posture");
        for (k, (t, r)) in valid.iter().zip(&rows).enumerate() {
            let reached = t["reached"] == true;
            let fmi = (t["touch_part"].as_str(), t["touch_fingertip"].as_bool());
            if !reached {
                assert_eq!(fmi, (None, None), "{condition} trial {k}: a part without a touch");
                assert_eq!(r[0], "-");
                continue;
            }
            let part = fmi.0.unwrap_or_else(|| panic!("{condition} trial {k}: reached, no part recorded"));
            let tip = fmi.1.unwrap();
            assert_eq!((part, tip), (r[0].as_str(), r[1] == "1"), "{condition} trial {k}: FMI against the model");
            // the geometry after the step sees the touch of the step's last substep; on a
            // single-substep step that is the first touch
            if r[4] == "1" {
                assert_eq!(
                    (part, tip),
                    (r[2].as_str(), r[3] == "1"),
                    "{condition} trial {k}: FMI against the geometry"
                );
                single += 1;
            }
            parts.insert(part.to_owned());
            compared += 1;
        }
    }
    eprintln!("{compared} touches compared ({single} also against the geometry); parts {parts:?}");
    assert!(compared >= 20 && single >= 10, "{compared} touches, {single} single-substep");
    assert!(parts.len() >= 2, "the run should touch with more than one part: {parts:?}");
}

#[test]
fn a_plant_without_the_outputs_records_no_part() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("run");
    let system = stated_system();
    let analytic = fmu("ArmPlantAnalytic");
    let o = run(&[
        "train",
        "--quiet",
        "--cycles",
        "2000",
        "--system",
        system.to_str().unwrap(),
        "--plant",
        analytic.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let eval = std::fs::read_to_string(out.join("eval.json")).unwrap();
    assert!(!eval.contains("touch_part") && !eval.contains("touch_fingertip"), "{eval}");
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(md.contains("not reported by this plant"), "the report's Fig. 6 row");
}
