//! FMI 3.0 import: `reach train` with the FMI 3.0 FMUs gives the FMI 2.0 run's files bit
//! for bit (also with one FMU of each version), `reach run` of a system mixing the
//! versions equals the FMI 2.0 system, and a component that ends the simulation ends
//! `reach run` normally.

mod common;

use std::path::{Path, PathBuf};

use common::*;

fn fmi3(name: &str) -> PathBuf {
    let p = fmu(name).parent().unwrap().join("fmi3").join(format!("{name}.fmu"));
    assert!(p.is_file(), "{} missing: `cargo fmu` writes the FMI 3.0 FMUs", p.display());
    p
}

fn train(out: &Path, plant: &Path, learner: &Path) {
    let o = reach()
        .args(["train", "--quiet", "--no-report", "--cycles", "15000", "--plant"])
        .arg(plant)
        .arg("--learner")
        .arg(learner)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn training_with_fmi3_fmus_equals_fmi2() {
    let d = tempfile::tempdir().unwrap();
    let (p2, l2, p3, l3) = (fmu("ArmPlant"), fmu("ReachLearner"), fmi3("ArmPlant"), fmi3("ReachLearner"));
    train(&d.path().join("v2"), &p2, &l2);
    train(&d.path().join("v3"), &p3, &l3);
    train(&d.path().join("mixed"), &p3, &l2);
    for f in ["trials.csv", "eval.json", "eval_before.csv", "learner_state.bin"] {
        let a = std::fs::read(d.path().join("v2").join(f)).unwrap();
        assert_eq!(a, std::fs::read(d.path().join("v3").join(f)).unwrap(), "{f}: FMI 3.0 differs");
        assert_eq!(a, std::fs::read(d.path().join("mixed").join(f)).unwrap(), "{f}: mixed differs");
    }
    let run: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.path().join("v3/run.json")).unwrap()).unwrap();
    assert!(run["plant"]["file"].as_str().unwrap().contains("fmi3"), "{run}");
}

#[test]
fn a_system_mixing_fmi_versions_runs_like_the_fmi2_system() {
    let d = tempfile::tempdir().unwrap();
    let sys = repo_root().join("systems/paper/SystemStructure.ssd");
    let run = |out: &str, plant: &Path| {
        let o = reach()
            .args(["run", sys.to_str().unwrap(), "--stop-time", "1", "--quiet", "--output"])
            .arg(d.path().join(out))
            .arg("--plant")
            .arg(plant)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", stderr(&o));
        std::fs::read_to_string(d.path().join(out)).unwrap()
    };
    let a = run("v2.csv", &fmu("ArmPlant"));
    assert_eq!(a.lines().count(), 102);
    assert_eq!(a, run("mixed.csv", &fmi3("ArmPlant")));
}

#[test]
fn a_component_that_ends_the_simulation_ends_reach_run() {
    let d = tempfile::tempdir().unwrap();
    for version in ["", "fmi3"] {
        let fmu_path = fmu("ArmPlant").parent().unwrap().join("test").join(version).join("Countdown.fmu");
        assert!(fmu_path.is_file(), "{} missing (cargo fmu writes the test FMUs)", fmu_path.display());
        let ssd = d.path().join("countdown.ssd");
        std::fs::write(
            &ssd,
            format!(
                r#"<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon" xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription" xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues" version="1.0" name="c">
  <ssd:System name="c">
    <ssd:Elements>
      <ssd:Component name="count" type="application/x-fmu-sharedlibrary" source="{}">
        <ssd:Connectors><ssd:Connector name="y" kind="output"><ssc:Real/></ssd:Connector></ssd:Connectors>
        <ssd:ParameterBindings><ssd:ParameterBinding><ssd:ParameterValues>
          <ssv:ParameterSet version="1.0" name="p"><ssv:Parameters>
            <ssv:Parameter name="end_time"><ssv:Real value="0.305"/></ssv:Parameter>
          </ssv:Parameters></ssv:ParameterSet>
        </ssd:ParameterValues></ssd:ParameterBinding></ssd:ParameterBindings>
      </ssd:Component>
    </ssd:Elements>
  </ssd:System>
</ssd:SystemStructureDescription>"#,
                fmu_path.display()
            ),
        )
        .unwrap();
        let out = d.path().join("c.csv");
        let o = reach()
            .args(["run", ssd.to_str().unwrap(), "--stop-time", "1", "--output", out.to_str().unwrap()])
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", stderr(&o));
        assert!(
            stderr(&o).contains("component 'count' ended the simulation in the step from t = 0.3 s"),
            "{}",
            stderr(&o)
        );
        let text = std::fs::read_to_string(&out).unwrap();
        let last = text.lines().last().unwrap();
        // rows at 0, 0.01, ..., 0.3 (the step that ended it is not recorded); y = t
        assert_eq!(text.lines().count(), 32, "{text}");
        assert_eq!(last, "0.3,0.3", "{version}");
    }
}
