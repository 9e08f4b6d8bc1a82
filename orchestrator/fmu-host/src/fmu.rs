//! One co-simulation FMU, FMI 2.0 (through the `fmi` crate's instance) or FMI 3.0
//! (through [`crate::fmi3`]), behind one interface: the host and the protocol never ask
//! which version they drive. FMI 2.0 names are used for the calls (`set_real` is
//! fmi2SetReal or fmi3SetFloat64, `Integer` is Int32 in FMI 3.0); errors name the real
//! function of the FMU's version.
//!
//! Every call's status is checked: `Discard`, `Error` and `Fatal` become an
//! [`FmuCallError`] naming the function, the instance, the FMU file, the time and the
//! FMU's last log line. An FMU that ends the simulation (FMI 2.0: `fmi2DoStep` returns
//! Discard and `fmi2Terminated` is true; FMI 3.0: `terminateSimulation`) gives an error
//! whose [`FmuCallError::terminated`] holds the time it reached, so that a plain
//! simulation can stop there normally. The success path allocates nothing.

use std::collections::HashMap;
use std::ffi::CString;
use std::path::PathBuf;

use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation, Common, FmuState, InstanceCS};
use fmi::fmi2::{Fmi2Error, Fmi2Res};

use crate::fmi3::{self, Instance3};
use crate::logcap;
use ssp::Value;

pub use crate::var::{causality_str, Typed, VarInfo, VarType};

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
    /// The FMU ended the simulation at this time (it is not an error of the FMU).
    pub terminated: Option<f64>,
}

/// The FMI version of an FMU.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FmiVersion {
    V2,
    V3,
}

impl FmiVersion {
    pub fn as_str(&self) -> &'static str {
        match self {
            FmiVersion::V2 => "2.0",
            FmiVersion::V3 => "3.0",
        }
    }
}

/// An FMI 2.0 instance and its import (field order: the instance is dropped first; the
/// import's temp dir holds the library; it is shared by the instances of one file, see
/// [`crate::cache`]).
pub(crate) struct V2 {
    pub inst: InstanceCS,
    pub import: std::sync::Arc<Fmi2Import>,
    /// Reusable FMU-state slots (the fmi crate frees states only on drop).
    pub slots: Vec<Option<FmuState>>,
}

/// An unpacked FMI 3.0 FMU: its folder and its model description.
pub struct Unpacked3 {
    pub dir: tempfile::TempDir,
    pub md: crate::md3::ModelDescription3,
}

/// An FMI 3.0 instance and the folder it was unpacked into (dropped in this order; the
/// folder is shared by the instances of one file, see [`crate::cache`]).
pub(crate) struct V3 {
    pub inst: Instance3,
    pub unpacked: std::sync::Arc<Unpacked3>,
}

// Both variants are large (about 1.5 and 2.5 KB: the function tables); one per instance,
// not moved after loading: boxing V3 would save 1 KB and add an indirection to every call.
#[allow(clippy::large_enum_variant)]
pub(crate) enum Backend {
    V2(V2),
    V3(V3),
}

/// An imported and instantiated co-simulation FMU.
pub struct Fmu {
    pub(crate) backend: Backend,
    /// Instance name (also the log target).
    pub name: String,
    pub path: PathBuf,
    pub file: String,
    pub version: FmiVersion,
    /// The FMI 2.0 GUID or the FMI 3.0 instantiation token.
    pub guid: String,
    pub model_identifier: String,
    pub can_get_set_state: bool,
    pub can_serialize_state: bool,
    pub can_handle_variable_step: bool,
    pub default_tolerance: Option<f64>,
    pub default_start_time: Option<f64>,
    pub vars: Vec<VarInfo>,
    pub(crate) by_name: HashMap<String, usize>,
    pub(crate) missing_state_symbols: Vec<&'static str>,
}

impl std::fmt::Debug for Fmu {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Fmu({} from {})", self.name, self.file)
    }
}

/// A call's outcome in the form both versions share.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Status {
    Ok,
    Pending,
    Discard,
    Error,
    Fatal,
    Other,
}

impl From<Result<Fmi2Res, Fmi2Error>> for Status {
    #[inline(always)]
    fn from(r: Result<Fmi2Res, Fmi2Error>) -> Status {
        match r {
            Ok(Fmi2Res::OK) | Ok(Fmi2Res::Warning) => Status::Ok,
            Ok(Fmi2Res::Pending) => Status::Pending,
            Err(Fmi2Error::Discard) => Status::Discard,
            Err(Fmi2Error::Error) => Status::Error,
            Err(Fmi2Error::Fatal) => Status::Fatal,
            Err(Fmi2Error::TypesPlatformMismatch(_)) => Status::Other,
        }
    }
}

impl From<fmi::fmi2::Fmi2Status> for Status {
    #[inline(always)]
    fn from(s: fmi::fmi2::Fmi2Status) -> Status {
        let r: Result<Fmi2Res, Fmi2Error> = s.into();
        r.into()
    }
}

#[inline(always)]
fn v3(s: fmi::fmi3::binding::fmi3Status) -> Status {
    match s {
        fmi3::OK | fmi3::WARNING => Status::Ok,
        fmi3::DISCARD => Status::Discard,
        fmi3::ERROR => Status::Error,
        _ => Status::Fatal,
    }
}

impl Status {
    fn name(self, v: FmiVersion) -> &'static str {
        match (self, v) {
            (Status::Discard, FmiVersion::V2) => "fmi2Discard",
            (Status::Error, FmiVersion::V2) => "fmi2Error",
            (Status::Fatal, FmiVersion::V2) => "fmi2Fatal",
            (Status::Discard, FmiVersion::V3) => "fmi3Discard",
            (Status::Error, FmiVersion::V3) => "fmi3Error",
            (Status::Fatal, FmiVersion::V3) => "fmi3Fatal",
            (Status::Pending, _) => "fmi2Pending (asynchronous steps are not supported)",
            _ => "an unexpected status",
        }
    }
}

/// (FMI 2.0 name, FMI 3.0 name) of a call.
type Names = (&'static str, &'static str);

impl Fmu {
    pub fn var(&self, name: &str) -> Option<&VarInfo> {
        self.by_name.get(name).map(|&i| &self.vars[i])
    }

    /// The folder the FMU was unpacked into (kept alive with this value).
    pub fn unpacked_dir(&self) -> &std::path::Path {
        use fmi::traits::FmiImport;
        match &self.backend {
            Backend::V2(b) => b.import.archive_path(),
            Backend::V3(b) => b.unpacked.dir.path(),
        }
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
            why.push(format!("it does not export {}", self.missing_state_symbols.join(", ")));
        }
        if why.is_empty() {
            Ok(())
        } else {
            Err(format!("{} ({}) cannot save and restore its state: {}", self.name, self.file, why.join("; ")))
        }
    }

    #[cold]
    #[inline(never)]
    fn fail(&self, names: Names, status: Status, time: f64, terminated: Option<f64>) -> FmuCallError {
        let log = logcap::last_line_or_why(&self.name);
        FmuCallError {
            function: if self.version == FmiVersion::V2 { names.0 } else { names.1 },
            instance: self.name.clone(),
            file: self.file.clone(),
            status: if terminated.is_some() {
                "the end of the simulation (the FMU terminated it)"
            } else {
                status.name(self.version)
            },
            time,
            log,
            terminated,
        }
    }

    #[inline(always)]
    fn check(&self, s: Status, names: Names, time: f64) -> Result<(), FmuCallError> {
        if s == Status::Ok {
            Ok(())
        } else {
            Err(self.fail(names, s, time, None))
        }
    }

    /// fmi2SetupExperiment; for FMI 3.0 the experiment is passed at
    /// fmi3EnterInitializationMode.
    pub fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> Result<(), FmuCallError> {
        let s = match &mut self.backend {
            Backend::V2(b) => Common::setup_experiment(&mut b.inst, tolerance, start, stop).into(),
            Backend::V3(b) => {
                b.inst.setup_experiment(tolerance, start, stop);
                Status::Ok
            }
        };
        self.check(s, ("fmi2SetupExperiment", "fmi3EnterInitializationMode"), start)
    }

    pub fn enter_initialization_mode(&mut self, t: f64) -> Result<(), FmuCallError> {
        let s = match &mut self.backend {
            Backend::V2(b) => Common::enter_initialization_mode(&mut b.inst).into(),
            Backend::V3(b) => v3(b.inst.enter_initialization_mode()),
        };
        self.check(s, ("fmi2EnterInitializationMode", "fmi3EnterInitializationMode"), t)
    }

    pub fn exit_initialization_mode(&mut self, t: f64) -> Result<(), FmuCallError> {
        let s = match &mut self.backend {
            Backend::V2(b) => Common::exit_initialization_mode(&mut b.inst).into(),
            Backend::V3(b) => v3(b.inst.exit_initialization_mode()),
        };
        self.check(s, ("fmi2ExitInitializationMode", "fmi3ExitInitializationMode"), t)
    }

    pub fn reset(&mut self, t: f64) -> Result<(), FmuCallError> {
        let s = match &mut self.backend {
            Backend::V2(b) => Common::reset(&mut b.inst).into(),
            Backend::V3(b) => v3(b.inst.reset()),
        };
        self.check(s, ("fmi2Reset", "fmi3Reset"), t)
    }

    pub fn terminate(&mut self, t: f64) -> Result<(), FmuCallError> {
        let s = match &mut self.backend {
            Backend::V2(b) => Common::terminate(&mut b.inst).into(),
            Backend::V3(b) => v3(b.inst.terminate()),
        };
        self.check(s, ("fmi2Terminate", "fmi3Terminate"), t)
    }

    /// One communication step from `t` of length `h`. An FMU that ends the simulation
    /// gives an error with [`FmuCallError::terminated`] set.
    #[inline]
    pub fn do_step(&mut self, t: f64, h: f64) -> Result<(), FmuCallError> {
        const N: Names = ("fmi2DoStep", "fmi3DoStep");
        let (s, terminated) = match &mut self.backend {
            Backend::V2(b) => {
                let s: Status = b.inst.do_step(t, h, true).into();
                if s == Status::Discard && b.inst.terminated().unwrap_or(false) {
                    let at = b.inst.last_successful_time().unwrap_or(t);
                    (s, Some(at))
                } else {
                    (s, None)
                }
            }
            Backend::V3(b) => {
                let (s, term) = b.inst.do_step(t, h);
                (v3(s), term)
            }
        };
        if s == Status::Ok && terminated.is_none() {
            return Ok(());
        }
        Err(self.fail(N, s, t, terminated))
    }

    #[inline]
    pub fn set_real(&mut self, vrs: &[u32], v: &[f64], t: f64) -> Result<(), FmuCallError> {
        let s = match &mut self.backend {
            Backend::V2(b) => b.inst.set_real(vrs, v).into(),
            Backend::V3(b) => v3(b.inst.set_float64(vrs, v)),
        };
        self.check(s, ("fmi2SetReal", "fmi3SetFloat64"), t)
    }
    #[inline]
    pub fn set_integer(&mut self, vrs: &[u32], v: &[i32], t: f64) -> Result<(), FmuCallError> {
        let s = match &mut self.backend {
            Backend::V2(b) => b.inst.set_integer(vrs, v).into(),
            Backend::V3(b) => v3(b.inst.set_int32(vrs, v)),
        };
        self.check(s, ("fmi2SetInteger", "fmi3SetInt32"), t)
    }
    #[inline]
    pub fn set_boolean(&mut self, vrs: &[u32], v: &[i32], t: f64) -> Result<(), FmuCallError> {
        let s = match &mut self.backend {
            Backend::V2(b) => b.inst.set_boolean(vrs, v).into(),
            Backend::V3(b) => v3(b.inst.set_boolean(vrs, v)),
        };
        self.check(s, ("fmi2SetBoolean", "fmi3SetBoolean"), t)
    }
    #[inline]
    pub fn get_real(&mut self, vrs: &[u32], v: &mut [f64], t: f64) -> Result<(), FmuCallError> {
        let s = match &mut self.backend {
            Backend::V2(b) => b.inst.get_real(vrs, v).into(),
            Backend::V3(b) => v3(b.inst.get_float64(vrs, v)),
        };
        self.check(s, ("fmi2GetReal", "fmi3GetFloat64"), t)
    }
    #[inline]
    pub fn get_integer(&mut self, vrs: &[u32], v: &mut [i32], t: f64) -> Result<(), FmuCallError> {
        let s = match &mut self.backend {
            Backend::V2(b) => b.inst.get_integer(vrs, v).into(),
            Backend::V3(b) => v3(b.inst.get_int32(vrs, v)),
        };
        self.check(s, ("fmi2GetInteger", "fmi3GetInt32"), t)
    }
    #[inline]
    pub fn get_boolean(&mut self, vrs: &[u32], v: &mut [i32], t: f64) -> Result<(), FmuCallError> {
        let s = match &mut self.backend {
            Backend::V2(b) => b.inst.get_boolean(vrs, v).into(),
            Backend::V3(b) => v3(b.inst.get_boolean(vrs, v)),
        };
        self.check(s, ("fmi2GetBoolean", "fmi3GetBoolean"), t)
    }

    /// Set one variable from a typed value, converting where FMI allows it.
    pub fn set_value(&mut self, name: &str, value: &Value, t: f64) -> anyhow::Result<()> {
        let v = self
            .var(name)
            .ok_or_else(|| anyhow::anyhow!("{} ({}) has no variable '{name}'", self.name, self.file))?
            .clone();
        let typed = v.coerce(value).map_err(|e| anyhow::anyhow!("{}.{e}", self.name))?;
        match typed {
            Typed::Real(x) => self.set_real(&[v.vr], &[x], t)?,
            Typed::Integer(x) => self.set_integer(&[v.vr], &[x], t)?,
            Typed::Boolean(x) => self.set_boolean(&[v.vr], &[x as i32], t)?,
            Typed::String(s) => {
                let c = CString::new(s)
                    .map_err(|_| anyhow::anyhow!("{}.{name}: a String value cannot contain NUL", self.name))?;
                let s = match &mut self.backend {
                    Backend::V2(b) => Common::set_string(&mut b.inst, &[v.vr], &[c]).map(|_| Fmi2Res::OK).into(),
                    Backend::V3(b) => v3(b.inst.set_string(v.vr, &c)),
                };
                self.check(s, ("fmi2SetString", "fmi3SetString"), t)?;
            }
        }
        Ok(())
    }

    /// Read one variable as a value (for non-hot paths).
    pub fn get_value(&mut self, name: &str, t: f64) -> anyhow::Result<Value> {
        let v = self
            .var(name)
            .ok_or_else(|| anyhow::anyhow!("{} ({}) has no variable '{name}'", self.name, self.file))?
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
            VarType::String | VarType::Other(_) => {
                anyhow::bail!("reading {} variables is not supported ({}.{name})", v.ty.as_str(), self.name)
            }
        })
    }

    /// Save the current state into slot `slot` (allocating the slot on first use).
    pub fn save_state(&mut self, slot: usize, t: f64) -> Result<(), FmuCallError> {
        const N: Names = ("fmi2GetFMUstate", "fmi3GetFMUState");
        let s = match &mut self.backend {
            Backend::V2(b) => {
                if slot >= b.slots.len() {
                    b.slots.resize_with(slot + 1, || None);
                }
                if let Some(st) = &b.slots[slot] {
                    b.inst.update_fmu_state(st).into()
                } else {
                    match b.inst.get_fmu_state() {
                        Ok(st) => {
                            b.slots[slot] = Some(st);
                            Status::Ok
                        }
                        Err(e) => Err::<Fmi2Res, _>(e).into(),
                    }
                }
            }
            Backend::V3(b) => v3(b.inst.save_state(slot)),
        };
        self.check(s, N, t)
    }

    /// Restore the state saved in `slot` (an error if none was saved there).
    pub fn restore_state(&mut self, slot: usize, t: f64) -> Result<(), FmuCallError> {
        const N: Names = ("fmi2SetFMUstate", "fmi3SetFMUState");
        let s = match &mut self.backend {
            Backend::V2(b) => match b.slots.get(slot).and_then(|s| s.as_ref()) {
                Some(st) => b.inst.set_fmu_state(st).into(),
                None => Status::Other,
            },
            Backend::V3(b) => b.inst.restore_state(slot).map(v3).unwrap_or(Status::Other),
        };
        self.check(s, N, t)
    }

    /// Serialize the state saved in `slot`.
    pub fn serialize_state(&mut self, slot: usize, t: f64) -> Result<Vec<u8>, FmuCallError> {
        const N: Names = ("fmi2SerializeFMUstate", "fmi3SerializeFMUState");
        let r = match &mut self.backend {
            Backend::V2(b) => match b.slots.get(slot).and_then(|s| s.as_ref()) {
                Some(st) => b.inst.serialize_fmu_state(st).map_err(|e| Err::<Fmi2Res, _>(e).into()),
                None => Err(Status::Other),
            },
            Backend::V3(b) => match b.inst.serialize_state(slot) {
                Some((s, bytes)) if v3(s) == Status::Ok => Ok(bytes),
                Some((s, _)) => Err(v3(s)),
                None => Err(Status::Other),
            },
        };
        r.map_err(|s| self.fail(N, s, t, None))
    }

    /// Deserialize bytes and make them the current state.
    pub fn load_serialized_state(&mut self, bytes: &[u8], t: f64) -> Result<(), FmuCallError> {
        let (s, names): (Status, Names) = match &mut self.backend {
            Backend::V2(b) => match b.inst.deserialize_fmu_state(bytes) {
                // The state stays allocated in the instance until it is dropped (the fmi
                // crate frees states only on drop); this happens once per resume.
                Ok(st) => (b.inst.set_fmu_state(&st).into(), ("fmi2SetFMUstate", "")),
                Err(e) => (Err::<Fmi2Res, _>(e).into(), ("fmi2DeSerializeFMUstate", "")),
            },
            Backend::V3(b) => {
                let (s, f) = b.inst.load_serialized_state(bytes);
                (v3(s), ("", f))
            }
        };
        self.check(s, names, t)
    }
}
