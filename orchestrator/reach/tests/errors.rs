//! Bad input: every case exits with code 1 and a message naming the file and the
//! problem, without a panic. Broken FMUs are made from the real ones (tests/common)
//! by rewriting their modelDescription.xml.

mod common;

use std::path::{Path, PathBuf};

use common::*;

fn train_with_plant(plant: &Path, out: &Path) -> std::process::Output {
    train_with_plant_and(plant, out, &[])
}

/// [`train_with_plant`] with more arguments.
fn train_with_plant_and(plant: &Path, out: &Path, extra: &[&str]) -> std::process::Output {
    let learner = fmu("ReachLearner");
    let mut args = vec!["train", "--cycles", "100", "--plant", plant.to_str().unwrap()];
    args.extend(["--learner", learner.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    args.extend(extra);
    run(&args)
}

fn bad_plant(name: &str, f: impl Fn(&str) -> String) -> (tempfile::TempDir, PathBuf) {
    let d = tempfile::tempdir().unwrap();
    let p = d.path().join(name);
    doctor_fmu(&fmu("ArmPlant"), &p, f);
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
        format!("{}{{00000000-0000-0000-0000-000000000000}}{}", &t[..i], &t[j..])
    });
    let o = train_with_plant(&p, &d.path().join("o"));
    assert_fails(&o, &["WrongGuid.fmu", "fmi2Instantiate failed", "00000000-0000-0000-0000-000000000000"]);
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
    assert_fails(&o, &["WrongType.fmu", "'kd' is parameter Integer, expected parameter Real"]);
}

#[test]
fn not_co_simulation() {
    let (d, p) = bad_plant("ModelExchange.fmu", |t| {
        let i = t.find("<CoSimulation ").unwrap();
        let j = i + t[i..].find("/>").unwrap() + 2;
        format!("{}<ModelExchange modelIdentifier=\"ArmPlant\"/>{}", &t[..i], &t[j..])
    });
    let o = train_with_plant(&p, &d.path().join("o"));
    assert_fails(&o, &["ModelExchange.fmu", "not a co-simulation FMU"]);
}

#[test]
fn fmi1_is_refused() {
    let (d, p) = bad_plant("Fmi1.fmu", |t| t.replacen("fmiVersion=\"2.0\"", "fmiVersion=\"1.0\"", 1));
    let o = train_with_plant(&p, &d.path().join("o"));
    assert_fails(&o, &["Fmi1.fmu", "FMI version 1.0 is not supported (FMI 2.0 and 3.0"]);
}

#[test]
fn learner_without_states_is_refused() {
    let d = tempfile::tempdir().unwrap();
    let l = d.path().join("NoState.fmu");
    doctor_fmu(&fmu("ReachLearner"), &l, |t| {
        t.replace("canGetAndSetFMUstate=\"true\"", "canGetAndSetFMUstate=\"false\"")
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
        .replace("../../target/fmu/ArmPlant.fmu", fmu("ArmPlant").to_str().unwrap())
        .replace("../../target/fmu/ReachLearner.fmu", fmu("ReachLearner").to_str().unwrap());
    for f in ["plant.ssv", "learner.ssv"] {
        std::fs::copy(root.join(f), dir.join(f)).unwrap();
    }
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
    assert_fails(&o, &["learner.ep_elbow -> plant.ep_nope", "has no variable 'ep_nope'", "SystemStructure.ssd"]);
}

#[test]
fn malformed_system_file() {
    let d = tempfile::tempdir().unwrap();
    let ssd = system_copy(d.path(), |s| s.replacen("</ssd:Elements>", "", 1));
    let o = run(&["train", "--system", ssd.to_str().unwrap(), "--out", d.path().join("o").to_str().unwrap()]);
    assert_fails(&o, &["SystemStructure.ssd", "malformed XML"]);
}

#[test]
fn fmu_error_during_setup_quotes_its_log() {
    // finger_joints = 3 (the plant takes 0, 1 or 4) is refused by the FMU itself at
    // fmi2ExitInitializationMode; the error quotes the FMU's log.
    let d = tempfile::tempdir().unwrap();
    let ssd = system_copy(d.path(), |s| s.to_owned());
    let ssv = d.path().join("plant.ssv");
    let t = std::fs::read_to_string(&ssv).unwrap();
    std::fs::write(
        &ssv,
        t.replace(
            "</ssv:Parameters>",
            "  <ssv:Parameter name=\"finger_joints\"><ssv:Integer value=\"3\"/></ssv:Parameter>\n  </ssv:Parameters>",
        ),
    )
    .unwrap();
    let train = |out: &str| {
        run(&[
            "train",
            "--cycles",
            "100",
            "--system",
            ssd.to_str().unwrap(),
            "--out",
            d.path().join(out).to_str().unwrap(),
        ])
    };
    assert_fails(&train("o1"), &["of instance 'plant'", "returned fmi2Error", "its last log line", "finger_joints"]);
    // A value outside the variable's declared range is refused by reach before any FMI
    // call, naming the file, the parameter and the range.
    std::fs::write(&ssv, t).unwrap();
    let lssv = d.path().join("learner.ssv");
    let l = std::fs::read_to_string(&lssv).unwrap();
    std::fs::write(&lssv, l.replace("name=\"eta\"><ssv:Real value=\"0.06\"", "name=\"eta\"><ssv:Real value=\"100.0\""))
        .unwrap();
    assert_fails(
        &train("o2"),
        &["SystemStructure.ssd", "parameter learner.eta = 100 is outside its declared range [0, 10]"],
    );
}

#[test]
fn fmu_error_during_a_step_names_time_and_instance() {
    let d = tempfile::tempdir().unwrap();
    let inp = d.path().join("in.csv");
    std::fs::write(&inp, "time,ep_shoulder,ep_elbow\n0,1.0,1.0\n0.5,1.0,1.0\n0.51,nan,1.0\n1,1.0,1.0\n").unwrap();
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
        &["fmi2SetReal of instance 'fmu'", "ArmPlant.fmu", "returned fmi2Error", "at t = 0.5", "its last log line"],
    );
}

#[test]
fn bad_start_values_and_files() {
    let d = tempfile::tempdir().unwrap();
    let learner = fmu("ReachLearner");
    let out = d.path().join("o.csv");
    let simulate = |extra: &[&str]| {
        let mut args =
            vec!["simulate", learner.to_str().unwrap(), "--output", out.to_str().unwrap(), "--stop-time", "1"];
        args.extend_from_slice(extra);
        run(&args)
    };
    assert_fails(&simulate(&["--start", "nope=1"]), &["has no variable 'nope'"]);
    assert_fails(&simulate(&["--start", "eta=fast"]), &["eta=fast", "not a valid Real"]);
    assert_fails(&simulate(&["--start", "ability=2"]), &["returned fmi2Error", "its last log line"]);
    let o = simulate(&["--input", d.path().join("none.csv").to_str().unwrap()]);
    assert_fails(&o, &["none.csv"]);
    let o = run(&["train", "--resume", d.path().to_str().unwrap()]);
    assert_fails(&o, &["no checkpoint.bin"]);
    std::fs::write(d.path().join("x"), "").unwrap();
    let o = run(&["train", "--cycles", "10", "--out", d.path().to_str().unwrap()]);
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

#[test]
fn report_on_a_run_folder_with_an_empty_run_json_names_the_file_and_field() {
    let d = tempfile::tempdir().unwrap();
    std::fs::write(d.path().join("run.json"), "{}").unwrap();
    let o = run(&["report", d.path().to_str().unwrap()]);
    assert_fails(&o, &["run.json", "missing field `config`"]);
    // evaluate and --resume read the same types
    let o = run(&["train", "--quiet", "--resume", d.path().to_str().unwrap()]);
    assert_fails(&o, &["run.json", "missing field `config`"]);
}

#[test]
fn a_mistyped_field_of_a_finished_run_is_named() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("run");
    train_ok(&out, &["--no-report", "--cycles", "300"]);
    let p = out.join("summary.json");
    let text = std::fs::read_to_string(&p).unwrap();
    let i = text.find("\"contacts\": ").unwrap() + "\"contacts\": ".len();
    let j = i + text[i..].find(',').unwrap();
    std::fs::write(&p, format!("{}\"three\"{}", &text[..i], &text[j..])).unwrap();
    let o = run(&["report", out.to_str().unwrap()]);
    assert_fails(&o, &["summary.json", "field `contacts`", "invalid type"]);
    // a newer run.json format is refused by number
    let p = out.join("run.json");
    let text = std::fs::read_to_string(&p).unwrap().replace("\"format\": 1", "\"format\": 99");
    std::fs::write(&p, text).unwrap();
    let o = run(&["report", out.to_str().unwrap()]);
    assert_fails(&o, &["run.json format 99", "reads (format 1)"]);
}

#[test]
fn a_plant_without_the_reports_parameters_trains_with_a_warning_and_a_reduced_report() {
    let optional = ["cup_x", "cup_y", "cup_radius", "handle_radius", "forearm_length"];
    let (d, p) = bad_plant("NoGeometry.fmu", |t| {
        let mut t = t.to_owned();
        for n in optional {
            t = t.replace(&format!("name=\"{n}\""), &format!("name=\"x_{n}\""));
        }
        t
    });
    let out = d.path().join("o");
    // the stated system: the default one binds handle_radius (a calibrated choice)
    let stated = stated_system();
    let o = train_with_plant_and(&p, &out, &["--system", stated.to_str().unwrap()]);
    let e = stderr(&o);
    assert!(o.status.success(), "{e}");
    for n in optional {
        assert!(e.contains(&format!("has no parameter Real '{n}'")), "no warning for {n}:\n{e}");
    }
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(md.contains("figures draw no cup or handle"), "{md}");
    let g: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("geometry.json")).unwrap()).unwrap();
    assert!(g["geometry"].is_null() && g["forearm_length"].is_null(), "{g}");
    // The kinematics measured through the outputs match the plant's own parameters
    // (0.15 m upper arm by default), to the f32 precision of its positions.
    let l1 = g["kinematics"]["upper_arm_length"].as_f64().unwrap();
    assert!((l1 - 0.15).abs() < 1e-6, "{g}");
    assert!(g["fk_check_residual_m"].as_f64().unwrap() < 1e-5, "{g}");
    for stem in ["fig3", "fig4", "fig5", "fig6", "fig7", "fig8", "workspace"] {
        assert!(out.join(format!("{stem}.png")).is_file(), "{stem}.png missing");
    }
}
