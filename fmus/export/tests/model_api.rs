//! What a model sees of the layer and what the importer sees of the model, through the
//! functions `export_fmu!` generates (this test binary is an FMU's library): Integer and
//! Boolean values reaching the model, outputs read in initialization mode, the model's
//! event and warning messages under SetDebugLogging, a model that ends the simulation
//! (FMI 2.0 Discard and `fmi2Terminated`, FMI 3.0 `terminateSimulation`), the time
//! checks of DoStep, and the version strings.

use fmi_export_layer::fmi2::types::*;
use fmi_export_layer::fmi3;
use fmi_export_layer::fmi3::types::fmi3Status;
use fmi_export_layer::{Logger, Model, ModelInfo, Values, Variable};
use std::ffi::{c_char, c_void, CStr, CString};
use std::ptr::{null, null_mut};
use std::sync::{Mutex, OnceLock};

const Y0: u32 = 0;
const K: u32 = 1;
const ON: u32 = 2;
const U: u32 = 3;
const B: u32 = 4;
const Y: u32 = 5;
const K_OUT: u32 = 6;
const ON_AND_NOT_B: u32 = 7;
const EVENTS_ON: u32 = 8;
const STOP_AFTER: u32 = 9;
const STEPS: u32 = 10;
const K_TIMES_STEPS: u32 = 11;

/// y' = u from y(0) = y0; the Integer and Boolean parameters and inputs are echoed as
/// outputs; every step sends an event, a step with u > 1 a warning; after `stop_after`
/// steps (if > 0) the model asks to end the simulation.
#[derive(Clone)]
struct Probe {
    y: f64,
    steps: i32,
    stop_after: i32,
}

fn table() -> &'static ModelInfo {
    static I: OnceLock<ModelInfo> = OnceLock::new();
    I.get_or_init(|| ModelInfo {
        model_identifier: "Probe",
        description: "what the model sees",
        version: "1",
        variables: vec![
            Variable::real_parameter("y0", 0.25, None, "initial value (must not be negative)").with_range(-1.0, 1.0),
            Variable::int_parameter("k", -7, "an Integer parameter"),
            Variable::bool_parameter("on", true, "a Boolean parameter"),
            Variable::real_input("u", 0.0, None, "slope"),
            Variable::bool_input("b", false, "a Boolean input"),
            Variable::real_output("y", None, "y0 + integral of u"),
            Variable::real_output("k_out", None, "k, as the model read it"),
            Variable::bool_output("on_and_not_b", "on and not b, as the model read them"),
            Variable::bool_output("events_on", "whether the model's event messages would be delivered"),
            Variable::int_parameter("stop_after", 0, "end the simulation after this many steps (0: never)"),
            Variable::real_output("steps", None, "steps taken"),
            Variable::int_output("k_times_steps", "k times the steps taken, an Integer output"),
        ],
        default_stop_time: 1.0,
        default_step_size: 0.01,
        documentation: "",
    })
}

impl Probe {
    fn write(&self, v: &mut Values, log: &Logger) {
        v.set_real(Y, self.y);
        v.set_real(K_OUT, f64::from(v.integer(K)));
        v.set_boolean(ON_AND_NOT_B, v.boolean(ON) && !v.boolean(B));
        v.set_boolean(EVENTS_ON, log.events_enabled());
        v.set_real(STEPS, f64::from(self.steps));
        v.set_integer(K_TIMES_STEPS, v.integer(K).saturating_mul(self.steps));
    }
}

impl Model for Probe {
    fn info() -> &'static ModelInfo {
        table()
    }
    fn initialize(v: &mut Values, log: &Logger) -> Result<Self, String> {
        let y0 = v.real(Y0);
        if y0 < 0.0 {
            return Err(format!("y0 = {y0} must not be negative"));
        }
        let m = Probe { y: y0, steps: 0, stop_after: v.integer(STOP_AFTER) };
        m.write(v, log);
        Ok(m)
    }
    fn do_step(&mut self, v: &mut Values, _t: f64, h: f64, log: &Logger) -> Result<(), String> {
        let u = v.real(U);
        self.y += u * h;
        self.steps += 1;
        log.event(&format!("step {}", self.steps));
        if u > 1.0 {
            log.warning(&format!("u = {u} > 1"));
        }
        self.write(v, log);
        Ok(())
    }
    fn terminated(&self) -> bool {
        self.stop_after > 0 && self.steps >= self.stop_after
    }
    fn serialize(&self, out: &mut Vec<u8>) {
        out.extend_from_slice(&self.y.to_le_bytes());
        out.extend_from_slice(&self.steps.to_le_bytes());
        out.extend_from_slice(&self.stop_after.to_le_bytes());
    }
    fn deserialize(_: &Values, b: &[u8]) -> Result<Self, String> {
        if b.len() != 16 {
            return Err(format!("expected 16 bytes, got {}", b.len()));
        }
        Ok(Probe {
            y: f64::from_le_bytes(b[0..8].try_into().unwrap()),
            steps: i32::from_le_bytes(b[8..12].try_into().unwrap()),
            stop_after: i32::from_le_bytes(b[12..16].try_into().unwrap()),
        })
    }
}

fmi_export_layer::export_fmu!(Probe);
use fmi2_exports::*;

/// (status, category, message) of every logged message, per instance name.
static LOG: Mutex<Vec<(String, i32, String, String)>> = Mutex::new(Vec::new());

// A non-variadic function with the fixed arguments is called the same way on the
// supported ABIs (the layer's messages carry no format arguments).
unsafe extern "C" fn logger(
    _: *mut c_void,
    name: *const c_char,
    st: fmi2Status,
    cat: *const c_char,
    msg: *const c_char,
) {
    let s = |p: *const c_char| CStr::from_ptr(p).to_string_lossy().into_owned();
    LOG.lock().unwrap().push((s(name), st as i32, s(cat), s(msg)));
}

/// The messages logged so far by the instance called `name`: (status, category, message).
fn logged(name: &str) -> Vec<(i32, String, String)> {
    LOG.lock().unwrap().iter().filter(|e| e.0 == name).map(|e| (e.1, e.2.clone(), e.3.clone())).collect()
}

struct Inst(fmi2Component);
impl Drop for Inst {
    fn drop(&mut self) {
        unsafe { fmi2FreeInstance(self.0) }
    }
}

/// An FMI 2.0 instance called `name`, with the test's logger if `with_logger`.
fn instantiate(name: &str, with_logger: bool, logging_on: bool) -> Inst {
    type Fixed = unsafe extern "C" fn(*mut c_void, *const c_char, fmi2Status, *const c_char, *const c_char);
    let f: Fixed = logger;
    // SAFETY: see `logger`.
    let variadic = unsafe {
        std::mem::transmute::<
            Fixed,
            unsafe extern "C" fn(*mut c_void, *const c_char, fmi2Status, *const c_char, *const c_char, ...),
        >(f)
    };
    let cb = fmi2CallbackFunctions {
        logger: if with_logger { Some(variadic) } else { None },
        allocate_memory: None,
        free_memory: None,
        step_finished: None,
        component_environment: null_mut(),
    };
    let n = CString::new(name).unwrap();
    let guid = CString::new(table().guid()).unwrap();
    let c = unsafe {
        fmi2Instantiate(n.as_ptr(), FMI2_COSIMULATION, guid.as_ptr(), null(), &cb, 0, logging_on as fmi2Boolean)
    };
    assert!(!c.is_null());
    Inst(c)
}

fn setup(i: &Inst, t0: f64) {
    unsafe {
        assert_eq!(fmi2SetupExperiment(i.0, 0, 0.0, t0, 0, 0.0), fmi2Status::OK);
        assert_eq!(fmi2EnterInitializationMode(i.0), fmi2Status::OK);
    }
}
fn exit(i: &Inst) {
    assert_eq!(unsafe { fmi2ExitInitializationMode(i.0) }, fmi2Status::OK);
}
fn real(i: &Inst, vr: u32) -> (fmi2Status, f64) {
    let mut x = f64::NAN;
    (unsafe { fmi2GetReal(i.0, &vr, 1, &mut x) }, x)
}
fn boolean(i: &Inst, vr: u32) -> bool {
    let mut x = -1;
    assert_eq!(unsafe { fmi2GetBoolean(i.0, &vr, 1, &mut x) }, fmi2Status::OK);
    assert!(x == 0 || x == 1, "fmi2Boolean {x}");
    x == 1
}
fn set_real(i: &Inst, vr: u32, x: f64) -> fmi2Status {
    unsafe { fmi2SetReal(i.0, &vr, 1, &x) }
}
fn step(i: &Inst, t: f64, h: f64) -> fmi2Status {
    unsafe { fmi2DoStep(i.0, t, h, 1) }
}

#[test]
fn the_version_strings() {
    unsafe {
        assert_eq!(CStr::from_ptr(fmi2GetTypesPlatform()).to_str(), Ok("default"));
        assert_eq!(CStr::from_ptr(fmi2GetVersion()).to_str(), Ok("2.0"));
        assert_eq!(CStr::from_ptr(fmi3_exports::fmi3GetVersion()).to_str(), Ok("3.0"));
    }
}

#[test]
fn integers_and_booleans_reach_the_model_as_set() {
    // The storage's own view, before any instance: the table's start values.
    let v = Values::start(table());
    assert_eq!((v.integer(K), v.boolean(ON), v.boolean(B), v.integer(STOP_AFTER)), (-7, true, false, 0));

    let i = instantiate("ints", false, false);
    setup(&i, 0.0);
    let (k, on, b): (fmi2Integer, fmi2Boolean, fmi2Boolean) = (-42, 1, 1);
    unsafe {
        assert_eq!(fmi2SetInteger(i.0, &K, 1, &k), fmi2Status::OK);
        assert_eq!(fmi2SetBoolean(i.0, &ON, 1, &on), fmi2Status::OK);
        assert_eq!(fmi2SetBoolean(i.0, &B, 1, &b), fmi2Status::OK);
    }
    exit(&i);
    assert_eq!(real(&i, K_OUT), (fmi2Status::OK, -42.0));
    assert!(!boolean(&i, ON_AND_NOT_B), "on and b both true");
    let b: fmi2Boolean = 0;
    assert_eq!(unsafe { fmi2SetBoolean(i.0, &B, 1, &b) }, fmi2Status::OK);
    assert_eq!(step(&i, 0.0, 0.01), fmi2Status::OK);
    assert!(boolean(&i, ON_AND_NOT_B), "on true, b false");
    let mut k_back: fmi2Integer = 0;
    assert_eq!(unsafe { fmi2GetInteger(i.0, &K, 1, &mut k_back) }, fmi2Status::OK);
    assert_eq!(k_back, -42);
    // An Integer output written by the model (`set_integer`) reads back exactly, also at
    // the ends of the i32 range.
    assert_eq!(step(&i, 0.01, 0.01), fmi2Status::OK);
    let mut prod: fmi2Integer = 0;
    assert_eq!(unsafe { fmi2GetInteger(i.0, &K_TIMES_STEPS, 1, &mut prod) }, fmi2Status::OK);
    assert_eq!(prod, -84);
    let mut v = Values::start(table());
    for x in [i32::MIN, -1, 0, 1, i32::MAX] {
        v.set_integer(K_TIMES_STEPS, x);
        assert_eq!(v.integer(K_TIMES_STEPS), x);
    }
}

#[test]
fn outputs_read_in_initialization_mode_come_from_the_model_built_from_the_parameters_so_far() {
    let i = instantiate("init", true, true);
    setup(&i, 0.0);
    // The stored start of the output is 0; the model writes y0.
    assert_eq!(real(&i, Y), (fmi2Status::OK, 0.25));
    assert_eq!(set_real(&i, Y0, 0.5), fmi2Status::OK);
    assert_eq!(real(&i, Y), (fmi2Status::OK, 0.5), "a parameter set after an output was read rebuilds the model");
    // Reading a parameter builds nothing: an invalid value is only refused when an output
    // is read (or at ExitInitializationMode).
    assert_eq!(set_real(&i, Y0, -0.5), fmi2Status::OK);
    assert_eq!(real(&i, Y0), (fmi2Status::OK, -0.5));
    assert_eq!(real(&i, Y).0, fmi2Status::Error);
    let (st, _, msg) = logged("init").pop().unwrap();
    assert_eq!(st, fmi2Status::Error as i32);
    assert_eq!(msg, "fmi2GetReal: initialization failed: y0 = -0.5 must not be negative");
}

#[test]
fn a_parameter_may_be_set_anywhere_in_its_range_and_nowhere_outside() {
    let i = instantiate("range", false, false);
    setup(&i, 0.0);
    for x in [-1.0, 0.0, 0.9, 1.0] {
        assert_eq!(set_real(&i, Y0, x), fmi2Status::OK, "y0 = {x}");
        assert_eq!(real(&i, Y0).1, x);
    }
    for x in [1.0 + 1e-12, -1.5, f64::NAN] {
        assert_eq!(set_real(&i, Y0, x), fmi2Status::Error, "y0 = {x}");
        assert_eq!(real(&i, Y0).1, 1.0, "a refused value changes nothing");
    }
}

#[test]
fn model_events_and_warnings_follow_set_debug_logging() {
    let i = instantiate("chat", true, true);
    setup(&i, 0.0);
    exit(&i);
    let msgs =
        |from: usize| logged("chat")[from..].iter().map(|(s, c, m)| (*s, c.clone(), m.clone())).collect::<Vec<_>>();
    assert!(boolean(&i, EVENTS_ON));
    let n0 = logged("chat").len();
    assert_eq!(set_real(&i, U, 2.0), fmi2Status::OK);
    assert_eq!(step(&i, 0.0, 0.01), fmi2Status::OK);
    let got: Vec<_> = msgs(n0).into_iter().filter(|m| m.1 != "logCalls").collect();
    assert_eq!(
        got,
        vec![
            (fmi2Status::OK as i32, "logEvents".to_string(), "step 1".to_string()),
            (fmi2Status::Warning as i32, "logStatusWarning".to_string(), "u = 2 > 1".to_string()),
        ]
    );

    // All off: nothing but errors.
    assert_eq!(unsafe { fmi2SetDebugLogging(i.0, 0, 0, null()) }, fmi2Status::OK);
    let n1 = logged("chat").len();
    assert_eq!(step(&i, 0.01, 0.01), fmi2Status::OK);
    assert!(!boolean(&i, EVENTS_ON));
    assert_eq!(msgs(n1), vec![]);

    // Only warnings on: the warning, not the event.
    let cat = CString::new("logStatusWarning").unwrap();
    let cats = [cat.as_ptr()];
    assert_eq!(unsafe { fmi2SetDebugLogging(i.0, 1, 1, cats.as_ptr()) }, fmi2Status::OK);
    let n2 = logged("chat").len();
    assert_eq!(step(&i, 0.02, 0.01), fmi2Status::OK);
    assert!(!boolean(&i, EVENTS_ON));
    assert_eq!(msgs(n2), vec![(fmi2Status::Warning as i32, "logStatusWarning".to_string(), "u = 2 > 1".to_string())]);

    // Only events on (and warnings off again).
    let ev = CString::new("logEvents").unwrap();
    assert_eq!(unsafe { fmi2SetDebugLogging(i.0, 0, 1, cats.as_ptr()) }, fmi2Status::OK);
    let evs = [ev.as_ptr()];
    assert_eq!(unsafe { fmi2SetDebugLogging(i.0, 1, 1, evs.as_ptr()) }, fmi2Status::OK);
    let n3 = logged("chat").len();
    assert_eq!(step(&i, 0.03, 0.01), fmi2Status::OK);
    assert!(boolean(&i, EVENTS_ON));
    assert_eq!(msgs(n3), vec![(fmi2Status::OK as i32, "logEvents".to_string(), "step 4".to_string())]);
}

#[test]
fn without_logging_on_or_without_a_callback_the_model_is_told_events_are_off() {
    // loggingOn = false at instantiation: every category starts enabled, none is delivered.
    let quiet = instantiate("quiet", true, false);
    setup(&quiet, 0.0);
    exit(&quiet);
    assert!(!boolean(&quiet, EVENTS_ON));
    assert_eq!(set_real(&quiet, U, 2.0), fmi2Status::OK);
    assert_eq!(step(&quiet, 0.0, 0.01), fmi2Status::OK);
    assert_eq!(logged("quiet"), vec![]);
    // An error is still reported.
    assert_eq!(step(&quiet, 5.0, 0.01), fmi2Status::Error);
    assert_eq!(logged("quiet").len(), 1);
    assert_eq!(logged("quiet")[0].1, "logStatusError");

    // No callback, logging on: nothing could be delivered, so the model is told so.
    let deaf = instantiate("deaf", false, true);
    setup(&deaf, 0.0);
    exit(&deaf);
    assert!(!boolean(&deaf, EVENTS_ON));
}

#[test]
fn a_model_that_ends_the_simulation_fmi2() {
    let i = instantiate("stop2", false, false);
    setup(&i, 0.0);
    let n: fmi2Integer = 2;
    assert_eq!(unsafe { fmi2SetInteger(i.0, &STOP_AFTER, 1, &n) }, fmi2Status::OK);
    exit(&i);
    let terminated = |i: &Inst| {
        let mut b: fmi2Boolean = -1;
        assert_eq!(unsafe { fmi2GetBooleanStatus(i.0, FMI2_TERMINATED, &mut b) }, fmi2Status::OK);
        b
    };
    let last_time = |i: &Inst| {
        let mut t = f64::NAN;
        assert_eq!(unsafe { fmi2GetRealStatus(i.0, FMI2_LAST_SUCCESSFUL_TIME, &mut t) }, fmi2Status::OK);
        t
    };
    assert_eq!(step(&i, 0.0, 0.01), fmi2Status::OK);
    assert_eq!(terminated(&i), 0);
    assert_eq!(last_time(&i), 0.01);
    assert_eq!(step(&i, 0.01, 0.02), fmi2Status::Discard, "the model ended the simulation");
    assert_eq!(terminated(&i), 1);
    assert_eq!(last_time(&i), 0.01 + 0.02);
    assert_eq!(real(&i, STEPS), (fmi2Status::OK, 2.0));
    // stepFailed: no further step, Terminate is allowed.
    assert_eq!(step(&i, 0.03, 0.01), fmi2Status::Error);
    assert_eq!(unsafe { fmi2Terminate(i.0) }, fmi2Status::OK);

    // Without stop_after the model never ends it.
    let j = instantiate("run2", false, false);
    setup(&j, 0.0);
    exit(&j);
    for k in 0..5 {
        assert_eq!(step(&j, k as f64 * 0.01, 0.01), fmi2Status::OK);
    }
    assert_eq!(terminated(&j), 0);
}

#[test]
fn a_model_that_ends_the_simulation_fmi3() {
    let token = CString::new(table().guid()).unwrap();
    let name = CString::new("stop3").unwrap();
    unsafe {
        let c = fmi3::instantiate::<Probe>(
            name.as_ptr(),
            token.as_ptr(),
            null(),
            0,
            0,
            0,
            0,
            null(),
            0,
            null_mut(),
            None,
            None,
        );
        assert!(!c.is_null());
        assert_eq!(fmi3::enter_initialization_mode::<Probe>(c, 0, 0.0, 0.0, 0, 0.0), fmi3Status::OK);
        let n: i32 = 2;
        assert_eq!(fmi3::set_int32::<Probe>(c, &STOP_AFTER, 1, &n, 1), fmi3Status::OK);
        assert_eq!(fmi3::exit_initialization_mode::<Probe>(c), fmi3Status::OK);
        let (mut event, mut terminate, mut early, mut last) = (9u8, 9u8, 9u8, f64::NAN);
        let mut flags = Vec::new();
        for k in 0..3 {
            let st =
                fmi3::do_step::<Probe>(c, k as f64 * 0.01, 0.01, 1, &mut event, &mut terminate, &mut early, &mut last);
            flags.push((st, event, terminate, early));
        }
        // FMI 3.0 reports the end through terminateSimulation with OK; the instance stays
        // in Step Mode (the importer decides), and the flag stays set.
        assert_eq!(flags, vec![(fmi3Status::OK, 0, 0, 0), (fmi3Status::OK, 0, 1, 0), (fmi3Status::OK, 0, 1, 0)]);
        assert_eq!(last, 0.03);
        assert_eq!(fmi3::terminate::<Probe>(c), fmi3Status::OK);
        fmi3::free_instance::<Probe>(c);
    }
}

#[test]
fn do_step_checks_the_step_size_and_the_communication_point() {
    let i = instantiate("time", false, false);
    setup(&i, 0.0);
    exit(&i);
    assert_eq!(step(&i, 0.0, 0.0), fmi2Status::Error, "a zero step");
    assert_eq!(step(&i, 0.0, -0.01), fmi2Status::Error, "a negative step");
    assert_eq!(step(&i, 0.0, f64::INFINITY), fmi2Status::Error);
    // The communication point may differ from the instance's time by 1e-9 * max(1, |t|).
    assert_eq!(step(&i, 2e-9, 0.01), fmi2Status::Error, "off by twice the tolerance");
    assert_eq!(step(&i, 1e-9, 0.01), fmi2Status::OK, "off by exactly the tolerance");
    assert_eq!(real(&i, STEPS).1, 1.0);

    // At t = 1e6 the tolerance is 1e-3 (relative).
    let late = instantiate("late", false, false);
    setup(&late, 1e6);
    exit(&late);
    assert_eq!(step(&late, 1e6 + 2e-3, 0.01), fmi2Status::Error);
    assert_eq!(step(&late, 1e6 + 5e-4, 0.01), fmi2Status::OK);
    let mut t = f64::NAN;
    assert_eq!(unsafe { fmi2GetRealStatus(late.0, FMI2_LAST_SUCCESSFUL_TIME, &mut t) }, fmi2Status::OK);
    assert_eq!(t, 1e6 + 5e-4 + 0.01, "the step ends at the given point plus the step");
}
