//! Plain co-simulation of a system (`reach run`): every component initialized at the
//! start time, then fixed communication steps, Gauss-Seidel in the system's component
//! order (each component's inputs from the current store) or Jacobi (all inputs from
//! the previous step), every declared connector recorded; and `.ssp` export.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::var::Causality;
use anyhow::{bail, Result};

use ssp::{ConnectorType, Kind, SystemStructure, Value};

use crate::files::write_atomic;
use crate::load::LoadError;
use crate::simulate::isclose;
use crate::system::{Slot, Sources, System};
use crate::var::VarType;

/// What `reach run` does.
pub struct RunArgs {
    /// The system, already read (see [`ssp::archive::open`]).
    pub structure: SystemStructure,
    pub sources: Sources,
    pub stop_time: f64,
    pub step: f64,
    pub output: PathBuf,
    pub jacobi: bool,
    /// Mimic fmpy's SSP runner: Jacobi, connectors start at 0, an input connector shows
    /// its source's latest value, rows carry the time before the step, no initial row.
    pub fmpy_like: bool,
    pub logging_on: bool,
}

/// The (component, variable) pairs recorded: every declared connector (but Strings), or
/// every output of a component that declares none (which needs its FMU: it is loaded
/// once to learn them).
fn recorded(ss: &SystemStructure, sources: &Sources, logging_on: bool) -> Result<Vec<(String, String)>> {
    let mut out = Vec::new();
    let mut undeclared = Vec::new();
    for c in &ss.components {
        if c.connectors.is_empty() {
            undeclared.push(c.name.clone());
        }
        for k in &c.connectors {
            if k.ty != Some(ConnectorType::String) {
                out.push((c.name.clone(), k.name.clone()));
            }
        }
    }
    if !undeclared.is_empty() {
        let probe = System::build(ss.clone(), sources, &[], logging_on)?;
        for (ci, f) in probe.fmus().iter().enumerate() {
            if undeclared.contains(&probe.structure().components[ci].name) {
                for v in &f.vars {
                    if v.causality == Causality::Output && !matches!(v.ty, VarType::String | VarType::Other(_)) {
                        out.push((f.name.clone(), v.name.clone()));
                    }
                }
            }
        }
    }
    Ok(out)
}

/// fmpy's SSP runner starts every connector at 0 and sets every input connector each
/// step, so unconnected inputs stay 0.
fn zero_like_fmpy(sys: &mut System, t0: f64) -> Result<()> {
    sys.zero_store();
    for (ci, comp) in sys.structure().components.clone().iter().enumerate() {
        for k in &comp.connectors {
            if k.kind == Kind::Input && sys.source_slot(ci, &k.name).is_none() {
                let v = match k.ty {
                    Some(ConnectorType::Boolean) => Value::Boolean(false),
                    Some(ConnectorType::Integer) | Some(ConnectorType::Enumeration) => Value::Integer(0),
                    _ => Value::Real(0.0),
                };
                sys.fmu_mut(ci).set_value(&k.name, &v, t0)?;
            }
        }
    }
    Ok(())
}

/// One CSV row: the time, then the recorded slots.
fn row(sys: &System, cols: &[(String, Slot)], t: f64, out: &mut String) {
    let _ = write!(out, "{t:?}");
    for (_, s) in cols {
        out.push(',');
        sys.fmt_slot(*s, out);
    }
    out.push('\n');
}

/// What a co-simulation produced.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    /// Rows written (after the header).
    pub rows: usize,
    /// A component ended the simulation: (its name, the time of the last complete row).
    pub ended: Option<(String, f64)>,
}

/// One communication step of every component; `Ok(Some(c))` when component `c` ended the
/// simulation in it (the step is not recorded).
fn step_all(sys: &mut System, jacobi: bool, t: f64, h: f64) -> Result<Option<usize>> {
    let n = sys.fmus().len();
    if jacobi {
        for c in 0..n {
            sys.gather(c);
        }
    }
    for c in 0..n {
        let r = if jacobi { sys.step_gathered(c, t, h) } else { sys.step(c, t, h) };
        match r {
            Ok(()) => {}
            Err(e) if e.terminated.is_some() => return Ok(Some(c)),
            Err(e) => return Err(e.into()),
        }
    }
    Ok(None)
}

/// Run the system to `stop_time` and write the CSV. A component that ends the simulation
/// ends the run: the rows of the steps before are written, the step it ended is not.
pub fn run(a: RunArgs) -> Result<Outcome> {
    if !a.step.is_finite() || a.step <= 0.0 {
        bail!("--step must be a positive number");
    }
    let ss = a.structure;
    let t0 = ss.default_experiment.as_ref().and_then(|d| d.start_time).unwrap_or(0.0);
    if a.stop_time.is_nan() || a.stop_time <= t0 {
        bail!("--stop-time {} must be after the start time {t0}", a.stop_time);
    }
    let recorded = recorded(&ss, &a.sources, a.logging_on)?;
    let monitor: Vec<(&str, &str)> = recorded.iter().map(|(c, v)| (c.as_str(), v.as_str())).collect();
    let mut sys = System::build(ss, &a.sources, &monitor, a.logging_on)?;
    let cols: Vec<(String, Slot)> = recorded
        .iter()
        .map(|(c, v)| {
            let ci = sys.index(c).expect("a recorded component exists");
            let own = sys.slot(ci, v).expect("a recorded variable has a slot");
            let slot = if a.fmpy_like { sys.source_slot(ci, v).unwrap_or(own) } else { own };
            (format!("{c}.{v}"), slot)
        })
        .collect();
    let jacobi = a.jacobi || a.fmpy_like;
    let n = sys.fmus().len();
    for c in 0..n {
        sys.initialize(c, t0, &[])?;
    }
    // Re-read everything after all are initialized (inputs set in between).
    for c in 0..n {
        sys.read_outputs(c, t0)?;
    }
    if a.fmpy_like {
        zero_like_fmpy(&mut sys, t0)?;
    }
    let mut out = String::from("\"time\"");
    for (name, _) in &cols {
        let _ = write!(out, ",\"{name}\"");
    }
    out.push('\n');
    if !a.fmpy_like {
        row(&sys, &cols, t0, &mut out);
    }
    let mut k: u64 = 0;
    let mut ended = None;
    loop {
        let t = t0 + k as f64 * a.step;
        if t > a.stop_time || isclose(t, a.stop_time) {
            break;
        }
        let t_next = t0 + (k + 1) as f64 * a.step;
        if let Some(c) = step_all(&mut sys, jacobi, t, t_next - t)? {
            ended = Some((sys.structure().components[c].name.clone(), t));
            break;
        }
        k += 1;
        row(&sys, &cols, if a.fmpy_like { t } else { t_next }, &mut out);
    }
    for c in 0..n {
        sys.fmu_mut(c).terminate(t0 + k as f64 * a.step)?;
    }
    write_atomic(&a.output, out.as_bytes())?;
    Ok(Outcome { rows: out.lines().count() - 1, ended })
}

/// Write a system as an `.ssp`: SystemStructure.ssd with one component-level parameter
/// binding per component to `resources/<component>.ssv` (the effective parameters, with
/// the FMUs' variable names: the form libcosim and OMSimulator apply), the FMUs under
/// `resources/`, and `resources/SystemStructure.ssv`, the same parameters flat as
/// `component.variable` (not referenced by the .ssd: fmpy's SSP runner reads no bindings
/// and takes this file as its `parameter_set`).
pub fn export_ssp(ss: &SystemStructure, sources: &Sources, out: &Path) -> Result<()> {
    let mut new_sources = BTreeMap::new();
    let mut files: Vec<(String, PathBuf)> = Vec::new();
    for c in &ss.components {
        let p = sources.resolve(ss, &c.name)?;
        if !p.is_file() {
            return Err(LoadError::Missing(p).into());
        }
        let fname =
            p.file_name().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| format!("{}.fmu", c.name));
        let entry = format!("resources/{fname}");
        if files.iter().any(|(e, _)| *e == entry) {
            bail!("two components use FMU files named {fname}");
        }
        new_sources.insert(c.name.clone(), entry.clone());
        files.push((entry, p));
    }
    let mut texts = Vec::new();
    let mut bound = BTreeMap::new();
    for (c, doc) in ss.component_parameter_sets() {
        let entry = format!("resources/{c}.ssv");
        if files.iter().any(|(e, _)| *e == entry) {
            bail!("an FMU file is named {c}.ssv");
        }
        bound.insert(c, entry.clone());
        texts.push((entry, doc));
    }
    texts.push(("resources/SystemStructure.ssv".to_owned(), ssp::ssv_xml(&ss.name, &ss.all_parameters())));
    let ssd = ss.to_xml(&new_sources, ssp::Bindings::PerComponent(&bound));
    ssp::archive::write(out, &ssd, &texts, &files)?;
    Ok(())
}

/// Write the effective parameters of a system as one flat `.ssv`.
pub fn write_ssv(ss: &SystemStructure, out: &Path) -> Result<()> {
    write_atomic(out, ssp::ssv_xml(&ss.name, &ss.all_parameters()).as_bytes())
}
