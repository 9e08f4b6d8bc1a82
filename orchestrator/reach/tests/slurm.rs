//! `reach sweep --backend slurm --submit` on a real single-node Slurm cluster that this
//! test starts (tests/slurm/cluster.sh: munged, slurmctld, slurmd with a configuration in
//! a temporary folder) and stops: the collected sweep.csv equals the local backend's
//! (wall_s aside). The daemons need root; without root (or without Slurm installed) the
//! test says why it skips, and fails instead in strict mode (CI).

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

use common::*;

struct Cluster {
    dir: PathBuf,
    script: PathBuf,
}

impl Cluster {
    /// Start the cluster; `None` (after the skip note) when it cannot run here.
    fn start(dir: &Path) -> Option<Cluster> {
        let script = repo_root().join("tests/slurm/cluster.sh");
        let o = Command::new(&script).arg("start").arg(dir).output().expect("cannot run cluster.sh");
        match o.status.code() {
            Some(0) => Some(Cluster { dir: dir.to_owned(), script }),
            Some(77) | Some(78) => {
                missing_tool("a Slurm cluster", String::from_utf8_lossy(&o.stderr).trim());
                None
            }
            _ => panic!(
                "cluster.sh start failed:\n{}\n{}",
                String::from_utf8_lossy(&o.stdout),
                String::from_utf8_lossy(&o.stderr)
            ),
        }
    }

    fn conf(&self) -> PathBuf {
        self.dir.join("slurm.conf")
    }
}

impl Drop for Cluster {
    fn drop(&mut self) {
        let _ = Command::new(&self.script).arg("stop").arg(&self.dir).status();
    }
}

fn sweep_csv_without_wall(dir: &Path) -> Vec<String> {
    let text = std::fs::read_to_string(dir.join("sweep.csv")).unwrap();
    let head: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    let w = head.iter().position(|h| *h == "wall_s").unwrap();
    text.lines()
        .map(|l| {
            let mut c: Vec<&str> = l.split(',').collect();
            c.remove(w);
            c.join(",")
        })
        .collect()
}

#[test]
fn slurm_backend_gives_the_local_backends_table() {
    let d = tempfile::tempdir().unwrap();
    let Some(cluster) = Cluster::start(&d.path().join("cluster")) else { return };
    let common_args = |out: &Path| -> Vec<String> {
        let mut a: Vec<String> =
            ["sweep", "--quiet", "--grid", "plant.kp=700,800", "--seeds", "2", "--cycles", "2000", "--plant"]
                .map(String::from)
                .to_vec();
        a.push(fmu("ArmPlant").display().to_string());
        a.push("--learner".into());
        a.push(fmu("ReachLearner").display().to_string());
        a.push("--out".into());
        a.push(out.display().to_string());
        a
    };
    let local = d.path().join("A");
    let o = reach().args(common_args(&local)).output().unwrap();
    assert!(o.status.success(), "{}", stderr(&o));

    let b = d.path().join("B");
    let t0 = Instant::now();
    // 4 runs, at most 3 array tasks: chunks of 2.
    let o = reach()
        .args(common_args(&b))
        .args(["--backend", "slurm", "--submit", "--max-array", "3"])
        .env("SLURM_CONF", cluster.conf())
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains("submitted job "), "{out}");
    let script = std::fs::read_to_string(b.join("slurm/sweep.sbatch")).unwrap();
    assert!(script.contains("#SBATCH --array=0-1\n"), "{script}");
    // Collecting before the tasks are done lists what is missing.
    let early = reach().args(["sweep", "--collect"]).arg(&b).output().unwrap();
    if !early.status.success() {
        assert!(stderr(&early).contains("did not run") && stderr(&early).contains("task-"), "{}", stderr(&early));
    }
    loop {
        let q = Command::new("squeue").args(["-h", "-o", "%i"]).env("SLURM_CONF", cluster.conf()).output().unwrap();
        if String::from_utf8_lossy(&q.stdout).trim().is_empty() {
            break;
        }
        assert!(t0.elapsed() < Duration::from_secs(600), "the array did not finish in 10 minutes");
        std::thread::sleep(Duration::from_millis(500));
    }
    eprintln!("slurm array: {:.1} s", t0.elapsed().as_secs_f64());
    let o = reach().args(["sweep", "--quiet", "--collect"]).arg(&b).output().unwrap();
    assert!(
        o.status.success(),
        "{}\n{}",
        stderr(&o),
        std::fs::read_to_string(b.join("slurm/task-0.log")).unwrap_or_default()
    );
    assert_eq!(sweep_csv_without_wall(&b), sweep_csv_without_wall(&local));
    for k in 0..2 {
        let log = std::fs::read_to_string(b.join(format!("slurm/task-{k}.log"))).unwrap();
        assert_eq!(log.matches(": ok in ").count(), 2, "task {k}:\n{log}");
    }
}
