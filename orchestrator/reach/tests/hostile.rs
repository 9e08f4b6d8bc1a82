//! Hostile FMUs, generated here: `reach` refuses each with exit code 1 and a message that
//! names the FMU and the fault, without a panic, and writes nothing outside its temp
//! directory.

mod common;

use common::*;
use std::io::Write;
use std::path::{Path, PathBuf};

/// Builds `dir/name.fmu` from (entry name, bytes, unix mode) triples.
fn make_zip(dir: &Path, name: &str, entries: &[(&str, Vec<u8>, u32)]) -> PathBuf {
    let p = dir.join(format!("{name}.fmu"));
    let mut z = zip::ZipWriter::new(std::fs::File::create(&p).unwrap());
    for (n, bytes, mode) in entries {
        let opts = zip::write::SimpleFileOptions::default()
            .compression_method(zip::CompressionMethod::Deflated)
            .unix_permissions(*mode);
        if mode & 0o170000 == 0o120000 {
            z.add_symlink(*n, std::str::from_utf8(bytes).unwrap(), opts).unwrap();
        } else {
            z.start_file(*n, opts).unwrap();
            z.write_all(bytes).unwrap();
        }
    }
    z.finish().unwrap();
    p
}

fn plant_parts() -> (Vec<u8>, Vec<u8>) {
    let src = fmu("ArmPlant");
    let mut z = zip::ZipArchive::new(std::fs::File::open(src).unwrap()).unwrap();
    let mut read = |n: &str| {
        let mut v = Vec::new();
        std::io::Read::read_to_end(&mut z.by_name(n).unwrap(), &mut v).unwrap();
        v
    };
    (read("modelDescription.xml"), read("binaries/linux64/ArmPlant.so"))
}

fn refuse(fmu: &Path, needle: &str) {
    let out = tempfile::tempdir().unwrap();
    refuse_with_tmp(fmu, needle, out.path());
}

/// [`refuse`] with `TMPDIR` (where `reach` would unpack FMUs) and `--out` inside `tmp`.
fn refuse_with_tmp(fmu: &Path, needle: &str, tmp: &Path) {
    let o = reach()
        .args(["train", "--quiet", "--cycles", "100", "--plant"])
        .arg(fmu)
        .arg("--out")
        .arg(tmp.join("run"))
        .env("TMPDIR", tmp)
        .output()
        .unwrap();
    let name = fmu.file_name().unwrap().to_string_lossy().into_owned();
    assert_fails(&o, &[name.as_str(), needle]);
}

/// Every file below `dir` named `name`.
fn find_named(dir: &Path, name: &str) -> Vec<PathBuf> {
    let mut found = Vec::new();
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            found.extend(find_named(&p, name));
        } else if p.file_name().is_some_and(|n| n == name) {
            found.push(p);
        }
    }
    found
}

#[test]
fn zip_slip_absolute_and_symlink_entries() {
    let (md, so) = plant_parts();
    let d = tempfile::tempdir().unwrap();
    let canary = d.path().join("evil.txt");
    let slip = make_zip(
        d.path(),
        "Slip",
        &[
            ("modelDescription.xml", md.clone(), 0o644),
            ("binaries/linux64/ArmPlant.so", so.clone(), 0o755),
            ("../../../../../../../../evil-slip.txt", b"pwned".to_vec(), 0o644),
        ],
    );
    // reach unpacks below TMPDIR: twelve levels below d, so an entry that climbs eight
    // folders from wherever it is unpacked would still land inside d, where it is looked for.
    let deep = (0..12).fold(d.path().join("tmp"), |p, k| p.join(format!("l{k}")));
    std::fs::create_dir_all(&deep).unwrap();
    refuse_with_tmp(&slip, "outside the archive", &deep);
    assert_eq!(find_named(d.path(), "evil-slip.txt"), Vec::<PathBuf>::new(), "the zip-slip entry was written");
    // nothing at all was unpacked: TMPDIR holds only what the refused run left (no FMU folder)
    let left: Vec<_> = std::fs::read_dir(&deep).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert!(left.iter().all(|n| n == "run"), "left in TMPDIR: {left:?}");
    let abs = make_zip(
        d.path(),
        "Absolute",
        &[("modelDescription.xml", md.clone(), 0o644), (canary.to_str().unwrap(), b"pwned".to_vec(), 0o644)],
    );
    refuse(&abs, "absolute path");
    let link = make_zip(
        d.path(),
        "Link",
        &[("modelDescription.xml", md.clone(), 0o644), ("resources/passwd", b"/etc/passwd".to_vec(), 0o120777)],
    );
    refuse(&link, "symbolic link");
    assert!(!canary.exists(), "a hostile entry was written");
}

#[test]
fn zip_bomb_is_refused_before_extraction() {
    let (md, _) = plant_parts();
    let d = tempfile::tempdir().unwrap();
    // 64 MiB of zeros deflate to ~64 KiB: ratio ~1030:1, just past the limit of 1000:1
    // (the limit's two sides and the total-size limit: fmu-host/tests/archive.rs)
    let bomb = make_zip(
        d.path(),
        "Bomb",
        &[("modelDescription.xml", md, 0o644), ("resources/zeros.bin", vec![0u8; 64 << 20], 0o644)],
    );
    refuse(&bomb, "zip bomb");
}

#[test]
fn the_total_size_limit_applies_to_real_fmus() {
    // The shipped FMUs unpack to megabytes: refused under a 100 kB limit, named, before
    // loading (the system's learner is loaded first).
    let out = tempfile::tempdir().unwrap();
    let o = reach()
        .args(["train", "--quiet", "--cycles", "100", "--plant"])
        .arg(fmu("ArmPlant"))
        .arg("--out")
        .arg(out.path().join("run"))
        .env("REACH_MAX_FMU_BYTES", "100000")
        .output()
        .unwrap();
    assert_fails(&o, &["ReachLearner.fmu", "unpacks to more than 100000 bytes", "REACH_MAX_FMU_BYTES"]);
}

#[test]
fn missing_binary_and_binary_without_fmi_symbols() {
    let (md, _) = plant_parts();
    let d = tempfile::tempdir().unwrap();
    let nobin = make_zip(d.path(), "NoBinary", &[("modelDescription.xml", md.clone(), 0o644)]);
    refuse(&nobin, "missing");
    let junk = make_zip(
        d.path(),
        "JunkBinary",
        &[
            ("modelDescription.xml", md.clone(), 0o644),
            ("binaries/linux64/ArmPlant.so", b"\x7fELF not really".to_vec(), 0o755),
        ],
    );
    refuse(&junk, "ArmPlant.so");
    let no_md = make_zip(d.path(), "NoDescription", &[("binaries/linux64/ArmPlant.so", b"x".to_vec(), 0o755)]);
    refuse(&no_md, "modelDescription.xml");
}

#[test]
fn truncated_fmu_and_duplicate_value_references() {
    let d = tempfile::tempdir().unwrap();
    let full = std::fs::read(fmu("ArmPlant")).unwrap();
    let cut = d.path().join("Truncated.fmu");
    std::fs::write(&cut, &full[..full.len() / 3]).unwrap();
    refuse(&cut, "zip");
    let (md, so) = plant_parts();
    let md = String::from_utf8(md).unwrap().replace("valueReference=\"3\"", "valueReference=\"2\"");
    let dup = make_zip(
        d.path(),
        "DuplicateVr",
        &[("modelDescription.xml", md.into_bytes(), 0o644), ("binaries/linux64/ArmPlant.so", so, 0o755)],
    );
    refuse(&dup, "value reference");
}
