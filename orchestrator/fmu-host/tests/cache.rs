//! One extraction of each FMU file per process: two loads of one file share
//! the unpacked folder, which goes away with the last instance; a changed file is
//! unpacked anew; an FMU that may be instantiated only once per process gets its own
//! folder (its own copy of the binary) per instance. FMI 2.0 and 3.0 alike.

use std::path::Path;

use fmu_host::Fmu;
use reach_testkit::*;

fn load(p: &Path, name: &str) -> Fmu {
    Fmu::load(p, name, false).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

fn copy(src: &Path, dir: &Path, name: &str) -> std::path::PathBuf {
    let p = dir.join(name);
    std::fs::copy(src, &p).unwrap();
    p
}

fn shares_one_extraction(src: &Path) {
    let d = tempfile::tempdir().unwrap();
    let p = copy(src, d.path(), "Learner.fmu");
    let a = load(&p, "a");
    let b = load(&p, "b");
    assert_eq!(a.unpacked_dir(), b.unpacked_dir(), "two loads of one file unpacked it twice");
    let dir = a.unpacked_dir().to_owned();
    assert!(dir.is_dir());
    // instances of one unpacked FMU are independent
    drop(a);
    assert!(dir.is_dir(), "the folder went away while an instance used it");
    let c = load(&p, "c");
    assert_eq!(c.unpacked_dir(), dir);
    drop((b, c));
    assert!(!dir.exists(), "the unpacked folder outlived its last instance");
    // a new load after the last one unpacks again; a rewritten file is a new key
    let e = load(&p, "e");
    let first = e.unpacked_dir().to_owned();
    std::thread::sleep(std::time::Duration::from_millis(20));
    std::fs::remove_file(&p).unwrap();
    std::fs::copy(src, &p).unwrap();
    let f = load(&p, "f");
    assert_ne!(f.unpacked_dir(), first, "a rewritten FMU file reused the old extraction");
}

fn never_shared_when_only_once(src: &Path) {
    let d = tempfile::tempdir().unwrap();
    let p = d.path().join("Once.fmu");
    doctor_fmu(src, &p, |md| {
        md.replace(r#"canBeInstantiatedOnlyOncePerProcess="false""#, r#"canBeInstantiatedOnlyOncePerProcess="true""#)
    });
    let a = load(&p, "a");
    let b = load(&p, "b");
    assert_ne!(a.unpacked_dir(), b.unpacked_dir(), "an only-once-per-process FMU shared its binary");
    let (da, db) = (a.unpacked_dir().to_owned(), b.unpacked_dir().to_owned());
    drop((a, b));
    assert!(!da.exists() && !db.exists(), "temp folders left behind");
}

#[test]
fn fmi2_loads_share_one_extraction() {
    shares_one_extraction(&fmu("ReachLearner"));
}

#[test]
fn fmi3_loads_share_one_extraction() {
    shares_one_extraction(&fmu("fmi3/ReachLearner"));
}

#[test]
fn fmi2_only_once_per_process_is_never_shared() {
    never_shared_when_only_once(&fmu("ReachLearner"));
}

#[test]
fn fmi3_only_once_per_process_is_never_shared() {
    never_shared_when_only_once(&fmu("fmi3/ReachLearner"));
}
