//! FMUs built with pythonfmu (PyPI): their binary embeds CPython but leaves the libpython
//! symbols (`_Py_NoneStruct`, `PyDict_New`, ...) unresolved, expecting a Python host. From a
//! non-Python host such as `reach`, loading it fails with "undefined symbol" unless libpython is
//! already loaded with its symbols global. [`prepare`] does that, once per process, before the
//! FMU's library is loaded:
//!
//! - detection: the archive has `resources/slavemodule.txt` (the file pythonfmu writes to name
//!   the slave's Python module);
//! - which libpython: `$REACH_LIBPYTHON` if set (a path or a soname); else the one of the
//!   interpreter `$REACH_PYTHON` (default `python3`) reports (`sysconfig` LIBDIR/INSTSONAME);
//!   else the first of `libpython3.13.so.1.0` ... `libpython3.8.so.1.0` the dynamic loader finds;
//! - it is opened with `RTLD_NOW | RTLD_GLOBAL` and never closed.
//!
//! The FMU's Python code then runs in that interpreter (pythonfmu puts its own package and the
//! slave's script into the FMU's `resources/`, which it adds to `sys.path`), so any other
//! modules it imports must be importable by that Python.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

/// True if the extracted FMU at `archive_dir` was built by pythonfmu.
pub fn is_pythonfmu(archive_dir: &Path) -> bool {
    archive_dir.join("resources").join("slavemodule.txt").is_file()
}

fn candidates() -> Vec<PathBuf> {
    if let Some(p) = std::env::var_os("REACH_LIBPYTHON") {
        return vec![PathBuf::from(p)];
    }
    let mut v = Vec::new();
    let py = std::env::var_os("REACH_PYTHON").unwrap_or_else(|| "python3".into());
    if let Ok(o) = Command::new(&py)
        .args([
            "-c",
            "import os, sysconfig as s; print(os.path.join(s.get_config_var('LIBDIR') or '', s.get_config_var('INSTSONAME') or ''))",
        ])
        .output()
    {
        if o.status.success() {
            let p = String::from_utf8_lossy(&o.stdout).trim().to_owned();
            if !p.is_empty() {
                v.push(PathBuf::from(p));
            }
        }
    }
    for minor in (8..=13).rev() {
        v.push(PathBuf::from(format!("libpython3.{minor}.so.1.0")));
    }
    v
}

/// Loads libpython globally (once per process) so that a pythonfmu FMU's binary can be
/// loaded. Returns the library opened, or a message naming what was tried.
pub fn load_libpython() -> Result<PathBuf, String> {
    static LOADED: OnceLock<Result<PathBuf, String>> = OnceLock::new();
    LOADED
        .get_or_init(|| {
            let mut tried = Vec::new();
            for c in candidates() {
                #[cfg(unix)]
                {
                    use libloading::os::unix::{Library, RTLD_GLOBAL, RTLD_NOW};
                    // SAFETY: libpython's initializers only set up its own globals; the
                    // library is never unloaded.
                    match unsafe { Library::open(Some(&c), RTLD_NOW | RTLD_GLOBAL) } {
                        Ok(lib) => {
                            std::mem::forget(lib);
                            log::info!("pythonfmu FMU: loaded {} globally", c.display());
                            return Ok(c);
                        }
                        Err(e) => tried.push(format!("{}: {e}", c.display())),
                    }
                }
                #[cfg(not(unix))]
                tried.push(format!("{}: not supported on this platform", c.display()));
            }
            Err(format!(
                "it is a pythonfmu FMU, whose binary needs libpython loaded globally, and no libpython could be loaded \
                 (set REACH_LIBPYTHON to the library, e.g. libpython3.11.so.1.0, or REACH_PYTHON to the interpreter); tried: {}",
                tried.join("; ")
            ))
        })
        .clone()
}

/// If the extracted FMU at `archive_dir` is a pythonfmu FMU, make its binary loadable.
pub fn prepare(archive_dir: &Path) -> Result<(), String> {
    if is_pythonfmu(archive_dir) {
        load_libpython()?;
    }
    Ok(())
}
