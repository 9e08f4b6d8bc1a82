//! `reach dynamics`: the saved learners of a run measured through FMI (design.md section 4,
//! `dynamics.csv`), on the default plant, for a run from scratch and for one continued from a
//! trained learner (`--init-learner`, the detour experiment's continuation).

mod common;

use common::*;

fn rows(dir: &std::path::Path) -> (Vec<String>, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(dir.join("dynamics.csv")).unwrap();
    let mut l = text.lines();
    let h: Vec<String> = l.next().unwrap().split(',').map(String::from).collect();
    (h, l.map(|r| r.split(',').map(String::from).collect()).collect())
}

fn dynamics_ok(dir: &std::path::Path) {
    let o = run(&["dynamics", "--quiet", dir.to_str().unwrap()]);
    assert!(o.status.success(), "reach dynamics failed:\n{}", stderr(&o));
}

#[test]
fn dynamics_measures_every_saved_learner_of_a_run_and_of_its_continuation() {
    let d = tempfile::tempdir().unwrap();
    let first = d.path().join("first");
    train_ok(&first, &["--cycles", "3000", "--seed", "3", "--snapshot-every", "1000", "--no-report"]);
    dynamics_ok(&first);
    let (h, r) = rows(&first);
    let col = |name: &str| h.iter().position(|c| c == name).unwrap_or_else(|| panic!("no column {name}"));
    // before, the snapshots after 1000 and 2000 cycles (at the first trial end after each), trained
    assert!(r.len() >= 3, "{} rows", r.len());
    let cycles: Vec<u64> = r.iter().map(|x| x[col("cycle")].parse().unwrap()).collect();
    assert_eq!(cycles[0], 0);
    assert!(cycles.windows(2).all(|w| w[0] < w[1]), "cycles {cycles:?}");
    // the untrained critic's weights are all 0 (critic_weight_start): its value is 0 everywhere
    assert_eq!(r[0][col("value_mean")].parse::<f64>().unwrap(), 0.0);
    assert_eq!(r[0][col("value_max")].parse::<f64>().unwrap(), 0.0);
    for x in &r {
        let hits: u32 = x[col("eval_cup_hits")].parse().unwrap();
        let timeouts: u32 = x[col("eval_timeouts")].parse().unwrap();
        let t: f64 = x[col("eval_time_s")].parse().unwrap();
        assert!(hits <= 64 && timeouts <= 64 && t > 0.0 && t <= 6.0, "{x:?}");
        // the default plant has the cup's parameters: the world check counts the detours
        assert!(!x[col("eval_detours")].is_empty(), "{x:?}");
    }
    assert!(first.join("dynamics.png").is_file() && first.join("dynamics.svg").is_file());

    // continued from the trained learner: its first row is that learner (the values the critic
    // learned are no longer all 0)
    let next = d.path().join("next");
    let init = first.join("learner_state.bin");
    train_ok(
        &next,
        &[
            "--cycles",
            "2000",
            "--seed",
            "3",
            "--snapshot-every",
            "1000",
            "--no-report",
            "--init-learner",
            init.to_str().unwrap(),
            "--ability-start",
            "0.9",
            "--ability-end",
            "0.9",
        ],
    );
    dynamics_ok(&next);
    let (_, r2) = rows(&next);
    assert!(r2.len() >= 2);
    assert_ne!(r2[0][col("value_max")].parse::<f64>().unwrap(), 0.0, "the continuation starts from the trained critic");
}
