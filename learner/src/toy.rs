//! A toy joint-space plant and trial protocol that produce realistic learner inputs for
//! tests and benchmarks (not the paper's plant: that is the `models` crate).
//!
//! Each joint is a unit-inertia-free PD system, qdd = 8000 (EP - q) - 400 qd, integrated
//! with implicit damping at 0.01 s (stable, overdamped); the gaze is fixed; a trial ends
//! with reward 1 when the posture is within 0.12 rad of a target posture, or after 600
//! steps; every trial starts from a pseudo-random posture.

use crate::rng::Xoshiro256;
use crate::{LearnerConfig, StepInput, StepOutput};

/// The toy plant and protocol state.
#[derive(Clone, Debug)]
pub struct ToyTask {
    /// Joint angles (shoulder, elbow), rad.
    pub q: [f64; 2],
    /// Joint velocities, rad/s.
    pub qd: [f64; 2],
    /// Target posture, rad.
    pub target: [f64; 2],
    /// Steps into the current trial.
    pub step_in_trial: u32,
    /// Whether the next learner step starts a trial.
    pub next_is_start: bool,
    /// Whether the last step was rewarded (the trial ends after the learner has seen it).
    pub rewarded: bool,
    /// Trials finished with a reward.
    pub successes: u32,
    lo: [f64; 2],
    hi: [f64; 2],
    rng: Xoshiro256,
    /// Ability fed to the learner.
    pub ability: f64,
}

impl ToyTask {
    /// A task over the configuration's joint ranges.
    pub fn new(cfg: &LearnerConfig, seed: u64, ability: f64) -> Self {
        let mut t = ToyTask {
            q: [0.0; 2],
            qd: [0.0; 2],
            target: [
                cfg.shoulder_min + 0.6 * (cfg.shoulder_max - cfg.shoulder_min),
                cfg.elbow_min + 0.7 * (cfg.elbow_max - cfg.elbow_min),
            ],
            step_in_trial: 0,
            next_is_start: true,
            rewarded: false,
            successes: 0,
            lo: [cfg.shoulder_min, cfg.elbow_min],
            hi: [cfg.shoulder_max, cfg.elbow_max],
            rng: Xoshiro256::seed_from_u64(seed),
            ability,
        };
        t.new_trial();
        t
    }

    fn new_trial(&mut self) {
        for k in 0..2 {
            self.q[k] = self.lo[k] + self.rng.uniform01() * (self.hi[k] - self.lo[k]);
            self.qd[k] = 0.0;
        }
        self.step_in_trial = 0;
        self.next_is_start = true;
        self.rewarded = false;
    }

    /// The learner input for the current state.
    pub fn input(&self, learning: bool) -> StepInput {
        StepInput {
            shoulder: self.q[0],
            elbow: self.q[1],
            gaze_pan: 0.1,
            gaze_tilt: -0.6,
            reward: if self.rewarded { 1.0 } else { 0.0 },
            trial_start: self.next_is_start,
            ability: self.ability,
            learning,
        }
    }

    /// Advance the plant by 0.01 s with the learner's EP (call after each learner step).
    pub fn advance(&mut self, out: &StepOutput) {
        if self.rewarded || self.step_in_trial >= 600 {
            self.new_trial();
            return;
        }
        self.next_is_start = false;
        let dt = 0.01;
        let ep = [out.ep_shoulder, out.ep_elbow];
        for k in 0..2 {
            self.qd[k] = (self.qd[k] + dt * 8000.0 * (ep[k] - self.q[k])) / (1.0 + dt * 400.0);
            self.q[k] = (self.q[k] + dt * self.qd[k]).clamp(self.lo[k], self.hi[k]);
        }
        self.step_in_trial += 1;
        let d = ((self.q[0] - self.target[0]).powi(2) + (self.q[1] - self.target[1]).powi(2)).sqrt();
        if d < 0.12 {
            self.rewarded = true;
            self.successes += 1;
        }
    }
}
