//! Logging: FMU log messages (which the `fmi` crate sends to the `log` crate with the
//! instance name as target) are shown through env_logger, and the last line of each
//! instance is kept so errors can quote it.
//!
//! The `fmi` crate delivers FMI 2.0 messages through `log::logger()`, so nothing is kept
//! unless this crate's logger is the installed one ([`init`]); errors then say so
//! ([`last_line_or_why`]) rather than claim that the FMU logged nothing.

use std::collections::HashMap;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Mutex, OnceLock};

static LAST: OnceLock<Mutex<HashMap<String, String>>> = OnceLock::new();
static INSTALLED: AtomicBool = AtomicBool::new(false);

fn last_map() -> &'static Mutex<HashMap<String, String>> {
    LAST.get_or_init(|| Mutex::new(HashMap::new()))
}

struct Capture {
    inner: env_logger::Logger,
}

impl log::Log for Capture {
    fn enabled(&self, metadata: &log::Metadata) -> bool {
        self.inner.enabled(metadata)
    }

    fn log(&self, record: &log::Record) {
        // The fmi crate's FMI 2.0 logger callback uses module path "logger", ours for FMI
        // 3.0 (crate::fmi3) this crate's; both have the instance name as target.
        if matches!(record.module_path(), Some("logger") | Some("fmu_host::fmi3")) {
            let line = format!("[{}] {}", record.level(), record.args());
            if let Ok(mut m) = last_map().lock() {
                m.insert(record.target().to_owned(), line);
            }
        }
        if self.inner.matches(record) {
            self.inner.log(record);
        }
    }

    fn flush(&self) {
        self.inner.flush()
    }
}

/// Install the logger. Default level: warnings (`-v`: info, `-vv`: debug); `RUST_LOG`
/// overrides.
pub fn init(verbosity: u8) {
    let default = match verbosity {
        0 => "warn",
        1 => "info",
        2 => "debug",
        _ => "trace",
    };
    let inner = env_logger::Builder::from_env(env_logger::Env::default().default_filter_or(default))
        .format_timestamp(None)
        .build();
    let max = inner.filter();
    if log::set_boxed_logger(Box::new(Capture { inner })).is_ok() {
        log::set_max_level(max);
        INSTALLED.store(true, Ordering::Relaxed);
    }
}

/// Whether [`init`] installed the capturing logger in this process (another `log` backend,
/// or none, keeps no last lines).
pub fn installed() -> bool {
    INSTALLED.load(Ordering::Relaxed)
}

/// For an error message: the instance's last log line, or why there is none.
pub fn last_line_or_why(instance: &str) -> String {
    match last_line(instance) {
        Some(l) => format!("its last log line: {l}"),
        None if installed() => "it logged nothing".to_owned(),
        None => "its log was not captured (the host did not call fmu_host::logcap::init)".to_owned(),
    }
}

/// The last message an FMU instance logged, if any.
pub fn last_line(instance: &str) -> Option<String> {
    last_map().lock().ok().and_then(|m| m.get(instance).cloned())
}

/// Forget the last line of an instance (e.g. after a handled failure).
pub fn clear(instance: &str) {
    if let Ok(mut m) = last_map().lock() {
        m.remove(instance);
    }
}
