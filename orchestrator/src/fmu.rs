//! One FMI 2.0 co-simulation FMU, imported and instantiated with the `fmi` crate.
//!
//! Every call's status is checked: `Discard`, `Error` and `Fatal` become an
//! [`FmuCallError`] naming the function, the instance, the FMU file, the time and the
//! FMU's last log line. The success path allocates nothing.

use std::collections::HashMap;
use std::ffi::CString;
use std::path::{Path, PathBuf};

use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation, Common, FmuState, InstanceCS};
use fmi::fmi2::{Fmi2Error, Fmi2Res};
use fmi::schema::fmi2::{Causality, Initial, ScalarVariableElement, Variability};
use fmi::traits::FmiImport;

use crate::logcap;
use crate::ssp::Value;

/// Variable type of an FMI 2.0 scalar variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VarType {
    Real,
    Integer,
    Boolean,
    String,
    Enumeration,
}

impl VarType {
    pub fn as_str(&self) -> &'static str {
        match self {
            VarType::Real => "Real",
            VarType::Integer => "Integer",
            VarType::Boolean => "Boolean",
            VarType::String => "String",
            VarType::Enumeration => "Enumeration",
        }
    }
    /// Types that share a store (Enumeration is an Integer in FMI 2.0).
    pub fn storage(&self) -> VarType {
        match self {
            VarType::Enumeration => VarType::Integer,
            t => *t,
        }
    }
}

#[derive(Debug, Clone)]
pub struct VarInfo {
    pub name: String,
    pub vr: u32,
    pub causality: Causality,
    pub variability: Variability,
    pub initial: Option<Initial>,
    pub ty: VarType,
    pub start: Option<Value>,
}

impl VarInfo {
    /// The effective `initial` (FMI 2.0 table of defaults when absent).
    pub fn effective_initial(&self) -> Option<Initial> {
        if let Some(i) = &self.initial {
            return Some(i.clone());
        }
        match (&self.causality, self.variability) {
            (Causality::Input, _) | (Causality::Independent, _) => None,
            (_, Variability::Constant) => Some(Initial::Exact),
            (Causality::Parameter, _) => Some(Initial::Exact),
            (Causality::CalculatedParameter, _) => Some(Initial::Calculated),
            (Causality::Output, _) => Some(Initial::Calculated),
            (Causality::Local, _) => Some(Initial::Calculated),
        }
    }
    /// Can be set before fmi2EnterInitializationMode (fmpy's `settable_in_instantiated`).
    pub fn settable_in_instantiated(&self) -> bool {
        self.causality == Causality::Input
            || (self.variability != Variability::Constant
                && matches!(
                    self.effective_initial(),
                    Some(Initial::Exact | Initial::Approx)
                ))
    }
    /// Can be set in initialization mode (fmpy's `settable_in_initialization_mode`).
    pub fn settable_in_initialization_mode(&self) -> bool {
        self.causality == Causality::Input
            || (self.variability != Variability::Constant
                && matches!(self.effective_initial(), Some(Initial::Exact)))
    }
    pub fn describe(&self) -> String {
        format!("{} {}", causality_str(&self.causality), self.ty.as_str())
    }
}

pub fn causality_str(c: &Causality) -> &'static str {
    match c {
        Causality::Parameter => "parameter",
        Causality::CalculatedParameter => "calculatedParameter",
        Causality::Input => "input",
        Causality::Output => "output",
        Causality::Local => "local",
        Causality::Independent => "independent",
    }
}

/// A failed FMI call.
#[derive(Debug, thiserror::Error)]
#[error("{function} of instance '{instance}' ({file}) returned {status} at t = {time} s; {log}")]
pub struct FmuCallError {
    pub function: &'static str,
    pub instance: String,
    pub file: String,
    pub status: &'static str,
    pub time: f64,
    pub log: String,
}

/// Errors loading an FMU.
#[derive(Debug, thiserror::Error)]
pub enum LoadError {
    #[error(
        "FMU not found: {0} (build the project's FMUs with `cargo fmu`, or pass --plant/--learner)"
    )]
    Missing(PathBuf),
    #[error("{path}: {msg}")]
    Bad { path: PathBuf, msg: String },
}

fn bad(path: &Path, msg: impl Into<String>) -> LoadError {
    LoadError::Bad {
        path: path.to_owned(),
        msg: msg.into(),
    }
}

/// The FMI 2.0 functions the master calls; an FMU lacking one is refused at load
/// (the `fmi` crate would panic at the call).
const REQUIRED_SYMBOLS: &[&str] = &[
    "fmi2GetTypesPlatform",
    "fmi2GetVersion",
    "fmi2SetDebugLogging",
    "fmi2Instantiate",
    "fmi2FreeInstance",
    "fmi2SetupExperiment",
    "fmi2EnterInitializationMode",
    "fmi2ExitInitializationMode",
    "fmi2Terminate",
    "fmi2Reset",
    "fmi2GetReal",
    "fmi2GetInteger",
    "fmi2GetBoolean",
    "fmi2GetString",
    "fmi2SetReal",
    "fmi2SetInteger",
    "fmi2SetBoolean",
    "fmi2SetString",
    "fmi2DoStep",
    "fmi2GetBooleanStatus",
    "fmi2GetRealStatus",
    "fmi2FreeFMUstate",
];

/// Needed for FMU states (evaluation save/restore, checkpoints).
pub const STATE_SYMBOLS: &[&str] = &[
    "fmi2GetFMUstate",
    "fmi2SetFMUstate",
    "fmi2FreeFMUstate",
    "fmi2SerializedFMUstateSize",
    "fmi2SerializeFMUstate",
    "fmi2DeSerializeFMUstate",
];

/// An imported and instantiated co-simulation FMU.
pub struct Fmu {
    // Field order matters: the instance is dropped before the import (whose temp dir
    // holds the shared library).
    inst: InstanceCS,
    import: Fmi2Import,
    /// Instance name (also the log target).
    pub name: String,
    pub path: PathBuf,
    pub file: String,
    pub guid: String,
    pub model_identifier: String,
    pub can_get_set_state: bool,
    pub can_serialize_state: bool,
    pub can_handle_variable_step: bool,
    pub default_tolerance: Option<f64>,
    pub default_start_time: Option<f64>,
    pub vars: Vec<VarInfo>,
    by_name: HashMap<String, usize>,
    missing_state_symbols: Vec<&'static str>,
    /// Reusable FMU-state slots (the fmi crate frees states only on drop).
    slots: Vec<Option<FmuState>>,
}

impl std::fmt::Debug for Fmu {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Fmu({} from {})", self.name, self.file)
    }
}

fn status_name(e: &Fmi2Error) -> &'static str {
    match e {
        Fmi2Error::Discard => "fmi2Discard",
        Fmi2Error::Error => "fmi2Error",
        Fmi2Error::Fatal => "fmi2Fatal",
        Fmi2Error::TypesPlatformMismatch(_) => "a types-platform mismatch",
    }
}

impl Fmu {
    /// Import `path` and instantiate it as co-simulation instance `name`.
    pub fn load(path: &Path, name: &str, logging_on: bool) -> Result<Fmu, LoadError> {
        if !path.is_file() {
            return Err(LoadError::Missing(path.to_owned()));
        }
        let file = path.display().to_string();
        crate::archive::check_fmu_archive(path).map_err(|e| bad(path, e))?;
        // Version first, for a clear message on FMI 1.0/3.0 files.
        let min = fmi::import::peek_descr_path(path)
            .map_err(|e| bad(path, format!("not a readable FMU: {}", flat(&e))))?;
        if !min.fmi_version.starts_with("2.") {
            return Err(bad(
                path,
                format!(
                    "FMI version {} is not supported (FMI 2.0 co-simulation FMUs only)",
                    min.fmi_version
                ),
            ));
        }
        let import: Fmi2Import = fmi::import::from_path(path)
            .map_err(|e| bad(path, format!("cannot import: {}", flat(&e))))?;
        let md = import.model_description();
        let Some(cs) = md.co_simulation.as_ref() else {
            return Err(bad(
                path,
                "not a co-simulation FMU (no <CoSimulation> element; model exchange is not supported)",
            ));
        };
        let model_identifier = cs.model_identifier.clone();
        let can_get_set_state = cs.can_get_and_set_fmu_state.unwrap_or(false);
        let can_serialize_state = cs.can_serialize_fmu_state.unwrap_or(false);
        let can_handle_variable_step = cs
            .can_handle_variable_communication_step_size
            .unwrap_or(false);
        let guid = md.guid.clone();
        let (default_tolerance, default_start_time) = match &md.default_experiment {
            Some(d) => (d.tolerance, d.start_time),
            None => (None, None),
        };

        let mut vars = Vec::new();
        let mut by_name = HashMap::new();
        for v in md.model_variables.variables.iter() {
            let (ty, start) = match &v.elem {
                ScalarVariableElement::Real(r) => (VarType::Real, r.start.map(Value::Real)),
                ScalarVariableElement::Integer(i) => {
                    (VarType::Integer, i.start.map(|x| Value::Integer(x as i64)))
                }
                ScalarVariableElement::Boolean(b) => {
                    (VarType::Boolean, b.start.map(Value::Boolean))
                }
                ScalarVariableElement::String => (VarType::String, None),
                ScalarVariableElement::Enumeration => (VarType::Enumeration, None),
            };
            if by_name.insert(v.name.clone(), vars.len()).is_some() {
                return Err(bad(path, format!("two variables are named '{}'", v.name)));
            }
            vars.push(VarInfo {
                name: v.name.clone(),
                vr: v.value_reference,
                causality: v.causality.clone(),
                variability: v.variability.unwrap_or_default(),
                initial: v.initial.clone(),
                ty,
                start,
            });
        }

        // Aliases (same type and value reference) are legal FMI, but not between interface
        // variables: an input aliased to an output, or two outputs that are one, would
        // silently break the wiring.
        {
            let mut seen: HashMap<(String, u32), &str> = HashMap::new();
            for v in vars.iter().filter(|v| !matches!(v.causality, Causality::Local)) {
                if let Some(other) = seen.insert((format!("{:?}", v.ty), v.vr), &v.name) {
                    return Err(bad(
                        path,
                        format!(
                            "variables '{other}' and '{}' share value reference {} ({:?}): aliased interface variables are not supported",
                            v.name, v.vr, v.ty
                        ),
                    ));
                }
            }
        }

        // The shared library and its symbols.
        let lib_rel = import
            .shared_lib_path(&model_identifier)
            .map_err(|e| bad(path, flat(&e)))?;
        let lib_path = import.archive_path().join(&lib_rel);
        if !lib_path.is_file() {
            return Err(bad(
                path,
                format!(
                    "no binary for this platform: {} is missing from the archive",
                    lib_rel.display()
                ),
            ));
        }
        // pythonfmu FMUs need libpython loaded globally first (see pyfmu.rs).
        crate::pyfmu::prepare(import.archive_path()).map_err(|e| bad(path, e))?;
        let mut missing_state_symbols = Vec::new();
        {
            // SAFETY: loading the FMU's own library, as the fmi crate does next.
            let lib = unsafe { libloading::Library::new(&lib_path) }
                .map_err(|e| bad(path, format!("cannot load {}: {e}", lib_rel.display())))?;
            let mut missing = Vec::new();
            for s in REQUIRED_SYMBOLS {
                // SAFETY: only the symbol's presence is checked; it is never called.
                let found = unsafe { lib.get::<*const ()>(s.as_bytes()) }.is_ok();
                if !found {
                    missing.push(*s);
                }
            }
            for s in STATE_SYMBOLS {
                let found = unsafe { lib.get::<*const ()>(s.as_bytes()) }.is_ok();
                if !found {
                    missing_state_symbols.push(*s);
                }
            }
            if !missing.is_empty() {
                return Err(bad(
                    path,
                    format!(
                        "{} does not export the FMI 2.0 function(s) {}",
                        lib_rel.display(),
                        missing.join(", ")
                    ),
                ));
            }
        }

        logcap::clear(name);
        let inst = import.instantiate_cs(name, false, logging_on).map_err(|e| {
            let log = logcap::last_line(name)
                .map(|l| format!("; the FMU logged: {l}"))
                .unwrap_or_default();
            bad(
                path,
                format!(
                    "fmi2Instantiate failed ({}) for instance '{name}' with GUID {guid} from its modelDescription.xml{log}",
                    flat(&e)
                ),
            )
        })?;
        let tp = inst.get_types_platform();
        if tp != "default" {
            return Err(bad(
                path,
                format!("fmi2GetTypesPlatform returned '{tp}', expected 'default'"),
            ));
        }
        Ok(Fmu {
            inst,
            import,
            name: name.to_owned(),
            path: path.to_owned(),
            file,
            guid,
            model_identifier,
            can_get_set_state,
            can_serialize_state,
            can_handle_variable_step,
            default_tolerance,
            default_start_time,
            vars,
            by_name,
            missing_state_symbols,
            slots: Vec::new(),
        })
    }

    pub fn var(&self, name: &str) -> Option<&VarInfo> {
        self.by_name.get(name).map(|&i| &self.vars[i])
    }

    /// The folder the FMU was unpacked into (kept alive with this value).
    pub fn unpacked_dir(&self) -> &Path {
        self.import.archive_path()
    }

    /// Checks the state capability flags and symbols.
    pub fn require_states(&self, serialize: bool) -> Result<(), String> {
        let mut why = Vec::new();
        if !self.can_get_set_state {
            why.push("canGetAndSetFMUstate is not true".to_owned());
        }
        if serialize && !self.can_serialize_state {
            why.push("canSerializeFMUstate is not true".to_owned());
        }
        if !self.missing_state_symbols.is_empty() {
            why.push(format!(
                "it does not export {}",
                self.missing_state_symbols.join(", ")
            ));
        }
        if why.is_empty() {
            Ok(())
        } else {
            Err(format!(
                "{} ({}) cannot save and restore its state: {}",
                self.name,
                self.file,
                why.join("; ")
            ))
        }
    }

    #[cold]
    #[inline(never)]
    fn fail(&self, function: &'static str, e: Fmi2Error, time: f64) -> FmuCallError {
        let log = match logcap::last_line(&self.name) {
            Some(l) => format!("its last log line: {l}"),
            None => "it logged nothing".to_owned(),
        };
        FmuCallError {
            function,
            instance: self.name.clone(),
            file: self.file.clone(),
            status: status_name(&e),
            time,
            log,
        }
    }

    #[inline(always)]
    fn check(
        &self,
        r: Result<Fmi2Res, Fmi2Error>,
        function: &'static str,
        time: f64,
    ) -> Result<(), FmuCallError> {
        match r {
            Ok(Fmi2Res::OK) | Ok(Fmi2Res::Warning) => Ok(()),
            Ok(Fmi2Res::Pending) => Err(FmuCallError {
                function,
                instance: self.name.clone(),
                file: self.file.clone(),
                status: "fmi2Pending (asynchronous steps are not supported)",
                time,
                log: String::new(),
            }),
            Err(e) => Err(self.fail(function, e, time)),
        }
    }

    pub fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> Result<(), FmuCallError> {
        let r = Common::setup_experiment(&mut self.inst, tolerance, start, stop);
        self.check(r, "fmi2SetupExperiment", start)
    }

    pub fn enter_initialization_mode(&mut self, t: f64) -> Result<(), FmuCallError> {
        let r = Common::enter_initialization_mode(&mut self.inst);
        self.check(r, "fmi2EnterInitializationMode", t)
    }

    pub fn exit_initialization_mode(&mut self, t: f64) -> Result<(), FmuCallError> {
        let r = Common::exit_initialization_mode(&mut self.inst);
        self.check(r, "fmi2ExitInitializationMode", t)
    }

    pub fn reset(&mut self, t: f64) -> Result<(), FmuCallError> {
        let r = Common::reset(&mut self.inst);
        self.check(r, "fmi2Reset", t)
    }

    pub fn terminate(&mut self, t: f64) -> Result<(), FmuCallError> {
        let r = Common::terminate(&mut self.inst);
        self.check(r, "fmi2Terminate", t)
    }

    #[inline]
    pub fn do_step(&mut self, t: f64, h: f64) -> Result<(), FmuCallError> {
        let r = self.inst.do_step(t, h, true);
        self.check(r, "fmi2DoStep", t)
    }

    #[inline]
    pub fn set_real(&mut self, vrs: &[u32], v: &[f64], t: f64) -> Result<(), FmuCallError> {
        let r = self.inst.set_real(vrs, v);
        self.check(r, "fmi2SetReal", t)
    }
    #[inline]
    pub fn set_integer(&mut self, vrs: &[u32], v: &[i32], t: f64) -> Result<(), FmuCallError> {
        let r = self.inst.set_integer(vrs, v);
        self.check(r, "fmi2SetInteger", t)
    }
    #[inline]
    pub fn set_boolean(&mut self, vrs: &[u32], v: &[i32], t: f64) -> Result<(), FmuCallError> {
        let r = self.inst.set_boolean(vrs, v);
        self.check(r, "fmi2SetBoolean", t)
    }
    #[inline]
    pub fn get_real(&mut self, vrs: &[u32], v: &mut [f64], t: f64) -> Result<(), FmuCallError> {
        let r = self.inst.get_real(vrs, v);
        self.check(r, "fmi2GetReal", t)
    }
    #[inline]
    pub fn get_integer(&mut self, vrs: &[u32], v: &mut [i32], t: f64) -> Result<(), FmuCallError> {
        let r = self.inst.get_integer(vrs, v);
        self.check(r, "fmi2GetInteger", t)
    }
    #[inline]
    pub fn get_boolean(&mut self, vrs: &[u32], v: &mut [i32], t: f64) -> Result<(), FmuCallError> {
        let r = self.inst.get_boolean(vrs, v);
        self.check(r, "fmi2GetBoolean", t)
    }

    /// Set one variable from a typed value, converting where FMI allows it.
    pub fn set_value(&mut self, name: &str, value: &Value, t: f64) -> anyhow::Result<()> {
        let v = self
            .var(name)
            .ok_or_else(|| {
                anyhow::anyhow!("{} ({}) has no variable '{name}'", self.name, self.file)
            })?
            .clone();
        let mismatch = || {
            anyhow::anyhow!(
                "cannot set {}.{name} ({}) to the {} value {value}",
                self.name,
                v.describe(),
                value.type_name()
            )
        };
        match v.ty {
            VarType::Real => {
                let x = value.as_f64().ok_or_else(mismatch)?;
                self.set_real(&[v.vr], &[x], t)?;
            }
            VarType::Integer | VarType::Enumeration => {
                let x = match value {
                    Value::Integer(i) => i32::try_from(*i).map_err(|_| mismatch())?,
                    Value::Real(r) if r.fract() == 0.0 && r.abs() < 2.1e9 => *r as i32,
                    _ => return Err(mismatch()),
                };
                self.set_integer(&[v.vr], &[x], t)?;
            }
            VarType::Boolean => {
                let x = match value {
                    Value::Boolean(b) => *b,
                    Value::Integer(i) => *i != 0,
                    Value::Real(r) => *r != 0.0,
                    _ => return Err(mismatch()),
                };
                self.set_boolean(&[v.vr], &[x as i32], t)?;
            }
            VarType::String => {
                let s = match value {
                    Value::String(s) => s.clone(),
                    other => other.to_string(),
                };
                let c = CString::new(s).map_err(|_| mismatch())?;
                Common::set_string(&mut self.inst, &[v.vr], &[c])
                    .map_err(|e| self.fail("fmi2SetString", e, t))?;
            }
        }
        Ok(())
    }

    /// Read one variable as a value (for non-hot paths).
    pub fn get_value(&mut self, name: &str, t: f64) -> anyhow::Result<Value> {
        let v = self
            .var(name)
            .ok_or_else(|| {
                anyhow::anyhow!("{} ({}) has no variable '{name}'", self.name, self.file)
            })?
            .clone();
        Ok(match v.ty {
            VarType::Real => {
                let mut x = [0.0];
                self.get_real(&[v.vr], &mut x, t)?;
                Value::Real(x[0])
            }
            VarType::Integer | VarType::Enumeration => {
                let mut x = [0];
                self.get_integer(&[v.vr], &mut x, t)?;
                Value::Integer(x[0] as i64)
            }
            VarType::Boolean => {
                let mut x = [0];
                self.get_boolean(&[v.vr], &mut x, t)?;
                Value::Boolean(x[0] != 0)
            }
            VarType::String => anyhow::bail!("reading String variables is not supported"),
        })
    }

    /// Save the current state into slot `slot` (allocating the slot on first use).
    pub fn save_state(&mut self, slot: usize, t: f64) -> Result<(), FmuCallError> {
        if slot >= self.slots.len() {
            self.slots.resize_with(slot + 1, || None);
        }
        if let Some(s) = &self.slots[slot] {
            let r: Result<Fmi2Res, Fmi2Error> = self.inst.update_fmu_state(s).into();
            self.check(r, "fmi2GetFMUstate", t)
        } else {
            match self.inst.get_fmu_state() {
                Ok(s) => {
                    self.slots[slot] = Some(s);
                    Ok(())
                }
                Err(e) => Err(self.fail("fmi2GetFMUstate", e, t)),
            }
        }
    }

    /// Restore the state saved in `slot`.
    pub fn restore_state(&mut self, slot: usize, t: f64) -> Result<(), FmuCallError> {
        let s = self.slots[slot]
            .as_ref()
            .expect("state slot saved before restore");
        let r: Result<Fmi2Res, Fmi2Error> = self.inst.set_fmu_state(s).into();
        self.check(r, "fmi2SetFMUstate", t)
    }

    /// Serialize the state saved in `slot`.
    pub fn serialize_state(&mut self, slot: usize, t: f64) -> Result<Vec<u8>, FmuCallError> {
        let s = self.slots[slot]
            .as_ref()
            .expect("state slot saved before serializing");
        match self.inst.serialize_fmu_state(s) {
            Ok(b) => Ok(b),
            Err(e) => Err(self.fail("fmi2SerializeFMUstate", e, t)),
        }
    }

    /// Deserialize bytes and make them the current state.
    pub fn load_serialized_state(&mut self, bytes: &[u8], t: f64) -> Result<(), FmuCallError> {
        let s = match self.inst.deserialize_fmu_state(bytes) {
            Ok(s) => s,
            Err(e) => return Err(self.fail("fmi2DeSerializeFMUstate", e, t)),
        };
        let r: Result<Fmi2Res, Fmi2Error> = self.inst.set_fmu_state(&s).into();
        self.check(r, "fmi2SetFMUstate", t)
        // `s` stays allocated in the instance until it is dropped (the fmi crate frees
        // states only on drop); this happens once per resume.
    }
}

/// An error and its sources on one line.
pub fn flat(e: &dyn std::error::Error) -> String {
    let mut s = e.to_string();
    let mut src = e.source();
    while let Some(x) = src {
        let m = x.to_string();
        if !s.contains(&m) {
            s.push_str(": ");
            s.push_str(&m);
        }
        src = x.source();
    }
    s
}
