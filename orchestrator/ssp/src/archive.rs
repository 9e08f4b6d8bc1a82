//! `.ssp` archives: a zip with `SystemStructure.ssd` at its root and the files it
//! references (FMUs, `.ssv` parameter sets) under `resources/`.

use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};

use crate::error::{invalid, SspError};
use crate::model::SystemStructure;

/// A system read from an `.ssd`, or from an `.ssp` unpacked into a temporary folder that
/// lives as long as this value (the components' sources point into it).
#[derive(Debug)]
pub struct OpenedSystem {
    pub structure: SystemStructure,
    _dir: Option<tempfile::TempDir>,
}

/// True if `path` names an `.ssp` archive (by its extension).
pub fn is_archive(path: &Path) -> bool {
    path.extension().is_some_and(|e| e.eq_ignore_ascii_case("ssp"))
}

fn io(path: &Path, source: std::io::Error) -> SspError {
    SspError::Io { path: path.to_owned(), source }
}

/// Read an `.ssd`, or unpack an `.ssp` and read its `SystemStructure.ssd`. Entries that
/// would land outside the temporary folder (`..`, absolute paths) are refused by the zip
/// crate's extraction.
pub fn open(path: &Path) -> Result<OpenedSystem, SspError> {
    if !is_archive(path) {
        return Ok(OpenedSystem { structure: SystemStructure::read(path)?, _dir: None });
    }
    let f = File::open(path).map_err(|e| io(path, e))?;
    let mut zip = zip::ZipArchive::new(f).map_err(|e| invalid(path, format!("not a zip archive (.ssp): {e}")))?;
    let dir = tempfile::Builder::new().prefix("reach-ssp").tempdir().map_err(|e| io(path, e))?;
    zip.extract(dir.path()).map_err(|e| invalid(path, format!("cannot unpack: {e}")))?;
    let ssd = dir.path().join("SystemStructure.ssd");
    if !ssd.is_file() {
        return Err(invalid(path, "no SystemStructure.ssd at the archive's root"));
    }
    let mut structure = SystemStructure::read(&ssd).map_err(|e| invalid(path, e.to_string()))?;
    structure.path = ssd;
    Ok(OpenedSystem { structure, _dir: Some(dir) })
}

/// Write an `.ssp`: `ssd` as `SystemStructure.ssd`, then `(entry, bytes)` text files
/// (deflated) and `(entry, file)` FMUs (stored: they are zips already), with fixed
/// timestamps so that the same inputs give the same bytes. Written to a temporary file
/// beside `out`, then renamed into place.
pub fn write(out: &Path, ssd: &str, texts: &[(String, String)], files: &[(String, PathBuf)]) -> Result<(), SspError> {
    let tmp = out.with_extension("ssp.tmp");
    let zip_err = |e: zip::result::ZipError| invalid(out, format!("cannot write the archive: {e}"));
    {
        let f = File::create(&tmp).map_err(|e| io(&tmp, e))?;
        let mut z = zip::ZipWriter::new(f);
        let deflated = zip::write::SimpleFileOptions::default()
            .compression_method(zip::CompressionMethod::Deflated)
            .last_modified_time(zip::DateTime::default());
        let stored = deflated.compression_method(zip::CompressionMethod::Stored);
        z.start_file("SystemStructure.ssd", deflated).map_err(zip_err)?;
        z.write_all(ssd.as_bytes()).map_err(|e| io(&tmp, e))?;
        for (entry, text) in texts {
            z.start_file(entry.as_str(), deflated).map_err(zip_err)?;
            z.write_all(text.as_bytes()).map_err(|e| io(&tmp, e))?;
        }
        for (entry, p) in files {
            let bytes = std::fs::read(p).map_err(|e| io(p, e))?;
            z.start_file(entry.as_str(), stored).map_err(zip_err)?;
            z.write_all(&bytes).map_err(|e| io(&tmp, e))?;
        }
        z.finish().map_err(zip_err)?;
    }
    std::fs::rename(&tmp, out).map_err(|e| io(out, e))
}
