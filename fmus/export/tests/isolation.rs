//! The isolation helpers the FMU crates test themselves with (`testing::fp_control_word`,
//! `testing::check_isolation`): they read what they claim, pass a well-behaved model and
//! catch one that changes the host's floating-point control word.
#![cfg(target_arch = "x86_64")]

use fmi_export_layer::testing::{check_isolation, fp_control_word};
use fmi_export_layer::{Logger, Model, ModelInfo, Values};

mod common;
use common::*;

/// MXCSR with every exception masked and round-to-nearest: what every thread starts with.
const DEFAULT_MXCSR: u32 = 0x1f80;
/// MXCSR's flush-to-zero bit.
const FTZ: u32 = 0x8000;

fn load_mxcsr(x: u32) {
    // SAFETY: ldmxcsr loads the register from memory; the values used here are valid.
    unsafe { std::arch::asm!("ldmxcsr [{}]", in(reg) &x, options(nostack)) };
}

#[test]
fn the_control_word_is_read_without_its_sticky_flags() {
    std::thread::spawn(|| {
        assert_eq!(fp_control_word(), DEFAULT_MXCSR);
        // 1 / 0 raises the (sticky) divide-by-zero flag, which is not part of the mode.
        let x = std::hint::black_box(1.0f64) / std::hint::black_box(0.0f64);
        assert!(x.is_infinite());
        assert_eq!(fp_control_word(), DEFAULT_MXCSR);
        load_mxcsr(DEFAULT_MXCSR | FTZ);
        assert_eq!(fp_control_word(), DEFAULT_MXCSR | FTZ);
        load_mxcsr(DEFAULT_MXCSR);
        assert_eq!(fp_control_word(), DEFAULT_MXCSR);
    })
    .join()
    .unwrap();
}

#[test]
fn a_well_behaved_model_passes_the_isolation_check() {
    let inputs = |k: usize| vec![(U, (k as f64 * 0.1).sin())];
    check_isolation::<Lag>(&[(TAU, 0.2)], &inputs, 200, &[Y]);
}

/// The toy model, except that its steps switch flush-to-zero on.
#[derive(Clone)]
struct Ftz(Lag);

impl Model for Ftz {
    fn info() -> &'static ModelInfo {
        table()
    }
    fn initialize(v: &mut Values, log: &Logger) -> Result<Self, String> {
        Lag::initialize(v, log).map(Ftz)
    }
    fn do_step(&mut self, v: &mut Values, t: f64, h: f64, log: &Logger) -> Result<(), String> {
        load_mxcsr(fp_control_word() | FTZ);
        self.0.do_step(v, t, h, log)
    }
    fn serialize(&self, out: &mut Vec<u8>) {
        self.0.serialize(out)
    }
    fn deserialize(v: &Values, b: &[u8]) -> Result<Self, String> {
        Lag::deserialize(v, b).map(Ftz)
    }
}

#[test]
fn a_model_that_changes_the_control_word_fails_the_isolation_check() {
    let r = std::thread::spawn(|| {
        let inputs = |_: usize| vec![(U, 1.0)];
        check_isolation::<Ftz>(&[], &inputs, 3, &[Y]);
    })
    .join();
    let msg = r.expect_err("the check must fail");
    let msg = msg.downcast_ref::<String>().cloned().unwrap_or_default();
    assert!(msg.contains("the FMU changed the floating-point control word"), "{msg}");
}
