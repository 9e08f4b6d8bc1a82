//! The machine and the process the bench ran on.

use serde::Serialize;

/// The machine.
#[derive(Debug, Clone, Serialize)]
pub struct Machine {
    pub cpu: Option<String>,
    /// Threads this process may run at once (what `--seeds` uses).
    pub cores: usize,
    pub arch: &'static str,
    pub os: &'static str,
}

/// VmHWM of this process, MB (Linux).
pub fn peak_rss_mb() -> Option<f64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: f64 = line.trim_start_matches("VmHWM:").trim().trim_end_matches("kB").trim().parse().ok()?;
    Some(kb / 1024.0)
}

pub fn machine() -> Machine {
    let cpu = std::fs::read_to_string("/proc/cpuinfo").ok().and_then(|s| {
        s.lines()
            .find(|l| l.starts_with("model name") || l.starts_with("Hardware") || l.starts_with("Model"))
            .and_then(|l| l.split_once(':'))
            .map(|(_, v)| v.trim().to_owned())
            .filter(|v| !v.is_empty())
    });
    Machine {
        cpu,
        cores: std::thread::available_parallelism().map(|c| c.get()).unwrap_or(1),
        arch: std::env::consts::ARCH,
        os: std::env::consts::OS,
    }
}

/// The learner's kernel selection rule (learner/src/kernels.rs) applied to this CPU.
pub fn kernels_simd() -> &'static str {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx2") {
            if std::arch::is_x86_feature_detected!("avx512f") {
                return "avx512f";
            }
            return "avx2";
        }
    }
    "baseline"
}
