//! `reach simulate`: one FMU from an input CSV to an output CSV, with fmpy's call order
//! and input interpolation (so results match `fmpy simulate`).
//!
//! fmpy (simulateCS, FMI 2.0): Instantiate; SetupExperiment(tolerance of the default
//! experiment, start, stop); start values settable in instantiated state;
//! EnterInitializationMode; the remaining start values; inputs at t0;
//! ExitInitializationMode; record t0; then per step: inputs at t (continuous inputs
//! linearly interpolated, discrete ones after events), DoStep(t, t_next - t),
//! record t_next, where t_next = t0 + (n + 1) * step.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::var::{Causality, Variability};
use anyhow::{anyhow, bail, Context, Result};

use crate::files::write_atomic;
use crate::fmu::{Fmu, VarInfo, VarType};
use ssp::Value;

pub struct SimulateArgs {
    pub fmu: PathBuf,
    pub input: Option<PathBuf>,
    pub output: PathBuf,
    pub stop_time: f64,
    pub step: f64,
    pub start_time: Option<f64>,
    pub start_values: Vec<(String, String)>,
    pub record: Vec<String>,
    pub logging_on: bool,
}

/// Python's math.isclose with its defaults (rel_tol = 1e-9, abs_tol = 0).
pub fn isclose(a: f64, b: f64) -> bool {
    a == b || (a - b).abs() <= 1e-9 * a.abs().max(b.abs())
}

/// Input signals: a time column and one column per FMU input.
pub struct Input {
    pub t: Vec<f64>,
    /// (variable index in the FMU, continuous?, values)
    cols: Vec<(usize, bool, Vec<f64>)>,
    events: Vec<f64>,
}

fn parse_cell(s: &str) -> Option<f64> {
    let s = s.trim();
    match s {
        "true" | "True" | "TRUE" => Some(1.0),
        "false" | "False" | "FALSE" => Some(0.0),
        _ => s.parse::<f64>().ok(),
    }
}

impl Input {
    pub fn read(path: &Path, fmu: &Fmu) -> Result<Input> {
        let mut rdr = csv::ReaderBuilder::new()
            .trim(csv::Trim::All)
            .from_path(path)
            .with_context(|| format!("cannot read input file {}", path.display()))?;
        let headers = rdr.headers().with_context(|| format!("{}: no header line", path.display()))?.clone();
        if headers.is_empty() {
            bail!("{}: empty header", path.display());
        }
        let mut t = Vec::new();
        let mut raw: Vec<Vec<f64>> = vec![Vec::new(); headers.len() - 1];
        for (i, rec) in rdr.records().enumerate() {
            let rec = rec.with_context(|| format!("{}: line {}", path.display(), i + 2))?;
            if rec.len() != headers.len() {
                bail!("{}: line {} has {} fields, the header {}", path.display(), i + 2, rec.len(), headers.len());
            }
            for (k, cell) in rec.iter().enumerate() {
                let v = parse_cell(cell)
                    .ok_or_else(|| anyhow!("{}: line {}: '{cell}' is not a number", path.display(), i + 2))?;
                if k == 0 {
                    t.push(v);
                } else {
                    raw[k - 1].push(v);
                }
            }
        }
        if t.is_empty() {
            bail!("{}: no data rows", path.display());
        }
        if t.windows(2).any(|w| w[1] < w[0]) {
            bail!("{}: the time column (first) is not monotonically increasing", path.display());
        }
        let mut cols = Vec::new();
        for (k, name) in headers.iter().enumerate().skip(1) {
            let Some(vi) = fmu.vars.iter().position(|v| v.name == name) else {
                log::warn!("{}: column '{name}' is not a variable of {}; ignored", path.display(), fmu.file);
                continue;
            };
            let v = &fmu.vars[vi];
            if v.causality != Causality::Input && v.variability != Variability::Tunable {
                log::warn!(
                    "{}: column '{name}' is {} in {}, not an input; ignored",
                    path.display(),
                    v.describe(),
                    fmu.file
                );
                continue;
            }
            if matches!(v.ty, VarType::String | VarType::Other(_)) {
                bail!("{}: {} input '{name}' is not supported", path.display(), v.ty.as_str());
            }
            let continuous =
                v.ty == VarType::Real && !matches!(v.variability, Variability::Discrete | Variability::Tunable);
            cols.push((vi, continuous, std::mem::take(&mut raw[k - 1])));
        }
        for v in &fmu.vars {
            if v.causality == Causality::Input && !cols.iter().any(|(i, _, _)| fmu.vars[*i].name == v.name) {
                log::warn!("missing input for variable \"{}\"", v.name);
            }
        }
        // Events as fmpy finds them: repeated time stamps, and changes of discrete inputs.
        let mut events = Vec::new();
        if t.len() >= 2 {
            for i in 0..t.len() - 1 {
                if t[i + 1] == t[i] {
                    events.push(t[i]);
                }
            }
            for (vi, _, y) in &cols {
                let v = &fmu.vars[*vi];
                if matches!(v.variability, Variability::Discrete | Variability::Tunable) {
                    for i in 0..y.len() - 1 {
                        if y[i + 1] != y[i] {
                            events.push(t[i + 1]);
                        }
                    }
                }
            }
        }
        events.push(f64::INFINITY);
        events.sort_by(|a, b| a.partial_cmp(b).unwrap());
        events.dedup();
        Ok(Input { t, cols, events })
    }

    fn next_event(&self, time: f64) -> f64 {
        for &e in &self.events {
            if e > time && !isclose(e, time) {
                return e;
            }
        }
        f64::INFINITY
    }

    /// fmpy's `Input.interpolate` for one column.
    fn interpolate(&self, y: &[f64], time: f64, discrete: bool, after_event: bool) -> f64 {
        let t = &self.t;
        if t.len() < 2 {
            return y[0];
        }
        let i0 = t.partition_point(|&x| x < time); // numpy searchsorted, side='left'
        if i0 == 0 {
            return y[0];
        }
        if i0 == t.len() {
            return y[t.len() - 1];
        }
        if discrete {
            let mut i = i0 - 1;
            if after_event {
                while i + 1 < t.len() && (t[i + 1] < time || isclose(time, t[i + 1])) {
                    i += 1;
                }
            }
            return y[i];
        }
        let mut i0 = i0;
        if isclose(time, t[i0]) && i0 < t.len() - 1 && isclose(t[i0], t[i0 + 1]) {
            if after_event {
                while i0 < t.len() - 1 && isclose(t[i0], t[i0 + 1]) {
                    i0 += 1;
                }
            }
            return y[i0];
        }
        let i1 = i0;
        let i0 = i0 - 1;
        let (t0, t1) = (t[i0], t[i1]);
        let w0 = (t1 - time) / (t1 - t0);
        let w1 = 1.0 - w0;
        w0 * y[i0] + w1 * y[i1]
    }

    /// Set every input at `time` (fmpy's `apply(time, after_event=...)`).
    pub fn apply(&self, fmu: &mut Fmu, time: f64, after_event: bool) -> Result<()> {
        for (vi, continuous, y) in &self.cols {
            let v = fmu.vars[*vi].clone();
            let x = self.interpolate(y, time, !continuous, after_event);
            let val = match v.ty {
                VarType::Real => Value::Real(x),
                VarType::Integer | VarType::Enumeration => Value::Integer(x as i64),
                VarType::Boolean => Value::Boolean(x != 0.0),
                VarType::String | VarType::Other(_) => unreachable!("refused by Input::read"),
            };
            fmu.set_value(&v.name, &val, time)?;
        }
        Ok(())
    }
}

fn parse_start(v: &VarInfo, s: &str) -> Result<Value> {
    let bad = || anyhow!("--start {}={s}: not a valid {} value", v.name, v.ty.as_str());
    Ok(match v.ty {
        VarType::Real => Value::Real(s.trim().parse().map_err(|_| bad())?),
        VarType::Integer | VarType::Enumeration => Value::Integer(s.trim().parse().map_err(|_| bad())?),
        VarType::Boolean => Value::Boolean(match s.trim() {
            "true" | "True" | "1" => true,
            "false" | "False" | "0" => false,
            _ => return Err(bad()),
        }),
        VarType::String => Value::String(s.to_owned()),
        VarType::Other(t) => bail!("--start {}: {t} variables are not supported", v.name),
    })
}

fn fmt_value(out: &mut String, ty: VarType, x: f64) {
    match ty {
        VarType::Real => {
            let _ = write!(out, "{x:?}");
        }
        _ => {
            let _ = write!(out, "{}", x as i64);
        }
    }
}

/// The recorded columns: fmpy's default (all outputs) or `record`, grouped Real,
/// Integer, Boolean: (name, type, value reference).
fn columns(fmu: &Fmu, record: &[String]) -> Result<Vec<(String, VarType, u32)>> {
    let names: Vec<String> = if record.is_empty() {
        fmu.vars.iter().filter(|v| v.causality == Causality::Output).map(|v| v.name.clone()).collect()
    } else {
        for n in record {
            match fmu.var(n) {
                None => bail!("--record {n}: {} has no variable '{n}'", fmu.file),
                Some(v) if matches!(v.ty, VarType::String | VarType::Other(_)) => {
                    bail!("--record {n}: {} variables cannot be recorded", v.ty.as_str())
                }
                Some(_) => {}
            }
        }
        record.to_vec()
    };
    let mut cols = Vec::new();
    for group in [VarType::Real, VarType::Integer, VarType::Boolean] {
        for v in &fmu.vars {
            if names.contains(&v.name) && v.ty.storage() == group && v.name != "time" {
                cols.push((v.name.clone(), v.ty, v.vr));
            }
        }
    }
    Ok(cols)
}

/// Reads the recorded columns at each communication point into CSV rows.
struct Sampler {
    cols: Vec<(String, VarType, u32)>,
    vrs: [Vec<u32>; 3],
    real: Vec<f64>,
    int: Vec<i32>,
    boolean: Vec<i32>,
}

impl Sampler {
    fn new(cols: Vec<(String, VarType, u32)>) -> Sampler {
        let of = |t: VarType| -> Vec<u32> { cols.iter().filter(|c| c.1.storage() == t).map(|c| c.2).collect() };
        let vrs = [of(VarType::Real), of(VarType::Integer), of(VarType::Boolean)];
        Sampler { real: vec![0.0; vrs[0].len()], int: vec![0; vrs[1].len()], boolean: vec![0; vrs[2].len()], vrs, cols }
    }

    fn header(&self) -> String {
        let mut out = String::from("\"time\"");
        for c in &self.cols {
            let _ = write!(out, ",\"{}\"", c.0);
        }
        out.push('\n');
        out
    }

    fn sample(&mut self, fmu: &mut Fmu, time: f64, out: &mut String) -> Result<()> {
        fmu.get_real(&self.vrs[0], &mut self.real, time)?;
        if !self.vrs[1].is_empty() {
            fmu.get_integer(&self.vrs[1], &mut self.int, time)?;
        }
        if !self.vrs[2].is_empty() {
            fmu.get_boolean(&self.vrs[2], &mut self.boolean, time)?;
        }
        let _ = write!(out, "{time:?}");
        let (mut ri, mut ii, mut bi) = (0, 0, 0);
        for c in &self.cols {
            out.push(',');
            match c.1.storage() {
                VarType::Real => {
                    fmt_value(out, VarType::Real, self.real[ri]);
                    ri += 1;
                }
                VarType::Integer => {
                    fmt_value(out, VarType::Integer, self.int[ii] as f64);
                    ii += 1;
                }
                _ => {
                    fmt_value(out, VarType::Boolean, self.boolean[bi] as f64);
                    bi += 1;
                }
            }
        }
        out.push('\n');
        Ok(())
    }
}

/// fmpy's initialization: SetupExperiment, the start values settable in the instantiated
/// state, EnterInitializationMode, the remaining start values, the inputs at t0,
/// ExitInitializationMode.
fn initialize(
    fmu: &mut Fmu,
    start_time: f64,
    stop_time: f64,
    starts: &[(VarInfo, Value)],
    input: Option<&Input>,
) -> Result<()> {
    let tol = fmu.default_tolerance;
    fmu.setup_experiment(tol, start_time, Some(stop_time))?;
    let mut remaining = Vec::new();
    for (v, val) in starts {
        if v.settable_in_instantiated() {
            fmu.set_value(&v.name, val, start_time)?;
        } else {
            remaining.push((v, val));
        }
    }
    fmu.enter_initialization_mode(start_time)?;
    let mut unset = Vec::new();
    for (v, val) in remaining {
        if v.settable_in_initialization_mode() {
            fmu.set_value(&v.name, val, start_time)?;
        } else {
            unset.push(v.name.clone());
        }
    }
    if !unset.is_empty() {
        bail!("the start values for the following variables could not be set: {}", unset.join(", "));
    }
    if let Some(inp) = input {
        inp.apply(fmu, start_time, false)?;
    }
    fmu.exit_initialization_mode(start_time)?;
    Ok(())
}

/// What a simulation produced.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    /// Rows written (after the header).
    pub rows: usize,
    /// The FMU ended the simulation at this time (before the stop time), as FMI allows
    /// (FMI 2.0: fmi2Discard with fmi2Terminated; FMI 3.0: terminateSimulation).
    pub ended_at: Option<f64>,
}

/// Simulate one FMU as `fmpy simulate` does and write the output CSV. An FMU that ends
/// the simulation ends it as in fmpy: the last row at the time it reached (FMI 2.0: its
/// fmi2LastSuccessfulTime; FMI 3.0: the communication point), then fmi2Terminate /
/// fmi3Terminate.
pub fn simulate(a: &SimulateArgs) -> Result<Outcome> {
    if !a.step.is_finite() || a.step <= 0.0 {
        bail!("--step must be a positive number");
    }
    let mut fmu = Fmu::load(&a.fmu, "fmu", a.logging_on)?;
    let start_time = a.start_time.or(fmu.default_start_time).unwrap_or(0.0);
    if a.stop_time.is_nan() || a.stop_time <= start_time {
        bail!("--stop-time {} must be after the start time {start_time}", a.stop_time);
    }
    let mut starts = Vec::new();
    for (n, s) in &a.start_values {
        let v = fmu.var(n).ok_or_else(|| anyhow!("--start {n}=...: {} has no variable '{n}'", fmu.file))?.clone();
        let value = parse_start(&v, s)?;
        starts.push((v, value));
    }
    let input = match &a.input {
        Some(p) => Some(Input::read(p, &fmu)?),
        None => None,
    };
    let mut sampler = Sampler::new(columns(&fmu, &a.record)?);
    let mut out = sampler.header();
    initialize(&mut fmu, start_time, a.stop_time, &starts, input.as_ref())?;
    let mut time = start_time;
    sampler.sample(&mut fmu, time, &mut out)?;
    let mut n_steps: u64 = 0;
    let mut ended_at = None;
    loop {
        if time > a.stop_time || isclose(time, a.stop_time) {
            break;
        }
        let next_regular = start_time + (n_steps + 1) as f64 * a.step;
        let mut next = next_regular;
        let next_event = input.as_ref().map(|i| i.next_event(time)).unwrap_or(f64::INFINITY);
        if fmu.can_handle_variable_step && next > next_event && !isclose(next, next_event) {
            next = next_event;
        }
        if next > a.stop_time && !isclose(next, a.stop_time) {
            if fmu.can_handle_variable_step {
                next = a.stop_time;
            } else {
                break;
            }
        }
        let h = next - time;
        if let Some(inp) = &input {
            inp.apply(&mut fmu, time, true)?;
        }
        match fmu.do_step(time, h) {
            Ok(()) => time = next,
            Err(e) if e.terminated.is_some() => {
                time = match fmu.version {
                    crate::fmu::FmiVersion::V2 => e.terminated.unwrap_or(next),
                    crate::fmu::FmiVersion::V3 => next,
                };
                sampler.sample(&mut fmu, time, &mut out)?;
                ended_at = Some(time);
                break;
            }
            Err(e) => return Err(e.into()),
        }
        sampler.sample(&mut fmu, time, &mut out)?;
        if isclose(time, next_regular) {
            n_steps += 1;
        }
    }
    fmu.terminate(time)?;
    write_atomic(&a.output, out.as_bytes())?;
    Ok(Outcome { rows: out.lines().count() - 1, ended_at })
}
