//! Checks an FMU archive before anything is extracted from it: a hostile or broken zip is
//! refused with a message naming the fault, and nothing is written anywhere.
//!
//! Refused: entries with `..` components or absolute paths (zip-slip), symbolic links,
//! more than [`MAX_ENTRIES`] entries, a total uncompressed size above
//! [`max_unpacked_bytes`] (zip bombs; the limit is `REACH_MAX_FMU_BYTES`, default 2 GiB),
//! entries whose compression ratio exceeds [`MAX_RATIO`], duplicate names, and archives
//! without `modelDescription.xml`.

use std::collections::HashSet;
use std::path::{Component, Path};

/// At most this many entries.
pub const MAX_ENTRIES: usize = 10_000;
/// Largest accepted ratio of uncompressed to compressed size for entries above 1 MiB.
pub const MAX_RATIO: u64 = 1_000;

/// The total uncompressed size accepted (`REACH_MAX_FMU_BYTES`, default 2 GiB).
pub fn max_unpacked_bytes() -> u64 {
    std::env::var("REACH_MAX_FMU_BYTES").ok().and_then(|s| s.parse().ok()).unwrap_or(2 << 30)
}

/// Validates the zip at `path` (reads only its central directory).
pub fn check_fmu_archive(path: &Path) -> Result<(), String> {
    let f = std::fs::File::open(path).map_err(|e| format!("cannot open: {e}"))?;
    let mut z = zip::ZipArchive::new(f).map_err(|e| format!("not a zip archive: {e}"))?;
    if z.len() > MAX_ENTRIES {
        return Err(format!("{} zip entries (more than {MAX_ENTRIES})", z.len()));
    }
    let limit = max_unpacked_bytes();
    let mut total: u64 = 0;
    let mut names = HashSet::new();
    let mut has_md = false;
    for i in 0..z.len() {
        let e = z.by_index_raw(i).map_err(|e| format!("zip entry {i} unreadable: {e}"))?;
        let name = e.name().to_owned();
        if name.contains('\0') || name.contains('\\') {
            return Err(format!("zip entry {name:?} has an invalid name"));
        }
        let p = Path::new(&name);
        if p.is_absolute() || name.starts_with('/') {
            return Err(format!("zip entry {name:?} has an absolute path"));
        }
        if p.components().any(|c| matches!(c, Component::ParentDir | Component::Prefix(_) | Component::RootDir)) {
            return Err(format!("zip entry {name:?} points outside the archive (`..`)"));
        }
        if e.unix_mode().is_some_and(|m| m & 0o170000 == 0o120000) {
            return Err(format!("zip entry {name:?} is a symbolic link"));
        }
        if !names.insert(name.trim_end_matches('/').to_owned()) {
            return Err(format!("zip entry {name:?} appears twice"));
        }
        let size = e.size();
        total = total.saturating_add(size);
        if total > limit {
            return Err(format!(
                "unpacks to more than {limit} bytes (a zip bomb? raise REACH_MAX_FMU_BYTES if it is real)"
            ));
        }
        if size > 1 << 20 && size / e.compressed_size().max(1) > MAX_RATIO {
            return Err(format!(
                "zip entry {name:?} expands {}x ({size} bytes): refused as a zip bomb",
                size / e.compressed_size().max(1)
            ));
        }
        has_md |= name == "modelDescription.xml";
    }
    if !has_md {
        return Err("no modelDescription.xml at the top of the archive".into());
    }
    Ok(())
}
