//! The export layer against a toy model (a first-order lag, exact discretisation), driven
//! through the same generic C-ABI functions the FMUs export.

use fmi_export_layer::fmi2 as ffi;
use fmi_export_layer::fmi2::types::*;
use std::ffi::{c_char, CStr, CString};
use std::ptr::{null, null_mut};
use std::sync::Mutex;

mod common;
use common::*;

static LOG: Mutex<Vec<(i32, String, String)>> = Mutex::new(Vec::new());

// Rust cannot define a C-variadic function on stable; a non-variadic function with the
// fixed arguments is called the same way on the supported ABIs (the message has no
// format arguments: the layer escapes `%`).
unsafe extern "C" fn logger(
    _: *mut std::ffi::c_void,
    _name: *const c_char,
    st: fmi2Status,
    cat: *const c_char,
    msg: *const c_char,
) {
    LOG.lock().unwrap().push((
        st as i32,
        CStr::from_ptr(cat).to_string_lossy().into(),
        CStr::from_ptr(msg).to_string_lossy().into(),
    ));
}

fn callbacks() -> fmi2CallbackFunctions {
    type Fixed = unsafe extern "C" fn(*mut std::ffi::c_void, *const c_char, fmi2Status, *const c_char, *const c_char);
    let f: Fixed = logger;
    // SAFETY: see `logger`.
    let variadic = unsafe {
        std::mem::transmute::<
            Fixed,
            unsafe extern "C" fn(*mut std::ffi::c_void, *const c_char, fmi2Status, *const c_char, *const c_char, ...),
        >(f)
    };
    fmi2CallbackFunctions {
        logger: Some(variadic),
        allocate_memory: None,
        free_memory: None,
        step_finished: None,
        component_environment: null_mut(),
    }
}

struct Inst(fmi2Component);
impl Drop for Inst {
    fn drop(&mut self) {
        unsafe { ffi::free_instance::<Lag>(self.0) }
    }
}

fn instantiate() -> Inst {
    let name = CString::new("lag1").unwrap();
    let guid = CString::new(table().guid()).unwrap();
    let cb = callbacks();
    let c = unsafe { ffi::instantiate::<Lag>(name.as_ptr(), FMI2_COSIMULATION, guid.as_ptr(), null(), &cb, 0, 0) };
    assert!(!c.is_null());
    Inst(c)
}

fn initialized() -> Inst {
    let i = instantiate();
    unsafe {
        assert_eq!(ffi::setup_experiment::<Lag>(i.0, 0, 0.0, 0.0, 0, 0.0), fmi2Status::OK);
        assert_eq!(ffi::enter_initialization_mode::<Lag>(i.0), fmi2Status::OK);
        assert_eq!(ffi::exit_initialization_mode::<Lag>(i.0), fmi2Status::OK);
    }
    i
}

fn get(i: &Inst, vr: u32) -> (fmi2Status, f64) {
    let mut x = f64::NAN;
    let st = unsafe { ffi::get_real::<Lag>(i.0, &vr, 1, &mut x) };
    (st, x)
}
fn set(i: &Inst, vr: u32, x: f64) -> fmi2Status {
    unsafe { ffi::set_real::<Lag>(i.0, &vr, 1, &x) }
}
fn step(i: &Inst, t: f64, h: f64) -> fmi2Status {
    unsafe { ffi::do_step::<Lag>(i.0, t, h, 1) }
}

#[test]
fn steps_follow_the_exact_solution() {
    let i = initialized();
    assert_eq!(set(&i, U, 1.0), fmi2Status::OK);
    let mut t = 0.0;
    for _ in 0..100 {
        assert_eq!(step(&i, t, 0.01), fmi2Status::OK);
        t += 0.01;
    }
    let (st, y) = get(&i, Y);
    assert_eq!(st, fmi2Status::OK);
    // y(1) = 1 - exp(-1 / 0.5)
    assert!((y - (1.0 - (-2.0f64).exp())).abs() < 1e-12, "y = {y}");
    let mut b = 0;
    assert_eq!(unsafe { ffi::get_boolean::<Lag>(i.0, &FLAG, 1, &mut b) }, fmi2Status::OK);
    assert_eq!(b, 1);
    let mut n = 0;
    assert_eq!(unsafe { ffi::get_integer::<Lag>(i.0, &N, 1, &mut n) }, fmi2Status::OK);
    assert_eq!(n, 3);
    let mut real_status = 0.0;
    let st = unsafe {
        ffi::get_status::<Lag>(i.0, "fmi2GetRealStatus", FMI2_LAST_SUCCESSFUL_TIME, |inst| {
            real_status = ffi::instance_time(inst);
            true
        })
    };
    assert_eq!(st, fmi2Status::OK);
    assert!((real_status - 1.0).abs() < 1e-12);
}

#[test]
fn wrong_guid_and_model_exchange_are_refused() {
    let name = CString::new("x").unwrap();
    let bad = CString::new("{00000000-0000-0000-0000-000000000000}").unwrap();
    let good = CString::new(table().guid()).unwrap();
    let cb = callbacks();
    unsafe {
        assert!(ffi::instantiate::<Lag>(name.as_ptr(), FMI2_COSIMULATION, bad.as_ptr(), null(), &cb, 0, 0).is_null());
        assert!(ffi::instantiate::<Lag>(name.as_ptr(), 0, good.as_ptr(), null(), &cb, 0, 0).is_null());
        assert!(
            ffi::instantiate::<Lag>(name.as_ptr(), FMI2_COSIMULATION, good.as_ptr(), null(), null(), 0, 0).is_null()
        );
        assert!(ffi::instantiate::<Lag>(null(), FMI2_COSIMULATION, good.as_ptr(), null(), &cb, 0, 0).is_null());
    }
    let log = LOG.lock().unwrap();
    assert!(log.iter().any(|(_, _, m)| m.contains("does not match")), "{log:?}");
}

#[test]
fn calls_in_wrong_states_are_errors_and_change_nothing() {
    // (state reached, call, expected)
    let i = instantiate();
    unsafe {
        assert_eq!(step(&i, 0.0, 0.01), fmi2Status::Error, "doStep in instantiated");
        assert_eq!(get(&i, Y).0, fmi2Status::Error, "get in instantiated");
        assert_eq!(ffi::exit_initialization_mode::<Lag>(i.0), fmi2Status::Error);
        assert_eq!(ffi::terminate::<Lag>(i.0), fmi2Status::Error, "terminate in instantiated");
        assert_eq!(ffi::enter_initialization_mode::<Lag>(i.0), fmi2Status::OK);
        assert_eq!(ffi::setup_experiment::<Lag>(i.0, 0, 0.0, 0.0, 0, 0.0), fmi2Status::Error, "setup in init mode");
        assert_eq!(ffi::enter_initialization_mode::<Lag>(i.0), fmi2Status::Error);
        assert_eq!(step(&i, 0.0, 0.01), fmi2Status::Error, "doStep in init mode");
        assert_eq!(ffi::terminate::<Lag>(i.0), fmi2Status::Error, "terminate in init mode");
        assert_eq!(get(&i, Y), (fmi2Status::OK, 0.0), "outputs readable in init mode");
        assert_eq!(ffi::exit_initialization_mode::<Lag>(i.0), fmi2Status::OK);
        assert_eq!(ffi::enter_initialization_mode::<Lag>(i.0), fmi2Status::Error);
        assert_eq!(ffi::cancel_step::<Lag>(i.0), fmi2Status::Error);
        assert_eq!(ffi::terminate::<Lag>(i.0), fmi2Status::OK);
        assert_eq!(step(&i, 0.0, 0.01), fmi2Status::Error, "doStep after terminate");
        assert_eq!(set(&i, U, 1.0), fmi2Status::Error, "set after terminate");
        assert_eq!(get(&i, Y).0, fmi2Status::OK, "get after terminate");
        assert_eq!(ffi::reset::<Lag>(i.0), fmi2Status::OK);
        assert_eq!(ffi::setup_experiment::<Lag>(i.0, 0, 0.0, 0.0, 0, 0.0), fmi2Status::OK);
    }
}

#[test]
fn bad_arguments_are_errors_and_change_nothing() {
    let i = initialized();
    assert_eq!(set(&i, U, 0.25), fmi2Status::OK);
    assert_eq!(set(&i, U, f64::NAN), fmi2Status::Error);
    assert_eq!(set(&i, U, f64::INFINITY), fmi2Status::Error);
    assert_eq!(set(&i, 99, 1.0), fmi2Status::Error, "unknown vr");
    assert_eq!(set(&i, Y, 1.0), fmi2Status::Error, "output");
    assert_eq!(set(&i, TAU, 1.0), fmi2Status::Error, "fixed parameter after init");
    assert_eq!(set(&i, FLAG, 1.0), fmi2Status::Error, "Boolean through SetReal");
    let j = instantiate();
    assert_eq!(set(&j, TAU, 11.0), fmi2Status::Error, "outside declared range");
    assert_eq!(set(&j, TAU, 9.0), fmi2Status::OK);
    // a batch with one bad value writes none of them
    let vrs = [U, TAU];
    let vals = [0.75, 2.0];
    assert_eq!(unsafe { ffi::set_real::<Lag>(i.0, vrs.as_ptr(), 2, vals.as_ptr()) }, fmi2Status::Error);
    unsafe {
        assert_eq!(ffi::get_real::<Lag>(i.0, null(), 1, null_mut()), fmi2Status::Error);
        assert_eq!(ffi::get_real::<Lag>(i.0, null(), 0, null_mut()), fmi2Status::OK, "empty call");
        assert_eq!(ffi::get_real::<Lag>(null_mut(), &U, 1, null_mut()), fmi2Status::Error, "NULL instance");
        let mut s = 0 as fmi2String;
        assert_eq!(ffi::get_string::<Lag>(i.0, &U, 1, &mut s), fmi2Status::Error, "no String variables");
    }
    assert_eq!(step(&i, 0.5, 0.01), fmi2Status::Error, "wrong communication point");
    assert_eq!(step(&i, 0.0, -0.01), fmi2Status::Error, "negative step");
    assert_eq!(step(&i, 0.0, f64::NAN), fmi2Status::Error, "NaN step");
    // the instance is still usable and u is still 0.25, tau still 0.5
    assert_eq!(step(&i, 0.0, 0.1), fmi2Status::OK);
    let (_, y) = get(&i, Y);
    assert!((y - 0.25 * (1.0 - (-0.2f64).exp())).abs() < 1e-15, "y = {y}");
}

#[test]
fn invalid_parameters_fail_initialization_and_reset_recovers() {
    let i = instantiate();
    unsafe {
        assert_eq!(set(&i, TAU, -1.0), fmi2Status::OK);
        assert_eq!(ffi::enter_initialization_mode::<Lag>(i.0), fmi2Status::OK);
        assert_eq!(ffi::exit_initialization_mode::<Lag>(i.0), fmi2Status::Error);
        assert_eq!(step(&i, 0.0, 0.01), fmi2Status::Error, "error state");
        assert_eq!(ffi::reset::<Lag>(i.0), fmi2Status::OK);
        assert_eq!(ffi::enter_initialization_mode::<Lag>(i.0), fmi2Status::OK);
        assert_eq!(ffi::exit_initialization_mode::<Lag>(i.0), fmi2Status::OK, "start values restored by reset");
    }
    let log = LOG.lock().unwrap();
    assert!(log.iter().any(|(s, c, m)| *s == 3 && c == "logStatusError" && m.contains("tau = -1")), "{log:?}");
}

#[test]
fn fmu_state_round_trips_are_bit_identical() {
    let i = initialized();
    set(&i, U, 1.0);
    let mut t = 0.0;
    for _ in 0..10 {
        step(&i, t, 0.01);
        t += 0.01;
    }
    let mut s: fmi2FMUstate = null_mut();
    unsafe {
        assert_eq!(ffi::get_fmu_state::<Lag>(i.0, &mut s), fmi2Status::OK);
        let mut size = 0usize;
        assert_eq!(ffi::serialized_fmu_state_size::<Lag>(i.0, s, &mut size), fmi2Status::OK);
        let mut bytes = vec![0 as fmi2Byte; size];
        assert_eq!(ffi::serialize_fmu_state::<Lag>(i.0, s, bytes.as_mut_ptr(), size - 1), fmi2Status::Error);
        assert_eq!(ffi::serialize_fmu_state::<Lag>(i.0, s, bytes.as_mut_ptr(), size), fmi2Status::OK);
        let run = |i: &Inst, t0: f64| {
            let mut t = t0;
            let mut ys = vec![];
            for _ in 0..20 {
                step(i, t, 0.01);
                t += 0.01;
                ys.push(get(i, Y).1.to_bits());
            }
            ys
        };
        let a = run(&i, t);
        assert_eq!(ffi::set_fmu_state::<Lag>(i.0, s), fmi2Status::OK);
        let b = run(&i, t);
        assert_eq!(a, b, "get/set state");
        // deserialize into a fresh instance
        let j = instantiate();
        let mut s2: fmi2FMUstate = null_mut();
        assert_eq!(ffi::deserialize_fmu_state::<Lag>(j.0, bytes.as_ptr(), size, &mut s2), fmi2Status::OK);
        assert_eq!(ffi::set_fmu_state::<Lag>(j.0, s2), fmi2Status::OK);
        assert_eq!(run(&j, t), a, "serialize/deserialize");
        // corrupt and truncated bytes are refused
        let mut bad = bytes.clone();
        bad[40] ^= 1;
        let mut s3: fmi2FMUstate = null_mut();
        assert_eq!(ffi::deserialize_fmu_state::<Lag>(j.0, bad.as_ptr(), size, &mut s3), fmi2Status::Error);
        assert_eq!(ffi::deserialize_fmu_state::<Lag>(j.0, bytes.as_ptr(), size / 2, &mut s3), fmi2Status::Error);
        assert!(s3.is_null());
        assert_eq!(ffi::free_fmu_state::<Lag>(i.0, &mut s), fmi2Status::OK);
        assert!(s.is_null());
        assert_eq!(ffi::free_fmu_state::<Lag>(j.0, &mut s2), fmi2Status::OK);
        assert_eq!(ffi::set_fmu_state::<Lag>(j.0, null_mut()), fmi2Status::Error);
    }
}

#[test]
fn reset_replays_bit_identically() {
    let run = |i: &Inst| {
        set(i, U, 0.7);
        let mut t = 0.0;
        let mut ys = vec![];
        for _ in 0..30 {
            step(i, t, 0.01);
            t += 0.01;
            ys.push(get(i, Y).1.to_bits());
        }
        ys
    };
    let i = initialized();
    let a = run(&i);
    unsafe {
        assert_eq!(ffi::reset::<Lag>(i.0), fmi2Status::OK);
        ffi::setup_experiment::<Lag>(i.0, 0, 0.0, 0.0, 0, 0.0);
        ffi::enter_initialization_mode::<Lag>(i.0);
        ffi::exit_initialization_mode::<Lag>(i.0);
    }
    assert_eq!(run(&i), a);
}

#[test]
fn a_panic_becomes_fatal_not_a_crash() {
    let i = instantiate();
    set(&i, PANIC_AT, 0.0);
    unsafe {
        ffi::enter_initialization_mode::<Lag>(i.0);
        ffi::exit_initialization_mode::<Lag>(i.0);
    }
    assert_eq!(step(&i, 0.0, 0.01), fmi2Status::Fatal);
    assert_eq!(step(&i, 0.0, 0.01), fmi2Status::Error, "no call succeeds after fatal");
    assert_eq!(unsafe { ffi::reset::<Lag>(i.0) }, fmi2Status::Error);
}

#[test]
fn debug_logging_categories() {
    let i = initialized();
    let cat = CString::new("logCalls").unwrap();
    let bad = CString::new("noSuchCategory").unwrap();
    unsafe {
        assert_eq!(ffi::set_debug_logging::<Lag>(i.0, 1, 1, &bad.as_ptr()), fmi2Status::Error);
        assert_eq!(ffi::set_debug_logging::<Lag>(i.0, 1, 1, &cat.as_ptr()), fmi2Status::OK);
    }
    let before = LOG.lock().unwrap().iter().filter(|(_, c, _)| c == "logCalls").count();
    step(&i, 0.0, 0.01);
    let after = LOG.lock().unwrap().iter().filter(|(_, c, _)| c == "logCalls").count();
    assert!(after > before, "logCalls delivered once enabled");
}

#[test]
fn model_description_is_complete_and_guid_tracks_the_interface() {
    let xml = table().model_description_xml();
    for needle in [
        "fmiVersion=\"2.0\"",
        "modelIdentifier=\"Lag\"",
        "canGetAndSetFMUstate=\"true\"",
        "canSerializeFMUstate=\"true\"",
        "stepSize=\"0.01\"",
        "<Outputs>",
        "<InitialUnknowns>",
        "<Unknown index=\"2\"/>",
        "<Unknown index=\"4\"/>",
        "name=\"logStatusError\"",
        "<Unit name=\"s\">",
        "min=\"-10.0\" max=\"10.0\"",
    ] {
        assert!(xml.contains(needle), "missing {needle} in\n{xml}");
    }
    // well-formed
    let mut r = quick_xml::Reader::from_str(&xml);
    loop {
        match r.read_event() {
            Ok(quick_xml::events::Event::Eof) => break,
            Ok(_) => {}
            Err(e) => panic!("malformed XML: {e}"),
        }
    }
    let mut other = table().clone();
    other.variables[0].name = "v";
    assert_ne!(other.guid(), table().guid());
    assert_eq!(table().guid(), table().clone().guid());
}
