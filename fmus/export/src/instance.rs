//! One FMU instance: the co-simulation state machine of FMI 2.0 and 3.0, value storage,
//! argument checks and logging, in safe Rust, written once for both versions. The C ABIs
//! in [`crate::fmi2`] and [`crate::fmi3`] only convert pointers and call these methods.
//!
//! The two versions' co-simulation state machines have the same states for an FMU without
//! event mode, clocks or asynchronous steps: instantiated, initialization mode, step
//! complete (FMI 3.0: Step Mode), terminated, and the state after a model failure (FMI 2.0:
//! error; FMI 3.0: Terminated, entered through an `fmi3Error`). They differ in one rule
//! that matters here: FMI 3.0 allows the getters in Instantiated (start values). The
//! masks of the `allowed` module encode both.
//!
//! Conventions (documented in docs/fmi.md, "The FMI export layer"), the same in both versions:
//! - a call the standard forbids in the current state, or a call with bad arguments
//!   (unknown value reference, wrong type, non-finite Real, setting an output or a fixed
//!   parameter after initialization) returns Error, is logged, and changes nothing:
//!   the instance stays in its state and the importer may correct the call;
//! - a failure of the model itself (invalid parameters at initialization, a step that
//!   fails) returns Error and puts the instance into the error state, from which
//!   only Reset, SetFMUState, the getters and FreeInstance lead out;
//! - a panic anywhere returns Fatal and the instance is unusable.

use crate::description::{ModelInfo, LOG_CATEGORIES};
use crate::fmi2::types::{fmi2CallbackLogger, fmi2Status};
use crate::fmi3::types::{fmi3LogMessageCallback, fmi3Status};
pub use crate::status::{FmiVersion, Status};
pub use crate::values::Values;
use crate::variables::{BaseType, Causality, Kind};
use std::ffi::CString;
use std::os::raw::c_void;

/// Logging handle given to a model so it can report events cheaply.
pub struct Logger<'a> {
    pub(crate) sink: &'a LogSink,
}

impl Logger<'_> {
    /// True when `logEvents` messages would be delivered (check before formatting).
    pub fn events_enabled(&self) -> bool {
        self.sink.enabled(3)
    }
    /// Sends a `logEvents` message (if enabled).
    pub fn event(&self, msg: &str) {
        if self.events_enabled() {
            self.sink.log(Status::OK, 3, msg);
        }
    }
    /// Sends a warning (category `logStatusWarning`, if enabled).
    pub fn warning(&self, msg: &str) {
        if self.sink.enabled(1) {
            self.sink.log(Status::Warning, 1, msg);
        }
    }
}

/// What a model crate implements to become an FMU: its table, how to build itself from
/// parameter values, one communication step, and an exact state encoding.
pub trait Model: Clone + Send + Sized + 'static {
    /// The static description (identifier, variable table).
    fn info() -> &'static ModelInfo;
    /// Builds the model from the current values (parameters, inputs) and writes its
    /// outputs. Called at ExitInitializationMode (either version), and in initialization
    /// mode when an output is read after a parameter changed. An `Err` names what was wrong.
    fn initialize(values: &mut Values, log: &Logger) -> Result<Self, String>;
    /// Rebuilds an existing model (of this instance, from before a reset or from an
    /// earlier initialization) from the current values, as [`Model::initialize`] would:
    /// the result must be indistinguishable from a freshly initialized model (bit-identical
    /// outputs and continuations). Models override it when they can reuse structure, e.g.
    /// when only start values changed. The default builds a new model.
    fn reinitialize(&mut self, values: &mut Values, log: &Logger) -> Result<(), String> {
        *self = Self::initialize(values, log)?;
        Ok(())
    }
    /// Advances from `time` by `h` seconds reading inputs from and writing outputs to
    /// `values`. On `Err` the instance enters the error state.
    fn do_step(&mut self, values: &mut Values, time: f64, h: f64, log: &Logger) -> Result<(), String>;
    /// True if the model asks to end the simulation after its last step (FMI 2.0:
    /// `fmi2DoStep` returns `fmi2Discard` and `fmi2Terminated` is true; FMI 3.0:
    /// `terminateSimulation`). Derived from the model's state, so FMU states keep it.
    fn terminated(&self) -> bool {
        false
    }
    /// Appends the model's complete dynamic state to `out` (exact: restoring it must give
    /// bit-identical continuations).
    fn serialize(&self, out: &mut Vec<u8>);
    /// Rebuilds the model from bytes written by [`Model::serialize`]; `values` are the
    /// already restored variable values. Must reject garbage with `Err`, never panic.
    fn deserialize(values: &Values, bytes: &[u8]) -> Result<Self, String>;
}

/// The states of the co-simulation state machine that this layer implements, named as
/// FMI 2.0 names them (no asynchronous stepping, so no `stepInProgress` / `stepCanceled`;
/// no event mode, configuration mode or intermediate update mode in FMI 3.0).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub enum FsmState {
    /// After Instantiate or Reset.
    Instantiated = 0,
    /// Between EnterInitializationMode and ExitInitializationMode.
    InitializationMode = 1,
    /// Initialized; DoStep may be called (FMI 3.0: Step Mode).
    StepComplete = 2,
    /// A step returned Discard: FMI 2.0, the model ended the simulation
    /// ([`Model::terminated`]); not entered in FMI 3.0 (Step Discarded), which reports the
    /// end through `terminateSimulation`.
    StepFailed = 3,
    /// After Terminate.
    Terminated = 4,
    /// After a model failure (FMI 3.0: Terminated, entered by an `fmi3Error`).
    Error = 5,
    /// After a panic.
    Fatal = 6,
}

impl FsmState {
    pub(crate) fn from_u8(x: u8) -> Option<Self> {
        use FsmState::*;
        Some(match x {
            0 => Instantiated,
            1 => InitializationMode,
            2 => StepComplete,
            3 => StepFailed,
            4 => Terminated,
            5 => Error,
            6 => Fatal,
            _ => return None,
        })
    }
    fn bit(self) -> u8 {
        1 << (self as u8)
    }
    /// The state's name as the standard of `version` writes it.
    pub fn name(self, version: FmiVersion) -> &'static str {
        match (self, version) {
            (FsmState::Instantiated, FmiVersion::V2) => "instantiated",
            (FsmState::InitializationMode, FmiVersion::V2) => "initializationMode",
            (FsmState::StepComplete, FmiVersion::V2) => "stepComplete",
            (FsmState::StepFailed, FmiVersion::V2) => "stepFailed",
            (FsmState::Terminated, FmiVersion::V2) => "terminated",
            (FsmState::Error, FmiVersion::V2) => "error",
            (FsmState::Fatal, FmiVersion::V2) => "fatal",
            (FsmState::Instantiated, FmiVersion::V3) => "Instantiated",
            (FsmState::InitializationMode, FmiVersion::V3) => "Initialization Mode",
            (FsmState::StepComplete, FmiVersion::V3) => "Step Mode",
            (FsmState::StepFailed, FmiVersion::V3) => "Step Discarded",
            (FsmState::Terminated, FmiVersion::V3) => "Terminated",
            (FsmState::Error, FmiVersion::V3) => "Terminated (after an error)",
            (FsmState::Fatal, FmiVersion::V3) => "fatal",
        }
    }
}

/// Sets of states in which a function may be called: FMI 2.0 section 4.2.4 (table
/// "co-simulation calling sequence") and FMI 3.0 sections 3.2 and 4.2 (the allowed calls
/// of each state). One mask serves both versions unless it is marked with one.
pub(crate) mod allowed {
    use super::FsmState::*;
    const fn s(states: &[super::FsmState]) -> u8 {
        let mut m = 0u8;
        let mut i = 0;
        while i < states.len() {
            m |= 1 << (states[i] as u8);
            i += 1;
        }
        m
    }
    pub const SET_DEBUG_LOGGING: u8 =
        s(&[Instantiated, InitializationMode, StepComplete, StepFailed, Terminated, Error]);
    pub const SETUP_EXPERIMENT: u8 = s(&[Instantiated]);
    pub const ENTER_INIT: u8 = s(&[Instantiated]);
    pub const EXIT_INIT: u8 = s(&[InitializationMode]);
    pub const TERMINATE: u8 = s(&[StepComplete, StepFailed]);
    pub const RESET: u8 = s(&[Instantiated, InitializationMode, StepComplete, StepFailed, Terminated, Error]);
    /// FMI 2.0: not in instantiated.
    pub const GET_FMI2: u8 = s(&[InitializationMode, StepComplete, StepFailed, Terminated, Error]);
    /// FMI 3.0: also in Instantiated ("get variable start values").
    pub const GET_FMI3: u8 = s(&[Instantiated, InitializationMode, StepComplete, StepFailed, Terminated, Error]);
    pub const SET: u8 = s(&[Instantiated, InitializationMode, StepComplete]);
    pub const FMU_STATE: u8 = s(&[Instantiated, InitializationMode, StepComplete, StepFailed, Terminated, Error]);
    pub const DIRECTIONAL: u8 = s(&[InitializationMode, StepComplete, StepFailed, Terminated, Error]);
    pub const SET_INPUT_DERIVATIVES: u8 = s(&[Instantiated, InitializationMode, StepComplete]);
    pub const GET_OUTPUT_DERIVATIVES: u8 = s(&[StepComplete, StepFailed, Terminated, Error]);
    pub const DO_STEP: u8 = s(&[StepComplete]);
    pub const CANCEL_STEP: u8 = 0; // only in stepInProgress, which never exists here
    pub const GET_STATUS: u8 = s(&[StepComplete, StepFailed, Terminated]);
}

/// The importer's logging callback, in the form of its FMI version.
#[derive(Clone, Copy)]
pub(crate) enum Callback {
    /// No callback: nothing is delivered.
    None,
    /// `fmi2CallbackLogger` (variadic, the message is a printf format).
    Fmi2(fmi2CallbackLogger),
    /// `fmi3LogMessageCallback` (the message is plain text; `#` is the escape character of
    /// value-reference references).
    Fmi3(fmi3LogMessageCallback),
}

/// Where log messages go: the importer's callback (if any) and the enabled categories.
pub struct LogSink {
    pub(crate) callback: Callback,
    pub(crate) env: *mut c_void,
    pub(crate) name: CString,
    pub(crate) logging_on: bool,
    pub(crate) categories: [bool; LOG_CATEGORIES.len()],
}

// The environment pointer is only handed back to the importer's own callback.
unsafe impl Send for LogSink {}

impl LogSink {
    /// A sink without a logger (nothing is delivered), e.g. for tests.
    pub fn silent() -> Self {
        LogSink::new(Callback::None, std::ptr::null_mut(), "silent", false)
    }

    /// A sink for a new instance: every category on; `logging_on` as the importer asked.
    pub(crate) fn new(callback: Callback, env: *mut c_void, name: &str, logging_on: bool) -> Self {
        let callback = match callback {
            Callback::Fmi2(None) | Callback::Fmi3(None) => Callback::None,
            c => c,
        };
        LogSink {
            callback,
            env,
            name: CString::new(name).unwrap_or_default(),
            logging_on,
            categories: [true; LOG_CATEGORIES.len()],
        }
    }

    /// Whether the importer gave a callback.
    pub(crate) fn has_callback(&self) -> bool {
        !matches!(self.callback, Callback::None)
    }

    fn enabled(&self, category: usize) -> bool {
        self.has_callback() && self.logging_on && self.categories[category]
    }

    /// Delivers a message through the version's callback. FMI 2.0: `%` is doubled because
    /// the callback treats the message as a printf format; FMI 3.0: `#` is doubled because
    /// `#vr#` refers to a variable there.
    pub(crate) fn log(&self, status: Status, category: usize, msg: &str) {
        let Ok(c) = CString::new(LOG_CATEGORIES[category].0) else { return };
        match self.callback {
            Callback::None | Callback::Fmi2(None) | Callback::Fmi3(None) => {}
            Callback::Fmi2(Some(f)) => {
                let Ok(m) = CString::new(msg.replace('%', "%%").replace('\0', " ")) else { return };
                // SAFETY: the importer gave us this callback for exactly this use.
                unsafe { f(self.env, self.name.as_ptr(), fmi2Status::from(status), c.as_ptr(), m.as_ptr()) };
            }
            Callback::Fmi3(Some(f)) => {
                let Ok(m) = CString::new(msg.replace('#', "##").replace('\0', " ")) else { return };
                // SAFETY: as above.
                unsafe { f(self.env, fmi3Status::from(status), c.as_ptr(), m.as_ptr()) };
            }
        }
    }
}

/// Magic number at the start of every instance, checked on each call.
pub(crate) const INSTANCE_MAGIC: u64 = 0x3249_4d46_6863_6552; // "ReachFMI2"

/// One instance of model `M`, created through either FMI version.
#[repr(C)]
pub struct Instance<M: Model> {
    pub(crate) magic: u64,
    pub(crate) version: FmiVersion,
    pub(crate) sink: LogSink,
    pub(crate) fsm: FsmState,
    pub(crate) time: f64,
    pub(crate) values: Values,
    pub(crate) model: Option<M>,
    /// The model of before the last reset, kept for [`Model::reinitialize`] (it only
    /// saves work: it is never stepped or read).
    pub(crate) spare: Option<M>,
    /// A parameter or input changed since `model` was built (initialization mode).
    pub(crate) dirty: bool,
    /// The last error message (for diagnostics and tests).
    pub last_error: String,
}

/// Result of a checked operation: `Err((status, message))` is logged by the caller.
pub(crate) type Op<T> = Result<T, (Status, String)>;

pub(crate) fn refuse<T>(msg: impl Into<String>) -> Op<T> {
    Err((Status::Error, msg.into()))
}

/// Where a value reference points: a variable of the table, or FMI 3.0's independent
/// variable `time` (value reference [`ModelInfo::time_vr`], not in FMI 2.0).
enum Slot {
    Var(usize),
    Time,
}

impl<M: Model> Instance<M> {
    /// A new instance in state `instantiated` with start values.
    pub fn new(version: FmiVersion, sink: LogSink) -> Self {
        Instance {
            magic: INSTANCE_MAGIC,
            version,
            sink,
            fsm: FsmState::Instantiated,
            time: 0.0,
            values: Values::start(M::info()),
            model: None,
            spare: None,
            dirty: true,
            last_error: String::new(),
        }
    }

    /// Current state.
    pub fn state(&self) -> FsmState {
        self.fsm
    }

    /// The FMI version the instance was created through.
    pub fn version(&self) -> FmiVersion {
        self.version
    }

    /// The instance's time (start time, then the end of the last step).
    /// The model asked to end the simulation ([`Model::terminated`]).
    pub fn model_terminated(&self) -> bool {
        self.model.as_ref().is_some_and(|m| m.terminated())
    }

    pub fn time(&self) -> f64 {
        self.time
    }

    /// Current values (for tests).
    pub fn values(&self) -> &Values {
        &self.values
    }

    /// `fmi2Foo` or `fmi3Foo`.
    fn fname(&self, name: &str) -> String {
        format!("{}{name}", self.version.prefix())
    }

    pub(crate) fn check_state(&self, func: &str, mask: u8) -> Op<()> {
        if mask & self.fsm.bit() == 0 {
            return refuse(format!("{func} is not allowed in state {}", self.fsm.name(self.version)));
        }
        Ok(())
    }

    /// Logs the outcome of an operation and converts it to a status.
    pub(crate) fn finish(&mut self, func: &str, r: Op<Status>) -> Status {
        match r {
            Ok(st) => {
                if self.sink.enabled(2) {
                    self.sink.log(Status::OK, 2, &format!("{func}: {st:?}"));
                }
                st
            }
            Err((st, msg)) => {
                let msg = format!("{func}: {msg}");
                // Errors are always reported when a logger exists.
                if self.sink.has_callback() {
                    let cat = if st == Status::Warning { 1 } else { 0 };
                    if st != Status::Warning || self.sink.enabled(1) {
                        self.sink.log(st, cat, &msg);
                    }
                }
                self.last_error = msg;
                st
            }
        }
    }

    /// Builds the model from the values if needed (initialization mode getters, exit).
    fn ensure_model(&mut self) -> Op<()> {
        if self.model.is_none() || self.dirty {
            let mut values = self.values.clone();
            let old = self.model.take().or_else(|| self.spare.take());
            let log = Logger { sink: &self.sink };
            let built = match old {
                Some(mut m) => m.reinitialize(&mut values, &log).map(|()| m),
                None => M::initialize(&mut values, &log),
            };
            match built {
                Ok(m) => {
                    self.model = Some(m);
                    self.values = values;
                    self.dirty = false;
                }
                Err(e) => {
                    self.fsm = FsmState::Error;
                    return refuse(format!("initialization failed: {e}"));
                }
            }
        }
        Ok(())
    }

    /// SetDebugLogging (both versions: with no categories, `on` applies to all).
    pub fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> Op<Status> {
        self.check_state(&self.fname("SetDebugLogging"), allowed::SET_DEBUG_LOGGING)?;
        let mut idx = Vec::with_capacity(categories.len());
        for c in categories {
            match LOG_CATEGORIES.iter().position(|(n, _)| n == c) {
                Some(i) => idx.push(i),
                None => return refuse(format!("unknown log category `{c}`")),
            }
        }
        if categories.is_empty() {
            self.sink.categories = [on; LOG_CATEGORIES.len()];
            self.sink.logging_on = on;
        } else {
            for i in idx {
                self.sink.categories[i] = on;
            }
            self.sink.logging_on = self.sink.categories.iter().any(|&b| b);
        }
        Ok(Status::OK)
    }

    /// The checks of the experiment's start and stop time (FMI 2.0 `fmi2SetupExperiment`,
    /// FMI 3.0 `fmi3EnterInitializationMode`); sets the instance's time.
    fn experiment(&mut self, start_time: f64, stop_time: Option<f64>) -> Op<()> {
        if !start_time.is_finite() {
            return refuse(format!("startTime {start_time} is not finite"));
        }
        if let Some(stop) = stop_time {
            if stop.is_nan() || stop < start_time {
                return refuse(format!("stopTime {stop} is before startTime {start_time}"));
            }
        }
        self.time = start_time;
        Ok(())
    }

    /// `fmi2SetupExperiment`.
    pub fn setup_experiment(&mut self, start_time: f64, stop_time: Option<f64>) -> Op<Status> {
        self.check_state("fmi2SetupExperiment", allowed::SETUP_EXPERIMENT)?;
        self.experiment(start_time, stop_time)?;
        Ok(Status::OK)
    }

    /// EnterInitializationMode. FMI 3.0 passes the experiment (`Some((start, stop))`),
    /// which FMI 2.0 gave to `fmi2SetupExperiment` before.
    pub fn enter_initialization_mode(&mut self, experiment: Option<(f64, Option<f64>)>) -> Op<Status> {
        self.check_state(&self.fname("EnterInitializationMode"), allowed::ENTER_INIT)?;
        if let Some((start, stop)) = experiment {
            self.experiment(start, stop)?;
        }
        self.fsm = FsmState::InitializationMode;
        self.dirty = true;
        Ok(Status::OK)
    }

    /// ExitInitializationMode (FMI 3.0: to Step Mode; there is no event mode).
    pub fn exit_initialization_mode(&mut self) -> Op<Status> {
        self.check_state(&self.fname("ExitInitializationMode"), allowed::EXIT_INIT)?;
        self.ensure_model()?;
        self.fsm = FsmState::StepComplete;
        Ok(Status::OK)
    }

    /// Terminate.
    pub fn terminate(&mut self) -> Op<Status> {
        self.check_state(&self.fname("Terminate"), allowed::TERMINATE)?;
        self.fsm = FsmState::Terminated;
        Ok(Status::OK)
    }

    /// Reset: back to `instantiated` with start values; logging settings stay.
    pub fn reset(&mut self) -> Op<Status> {
        self.check_state(&self.fname("Reset"), allowed::RESET)?;
        self.fsm = FsmState::Instantiated;
        self.time = 0.0;
        self.values = Values::start(M::info());
        if let Some(m) = self.model.take() {
            self.spare = Some(m);
        }
        self.dirty = true;
        Ok(Status::OK)
    }

    fn lookup(&self, func: &str, vr: u32, want: BaseType) -> Op<Slot> {
        let info = M::info();
        let vars = &info.variables;
        let want_name = want.name(self.version);
        if self.version == FmiVersion::V3 && vr == info.time_vr() {
            return if want == BaseType::Real {
                Ok(Slot::Time)
            } else {
                refuse(format!("{func}: value reference {vr} is `time`, a Float64 variable, not {want_name}"))
            };
        }
        match vars.get(vr as usize) {
            None => refuse(format!("{func}: unknown value reference {vr}")),
            Some(v) if v.kind.base_type() != want => refuse(format!(
                "{func}: value reference {vr} is `{}`, a {} variable, not {want_name}",
                v.name,
                v.kind.base_type().name(self.version)
            )),
            Some(_) => Ok(Slot::Var(vr as usize)),
        }
    }

    /// The getters of both versions (values as `f64`; FMI 3.0 also `time`).
    pub fn get(&mut self, func: &str, ty: BaseType, vrs: &[u32], out: &mut dyn FnMut(usize, f64)) -> Op<Status> {
        let mask = match self.version {
            FmiVersion::V2 => allowed::GET_FMI2,
            FmiVersion::V3 => allowed::GET_FMI3,
        };
        self.check_state(func, mask)?;
        let mut needs_model = false;
        for &vr in vrs {
            if let Slot::Var(i) = self.lookup(func, vr, ty)? {
                needs_model |= matches!(M::info().variables[i].causality, Causality::Output | Causality::Local);
            }
        }
        if self.fsm == FsmState::InitializationMode && needs_model {
            self.ensure_model()?;
        }
        for (k, &vr) in vrs.iter().enumerate() {
            match self.lookup(func, vr, ty)? {
                Slot::Var(i) => out(k, self.values.get(i as u32).to_f64()),
                Slot::Time => out(k, self.time),
            }
        }
        Ok(Status::OK)
    }

    /// The setters of both versions. All values are checked before any is written, so a
    /// refused call changes nothing.
    pub fn set(&mut self, func: &str, ty: BaseType, vrs: &[u32], vals: &[f64]) -> Op<Status> {
        self.check_state(func, allowed::SET)?;
        if vrs.len() != vals.len() {
            return refuse(format!("{} value references but {} values", vrs.len(), vals.len()));
        }
        for (&vr, &x) in vrs.iter().zip(vals) {
            let i = match self.lookup(func, vr, ty)? {
                Slot::Var(i) => i,
                Slot::Time => return refuse("`time` is the independent variable: it cannot be set"),
            };
            let var = &M::info().variables[i];
            match var.causality {
                Causality::Output | Causality::Local => {
                    return refuse(format!("`{}` is an {}: it cannot be set", var.name, var.causality.as_str()))
                }
                Causality::Parameter if self.fsm == FsmState::StepComplete => {
                    return refuse(format!(
                        "`{}` is a fixed parameter: it can only be set before {}",
                        var.name,
                        self.fname("ExitInitializationMode")
                    ))
                }
                _ => {}
            }
            if matches!(var.kind, Kind::Real { .. }) && !x.is_finite() {
                return refuse(format!("`{}` = {x} is not a finite number", var.name));
            }
            if let Some((lo, hi)) = var.range {
                if !(lo <= x && x <= hi) {
                    return refuse(format!("`{}` = {x} is outside its range [{lo}, {hi}]", var.name));
                }
            }
        }
        for (&vr, &x) in vrs.iter().zip(vals) {
            self.values.set_f64(vr, x);
        }
        if !vrs.is_empty() && self.fsm != FsmState::StepComplete {
            self.dirty = true;
        }
        Ok(Status::OK)
    }

    /// DoStep.
    pub fn do_step(&mut self, t: f64, h: f64) -> Op<Status> {
        self.check_state(&self.fname("DoStep"), allowed::DO_STEP)?;
        if !(h > 0.0 && h.is_finite()) {
            return refuse(format!("communicationStepSize {h} must be positive and finite"));
        }
        let tol = 1e-9 * self.time.abs().max(1.0);
        if !t.is_finite() || (t - self.time).abs() > tol {
            return refuse(format!("currentCommunicationPoint {t} does not match the instance's time {}", self.time));
        }
        let model = self.model.as_mut().expect("stepComplete implies a model");
        let logger = Logger { sink: &self.sink };
        match model.do_step(&mut self.values, t, h, &logger) {
            Ok(()) => {
                self.time = t + h;
                if model.terminated() && self.version == FmiVersion::V2 {
                    // FMI 2.0: the end of the simulation is a Discard with fmi2Terminated.
                    self.fsm = FsmState::StepFailed;
                    logger.event(&format!("the model ended the simulation at t = {}", self.time));
                    return Ok(Status::Discard);
                }
                Ok(Status::OK)
            }
            Err(e) => {
                self.fsm = FsmState::Error;
                refuse(format!("step at t = {t} failed: {e}"))
            }
        }
    }

    /// Output derivatives (FMI 2.0 `fmi2GetRealOutputDerivatives`, FMI 3.0
    /// `fmi3GetOutputDerivatives`): `maxOutputDerivativeOrder="0"`, so only the empty call
    /// succeeds.
    pub fn output_derivatives(&mut self, func: &str, n: usize) -> Op<Status> {
        self.check_state(func, allowed::GET_OUTPUT_DERIVATIVES)?;
        if n == 0 {
            Ok(Status::OK)
        } else {
            refuse("output derivatives are not provided (maxOutputDerivativeOrder=\"0\")")
        }
    }
}
