//! The NumPy+fmpy reference loop (`benches/reference/numpy_loop.py`), run as a child
//! process on the same plant FMU.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Instant;

use serde::Serialize;

use crate::locate;
use crate::output::Output;

/// How to run the reference loop (`reach bench`'s `--reference-cycles`, `--python`).
#[derive(Debug, Clone)]
pub struct ReferenceOptions {
    /// Cycles of the reference loop (it costs milliseconds per cycle).
    pub cycles: u64,
    /// The interpreter given with `--python`; else `$REACH_PYTHON`, the repository's
    /// `.venv/bin/python`, `python3`.
    pub python: Option<PathBuf>,
}

/// The reference loop, relative to the repository root.
pub const REFERENCE_SCRIPT: &str = "benches/reference/numpy_loop.py";

/// The parameters the reference loop has built in (`numpy_loop.py`: the plant's gains, which
/// it sets at every reset, and its learner's constructor defaults, the paper's stated values):
/// `systems/paper-stated`'s bindings. Every other parameter of the plant stays at its FMU's
/// start value there, and its learner reads eq. 3 as printed.
pub const REFERENCE_BUILT_IN: [(&str, &str, f64); 13] = [
    ("plant", "kp", 800.0),
    ("plant", "kd", 40.0),
    ("learner", "eta", 0.06),
    ("learner", "gamma", 0.99),
    ("learner", "lambda", 0.94),
    ("learner", "sigma", 0.05),
    ("learner", "noise_max", 10.0),
    ("learner", "actor_weight_start", 0.001),
    ("learner", "critic_weight_start", 0.0),
    ("learner", "shoulder_min", 0.0),
    ("learner", "shoulder_max", std::f64::consts::PI),
    ("learner", "elbow_min", 0.0),
    ("learner", "elbow_max", 160.0 * std::f64::consts::PI / 180.0),
];

/// The bindings of a system (component, name, value as written) that the reference loop does
/// not compute: a parameter outside [`REFERENCE_BUILT_IN`], or one of them at another value.
/// Empty: the two loops run the same experiment.
pub fn not_built_in<'a>(bound: impl IntoIterator<Item = (&'a str, &'a str, Option<f64>, String)>) -> Vec<String> {
    bound
        .into_iter()
        .filter(|(c, n, x, _)| {
            !REFERENCE_BUILT_IN.iter().any(|(rc, rn, rv)| {
                rc == c && rn == n && x.is_some_and(|x| (x - rv).abs() <= 1e-12 * rv.abs().max(1.0))
            })
        })
        .map(|(c, n, _, v)| format!("{c}.{n}={v}"))
        .collect()
}

/// What `numpy_loop.py --json` reported.
#[derive(Debug, Clone, Serialize)]
pub struct Reference {
    pub cycles: u64,
    pub reference_us: f64,
    pub learner_us: Option<f64>,
    pub plant_us: Option<f64>,
    pub trials: Option<u64>,
    pub dtype: Option<String>,
    pub python: String,
    pub python_version: Option<String>,
    pub numpy: Option<String>,
    pub fmpy: Option<String>,
    pub wall_s: f64,
}

/// The interpreter for the reference: `--python`, `$REACH_PYTHON`, the repository's
/// `.venv/bin/python`, `python3`.
fn python(explicit: Option<&Path>, repo: Option<&Path>) -> PathBuf {
    if let Some(p) = explicit {
        return p.to_owned();
    }
    if let Some(p) = std::env::var_os("REACH_PYTHON").filter(|p| !p.is_empty()) {
        return PathBuf::from(p);
    }
    if let Some(r) = repo {
        let v = r.join(".venv/bin/python");
        if v.exists() {
            return v;
        }
    }
    PathBuf::from("python3")
}

fn short(s: &str) -> String {
    let s = s.trim();
    if s.chars().count() > 300 {
        format!("{}...", s.chars().take(300).collect::<String>())
    } else {
        s.to_owned()
    }
}

/// Run `numpy_loop.py --json` on `plant`; `Err(reason)` if it cannot be measured.
pub fn run_reference(
    opts: &ReferenceOptions,
    plant: &Path,
    seed: u64,
    out: Output,
) -> std::result::Result<Reference, String> {
    if opts.cycles == 0 {
        return Err("--reference-cycles is 0".into());
    }
    let script = locate::find_upwards(REFERENCE_SCRIPT)
        .ok_or_else(|| format!("{REFERENCE_SCRIPT} not found above the current folder or the reach executable"))?;
    let repo = script.ancestors().nth(3).map(Path::to_owned);
    let py = python(opts.python.as_deref(), repo.as_deref());
    out.say(format_args!(
        "reference: {} {} cycles with {} (a few ms per cycle) ...",
        REFERENCE_SCRIPT,
        opts.cycles,
        py.display()
    ));
    let t0 = Instant::now();
    let out = Command::new(&py)
        .arg(&script)
        .arg("--fmu")
        .arg(plant)
        .args(["--cycles", &opts.cycles.to_string()])
        .args(["--seed", &seed.to_string()])
        .arg("--json")
        .stdin(Stdio::null())
        .output()
        .map_err(|e| format!("cannot run {}: {e}", py.display()))?;
    let wall = t0.elapsed().as_secs_f64();
    if !out.status.success() {
        let err = String::from_utf8_lossy(&out.stderr);
        let last = err.lines().rev().find(|l| !l.trim().is_empty()).unwrap_or("");
        return Err(format!(
            "{} {REFERENCE_SCRIPT} failed ({}){}{}",
            py.display(),
            out.status,
            if last.is_empty() { "" } else { ": " },
            short(last)
        ));
    }
    let text = String::from_utf8_lossy(&out.stdout);
    let line = text.lines().rev().find(|l| l.trim_start().starts_with('{')).unwrap_or("");
    let v: serde_json::Value = serde_json::from_str(line)
        .map_err(|e| format!("{REFERENCE_SCRIPT} printed no JSON object ({e}): {}", short(&text)))?;
    let num = |k: &str| v.get(k).and_then(|x| x.as_f64()).filter(|x| x.is_finite());
    let string = |k: &str| v.get(k).and_then(|x| x.as_str()).map(str::to_owned);
    let reference_us = num("reference_us")
        .filter(|x| *x > 0.0)
        .ok_or_else(|| format!("{REFERENCE_SCRIPT} reported no positive reference_us: {}", short(line)))?;
    Ok(Reference {
        cycles: v.get("cycles").and_then(|x| x.as_u64()).unwrap_or(opts.cycles),
        reference_us,
        learner_us: num("learner_us"),
        plant_us: num("plant_us"),
        trials: v.get("trials").and_then(|x| x.as_u64()),
        dtype: string("dtype"),
        python: py.display().to_string(),
        python_version: string("python"),
        numpy: string("numpy"),
        fmpy: string("fmpy"),
        wall_s: wall,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_stated_values_are_built_in_and_anything_else_is_named() {
        let b = |c: &'static str, n: &'static str, x: f64| (c, n, Some(x), x.to_string());
        assert!(not_built_in([b("plant", "kp", 800.0), b("learner", "elbow_max", 2.792526803190927)]).is_empty());
        assert_eq!(
            not_built_in([
                b("plant", "kd", 41.0),
                b("plant", "cup_x", -0.2),
                ("learner", "noise_buffer", None, "1".into())
            ]),
            ["plant.kd=41", "plant.cup_x=-0.2", "learner.noise_buffer=1"]
        );
    }
}
