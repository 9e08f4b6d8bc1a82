//! Cross-checks against fmpy (if installed: `$REACH_PYTHON`, else `python3`, must
//! `import fmpy`; otherwise these tests print a loud SKIPPED line and pass, except in
//! strict mode, CI or `REACH_STRICT_TESTS=1`, where they fail naming fmpy):
//! - `reach simulate` of ArmPlant equals `fmpy simulate`;
//! - `reach run --fmpy-like` of the exported default system equals fmpy's SSP runner
//!   (Jacobi, connectors starting at 0, parameters from the exported .ssv).

mod common;

use std::path::Path;
use std::process::Command;

use common::*;

fn python() -> Option<String> {
    python_with_fmpy("set REACH_PYTHON to a Python with fmpy")
}

const COMPARE: &str = r#"
import sys, numpy as np
def read(path):
    return np.genfromtxt(path, delimiter=',', names=True, deletechars='', dtype=None, encoding='utf-8')
def column(t, name):
    # Booleans as written (True/False, true/false) are 1/0; any other text is an error,
    # and a NaN (an empty or non-numeric value) fails: max() would let it pass.
    v = t[name]
    if v.dtype.kind in 'US':
        flags = {'true': 1.0, 'false': 0.0}
        v = [flags.get(x.strip().lower(), None) for x in v.astype(str)]
        assert None not in v, f"{name}: a value that is neither a number nor a Boolean"
    x = np.asarray(v, float)
    assert not np.isnan(x).any(), f"{name}: NaN in a column"
    return x
a, b = read(sys.argv[1]), read(sys.argv[2])
n = min(len(a), len(b))
assert abs(len(a) - len(b)) <= 1, (len(a), len(b))
worst = 0.0
for name in a.dtype.names:
    assert name in b.dtype.names, name
    d = float(np.max(np.abs(column(a, name)[:n] - column(b, name)[:n])))
    if name == 'time':
        assert d < 1e-9, d
    else:
        worst = max(worst, d)
print(worst)
assert worst == 0.0, worst
"#;

fn compare(py: &str, a: &Path, b: &Path) {
    let o = Command::new(py).args(["-c", COMPARE, a.to_str().unwrap(), b.to_str().unwrap()]).output().unwrap();
    assert!(
        o.status.success(),
        "{} vs {}:\n{}{}",
        a.display(),
        b.display(),
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
}

#[test]
fn simulate_matches_fmpy() {
    let Some(py) = python() else { return };
    let d = tempfile::tempdir().unwrap();
    let inp = d.path().join("ArmPlant_in.csv");
    let mut text = String::from("time,ep_shoulder,ep_elbow\n");
    for k in 0..=200 {
        let t = k as f64 * 0.01;
        text.push_str(&format!("{t},{},{}\n", 1.2 + 0.5 * (2.0 * t).sin(), 0.8 + 0.4 * (3.0 * t).cos()));
    }
    std::fs::write(&inp, text).unwrap();
    let plant = fmu("ArmPlant");
    let ours = d.path().join("reach.csv");
    let theirs = d.path().join("fmpy.csv");
    let o = run(&[
        "simulate",
        plant.to_str().unwrap(),
        "--input",
        inp.to_str().unwrap(),
        "--output",
        ours.to_str().unwrap(),
        "--stop-time",
        "2",
        "--start",
        "shoulder_start=0.7",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = Command::new(&py)
        .args([
            "-m",
            "fmpy",
            "simulate",
            plant.to_str().unwrap(),
            "--input-file",
            inp.to_str().unwrap(),
            "--output-file",
            theirs.to_str().unwrap(),
            "--stop-time",
            "2",
            "--output-interval",
            "0.01",
            "--start-values",
            "shoulder_start",
            "0.7",
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "fmpy: {}", String::from_utf8_lossy(&o.stderr));
    compare(&py, &theirs, &ours);
}

#[test]
fn run_matches_fmpy_ssp_runner() {
    let Some(py) = python() else { return };
    let d = tempfile::tempdir().unwrap();
    let ssp = d.path().join("paper.ssp");
    let ssv = d.path().join("paper.ssv");
    // The stated system: in fmpy's convention every connector starts at 0, so the learner's
    // first EP is a 1.3 rad step away from the arm, an impact the plant's impact substeps
    // integrate (models/tests/divergence.rs); its flat parameter set holds no Boolean, which
    // fmpy 0.3.32's SSP runner would read as true (docs/crossval.md).
    let stated = stated_system();
    let o = run(&[
        "export-ssp",
        ssp.to_str().unwrap(),
        "--system",
        stated.to_str().unwrap(),
        "--ssv",
        ssv.to_str().unwrap(),
        "--plant",
        fmu("ArmPlant").to_str().unwrap(),
        "--learner",
        fmu("ReachLearner").to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let ours = d.path().join("reach.csv");
    let theirs = d.path().join("fmpy.csv");
    let o = run(&["run", ssp.to_str().unwrap(), "--stop-time", "1", "--fmpy-like", "--output", ours.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let script = r#"
import sys
from fmpy.ssp.ssd import read_ssv
from fmpy.ssp.simulation import simulate_ssp
from fmpy.util import write_csv
r = simulate_ssp(sys.argv[1], stop_time=1.0, step_size=0.01, parameter_set=read_ssv(sys.argv[2]))
import numpy as np
names = r.dtype.names
with open(sys.argv[3], 'w') as f:
    f.write(','.join('"%s"' % n for n in names) + '\n')
    for row in r:
        f.write(','.join(repr(float(x)) for x in row) + '\n')
"#;
    let o = Command::new(&py)
        .args(["-c", script, ssp.to_str().unwrap(), ssv.to_str().unwrap(), theirs.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(o.status.success(), "fmpy: {}", String::from_utf8_lossy(&o.stderr));
    compare(&py, &theirs, &ours);
}
