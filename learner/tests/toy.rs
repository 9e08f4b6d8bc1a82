//! The toy task that drives the learner's tests and benchmarks, checked by hand: its PD
//! step, where trials start, where the gaze is, and how trials end.

use reach_learner::toy::ToyTask;
use reach_learner::{LearnerConfig, StepOutput};

fn ep(shoulder: f64, elbow: f64) -> StepOutput {
    StepOutput {
        ep_shoulder: shoulder,
        ep_elbow: elbow,
        ep_desired_shoulder: 0.0,
        ep_desired_elbow: 0.0,
        value: 0.0,
        surprise: 0.0,
    }
}

fn cfg() -> LearnerConfig {
    // Ranges that do not start at 0.
    LearnerConfig { shoulder_min: 0.5, shoulder_max: 2.5, elbow_min: 0.25, elbow_max: 2.25, ..LearnerConfig::default() }
}

#[test]
fn one_pd_step_by_hand() {
    let mut t = ToyTask::new(&cfg(), 1, 0.5);
    t.q = [1.0, 1.0];
    t.qd = [0.0, 0.0];
    t.target = [0.0, 0.0];
    // qd = (qd + 0.01 * 8000 (EP - q)) / (1 + 0.01 * 400) = 80 (EP - q) / 5 for qd = 0;
    // q += 0.01 qd.
    t.advance(&ep(1.5, 0.5));
    assert_eq!(t.qd, [16.0 * 0.5, -16.0 * 0.5]);
    assert_eq!(t.q, [1.0 + 0.01 * 8.0, 1.0 - 0.01 * 8.0]);
    // Second step: qd = (8 + 80 (1.5 - 1.08)) / 5.
    t.advance(&ep(1.5, 0.5));
    let qd = (8.0 + 80.0 * (1.5 - 1.08)) / 5.0;
    assert!((t.qd[0] - qd).abs() < 1e-12, "{:?}", t.qd);
    assert!((t.q[0] - (1.08 + 0.01 * qd)).abs() < 1e-12, "{:?}", t.q);
    assert_eq!(t.step_in_trial, 2);
    // The joints stay in their ranges whatever the EP.
    for _ in 0..50 {
        t.advance(&ep(100.0, -100.0));
    }
    assert_eq!(t.q, [2.5, 0.25]);
}

#[test]
fn trials_start_anywhere_in_the_ranges_with_the_gaze_inside_its_map() {
    let c = cfg();
    let mut t = ToyTask::new(&c, 7, 0.5);
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for _ in 0..300 {
        t.step_in_trial = 600; // the next advance ends the trial
        t.advance(&ep(0.0, 0.0));
        assert!(t.next_is_start && t.step_in_trial == 0 && t.qd == [0.0, 0.0]);
        for k in 0..2 {
            lo[k] = lo[k].min(t.q[k]);
            hi[k] = hi[k].max(t.q[k]);
        }
    }
    // Uniform over [0.5, 2.5] x [0.25, 2.25]: 300 draws come within 0.1 of every end.
    assert!(lo[0] >= 0.5 && lo[0] < 0.6 && hi[0] <= 2.5 && hi[0] > 2.4, "shoulder {lo:?} {hi:?}");
    assert!(lo[1] >= 0.25 && lo[1] < 0.35 && hi[1] <= 2.25 && hi[1] > 2.15, "elbow {lo:?} {hi:?}");
    let inp = t.input(true);
    assert!(inp.trial_start && inp.learning && inp.reward == 0.0 && inp.ability == 0.5);
    assert!(inp.gaze_pan > c.pan_min && inp.gaze_pan < c.pan_max, "pan {}", inp.gaze_pan);
    assert!(inp.gaze_tilt > c.tilt_min && inp.gaze_tilt < c.tilt_max, "tilt {}", inp.gaze_tilt);
    // The target: 60 % and 70 % along the ranges.
    assert!((t.target[0] - 1.7).abs() < 1e-12 && (t.target[1] - 1.65).abs() < 1e-12, "{:?}", t.target);
}

#[test]
fn a_trial_ends_after_its_reward_or_after_600_steps() {
    let c = cfg();
    let mut t = ToyTask::new(&c, 3, 0.5);
    // Start just outside the 0.12 rad circle around the target and hold the EP there.
    t.q = [t.target[0] + 0.13, t.target[1]];
    t.qd = [0.0; 2];
    t.advance(&ep(t.target[0] + 0.13, t.target[1]));
    assert!(!t.rewarded && !t.next_is_start);
    // Now the EP at the target: the reward comes once the posture is within 0.12 rad.
    let mut steps = 0;
    while !t.rewarded {
        let d = ((t.q[0] - t.target[0]).powi(2) + (t.q[1] - t.target[1]).powi(2)).sqrt();
        assert!(d >= 0.12, "within {d} but not rewarded");
        t.advance(&ep(t.target[0], t.target[1]));
        steps += 1;
        assert!(steps < 50);
    }
    assert_eq!(t.successes, 1);
    assert_eq!(t.input(true).reward, 1.0);
    // The learner sees the reward; the next advance starts a new trial.
    t.advance(&ep(t.target[0], t.target[1]));
    assert!(t.next_is_start && !t.rewarded && t.step_in_trial == 0);
    assert_eq!(t.successes, 1);
    // Far from the target: 600 steps, then a new trial.
    t.q = [0.5, 0.25];
    t.target = [2.5, 2.25];
    for k in 0..600 {
        t.advance(&ep(0.5, 0.25));
        assert!(!t.next_is_start, "step {k}");
    }
    assert_eq!(t.step_in_trial, 600);
    t.advance(&ep(0.5, 0.25));
    assert!(t.next_is_start && t.step_in_trial == 0);
    assert_eq!(t.successes, 1);
}
