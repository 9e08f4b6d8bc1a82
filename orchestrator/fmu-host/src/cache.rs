//! One extraction of each FMU file per process: FMUs loaded again (the report's and the
//! bench's extra rigs, the runs of a sweep) share the unpacked folder while any of their
//! instances lives. The key is the file's canonical path, size and modification time, so
//! a rebuilt FMU is unpacked anew. An FMU that declares
//! `canBeInstantiatedOnlyOncePerProcess` is never shared: each instance gets its own copy
//! of the binary.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, Weak};
use std::time::SystemTime;

type Key = (PathBuf, u64, Option<SystemTime>);

fn key(path: &Path) -> Option<Key> {
    let meta = std::fs::metadata(path).ok()?;
    Some((std::fs::canonicalize(path).ok()?, meta.len(), meta.modified().ok()))
}

/// A cache of shared values by FMU file (one per unpacked kind).
pub struct Cache<T> {
    map: Mutex<BTreeMap<Key, Weak<T>>>,
}

impl<T> Cache<T> {
    pub const fn new() -> Cache<T> {
        Cache { map: Mutex::new(BTreeMap::new()) }
    }

    /// The live value for `path`, or `make()`'s, remembered unless `shareable` says no
    /// (then the caller's value is its own).
    pub fn get_or<E>(
        &self,
        path: &Path,
        make: impl FnOnce() -> Result<T, E>,
        shareable: impl Fn(&T) -> bool,
    ) -> Result<Arc<T>, E> {
        let k = key(path);
        if let Some(k) = &k {
            let map = self.map.lock().unwrap_or_else(|e| e.into_inner());
            if let Some(v) = map.get(k).and_then(Weak::upgrade) {
                return Ok(v);
            }
        }
        let v = Arc::new(make()?);
        if let Some(k) = k {
            if shareable(&v) {
                let mut map = self.map.lock().unwrap_or_else(|e| e.into_inner());
                map.retain(|_, w| w.strong_count() > 0);
                map.insert(k, Arc::downgrade(&v));
            }
        }
        Ok(v)
    }

    /// How many unpacked FMUs are live (for tests).
    pub fn live(&self) -> usize {
        let map = self.map.lock().unwrap_or_else(|e| e.into_inner());
        map.values().filter(|w| w.strong_count() > 0).count()
    }
}

impl<T> Default for Cache<T> {
    fn default() -> Self {
        Self::new()
    }
}
