//! Helpers shared by the integration tests of the master's crates (`fmu-host`, `reach`):
//! the repository, the built FMUs, doctored copies of them, a Python with fmpy, and checks
//! of a failed command.
//!
//! The FMUs are the real ones from `target/fmu/` (`cargo fmu`). If one is missing, the
//! first test that needs it runs `cargo fmu` itself (CI runs it before `cargo test`);
//! if that fails the test fails with the build's output: these tests never pass
//! silently without FMUs.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::Mutex;

static BUILD: Mutex<bool> = Mutex::new(false);

/// The repository root: the ancestor of this crate that holds `systems/`.
pub fn repo_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .ancestors()
        .find(|a| a.join("systems").is_dir())
        .expect("the repository root above orchestrator/testkit")
        .to_owned()
}

/// `$CARGO_TARGET_DIR/fmu` (default `target/fmu` of the repository).
pub fn fmu_dir() -> PathBuf {
    let target = std::env::var_os("CARGO_TARGET_DIR").map(PathBuf::from).unwrap_or_else(|| repo_root().join("target"));
    let target = if target.is_absolute() { target } else { repo_root().join(target) };
    target.join("fmu")
}

/// Path of a built FMU (`ArmPlant`, `ReachLearner`), building them if needed.
pub fn fmu(name: &str) -> PathBuf {
    let p = fmu_dir().join(format!("{name}.fmu"));
    let mut built = BUILD.lock().unwrap_or_else(|e| e.into_inner());
    if !p.is_file() && !*built {
        eprintln!("*** {} is missing: running `cargo fmu` ***", p.display());
        let out =
            Command::new(env!("CARGO")).arg("fmu").current_dir(repo_root()).output().expect("cannot run cargo fmu");
        *built = true;
        assert!(
            out.status.success(),
            "`cargo fmu` failed:\n{}\n{}",
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        );
    }
    assert!(p.is_file(), "{} not found even after `cargo fmu`", p.display());
    p
}

/// A command's stderr as text.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// A failure: non-zero exit, a message containing every `needle`, and no panic.
pub fn assert_fails(o: &Output, needles: &[&str]) {
    let e = stderr(o);
    assert!(!o.status.success(), "expected failure, got success; stderr:\n{e}");
    assert_eq!(o.status.code(), Some(1), "exit code; stderr:\n{e}");
    assert!(!e.contains("panicked"), "panic:\n{e}");
    assert!(!e.contains("RUST_BACKTRACE"), "panic:\n{e}");
    for n in needles {
        assert!(e.contains(n), "stderr lacks {n:?}:\n{e}");
    }
}

/// The Python for the fmpy cross-checks: `$REACH_PYTHON`, else the repository's
/// `.venv/bin/python`, else `python3`, if it can `import fmpy, numpy`. `None` (after a loud
/// `note` line on stderr) if it cannot; a set `REACH_PYTHON` that cannot, or strict mode
/// ([`strict`]: CI, `REACH_STRICT_TESTS=1`), is a test failure naming fmpy, so neither CI
/// nor `scripts/test.sh` skips silently.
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
    let ok = Command::new(&py).args(["-c", "import fmpy, numpy"]).output().map(|o| o.status.success()).unwrap_or(false);
    if ok {
        Some(py)
    } else if explicit.is_some() {
        panic!("REACH_PYTHON={py} is set but cannot import fmpy and numpy");
    } else {
        missing_tool(&format!("a Python with fmpy and numpy ({py} cannot import them)"), note);
        None
    }
}

/// Strict mode: `CI` or `REACH_STRICT_TESTS=1` is set (CI and `scripts/test.sh` set it).
/// Then a test that needs a tool fails when the tool is missing, instead of skipping.
pub fn strict() -> bool {
    let set = |k: &str| std::env::var(k).map(|v| !v.is_empty() && v != "0" && v != "false").unwrap_or(false);
    set("CI") || set("REACH_STRICT_TESTS")
}

/// A tool a test needs is missing: in strict mode the test fails naming it; otherwise it
/// prints a loud note (visible with `--nocapture`) and the caller returns.
pub fn missing_tool(what: &str, note: &str) {
    if strict() {
        panic!("{what} is missing ({note}); strict mode (CI or REACH_STRICT_TESTS=1) does not skip");
    }
    eprintln!("\n*** SKIPPED: {what} is missing: {note} ***\n");
}

/// Copies the FMU `src` to `dst`, passing its modelDescription.xml through `f` (which
/// must change it); every other entry is copied as it is.
pub fn doctor_fmu(src: &Path, dst: &Path, f: impl Fn(&str) -> String) {
    use std::io::{Read, Write};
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

#[cfg(test)]
mod tests {
    use super::*;

    // The only test of this crate that touches the environment (tests share it).
    #[test]
    fn strict_mode_fails_naming_the_missing_tool() {
        std::env::set_var("REACH_STRICT_TESTS", "1");
        assert!(strict());
        let r = std::panic::catch_unwind(|| missing_tool("valgrind", "apt-get install valgrind"));
        let msg = r.expect_err("strict mode skipped").downcast::<String>().map(|s| *s).unwrap_or_default();
        assert!(msg.contains("valgrind is missing") && msg.contains("strict mode"), "{msg}");
        if std::env::var_os("CI").is_none() {
            for off in ["0", "false", ""] {
                std::env::set_var("REACH_STRICT_TESTS", off);
                assert!(!strict(), "REACH_STRICT_TESTS={off:?} is not strict");
                missing_tool("valgrind", "a skip, not a failure");
            }
        }
        std::env::remove_var("REACH_STRICT_TESTS");
    }
}
