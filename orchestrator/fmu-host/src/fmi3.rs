//! FMI 3.0 co-simulation instances, on the raw bindings of `fmi-sys`.
//!
//! The `fmi` crate 0.8 imports FMI 3.0 FMUs (unzipping, the model description, loading
//! the library), but its instance type keeps the instance pointer private and has no
//! FMU-state functions (they are compiled out), which the protocol needs (evaluations
//! restore the learner; checkpoints serialize it). So this module instantiates with
//! `fmi3InstantiateCoSimulation` itself and calls the functions of the library that the
//! `fmi` crate loaded. Only what the host needs: Float64, Int32, Boolean and String
//! values, step mode (no event mode, no early return, no intermediate update), states.
//!
//! Every function returns the raw `fmi3Status`; [`crate::fmu::Fmu`] turns it into an
//! error naming the call.

use std::ffi::{c_char, c_void, CStr, CString};

use fmi::fmi3::binding::{self, fmi3FMUState, fmi3Instance, fmi3Status, Fmi3Binding};

/// `fmi3Status` values.
pub const OK: fmi3Status = binding::fmi3Status_fmi3OK;
pub const WARNING: fmi3Status = binding::fmi3Status_fmi3Warning;
pub const DISCARD: fmi3Status = binding::fmi3Status_fmi3Discard;
pub const ERROR: fmi3Status = binding::fmi3Status_fmi3Error;

/// The FMI 3.0 functions the host calls; an FMU lacking one is refused at load.
pub const REQUIRED: &[&str] = &[
    "fmi3InstantiateCoSimulation",
    "fmi3FreeInstance",
    "fmi3EnterInitializationMode",
    "fmi3ExitInitializationMode",
    "fmi3Terminate",
    "fmi3Reset",
    "fmi3GetFloat64",
    "fmi3SetFloat64",
    "fmi3GetInt32",
    "fmi3SetInt32",
    "fmi3GetBoolean",
    "fmi3SetBoolean",
    "fmi3SetString",
    "fmi3DoStep",
];

/// Needed for FMU states.
pub const STATE: &[&str] = &[
    "fmi3GetFMUState",
    "fmi3SetFMUState",
    "fmi3FreeFMUState",
    "fmi3SerializedFMUStateSize",
    "fmi3SerializeFMUState",
    "fmi3DeserializeFMUState",
];

/// Which of `names` the library does not export.
pub fn missing(b: &Fmi3Binding, names: &[&'static str]) -> Vec<&'static str> {
    names
        .iter()
        .copied()
        .filter(|n| !match *n {
            "fmi3InstantiateCoSimulation" => b.fmi3InstantiateCoSimulation.is_ok(),
            "fmi3FreeInstance" => b.fmi3FreeInstance.is_ok(),
            "fmi3EnterInitializationMode" => b.fmi3EnterInitializationMode.is_ok(),
            "fmi3ExitInitializationMode" => b.fmi3ExitInitializationMode.is_ok(),
            "fmi3Terminate" => b.fmi3Terminate.is_ok(),
            "fmi3Reset" => b.fmi3Reset.is_ok(),
            "fmi3GetFloat64" => b.fmi3GetFloat64.is_ok(),
            "fmi3SetFloat64" => b.fmi3SetFloat64.is_ok(),
            "fmi3GetInt32" => b.fmi3GetInt32.is_ok(),
            "fmi3SetInt32" => b.fmi3SetInt32.is_ok(),
            "fmi3GetBoolean" => b.fmi3GetBoolean.is_ok(),
            "fmi3SetBoolean" => b.fmi3SetBoolean.is_ok(),
            "fmi3SetString" => b.fmi3SetString.is_ok(),
            "fmi3DoStep" => b.fmi3DoStep.is_ok(),
            "fmi3GetFMUState" => b.fmi3GetFMUState.is_ok(),
            "fmi3SetFMUState" => b.fmi3SetFMUState.is_ok(),
            "fmi3FreeFMUState" => b.fmi3FreeFMUState.is_ok(),
            "fmi3SerializedFMUStateSize" => b.fmi3SerializedFMUStateSize.is_ok(),
            "fmi3SerializeFMUState" => b.fmi3SerializeFMUState.is_ok(),
            "fmi3DeserializeFMUState" => b.fmi3DeserializeFMUState.is_ok(),
            _ => false,
        })
        .collect()
}

/// The log callback: the FMU's messages go to the `log` crate with the instance name as
/// target (what [`crate::logcap`] keeps for error messages). Never unwinds into the FMU.
unsafe extern "C" fn log_message(
    env: *mut c_void,
    status: fmi3Status,
    category: *const c_char,
    message: *const c_char,
) {
    let _ = std::panic::catch_unwind(|| {
        let text = |p: *const c_char| {
            if p.is_null() {
                String::new()
            } else {
                // SAFETY: the FMU passes NUL-terminated strings valid during the call.
                unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
            }
        };
        let target = if env.is_null() {
            "fmi3".to_owned()
        } else {
            // SAFETY: `env` is the `CString` boxed in the instance, alive while it lives.
            unsafe { &*(env as *const CString) }.to_string_lossy().into_owned()
        };
        let level = match status {
            OK => log::Level::Info,
            WARNING => log::Level::Warn,
            _ => log::Level::Error,
        };
        log::log!(target: &target, level, "{}: {}", text(category), text(message));
    });
}

/// One FMI 3.0 co-simulation instance.
pub struct Instance3 {
    ptr: fmi3Instance,
    /// The instance name, handed to the FMU as `instanceEnvironment` for the log callback.
    env: Box<CString>,
    /// Reusable FMU-state slots.
    states: Vec<fmi3FMUState>,
    /// The experiment of `setup_experiment`, passed at `fmi3EnterInitializationMode`.
    experiment: (Option<f64>, f64, Option<f64>),
    bools: Vec<bool>,
    /// Declared last: dropped after the instance and its states are freed.
    binding: Fmi3Binding,
}

// SAFETY: an instance is used from one thread at a time (`&mut self` for every call);
// FMI 3.0 allows an instance to move between threads.
unsafe impl Send for Instance3 {}

impl Drop for Instance3 {
    fn drop(&mut self) {
        for s in self.states.iter_mut().filter(|s| !s.is_null()) {
            // SAFETY: states of this instance, freed once.
            unsafe { self.binding.fmi3FreeFMUState(self.ptr, s) };
        }
        // SAFETY: the instance was created by this library and is freed once.
        unsafe { self.binding.fmi3FreeInstance(self.ptr) };
    }
}

impl Instance3 {
    /// `fmi3InstantiateCoSimulation` (no event mode, no early return). `None` if the FMU
    /// returns NULL.
    pub fn instantiate(
        binding: Fmi3Binding,
        name: &str,
        token: &str,
        resources: &str,
        logging_on: bool,
    ) -> Option<Instance3> {
        let env = Box::new(CString::new(name).ok()?);
        let token = CString::new(token).ok()?;
        let resources = CString::new(resources).ok()?;
        // SAFETY: all strings outlive the call; `env` lives in the box as long as the
        // instance; the callback never unwinds.
        let ptr = unsafe {
            binding.fmi3InstantiateCoSimulation(
                env.as_ptr(),
                token.as_ptr(),
                resources.as_ptr(),
                false,
                logging_on,
                false,
                false,
                std::ptr::null(),
                0,
                &*env as *const CString as *mut c_void,
                Some(log_message),
                None,
            )
        };
        if ptr.is_null() {
            return None;
        }
        Some(Instance3 { ptr, env, states: Vec::new(), experiment: (None, 0.0, None), bools: Vec::new(), binding })
    }

    pub fn name(&self) -> String {
        self.env.to_string_lossy().into_owned()
    }

    /// Kept for [`Self::enter_initialization_mode`] (FMI 3.0 has no fmi3SetupExperiment).
    pub fn setup_experiment(&mut self, tolerance: Option<f64>, start: f64, stop: Option<f64>) {
        self.experiment = (tolerance, start, stop);
    }

    pub fn enter_initialization_mode(&mut self) -> fmi3Status {
        let (tol, start, stop) = self.experiment;
        // SAFETY: a live instance.
        unsafe {
            self.binding.fmi3EnterInitializationMode(
                self.ptr,
                tol.is_some(),
                tol.unwrap_or(0.0),
                start,
                stop.is_some(),
                stop.unwrap_or(0.0),
            )
        }
    }

    pub fn exit_initialization_mode(&mut self) -> fmi3Status {
        // SAFETY: a live instance.
        unsafe { self.binding.fmi3ExitInitializationMode(self.ptr) }
    }

    pub fn terminate(&mut self) -> fmi3Status {
        // SAFETY: a live instance.
        unsafe { self.binding.fmi3Terminate(self.ptr) }
    }

    pub fn reset(&mut self) -> fmi3Status {
        // SAFETY: a live instance.
        unsafe { self.binding.fmi3Reset(self.ptr) }
    }

    /// `fmi3DoStep`; returns the status and, if the FMU asks to end the simulation
    /// (`terminateSimulation`), the time it reached.
    pub fn do_step(&mut self, t: f64, h: f64) -> (fmi3Status, Option<f64>) {
        let (mut event, mut terminate, mut early, mut last) = (false, false, false, t);
        // SAFETY: a live instance; the out pointers are valid locals.
        let s = unsafe {
            self.binding.fmi3DoStep(self.ptr, t, h, false, &mut event, &mut terminate, &mut early, &mut last)
        };
        (s, terminate.then_some(last))
    }

    pub fn set_float64(&mut self, vrs: &[u32], v: &[f64]) -> fmi3Status {
        // SAFETY: slices of the given lengths.
        unsafe { self.binding.fmi3SetFloat64(self.ptr, vrs.as_ptr(), vrs.len(), v.as_ptr(), v.len()) }
    }

    pub fn get_float64(&mut self, vrs: &[u32], v: &mut [f64]) -> fmi3Status {
        // SAFETY: slices of the given lengths.
        unsafe { self.binding.fmi3GetFloat64(self.ptr, vrs.as_ptr(), vrs.len(), v.as_mut_ptr(), v.len()) }
    }

    pub fn set_int32(&mut self, vrs: &[u32], v: &[i32]) -> fmi3Status {
        // SAFETY: slices of the given lengths.
        unsafe { self.binding.fmi3SetInt32(self.ptr, vrs.as_ptr(), vrs.len(), v.as_ptr(), v.len()) }
    }

    pub fn get_int32(&mut self, vrs: &[u32], v: &mut [i32]) -> fmi3Status {
        // SAFETY: slices of the given lengths.
        unsafe { self.binding.fmi3GetInt32(self.ptr, vrs.as_ptr(), vrs.len(), v.as_mut_ptr(), v.len()) }
    }

    /// Booleans as 0/1 (the store's form), converted to `fmi3Boolean`.
    pub fn set_boolean(&mut self, vrs: &[u32], v: &[i32]) -> fmi3Status {
        self.bools.clear();
        self.bools.extend(v.iter().map(|x| *x != 0));
        // SAFETY: slices of the given lengths.
        unsafe { self.binding.fmi3SetBoolean(self.ptr, vrs.as_ptr(), vrs.len(), self.bools.as_ptr(), self.bools.len()) }
    }

    pub fn get_boolean(&mut self, vrs: &[u32], v: &mut [i32]) -> fmi3Status {
        self.bools.clear();
        self.bools.resize(v.len(), false);
        // SAFETY: slices of the given lengths.
        let s = unsafe {
            self.binding.fmi3GetBoolean(self.ptr, vrs.as_ptr(), vrs.len(), self.bools.as_mut_ptr(), self.bools.len())
        };
        for (o, b) in v.iter_mut().zip(&self.bools) {
            *o = *b as i32;
        }
        s
    }

    pub fn set_string(&mut self, vr: u32, v: &CStr) -> fmi3Status {
        let p = v.as_ptr();
        // SAFETY: one value reference and one valid string.
        unsafe { self.binding.fmi3SetString(self.ptr, &vr, 1, &p, 1) }
    }

    /// Save the current state into `slot` (the FMU updates an existing state in place).
    pub fn save_state(&mut self, slot: usize) -> fmi3Status {
        if slot >= self.states.len() {
            self.states.resize(slot + 1, std::ptr::null_mut());
        }
        // SAFETY: a live instance; the slot holds NULL or a state of this instance.
        unsafe { self.binding.fmi3GetFMUState(self.ptr, &mut self.states[slot]) }
    }

    /// Restore `slot`; `None` if it was never saved.
    pub fn restore_state(&mut self, slot: usize) -> Option<fmi3Status> {
        let s = *self.states.get(slot).filter(|s| !s.is_null())?;
        // SAFETY: a state of this instance.
        Some(unsafe { self.binding.fmi3SetFMUState(self.ptr, s) })
    }

    /// Serialize `slot`: (status, bytes); `None` if it was never saved.
    pub fn serialize_state(&mut self, slot: usize) -> Option<(fmi3Status, Vec<u8>)> {
        let s = *self.states.get(slot).filter(|s| !s.is_null())?;
        let mut size = 0usize;
        // SAFETY: a state of this instance; `size` is a valid out pointer.
        let st = unsafe { self.binding.fmi3SerializedFMUStateSize(self.ptr, s, &mut size) };
        if st > WARNING {
            return Some((st, Vec::new()));
        }
        let mut bytes = vec![0u8; size];
        // SAFETY: a buffer of `size` bytes.
        let st = unsafe { self.binding.fmi3SerializeFMUState(self.ptr, s, bytes.as_mut_ptr(), size) };
        Some((st, bytes))
    }

    /// Deserialize `bytes` and make them the current state.
    pub fn load_serialized_state(&mut self, bytes: &[u8]) -> (fmi3Status, &'static str) {
        let mut s: fmi3FMUState = std::ptr::null_mut();
        // SAFETY: `bytes` is valid for its length; `s` receives a new state.
        let st = unsafe { self.binding.fmi3DeserializeFMUState(self.ptr, bytes.as_ptr(), bytes.len(), &mut s) };
        if st > WARNING || s.is_null() {
            return (st.max(ERROR), "fmi3DeserializeFMUState");
        }
        // SAFETY: a state of this instance, freed once after being set.
        let set = unsafe { self.binding.fmi3SetFMUState(self.ptr, s) };
        unsafe { self.binding.fmi3FreeFMUState(self.ptr, &mut s) };
        (set, "fmi3SetFMUState")
    }
}
