//! `reach bench`: the JSON has every field, the numbers are measured (positive, finite)
//! and consistent; the NumPy+fmpy reference is `null` with a reason when it cannot run.
//! No timing is asserted.
//!
//! The reference needs a Python with fmpy and NumPy (`$REACH_PYTHON`, else the
//! repository's `.venv/bin/python`, else `python3`, as in tests/fmpy.rs); without one the
//! test checks that reference_us and speedup are null (in strict mode, CI or
//! `REACH_STRICT_TESTS=1`, a missing fmpy fails the test instead).

mod common;

use common::*;
use serde_json::Value;

fn python() -> Option<String> {
    python_with_fmpy("checking only that the reference is null")
}

fn bench(args: &[&str], python: Option<&str>) -> (Value, String) {
    fmu("ArmPlant");
    fmu("ReachLearner");
    let mut c = reach();
    c.arg("bench").args(args);
    match python {
        Some(py) => {
            c.env("REACH_PYTHON", py);
        }
        None => {
            c.env_remove("REACH_PYTHON");
        }
    }
    let o = c.output().expect("cannot run reach");
    let err = stderr(&o);
    assert!(o.status.success(), "reach bench {args:?} failed:\n{err}");
    assert!(!err.contains("panicked"), "{err}");
    let out = String::from_utf8_lossy(&o.stdout).into_owned();
    if args.contains(&"--json") {
        let v: Value = serde_json::from_str(out.trim()).unwrap_or_else(|e| panic!("not one JSON object ({e}):\n{out}"));
        (v, err)
    } else {
        (Value::String(out), err)
    }
}

fn num(v: &Value, k: &str) -> f64 {
    v[k].as_f64().unwrap_or_else(|| panic!("{k} is not a number: {}", v[k]))
}

fn positive(v: &Value, k: &str) -> f64 {
    let x = num(v, k);
    assert!(x.is_finite() && x > 0.0, "{k} = {x}");
    x
}

const FIELDS: &[&str] = &[
    "reach_version",
    "cycles",
    "trials",
    "cycles_per_s",
    "loop_us",
    "plant_us",
    "learner_us",
    "learner_dense_us",
    "learner_dense_steps",
    "learner_dense_missing",
    "plant_reset_init_us",
    "master_overhead_us",
    "loop_learner_us",
    "loop_plant_us",
    "loop_master_us",
    "set",
    "cycle_us",
    "plant_step_us",
    "learner_step_us",
    "peak_rss_mb",
    "reference_us",
    "speedup",
    "reference_cycles",
    "reference",
    "reference_missing",
    "scaling",
    "machine",
    "kernels_simd",
    "fmus",
];

fn check_common(v: &Value, cycles: u64) {
    let obj = v.as_object().expect("a JSON object");
    for f in FIELDS {
        assert!(obj.contains_key(*f), "field {f} missing in {v}");
    }
    assert_eq!(v["reach_version"], env!("CARGO_PKG_VERSION"));
    assert_eq!(v["cycles"].as_u64(), Some(cycles));
    assert!(v["trials"].as_u64().unwrap() >= 1);
    for k in
        ["cycles_per_s", "loop_us", "plant_us", "learner_us", "learner_dense_us", "plant_reset_init_us", "peak_rss_mb"]
    {
        positive(v, k);
    }
    assert!(num(v, "master_overhead_us").is_finite());
    // The split inside the loop: both FMUs take time, and the parts add up to the loop.
    positive(v, "loop_learner_us");
    positive(v, "loop_plant_us");
    assert!(num(v, "loop_master_us") >= 0.0, "{v}");
    let parts = num(v, "loop_learner_us") + num(v, "loop_plant_us") + num(v, "loop_master_us");
    assert!((parts - num(v, "loop_us")).abs() <= 1e-6 * num(v, "loop_us").max(1.0), "{parts} vs {}", num(v, "loop_us"));
    assert_eq!(v["set"], serde_json::json!([]));
    assert!(v["learner_dense_missing"].is_null());
    assert!(v["learner_dense_steps"].as_u64().unwrap() >= 100);
    // earlier names, same numbers
    assert_eq!(num(v, "cycle_us"), num(v, "loop_us"));
    assert_eq!(num(v, "plant_step_us"), num(v, "plant_us"));
    assert_eq!(num(v, "learner_step_us"), num(v, "learner_us"));
    let per_s = num(v, "cycles_per_s");
    let loop_us = num(v, "loop_us");
    assert!((per_s * loop_us / 1e6 - 1.0).abs() < 1e-9, "{per_s} cycles/s vs {loop_us} us");
    let rss = num(v, "peak_rss_mb");
    assert!(rss > 1.0 && rss < 1000.0, "peak_rss_mb = {rss}");
    assert!(v["machine"]["cores"].as_u64().unwrap() >= 1);
    assert!(["avx512f", "avx2", "baseline"].contains(&v["kernels_simd"].as_str().unwrap()));
    for role in ["plant", "learner"] {
        let f = v["fmus"][role]["file"].as_str().unwrap();
        assert!(f.ends_with(".fmu"), "{f}");
        assert!(!v["fmus"][role]["guid"].as_str().unwrap().is_empty());
    }
}

#[test]
fn bench_json_has_every_field_and_the_reference() {
    let py = python();
    // the reference loop has the stated values built in: it runs on the stated system
    let stated = stated_system();
    let sys = stated.to_str().unwrap();
    let (v, err) = bench(&["--cycles", "2000", "--json", "--reference-cycles", "200", "--system", sys], py.as_deref());
    check_common(&v, 2000);
    assert_eq!(v["reference_cycles"].as_u64(), Some(200));
    assert!(v["scaling"].is_null());
    if py.is_some() {
        let r = positive(&v, "reference_us");
        let s = positive(&v, "speedup");
        let want = r / num(&v, "loop_us");
        assert!((s - want).abs() <= 1e-12 * want, "speedup {s} != {want}");
        assert!(v["reference_missing"].is_null(), "{}", v["reference_missing"]);
        assert_eq!(v["reference"]["cycles"].as_u64(), Some(200));
        assert_eq!(num(&v["reference"], "reference_us"), r);
        assert!(v["reference"]["fmpy"].is_string());
    } else {
        assert!(v["reference_us"].is_null(), "{}", v["reference_us"]);
        assert!(v["speedup"].is_null());
        assert!(!v["reference_missing"].as_str().unwrap().is_empty());
        assert!(err.contains("reference loop not measured"), "{err}");
    }
}

/// On the default system, which binds calibrated open choices the reference loop does not
/// compute, the comparison is refused naming them (before any Python is looked for).
#[test]
fn bench_refuses_to_compare_a_system_the_reference_does_not_compute() {
    let (v, _) = bench(&["--cycles", "300", "--json", "--reference-cycles", "10"], python().as_deref());
    check_common(&v, 300);
    assert!(v["reference_us"].is_null() && v["speedup"].is_null() && v["reference"].is_null());
    let why = v["reference_missing"].as_str().unwrap();
    for named in ["not comparable", "plant.cup_x=-0.205", "learner.noise_buffer=1", "systems/paper-stated"] {
        assert!(why.contains(named), "{named} not in: {why}");
    }
    assert!(!why.contains("plant.kp"), "kp is built in: {why}");
    // and a --set on the stated system is named the same way
    let stated = stated_system();
    let (v, _) = bench(
        &[
            "--cycles",
            "300",
            "--json",
            "--reference-cycles",
            "10",
            "--system",
            stated.to_str().unwrap(),
            "--set",
            "plant.kd=41",
        ],
        python().as_deref(),
    );
    assert!(v["reference_missing"].as_str().unwrap().contains("plant.kd=41"), "{}", v["reference_missing"]);
}

#[test]
fn bench_without_python_reports_why_and_prints_null() {
    let missing = "no-such-python-for-reach-bench";
    // on the stated system, whose experiment the reference loop computes
    let stated = stated_system();
    let sys = stated.to_str().unwrap();
    let (v, err) =
        bench(&["--cycles", "300", "--json", "--reference-cycles", "10", "--python", missing, "--system", sys], None);
    check_common(&v, 300);
    assert!(v["reference_us"].is_null());
    assert!(v["speedup"].is_null());
    assert!(v["reference"].is_null());
    let why = v["reference_missing"].as_str().unwrap();
    assert!(why.contains(missing), "{why}");
    assert!(err.contains("reference loop not measured") && err.contains(missing), "{err}");
    // the table says so too
    let (t, _) = bench(&["--cycles", "300", "--python", missing, "--system", sys], None);
    let t = t.as_str().unwrap();
    assert!(t.starts_with("| measure | value |\n| --- | --- |\n"), "{t}");
    assert!(t.contains("| NumPy+fmpy reference loop, per cycle | not measured: "), "{t}");
    assert!(t.contains("| speedup over the reference | - |"), "{t}");
}

#[test]
fn bench_scaling_reports_every_thread_count() {
    let (v, _) = bench(&["--cycles", "300", "--json", "--no-reference", "--scaling-runs", "2"], None);
    check_common(&v, 300);
    assert!(v["reference_us"].is_null() && v["speedup"].is_null());
    assert!(v["reference_missing"].as_str().unwrap().contains("--no-reference"));
    assert_eq!(v["reference_cycles"].as_u64(), Some(0));
    let rows = v["scaling"].as_array().expect("scaling rows");
    let cores = v["machine"]["cores"].as_u64().unwrap();
    assert_eq!(rows[0]["threads"].as_u64(), Some(1));
    assert_eq!(rows.last().unwrap()["threads"].as_u64(), Some(cores));
    assert_eq!(rows.len() > 1, cores > 1);
    for r in rows {
        assert_eq!(r["seeds"].as_u64(), Some(2));
        assert_eq!(r["cycles_per_seed"].as_u64(), Some(300));
        for k in ["wall_s", "seeds_per_s", "cycles_per_s", "speedup", "efficiency"] {
            positive(r, k);
        }
        let (w, s) = (num(r, "wall_s"), num(r, "seeds_per_s"));
        assert!((w * s / 2.0 - 1.0).abs() < 1e-9, "{w} s, {s} seeds/s");
        let e = num(r, "efficiency") * r["threads"].as_f64().unwrap();
        assert!((e - num(r, "speedup")).abs() < 1e-9 * e);
    }
    assert_eq!(num(&rows[0], "speedup"), 1.0);
}
