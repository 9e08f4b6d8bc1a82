//! The cup's place per training trial (beyond the paper, docs/generalization.md), end to end
//! through the built FMUs: a one-place region trains exactly as the system with the cup
//! there, through FMI 2.0 and FMI 3.0 alike; the evaluation over places equals the paper's
//! evaluation at that place; a run over several places is deterministic and resumes to the
//! same files; bad places are refused before anything runs; a sweep grids over regions.

mod common;

use std::path::{Path, PathBuf};

use common::*;
use reach::protocol::places::PlacesFile;
use reach::runfolder::EvalFile;

const PLACE: (f64, f64) = (-0.06, 0.36);
/// The default system's cup (systems/paper, docs/calibration.md v3.5), written out here.
const DEFAULT_CUP: (f64, f64) = (-0.205, 0.365);

fn fmi3(name: &str) -> PathBuf {
    let p = fmu(name).parent().unwrap().join("fmi3").join(format!("{name}.fmu"));
    assert!(p.is_file(), "{} missing: `cargo fmu` writes the FMI 3.0 FMUs", p.display());
    p
}

fn train(out: &Path, plant: &Path, extra: &[&str]) {
    let mut args: Vec<String> =
        ["train", "--quiet", "--no-report", "--cycles", "8000", "--seed", "4", "--plant"].map(String::from).to_vec();
    args.push(plant.display().to_string());
    args.extend(["--out".to_owned(), out.display().to_string()]);
    args.extend(extra.iter().map(|s| s.to_string()));
    let o = reach().args(&args).output().unwrap();
    assert!(o.status.success(), "reach {}:\n{}", args.join(" "), stderr(&o));
}

fn read(dir: &Path, f: &str) -> Vec<u8> {
    std::fs::read(dir.join(f)).unwrap_or_else(|e| panic!("{}: {e}", dir.join(f).display()))
}

/// A region of one place trains exactly as the system with its cup there (`--set
/// plant.cup_x/cup_y`): the same trials, bit for bit, so the place reaches the plant at every
/// trial's reset; with the FMI 3.0 plant too. The evaluation over places at that place equals
/// that system's own evaluations (before and trained), and the region run's paper
/// evaluations stay at the system's place (the default run's 'before').
#[test]
fn a_one_place_region_trains_as_the_system_with_the_cup_there_through_fmi2_and_fmi3() {
    let d = tempfile::tempdir().unwrap();
    let place = format!("places:{},{}", PLACE.0, PLACE.1);
    let (x, y) = (format!("plant.cup_x={}", PLACE.0), format!("plant.cup_y={}", PLACE.1));
    let moved = d.path().join("moved");
    train(&moved, &fmu("ArmPlant"), &["--set", &x, "--set", &y]);
    for (name, plant) in [("region2", fmu("ArmPlant")), ("region3", fmi3("ArmPlant"))] {
        let r = d.path().join(name);
        train(&r, &plant, &["--cup-region", &place]);
        assert_eq!(read(&r, "trials.csv"), read(&moved, "trials.csv"), "{name}: trials.csv");
        let places = String::from_utf8(read(&r, "trial_places.csv")).unwrap();
        let rows: Vec<&str> = places.lines().collect();
        assert_eq!(rows[0], "trial,cup_x,cup_y");
        assert!(rows.len() > 10 && rows[1..].iter().all(|l| l.ends_with(&format!(",{},{}", PLACE.0, PLACE.1))));
        let pf = PlacesFile::read(&r).unwrap();
        assert_eq!(pf.places.len(), 25, "the default evaluation places of one place: a 5 x 5 grid");
        let at = pf.places.iter().find(|p| (p.x - PLACE.0).abs() < 1e-9 && (p.y - PLACE.1).abs() < 1e-9).unwrap();
        assert!(at.trained && at.distance_m == 0.0);
        assert_eq!(pf.trained_places.places, 1);
        let e = EvalFile::read(&moved).unwrap().present();
        for (cond, got) in [("before", &at.before), ("trained", &at.after)] {
            let want = &e[cond];
            assert_eq!(got.mean_time_s, Some(want.mean_time_s), "{name}: {cond} at the place");
            assert_eq!((got.cup_hits, got.valid_postures), (want.cup_hits, want.valid_postures), "{name}: {cond}");
        }
        if name == "region3" {
            for f in ["trials.csv", "trial_places.csv", "places.json", "places.csv", "eval.json"] {
                assert_eq!(read(&r, f), read(&d.path().join("region2"), f), "{f}: FMI 3.0 differs from FMI 2.0");
            }
        }
    }
    // the region run's paper evaluations are at the system's place, not at the region's
    let home = d.path().join("home");
    train(&home, &fmu("ArmPlant"), &["--eval-places", &place]);
    let b = |dir: &Path| EvalFile::read(dir).unwrap().present()["before"].clone();
    assert_eq!(b(&d.path().join("region2")), b(&home));
    assert_ne!(b(&home), b(&moved));
    // a one-place run evaluated elsewhere: its own place is the one trained on
    let pf = PlacesFile::read(&home).unwrap();
    assert!(pf.region.is_none() && pf.places.len() == 1 && !pf.places[0].trained);
    assert!((pf.places[0].distance_m - (PLACE.0 - DEFAULT_CUP.0).hypot(PLACE.1 - DEFAULT_CUP.1)).abs() < 1e-9);
    assert!(!home.join("trial_places.csv").exists());
}

/// A substitute plant of the contract (ArmPlantAnalytic, on the stated system): the place
/// reaches it through the contract's `cup_x`, `cup_y` as it reaches ArmPlant.
#[test]
fn a_substitute_plant_trains_at_the_regions_place() {
    let d = tempfile::tempdir().unwrap();
    let stated = stated_system();
    let sys = stated.to_str().unwrap();
    let plant = fmu("ArmPlantAnalytic");
    let (x, y) = (format!("plant.cup_x={}", PLACE.0), format!("plant.cup_y={}", PLACE.1));
    let place = format!("places:{},{}", PLACE.0, PLACE.1);
    let (moved, region) = (d.path().join("moved"), d.path().join("region"));
    train(&moved, &plant, &["--system", sys, "--set", &x, "--set", &y]);
    train(&region, &plant, &["--system", sys, "--cup-region", &place, "--eval-places", &place]);
    assert_eq!(read(&region, "trials.csv"), read(&moved, "trials.csv"));
    let pf = PlacesFile::read(&region).unwrap();
    let want = &EvalFile::read(&moved).unwrap().present()["trained"];
    assert_eq!(pf.places[0].after.mean_time_s, Some(want.mean_time_s));
}

/// Several places: the draws cover them, the same seed gives the same files, and `--resume`
/// from the run's last checkpoint (mid-run) recomputes the rest to the same files.
#[test]
fn a_region_run_is_deterministic_and_resumes_to_the_same_files() {
    let d = tempfile::tempdir().unwrap();
    let args = [
        "--cup-region",
        "places:-0.06,0.33;0,0.36",
        "--eval-places",
        "places:-0.06,0.33;-0.03,0.345",
        "--checkpoint-every",
        "1500",
    ];
    let (a, b) = (d.path().join("a"), d.path().join("b"));
    train(&a, &fmu("ArmPlant"), &args);
    train(&b, &fmu("ArmPlant"), &args);
    let files = ["trials.csv", "trial_places.csv", "eval.json", "places.json", "places.csv", "learner_state.bin"];
    for f in files {
        assert_eq!(read(&a, f), read(&b, f), "{f}: the same seed");
    }
    let places = String::from_utf8(read(&a, "trial_places.csv")).unwrap();
    for p in ["-0.06,0.33", "0,0.36"] {
        assert!(places.lines().any(|l| l.ends_with(p)), "{p} drawn");
    }
    let pf = PlacesFile::read(&a).unwrap();
    assert_eq!(pf.places.iter().map(|p| p.trained).collect::<Vec<_>>(), [true, false]);
    assert_eq!((pf.trained_places.places, pf.held_out_places.places), (1, 1));
    // resume from the last checkpoint, which lies before the end
    let ck = reach::protocol::checkpoint::decode_checkpoint(&a.join("checkpoint.bin")).unwrap().0;
    let at = ck["progress"]["cycles_done"].as_u64().unwrap();
    assert!(at > 0 && at < 8000, "the last checkpoint at cycle {at}");
    assert!(ck["progress"]["place_word_pos"].as_str().is_some());
    let o = reach().args(["train", "--quiet", "--no-report", "--resume"]).arg(&a).output().unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    for f in files {
        assert_eq!(read(&a, f), read(&b, f), "{f} after --resume");
    }
}

/// A place the plant cannot train at is refused before anything runs, naming it: where the
/// hand cannot reach the handle, where the plant refuses the cup (no place of this plant has no
/// valid start at all: that refusal is unit-tested, `places::place_fault`); malformed regions
/// and places off the table are usage errors naming the argument.
#[test]
fn bad_places_are_refused_naming_them() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("far");
    let o = run(&[
        "train",
        "--quiet",
        "--cycles",
        "100",
        "--cup-region",
        "places:0,0.3;0,0.6",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_fails(&o, &["--cup-region places:0,0.3;0,0.6", "at (0, 0.6) m the hand cannot reach the handle"]);
    assert!(!stderr(&o).contains("(0, 0.3)"), "only the bad place is named: {}", stderr(&o));
    assert!(!out.exists(), "nothing was written");
    // a place the plant itself refuses (the cup over the shoulder): its error, naming the place
    let o =
        run(&["train", "--quiet", "--cycles", "100", "--cup-region", "places:0,0.02", "--out", out.to_str().unwrap()]);
    assert_fails(&o, &["--cup-region places:0,0.02: the cup at (0, 0.02) m", "the cup must not contain the shoulder"]);
    assert!(!out.exists(), "nothing was written");
    for (arg, why) in [
        ("disc:0,0.3", "a disc is X,Y,R"),
        ("places:0,3", "off the table"),
        ("ring:0,0.3,0.1", "unknown kind 'ring'"),
        ("disc:0,0.3,0", "radius must be positive"),
    ] {
        let o = run(&["train", "--cycles", "100", "--cup-region", arg, "--out", d.path().join("x").to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(2), "{arg}: a usage error");
        let e = stderr(&o);
        assert!(e.contains(arg) && e.contains(why), "{arg}: {e}");
        assert!(!e.contains("panicked"), "{e}");
    }
    let o = run(&["train", "--eval-places", "grid:0,0.3,0.1,0.4,0,3", "--out", d.path().join("y").to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("whole numbers"), "{}", stderr(&o));
    let o = run(&["train", "--resume", d.path().to_str().unwrap(), "--cup-region", "places:0,0.3"]);
    assert_eq!(o.status.code(), Some(2), "--resume takes no run options");
}

/// `reach sweep --grid "cup_region=none|places:..."`: one setting per region (`none`: the
/// system's place), each run with its evaluation over places, and places.md / places_summary.csv
/// over the settings; a bad region in the grid is refused before any run.
#[test]
fn a_sweep_grids_over_cup_regions() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("sweep");
    let o = run(&[
        "sweep",
        "--quiet",
        "--grid",
        "cup_region=none|places:-0.06,0.36",
        "--seeds",
        "1",
        "--cycles",
        "1500",
        "--eval-places",
        "places:-0.06,0.36",
        "--threads",
        "2",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let sum = std::fs::read_to_string(out.join("places_summary.csv")).unwrap();
    let lines: Vec<&str> = sum.lines().collect();
    assert_eq!(lines.len(), 3, "{sum}");
    assert!(
        lines[1].starts_with("\"cup_region=none\",1,") && lines[2].starts_with("\"cup_region=places:-0.06,0.36\",1,")
    );
    assert!(std::fs::read_to_string(out.join("sweep.md")).unwrap().contains("places.md"));
    assert!(out.join("places.md").is_file() && out.join("places.png").is_file());
    let runs: Vec<PathBuf> = std::fs::read_dir(out.join("runs")).unwrap().map(|e| e.unwrap().path()).collect();
    let mut trained = Vec::new();
    for r in &runs {
        let pf = PlacesFile::read(&r.join("seed-1")).unwrap();
        trained.push(pf.places[0].trained);
    }
    trained.sort();
    assert_eq!(trained, [false, true], "held out by the one-place run, trained on by the region's");
    let o = run(&[
        "sweep",
        "--grid",
        "cup_region=places:0,0.6",
        "--seeds",
        "1",
        "--cycles",
        "100",
        "--out",
        d.path().join("bad").to_str().unwrap(),
    ]);
    assert_fails(&o, &["at (0, 0.6) m the hand cannot reach the handle"]);
    assert!(!d.path().join("bad").join("runs").exists());
}
