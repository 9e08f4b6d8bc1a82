//! Bad input: every case exits with code 1 and a message naming the file and the
//! problem, without a panic. Broken FMUs are made from the real ones (tests/common)
//! by rewriting their modelDescription.xml.

mod common;

use std::io::{Read, Write};
use std::path::{Path, PathBuf};

use common::*;

/// Copy an FMU, passing its modelDescription.xml through `f`.
fn doctor(src: &Path, dst: &Path, f: impl Fn(&str) -> String) {
    let mut zin = zip::ZipArchive::new(std::fs::File::open(src).unwrap()).unwrap();
    let mut zout = zip::ZipWriter::new(std::fs::File::create(dst).unwrap());
    let opts = zip::write::SimpleFileOptions::default();
    for i in 0..zin.len() {
        let mut e = zin.by_index(i).unwrap();
        let name = e.name().to_owned();
        if e.is_dir() {
            zout.add_directory(name, opts).unwrap();
            continue;
        }
        let mut bytes = Vec::new();
        e.read_to_end(&mut bytes).unwrap();
        if name == "modelDescription.xml" {
            let text = String::from_utf8(bytes).unwrap();
            let new = f(&text);
            assert_ne!(new, text, "the doctoring changed nothing");
            bytes = new.into_bytes();
        }
        zout.start_file(name, opts).unwrap();
        zout.write_all(&bytes).unwrap();
    }
    zout.finish().unwrap();
}

fn train_with_plant(plant: &Path, out: &Path) -> std::process::Output {
    run(&[
        "train",
        "--cycles",
        "100",
        "--plant",
        plant.to_str().unwrap(),
        "--learner",
        fmu("ReachLearner").to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ])
}

fn bad_plant(name: &str, f: impl Fn(&str) -> String) -> (tempfile::TempDir, PathBuf) {
    let d = tempfile::tempdir().unwrap();
    let p = d.path().join(name);
    doctor(&fmu("ArmPlant"), &p, f);
    (d, p)
}

#[test]
fn missing_fmu_hints_cargo_fmu() {
    let d = tempfile::tempdir().unwrap();
    let o = train_with_plant(&d.path().join("Nope.fmu"), &d.path().join("o"));
    assert_fails(&o, &["FMU not found", "Nope.fmu", "cargo fmu"]);
}

#[test]
fn not_a_zip() {
    let d = tempfile::tempdir().unwrap();
    let p = d.path().join("Garbage.fmu");
    std::fs::write(&p, b"this is not a zip archive").unwrap();
    let o = train_with_plant(&p, &d.path().join("o"));
    assert_fails(&o, &["Garbage.fmu", "not a zip archive"]);
}

#[test]
fn malformed_model_description() {
    let (d, p) = bad_plant("Malformed.fmu", |t| t.replacen("</ModelVariables>", "", 1));
    let o = train_with_plant(&p, &d.path().join("o"));
    assert_fails(&o, &["Malformed.fmu"]);
}

#[test]
fn wrong_guid() {
    let (d, p) = bad_plant("WrongGuid.fmu", |t| {
        let i = t.find("guid=\"").unwrap() + 6;
        let j = i + t[i..].find('"').unwrap();
        format!(
            "{}{{00000000-0000-0000-0000-000000000000}}{}",
            &t[..i],
            &t[j..]
        )
    });
    let o = train_with_plant(&p, &d.path().join("o"));
    assert_fails(
        &o,
        &[
            "WrongGuid.fmu",
            "fmi2Instantiate failed",
            "00000000-0000-0000-0000-000000000000",
        ],
    );
}

#[test]
fn missing_variable_and_wrong_causality_are_each_named() {
    let (d, p) = bad_plant("Mismatch.fmu", |t| {
        t.replace("name=\"cup_contact\"", "name=\"cup_touch\"").replacen(
            "name=\"ep_shoulder\" valueReference=\"0\" description=\"Equilibrium point of the shoulder muscle\" causality=\"input\"",
            "name=\"ep_shoulder\" valueReference=\"0\" description=\"Equilibrium point of the shoulder muscle\" causality=\"output\"",
            1,
        )
    });
    let o = train_with_plant(&p, &d.path().join("o"));
    assert_fails(
        &o,
        &[
            "Mismatch.fmu",
            "does not satisfy the ArmPlant contract",
            "missing variable 'cup_contact' (output Boolean)",
            "'ep_shoulder' is output Real, expected input Real",
        ],
    );
}

#[test]
fn wrong_type_is_named() {
    let (d, p) = bad_plant("WrongType.fmu", |t| {
        let i = t.find("name=\"kd\"").unwrap();
        let j = i + t[i..].find("<Real").unwrap();
        let k = j + t[j..].find("/>").unwrap();
        format!("{}<Integer start=\"40\"{}", &t[..j], &t[k..])
    });
    let o = train_with_plant(&p, &d.path().join("o"));
    assert_fails(
        &o,
        &[
            "WrongType.fmu",
            "'kd' is parameter Integer, expected parameter Real",
        ],
    );
}

#[test]
fn not_co_simulation() {
    let (d, p) = bad_plant("ModelExchange.fmu", |t| {
        let i = t.find("<CoSimulation ").unwrap();
        let j = i + t[i..].find("/>").unwrap() + 2;
        format!(
            "{}<ModelExchange modelIdentifier=\"ArmPlant\"/>{}",
            &t[..i],
            &t[j..]
        )
    });
    let o = train_with_plant(&p, &d.path().join("o"));
    assert_fails(&o, &["ModelExchange.fmu", "not a co-simulation FMU"]);
}

#[test]
fn fmi3_is_refused() {
    let (d, p) = bad_plant("Fmi3.fmu", |t| {
        t.replacen("fmiVersion=\"2.0\"", "fmiVersion=\"3.0\"", 1)
    });
    let o = train_with_plant(&p, &d.path().join("o"));
    assert_fails(&o, &["Fmi3.fmu", "FMI version 3.0 is not supported"]);
}

#[test]
fn learner_without_states_is_refused() {
    let d = tempfile::tempdir().unwrap();
    let l = d.path().join("NoState.fmu");
    doctor(&fmu("ReachLearner"), &l, |t| {
        t.replace(
            "canGetAndSetFMUstate=\"true\"",
            "canGetAndSetFMUstate=\"false\"",
        )
    });
    let o = run(&[
        "train",
        "--cycles",
        "100",
        "--plant",
        fmu("ArmPlant").to_str().unwrap(),
        "--learner",
        l.to_str().unwrap(),
        "--out",
        d.path().join("o").to_str().unwrap(),
    ]);
    assert_fails(&o, &["NoState.fmu", "cannot save and restore its state"]);
}

/// A copy of the default system with absolute FMU sources, edited by `f`.
fn system_copy(dir: &Path, f: impl Fn(&str) -> String) -> PathBuf {
    let root = repo_root().join("systems/paper");
    let ssd = std::fs::read_to_string(root.join("SystemStructure.ssd")).unwrap();
    let ssd = ssd
        .replace(
            "../../target/fmu/ArmPlant.fmu",
            fmu("ArmPlant").to_str().unwrap(),
        )
        .replace(
            "../../target/fmu/ReachLearner.fmu",
            fmu("ReachLearner").to_str().unwrap(),
        );
    std::fs::copy(
        root.join("SystemStructure.ssv"),
        dir.join("SystemStructure.ssv"),
    )
    .unwrap();
    let p = dir.join("SystemStructure.ssd");
    std::fs::write(&p, f(&ssd)).unwrap();
    p
}

#[test]
fn connection_to_a_missing_variable_names_both_ends() {
    let d = tempfile::tempdir().unwrap();
    let ssd = system_copy(d.path(), |s| {
        // drop the plant's connector list so only the connection refers to the variable
        let i = s.find("<ssd:Component name=\"plant\"").unwrap();
        let a = i + s[i..].find("<ssd:Connectors>").unwrap();
        let b = i + s[i..].find("</ssd:Connectors>").unwrap() + "</ssd:Connectors>".len();
        let s = format!("{}{}", &s[..a], &s[b..]);
        s.replace(
            "startConnector=\"ep_elbow\" endElement=\"plant\" endConnector=\"ep_elbow\"",
            "startConnector=\"ep_elbow\" endElement=\"plant\" endConnector=\"ep_nope\"",
        )
    });
    let o = run(&[
        "train",
        "--cycles",
        "100",
        "--system",
        ssd.to_str().unwrap(),
        "--out",
        d.path().join("o").to_str().unwrap(),
    ]);
    assert_fails(
        &o,
        &[
            "learner.ep_elbow -> plant.ep_nope",
            "has no variable 'ep_nope'",
            "SystemStructure.ssd",
        ],
    );
}

#[test]
fn malformed_system_file() {
    let d = tempfile::tempdir().unwrap();
    let ssd = system_copy(d.path(), |s| s.replacen("</ssd:Elements>", "", 1));
    let o = run(&[
        "train",
        "--system",
        ssd.to_str().unwrap(),
        "--out",
        d.path().join("o").to_str().unwrap(),
    ]);
    assert_fails(&o, &["SystemStructure.ssd", "malformed XML"]);
}

#[test]
fn fmu_error_during_setup_quotes_its_log() {
    // learner.eta = 100 is outside the FMU's range [0, 10]: fmi2SetReal fails.
    let d = tempfile::tempdir().unwrap();
    let ssd = system_copy(d.path(), |s| s.to_owned());
    let ssv = d.path().join("SystemStructure.ssv");
    let t = std::fs::read_to_string(&ssv).unwrap();
    std::fs::write(
        &ssv,
        t.replace(
            "name=\"learner.eta\"><ssv:Real value=\"0.06\"",
            "name=\"learner.eta\"><ssv:Real value=\"100.0\"",
        ),
    )
    .unwrap();
    let o = run(&[
        "train",
        "--cycles",
        "100",
        "--system",
        ssd.to_str().unwrap(),
        "--out",
        d.path().join("o").to_str().unwrap(),
    ]);
    assert_fails(
        &o,
        &[
            "learner.eta",
            "fmi2SetReal of instance 'learner'",
            "returned fmi2Error",
            "its last log line",
        ],
    );
}

#[test]
fn fmu_error_during_a_step_names_time_and_instance() {
    let d = tempfile::tempdir().unwrap();
    let inp = d.path().join("in.csv");
    std::fs::write(
        &inp,
        "time,ep_shoulder,ep_elbow\n0,1.0,1.0\n0.5,1.0,1.0\n0.51,nan,1.0\n1,1.0,1.0\n",
    )
    .unwrap();
    let o = run(&[
        "simulate",
        fmu("ArmPlant").to_str().unwrap(),
        "--input",
        inp.to_str().unwrap(),
        "--output",
        d.path().join("out.csv").to_str().unwrap(),
        "--stop-time",
        "1",
    ]);
    assert_fails(
        &o,
        &[
            "fmi2SetReal of instance 'fmu'",
            "ArmPlant.fmu",
            "returned fmi2Error",
            "at t = 0.5",
            "its last log line",
        ],
    );
}

#[test]
fn bad_start_values_and_files() {
    let d = tempfile::tempdir().unwrap();
    let learner = fmu("ReachLearner");
    let out = d.path().join("o.csv");
    let o = run(&[
        "simulate",
        learner.to_str().unwrap(),
        "--output",
        out.to_str().unwrap(),
        "--stop-time",
        "1",
        "--start",
        "nope=1",
    ]);
    assert_fails(&o, &["has no variable 'nope'"]);
    let o = run(&[
        "simulate",
        learner.to_str().unwrap(),
        "--output",
        out.to_str().unwrap(),
        "--stop-time",
        "1",
        "--start",
        "eta=fast",
    ]);
    assert_fails(&o, &["eta=fast", "not a valid Real"]);
    let o = run(&[
        "simulate",
        learner.to_str().unwrap(),
        "--output",
        out.to_str().unwrap(),
        "--stop-time",
        "1",
        "--start",
        "ability=2",
    ]);
    assert_fails(&o, &["returned fmi2Error", "its last log line"]);
    let o = run(&[
        "simulate",
        learner.to_str().unwrap(),
        "--input",
        d.path().join("none.csv").to_str().unwrap(),
        "--output",
        out.to_str().unwrap(),
        "--stop-time",
        "1",
    ]);
    assert_fails(&o, &["none.csv"]);
    let o = run(&["train", "--resume", d.path().to_str().unwrap()]);
    assert_fails(&o, &["no checkpoint.bin"]);
    std::fs::write(d.path().join("x"), "").unwrap();
    let o = run(&[
        "train",
        "--cycles",
        "10",
        "--out",
        d.path().to_str().unwrap(),
    ]);
    assert_fails(&o, &["exists and is not empty", "--resume"]);
    let post = d.path().join("p.csv");
    std::fs::write(&post, "a,b\n1,2\n").unwrap();
    let o = run(&[
        "train",
        "--cycles",
        "10",
        "--postures",
        post.to_str().unwrap(),
        "--out",
        d.path().join("q").to_str().unwrap(),
    ]);
    assert_fails(&o, &["p.csv", "start_shoulder,start_elbow"]);
    let o = run(&[
        "evaluate",
        "--state",
        d.path().join("x").to_str().unwrap(),
        "--out",
        d.path().join("e").to_str().unwrap(),
    ]);
    assert_fails(&o, &["x.json"]);
}

#[test]
fn usage_errors_exit_2() {
    let o = run(&["train", "--cycles", "many"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(!stderr(&o).contains("panicked"));
}
