//! Memory (issue #8): 400,000 steps of each shipped FMU through the orchestrator's FMU
//! loader, with the calls training makes (inputs, outputs, plant resets, learner state
//! save/restore/serialize), sampling the process RSS every 50,000 steps: it must stay
//! flat. Each FMU runs in its own process (this test binary, started again with
//! `REACH_MEMORY_FMU=<name>`), so no other test or FMU allocates in it, and the three run
//! in parallel.

use std::time::Instant;

use fmu_host::{Fmu, VarType};
use reach_testkit::*;

const STEPS: u64 = 400_000;
const SAMPLE_EVERY: u64 = 50_000;
/// Allowed RSS growth after the first sample.
const MAX_GROWTH_KB: u64 = 2 * 1024;
const DT: f64 = 0.01;
/// Steps per "trial": the plant is reset and re-initialized at a new posture.
const TRIAL: u64 = 600;

/// A field of /proc/self/status in kB (VmRSS = RssAnon + RssFile + RssShmem).
fn status_kb(field: &str) -> u64 {
    let s = std::fs::read_to_string("/proc/self/status").unwrap();
    let line = s
        .lines()
        .find(|l| l.starts_with(field) && l[field.len()..].starts_with(':'))
        .unwrap_or_else(|| panic!("no {field} in /proc/self/status"));
    line.split_whitespace().nth(1).unwrap().parse().unwrap()
}

fn vr(f: &Fmu, name: &str) -> u32 {
    f.var(name).unwrap_or_else(|| panic!("{} has no {name}", f.file)).vr
}

fn init(f: &mut Fmu, params: &[(&str, f64)]) {
    f.setup_experiment(None, 0.0, None).unwrap();
    f.enter_initialization_mode(0.0).unwrap();
    for (n, x) in params {
        let v = vr(f, n);
        f.set_real(&[v], &[*x], 0.0).unwrap();
    }
    f.exit_initialization_mode(0.0).unwrap();
}

/// Real outputs of an FMU, read after every step.
fn outputs(f: &Fmu, ty: VarType) -> Vec<u32> {
    f.vars.iter().filter(|v| v.causality == fmu_host::Causality::Output && v.ty == ty).map(|v| v.vr).collect()
}

struct Samples {
    name: &'static str,
    /// VmRSS
    kb: Vec<u64>,
    /// RssAnon (heap, stacks): where a leak shows; the rest is mostly mapped code.
    anon: Vec<u64>,
}

impl Samples {
    fn new(name: &'static str) -> Samples {
        Samples { name, kb: Vec::new(), anon: Vec::new() }
    }
    fn take(&mut self, step: u64) {
        if step % SAMPLE_EVERY == 0 {
            self.kb.push(status_kb("VmRSS"));
            self.anon.push(status_kb("RssAnon"));
        }
    }
    fn check(&self, secs: f64) {
        let first = self.kb[0];
        let max = *self.kb.iter().max().unwrap();
        eprintln!(
            "{}: {STEPS} steps in {secs:.1} s, RSS kB every {SAMPLE_EVERY} steps: {:?} (anonymous {:?})",
            self.name, self.kb, self.anon
        );
        assert_eq!(self.kb.len() as u64, STEPS / SAMPLE_EVERY);
        assert!(
            max - first < MAX_GROWTH_KB,
            "{}: RSS grew by {} kB after the first sample: {:?}",
            self.name,
            max - first,
            self.kb
        );
    }
}

fn plant(name: &'static str) {
    let path = fmu(name);
    let t0 = Instant::now();
    let mut f = Fmu::load(&path, "plant", false).unwrap();
    let start = |k: u64| {
        let a = (k / TRIAL) as f64;
        [
            ("shoulder_start", 0.3 + 2.5 * (0.5 + 0.5 * (a * 0.7).sin())),
            ("elbow_start", 0.2 + 2.3 * (0.5 + 0.5 * (a * 1.3).cos())),
        ]
    };
    init(&mut f, &start(0));
    let ep = [vr(&f, "ep_shoulder"), vr(&f, "ep_elbow")];
    let (ro, bo) = (outputs(&f, VarType::Real), outputs(&f, VarType::Boolean));
    let (mut r, mut b) = (vec![0.0; ro.len()], vec![0; bo.len()]);
    let mut s = Samples::new(name);
    let mut j = 0u64; // steps since the last reset: the plant's time is j * DT
    for k in 1..=STEPS {
        if k % TRIAL == 0 {
            f.reset(j as f64 * DT).unwrap();
            init(&mut f, &start(k));
            j = 0;
        }
        let t = j as f64 * DT;
        let x = k as f64 * 0.013;
        f.set_real(&ep, &[1.5 + 1.2 * x.sin(), 1.3 + 1.1 * (0.7 * x).cos()], t).unwrap();
        // These EPs jump up to 1.3 rad from a fresh start posture and drive the arm into
        // the cup; the plant integrates every step (its impact substeps, models/README.md):
        // a diverged step (fmi2Error) is a failure, not something to reset and count.
        if let Err(e) = f.do_step(t, DT) {
            panic!("{name}, step {k} (trial {}, {j} steps into it): {e}", k / TRIAL);
        }
        j += 1;
        f.get_real(&ro, &mut r, t + DT).unwrap();
        f.get_boolean(&bo, &mut b, t + DT).unwrap();
        assert!(r.iter().all(|x| x.is_finite()));
        s.take(k);
    }
    let t = j as f64 * DT;
    f.terminate(t).unwrap();
    drop(f);
    eprintln!("{name}: 0 diverged steps in {} trials", STEPS / TRIAL);
    s.check(t0.elapsed().as_secs_f64());
}

const CHILD_ENV: &str = "REACH_MEMORY_FMU";
const TEST_NAME: &str = "rss_is_flat_over_400k_steps_of_each_fmu";

#[test]
fn rss_is_flat_over_400k_steps_of_each_fmu() {
    match std::env::var(CHILD_ENV).as_deref() {
        Ok("ReachLearner") => return learner(),
        Ok(name @ ("ArmPlant" | "ArmPlantAnalytic")) => {
            return plant(if name == "ArmPlant" { "ArmPlant" } else { "ArmPlantAnalytic" })
        }
        Ok(other) => panic!("{CHILD_ENV}={other}: unknown FMU"),
        Err(_) => {}
    }
    let names = ["ArmPlant", "ArmPlantAnalytic", "ReachLearner"];
    for n in names {
        fmu(n); // built once here, not by three children at once
    }
    let children: Vec<_> = names
        .iter()
        .map(|n| {
            std::process::Command::new(std::env::current_exe().unwrap())
                .args([TEST_NAME, "--exact", "--nocapture", "--test-threads=1"])
                .env(CHILD_ENV, n)
                // A fixed mmap threshold turns off glibc's adaptive one, under which
                // freed multi-MB blocks (FMU states) are sometimes kept and sometimes
                // returned: RSS then jumps between two levels without growing.
                .env("GLIBC_TUNABLES", "glibc.malloc.mmap_threshold=131072")
                .stdout(std::process::Stdio::piped())
                .stderr(std::process::Stdio::piped())
                .spawn()
                .unwrap()
        })
        .collect();
    let mut failed = Vec::new();
    for (n, c) in names.iter().zip(children) {
        let o = c.wait_with_output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        for l in err.lines().filter(|l| l.contains("RSS") || l.contains("diverged")) {
            eprintln!("{l}");
        }
        if !o.status.success() {
            failed.push(format!("{n}:\n{}\n{err}", String::from_utf8_lossy(&o.stdout)));
        }
    }
    assert!(failed.is_empty(), "{}", failed.join("\n"));
}

/// The learner, fed plant-like inputs, learning, with the evaluation's state
/// save/restore and the checkpoint's serialization every 10,000 steps.
fn learner() {
    let name = "ReachLearner";
    let path = fmu(name);
    let t0 = Instant::now();
    let mut f = Fmu::load(&path, "learner", false).unwrap();
    init(&mut f, &[]);
    let inp = [
        vr(&f, "shoulder"),
        vr(&f, "elbow"),
        vr(&f, "gaze_pan"),
        vr(&f, "gaze_tilt"),
        vr(&f, "reward"),
        vr(&f, "ability"),
    ];
    let flags = [vr(&f, "trial_start"), vr(&f, "learning")];
    let ro = outputs(&f, VarType::Real);
    let mut r = vec![0.0; ro.len()];
    let mut s = Samples::new(name);
    for k in 0..STEPS {
        let t = k as f64 * DT;
        let x = k as f64 * 0.011;
        let in_trial = k % TRIAL;
        let reward = (in_trial == TRIAL - 1 && (k / TRIAL) % 3 == 0) as u8 as f64;
        f.set_real(
            &inp,
            &[
                1.5 + 1.2 * x.sin(),
                1.3 + 1.1 * (0.7 * x).cos(),
                0.4 * (0.3 * x).sin(),
                -0.6 + 0.2 * (0.5 * x).cos(),
                reward,
                0.1 + 0.8 * k as f64 / STEPS as f64,
            ],
            t,
        )
        .unwrap();
        f.set_boolean(&flags, &[(in_trial == 0) as i32, 1], t).unwrap();
        f.do_step(t, DT).unwrap();
        f.get_real(&ro, &mut r, t + DT).unwrap();
        assert!(r.iter().all(|x| x.is_finite()));
        if k % 10_000 == 5_000 {
            // as Rig::evaluate (slot 0) and Rig::learner_state (slot 1)
            f.save_state(0, t + DT).unwrap();
            f.restore_state(0, t + DT).unwrap();
            f.save_state(1, t + DT).unwrap();
            let bytes = f.serialize_state(1, t + DT).unwrap();
            assert!(!bytes.is_empty());
        }
        s.take(k + 1);
    }
    f.terminate(STEPS as f64 * DT).unwrap();
    drop(f);
    s.check(t0.elapsed().as_secs_f64());
}
