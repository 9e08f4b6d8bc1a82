//! Shared helpers of the integration tests: the built FMUs and the `reach` binary.
//!
//! The FMUs are the real ones from `target/fmu/` (`cargo fmu`). If one is missing, the
//! first test that needs it runs `cargo fmu` itself (CI runs it before `cargo test`);
//! if that fails the test fails with the build's output: these tests never pass
//! silently without FMUs.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::Mutex;

static BUILD: Mutex<bool> = Mutex::new(false);

pub fn repo_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap()
        .to_owned()
}

pub fn fmu_dir() -> PathBuf {
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| repo_root().join("target"));
    let target = if target.is_absolute() {
        target
    } else {
        repo_root().join(target)
    };
    target.join("fmu")
}

/// Path of a built FMU (`ArmPlant`, `ReachLearner`), building them if needed.
pub fn fmu(name: &str) -> PathBuf {
    let p = fmu_dir().join(format!("{name}.fmu"));
    let mut built = BUILD.lock().unwrap_or_else(|e| e.into_inner());
    if !p.is_file() && !*built {
        eprintln!("*** {} is missing: running `cargo fmu` ***", p.display());
        let out = Command::new(env!("CARGO"))
            .arg("fmu")
            .current_dir(repo_root())
            .output()
            .expect("cannot run cargo fmu");
        *built = true;
        assert!(
            out.status.success(),
            "`cargo fmu` failed:\n{}\n{}",
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        );
    }
    assert!(
        p.is_file(),
        "{} not found even after `cargo fmu`",
        p.display()
    );
    p
}

pub fn reach() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_reach"));
    c.current_dir(repo_root());
    c.env_remove("RUST_LOG");
    c
}

/// The arguments of `reach train --quiet` on the built FMUs into `out`, then `extra`.
pub fn train_args(out: &Path, extra: &[&str]) -> Vec<String> {
    let plant = fmu("ArmPlant");
    let learner = fmu("ReachLearner");
    let mut args: Vec<String> = ["train", "--quiet", "--plant"].map(String::from).to_vec();
    args.push(plant.display().to_string());
    args.push("--learner".into());
    args.push(learner.display().to_string());
    args.push("--out".into());
    args.push(out.display().to_string());
    args.extend(extra.iter().map(|s| s.to_string()));
    args
}

/// Run `reach train` (see [`train_args`]); fails the test with reach's stderr unless it
/// succeeds.
pub fn train_ok(out: &Path, extra: &[&str]) -> Output {
    let o = reach().args(train_args(out, extra)).output().expect("cannot run reach");
    assert!(o.status.success(), "reach train failed:\n{}", stderr(&o));
    o
}

/// Run reach with args; returns (status ok, stderr).
pub fn run(args: &[&str]) -> Output {
    reach().args(args).output().expect("cannot run reach")
}

pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// A failure: non-zero exit, a message containing every `needle`, and no panic.
pub fn assert_fails(o: &Output, needles: &[&str]) {
    let e = stderr(o);
    assert!(
        !o.status.success(),
        "expected failure, got success; stderr:\n{e}"
    );
    assert_eq!(o.status.code(), Some(1), "exit code; stderr:\n{e}");
    assert!(!e.contains("panicked"), "panic:\n{e}");
    assert!(!e.contains("RUST_BACKTRACE"), "panic:\n{e}");
    for n in needles {
        assert!(e.contains(n), "stderr lacks {n:?}:\n{e}");
    }
}

/// The Python for the fmpy cross-checks: `$REACH_PYTHON`, else the repository's
/// `.venv/bin/python`, else `python3`, if it can `import fmpy, numpy`. `None` (after a loud
/// `note` line on stderr) if it cannot; a set `REACH_PYTHON` that cannot is a test failure,
/// so CI (which sets it) never skips silently.
pub fn python_with_fmpy(note: &str) -> Option<String> {
    let explicit = std::env::var("REACH_PYTHON").ok().filter(|p| !p.is_empty());
    let venv = repo_root().join(".venv/bin/python");
    let py = explicit.clone().unwrap_or_else(|| {
        if venv.exists() {
            venv.to_string_lossy().into_owned()
        } else {
            "python3".into()
        }
    });
    let ok = Command::new(&py)
        .args(["-c", "import fmpy, numpy"])
        .output()
        .map(|o| o.status.success())
        .unwrap_or(false);
    if ok {
        Some(py)
    } else if explicit.is_some() {
        panic!("REACH_PYTHON={py} is set but cannot import fmpy and numpy");
    } else {
        eprintln!("\n*** fmpy and numpy are not importable by {py}: {note} ***\n");
        None
    }
}
