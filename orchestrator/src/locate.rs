//! Finding the default system and the project's built FMUs.

use std::path::{Path, PathBuf};

use anyhow::{bail, Result};

/// The default system, relative to the repository root.
pub const DEFAULT_SYSTEM: &str = "systems/paper/SystemStructure.ssd";

fn ancestors_with(start: &Path, rel: &str) -> Option<PathBuf> {
    start.ancestors().map(|a| a.join(rel)).find(|p| p.is_file())
}

/// `systems/paper/SystemStructure.ssd`, searched upwards from the current folder and
/// from the folder of the `reach` executable (inside the repository's target folder).
pub fn default_system() -> Result<PathBuf> {
    if let Ok(cwd) = std::env::current_dir() {
        if let Some(p) = ancestors_with(&cwd, DEFAULT_SYSTEM) {
            return Ok(p);
        }
    }
    if let Ok(exe) = std::env::current_exe() {
        if let Some(dir) = exe.parent() {
            if let Some(p) = ancestors_with(dir, DEFAULT_SYSTEM) {
                return Ok(p);
            }
        }
    }
    bail!(
        "cannot find the default system {DEFAULT_SYSTEM} above the current folder or the reach executable; pass --system FILE.ssd"
    )
}

/// Folders searched (by file name) for an FMU whose source path does not exist:
/// `$CARGO_TARGET_DIR/fmu` and the `fmu` folder of the target folder holding the
/// `reach` executable (target/<profile>/reach -> target/fmu).
pub fn fmu_dirs() -> Vec<PathBuf> {
    let mut out = Vec::new();
    if let Some(t) = std::env::var_os("CARGO_TARGET_DIR") {
        out.push(PathBuf::from(t).join("fmu"));
    }
    if let Ok(exe) = std::env::current_exe() {
        for a in exe.ancestors().skip(1).take(3) {
            let d = a.join("fmu");
            if d.is_dir() && !out.contains(&d) {
                out.push(d);
            }
        }
    }
    out
}
