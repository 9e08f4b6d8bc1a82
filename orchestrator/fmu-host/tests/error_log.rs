//! An FMU's failure quotes the FMU's last log line, or says why there is none: before
//! `logcap::init` the `fmi` crate's messages go to no logger, and the error says the log was
//! not captured instead of claiming that the FMU logged nothing. One test: `init` is
//! process-wide.

use fmu_host::{logcap, Fmu};
use reach_testkit::*;

/// A DoStep at the wrong communication point: the export layer refuses it with a message.
fn failed_step(name: &str) -> String {
    let mut f = Fmu::load(&fmu("ReachLearner"), name, false).unwrap();
    f.setup_experiment(None, 0.0, None).unwrap();
    f.enter_initialization_mode(0.0).unwrap();
    f.exit_initialization_mode(0.0).unwrap();
    f.do_step(5.0, 0.01).unwrap_err().to_string()
}

#[test]
fn an_error_quotes_the_fmus_log_once_it_is_captured() {
    assert!(!logcap::installed());
    let e = failed_step("before");
    assert!(e.contains("its log was not captured (the host did not call fmu_host::logcap::init)"), "{e}");
    assert!(!e.contains("logged nothing"), "{e}");

    logcap::init(0);
    assert!(logcap::installed());
    // With logging off the layer still reports errors through the callback.
    let e = failed_step("after");
    assert!(
        e.contains(
            "its last log line: [ERROR] fmi2DoStep: currentCommunicationPoint 5 does not match the instance's time 0"
        ),
        "{e}"
    );
}
