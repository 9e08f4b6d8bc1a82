//! Atomic file writes: a reader sees the old file or the new one, never a part.

use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};

/// Write `bytes` to `path` atomically: `.NAME.tmp` in the same folder (created with the
/// usual permissions, unlike a private temp file), fsync, rename over `path`, fsync of
/// the folder.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    write_atomic_then(path, bytes, &mut || Ok(()))
}

/// [`write_atomic`] with `before_replace` run between the fsync of the temp file and its
/// rename over `path` (e.g. to keep the old file under another name first).
pub fn write_atomic_then(path: &Path, bytes: &[u8], before_replace: &mut dyn FnMut() -> Result<()>) -> Result<()> {
    let dir = parent(path);
    let tmp = temp_path(path);
    write_synced(&tmp, bytes)?;
    before_replace()?;
    std::fs::rename(&tmp, path).with_context(|| format!("cannot rename {} to {}", tmp.display(), path.display()))?;
    sync_dir(dir);
    Ok(())
}

/// The temp file [`write_atomic`] writes before renaming it over `path`: `.NAME.tmp`.
pub fn temp_path(path: &Path) -> PathBuf {
    let fname = path.file_name().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "file".into());
    parent(path).join(format!(".{fname}.tmp"))
}

/// Write `bytes` to `path` (not atomically) and fsync it.
pub fn write_synced(path: &Path, bytes: &[u8]) -> Result<()> {
    let mut f = File::create(path).with_context(|| format!("cannot write {}", path.display()))?;
    f.write_all(bytes).and_then(|_| f.sync_all()).with_context(|| format!("cannot write {}", path.display()))
}

/// fsync a folder (its entries: renames and new files), best effort.
pub fn sync_dir(dir: &Path) {
    if let Ok(d) = File::open(dir) {
        let _ = d.sync_all();
    }
}

fn parent(path: &Path) -> &Path {
    match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    }
}
