//! The packager finds its workspace at run time: a checkout copied together with its
//! `target/` (here: a workspace skeleton with copies of the built FMU libraries) packs
//! its FMUs into its own `target/fmu`, never into the checkout the packager binary was
//! built in. Needs the release libraries of `cargo fmu` (scripts/test.sh builds them
//! first); fails with that message if they are missing.

use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::SystemTime;

const LIBS: [&str; 4] =
    ["libarm_plant_fmu.so", "libarm_plant_analytic_fmu.so", "libreach_learner_fmu.so", "libcountdown_fmu.so"];
const IDS: [&str; 3] = ["ArmPlant", "ArmPlantAnalytic", "ReachLearner"];

fn this_checkout() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").canonicalize().unwrap()
}

fn this_target() -> PathBuf {
    match std::env::var_os("CARGO_TARGET_DIR") {
        Some(t) => this_checkout().join(t),
        None => this_checkout().join("target"),
    }
}

/// A copy of the checkout as far as the packager looks at it: the workspace manifest,
/// the packager's own manifest and the built libraries.
fn copied_checkout(dir: &Path) -> PathBuf {
    let root = dir.join("copy");
    let release = root.join("target/release");
    std::fs::create_dir_all(&release).unwrap();
    std::fs::create_dir_all(root.join("fmus/package")).unwrap();
    std::fs::copy(this_checkout().join("Cargo.toml"), root.join("Cargo.toml")).unwrap();
    std::fs::copy(this_checkout().join("fmus/package/Cargo.toml"), root.join("fmus/package/Cargo.toml")).unwrap();
    for lib in LIBS {
        let from = this_target().join("release").join(lib);
        assert!(from.is_file(), "{} is missing: run `cargo fmu` first", from.display());
        std::fs::copy(&from, release.join(lib)).unwrap();
    }
    root
}

fn mtimes(dir: &Path) -> Vec<(PathBuf, Option<SystemTime>)> {
    IDS.iter()
        .flat_map(|id| [dir.join(format!("{id}.fmu")), dir.join("fmi3").join(format!("{id}.fmu"))])
        .map(|p| {
            let t = std::fs::metadata(&p).and_then(|m| m.modified()).ok();
            (p, t)
        })
        .collect()
}

fn packager(cwd: &Path, args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_fmu-package"))
        .current_dir(cwd)
        .env_remove("CARGO_TARGET_DIR")
        .args(args)
        .output()
        .unwrap()
}

fn entry(fmu: &Path, name: &str) -> Option<Vec<u8>> {
    let mut z = zip::ZipArchive::new(std::fs::File::open(fmu).unwrap()).unwrap();
    let mut f = z.by_name(name).ok()?;
    let mut b = Vec::new();
    f.read_to_end(&mut b).unwrap();
    Some(b)
}

#[test]
fn a_copied_checkout_packs_into_its_own_target() {
    let d = tempfile::tempdir().unwrap();
    let root = copied_checkout(d.path());
    let before = mtimes(&this_target().join("fmu"));
    // started from a subdirectory of the copy
    std::fs::create_dir_all(root.join("fmus/package/src")).unwrap();
    let out = packager(&root.join("fmus/package/src"), &["--no-build"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(mtimes(&this_target().join("fmu")), before, "the original checkout's FMUs were touched");
    let printed = String::from_utf8_lossy(&out.stdout);
    for id in IDS {
        let fmu2 = root.join("target/fmu").join(format!("{id}.fmu"));
        let fmu3 = root.join("target/fmu/fmi3").join(format!("{id}.fmu"));
        assert!(
            printed.contains(&fmu2.display().to_string()) && printed.contains(&fmu3.display().to_string()),
            "{printed}"
        );
        let md2 = String::from_utf8(entry(&fmu2, "modelDescription.xml").unwrap()).unwrap();
        let md3 = String::from_utf8(entry(&fmu3, "modelDescription.xml").unwrap()).unwrap();
        assert!(md2.contains("fmiVersion=\"2.0\"") && md3.contains("fmiVersion=\"3.0\""));
        // one binary serves both versions: the same bytes under each platform folder
        let so2 = entry(&fmu2, &format!("binaries/linux64/{id}.so")).expect("FMI 2.0 binary");
        let so3 = entry(&fmu3, &format!("binaries/x86_64-linux/{id}.so")).expect("FMI 3.0 binary");
        assert_eq!(so2, so3);
        assert!(entry(&fmu3, &format!("binaries/linux64/{id}.so")).is_none(), "no FMI 2.0 platform folder in FMI 3.0");
        assert!(entry(&fmu3, "documentation/index.html").is_some());
    }
    // the tests' own FMU goes beside the shipped ones, under test/, never among them
    assert!(
        root.join("target/fmu/test/Countdown.fmu").is_file()
            && root.join("target/fmu/test/fmi3/Countdown.fmu").is_file()
    );
    assert!(!root.join("target/fmu/Countdown.fmu").exists());
}

#[test]
fn fmi_version_selects_what_is_written() {
    let d = tempfile::tempdir().unwrap();
    let root = copied_checkout(d.path());
    let out = packager(&root, &["--no-build", "--fmi-version", "3", "--only", "ArmPlant"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(root.join("target/fmu/fmi3/ArmPlant.fmu").is_file());
    assert!(!root.join("target/fmu/ArmPlant.fmu").exists(), "--fmi-version 3 wrote FMI 2.0");
    assert!(!root.join("target/fmu/fmi3/ReachLearner.fmu").exists(), "--only ignored");
    let out = packager(&root, &["--no-build", "--fmi-version", "2", "--only", "ArmPlant", "--out", "elsewhere"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(root.join("elsewhere/ArmPlant.fmu").is_file(), "--out is relative to the current directory");
    assert!(!root.join("elsewhere/fmi3").exists());
    let bad = packager(&root, &["--no-build", "--fmi-version", "4"]);
    assert!(!bad.status.success());
    assert!(String::from_utf8_lossy(&bad.stderr).contains("--fmi-version"), "{}", String::from_utf8_lossy(&bad.stderr));
}

#[test]
fn outside_a_checkout_is_a_clear_error() {
    let d = tempfile::tempdir().unwrap();
    let foreign = d.path().join("other-project");
    std::fs::create_dir_all(&foreign).unwrap();
    std::fs::write(foreign.join("Cargo.toml"), "[workspace]\nmembers = []\n").unwrap();
    let out = packager(&foreign, &["--no-build"]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("no workspace with the FMU packager") && err.contains("run `cargo fmu` inside"), "{err}");
    assert!(!foreign.join("target").exists());
}

/// One entry of an FMU: (name, bytes, modification time, unix mode).
type Entry = (String, Vec<u8>, (u16, u8, u8, u8, u8, u8), Option<u32>);

/// Every entry of an FMU.
fn entries(fmu: &Path) -> Vec<Entry> {
    let mut z = zip::ZipArchive::new(std::fs::File::open(fmu).unwrap()).unwrap();
    (0..z.len())
        .map(|i| {
            let mut f = z.by_index(i).unwrap();
            let mut b = Vec::new();
            f.read_to_end(&mut b).unwrap();
            let t = f.last_modified().unwrap_or_default();
            (f.name().to_owned(), b, (t.year(), t.month(), t.day(), t.hour(), t.minute(), t.second()), f.unix_mode())
        })
        .collect()
}

#[test]
fn packing_is_deterministic() {
    let d = tempfile::tempdir().unwrap();
    let root = copied_checkout(d.path());
    let a = packager(&root, &["--no-build", "--out", "a"]);
    assert!(a.status.success(), "{}", String::from_utf8_lossy(&a.stderr));
    // a later run, with the libraries touched in between, writes the same bytes
    std::thread::sleep(std::time::Duration::from_millis(1100));
    for lib in LIBS {
        let p = root.join("target/release").join(lib);
        let bytes = std::fs::read(&p).unwrap();
        std::fs::write(&p, bytes).unwrap();
    }
    let b = packager(&root, &["--no-build", "--out", "b"]);
    assert!(b.status.success(), "{}", String::from_utf8_lossy(&b.stderr));
    for id in IDS {
        for sub in ["", "fmi3/"] {
            let (fa, fb) = (root.join(format!("a/{sub}{id}.fmu")), root.join(format!("b/{sub}{id}.fmu")));
            assert!(
                std::fs::read(&fa).unwrap() == std::fs::read(&fb).unwrap(),
                "{sub}{id}.fmu differs between two runs"
            );
            let es = entries(&fa);
            // a fixed order, every timestamp the zip epoch, fixed permissions
            let names: Vec<&str> = es.iter().map(|e| e.0.as_str()).collect();
            let plat = if sub.is_empty() { "linux64" } else { "x86_64-linux" };
            assert_eq!(
                names,
                [
                    "modelDescription.xml".to_string(),
                    "binaries/".into(),
                    format!("binaries/{plat}/"),
                    format!("binaries/{plat}/{id}.so"),
                    "documentation/".into(),
                    "documentation/index.html".into()
                ]
            );
            for (name, _, t, mode) in &es {
                assert_eq!(*t, (1980, 1, 1, 0, 0, 0), "{name}: timestamp");
                let want = if name.ends_with(".so") || name.ends_with('/') { 0o755 } else { 0o644 };
                assert_eq!(mode.map(|m| m & 0o777), Some(want), "{name}: mode");
            }
            // the binary is the library, byte for byte
            let so = &es.iter().find(|e| e.0.ends_with(".so")).unwrap().1;
            // (LIBS lists the libraries in the order of IDS)
            let stem = LIBS[IDS.iter().position(|i| *i == id).unwrap()];
            assert!(so == &std::fs::read(root.join("target/release").join(stem)).unwrap(), "{id}: binary");
        }
    }
}

#[test]
fn target_cpu_native_is_refused() {
    let d = tempfile::tempdir().unwrap();
    let root = copied_checkout(d.path());
    for flags in ["-C target-cpu=native", "-Ctarget-cpu=native -C opt-level=3"] {
        let out = Command::new(env!("CARGO_BIN_EXE_fmu-package"))
            .current_dir(&root)
            .env_remove("CARGO_TARGET_DIR")
            .env("RUSTFLAGS", flags)
            .args(["--no-build", "--out", "native"])
            .output()
            .unwrap();
        assert!(!out.status.success(), "RUSTFLAGS={flags} was accepted");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains("target-cpu=native") && err.contains("unset it"), "{err}");
        assert!(!root.join("native").exists(), "an FMU was written with RUSTFLAGS={flags}");
    }
    // other flags pass
    let out = Command::new(env!("CARGO_BIN_EXE_fmu-package"))
        .current_dir(&root)
        .env_remove("CARGO_TARGET_DIR")
        .env("RUSTFLAGS", "-C target-cpu=x86-64")
        .args(["--no-build", "--out", "portable", "--only", "ArmPlant"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(root.join("portable/ArmPlant.fmu").is_file());
}
