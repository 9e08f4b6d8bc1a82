//! Finding the repository's files from wherever `reach` runs: the default system, the
//! built FMUs, the bench's reference script.

use std::path::{Path, PathBuf};

use anyhow::{bail, Result};

/// The default system, relative to the repository root.
pub const DEFAULT_SYSTEM: &str = "systems/paper/SystemStructure.ssd";
/// The system with only the values the paper states (every open choice at the FMUs' start
/// values), for substitute FMUs that lack the calibrated parameters of [`DEFAULT_SYSTEM`].
pub const STATED_SYSTEM: &str = "systems/paper-stated/SystemStructure.ssd";

/// `rel` (a file path relative to the repository root) searched upwards from the
/// current folder, then from the folder of the `reach` executable (inside the
/// repository's target folder).
pub fn find_upwards(rel: &str) -> Option<PathBuf> {
    let mut starts = Vec::new();
    if let Ok(cwd) = std::env::current_dir() {
        starts.push(cwd);
    }
    if let Ok(exe) = std::env::current_exe() {
        if let Some(d) = exe.parent() {
            starts.push(d.to_owned());
        }
    }
    starts.iter().flat_map(|s| s.ancestors().map(|a| a.join(rel)).collect::<Vec<_>>()).find(|p| p.is_file())
}

/// `systems/paper/SystemStructure.ssd` of the repository (see [`find_upwards`]).
pub fn default_system() -> Result<PathBuf> {
    match find_upwards(DEFAULT_SYSTEM) {
        Some(p) => Ok(p),
        None => bail!(
            "cannot find the default system {DEFAULT_SYSTEM} above the current folder or the reach executable; pass --system FILE.ssd"
        ),
    }
}

/// Folders searched (by file name) for an FMU whose source path does not exist:
/// `$CARGO_TARGET_DIR/fmu` and the `fmu` folder of the target folder holding the
/// `reach` executable (`target/<profile>/reach` -> `target/fmu`).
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

/// `p` made absolute (against the current folder), as run files record paths.
pub fn absolute(p: &Path) -> PathBuf {
    std::path::absolute(p).unwrap_or_else(|_| p.to_owned())
}
