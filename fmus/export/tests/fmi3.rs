//! The FMI 3.0 side of the export layer against the toy model (first-order lag), driven
//! through the functions `export_fmu!` exports: the same numbers as FMI 2.0, the FMI 3.0
//! state machine, the shared argument checks, the functions that do not apply, logging,
//! FMU state (including bytes serialized through FMI 2.0), and modelDescription.xml 3.0.

use fmi_export_layer::fmi3::types::*;
use fmi_export_layer::fmi3::FMI3_FUNCTIONS;
use fmi_export_layer::{fmi2, testing, Causality, FmiVersion};
use std::collections::{BTreeMap, BTreeSet};
use std::ffi::{c_char, c_void, CStr, CString};
use std::ptr::{null, null_mut};
use std::sync::Mutex;

mod common;
use common::*;

// The exported symbols of a real FMU crate, here for the toy model.
fmi_export_layer::export_fmu!(Lag);
use fmi3_exports as x;

static LOG: Mutex<Vec<(i32, String, String)>> = Mutex::new(Vec::new());

unsafe extern "C" fn logger(_: *mut c_void, st: fmi3Status, cat: *const c_char, msg: *const c_char) {
    let cat = if cat.is_null() { String::new() } else { CStr::from_ptr(cat).to_string_lossy().into() };
    LOG.lock().unwrap().push((st as i32, cat, CStr::from_ptr(msg).to_string_lossy().into()));
}

fn logged(needle: &str) -> bool {
    LOG.lock().unwrap().iter().any(|(_, _, m)| m.contains(needle))
}

const OK: fmi3Status = fmi3Status::OK;
const ERR: fmi3Status = fmi3Status::Error;

struct Inst(fmi3Instance);
impl Drop for Inst {
    fn drop(&mut self) {
        unsafe { x::fmi3FreeInstance(self.0) }
    }
}

fn instantiate_with(name: &str, token: &str, event_mode: u8, n_required: usize) -> fmi3Instance {
    let name = CString::new(name).unwrap();
    let token = CString::new(token).unwrap();
    let req = [U];
    unsafe {
        x::fmi3InstantiateCoSimulation(
            name.as_ptr(),
            token.as_ptr(),
            null(),
            0,
            0,
            event_mode,
            0,
            req.as_ptr(),
            n_required,
            null_mut(),
            Some(logger),
            None,
        )
    }
}

fn instantiate() -> Inst {
    let c = instantiate_with("lag3", &table().guid(), 0, 0);
    assert!(!c.is_null());
    Inst(c)
}

fn initialized_at(t0: f64) -> Inst {
    let i = instantiate();
    unsafe {
        assert_eq!(x::fmi3EnterInitializationMode(i.0, 0, 0.0, t0, 0, 0.0), OK);
        assert_eq!(x::fmi3ExitInitializationMode(i.0), OK);
    }
    i
}

fn get(i: &Inst, vr: u32) -> (fmi3Status, f64) {
    let mut v = f64::NAN;
    (unsafe { x::fmi3GetFloat64(i.0, &vr, 1, &mut v, 1) }, v)
}
fn set(i: &Inst, vr: u32, v: f64) -> fmi3Status {
    unsafe { x::fmi3SetFloat64(i.0, &vr, 1, &v, 1) }
}
fn step(i: &Inst, t: f64, h: f64) -> (fmi3Status, f64) {
    let (mut a, mut b, mut c, mut last) = (7u8, 7u8, 7u8, f64::NAN);
    let st = unsafe { x::fmi3DoStep(i.0, t, h, 1, &mut a, &mut b, &mut c, &mut last) };
    assert_eq!((a, b, c), (0, 0, 0), "eventHandlingNeeded, terminateSimulation, earlyReturn are false");
    (st, last)
}

#[test]
fn fmi3_gives_the_bits_of_fmi2() {
    let inputs = |k: usize| vec![(U, ((k as f64) * 0.37).sin())];
    let a = testing::run_version::<Lag>(FmiVersion::V2, &[(TAU, 0.3)], &inputs, 300, &[Y]);
    let b = testing::run_version::<Lag>(FmiVersion::V3, &[(TAU, 0.3)], &inputs, 300, &[Y]);
    assert_eq!(a, b);
    // and the numbers are the model's: y(0.01) = u0 (1 - exp(-0.01 / 0.3)), u0 = 0
    assert_eq!(f64::from_bits(a[0][0]), 0.0);
    let u1 = 0.37f64.sin();
    let y2 = u1 * (1.0 - (-0.01f64 / 0.3).exp());
    assert!((f64::from_bits(a[1][0]) - y2).abs() < 1e-15);
}

#[test]
fn instantiation_checks() {
    let good = table().guid();
    assert!(instantiate_with("x", "{00000000-0000-0000-0000-000000000000}", 0, 0).is_null());
    assert!(logged("instantiationToken {00000000-0000-0000-0000-000000000000} does not match"));
    assert!(instantiate_with("   ", &good, 0, 0).is_null(), "blank instance name");
    assert!(logged("instanceName must be a non-empty string"));
    assert!(instantiate_with("x", &good, 1, 0).is_null(), "eventModeUsed");
    assert!(logged("eventModeUsed = true, but event mode is not provided"));
    assert!(instantiate_with("x", &good, 0, 1).is_null(), "required intermediate variables");
    assert!(logged("requiredIntermediateVariables"));
    unsafe {
        // NULL name and token; a NULL logger is allowed
        assert!(x::fmi3InstantiateCoSimulation(null(), null(), null(), 0, 0, 0, 0, null(), 0, null_mut(), None, None)
            .is_null());
        let name = CString::new("quiet").unwrap();
        let tok = CString::new(good.clone()).unwrap();
        let c = x::fmi3InstantiateCoSimulation(
            name.as_ptr(),
            tok.as_ptr(),
            null(),
            0,
            0,
            0,
            1,
            null(),
            0,
            null_mut(),
            None,
            None,
        );
        assert!(!c.is_null(), "earlyReturnAllowed is accepted (the FMU never returns early); no logger");
        assert_eq!(
            x::fmi3DoStep(c, 0.0, 0.01, 0, null_mut(), null_mut(), null_mut(), null_mut()),
            ERR,
            "NULL outputs are tolerated"
        );
        x::fmi3FreeInstance(c);
        // the other interface types are refused with a message
        assert!(x::fmi3InstantiateModelExchange(name.as_ptr(), tok.as_ptr(), null(), 0, 1, null_mut(), Some(logger))
            .is_null());
        assert!(logged("fmi3InstantiateModelExchange: model exchange is not provided"));
        assert!(x::fmi3InstantiateScheduledExecution(
            name.as_ptr(),
            tok.as_ptr(),
            null(),
            0,
            1,
            null_mut(),
            Some(logger),
            None,
            None,
            None
        )
        .is_null());
        assert!(logged("fmi3InstantiateScheduledExecution: scheduled execution is not provided"));
        x::fmi3FreeInstance(null_mut());
    }
}

#[test]
fn the_state_machine_of_fmi3_cosimulation() {
    // Instantiated: getters allowed (start values), setters of inputs and parameters;
    // no step, exit or terminate.
    let i = instantiate();
    unsafe {
        assert_eq!(get(&i, TAU), (OK, 0.5), "start value readable in Instantiated");
        assert_eq!(get(&i, Y).0, OK, "FMI 3.0 allows getters in Instantiated");
        assert_eq!(step(&i, 0.0, 0.01).0, ERR);
        assert_eq!(x::fmi3ExitInitializationMode(i.0), ERR);
        assert_eq!(x::fmi3Terminate(i.0), ERR);
        assert_eq!(set(&i, TAU, 0.25), OK);
        // Initialization Mode
        assert_eq!(x::fmi3EnterInitializationMode(i.0, 0, 0.0, 1.5, 1, 3.0), OK);
        assert_eq!(x::fmi3EnterInitializationMode(i.0, 0, 0.0, 1.5, 0, 0.0), ERR);
        assert_eq!(step(&i, 1.5, 0.01).0, ERR);
        assert_eq!(x::fmi3Terminate(i.0), ERR, "Terminate only in the Initialized super state");
        assert_eq!(get(&i, table().time_vr()), (OK, 1.5), "time is the start time");
        assert_eq!(x::fmi3ExitInitializationMode(i.0), OK);
        // Step Mode
        assert_eq!(x::fmi3ExitInitializationMode(i.0), ERR);
        assert_eq!(x::fmi3EnterInitializationMode(i.0, 0, 0.0, 0.0, 0, 0.0), ERR);
        assert_eq!(set(&i, TAU, 1.0), ERR, "fixed parameter in Step Mode");
        assert!(logged("can only be set before fmi3ExitInitializationMode"));
        assert_eq!(step(&i, 0.0, 0.01).0, ERR, "the first step starts at startTime");
        let (st, last) = step(&i, 1.5, 0.25);
        assert_eq!((st, last), (OK, 1.75));
        assert_eq!(get(&i, table().time_vr()), (OK, 1.75));
        assert_eq!(x::fmi3Terminate(i.0), OK);
        // Terminated
        assert_eq!(step(&i, 1.75, 0.01).0, ERR);
        assert_eq!(x::fmi3Terminate(i.0), ERR);
        assert_eq!(set(&i, U, 1.0), ERR, "no setters in Terminated");
        assert_eq!(get(&i, Y).0, OK);
        assert!(logged("fmi3DoStep is not allowed in state Terminated"));
        assert_eq!(x::fmi3Reset(i.0), OK);
        assert_eq!(get(&i, TAU), (OK, 0.5), "Reset restores start values");
        assert_eq!(x::fmi3EnterInitializationMode(i.0, 0, 0.0, 0.0, 0, 0.0), OK);
    }
}

#[test]
fn a_model_failure_ends_in_terminated_and_reset_recovers() {
    let i = instantiate();
    unsafe {
        assert_eq!(set(&i, TAU, -1.0), OK);
        assert_eq!(x::fmi3EnterInitializationMode(i.0, 0, 0.0, 0.0, 0, 0.0), OK);
        assert_eq!(x::fmi3ExitInitializationMode(i.0), ERR);
        assert!(logged("initialization failed: tau = -1 must be positive"));
        // the calls of Terminated: getters, FMU state, Reset; nothing else
        assert_eq!(get(&i, TAU), (OK, -1.0));
        assert_eq!(step(&i, 0.0, 0.01).0, ERR);
        assert_eq!(x::fmi3Terminate(i.0), ERR);
        assert_eq!(set(&i, U, 0.0), ERR);
        let mut s: fmi3FMUState = null_mut();
        assert_eq!(x::fmi3GetFMUState(i.0, &mut s), OK);
        assert_eq!(x::fmi3FreeFMUState(i.0, &mut s), OK);
        // SetFMUState leads out: the state of a good instance in Step Mode
        let good = initialized_at(0.0);
        let mut g: fmi3FMUState = null_mut();
        assert_eq!(x::fmi3GetFMUState(good.0, &mut g), OK);
        let mut size = 0;
        assert_eq!(x::fmi3SerializedFMUStateSize(good.0, g, &mut size), OK);
        let mut bytes = vec![0u8; size];
        assert_eq!(x::fmi3SerializeFMUState(good.0, g, bytes.as_mut_ptr(), size), OK);
        let mut r: fmi3FMUState = null_mut();
        assert_eq!(x::fmi3DeserializeFMUState(i.0, bytes.as_ptr(), size, &mut r), OK);
        assert_eq!(x::fmi3SetFMUState(i.0, r), OK);
        assert_eq!(step(&i, 0.0, 0.01).0, OK, "back in Step Mode");
        x::fmi3FreeFMUState(i.0, &mut r);
        x::fmi3FreeFMUState(good.0, &mut g);
        assert_eq!(set(&i, TAU, -1.0), ERR, "fixed parameter in Step Mode");
        assert_eq!(x::fmi3Reset(i.0), OK);
        assert_eq!(set(&i, TAU, -1.0), OK);
        assert_eq!(x::fmi3EnterInitializationMode(i.0, 0, 0.0, 0.0, 0, 0.0), OK);
        assert_eq!(x::fmi3ExitInitializationMode(i.0), ERR);
        assert_eq!(x::fmi3Reset(i.0), OK);
        assert_eq!(x::fmi3EnterInitializationMode(i.0, 0, 0.0, 0.0, 0, 0.0), OK);
        assert_eq!(x::fmi3ExitInitializationMode(i.0), OK, "start values restored by Reset");
    }
}

#[test]
fn the_shared_argument_checks() {
    let i = initialized_at(0.0);
    let t = table().time_vr();
    unsafe {
        assert_eq!(set(&i, U, 0.25), OK);
        assert_eq!(get(&i, U), (OK, 0.25), "a get after a set without a step is not refused");
        assert_eq!(set(&i, U, f64::NAN), ERR);
        assert_eq!(set(&i, 99, 1.0), ERR, "unknown vr");
        assert_eq!(set(&i, Y, 1.0), ERR, "output");
        assert_eq!(set(&i, t, 1.0), ERR, "time");
        assert!(logged("`time` is the independent variable: it cannot be set"));
        // a batch with one bad value writes none
        let (vrs, vals) = ([U, Y], [0.75, 1.0]);
        assert_eq!(x::fmi3SetFloat64(i.0, vrs.as_ptr(), 2, vals.as_ptr(), 2), ERR);
        // scalars only: nValues must equal nValueReferences
        let mut out = [0.0; 2];
        assert_eq!(x::fmi3GetFloat64(i.0, &U, 1, out.as_mut_ptr(), 2), ERR);
        assert!(logged("every variable of this FMU is a scalar (no arrays)"));
        assert_eq!(x::fmi3SetFloat64(i.0, &U, 1, out.as_ptr(), 0), ERR);
        // NULL arrays, empty calls, NULL instance
        assert_eq!(x::fmi3GetFloat64(i.0, null(), 1, null_mut(), 1), ERR);
        assert_eq!(x::fmi3GetFloat64(i.0, null(), 0, null_mut(), 0), OK);
        assert_eq!(x::fmi3GetFloat64(null_mut(), &U, 1, out.as_mut_ptr(), 1), ERR);
        // types: Float64 / Int32 / Boolean hold variables, the other types none
        let mut n = 0i32;
        assert_eq!(x::fmi3GetInt32(i.0, &N, 1, &mut n, 1), OK);
        assert_eq!(n, 3);
        assert_eq!(x::fmi3GetInt32(i.0, &U, 1, &mut n, 1), ERR);
        assert!(logged("value reference 0 is `u`, a Float64 variable, not Int32"));
        let mut f = 0f32;
        assert_eq!(x::fmi3GetFloat32(i.0, &U, 1, &mut f, 1), ERR);
        let mut i64v = 0i64;
        assert_eq!(x::fmi3GetInt64(i.0, &N, 1, &mut i64v, 1), ERR);
        let mut s: fmi3String = null();
        assert_eq!(x::fmi3GetString(i.0, &U, 1, &mut s, 1), ERR);
        let mut b: fmi3Binary = null();
        let mut size = 0usize;
        assert_eq!(x::fmi3GetBinary(i.0, &U, 1, &mut size, &mut b, 1), ERR);
        assert_eq!(x::fmi3SetUInt8(i.0, &N, 1, &1u8, 1), ERR);
        // Booleans: any non-zero byte is true
        let mut flag = 9u8;
        assert_eq!(x::fmi3GetBoolean(i.0, &FLAG, 1, &mut flag, 1), OK);
        assert_eq!(flag, 0);
        assert_eq!(x::fmi3SetBoolean(i.0, &FLAG, 1, &1u8, 1), ERR, "output");
        // steps
        assert_eq!(step(&i, 0.5, 0.01), (ERR, 0.0), "wrong communication point; lastSuccessfulTime stays");
        assert_eq!(step(&i, 0.0, -0.01).0, ERR);
        assert_eq!(step(&i, 0.0, f64::NAN).0, ERR);
        // still usable, u = 0.25
        assert_eq!(step(&i, 0.0, 0.1), (OK, 0.1));
        let (_, y) = get(&i, Y);
        assert!((y - 0.25 * (1.0 - (-0.2f64).exp())).abs() < 1e-15, "y = {y}");
        // start and stop time
        let j = instantiate();
        assert_eq!(x::fmi3EnterInitializationMode(j.0, 0, 0.0, f64::NAN, 0, 0.0), ERR);
        assert_eq!(x::fmi3EnterInitializationMode(j.0, 0, 0.0, 1.0, 1, 0.5), ERR);
        assert!(logged("stopTime 0.5 is before startTime 1"));
        assert_eq!(x::fmi3EnterInitializationMode(j.0, 0, 0.0, 1.0, 1, 2.0), OK);
    }
}

#[test]
fn functions_that_do_not_apply_are_errors_in_every_state() {
    let states: Vec<(&str, Inst)> = vec![
        ("Instantiated", instantiate()),
        ("Initialization Mode", {
            let i = instantiate();
            unsafe { x::fmi3EnterInitializationMode(i.0, 0, 0.0, 0.0, 0, 0.0) };
            i
        }),
        ("Step Mode", initialized_at(0.0)),
        ("Terminated", {
            let i = initialized_at(0.0);
            unsafe { x::fmi3Terminate(i.0) };
            i
        }),
    ];
    let mut f = [0.0f64; 4];
    let mut u = [0u64; 4];
    let mut q = [0i32; 4];
    let mut b = [0u8; 4];
    let (mut n, mut n2) = (0usize, 0usize);
    let mut dep = 0u32;
    let bp = b.as_mut_ptr();
    let vr = [U];
    for (name, i) in &states {
        let c = i.0;
        let calls: Vec<(&str, fmi3Status)> = unsafe {
            vec![
                ("fmi3EnterEventMode", x::fmi3EnterEventMode(c)),
                ("fmi3EnterStepMode", x::fmi3EnterStepMode(c)),
                (
                    "fmi3UpdateDiscreteStates",
                    x::fmi3UpdateDiscreteStates(c, bp, bp.add(1), bp.add(2), bp.add(3), bp, f.as_mut_ptr()),
                ),
                ("fmi3EvaluateDiscreteStates", x::fmi3EvaluateDiscreteStates(c)),
                ("fmi3EnterConfigurationMode", x::fmi3EnterConfigurationMode(c)),
                ("fmi3ExitConfigurationMode", x::fmi3ExitConfigurationMode(c)),
                ("fmi3GetClock", x::fmi3GetClock(c, vr.as_ptr(), 1, bp)),
                ("fmi3SetClock", x::fmi3SetClock(c, vr.as_ptr(), 1, bp)),
                (
                    "fmi3GetIntervalDecimal",
                    x::fmi3GetIntervalDecimal(c, vr.as_ptr(), 1, f.as_mut_ptr(), q.as_mut_ptr()),
                ),
                (
                    "fmi3GetIntervalFraction",
                    x::fmi3GetIntervalFraction(c, vr.as_ptr(), 1, u.as_mut_ptr(), u.as_mut_ptr(), q.as_mut_ptr()),
                ),
                ("fmi3GetShiftDecimal", x::fmi3GetShiftDecimal(c, vr.as_ptr(), 1, f.as_mut_ptr())),
                ("fmi3GetShiftFraction", x::fmi3GetShiftFraction(c, vr.as_ptr(), 1, u.as_mut_ptr(), u.as_mut_ptr())),
                ("fmi3SetIntervalDecimal", x::fmi3SetIntervalDecimal(c, vr.as_ptr(), 1, f.as_ptr())),
                ("fmi3SetIntervalFraction", x::fmi3SetIntervalFraction(c, vr.as_ptr(), 1, u.as_ptr(), u.as_ptr())),
                ("fmi3SetShiftDecimal", x::fmi3SetShiftDecimal(c, vr.as_ptr(), 1, f.as_ptr())),
                ("fmi3SetShiftFraction", x::fmi3SetShiftFraction(c, vr.as_ptr(), 1, u.as_ptr(), u.as_ptr())),
                (
                    "fmi3GetDirectionalDerivative",
                    x::fmi3GetDirectionalDerivative(
                        c,
                        vr.as_ptr(),
                        1,
                        vr.as_ptr(),
                        1,
                        f.as_ptr(),
                        1,
                        f.as_mut_ptr(),
                        1,
                    ),
                ),
                (
                    "fmi3GetAdjointDerivative",
                    x::fmi3GetAdjointDerivative(c, vr.as_ptr(), 1, vr.as_ptr(), 1, f.as_ptr(), 1, f.as_mut_ptr(), 1),
                ),
                ("fmi3GetNumberOfVariableDependencies", x::fmi3GetNumberOfVariableDependencies(c, Y, &mut n)),
                (
                    "fmi3GetVariableDependencies",
                    x::fmi3GetVariableDependencies(c, Y, &mut n, &mut dep, &mut n2, q.as_mut_ptr(), 1),
                ),
                ("fmi3EnterContinuousTimeMode", x::fmi3EnterContinuousTimeMode(c)),
                ("fmi3CompletedIntegratorStep", x::fmi3CompletedIntegratorStep(c, 1, bp, bp.add(1))),
                ("fmi3SetTime", x::fmi3SetTime(c, 0.0)),
                ("fmi3SetContinuousStates", x::fmi3SetContinuousStates(c, f.as_ptr(), 1)),
                ("fmi3GetContinuousStateDerivatives", x::fmi3GetContinuousStateDerivatives(c, f.as_mut_ptr(), 1)),
                ("fmi3GetEventIndicators", x::fmi3GetEventIndicators(c, f.as_mut_ptr(), 1)),
                ("fmi3GetContinuousStates", x::fmi3GetContinuousStates(c, f.as_mut_ptr(), 1)),
                ("fmi3GetNominalsOfContinuousStates", x::fmi3GetNominalsOfContinuousStates(c, f.as_mut_ptr(), 1)),
                ("fmi3GetNumberOfEventIndicators", x::fmi3GetNumberOfEventIndicators(c, &mut n)),
                ("fmi3GetNumberOfContinuousStates", x::fmi3GetNumberOfContinuousStates(c, &mut n)),
                ("fmi3ActivateModelPartition", x::fmi3ActivateModelPartition(c, 0, 0.0)),
                (
                    "fmi3GetOutputDerivatives(1 value)",
                    x::fmi3GetOutputDerivatives(c, vr.as_ptr(), 1, &1, f.as_mut_ptr(), 1),
                ),
            ]
        };
        for (func, st) in calls {
            assert_eq!(st, ERR, "{func} in {name}");
            let prefix = format!("{}: ", func.split('(').next().unwrap());
            let log = LOG.lock().unwrap();
            assert!(
                log.iter().any(|(s, _, m)| *s == 3
                    && m.starts_with(&prefix)
                    && (m.contains(" not provided (") || m.contains(" is not allowed in state "))),
                "{func} in {name} logs why"
            );
        }
        // NULL instances too
        assert_eq!(unsafe { x::fmi3EnterEventMode(null_mut()) }, ERR);
    }
    // the calls change nothing: the Step Mode instance still steps
    assert_eq!(step(&states[2].1, 0.0, 0.01).0, OK);
    assert!(logged("fmi3EnterEventMode: event mode is not provided (hasEventMode=\"false\""));
    assert!(logged("fmi3SetTime: model exchange is not provided"));
}

#[test]
fn output_derivatives_only_the_empty_call() {
    let i = initialized_at(0.0);
    unsafe {
        assert_eq!(x::fmi3GetOutputDerivatives(i.0, null(), 0, null(), null_mut(), 0), OK, "Step Mode");
        let j = instantiate();
        assert_eq!(x::fmi3GetOutputDerivatives(j.0, null(), 0, null(), null_mut(), 0), ERR, "not in Instantiated");
    }
}

#[test]
fn instances_of_one_version_are_refused_by_the_other() {
    let i = initialized_at(0.0);
    let mut v = 0.0;
    assert_eq!(unsafe { fmi2::get_real::<Lag>(i.0, &Y, 1, &mut v) }, fmi2::types::fmi2Status::Error);
    assert!(logged("the instance was created through FMI 3.0, not FMI 2.0"));
    assert_eq!(get(&i, Y).0, OK, "and it is still usable");
}

#[test]
fn logging_through_the_fmi3_callback() {
    let i = initialized_at(0.0);
    let calls = CString::new("logCalls").unwrap();
    let bad = CString::new("noSuchCategory").unwrap();
    unsafe {
        assert_eq!(x::fmi3SetDebugLogging(i.0, 1, 1, &bad.as_ptr()), ERR);
        assert!(logged("unknown log category `noSuchCategory`"));
        // `#` is FMI 3.0's escape character in messages (`#vr#` names a variable)
        let hash = CString::new("no#such").unwrap();
        assert_eq!(x::fmi3SetDebugLogging(i.0, 1, 1, &hash.as_ptr()), ERR);
        assert!(logged("unknown log category `no##such`"));
        assert_eq!(x::fmi3SetDebugLogging(i.0, 1, 1, &calls.as_ptr()), OK);
        let before = LOG.lock().unwrap().iter().filter(|(_, c, _)| c == "logCalls").count();
        step(&i, 0.0, 0.01);
        let log = LOG.lock().unwrap();
        let after: Vec<_> = log.iter().filter(|(_, c, _)| c == "logCalls").collect();
        assert!(after.len() > before, "logCalls delivered once enabled");
        assert!(after.iter().any(|(s, _, m)| *s == 0 && m == "fmi3DoStep: OK"), "{after:?}");
        drop(log);
        // all categories off (nCategories = 0): errors are still reported, calls not
        assert_eq!(x::fmi3SetDebugLogging(i.0, 0, 0, null()), OK);
        let n = LOG.lock().unwrap().len();
        step(&i, 0.01, 0.01);
        assert_eq!(LOG.lock().unwrap().len(), n);
        assert_eq!(x::fmi3Terminate(i.0), OK);
        assert_eq!(x::fmi3Terminate(i.0), ERR);
        let log = LOG.lock().unwrap();
        assert!(log.iter().any(|(s, c, m)| *s == 3 && c == "logStatusError" && m.starts_with("fmi3Terminate: ")));
    }
}

#[test]
fn fmu_state_round_trips_and_fmi2_bytes_are_accepted() {
    let i = initialized_at(0.0);
    set(&i, U, 1.0);
    let mut t = 0.0;
    for _ in 0..10 {
        step(&i, t, 0.01);
        t += 0.01;
    }
    let run = |i: &Inst, t0: f64| {
        let mut t = t0;
        (0..20)
            .map(|_| {
                assert_eq!(step(i, t, 0.01).0, OK);
                t += 0.01;
                get(i, Y).1.to_bits()
            })
            .collect::<Vec<_>>()
    };
    unsafe {
        let mut s: fmi3FMUState = null_mut();
        assert_eq!(x::fmi3GetFMUState(i.0, &mut s), OK);
        let mut size = 0usize;
        assert_eq!(x::fmi3SerializedFMUStateSize(i.0, s, &mut size), OK);
        let mut bytes = vec![0u8; size];
        assert_eq!(x::fmi3SerializeFMUState(i.0, s, bytes.as_mut_ptr(), size + 1), ERR);
        assert!(logged("(fmi3SerializedFMUStateSize)"));
        assert_eq!(x::fmi3SerializeFMUState(i.0, s, bytes.as_mut_ptr(), size), OK);
        let a = run(&i, t);
        assert_eq!(x::fmi3SetFMUState(i.0, s), OK);
        assert_eq!(run(&i, t), a, "get/set state");
        let j = instantiate();
        let mut s2: fmi3FMUState = null_mut();
        assert_eq!(x::fmi3DeserializeFMUState(j.0, bytes.as_ptr(), size, &mut s2), OK);
        assert_eq!(x::fmi3SetFMUState(j.0, s2), OK);
        assert_eq!(run(&j, t), a, "serialize/deserialize into another instance");
        let mut bad = bytes.clone();
        bad[40] ^= 1;
        let mut s3: fmi3FMUState = null_mut();
        assert_eq!(x::fmi3DeserializeFMUState(j.0, bad.as_ptr(), size, &mut s3), ERR);
        assert!(s3.is_null());
        assert_eq!(x::fmi3FreeFMUState(i.0, &mut s), OK);
        assert!(s.is_null());
        assert_eq!(x::fmi3FreeFMUState(j.0, &mut s2), OK);
        assert_eq!(x::fmi3SetFMUState(j.0, null_mut()), ERR);

        // the same state serialized through FMI 2.0 restores an FMI 3.0 instance
        let name = CString::new("lag2").unwrap();
        let guid = CString::new(table().guid()).unwrap();
        let cb = fmi2::types::fmi2CallbackFunctions {
            logger: None,
            allocate_memory: None,
            free_memory: None,
            step_finished: None,
            component_environment: null_mut(),
        };
        let c2 = fmi2::instantiate::<Lag>(name.as_ptr(), 1, guid.as_ptr(), null(), &cb, 0, 0);
        fmi2::setup_experiment::<Lag>(c2, 0, 0.0, 0.0, 0, 0.0);
        fmi2::enter_initialization_mode::<Lag>(c2);
        fmi2::exit_initialization_mode::<Lag>(c2);
        fmi2::set_real::<Lag>(c2, &U, 1, &1.0);
        let mut t2 = 0.0;
        for _ in 0..10 {
            fmi2::do_step::<Lag>(c2, t2, 0.01, 1);
            t2 += 0.01;
        }
        let mut s4: *mut c_void = null_mut();
        fmi2::get_fmu_state::<Lag>(c2, &mut s4);
        let mut n2 = 0usize;
        fmi2::serialized_fmu_state_size::<Lag>(c2, s4, &mut n2);
        let mut b2 = vec![0 as c_char; n2];
        fmi2::serialize_fmu_state::<Lag>(c2, s4, b2.as_mut_ptr(), n2);
        fmi2::free_fmu_state::<Lag>(c2, &mut s4);
        fmi2::free_instance::<Lag>(c2);
        let b2: Vec<u8> = b2.iter().map(|&c| c as u8).collect();
        assert_eq!(b2, bytes, "FMI 2.0 and 3.0 serialize the same state to the same bytes");
        let k = instantiate();
        let mut s5: fmi3FMUState = null_mut();
        assert_eq!(x::fmi3DeserializeFMUState(k.0, b2.as_ptr(), n2, &mut s5), OK);
        assert_eq!(x::fmi3SetFMUState(k.0, s5), OK);
        assert_eq!(run(&k, t), a);
        x::fmi3FreeFMUState(k.0, &mut s5);
    }
}

#[test]
fn a_panic_becomes_fatal_not_a_crash() {
    let i = instantiate();
    set(&i, PANIC_AT, 0.0);
    unsafe {
        x::fmi3EnterInitializationMode(i.0, 0, 0.0, 0.0, 0, 0.0);
        x::fmi3ExitInitializationMode(i.0);
    }
    assert_eq!(step(&i, 0.0, 0.01).0, fmi3Status::Fatal);
    assert!(logged("internal error (panic): deliberate test panic"));
    assert_eq!(step(&i, 0.0, 0.01).0, ERR, "no call succeeds after fatal");
    assert_eq!(unsafe { x::fmi3Reset(i.0) }, ERR);
}

#[test]
fn model_description_3_0_is_the_table_of_2_0() {
    let info = table();
    let xml3 = info.model_description_xml_fmi3();
    let xml2 = info.model_description_xml();
    let root = &elements(&xml3, "fmiModelDescription")[0];
    assert_eq!(root["fmiVersion"], "3.0");
    assert_eq!(root["instantiationToken"], info.guid());
    assert!(!root.contains_key("guid") && !root.contains_key("numberOfEventIndicators"));
    let cs = &elements(&xml3, "CoSimulation")[0];
    let want: BTreeMap<String, String> = [
        ("modelIdentifier", "Lag"),
        ("canHandleVariableCommunicationStepSize", "true"),
        ("canGetAndSetFMUState", "true"),
        ("canSerializeFMUState", "true"),
        ("canBeInstantiatedOnlyOncePerProcess", "false"),
        ("needsExecutionTool", "false"),
        ("providesDirectionalDerivatives", "false"),
        ("providesAdjointDerivatives", "false"),
        ("providesPerElementDependencies", "false"),
        ("maxOutputDerivativeOrder", "0"),
        ("providesIntermediateUpdate", "false"),
        ("mightReturnEarlyFromDoStep", "false"),
        ("canReturnEarlyAfterIntermediateUpdate", "false"),
        ("hasEventMode", "false"),
        ("providesEvaluateDiscreteStates", "false"),
    ]
    .into_iter()
    .map(|(k, v)| (k.to_string(), v.to_string()))
    .collect();
    assert_eq!(cs, &want, "the capability flags the README declares");
    assert!(elements(&xml3, "ModelExchange").is_empty() && elements(&xml3, "ScheduledExecution").is_empty());
    // variables: exactly one independent (time), the others as in FMI 2.0
    let mut vars3 = Vec::new();
    for ty in ["Float64", "Int32", "Boolean"] {
        for e in elements(&xml3, ty) {
            vars3.push((e["valueReference"].parse::<u32>().unwrap(), ty, e));
        }
    }
    let vrs: BTreeSet<u32> = vars3.iter().map(|v| v.0).collect();
    assert_eq!(vrs.len(), vars3.len(), "unique value references");
    let independent: Vec<_> = vars3.iter().filter(|v| v.2["causality"] == "independent").collect();
    assert_eq!(independent.len(), 1);
    assert_eq!(
        (independent[0].0, independent[0].1, independent[0].2["name"].as_str()),
        (info.time_vr(), "Float64", "time")
    );
    assert!(!independent[0].2.contains_key("start") && !independent[0].2.contains_key("initial"));
    let vars2 = elements(&xml2, "ScalarVariable");
    assert_eq!(vars2.len() + 1, vars3.len());
    for v2 in &vars2 {
        let vr: u32 = v2["valueReference"].parse().unwrap();
        let v3 = &vars3.iter().find(|v| v.0 == vr).expect("same value reference").2;
        for k in ["name", "causality", "variability", "initial", "description"] {
            assert_eq!(v2.get(k), v3.get(k), "{k} of vr {vr}");
        }
    }
    // units, display units and ranges on the variables
    let tau = &vars3.iter().find(|v| v.2["name"] == "tau").unwrap().2;
    assert_eq!(
        (tau["unit"].as_str(), tau["min"].as_str(), tau["max"].as_str(), tau["start"].as_str()),
        ("s", "-10.0", "10.0", "0.5")
    );
    assert_eq!(vars3.iter().find(|v| v.2["name"] == "n").unwrap().1, "Int32");
    assert_eq!(vars3.iter().find(|v| v.2["name"] == "flag").unwrap().1, "Boolean");
    assert_eq!(elements(&xml3, "Unit").iter().map(|u| u["name"].clone()).collect::<Vec<_>>(), ["s"]);
    // ModelStructure: every output once as Output and as InitialUnknown, by value reference
    let outputs: Vec<String> = (0..info.variables.len())
        .filter(|&i| info.variables[i].causality == Causality::Output)
        .map(|i| i.to_string())
        .collect();
    assert_eq!(outputs, ["1", "3"]);
    for section in ["Output", "InitialUnknown"] {
        let got: Vec<String> = elements(&xml3, section).iter().map(|e| e["valueReference"].clone()).collect();
        assert_eq!(got, outputs, "{section}");
    }
    assert_eq!(elements(&xml3, "Category").len(), 4);
    assert_eq!(elements(&xml3, "DefaultExperiment")[0]["stepSize"], "0.01");
}

#[test]
fn the_fmi3_function_list_has_every_function_once() {
    let unique: BTreeSet<&str> = FMI3_FUNCTIONS.iter().copied().collect();
    assert_eq!(unique.len(), 75);
    assert!(unique.iter().all(|f| f.starts_with("fmi3")));
    assert_eq!(unsafe { CStr::from_ptr(x::fmi3GetVersion()) }.to_str().unwrap(), "3.0");
}
