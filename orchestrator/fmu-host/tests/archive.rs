//! The archive checks before extraction (`fmu_host::archive`), at their limits: the
//! compression-ratio limit of a zip bomb entry on either side of [`MAX_RATIO`], the total
//! size limit `REACH_MAX_FMU_BYTES` at and one byte past its value.

use fmu_host::archive::{check_fmu_archive, MAX_RATIO};
use std::io::Write;
use std::path::{Path, PathBuf};

/// A zip of (name, bytes) entries, deflated.
fn zip(dir: &Path, name: &str, entries: &[(&str, &[u8])]) -> PathBuf {
    let p = dir.join(name);
    let mut z = zip::ZipWriter::new(std::fs::File::create(&p).unwrap());
    let opts = zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated);
    for (n, b) in entries {
        z.start_file(*n, opts).unwrap();
        z.write_all(b).unwrap();
    }
    z.finish().unwrap();
    p
}

/// (uncompressed, compressed) size of `entry` as the central directory states them.
fn sizes(p: &Path, entry: &str) -> (u64, u64) {
    let mut z = zip::ZipArchive::new(std::fs::File::open(p).unwrap()).unwrap();
    let e = z.by_name(entry).unwrap();
    (e.size(), e.compressed_size())
}

/// 16 MiB of zeros with `noise` incompressible bytes spread over it (xorshift).
fn payload(noise: usize) -> Vec<u8> {
    let mut b = vec![0u8; 16 << 20];
    let mut x: u64 = 0x9e37_79b9_7f4a_7c15;
    let stride = b.len() / noise.max(1);
    for k in 0..noise {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        b[k * stride] = (x >> 24) as u8 | 1;
    }
    b
}

const MD: &[u8] = b"<fmiModelDescription/>";

/// The tests set and read `REACH_MAX_FMU_BYTES`: one at a time.
static ENV: std::sync::Mutex<()> = std::sync::Mutex::new(());

#[test]
fn the_ratio_limit_is_where_it_says() {
    let _env = ENV.lock().unwrap_or_else(|e| e.into_inner());
    assert_eq!(MAX_RATIO, 1000);
    let d = tempfile::tempdir().unwrap();
    // Pure zeros deflate at ~1030:1, just past the limit: refused.
    let bomb = zip(d.path(), "bomb.fmu", &[("modelDescription.xml", MD), ("resources/z.bin", &payload(0))]);
    let (u, c) = sizes(&bomb, "resources/z.bin");
    let ratio = u / c;
    assert!(ratio > MAX_RATIO && ratio < MAX_RATIO + 100, "the bomb's ratio {ratio} is not just past the limit");
    let e = check_fmu_archive(&bomb).unwrap_err();
    assert!(e.contains("resources/z.bin") && e.contains(&format!("expands {ratio}x")) && e.contains("zip bomb"), "{e}");
    // A few hundred scattered bytes bring it just under: accepted.
    let mut noise = 64;
    let under = loop {
        let p = zip(d.path(), "under.fmu", &[("modelDescription.xml", MD), ("resources/z.bin", &payload(noise))]);
        let (u, c) = sizes(&p, "resources/z.bin");
        if u / c <= MAX_RATIO {
            break (p, u / c);
        }
        noise *= 2;
        assert!(noise < 1 << 16, "cannot make an entry just under the limit");
    };
    assert!(under.1 > MAX_RATIO * 9 / 10, "ratio {} is not close to the limit", under.1);
    check_fmu_archive(&under.0).unwrap_or_else(|e| panic!("ratio {} refused: {e}", under.1));
    // Entries up to 1 MiB are never refused for their ratio.
    let small = zip(d.path(), "small.fmu", &[("modelDescription.xml", MD), ("z.bin", &vec![0u8; 1 << 20])]);
    assert!(sizes(&small, "z.bin").0 / sizes(&small, "z.bin").1 > MAX_RATIO);
    check_fmu_archive(&small).unwrap();
}

#[test]
fn the_total_size_limit_counts_every_entry() {
    let _env = ENV.lock().unwrap_or_else(|e| e.into_inner());
    let d = tempfile::tempdir().unwrap();
    // Three entries of 1000 bytes of text (no ratio problem) and the model description.
    let text: Vec<u8> = (0..1000u32).map(|i| b'a' + (i * 7 % 26) as u8).collect();
    let p = zip(d.path(), "three.fmu", &[("modelDescription.xml", MD), ("a", &text), ("b", &text), ("c", &text)]);
    let total = (MD.len() + 3000) as u64;
    std::env::set_var("REACH_MAX_FMU_BYTES", total.to_string());
    let at = check_fmu_archive(&p);
    std::env::set_var("REACH_MAX_FMU_BYTES", (total - 1).to_string());
    let past = check_fmu_archive(&p);
    std::env::remove_var("REACH_MAX_FMU_BYTES");
    at.unwrap_or_else(|e| panic!("exactly at the limit: {e}"));
    let e = past.unwrap_err();
    assert!(
        e.contains(&format!("unpacks to more than {} bytes", total - 1)) && e.contains("REACH_MAX_FMU_BYTES"),
        "{e}"
    );
    // unset or unreadable: 2 GiB
    assert_eq!(fmu_host::archive::max_unpacked_bytes(), 2 << 30);
    std::env::set_var("REACH_MAX_FMU_BYTES", "lots");
    assert_eq!(fmu_host::archive::max_unpacked_bytes(), 2 << 30);
    std::env::remove_var("REACH_MAX_FMU_BYTES");
}
