//! [`Learner`]: one actor-critic step in the order of docs/design.md "Inside one learner step".

use crate::actor::{activations, coefficients, gaussian_code};
use crate::critic::{surprise, Critic};
use crate::dense::DenseActor;
use crate::dual::DualActor;
use crate::maps::{encode, readout, Axis, INPUTS, INTERVALS, STRIDE, UNITS, X_FLOOR};
use crate::noise::{blend, NoiseGenerator};
use crate::sparse::SparseActor;
use crate::{LearnerConfig, LearnerError};

/// Inputs of one learner step. Angles in radians.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepInput {
    /// Shoulder joint angle J (proprioception), rad.
    pub shoulder: f64,
    /// Elbow joint angle, rad.
    pub elbow: f64,
    /// Gaze pan angle, rad.
    pub gaze_pan: f64,
    /// Gaze tilt angle, rad.
    pub gaze_tilt: f64,
    /// Reward r_t (the paper's rewards are 0 or 1).
    pub reward: f64,
    /// First step of a trial: traces are zeroed and the surprise is 0.
    pub trial_start: bool,
    /// Ability A of eq. 3, in [0, 1].
    pub ability: f64,
    /// Whether the learner learns this step. False freezes every weight and trace: the
    /// step computes its outputs (and draws its noise) from the learned state and changes
    /// nothing else, not even on a trial start.
    pub learning: bool,
}

/// Outputs of one learner step. Angles in radians.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepOutput {
    /// Noisy EP_n for the shoulder muscle (clamped to the shoulder range), rad.
    pub ep_shoulder: f64,
    /// Noisy EP_n for the elbow muscle (clamped to the elbow range), rad.
    pub ep_elbow: f64,
    /// The actor's desired EP_d, shoulder, rad.
    pub ep_desired_shoulder: f64,
    /// The actor's desired EP_d, elbow, rad.
    pub ep_desired_elbow: f64,
    /// Critic value v_t.
    pub value: f64,
    /// Surprise (TD error) s_t.
    pub surprise: f64,
}

/// Replacements for a step's activations and/or noisy EP, to run two learners in open
/// loop on the same actions (see the fast-vs-dense test).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct OpenLoop<'a> {
    /// Use these 441 output activations instead of the actor's own (EP_d is read out from them).
    pub activations: Option<&'a [f64]>,
    /// Use this noisy EP (grid units, clamped to the ranges) instead of eq. 3's.
    pub ep_noisy_grid: Option<[f64; 2]>,
}

/// Internals of the last step, for tests, open-loop runs and diagnostics.
#[derive(Clone, Debug, PartialEq)]
pub struct StepDetail {
    /// Output activations a_j (441).
    pub activations: Vec<f64>,
    /// EP_d in grid units.
    pub ep_desired_grid: [f64; 2],
    /// EP_n in grid units (after clamping).
    pub ep_noisy_grid: [f64; 2],
    /// N_t of eq. 3 in grid units.
    pub noise: [f64; 2],
    /// Number of non-zero inputs x_i.
    pub active_inputs: usize,
}

#[derive(Clone, Debug, PartialEq)]
pub(crate) enum Actor {
    Dense(DenseActor),
    Sparse(SparseActor),
    /// Eq. 6 with two traces (`actor_trace_sign` 1).
    Dual(DualActor),
}

/// The reaching learner: actor (882 -> 441), critic (441 -> 1), noise generator.
#[derive(Clone, Debug)]
pub struct Learner {
    pub(crate) cfg: LearnerConfig,
    pub(crate) t: u64,
    pub(crate) prev_value: f64,
    pub(crate) out: StepOutput,
    pub(crate) noise: NoiseGenerator,
    pub(crate) critic: Critic,
    pub(crate) actor: Actor,
    // derived from cfg
    axes: [Axis; 4],
    decay32: f32,
    decay64: f64,
    // scratch, fully rewritten by every step
    x: Vec<f32>,
    active: Vec<u32>,
    y: Vec<f32>,
    ya: Vec<f32>,
    a_ep: Vec<f64>,
    c: Vec<f32>,
    /// The dual reading's second coefficient vector (e_ns's while `c` holds e_ps's).
    c_ns: Vec<f32>,
    detail: StepDetail,
}

fn check_finite(field: &'static str, v: f64) -> Result<(), LearnerError> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(LearnerError::InvalidInput { field, value: v, reason: "is not finite" })
    }
}

impl Learner {
    /// A fresh learner (validates `cfg`).
    pub fn new(cfg: LearnerConfig) -> Result<Self, LearnerError> {
        cfg.validate()?;
        let w0 = (cfg.actor_weight_start as f32) + 0.0; // + 0.0 turns -0 into +0
        let actor = if cfg.actor_trace_sign == 1 {
            Actor::Dual(DualActor::new(w0))
        } else if cfg.dense_updates {
            Actor::Dense(DenseActor::new(w0))
        } else {
            Actor::Sparse(SparseActor::new(w0))
        };
        let axes = [
            Axis { min: cfg.shoulder_min, max: cfg.shoulder_max },
            Axis { min: cfg.elbow_min, max: cfg.elbow_max },
            Axis { min: cfg.pan_min, max: cfg.pan_max },
            Axis { min: cfg.tilt_min, max: cfg.tilt_max },
        ];
        let decay64 = cfg.gamma * cfg.lambda;
        let out = Self::initial_outputs(&cfg, &axes);
        Ok(Learner {
            t: 0,
            prev_value: 0.0,
            out,
            noise: NoiseGenerator::new(cfg.seed),
            critic: Critic::new(cfg.critic_weight_start),
            actor,
            axes,
            decay32: decay64 as f32,
            decay64,
            x: vec![0.0; INPUTS],
            active: Vec::with_capacity(INPUTS),
            y: vec![0.0; STRIDE],
            ya: vec![0.0; STRIDE],
            a_ep: vec![0.0; UNITS],
            c: vec![0.0; STRIDE],
            c_ns: vec![0.0; STRIDE],
            detail: StepDetail {
                activations: vec![0.0; UNITS],
                ep_desired_grid: [INTERVALS / 2.0; 2],
                ep_noisy_grid: [INTERVALS / 2.0; 2],
                noise: [0.0; 2],
                active_inputs: 0,
            },
            cfg,
        })
    }

    /// Outputs before the first step: EP_n = EP_d = the centre of the joint ranges (what
    /// the initial, uniform actor weights read out), or the clamp values when
    /// `clamp_desired`; value and surprise 0.
    fn initial_outputs(cfg: &LearnerConfig, axes: &[Axis; 4]) -> StepOutput {
        let (s, e) = if cfg.clamp_desired {
            (cfg.clamp_shoulder, cfg.clamp_elbow)
        } else {
            (axes[0].from_grid(INTERVALS / 2.0), axes[1].from_grid(INTERVALS / 2.0))
        };
        StepOutput {
            ep_shoulder: s,
            ep_elbow: e,
            ep_desired_shoulder: s,
            ep_desired_elbow: e,
            value: 0.0,
            surprise: 0.0,
        }
    }

    /// The configuration.
    pub fn config(&self) -> &LearnerConfig {
        &self.cfg
    }

    /// Back to the state of a fresh `Learner::new(config)`.
    pub fn reset(&mut self) {
        *self = Learner::new(self.cfg.clone()).expect("a validated configuration stays valid");
    }

    /// The outputs of the last step (see `initial_outputs` for before the first step).
    pub fn outputs(&self) -> StepOutput {
        self.out
    }

    /// Number of learning steps (`learning` true) since creation or reset: the clock of
    /// the actor's lazy updates. Steps with learning off do not count.
    pub fn steps(&self) -> u64 {
        self.t
    }

    /// Internals of the last step.
    pub fn last_step(&self) -> &StepDetail {
        &self.detail
    }

    /// One learner step (docs/design.md "Inside one learner step"). A non-finite input or an
    /// ability outside [0, 1] returns an error and leaves the state unchanged.
    pub fn step(&mut self, input: &StepInput) -> Result<StepOutput, LearnerError> {
        self.step_open_loop(input, &OpenLoop::default())
    }

    /// [`Learner::step`] with the activations and/or the noisy EP replaced (open loop).
    pub fn step_open_loop(&mut self, input: &StepInput, ol: &OpenLoop) -> Result<StepOutput, LearnerError> {
        check_finite("shoulder", input.shoulder)?;
        check_finite("elbow", input.elbow)?;
        check_finite("gaze_pan", input.gaze_pan)?;
        check_finite("gaze_tilt", input.gaze_tilt)?;
        check_finite("reward", input.reward)?;
        check_finite("ability", input.ability)?;
        if !(0.0..=1.0).contains(&input.ability) {
            return Err(LearnerError::InvalidInput {
                field: "ability",
                value: input.ability,
                reason: "must lie in [0, 1]",
            });
        }
        if let Some(a) = ol.activations {
            if a.len() != UNITS || a.iter().any(|v| !v.is_finite() || *v < 0.0) {
                return Err(LearnerError::InvalidInput {
                    field: "activations",
                    value: a.len() as f64,
                    reason: "must be 441 finite, non-negative values",
                });
            }
        }
        if let Some(p) = ol.ep_noisy_grid {
            check_finite("ep_noisy_grid", p[0])?;
            check_finite("ep_noisy_grid", p[1])?;
        }
        let cfg = &self.cfg;

        // 1. Encode x_t; on a trial start zero every trace first.
        let j_grid = [self.axes[0].to_grid(input.shoulder), self.axes[1].to_grid(input.elbow)];
        let gaze_grid = [self.axes[2].to_grid(input.gaze_pan), self.axes[3].to_grid(input.gaze_tilt)];
        let floor = cfg.input_cutoff.max(X_FLOOR);
        self.active.clear();
        encode(j_grid[0], j_grid[1], floor, &mut self.x[..UNITS], 0, &mut self.active);
        if cfg.gaze_input {
            encode(gaze_grid[0], gaze_grid[1], floor, &mut self.x[UNITS..], UNITS, &mut self.active);
        } else {
            self.x[UNITS..].fill(0.0);
        }
        // Steps with learning off leave weights and traces as they are (docs/design.md
        // 2.2): no trace zeroing, no updates, and the actor's clock `t` stands still.
        let learn = input.learning;
        if learn {
            self.t += 1;
        }
        let t = self.t;
        if input.trial_start && learn {
            self.critic.zero_traces();
        }

        // 2. v_t.
        let v = self.critic.value(&self.x[..UNITS], &self.active);
        // 3. s_t (eq. 4).
        let s = surprise(input.trial_start, input.reward, v, self.prev_value, cfg.gamma);
        // 4. Weight updates with the previous step's traces (eqs. 5, 6), and the actor's
        //    input sums of step 5 in the same pass.
        let coef = cfg.eta * s;
        match &mut self.actor {
            Actor::Dense(d) if learn => {
                self.critic.update_weights(coef);
                let c32 = crate::traces::coef32(coef);
                d.forward(&self.x, input.trial_start, c32, self.decay32, &mut self.y)
            }
            Actor::Sparse(sp) if learn => {
                self.critic.update_weights(coef);
                sp.forward(t, &self.x, &self.active, input.trial_start, coef, self.decay32, &mut self.y)
            }
            Actor::Dual(d) if learn => {
                self.critic.update_weights(coef);
                let c32 = crate::traces::coef32(coef);
                d.forward(&self.x, input.trial_start, c32, s >= 0.0, self.decay32, &mut self.y)
            }
            Actor::Dual(d) => d.forward_frozen(&self.x, &mut self.y),
            Actor::Dense(d) => d.forward_frozen(&self.x, &mut self.y),
            Actor::Sparse(sp) => sp.forward_frozen(t, &self.x, &self.active, self.decay32, &mut self.y),
        }

        // 5. a_t, EP_d (or the clamp), noise (eq. 3), EP_n clamped to the ranges.
        let a = &mut self.detail.activations;
        if let Some(given) = ol.activations {
            a.copy_from_slice(given);
        } else if cfg.clamp_desired {
            let cg = [self.axes[0].to_grid(cfg.clamp_shoulder), self.axes[1].to_grid(cfg.clamp_elbow)];
            gaussian_code(cg, a);
        } else {
            activations(&self.y, &mut self.ya, a);
        }
        let (ep_d_grid, ep_d_rad) = if cfg.clamp_desired && ol.activations.is_none() {
            let cg = [self.axes[0].to_grid(cfg.clamp_shoulder), self.axes[1].to_grid(cfg.clamp_elbow)];
            (cg, [cfg.clamp_shoulder, cfg.clamp_elbow])
        } else {
            match readout(a) {
                Some(g) => (g, [self.axes[0].from_grid(g[0]), self.axes[1].from_grid(g[1])]),
                None => (j_grid, [input.shoulder, input.elbow]),
            }
        };
        let reading = crate::noise::NoiseReading::from_index(cfg.noise_buffer).expect("validated noise_buffer");
        let mut n = self.noise.next_reading(cfg.sigma, cfg.noise_max, reading);
        if !input.learning && !cfg.clamp_desired && cfg.eval_noise_scale != 1.0 {
            n = [n[0] * cfg.eval_noise_scale, n[1] * cfg.eval_noise_scale];
        }
        let mut ep_n = ol.ep_noisy_grid.unwrap_or_else(|| blend(ep_d_grid, j_grid, n, input.ability));
        for g in &mut ep_n {
            *g = g.clamp(0.0, INTERVALS);
        }

        // 6. Traces with x_t, a_t, s_t and the pseudo-activation of EP_n (eqs. 5, 6), when
        //    learning.
        if learn {
            gaussian_code(ep_n, &mut self.a_ep);
            match &mut self.actor {
                Actor::Dual(d) => {
                    // both forms, whatever the sign of s_t
                    coefficients(1.0, &self.a_ep, a, &mut self.c);
                    coefficients(-1.0, &self.a_ep, a, &mut self.c_ns);
                    d.record(&self.x, &self.c, &self.c_ns);
                }
                actor => {
                    coefficients(s, &self.a_ep, a, &mut self.c);
                    match actor {
                        Actor::Dense(d) => d.record(&self.x, &self.c),
                        Actor::Sparse(sp) => sp.record(t, &self.x, &self.active, &self.c, self.decay32),
                        Actor::Dual(_) => unreachable!("handled above"),
                    }
                }
            }
            self.critic.update_traces(&self.x[..UNITS], self.decay64);
        }

        // 7. Outputs.
        self.prev_value = v;
        self.detail.ep_desired_grid = ep_d_grid;
        self.detail.ep_noisy_grid = ep_n;
        self.detail.noise = n;
        self.detail.active_inputs = self.active.len();
        self.out = StepOutput {
            ep_shoulder: self.axes[0].from_grid(ep_n[0]),
            ep_elbow: self.axes[1].from_grid(ep_n[1]),
            ep_desired_shoulder: ep_d_rad[0],
            ep_desired_elbow: ep_d_rad[1],
            value: v,
            surprise: s,
        };
        Ok(self.out)
    }

    /// Actor weight w_ji (output unit j < 441, input i < 882: arm map 0..441, gaze map 441..882).
    pub fn actor_weight(&self, j: usize, i: usize) -> f64 {
        assert!(j < UNITS && i < INPUTS, "actor_weight({j}, {i}) out of range");
        match &self.actor {
            Actor::Dense(d) => d.weight(j, i) as f64,
            Actor::Dual(d) => d.weight(j, i) as f64,
            Actor::Sparse(s) => s.weight(j, i, self.t, self.decay32) as f64,
        }
    }

    /// The dual reading's two traces (e^ps, e^ns) of w_ji as left by the last step (`None`:
    /// another reading).
    pub fn actor_traces_dual(&self, j: usize, i: usize) -> Option<(f64, f64)> {
        match &self.actor {
            Actor::Dual(d) => {
                let (p, n) = d.traces_of(j, i, self.decay32);
                Some((p as f64, n as f64))
            }
            _ => None,
        }
    }

    /// Actor eligibility trace e_ji as left by the last step (the dual reading: e^ps).
    pub fn actor_trace(&self, j: usize, i: usize) -> f64 {
        assert!(j < UNITS && i < INPUTS, "actor_trace({j}, {i}) out of range");
        match &self.actor {
            Actor::Dense(d) => d.trace(j, i, self.decay32) as f64,
            // the trace the next positive surprise would use
            Actor::Dual(d) => d.traces_of(j, i, self.decay32).0 as f64,
            Actor::Sparse(s) => s.trace(j, i, self.t, self.decay32) as f64,
        }
    }

    /// All actor weights, input-major: `[i * 441 + j]`.
    pub fn actor_weights(&self) -> Vec<f32> {
        let w = match &self.actor {
            Actor::Dense(d) => d.w.clone(),
            Actor::Dual(d) => d.w.clone(),
            Actor::Sparse(s) => s.snapshot(self.t, self.decay32).0,
        };
        unpad(&w)
    }

    /// All actor traces as left by the last step, input-major: `[i * 441 + j]`.
    pub fn actor_traces(&self) -> Vec<f32> {
        let e = match &self.actor {
            Actor::Dense(d) => d.traces(self.decay32),
            Actor::Dual(d) => d.traces_ps(self.decay32),
            Actor::Sparse(s) => s.snapshot(self.t, self.decay32).1,
        };
        unpad(&e)
    }

    /// Critic weights w_i (441, arm map).
    pub fn critic_weights(&self) -> &[f64] {
        &self.critic.w
    }

    /// Critic traces e_i (441) as left by the last step.
    pub fn critic_traces(&self) -> &[f64] {
        &self.critic.e
    }

    /// The input vector x_t of the last step (882: arm map, then gaze map).
    pub fn inputs(&self) -> &[f32] {
        &self.x
    }
}

fn unpad(m: &[f32]) -> Vec<f32> {
    let mut out = Vec::with_capacity(INPUTS * UNITS);
    for r in m.chunks_exact(STRIDE) {
        out.extend_from_slice(&r[..UNITS]);
    }
    out
}
