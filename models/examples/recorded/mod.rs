//! A recorded training run (`reach train --trace`), as the examples replay it.

use std::path::Path;

/// The run's trials' start postures (rad) from trials.csv, and its steps from trace.csv
/// as (trial index from 0, EP shoulder, EP elbow), rad.
pub struct Recorded {
    pub starts: Vec<(f64, f64)>,
    pub steps: Vec<(usize, f64, f64)>,
}

/// Reads RUN_DIR/trials.csv and RUN_DIR/trace.csv; panics with the file's name if one is
/// missing or malformed (these are measurement tools).
pub fn load(dir: &Path) -> Recorded {
    let trials = std::fs::read_to_string(dir.join("trials.csv")).expect("trials.csv");
    let trace = std::fs::read_to_string(dir.join("trace.csv")).expect("trace.csv (run reach train --trace)");
    let starts = trials
        .lines()
        .skip(1)
        .map(|l| {
            let f: Vec<f64> = l.split(',').map(|x| x.parse().expect("trials.csv: a number")).collect();
            (f[1].to_radians(), f[2].to_radians())
        })
        .collect();
    let steps = trace
        .lines()
        .skip(1)
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            let num = |k: usize| -> f64 { f[k].parse().expect("trace.csv: a number") };
            (f[1].parse::<usize>().expect("trace.csv: trial") - 1, num(6), num(7))
        })
        .collect();
    Recorded { starts, steps }
}
