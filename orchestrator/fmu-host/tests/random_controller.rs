//! ArmPlant under controllers nobody tuned, through FMI (the shipped `ArmPlant.fmu` loaded by
//! this crate): random start postures inside the joint ranges and random EP sequences with
//! values inside [joint min - 1 rad, joint max + 1 rad] (eq. 3's noisy EPs leave the ranges
//! by up to (1 - A) N^max grid units): piecewise constant with random holds, jumps between
//! the range's edges and beyond, sinusoids sweeping the range. In the plant's default world
//! and in the calibrated one (`mirror`, `hand_scale` 1.3, `handle_radius` 0.03).
//!
//! Every step must succeed (no `Diverged`, no other fmi2Error), with the joint angles
//! within their ranges +- 0.1 rad and the joint speeds bounded (100 rad/s: 1.6 times the PD
//! arm's fastest free motion, Kp / Kd x range = 63 rad/s, and a fifth of the divergence
//! guard's bound). `reach` and the learner never drive the plant this hard; an fmpy user or
//! a reinforcement-learning agent may.
//!
//! The cases come from a fixed seed (CI stays repeatable); `REACH_RANDOM_CONTROLLER_SEED=N`
//! draws other ones and `REACH_RANDOM_CONTROLLER_TRIALS=N` runs more.

use std::cell::RefCell;
use std::f64::consts::PI;

use fmu_host::Fmu;
use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestCaseError, TestRng, TestRunner};
use reach_testkit::fmu;

const DT: f64 = 0.01;
const STEPS_PER_TRIAL: usize = 300;
/// 350 trials of 300 steps: 105,000 steps.
const TRIALS: u32 = 350;
const SHOULDER: (f64, f64) = (0.0, PI);
const ELBOW: (f64, f64) = (0.0, 160.0 * PI / 180.0);
const ANGLE_MARGIN: f64 = 0.1;
const SPEED_BOUND: f64 = 100.0;

/// One piece of an EP sequence (rad).
#[derive(Debug, Clone)]
enum Piece {
    /// A constant EP held for `steps`.
    Hold { ep: (f64, f64), steps: usize },
    /// Both EPs at an edge of their range or 1 rad beyond (`which` picks min - 1, min, max,
    /// max + 1 per joint), held for `steps`.
    Edge { which: (u8, u8), steps: usize },
    /// A sinusoid per joint about the range's middle, reaching beyond the range.
    Sine { amp: (f64, f64), period_steps: (f64, f64), phase: (f64, f64), steps: usize },
}

#[derive(Debug, Clone)]
struct Trial {
    start: (f64, f64),
    calibrated: bool,
    pieces: Vec<Piece>,
}

fn edge(which: u8, (lo, hi): (f64, f64)) -> f64 {
    [lo - 1.0, lo, hi, hi + 1.0][which as usize & 3]
}

impl Trial {
    /// The EP of every step.
    fn eps(&self) -> Vec<(f64, f64)> {
        let mut v = Vec::with_capacity(STEPS_PER_TRIAL);
        for p in &self.pieces {
            match *p {
                Piece::Hold { ep, steps } => v.extend(std::iter::repeat_n(ep, steps)),
                Piece::Edge { which, steps } => {
                    v.extend(std::iter::repeat_n((edge(which.0, SHOULDER), edge(which.1, ELBOW)), steps))
                }
                Piece::Sine { amp, period_steps, phase, steps } => {
                    let mid = |(lo, hi): (f64, f64)| 0.5 * (lo + hi);
                    for k in 0..steps {
                        let w = |a: f64, p: f64, f: f64, m: f64| m + a * (2.0 * PI * k as f64 / p + f).sin();
                        v.push((
                            w(amp.0, period_steps.0, phase.0, mid(SHOULDER)),
                            w(amp.1, period_steps.1, phase.1, mid(ELBOW)),
                        ));
                    }
                }
            }
            if v.len() >= STEPS_PER_TRIAL {
                break;
            }
        }
        v.truncate(STEPS_PER_TRIAL);
        v
    }
}

fn piece() -> impl Strategy<Value = Piece> {
    let wide = |(lo, hi): (f64, f64)| (lo - 1.0)..=(hi + 1.0);
    prop_oneof![
        3 => ((wide(SHOULDER), wide(ELBOW)), 1usize..=60).prop_map(|(ep, steps)| Piece::Hold { ep, steps }),
        1 => ((0u8..4, 0u8..4), 1usize..=60).prop_map(|(which, steps)| Piece::Edge { which, steps }),
        1 => ((0.0..=2.6f64, 0.0..=2.4f64), (5.0..=200.0f64, 5.0..=200.0f64), (0.0..=2.0 * PI, 0.0..=2.0 * PI), 20usize..=300)
            .prop_map(|(amp, period_steps, phase, steps)| Piece::Sine { amp, period_steps, phase, steps }),
    ]
}

fn trial() -> impl Strategy<Value = Trial> {
    // enough pieces for 300 steps: at most 60 per hold
    ((SHOULDER.0..=SHOULDER.1, ELBOW.0..=ELBOW.1), any::<bool>(), proptest::collection::vec(piece(), 5..=60))
        .prop_map(|(start, calibrated, pieces)| Trial { start, calibrated, pieces })
        .prop_filter("300 steps", |t| t.eps().len() == STEPS_PER_TRIAL)
}

struct Plant {
    f: Fmu,
    vr: Vrs,
    /// The plant's time since its last reset.
    t: f64,
}

struct Vrs {
    start: [u32; 2],
    ep: [u32; 2],
    out: [u32; 4],
    mirror: u32,
    calibrated_reals: [u32; 2],
}

impl Plant {
    fn load() -> Plant {
        let f = Fmu::load(&fmu("ArmPlant"), "plant", false).unwrap();
        let v = |n: &str| f.var(n).unwrap_or_else(|| panic!("ArmPlant has no {n}")).vr;
        let vr = Vrs {
            start: [v("shoulder_start"), v("elbow_start")],
            ep: [v("ep_shoulder"), v("ep_elbow")],
            out: [v("shoulder"), v("elbow"), v("shoulder_velocity"), v("elbow_velocity")],
            mirror: v("mirror"),
            calibrated_reals: [v("hand_scale"), v("handle_radius")],
        };
        Plant { f, vr, t: f64::NAN }
    }

    /// fmi2Reset (after the first trial), the world's parameters, the start posture.
    fn start(&mut self, t: &Trial) -> Result<(), String> {
        let e = |e: fmu_host::FmuCallError| e.to_string();
        if self.t.is_finite() {
            self.f.reset(self.t).map_err(e)?;
        }
        self.f.setup_experiment(None, 0.0, None).map_err(e)?;
        self.f.enter_initialization_mode(0.0).map_err(e)?;
        self.f.set_real(&self.vr.start, &[t.start.0, t.start.1], 0.0).map_err(e)?;
        if t.calibrated {
            self.f.set_boolean(&[self.vr.mirror], &[1], 0.0).map_err(e)?;
            self.f.set_real(&self.vr.calibrated_reals, &[1.3, 0.03], 0.0).map_err(e)?;
        }
        self.f.exit_initialization_mode(0.0).map_err(e)?;
        self.t = 0.0;
        Ok(())
    }

    /// One step; the outputs (shoulder, elbow, their velocities).
    fn step(&mut self, ep: (f64, f64)) -> Result<[f64; 4], String> {
        let e = |e: fmu_host::FmuCallError| e.to_string();
        self.f.set_real(&self.vr.ep, &[ep.0, ep.1], self.t).map_err(e)?;
        self.f.do_step(self.t, DT).map_err(e)?;
        self.t += DT;
        let mut o = [0.0; 4];
        self.f.get_real(&self.vr.out, &mut o, self.t).map_err(e)?;
        Ok(o)
    }
}

fn run(plant: &RefCell<Plant>, t: &Trial) -> Result<(), TestCaseError> {
    let mut p = plant.borrow_mut();
    p.start(t).map_err(TestCaseError::fail)?;
    for (k, ep) in t.eps().into_iter().enumerate() {
        let o = p.step(ep).map_err(|e| TestCaseError::fail(format!("step {k}, EP {ep:?}: {e}")))?;
        let within = |q: f64, (lo, hi): (f64, f64)| q >= lo - ANGLE_MARGIN && q <= hi + ANGLE_MARGIN;
        prop_assert!(
            within(o[0], SHOULDER) && within(o[1], ELBOW),
            "step {k}: angles {:?} beyond the ranges +- {ANGLE_MARGIN}",
            &o[..2]
        );
        prop_assert!(
            o[2].abs() <= SPEED_BOUND && o[3].abs() <= SPEED_BOUND,
            "step {k}: speeds {:?} above {SPEED_BOUND} rad/s",
            &o[2..]
        );
    }
    Ok(())
}

fn env_u64(name: &str) -> Option<u64> {
    std::env::var(name).ok().map(|v| v.parse().unwrap_or_else(|_| panic!("{name}={v}: not a number")))
}

#[test]
fn random_controllers_never_make_the_plant_diverge() {
    let seed = env_u64("REACH_RANDOM_CONTROLLER_SEED").unwrap_or(2026);
    let trials = env_u64("REACH_RANDOM_CONTROLLER_TRIALS").map_or(TRIALS, |n| n as u32);
    let mut key = [0u8; 32];
    key[..8].copy_from_slice(&seed.to_le_bytes());
    let config = Config { cases: trials, failure_persistence: None, max_shrink_iters: 200, ..Config::default() };
    let mut runner = TestRunner::new_with_rng(config, TestRng::from_seed(RngAlgorithm::ChaCha, &key));
    let plant = RefCell::new(Plant::load());
    let t0 = std::time::Instant::now();
    let r = runner.run(&trial(), |t| run(&plant, &t));
    eprintln!(
        "{trials} random-controller trials ({} steps) through ArmPlant.fmu, seed {seed}: {:.1} s",
        trials as usize * STEPS_PER_TRIAL,
        t0.elapsed().as_secs_f64()
    );
    if let Err(e) = r {
        panic!("{e}");
    }
}
