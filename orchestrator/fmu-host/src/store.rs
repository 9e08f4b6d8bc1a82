//! The value store's plain types, shared by the system and its wiring: slots, a
//! component's step plan, its resolved parameters, where its FMU file is found.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use anyhow::{anyhow, Result};
use ssp::{SystemStructure, Value};

/// A slot in the value store.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Slot {
    Real(usize),
    Integer(usize),
    Boolean(usize),
}

#[derive(Debug, Default)]
pub(crate) struct Plan {
    pub(crate) out_r_vrs: Vec<u32>,
    pub(crate) out_r_off: usize,
    pub(crate) out_i_vrs: Vec<u32>,
    pub(crate) out_i_off: usize,
    pub(crate) out_b_vrs: Vec<u32>,
    pub(crate) out_b_off: usize,
    pub(crate) in_r_vrs: Vec<u32>,
    pub(crate) in_r_src: Vec<usize>,
    pub(crate) in_r_buf: Vec<f64>,
    pub(crate) in_i_vrs: Vec<u32>,
    pub(crate) in_i_src: Vec<usize>,
    pub(crate) in_i_buf: Vec<i32>,
    pub(crate) in_b_vrs: Vec<u32>,
    pub(crate) in_b_src: Vec<usize>,
    pub(crate) in_b_buf: Vec<i32>,
    /// (variable name, slot) of everything read into the store.
    pub(crate) read: Vec<(String, Slot)>,
    /// (connected input, slot of its source).
    pub(crate) sources: Vec<(String, Slot)>,
}

/// Resolved parameters of one component: (variable, value) after checks.
pub type Params = Vec<(String, Value)>;

/// How to find the FMU files: overrides per component name, and a fallback folder
/// searched by file name when a source does not exist.
#[derive(Debug, Clone, Default)]
pub struct Sources {
    pub overrides: BTreeMap<String, PathBuf>,
    pub fallback_dirs: Vec<PathBuf>,
}

impl Sources {
    pub fn resolve(&self, ss: &SystemStructure, comp: &str) -> Result<PathBuf> {
        if let Some(p) = self.overrides.get(comp) {
            return Ok(p.clone());
        }
        let c = ss.component(comp).ok_or_else(|| anyhow!("{}: no component '{comp}'", ss.path.display()))?;
        let p = ss.source_path(c);
        if p.is_file() {
            return Ok(p);
        }
        if let Some(fname) = Path::new(&c.source).file_name() {
            for d in &self.fallback_dirs {
                let q = d.join(fname);
                if q.is_file() {
                    return Ok(q);
                }
            }
        }
        Ok(p)
    }
}
