//! End to end through the built FMUs (target/fmu, see tests/common): a short training
//! run, its invariants, determinism, and resume after SIGKILL.

mod common;

use std::path::Path;
use std::time::{Duration, Instant};

use common::*;

const N: u64 = 20_000;

struct Trial {
    cycles: u32,
    reached: bool,
}

fn trials(dir: &Path) -> Vec<Trial> {
    let text = std::fs::read_to_string(dir.join("trials.csv")).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next().unwrap(), "trial,start_shoulder,start_elbow,cycles,reached,cup_hit");
    lines
        .enumerate()
        .map(|(i, l)| {
            let f: Vec<&str> = l.split(',').collect();
            assert_eq!(f.len(), 6, "{l}");
            assert_eq!(f[0].parse::<usize>().unwrap(), i + 1);
            let s: f64 = f[1].parse().unwrap();
            let e: f64 = f[2].parse().unwrap();
            assert!((0.0..=180.0).contains(&s) && (0.0..=160.0).contains(&e), "{l}");
            Trial { cycles: f[3].parse().unwrap(), reached: f[4] == "1" }
        })
        .collect()
}

fn json(p: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
}

fn train(out: &Path, seed: &str, extra: &[&str]) {
    let mut args = vec!["--cycles", "20000", "--seed", seed, "--checkpoint-every", "3000", "--trace"];
    args.extend_from_slice(extra);
    train_ok(out, &args);
}

fn check_invariants(dir: &Path) {
    let t = trials(dir);
    assert!(!t.is_empty());
    // trials never exceed 600 cycles, and cycles add up
    assert!(t.iter().all(|t| t.cycles <= 600));
    assert_eq!(t.iter().map(|t| t.cycles as u64).sum::<u64>(), N);
    // a trial ends on contact or timeout (only the last one may be cut by the budget)
    for x in &t[..t.len() - 1] {
        assert!(x.reached || x.cycles == 600);
        assert!(x.cycles >= 1);
    }

    // trace: one line per cycle; ability schedule; rewards only on handle contact, and
    // only on a trial's last cycle
    let text = std::fs::read_to_string(dir.join("trace.csv")).unwrap();
    let rows: Vec<Vec<f64>> =
        text.lines().skip(1).map(|l| l.split(',').map(|x| x.parse::<f64>().unwrap()).collect()).collect();
    assert_eq!(rows.len() as u64, N);
    let mut per_trial = vec![0u32; t.len() + 1];
    for (i, r) in rows.iter().enumerate() {
        let cycle = r[0] as u64;
        assert_eq!(cycle, i as u64 + 1);
        let ability = 0.1 + 0.8 * (cycle - 1) as f64 / N as f64;
        assert!((r[2] - ability).abs() < 1e-12, "ability {} at cycle {cycle}", r[2]);
        assert_eq!(r[3] == 1.0, r[4] == 1.0, "reward vs handle_contact at cycle {cycle}");
        assert!(r[3] == 0.0 || r[3] == 1.0);
        per_trial[r[1] as usize] += 1;
    }
    let mut k = 0;
    for (i, x) in t.iter().enumerate() {
        assert_eq!(per_trial[i + 1], x.cycles, "trace lines of trial {}", i + 1);
        let last = &rows[k + x.cycles as usize - 1];
        for r in &rows[k..k + x.cycles as usize - 1] {
            assert_eq!(r[3], 0.0, "reward before the end of trial {}", i + 1);
        }
        assert_eq!(last[3] == 1.0, x.reached, "trial {}", i + 1);
        k += x.cycles as usize;
    }

    // evaluation: 64 grid postures, shoulder-major cell centres
    let ev = json(&dir.join("eval.json"));
    let conds = ev["conditions"].as_object().unwrap();
    let contacts = t.iter().filter(|t| t.reached).count();
    for name in ["before", "after_3_contacts", "trained"] {
        let c = &conds[name];
        if name == "after_3_contacts" && contacts < 3 {
            assert!(c.is_null());
            continue;
        }
        let tr = c["trials"].as_array().unwrap();
        assert_eq!(tr.len(), 64, "{name}");
        for (k, x) in tr.iter().enumerate() {
            let (i, j) = (k / 8, k % 8);
            let s = (i as f64 + 0.5) * 180.0 / 8.0;
            let e = (j as f64 + 0.5) * 160.0 / 8.0;
            assert!((x["start_shoulder"].as_f64().unwrap() - s).abs() < 1e-9);
            assert!((x["start_elbow"].as_f64().unwrap() - e).abs() < 1e-9);
            assert!(x["cycles"].as_u64().unwrap() <= 600);
        }
        let valid: Vec<&serde_json::Value> = tr.iter().filter(|x| x["valid"].as_bool().unwrap()).collect();
        assert_eq!(c["valid_postures"].as_u64().unwrap() as usize, valid.len());
        let mean = valid.iter().map(|x| x["cycles"].as_f64().unwrap() * 0.01).sum::<f64>() / valid.len() as f64;
        assert!((c["mean_time_s"].as_f64().unwrap() - mean).abs() < 1e-9);
        for x in &valid {
            let cy = x["cycles"].as_u64().unwrap();
            assert!(x["reached"].as_bool().unwrap() || cy == 600);
        }
        assert!(dir.join(format!("eval_{name}.csv")).is_file());
    }
    // the abilities of the evaluation moments
    let s = json(&dir.join("summary.json"));
    for e in s["evaluations"].as_array().unwrap() {
        let at = e["at_cycle"].as_f64().unwrap();
        let a = e["ability"].as_f64().unwrap();
        assert!((a - (0.1 + 0.8 * at / N as f64)).abs() < 1e-12);
        match e["condition"].as_str().unwrap() {
            "before" => assert_eq!(at, 0.0),
            "trained" => assert_eq!(at, N as f64),
            _ => {}
        }
    }
    assert_eq!(s["reward_without_handle_contact"].as_u64(), Some(0));
    assert_eq!(s["cycles"].as_u64(), Some(N));
}

fn same_file(a: &Path, b: &Path, name: &str) {
    let x = std::fs::read(a.join(name)).unwrap();
    let y = std::fs::read(b.join(name)).unwrap();
    assert!(x == y, "{name} differs between {} and {}", a.display(), b.display());
}

#[test]
fn training_invariants_determinism_and_resume() {
    let d = tempfile::tempdir().unwrap();
    let a = d.path().join("a");
    let a2 = d.path().join("a2");
    let b = d.path().join("b");

    train(&a, "7", &[]);
    check_invariants(&a);

    // same seed, same results
    train(&a2, "7", &[]);
    for f in ["trials.csv", "eval.json", "trace.csv", "eval_before.csv", "eval_trained.csv"] {
        same_file(&a, &a2, f);
    }

    // a run killed with SIGKILL part-way and resumed gives the same results
    let plant = fmu("ArmPlant");
    let learner = fmu("ReachLearner");
    let mut child = reach()
        .args([
            "train",
            "--quiet",
            "--cycles",
            "20000",
            "--seed",
            "7",
            "--checkpoint-every",
            "3000",
            "--trace",
            "--plant",
            plant.to_str().unwrap(),
            "--learner",
            learner.to_str().unwrap(),
            "--out",
            b.to_str().unwrap(),
        ])
        .spawn()
        .unwrap();
    let ck = b.join("checkpoint.bin");
    let t0 = Instant::now();
    loop {
        assert!(child.try_wait().unwrap().is_none(), "run finished before it could be killed");
        if ck.is_file() {
            if let Ok((h, _)) = reach::protocol::checkpoint::decode_checkpoint(&ck) {
                if h["progress"]["cycles_done"].as_u64().unwrap_or(0) >= 6000 {
                    break;
                }
            }
        }
        assert!(t0.elapsed() < Duration::from_secs(300), "no checkpoint after 300 s");
        std::thread::sleep(Duration::from_millis(20));
    }
    std::thread::sleep(Duration::from_millis(150)); // past the checkpoint, mid-trial
    assert!(child.try_wait().unwrap().is_none());
    child.kill().unwrap(); // SIGKILL
    child.wait().unwrap();
    assert!(!b.join("eval.json").exists());

    let o = run(&["train", "--quiet", "--resume", b.to_str().unwrap()]);
    assert!(o.status.success(), "resume failed:\n{}", stderr(&o));
    for f in ["trials.csv", "eval.json", "trace.csv", "eval_before.csv", "eval_trained.csv"] {
        same_file(&a, &b, f);
    }
    if a.join("eval_after_3_contacts.csv").is_file() {
        same_file(&a, &b, "eval_after_3_contacts.csv");
    }

    // another seed gives another run
    let c = d.path().join("c");
    train(&c, "8", &[]);
    let x = std::fs::read(a.join("trials.csv")).unwrap();
    let y = std::fs::read(c.join("trials.csv")).unwrap();
    assert_ne!(x, y);
}

#[test]
fn fixed_postures_and_evaluate() {
    let d = tempfile::tempdir().unwrap();
    let post = d.path().join("postures.csv");
    std::fs::write(&post, "start_shoulder,start_elbow\n30,40\n100,120\n60,20\n").unwrap();
    let out = d.path().join("p");
    train_ok(&out, &["--cycles", "5000", "--postures", post.to_str().unwrap()]);
    let text = std::fs::read_to_string(out.join("trials.csv")).unwrap();
    let starts: Vec<(f64, f64)> = text
        .lines()
        .skip(1)
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            (f[1].parse().unwrap(), f[2].parse().unwrap())
        })
        .collect();
    // in order, invalid ones skipped, at most three
    assert!(!starts.is_empty() && starts.len() <= 3);
    let given = [(30.0, 40.0), (100.0, 120.0), (60.0, 20.0)];
    let mut gi = 0;
    for s in &starts {
        while (given[gi].0 - s.0).abs() > 1e-9 || (given[gi].1 - s.1).abs() > 1e-9 {
            gi += 1;
        }
    }

    // reach evaluate of the saved state equals the run's own "trained" evaluation
    let (plant, learner) = (fmu("ArmPlant"), fmu("ReachLearner"));
    let ev = d.path().join("ev");
    let o = run(&[
        "evaluate",
        "--quiet",
        "--state",
        out.join("learner_state.bin").to_str().unwrap(),
        "--ability",
        "0.9",
        "--plant",
        plant.to_str().unwrap(),
        "--learner",
        learner.to_str().unwrap(),
        "--out",
        ev.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let mine = json(&ev.join("eval.json"));
    let theirs = json(&out.join("eval.json"));
    assert_eq!(mine["conditions"]["trained"], theirs["conditions"]["trained"]);
}
