//! Helpers for the FMU crates' own tests: drive a [`Model`] through the same generic C-ABI
//! functions its exported symbols call, in either FMI version.

use crate::fmi2 as ffi;
use crate::fmi2::types::*;
use crate::fmi3;
use crate::fmi3::types::fmi3Status;
use crate::instance::{FmiVersion, Model};
use std::ffi::CString;
use std::ptr::{null, null_mut};

/// Runs one instance through the FMI 2.0 functions: sets the `start` Real values in
/// initialization mode, then `n` steps of 0.01 s, setting `inputs(k)` before step `k`,
/// and returns the bits of the `outputs` after every step. Panics if any call fails
/// (these are tests).
pub fn run<M: Model>(
    start: &[(u32, f64)],
    inputs: &dyn Fn(usize) -> Vec<(u32, f64)>,
    n: usize,
    outputs: &[u32],
) -> Vec<Vec<u64>> {
    let name = CString::new("test").unwrap();
    let guid = CString::new(M::info().guid()).unwrap();
    let cb = fmi2CallbackFunctions {
        logger: None,
        allocate_memory: None,
        free_memory: None,
        step_finished: None,
        component_environment: std::ptr::null_mut(),
    };
    let mut rows = Vec::with_capacity(n);
    unsafe {
        let c = ffi::instantiate::<M>(name.as_ptr(), FMI2_COSIMULATION, guid.as_ptr(), null(), &cb, 0, 0);
        assert!(!c.is_null(), "instantiate");
        assert_eq!(ffi::setup_experiment::<M>(c, 0, 0.0, 0.0, 0, 0.0), fmi2Status::OK);
        assert_eq!(ffi::enter_initialization_mode::<M>(c), fmi2Status::OK);
        for &(vr, x) in start {
            assert_eq!(ffi::set_real::<M>(c, &vr, 1, &x), fmi2Status::OK, "start value vr {vr}");
        }
        assert_eq!(ffi::exit_initialization_mode::<M>(c), fmi2Status::OK);
        let mut t = 0.0;
        let mut out = vec![0.0; outputs.len()];
        for k in 0..n {
            for (vr, x) in inputs(k) {
                assert_eq!(ffi::set_real::<M>(c, &vr, 1, &x), fmi2Status::OK, "input vr {vr}");
            }
            assert_eq!(ffi::do_step::<M>(c, t, 0.01, 1), fmi2Status::OK, "step {k}");
            t += 0.01;
            assert_eq!(ffi::get_real::<M>(c, outputs.as_ptr(), outputs.len(), out.as_mut_ptr()), fmi2Status::OK);
            rows.push(out.iter().map(|x| x.to_bits()).collect());
        }
        assert_eq!(ffi::terminate::<M>(c), fmi2Status::OK);
        ffi::free_instance::<M>(c);
    }
    rows
}

/// [`run`] through the FMI 3.0 functions (`fmi3InstantiateCoSimulation`, ...,
/// `fmi3DoStep`).
pub fn run_fmi3<M: Model>(
    start: &[(u32, f64)],
    inputs: &dyn Fn(usize) -> Vec<(u32, f64)>,
    n: usize,
    outputs: &[u32],
) -> Vec<Vec<u64>> {
    let name = CString::new("test").unwrap();
    let token = CString::new(M::info().guid()).unwrap();
    let mut rows = Vec::with_capacity(n);
    unsafe {
        let c = fmi3::instantiate::<M>(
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
        assert!(!c.is_null(), "instantiate");
        assert_eq!(fmi3::enter_initialization_mode::<M>(c, 0, 0.0, 0.0, 0, 0.0), fmi3Status::OK);
        for &(vr, x) in start {
            assert_eq!(fmi3::set_float64::<M>(c, &vr, 1, &x, 1), fmi3Status::OK, "start value vr {vr}");
        }
        assert_eq!(fmi3::exit_initialization_mode::<M>(c), fmi3Status::OK);
        let mut t = 0.0;
        let mut out = vec![0.0; outputs.len()];
        let (mut event, mut terminate, mut early, mut last) = (1u8, 1u8, 1u8, f64::NAN);
        for k in 0..n {
            for (vr, x) in inputs(k) {
                assert_eq!(fmi3::set_float64::<M>(c, &vr, 1, &x, 1), fmi3Status::OK, "input vr {vr}");
            }
            let st = fmi3::do_step::<M>(c, t, 0.01, 1, &mut event, &mut terminate, &mut early, &mut last);
            assert_eq!(st, fmi3Status::OK, "step {k}");
            assert_eq!((event, terminate, early), (0, 0, 0), "step {k}: no event, termination or early return");
            t += 0.01;
            assert_eq!(last, t, "lastSuccessfulTime after step {k}");
            assert_eq!(
                fmi3::get_float64::<M>(c, outputs.as_ptr(), outputs.len(), out.as_mut_ptr(), outputs.len()),
                fmi3Status::OK
            );
            rows.push(out.iter().map(|x| x.to_bits()).collect());
        }
        assert_eq!(fmi3::terminate::<M>(c), fmi3Status::OK);
        fmi3::free_instance::<M>(c);
    }
    rows
}

/// [`run`] or [`run_fmi3`].
pub fn run_version<M: Model>(
    version: FmiVersion,
    start: &[(u32, f64)],
    inputs: &dyn Fn(usize) -> Vec<(u32, f64)>,
    n: usize,
    outputs: &[u32],
) -> Vec<Vec<u64>> {
    match version {
        FmiVersion::V2 => run::<M>(start, inputs, n, outputs),
        FmiVersion::V3 => run_fmi3::<M>(start, inputs, n, outputs),
    }
}

/// The x86-64 MXCSR register (SSE rounding mode, FTZ/DAZ flags), or 0 elsewhere.
pub fn fp_control_word() -> u32 {
    #[cfg(target_arch = "x86_64")]
    {
        let mut x: u32 = 0;
        // SAFETY: stmxcsr only stores the register to memory.
        unsafe { std::arch::asm!("stmxcsr [{}]", in(reg) &mut x, options(nostack)) };
        x & !0x3f // ignore the sticky exception flags
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        0
    }
}

/// Checks the properties every FMU of the layer must have: running does not change the
/// host's floating-point control word; two instances on two threads, one through FMI 2.0
/// and one through FMI 3.0, give exactly the results of one FMI 2.0 instance run alone.
pub fn check_isolation<M: Model>(
    start: &[(u32, f64)],
    inputs: &(dyn Fn(usize) -> Vec<(u32, f64)> + Sync),
    n: usize,
    outputs: &[u32],
) {
    let before = fp_control_word();
    let alone = run::<M>(start, inputs, n, outputs);
    assert_eq!(fp_control_word(), before, "the FMU changed the floating-point control word");
    let (a, b) = std::thread::scope(|s| {
        let a = s.spawn(|| run::<M>(start, inputs, n, outputs));
        let b = s.spawn(|| run_fmi3::<M>(start, inputs, n, outputs));
        (a.join().unwrap(), b.join().unwrap())
    });
    assert_eq!(fp_control_word(), before, "the FMU changed the floating-point control word");
    assert_eq!(a, alone, "thread 1 (FMI 2.0) differs from a lone run");
    assert_eq!(b, alone, "thread 2 (FMI 3.0) differs from a lone FMI 2.0 run");
}
