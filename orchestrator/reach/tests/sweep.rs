//! `reach sweep` on this machine: the folder it writes, results equal to `reach train`
//! with the same settings, a killed sweep resuming to the same table, a different sweep
//! refused, and bad input refused before any run starts.

mod common;

use std::path::Path;
use std::process::Command;
use std::time::{Duration, Instant};

use common::*;

fn sweep_args(out: &Path, extra: &[&str]) -> Vec<String> {
    let mut a: Vec<String> = ["sweep", "--quiet", "--plant"].map(String::from).to_vec();
    a.push(fmu("ArmPlant").display().to_string());
    a.push("--learner".into());
    a.push(fmu("ReachLearner").display().to_string());
    a.push("--out".into());
    a.push(out.display().to_string());
    a.extend(extra.iter().map(|s| s.to_string()));
    a
}

/// sweep.csv without the wall_s column.
fn table(dir: &Path) -> Vec<Vec<String>> {
    let text = std::fs::read_to_string(dir.join("sweep.csv")).unwrap();
    let mut lines = text.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let w = head.iter().position(|h| *h == "wall_s").unwrap();
    std::iter::once(head.iter().map(|s| s.to_string()).collect::<Vec<_>>())
        .chain(lines.map(|l| l.split(',').map(str::to_owned).collect()))
        .map(|mut r: Vec<String>| {
            r.remove(w);
            r
        })
        .collect()
}

fn col(t: &[Vec<String>], name: &str) -> usize {
    t[0].iter().position(|h| h == name).unwrap_or_else(|| panic!("no column {name}"))
}

const GRID: [&str; 6] = ["--grid", "plant.kp=700,800", "--seeds", "2", "--cycles", "2000"];

#[test]
fn local_sweep_writes_its_folder_and_equals_train() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("A");
    let o = reach().args(sweep_args(&out, &GRID)).output().unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    for f in ["sweep.toml", "sweep.csv", "summary.csv", "sweep.md", "sweep.html", "sweep.png", "sweep.svg"] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    let t = table(&out);
    assert_eq!(t.len(), 5, "{t:?}");
    assert_eq!(&t[0][..3], ["setting", "plant.kp", "seed"]);
    assert_eq!(t[1][0], "plant.kp=700");
    let rows: Vec<(String, String)> = t[1..].iter().map(|r| (r[1].clone(), r[2].clone())).collect();
    assert_eq!(
        rows,
        [("700", "1"), ("700", "2"), ("800", "1"), ("800", "2")].map(|(a, b)| (a.to_owned(), b.to_owned()))
    );
    assert!(t[1..].iter().all(|r| r[col(&t, "status")] == "ok"), "{t:?}");
    // Each run equals `reach train` with the same settings and seed.
    let tr = d.path().join("train");
    train_ok(&tr, &["--no-report", "--cycles", "2000", "--seed", "2", "--set", "plant.kp=800"]);
    let run = out.join("runs/plant.kp=800/seed-2");
    for f in ["trials.csv", "eval.json"] {
        assert_eq!(std::fs::read(run.join(f)).unwrap(), std::fs::read(tr.join(f)).unwrap(), "{f}");
    }
    let ev: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(tr.join("eval.json")).unwrap()).unwrap();
    let before = ev["conditions"]["before"]["mean_time_s"].as_f64().unwrap();
    assert_eq!(t[4][col(&t, "before_s")].parse::<f64>().unwrap(), before);
    // summary.csv: the mean over the two seeds of each setting
    let s = std::fs::read_to_string(out.join("summary.csv")).unwrap();
    let lines: Vec<Vec<&str>> = s.lines().map(|l| l.split(',').collect()).collect();
    let m = lines[0].iter().position(|h| *h == "before_s_mean").unwrap();
    let want = (t[3][col(&t, "before_s")].parse::<f64>().unwrap() + before) / 2.0;
    assert!((lines[2][m].parse::<f64>().unwrap() - want).abs() < 1e-12, "{s}");
    assert_eq!((lines[0][2], lines[2][2]), ("n", "2"));
    // The same command again has nothing to do; another grid in the folder is refused.
    let t0 = Instant::now();
    let o = reach().args(sweep_args(&out, &GRID)).output().unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(t0.elapsed() < Duration::from_secs(5), "a finished sweep ran again");
    let mut other = GRID.to_vec();
    other[1] = "plant.kp=700,900";
    assert_fails(
        &reach().args(sweep_args(&out, &other)).output().unwrap(),
        &["holds another sweep", "grid: plant.kp=700,900 here, plant.kp=700,800 in the folder"],
    );
}

#[test]
fn a_killed_sweep_resumes_to_the_same_table() {
    let d = tempfile::tempdir().unwrap();
    let args = ["--grid", "learner.eta=0.04,0.06", "--seeds", "2", "--cycles", "12000", "--threads", "1"];
    let full = d.path().join("full");
    let o = reach().args(sweep_args(&full, &args)).output().unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let killed = d.path().join("killed");
    let mut kills = 0;
    for round in 0..20 {
        let mut child = Command::new(env!("CARGO_BIN_EXE_reach"))
            .args(sweep_args(&killed, &args))
            .current_dir(repo_root())
            .spawn()
            .unwrap();
        std::thread::sleep(Duration::from_millis(900 + 300 * round));
        if child.try_wait().unwrap().is_none() {
            child.kill().unwrap();
            kills += 1;
        }
        child.wait().unwrap();
        if killed.join("sweep.csv").is_file() {
            break;
        }
    }
    assert!(kills >= 1, "the sweep was never killed");
    let o = reach().args(sweep_args(&killed, &args)).output().unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(table(&killed), table(&full));
}

#[test]
fn bad_sweeps_are_refused_before_any_run() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("bad");
    for (args, needles) in [
        (vec!["--grid", "plant.kpp=1,2", "--seeds", "1"], vec!["--grid plant.kpp", "has no variable 'kpp'"]),
        (vec!["--grid", "cupboard.kp=1", "--seeds", "1"], vec!["no component 'cupboard'"]),
        (vec!["--grid", "learner.eta=fast", "--seeds", "1"], vec!["learner.eta", "String value fast"]),
        (
            vec!["--grid", "learner.eta=20", "--seeds", "1"],
            vec!["learner.eta = 20 is outside its declared range [0, 10]"],
        ),
        (vec!["--grid", "plant.shoulder=1", "--seeds", "1"], vec!["plant.shoulder is output Real, not a parameter"]),
        (vec!["--grid", "plant.kp=1,1", "--seeds", "1"], vec!["the value 1 is repeated"]),
        (vec!["--grid", "plant.kp=1", "--grid", "plant.kp=2", "--seeds", "1"], vec!["two grids"]),
        (vec!["--grid", "plant.kp=1", "--seeds", "0"], vec!["--seeds must be at least 1"]),
        (vec!["--grid", "plant.kp=1"], vec!["needs --seeds"]),
        (vec!["--seeds", "1", "--submit"], vec!["--submit goes with --backend slurm"]),
    ] {
        let mut a = args.clone();
        a.extend(["--cycles", "100"]);
        let o = reach().args(sweep_args(&out, &a)).env("PATH", "/nonexistent").output().unwrap();
        assert_fails(&o, &needles);
        assert!(!out.exists(), "{args:?} wrote {}", out.display());
    }
    // a usage error: an empty grid value
    let o = reach().args(sweep_args(&out, &["--grid", "plant.kp=1,,2", "--seeds", "1"])).output().unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("an empty value"), "{}", stderr(&o));
    // --submit without sbatch on PATH
    let o = reach()
        .args(sweep_args(&out, &["--seeds", "1", "--backend", "slurm", "--submit"]))
        .env("PATH", "/nonexistent")
        .output()
        .unwrap();
    assert_fails(&o, &["sbatch is not on PATH"]);
    assert!(!out.exists());
}

#[test]
fn a_failing_run_is_recorded_and_the_others_go_on() {
    // finger_joints = 3 is refused by the plant at initialization (0, 1 or 4): those runs
    // fail, the others finish, the exit code is non-zero, sweep.csv says which and why.
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("f");
    let o = reach()
        .args(sweep_args(&out, &["--grid", "plant.finger_joints=1,3", "--seeds", "1", "--cycles", "300"]))
        .output()
        .unwrap();
    assert_fails(&o, &["1 run(s) failed", "plant.finger_joints=3 seed 1: failed"]);
    let t = table(&out);
    let (st, er) = (col(&t, "status"), col(&t, "error"));
    assert_eq!(t[1][st], "ok");
    assert_eq!(t[2][st], "failed");
    assert!(t[2][er].contains("finger_joints"), "{:?}", t[2]);
}

/// The screen (`reach sweep --screen`) measures what the full pipeline measures for the same
/// world and seed, without training: the untrained evaluation equals `reach train`'s
/// "before", Fig. 7 and the world check equal the training sweep's; it ranks the settings.
#[test]
fn the_screen_equals_the_pipeline_without_training() {
    let d = tempfile::tempdir().unwrap();
    let (scr, tr) = (d.path().join("screen"), d.path().join("train"));
    let grid = ["--grid", "plant.cup_x=0.0,-0.05", "--seeds", "2"];
    let o = reach().args(sweep_args(&scr, &[&grid[..], &["--screen"]].concat())).output().unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let o = reach().args(sweep_args(&tr, &[&grid[..], &["--cycles", "1000"]].concat())).output().unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let (s, t) = (table(&scr), table(&tr));
    assert_eq!(s.len(), 5);
    for name in [
        "before_s",
        "before_timeouts",
        "valid_postures",
        "c1",
        "forced_starts",
        "need_curve_starts",
        "segment_crosses_cup",
        "aim_cup_free",
        "aim_south",
        "fig7_cells_a01",
        "fig7_spread_ratio",
    ] {
        for k in 1..5 {
            assert_eq!(s[k][col(&s, name)], t[k][col(&t, name)], "{name}, row {k}");
            assert!(!s[k][col(&s, name)].is_empty(), "{name} measured");
        }
    }
    // not measured without training
    assert!(!s[0].contains(&"trained_s".to_owned()) && t[0].contains(&"trained_s".to_owned()));
    assert!(scr.join("runs/plant.cup_x=0.0/seed-1/screen.json").is_file());
    let ranking = std::fs::read_to_string(scr.join("ranking.csv")).unwrap();
    let lines: Vec<&str> = ranking.lines().collect();
    assert!(lines[0].starts_with("rank,setting,score,j_screen,C1,"), "{ranking}");
    assert_eq!(lines.len(), 3, "{ranking}");
    assert!(lines[1].starts_with("1,plant.cup_x=") && lines[2].starts_with("2,plant.cup_x="), "{ranking}");
    let score = |l: &str| l.split(',').nth(2).unwrap().parse::<f64>().unwrap();
    assert!(score(lines[1]) <= score(lines[2]));
}
