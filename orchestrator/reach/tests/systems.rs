//! The shipped systems: `systems/paper` (the default: the paper's stated values plus the
//! calibrated open choices of docs/calibration.md, v3.5), `systems/paper-v2` (calibration
//! v2.7's default), `systems/paper-stated` (the stated values only, every open choice at the
//! FMUs' start values) and `systems/mirrored` (the first calibration's world, v1's F1).

mod common;

use common::*;
use ssp::{SystemStructure, Value};

/// The calibrated choices the default system adds, as docs/calibration.md (v3.5: stage 3's
/// best) names them (written out here, not read from the files under test).
const CALIBRATED: [(&str, &str, Value); 14] = [
    ("plant", "handle_angle", Value::Real(0.0)),
    ("plant", "handle_radius", Value::Real(0.0225)),
    ("plant", "cup_friction", Value::Real(2.2)),
    ("plant", "cup_restitution", Value::Real(0.35)),
    ("plant", "cup_x", Value::Real(-0.205)),
    ("plant", "cup_y", Value::Real(0.365)),
    ("plant", "cup_radius", Value::Real(0.0275)),
    ("plant", "hand_scale", Value::Real(0.85)),
    ("plant", "handle_friction", Value::Real(2.0)),
    ("plant", "handle_restitution", Value::Real(0.4)),
    ("plant", "contact_frequency", Value::Real(180.0)),
    ("plant", "gaze_start_x", Value::Real(0.03)),
    ("plant", "gaze_start_y", Value::Real(0.305)),
    ("learner", "noise_buffer", Value::Integer(1)),
];

/// The choices of `systems/paper-v2` (docs/calibration.md, v2.7's default).
const CALIBRATED_V2: [(&str, &str, Value); 4] = [
    ("plant", "handle_angle", Value::Real(0.6)),
    ("plant", "handle_radius", Value::Real(0.03)),
    ("plant", "cup_friction", Value::Real(2.0)),
    ("plant", "cup_restitution", Value::Real(0.7)),
];

/// The choices of `systems/mirrored` (docs/calibration.md, v1's F1).
const MIRRORED: [(&str, &str, Value); 4] = [
    ("plant", "mirror", Value::Boolean(true)),
    ("plant", "hand_scale", Value::Real(1.3)),
    ("plant", "handle_radius", Value::Real(0.03)),
    ("learner", "eval_noise_scale", Value::Real(2.0)),
];

fn system(name: &str) -> SystemStructure {
    SystemStructure::read(&repo_root().join("systems").join(name).join("SystemStructure.ssd")).unwrap()
}

fn is_stated_plus(name: &str, added: &[(&str, &str, Value)]) {
    let (paper, stated) = (system(name), system("paper-stated"));
    for component in ["plant", "learner"] {
        let mut want = stated.parameters_for(component);
        for (c, name, value) in added.iter().cloned() {
            if c == component {
                assert!(want.iter().all(|p| p.name != name), "paper-stated binds the open choice {c}.{name}");
                want.push(ssp::Parameter { name: name.into(), value });
            }
        }
        assert_eq!(paper.parameters_for(component), want, "{component}");
    }
    // the same FMUs and connections
    assert_eq!(paper.components.len(), stated.components.len());
    for (a, b) in paper.components.iter().zip(&stated.components) {
        assert_eq!((&a.name, &a.source), (&b.name, &b.source));
    }
    assert_eq!(paper.connections, stated.connections);
}

#[test]
fn the_default_system_is_the_stated_one_plus_exactly_the_calibrated_choices() {
    is_stated_plus("paper", &CALIBRATED);
}

#[test]
fn the_v2_system_is_the_stated_one_plus_exactly_v2_7s_choices() {
    is_stated_plus("paper-v2", &CALIBRATED_V2);
}

#[test]
fn the_mirrored_system_is_the_stated_one_plus_exactly_f1() {
    is_stated_plus("mirrored", &MIRRORED);
}

/// `reach run` of the systems: the stated one with the calibrated `--set`s equals the default
/// one row for row, with F1's the mirrored one, and the mirrored arm reaches to the other side.
#[test]
fn the_stated_system_with_the_calibrated_sets_runs_like_the_default() {
    let d = tempfile::tempdir().unwrap();
    let run_system = |name: &str, sets: &[String], out: &str| {
        let out = d.path().join(out);
        let ssd = repo_root().join("systems").join(name).join("SystemStructure.ssd");
        let mut args: Vec<String> =
            ["run", ssd.to_str().unwrap(), "--stop-time", "1.0", "--output", out.to_str().unwrap()]
                .map(String::from)
                .to_vec();
        for s in sets {
            args.extend(["--set".to_string(), s.clone()]);
        }
        args.extend(["--plant".into(), fmu("ArmPlant").display().to_string()]);
        args.extend(["--learner".into(), fmu("ReachLearner").display().to_string()]);
        let o = reach().args(&args).output().unwrap();
        assert!(o.status.success(), "{}", stderr(&o));
        std::fs::read_to_string(out).unwrap()
    };
    let sets = |added: &[(&str, &str, Value)]| -> Vec<String> {
        added
            .iter()
            .map(|(c, n, v)| match v {
                Value::Boolean(b) => format!("{c}.{n}={b}"),
                Value::Real(x) => format!("{c}.{n}={x}"),
                Value::Integer(i) => format!("{c}.{n}={i}"),
                _ => unreachable!(),
            })
            .collect()
    };
    let paper = run_system("paper", &[], "paper.csv");
    assert_eq!(run_system("paper-stated", &sets(&CALIBRATED), "stated-set.csv"), paper);
    let mirrored = run_system("mirrored", &[], "mirrored.csv");
    assert_eq!(run_system("paper-stated", &sets(&MIRRORED), "stated-f1.csv"), mirrored);
    let plain = run_system("paper-stated", &[], "stated.csv");
    // fingertip x at the first row: the mirrored arm reaches to the other side
    let x = |csv: &str| -> f64 {
        let mut l = csv.lines();
        let h: Vec<&str> = l.next().unwrap().split(',').collect();
        let i = h.iter().position(|c| c.trim_matches('"') == "plant.fingertip_x").unwrap();
        l.next().unwrap().split(',').nth(i).unwrap().parse().unwrap()
    };
    assert!(x(&mirrored) * x(&plain) < 0.0, "fingertip x {} (mirrored) vs {} (stated)", x(&mirrored), x(&plain));
    assert!(x(&paper) * x(&plain) > 0.0, "the default world is a right arm, as the stated one");
}

/// A substitute plant without the calibrated parameters is refused on the default system
/// with the way out named, and nothing is written.
#[test]
fn a_plant_without_the_calibrated_parameters_is_told_about_paper_stated() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("run");
    let o = run(&[
        "train",
        "--quiet",
        "--cycles",
        "10",
        "--plant",
        fmu("ArmPlantAnalytic").to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_fails(
        &o,
        &["has no variable 'handle_angle'", "systems/paper-stated/SystemStructure.ssd", "docs/calibration.md"],
    );
    assert!(!out.join("trials.csv").exists());
}
