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

use anyhow::{anyhow, bail, Context, Result};
use fmi::schema::fmi2::{Causality, Variability};

use crate::fmu::{Fmu, VarInfo, VarType};
use crate::results::write_atomic;
use crate::ssp::Value;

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
        let headers = rdr
            .headers()
            .with_context(|| format!("{}: no header line", path.display()))?
            .clone();
        if headers.is_empty() {
            bail!("{}: empty header", path.display());
        }
        let mut t = Vec::new();
        let mut raw: Vec<Vec<f64>> = vec![Vec::new(); headers.len() - 1];
        for (i, rec) in rdr.records().enumerate() {
            let rec = rec.with_context(|| format!("{}: line {}", path.display(), i + 2))?;
            if rec.len() != headers.len() {
                bail!(
                    "{}: line {} has {} fields, the header {}",
                    path.display(),
                    i + 2,
                    rec.len(),
                    headers.len()
                );
            }
            for (k, cell) in rec.iter().enumerate() {
                let v = parse_cell(cell).ok_or_else(|| {
                    anyhow!(
                        "{}: line {}: '{cell}' is not a number",
                        path.display(),
                        i + 2
                    )
                })?;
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
            bail!(
                "{}: the time column (first) is not monotonically increasing",
                path.display()
            );
        }
        let mut cols = Vec::new();
        for (k, name) in headers.iter().enumerate().skip(1) {
            let Some(vi) = fmu.vars.iter().position(|v| v.name == name) else {
                log::warn!(
                    "{}: column '{name}' is not a variable of {}; ignored",
                    path.display(),
                    fmu.file
                );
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
            if v.ty == VarType::String {
                bail!("{}: String input '{name}' is not supported", path.display());
            }
            let continuous = v.ty == VarType::Real
                && !matches!(v.variability, Variability::Discrete | Variability::Tunable);
            cols.push((vi, continuous, std::mem::take(&mut raw[k - 1])));
        }
        for v in &fmu.vars {
            if v.causality == Causality::Input
                && !cols.iter().any(|(i, _, _)| fmu.vars[*i].name == v.name)
            {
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
                VarType::String => unreachable!(),
            };
            fmu.set_value(&v.name, &val, time)?;
        }
        Ok(())
    }
}

fn parse_start(v: &VarInfo, s: &str) -> Result<Value> {
    let bad = || {
        anyhow!(
            "--start {}={s}: not a valid {} value",
            v.name,
            v.ty.as_str()
        )
    };
    Ok(match v.ty {
        VarType::Real => Value::Real(s.trim().parse().map_err(|_| bad())?),
        VarType::Integer | VarType::Enumeration => {
            Value::Integer(s.trim().parse().map_err(|_| bad())?)
        }
        VarType::Boolean => Value::Boolean(match s.trim() {
            "true" | "True" | "1" => true,
            "false" | "False" | "0" => false,
            _ => return Err(bad()),
        }),
        VarType::String => Value::String(s.to_owned()),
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

pub fn simulate(a: &SimulateArgs) -> Result<usize> {
    if a.step.is_nan() || a.step <= 0.0 || !a.step.is_finite() {
        bail!("--step must be a positive number");
    }
    let mut fmu = Fmu::load(&a.fmu, "fmu", a.logging_on)?;
    let start_time = a.start_time.or(fmu.default_start_time).unwrap_or(0.0);
    if a.stop_time.is_nan() || a.stop_time <= start_time {
        bail!(
            "--stop-time {} must be after the start time {start_time}",
            a.stop_time
        );
    }
    let mut starts = Vec::new();
    for (n, s) in &a.start_values {
        let v = fmu
            .var(n)
            .ok_or_else(|| anyhow!("--start {n}=...: {} has no variable '{n}'", fmu.file))?
            .clone();
        starts.push((v.clone(), parse_start(&v, s)?));
    }
    let input = match &a.input {
        Some(p) => Some(Input::read(p, &fmu)?),
        None => None,
    };
    // Output columns: fmpy's default (all outputs) grouped Real, Integer, Boolean.
    let names: Vec<String> = if a.record.is_empty() {
        fmu.vars
            .iter()
            .filter(|v| v.causality == Causality::Output)
            .map(|v| v.name.clone())
            .collect()
    } else {
        for n in &a.record {
            if fmu.var(n).is_none() {
                bail!("--record {n}: {} has no variable '{n}'", fmu.file);
            }
        }
        a.record.clone()
    };
    let mut cols: Vec<(String, VarType, u32)> = Vec::new();
    for group in [VarType::Real, VarType::Integer, VarType::Boolean] {
        for v in &fmu.vars {
            if names.contains(&v.name) && v.ty.storage() == group && v.name != "time" {
                cols.push((v.name.clone(), v.ty, v.vr));
            }
        }
    }
    let real_vrs: Vec<u32> = cols
        .iter()
        .filter(|c| c.1 == VarType::Real)
        .map(|c| c.2)
        .collect();
    let int_vrs: Vec<u32> = cols
        .iter()
        .filter(|c| c.1.storage() == VarType::Integer)
        .map(|c| c.2)
        .collect();
    let bool_vrs: Vec<u32> = cols
        .iter()
        .filter(|c| c.1 == VarType::Boolean)
        .map(|c| c.2)
        .collect();
    let mut rv = vec![0.0; real_vrs.len()];
    let mut iv = vec![0; int_vrs.len()];
    let mut bv = vec![0; bool_vrs.len()];

    let mut out = String::from("\"time\"");
    for c in &cols {
        let _ = write!(out, ",\"{}\"", c.0);
    }
    out.push('\n');
    let mut sample = |fmu: &mut Fmu, time: f64, out: &mut String| -> Result<()> {
        fmu.get_real(&real_vrs, &mut rv, time)?;
        if !int_vrs.is_empty() {
            fmu.get_integer(&int_vrs, &mut iv, time)?;
        }
        if !bool_vrs.is_empty() {
            fmu.get_boolean(&bool_vrs, &mut bv, time)?;
        }
        let _ = write!(out, "{time:?}");
        let (mut ri, mut ii, mut bi) = (0, 0, 0);
        for c in &cols {
            out.push(',');
            match c.1.storage() {
                VarType::Real => {
                    fmt_value(out, VarType::Real, rv[ri]);
                    ri += 1;
                }
                VarType::Integer => {
                    fmt_value(out, VarType::Integer, iv[ii] as f64);
                    ii += 1;
                }
                _ => {
                    fmt_value(out, VarType::Boolean, bv[bi] as f64);
                    bi += 1;
                }
            }
        }
        out.push('\n');
        Ok(())
    };

    let tol = fmu.default_tolerance;
    fmu.setup_experiment(tol, start_time, Some(a.stop_time))?;
    let mut remaining = Vec::new();
    for (v, val) in &starts {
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
        bail!(
            "the start values for the following variables could not be set: {}",
            unset.join(", ")
        );
    }
    if let Some(inp) = &input {
        inp.apply(&mut fmu, start_time, false)?;
    }
    fmu.exit_initialization_mode(start_time)?;
    let mut time = start_time;
    sample(&mut fmu, time, &mut out)?;
    let mut n_steps: u64 = 0;
    loop {
        if time > a.stop_time || isclose(time, a.stop_time) {
            break;
        }
        let next_regular = start_time + (n_steps + 1) as f64 * a.step;
        let mut next = next_regular;
        let next_event = input
            .as_ref()
            .map(|i| i.next_event(time))
            .unwrap_or(f64::INFINITY);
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
        fmu.do_step(time, h)?;
        time = next;
        sample(&mut fmu, time, &mut out)?;
        if isclose(time, next_regular) {
            n_steps += 1;
        }
    }
    fmu.terminate(time)?;
    write_atomic(&a.output, out.as_bytes())?;
    Ok(out.lines().count() - 1)
}
