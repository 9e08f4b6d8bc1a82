//! Helpers for the FMU crates' own tests: drive a [`Model`] through the same generic C-ABI
//! functions its exported symbols call.

use crate::ffi;
use crate::instance::Model;
use crate::types::*;
use std::ffi::CString;
use std::ptr::null;

/// Runs one instance: sets the `start` Real values in initialization mode, then `n` steps
/// of 0.01 s, setting `inputs(k)` before step `k`, and returns the bits of the `outputs`
/// after every step. Panics if any call fails (these are tests).
pub fn run<M: Model>(start: &[(u32, f64)], inputs: &dyn Fn(usize) -> Vec<(u32, f64)>, n: usize, outputs: &[u32]) -> Vec<Vec<u64>> {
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
/// host's floating-point control word, and two instances on two threads give exactly
/// the results of one instance run alone.
pub fn check_isolation<M: Model>(start: &[(u32, f64)], inputs: &(dyn Fn(usize) -> Vec<(u32, f64)> + Sync), n: usize, outputs: &[u32]) {
    let before = fp_control_word();
    let alone = run::<M>(start, inputs, n, outputs);
    assert_eq!(fp_control_word(), before, "the FMU changed the floating-point control word");
    let (a, b) = std::thread::scope(|s| {
        let a = s.spawn(|| run::<M>(start, inputs, n, outputs));
        let b = s.spawn(|| run::<M>(start, inputs, n, outputs));
        (a.join().unwrap(), b.join().unwrap())
    });
    assert_eq!(a, alone, "thread 1 differs from a lone run");
    assert_eq!(b, alone, "thread 2 differs from a lone run");
}
