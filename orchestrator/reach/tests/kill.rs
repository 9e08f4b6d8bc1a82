//! Killed runs (issue #8): `reach train` killed with SIGKILL at pseudo-random moments,
//! once inside a checkpoint write, and resumed after each kill, ends with the results of
//! an uninterrupted run; a truncated, corrupt or missing `checkpoint.bin` is reported and
//! `checkpoint.prev.bin` is used; with neither usable, resume fails clearly.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Child, Stdio};
use std::sync::OnceLock;
use std::time::{Duration, Instant};

use common::*;
use reach::protocol::checkpoint::{decode_checkpoint, CHECKPOINT, CHECKPOINT_PREV, TEST_CHECKPOINT_DELAY_ENV};

const SEED: &str = "11";
const TMP: &str = ".checkpoint.bin.tmp";
const DEADLINE: Duration = Duration::from_secs(300);

/// Every result file of a run; summary.json is compared without its timings.
const RESULTS: &[&str] = &[
    "run.json",
    "trials.csv",
    "trace.csv",
    "eval.json",
    "eval_before.csv",
    "eval_after_3_contacts.csv",
    "eval_trained.csv",
    "learner_before.bin",
    "learner_before.json",
    "learner_after_3_contacts.bin",
    "learner_after_3_contacts.json",
    "learner_state.bin",
    "learner_state.json",
    "checkpoint.bin",
];

fn kill_train_args(out: &Path) -> Vec<String> {
    train_args(out, &["--no-report", "--cycles", "20000", "--seed", SEED, "--checkpoint-every", "2000", "--trace"])
}

fn resume_args(dir: &Path) -> Vec<String> {
    ["train", "--quiet", "--no-report", "--resume", dir.to_str().unwrap()].iter().map(|s| s.to_string()).collect()
}

/// The uninterrupted run, shared by the tests of this file.
fn reference() -> &'static Path {
    static REF: OnceLock<(tempfile::TempDir, PathBuf)> = OnceLock::new();
    let (_, p) = REF.get_or_init(|| {
        let d = tempfile::tempdir().unwrap();
        let out = d.path().join("reference");
        let t0 = Instant::now();
        let o = reach().args(kill_train_args(&out)).env_remove(TEST_CHECKPOINT_DELAY_ENV).output().unwrap();
        assert!(o.status.success(), "reference run failed:\n{}", stderr(&o));
        eprintln!("reference run: {:.1} s", t0.elapsed().as_secs_f64());
        (d, out)
    });
    p
}

fn summary_without_timings(dir: &Path) -> serde_json::Value {
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    for k in ["elapsed_s", "evaluation_s", "cycles_per_s"] {
        assert!(v.as_object_mut().unwrap().remove(k).is_some(), "{k}");
    }
    v
}

fn assert_same_results(reference: &Path, dir: &Path) {
    for name in RESULTS {
        let a = reference.join(name);
        let b = dir.join(name);
        if !a.exists() {
            assert!(!b.exists(), "{name} exists in {} only", dir.display());
            continue;
        }
        let x = std::fs::read(&a).unwrap();
        let y = std::fs::read(&b).unwrap_or_else(|e| panic!("{}: {e}", b.display()));
        assert!(x == y, "{name} differs from the uninterrupted run");
    }
    assert_eq!(summary_without_timings(reference), summary_without_timings(dir));
}

/// SplitMix64: the kill delays from a fixed seed.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    fn ms(&mut self, lo: u64, hi: u64) -> Duration {
        Duration::from_millis(lo + self.next() % (hi - lo))
    }
}

fn cycles_of(ck: &Path) -> u64 {
    let (h, _) = decode_checkpoint(ck).unwrap_or_else(|e| panic!("{e:#}"));
    h["progress"]["cycles_done"].as_u64().unwrap()
}

/// Poll until `cond` holds; false if the child exited first.
fn wait_for(child: &mut Child, t0: Instant, mut cond: impl FnMut() -> bool) -> bool {
    loop {
        if cond() {
            return true;
        }
        if child.try_wait().unwrap().is_some() {
            return false;
        }
        assert!(t0.elapsed() < DEADLINE, "test took more than {DEADLINE:?}");
        std::thread::sleep(Duration::from_millis(2));
    }
}

/// Sleep `d` unless the child exits first; true if it is still running.
fn sleep_alive(child: &mut Child, d: Duration) -> bool {
    let end = Instant::now() + d;
    while Instant::now() < end {
        if child.try_wait().unwrap().is_some() {
            return false;
        }
        std::thread::sleep(Duration::from_millis(5).min(end - Instant::now()));
    }
    child.try_wait().unwrap().is_none()
}

#[test]
fn sigkill_at_random_moments_then_resume_gives_identical_results() {
    let d = tempfile::tempdir().unwrap();
    let dir = d.path().join("killed");
    let ck = dir.join(CHECKPOINT);
    let prev = dir.join(CHECKPOINT_PREV);
    let t0 = Instant::now();
    let mut rng = Rng(0x2010_0008);
    let mut log = Vec::new();
    let mut during_write = false;
    const ROUNDS: usize = 6;
    let ckr = &ck;
    // (polled every 2 ms, but decoded only when the file changed)
    let progress = |min: u64| {
        let mut seen = None;
        move || {
            let Ok(m) = std::fs::metadata(ckr).and_then(|m| m.modified()) else {
                return false;
            };
            if seen == Some(m) {
                return false;
            }
            seen = Some(m);
            cycles_of(ckr) >= min
        }
    };
    // Round 0: a fresh run, killed soon after its first checkpoint (cycle 0), usually in
    // the first evaluation; rounds 1 and 3: resumed, killed mid-training, shortly after
    // a checkpoint past a random cycle; round 2: resumed with the slow-checkpoint hook,
    // killed inside its first checkpoint write; round 4: killed at a random delay after
    // its start; round 5: killed after the last checkpoint (end of training, final
    // evaluation or result files). Rounds 4 and 5 may finish before their kill.
    for round in 0..ROUNDS {
        let hook = round == 2;
        let mut cmd = reach();
        cmd.args(if round == 0 { kill_train_args(&dir) } else { resume_args(&dir) });
        cmd.stdout(Stdio::null()).stderr(Stdio::piped());
        if hook {
            cmd.env(TEST_CHECKPOINT_DELAY_ENV, "150");
            // A temp file left by the previous kill would look like this run's write.
            let _ = std::fs::remove_file(dir.join(TMP));
        } else {
            cmd.env_remove(TEST_CHECKPOINT_DELAY_ENV);
        }
        let at = if round > 0 { cycles_of(&ck) } else { 0 };
        let mut child = cmd.spawn().unwrap();
        let alive = match round {
            // Before its first checkpoint a run cannot be resumed: start counting there.
            // (a short delay: on a fast machine 1.5 s covered most of the 20,000 cycles, and the
            // later rounds found no checkpoint write left to kill)
            0 => wait_for(&mut child, t0, progress(0)) && sleep_alive(&mut child, rng.ms(20, 300)),
            1 | 3 => {
                // past the cycle it resumed at, so that round 2 and 3 have checkpoints ahead
                let min = (if round == 1 { 3000 } else { 9000 } + rng.next() % 4000).max(at + 2000);
                wait_for(&mut child, t0, progress(min)) && sleep_alive(&mut child, rng.ms(0, 150))
            }
            // The temp file appears at the start of the write; the write then lasts
            // 4 x 150 ms (chunks) + 150 ms (before the rename).
            2 => wait_for(&mut child, t0, || dir.join(TMP).is_file()) && sleep_alive(&mut child, rng.ms(0, 700)),
            4 => sleep_alive(&mut child, rng.ms(200, 1500)),
            _ => wait_for(&mut child, t0, progress(18_000)) && sleep_alive(&mut child, rng.ms(100, 1500)),
        };
        if !alive {
            let o = child.wait_with_output().unwrap();
            assert!(o.status.success(), "round {round} failed:\n{}", stderr(&o));
            assert!(round >= 4, "round {round} ended before its kill (it resumed at cycle {at}; {log:?})");
            log.push(format!("round {round}: finished before the kill"));
            break;
        }
        child.kill().unwrap(); // SIGKILL
        let o = child.wait_with_output().unwrap();
        assert!(!o.status.success());
        let e = stderr(&o);
        assert!(!e.contains("panicked"), "round {round}:\n{e}");
        if hook {
            assert!(dir.join(TMP).is_file(), "the kill missed the checkpoint write");
            during_write = true;
        }
        // At every instant there is a good checkpoint, and the previous one is good too.
        let now = cycles_of(&ck);
        if prev.is_file() {
            assert!(cycles_of(&prev) <= now);
        }
        log.push(format!(
            "round {round}: started at cycle {at}, killed{}; checkpoint now at cycle {now}{}",
            if hook { " inside a checkpoint write" } else { "" },
            if dir.join("eval.json").exists() { ", eval.json written" } else { "" }
        ));
    }
    let o = reach().args(resume_args(&dir)).env_remove(TEST_CHECKPOINT_DELAY_ENV).output().unwrap();
    assert!(o.status.success(), "final resume failed:\n{}", stderr(&o));
    eprintln!("{}", log.join("\n"));
    assert!(during_write, "{}", log.join("\n"));
    let kills = log.iter().filter(|l| l.contains("killed")).count();
    assert!(kills >= 4, "too few kills:\n{}", log.join("\n"));
    assert_same_results(reference(), &dir);
}

fn copy_run(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        std::fs::copy(e.path(), to.join(e.file_name())).unwrap();
    }
}

/// Resume a copy of the reference run after `damage`; returns the process output.
fn resume_damaged(name: &str, damage: impl FnOnce(&Path)) -> (PathBuf, std::process::Output) {
    static TMP_ROOT: OnceLock<tempfile::TempDir> = OnceLock::new();
    let root = TMP_ROOT.get_or_init(|| tempfile::tempdir().unwrap());
    let dir = root.path().join(name);
    copy_run(reference(), &dir);
    damage(&dir);
    let o = reach().args(resume_args(&dir)).env_remove(TEST_CHECKPOINT_DELAY_ENV).output().unwrap();
    (dir, o)
}

#[test]
fn damaged_checkpoint_falls_back_to_the_previous_one() {
    let r = reference();
    let (cur_c, prev_c) = (cycles_of(&r.join(CHECKPOINT)), cycles_of(&r.join(CHECKPOINT_PREV)));
    assert!(prev_c < cur_c, "{prev_c} {cur_c}");
    let check = |dir: &Path, o: &std::process::Output, fault: &str| {
        let e = stderr(o);
        assert!(o.status.success(), "resume failed:\n{e}");
        assert!(!e.contains("panicked"), "{e}");
        assert!(e.contains(fault), "stderr lacks {fault:?}:\n{e}");
        assert!(e.contains("resuming from the previous checkpoint"), "{e}");
        assert!(e.contains(CHECKPOINT_PREV), "{e}");
        assert!(e.contains(&format!("(cycle {prev_c})")), "{e}");
        assert_same_results(r, dir);
    };

    // truncated to half its length
    let (dir, o) = resume_damaged("truncated", |d| {
        let p = d.join(CHECKPOINT);
        let n = std::fs::metadata(&p).unwrap().len();
        std::fs::OpenOptions::new().write(true).open(&p).unwrap().set_len(n / 2).unwrap();
    });
    check(&dir, &o, "checkpoint.bin is truncated");

    // one digit of the JSON header changed: lengths and JSON stay valid, only the
    // file checksum can tell
    let (dir, o) = resume_damaged("header", |d| {
        let p = d.join(CHECKPOINT);
        let mut b = std::fs::read(&p).unwrap();
        let key = b"\"cycles_done\": ";
        let at = b.windows(key.len()).position(|w| w == key).unwrap() + key.len();
        assert!(b[at].is_ascii_digit());
        b[at] = if b[at] == b'9' { b'1' } else { b[at] + 1 };
        std::fs::write(&p, b).unwrap();
    });
    check(&dir, &o, "checkpoint.bin is corrupt (checksum mismatch");

    // missing
    let (dir, o) = resume_damaged("missing", |d| {
        std::fs::remove_file(d.join(CHECKPOINT)).unwrap();
    });
    check(&dir, &o, "checkpoint.bin is missing");

    // neither usable: a clear error naming both files and faults
    let (_, o) = resume_damaged("both", |d| {
        std::fs::write(d.join(CHECKPOINT), b"REACH-CHECKPOINT 2\n\x10").unwrap();
        let p = d.join(CHECKPOINT_PREV);
        let mut b = std::fs::read(&p).unwrap();
        let mid = b.len() / 2;
        b[mid] ^= 0x40;
        std::fs::write(&p, b).unwrap();
    });
    assert_fails(
        &o,
        &["no usable checkpoint", "checkpoint.bin is truncated", "checkpoint.prev.bin is corrupt (checksum mismatch"],
    );
}

/// Killed after creating its folder but before the cycle-0 checkpoint: only `run.json`
/// (written atomically first) and the empty result files exist. `--resume` starts the run
/// again with the recorded settings and gets the uninterrupted run's results.
#[test]
fn killed_before_the_first_checkpoint_resumes_from_cycle_zero() {
    let r = reference();
    let (dir, o) = resume_damaged("before-first-checkpoint", |d| {
        for e in std::fs::read_dir(d).unwrap() {
            let p = e.unwrap().path();
            if p.file_name().unwrap() != "run.json" {
                std::fs::remove_file(&p).unwrap();
            }
        }
        std::fs::write(d.join("trials.csv"), b"").unwrap();
    });
    let e = stderr(&o);
    assert!(o.status.success(), "resume failed:\n{e}");
    assert!(e.contains("has no checkpoint") && e.contains("starting it again from cycle 0"), "{e}");
    assert_same_results(r, &dir);
}
