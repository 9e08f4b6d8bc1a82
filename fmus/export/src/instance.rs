//! One FMU instance: the FMI 2.0 co-simulation state machine, value storage, argument
//! checks and logging, in safe Rust. The C ABI in [`crate::ffi`] only converts pointers.
//!
//! Conventions (documented in the project README):
//! - a call the standard forbids in the current state, or a call with bad arguments
//!   (unknown value reference, wrong type, non-finite Real, setting an output or a fixed
//!   parameter after initialization) returns `fmi2Error`, is logged, and changes nothing:
//!   the instance stays in its state and the importer may correct the call;
//! - a failure of the model itself (invalid parameters at initialization, a step that
//!   fails) returns `fmi2Error` and puts the instance into the error state, from which
//!   only `fmi2Reset`, `fmi2SetFMUstate`, the getters and `fmi2FreeInstance` lead out;
//! - a panic anywhere returns `fmi2Fatal` and the instance is unusable.

use crate::description::{ModelInfo, LOG_CATEGORIES};
use crate::state;
use crate::types::fmi2Status;
use crate::types::*;
use crate::variables::{Causality, Kind};
use std::ffi::CString;

/// Values of all scalar variables, indexed by value reference. Reals are stored as they
/// are, Integers exactly, Booleans as 0.0 / 1.0.
#[derive(Clone, Debug, PartialEq)]
pub struct Values {
    v: Vec<f64>,
}

impl Values {
    /// Start values of a table.
    pub fn start(info: &ModelInfo) -> Self {
        Values { v: info.variables.iter().map(|v| v.kind.start_value()).collect() }
    }
    /// Builds storage from raw values (used when restoring a serialized state).
    pub(crate) fn from_raw(v: Vec<f64>) -> Self {
        Values { v }
    }
    /// Raw storage.
    pub(crate) fn raw(&self) -> &[f64] {
        &self.v
    }
    /// A Real value.
    #[inline]
    pub fn real(&self, vr: u32) -> f64 {
        self.v[vr as usize]
    }
    /// A Boolean value.
    #[inline]
    pub fn boolean(&self, vr: u32) -> bool {
        self.v[vr as usize] != 0.0
    }
    /// An Integer value.
    #[inline]
    pub fn integer(&self, vr: u32) -> i32 {
        self.v[vr as usize] as i32
    }
    /// Writes a Real (the model writes its outputs with this).
    #[inline]
    pub fn set_real(&mut self, vr: u32, x: f64) {
        self.v[vr as usize] = x;
    }
    /// Writes a Boolean.
    #[inline]
    pub fn set_boolean(&mut self, vr: u32, b: bool) {
        self.v[vr as usize] = if b { 1.0 } else { 0.0 };
    }
}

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
            self.sink.log(fmi2Status::OK, 3, msg);
        }
    }
    /// Sends a warning (category `logStatusWarning`, if enabled).
    pub fn warning(&self, msg: &str) {
        if self.sink.enabled(1) {
            self.sink.log(fmi2Status::Warning, 1, msg);
        }
    }
}

/// What a model crate implements to become an FMU: its table, how to build itself from
/// parameter values, one communication step, and an exact state encoding.
pub trait Model: Clone + Send + Sized + 'static {
    /// The static description (identifier, variable table).
    fn info() -> &'static ModelInfo;
    /// Builds the model from the current values (parameters, inputs) and writes its
    /// outputs. Called at `fmi2ExitInitializationMode`, and in initialization mode when an
    /// output is read after a parameter changed. An `Err` names what was wrong.
    fn initialize(values: &mut Values, log: &Logger) -> Result<Self, String>;
    /// Rebuilds an existing model (of this instance, from before `fmi2Reset` or from an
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
    /// Appends the model's complete dynamic state to `out` (exact: restoring it must give
    /// bit-identical continuations).
    fn serialize(&self, out: &mut Vec<u8>);
    /// Rebuilds the model from bytes written by [`Model::serialize`]; `values` are the
    /// already restored variable values. Must reject garbage with `Err`, never panic.
    fn deserialize(values: &Values, bytes: &[u8]) -> Result<Self, String>;
}

/// The states of the FMI 2.0 co-simulation state machine that this layer implements
/// (no asynchronous stepping, so no `stepInProgress` / `stepCanceled`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub enum FsmState {
    /// After `fmi2Instantiate` or `fmi2Reset`.
    Instantiated = 0,
    /// Between `fmi2EnterInitializationMode` and `fmi2ExitInitializationMode`.
    InitializationMode = 1,
    /// Initialized; `fmi2DoStep` may be called.
    StepComplete = 2,
    /// A step returned Discard (never produced by our models, kept for the table).
    StepFailed = 3,
    /// After `fmi2Terminate`.
    Terminated = 4,
    /// After a model failure.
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
    /// The state's name as the standard writes it.
    pub fn name(self) -> &'static str {
        match self {
            FsmState::Instantiated => "instantiated",
            FsmState::InitializationMode => "initializationMode",
            FsmState::StepComplete => "stepComplete",
            FsmState::StepFailed => "stepFailed",
            FsmState::Terminated => "terminated",
            FsmState::Error => "error",
            FsmState::Fatal => "fatal",
        }
    }
}

/// Sets of states in which a function may be called (FMI 2.0 Table "co-simulation
/// calling sequence", section 4.2.4).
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
    pub const SET_DEBUG_LOGGING: u8 = s(&[Instantiated, InitializationMode, StepComplete, StepFailed, Terminated, Error]);
    pub const SETUP_EXPERIMENT: u8 = s(&[Instantiated]);
    pub const ENTER_INIT: u8 = s(&[Instantiated]);
    pub const EXIT_INIT: u8 = s(&[InitializationMode]);
    pub const TERMINATE: u8 = s(&[StepComplete, StepFailed]);
    pub const RESET: u8 = s(&[Instantiated, InitializationMode, StepComplete, StepFailed, Terminated, Error]);
    pub const GET: u8 = s(&[InitializationMode, StepComplete, StepFailed, Terminated, Error]);
    pub const SET: u8 = s(&[Instantiated, InitializationMode, StepComplete]);
    pub const FMU_STATE: u8 = s(&[Instantiated, InitializationMode, StepComplete, StepFailed, Terminated, Error]);
    pub const DIRECTIONAL: u8 = s(&[InitializationMode, StepComplete, StepFailed, Terminated, Error]);
    pub const SET_INPUT_DERIVATIVES: u8 = s(&[Instantiated, InitializationMode, StepComplete]);
    pub const GET_OUTPUT_DERIVATIVES: u8 = s(&[StepComplete, StepFailed, Terminated, Error]);
    pub const DO_STEP: u8 = s(&[StepComplete]);
    pub const CANCEL_STEP: u8 = 0; // only in stepInProgress, which never exists here
    pub const GET_STATUS: u8 = s(&[StepComplete, StepFailed, Terminated]);
}

/// Where log messages go: the importer's callback (if any) and the enabled categories.
pub struct LogSink {
    pub(crate) logger: fmi2CallbackLogger,
    pub(crate) env: fmi2ComponentEnvironment,
    pub(crate) name: CString,
    pub(crate) logging_on: bool,
    pub(crate) categories: [bool; LOG_CATEGORIES.len()],
}

// The environment pointer is only handed back to the importer's own callback.
unsafe impl Send for LogSink {}

impl LogSink {
    /// A sink without a logger (nothing is delivered), e.g. for tests.
    pub fn silent() -> Self {
        LogSink {
            logger: None,
            env: std::ptr::null_mut(),
            name: CString::new("silent").unwrap(),
            logging_on: false,
            categories: [false; LOG_CATEGORIES.len()],
        }
    }

    fn enabled(&self, category: usize) -> bool {
        self.logger.is_some() && self.logging_on && self.categories[category]
    }

    /// Delivers a message. `%` is doubled because the callback treats the message as a
    /// printf format.
    pub(crate) fn log(&self, status: fmi2Status, category: usize, msg: &str) {
        let Some(f) = self.logger else { return };
        let text = msg.replace('%', "%%").replace('\0', " ");
        let (Ok(c), Ok(m)) = (CString::new(LOG_CATEGORIES[category].0), CString::new(text)) else { return };
        // SAFETY: the importer gave us this callback for exactly this use.
        unsafe { f(self.env, self.name.as_ptr(), status, c.as_ptr(), m.as_ptr()) };
    }
}

/// Magic number at the start of every instance, checked on each call.
pub(crate) const INSTANCE_MAGIC: u64 = 0x3249_4d46_6863_6552; // "ReachFMI2"

/// One instance of model `M`.
#[repr(C)]
pub struct Instance<M: Model> {
    pub(crate) magic: u64,
    pub(crate) sink: LogSink,
    pub(crate) fsm: FsmState,
    pub(crate) time: f64,
    pub(crate) values: Values,
    pub(crate) model: Option<M>,
    /// The model of before the last `fmi2Reset`, kept for [`Model::reinitialize`] (it only
    /// saves work: it is never stepped or read).
    pub(crate) spare: Option<M>,
    /// A parameter or input changed since `model` was built (initialization mode).
    pub(crate) dirty: bool,
    /// The last error message (for diagnostics and tests).
    pub last_error: String,
}

/// Result of a checked operation: `Err((status, message))` is logged by the caller.
pub(crate) type Op<T> = Result<T, (fmi2Status, String)>;

pub(crate) fn refuse<T>(msg: impl Into<String>) -> Op<T> {
    Err((fmi2Status::Error, msg.into()))
}

impl<M: Model> Instance<M> {
    /// A new instance in state `instantiated` with start values.
    pub fn new(sink: LogSink) -> Self {
        Instance {
            magic: INSTANCE_MAGIC,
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

    /// Current values (for tests).
    pub fn values(&self) -> &Values {
        &self.values
    }

    pub(crate) fn check_state(&self, func: &str, mask: u8) -> Op<()> {
        if mask & self.fsm.bit() == 0 {
            return refuse(format!("{func} is not allowed in state {}", self.fsm.name()));
        }
        Ok(())
    }

    /// Logs the outcome of an operation and converts it to a status.
    pub(crate) fn finish(&mut self, func: &str, r: Op<fmi2Status>) -> fmi2Status {
        match r {
            Ok(st) => {
                if self.sink.enabled(2) {
                    self.sink.log(fmi2Status::OK, 2, &format!("{func}: {st:?}"));
                }
                st
            }
            Err((st, msg)) => {
                let msg = format!("{func}: {msg}");
                // Errors are always reported when a logger exists.
                if self.sink.logger.is_some() {
                    let cat = if st == fmi2Status::Warning { 1 } else { 0 };
                    if st != fmi2Status::Warning || self.sink.enabled(1) {
                        self.sink.log(st, cat, &msg);
                    }
                }
                self.last_error = msg;
                st
            }
        }
    }

    fn logger(&self) -> Logger<'_> {
        Logger { sink: &self.sink }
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

    /// `fmi2SetDebugLogging`.
    pub fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> Op<fmi2Status> {
        self.check_state("fmi2SetDebugLogging", allowed::SET_DEBUG_LOGGING)?;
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
        Ok(fmi2Status::OK)
    }

    /// `fmi2SetupExperiment`.
    pub fn setup_experiment(&mut self, start_time: f64, stop_time: Option<f64>) -> Op<fmi2Status> {
        self.check_state("fmi2SetupExperiment", allowed::SETUP_EXPERIMENT)?;
        if !start_time.is_finite() {
            return refuse(format!("startTime {start_time} is not finite"));
        }
        if let Some(stop) = stop_time {
            if !(stop >= start_time) {
                return refuse(format!("stopTime {stop} is before startTime {start_time}"));
            }
        }
        self.time = start_time;
        Ok(fmi2Status::OK)
    }

    /// `fmi2EnterInitializationMode`.
    pub fn enter_initialization_mode(&mut self) -> Op<fmi2Status> {
        self.check_state("fmi2EnterInitializationMode", allowed::ENTER_INIT)?;
        self.fsm = FsmState::InitializationMode;
        self.dirty = true;
        Ok(fmi2Status::OK)
    }

    /// `fmi2ExitInitializationMode`.
    pub fn exit_initialization_mode(&mut self) -> Op<fmi2Status> {
        self.check_state("fmi2ExitInitializationMode", allowed::EXIT_INIT)?;
        self.ensure_model()?;
        self.fsm = FsmState::StepComplete;
        Ok(fmi2Status::OK)
    }

    /// `fmi2Terminate`.
    pub fn terminate(&mut self) -> Op<fmi2Status> {
        self.check_state("fmi2Terminate", allowed::TERMINATE)?;
        self.fsm = FsmState::Terminated;
        Ok(fmi2Status::OK)
    }

    /// `fmi2Reset`: back to `instantiated` with start values; logging settings stay.
    pub fn reset(&mut self) -> Op<fmi2Status> {
        self.check_state("fmi2Reset", allowed::RESET)?;
        self.fsm = FsmState::Instantiated;
        self.time = 0.0;
        self.values = Values::start(M::info());
        if let Some(m) = self.model.take() {
            self.spare = Some(m);
        }
        self.dirty = true;
        Ok(fmi2Status::OK)
    }

    fn lookup(&self, func: &str, vr: u32, want: &str) -> Op<usize> {
        let vars = &M::info().variables;
        match vars.get(vr as usize) {
            None => refuse(format!("{func}: unknown value reference {vr}")),
            Some(v) if v.kind.type_name() != want => refuse(format!(
                "{func}: value reference {vr} is `{}`, a {} variable, not {want}",
                v.name,
                v.kind.type_name()
            )),
            Some(_) => Ok(vr as usize),
        }
    }

    /// `fmi2GetReal` / `fmi2GetInteger` / `fmi2GetBoolean` (values as `f64`).
    pub fn get(&mut self, func: &str, ty: &str, vrs: &[u32], out: &mut dyn FnMut(usize, f64)) -> Op<fmi2Status> {
        self.check_state(func, allowed::GET)?;
        for &vr in vrs {
            self.lookup(func, vr, ty)?;
        }
        if self.fsm == FsmState::InitializationMode {
            let needs_model = vrs.iter().any(|&vr| {
                matches!(M::info().variables[vr as usize].causality, Causality::Output | Causality::Local)
            });
            if needs_model {
                self.ensure_model()?;
            }
        }
        for (i, &vr) in vrs.iter().enumerate() {
            out(i, self.values.v[vr as usize]);
        }
        Ok(fmi2Status::OK)
    }

    /// `fmi2SetReal` / `fmi2SetInteger` / `fmi2SetBoolean`. All values are checked before
    /// any is written, so a refused call changes nothing.
    pub fn set(&mut self, func: &str, ty: &str, vrs: &[u32], vals: &[f64]) -> Op<fmi2Status> {
        self.check_state(func, allowed::SET)?;
        for (&vr, &x) in vrs.iter().zip(vals) {
            let i = self.lookup(func, vr, ty)?;
            let var = &M::info().variables[i];
            match var.causality {
                Causality::Output | Causality::Local => {
                    return refuse(format!("`{}` is an {}: it cannot be set", var.name, var.causality.as_str()))
                }
                Causality::Parameter if self.fsm == FsmState::StepComplete => {
                    return refuse(format!(
                        "`{}` is a fixed parameter: it can only be set before fmi2ExitInitializationMode",
                        var.name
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
            self.values.v[vr as usize] = x;
        }
        if !vrs.is_empty() && self.fsm != FsmState::StepComplete {
            self.dirty = true;
        }
        Ok(fmi2Status::OK)
    }

    /// `fmi2DoStep`.
    pub fn do_step(&mut self, t: f64, h: f64) -> Op<fmi2Status> {
        self.check_state("fmi2DoStep", allowed::DO_STEP)?;
        if !(h > 0.0 && h.is_finite()) {
            return refuse(format!("communicationStepSize {h} must be positive and finite"));
        }
        let tol = 1e-9 * self.time.abs().max(1.0);
        if !t.is_finite() || (t - self.time).abs() > tol {
            return refuse(format!(
                "currentCommunicationPoint {t} does not match the instance's time {}",
                self.time
            ));
        }
        let model = self.model.as_mut().expect("stepComplete implies a model");
        let logger = Logger { sink: &self.sink };
        match model.do_step(&mut self.values, t, h, &logger) {
            Ok(()) => {
                self.time = t + h;
                Ok(fmi2Status::OK)
            }
            Err(e) => {
                self.fsm = FsmState::Error;
                refuse(format!("step at t = {t} failed: {e}"))
            }
        }
    }

    /// A snapshot of the whole instance (everything but logging settings).
    pub fn snapshot(&self) -> state::Snapshot<M> {
        state::Snapshot {
            magic: state::SNAPSHOT_MAGIC,
            fsm: self.fsm,
            time: self.time,
            values: self.values.clone(),
            model: self.model.clone(),
            dirty: self.dirty,
            encoded: Default::default(),
        }
    }

    /// Restores a snapshot.
    pub fn restore(&mut self, s: &state::Snapshot<M>) {
        self.fsm = s.fsm;
        self.time = s.time;
        self.values = s.values.clone();
        self.model = s.model.clone();
        self.dirty = s.dirty;
    }

    /// The model, if initialized (for tests).
    pub fn model(&self) -> Option<&M> {
        self.model.as_ref()
    }

    /// Logger for the model (used by tests).
    pub fn log_handle(&self) -> Logger<'_> {
        self.logger()
    }
}
