//! `reach run`: plain co-simulation of an .ssd or .ssp (no trials), and
//! `reach export-ssp`: the default system as an .ssp archive.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use fmi::schema::fmi2::Causality;

use crate::fmu::VarType;
use crate::locate;
use crate::results::write_atomic;
use crate::ssp::{self, SystemStructure};
use crate::system::{Sources, System};

pub struct RunArgs {
    pub system: PathBuf,
    pub stop_time: f64,
    pub step: f64,
    pub output: PathBuf,
    pub jacobi: bool,
    /// Mimic fmpy's SSP runner: Jacobi, connectors start at 0, an input connector shows
    /// its source's latest value, rows carry the time before the step, no initial row.
    pub fmpy_like: bool,
    pub overrides: BTreeMap<String, PathBuf>,
    /// `--set COMPONENT.NAME=VALUE` parameter overrides, applied after the system's own.
    pub set: Vec<String>,
    pub logging_on: bool,
}

/// An .ssd, or an .ssp unpacked into a temporary folder (kept alive with it).
pub struct Opened {
    pub structure: SystemStructure,
    _dir: Option<tempfile::TempDir>,
}

pub fn open_system(path: &Path) -> Result<Opened> {
    if path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("ssp"))
    {
        let f = File::open(path).with_context(|| format!("cannot open {}", path.display()))?;
        let mut zip = zip::ZipArchive::new(f)
            .with_context(|| format!("{} is not a zip archive (.ssp)", path.display()))?;
        let dir = tempfile::Builder::new().prefix("reach-ssp").tempdir()?;
        zip.extract(dir.path())
            .with_context(|| format!("cannot unpack {}", path.display()))?;
        let ssd = dir.path().join("SystemStructure.ssd");
        if !ssd.is_file() {
            bail!(
                "{}: no SystemStructure.ssd at the archive's root",
                path.display()
            );
        }
        let mut structure =
            SystemStructure::read(&ssd).with_context(|| format!("in {}", path.display()))?;
        structure.path = ssd;
        Ok(Opened {
            structure,
            _dir: Some(dir),
        })
    } else {
        Ok(Opened {
            structure: SystemStructure::read(path)?,
            _dir: None,
        })
    }
}

pub fn run(a: &RunArgs) -> Result<usize> {
    if a.step.is_nan() || a.step <= 0.0 || !a.step.is_finite() {
        bail!("--step must be a positive number");
    }
    let opened = open_system(&a.system)?;
    let mut ss = opened.structure.clone();
    ss.apply_set_args(&a.set)?;
    let t0 = ss
        .default_experiment
        .as_ref()
        .and_then(|d| d.start_time)
        .unwrap_or(0.0);
    if a.stop_time.is_nan() || a.stop_time <= t0 {
        bail!(
            "--stop-time {} must be after the start time {t0}",
            a.stop_time
        );
    }
    // Record every declared connector (or all outputs of components declaring none).
    let mut monitor_owned: Vec<(String, String)> = Vec::new();
    let mut undeclared = Vec::new();
    for c in &ss.components {
        if c.connectors.is_empty() {
            undeclared.push(c.name.clone());
        }
        for k in &c.connectors {
            if k.ty != Some(ssp::ConnectorType::String) {
                monitor_owned.push((c.name.clone(), k.name.clone()));
            }
        }
    }
    let sources = Sources {
        overrides: a.overrides.clone(),
        fallback_dirs: locate::fmu_dirs(),
    };
    // Components without declared connectors: record their outputs (needs the FMU, so
    // build once to learn them, cheaply: the model description is read at load).
    let mut sys = if undeclared.is_empty() {
        let monitor: Vec<(&str, &str)> = monitor_owned
            .iter()
            .map(|(a, b)| (a.as_str(), b.as_str()))
            .collect();
        System::build(ss, &sources, &monitor, a.logging_on)?
    } else {
        let probe = System::build(ss.clone(), &sources, &[], a.logging_on)?;
        for (ci, f) in probe.comps.iter().enumerate() {
            if undeclared.contains(&probe.structure.components[ci].name) {
                for v in &f.vars {
                    if v.causality == Causality::Output && v.ty != VarType::String {
                        monitor_owned.push((f.name.clone(), v.name.clone()));
                    }
                }
            }
        }
        drop(probe);
        let monitor: Vec<(&str, &str)> = monitor_owned
            .iter()
            .map(|(a, b)| (a.as_str(), b.as_str()))
            .collect();
        System::build(ss, &sources, &monitor, a.logging_on)?
    };
    let cols: Vec<(String, crate::system::Slot)> = monitor_owned
        .iter()
        .map(|(c, v)| {
            let ci = sys.index(c).unwrap();
            let own = sys.slot(ci, v).unwrap();
            let slot = if a.fmpy_like {
                sys.source_slot(ci, v).unwrap_or(own)
            } else {
                own
            };
            (format!("{c}.{v}"), slot)
        })
        .collect();
    let jacobi = a.jacobi || a.fmpy_like;
    let n = sys.comps.len();
    for c in 0..n {
        sys.initialize(c, t0, &[])?;
    }
    // Re-read everything after all are initialized (inputs set in between).
    for c in 0..n {
        sys.read_outputs(c, t0)?;
    }
    if a.fmpy_like {
        sys.zero_store();
        // fmpy sets every input connector each step from its value, which stays 0 for
        // unconnected ones.
        for (ci, comp) in sys.structure.components.clone().iter().enumerate() {
            for k in &comp.connectors {
                if k.kind == ssp::Kind::Input && sys.source_slot(ci, &k.name).is_none() {
                    let v = match k.ty {
                        Some(ssp::ConnectorType::Boolean) => ssp::Value::Boolean(false),
                        Some(ssp::ConnectorType::Integer)
                        | Some(ssp::ConnectorType::Enumeration) => ssp::Value::Integer(0),
                        _ => ssp::Value::Real(0.0),
                    };
                    sys.comps[ci].set_value(&k.name, &v, t0)?;
                }
            }
        }
    }
    let mut out = String::from("\"time\"");
    for (name, _) in &cols {
        let _ = write!(out, ",\"{name}\"");
    }
    out.push('\n');
    let row = |sys: &System, t: f64, out: &mut String| {
        let _ = write!(out, "{t:?}");
        for (_, s) in &cols {
            match s {
                crate::system::Slot::Real(i) => {
                    let _ = write!(out, ",{:?}", sys.real[*i]);
                }
                crate::system::Slot::Integer(i) => {
                    let _ = write!(out, ",{}", sys.int[*i]);
                }
                crate::system::Slot::Boolean(i) => {
                    let _ = write!(out, ",{}", sys.boolean[*i]);
                }
            }
        }
        out.push('\n');
    };
    if !a.fmpy_like {
        row(&sys, t0, &mut out);
    }
    let mut k: u64 = 0;
    loop {
        let t = t0 + k as f64 * a.step;
        if t > a.stop_time || crate::simulate::isclose(t, a.stop_time) {
            break;
        }
        let t_next = t0 + (k + 1) as f64 * a.step;
        let h = t_next - t;
        if jacobi {
            for c in 0..n {
                sys.gather(c);
            }
            for c in 0..n {
                sys.step_gathered(c, t, h)?;
            }
        } else {
            for c in 0..n {
                sys.step(c, t, h)?;
            }
        }
        k += 1;
        row(&sys, if a.fmpy_like { t } else { t_next }, &mut out);
    }
    for c in 0..n {
        sys.comps[c].terminate(t0 + k as f64 * a.step)?;
    }
    write_atomic(&a.output, out.as_bytes())?;
    Ok(out.lines().count() - 1)
}

/// Write a system as an .ssp: SystemStructure.ssd, resources/<FMUs>, and
/// resources/SystemStructure.ssv with every effective parameter (`component.variable`),
/// which is what fmpy's SSP runner needs as its `parameter_set`.
pub fn export_ssp(system: &Path, overrides: &BTreeMap<String, PathBuf>, out: &Path) -> Result<()> {
    let ss = SystemStructure::read(system)?;
    let sources = Sources {
        overrides: overrides.clone(),
        fallback_dirs: locate::fmu_dirs(),
    };
    let mut new_sources = BTreeMap::new();
    let mut files = Vec::new();
    for c in &ss.components {
        let p = sources.resolve(&ss, &c.name)?;
        if !p.is_file() {
            return Err(crate::fmu::LoadError::Missing(p).into());
        }
        let fname = p
            .file_name()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| format!("{}.fmu", c.name));
        let entry = format!("resources/{fname}");
        if files.iter().any(|(e, _): &(String, PathBuf)| *e == entry) {
            bail!("two components use FMU files named {fname}");
        }
        new_sources.insert(c.name.clone(), entry.clone());
        files.push((entry, p));
    }
    let ssd = ss.to_xml(&new_sources, Some("resources/SystemStructure.ssv"));
    let ssv = ssp::ssv_xml(&ss.name, &ss.all_parameters());
    let tmp = out.with_extension("ssp.tmp");
    {
        let f = File::create(&tmp).with_context(|| format!("cannot write {}", tmp.display()))?;
        let mut z = zip::ZipWriter::new(f);
        // Fixed timestamps: the same inputs give the same archive bytes.
        let opts = zip::write::SimpleFileOptions::default()
            .compression_method(zip::CompressionMethod::Deflated)
            .last_modified_time(zip::DateTime::default());
        z.start_file("SystemStructure.ssd", opts)?;
        z.write_all(ssd.as_bytes())?;
        z.start_file("resources/SystemStructure.ssv", opts)?;
        z.write_all(ssv.as_bytes())?;
        for (entry, p) in &files {
            let bytes = std::fs::read(p).with_context(|| format!("cannot read {}", p.display()))?;
            // FMUs are already compressed.
            let stored = zip::write::SimpleFileOptions::default()
                .compression_method(zip::CompressionMethod::Stored)
                .last_modified_time(zip::DateTime::default());
            z.start_file(entry.as_str(), stored)?;
            z.write_all(&bytes)?;
        }
        z.finish()?;
    }
    std::fs::rename(&tmp, out)
        .with_context(|| format!("cannot rename {} to {}", tmp.display(), out.display()))?;
    Ok(())
}

/// Write the effective parameters of a system as one flat .ssv.
pub fn write_ssv(system: &Path, out: &Path) -> Result<()> {
    let ss = SystemStructure::read(system)?;
    write_atomic(out, ssp::ssv_xml(&ss.name, &ss.all_parameters()).as_bytes())
}
