//! The rapier3d plant: arm, hand, cup, PD muscles, exact touch tests and the eye.
//!
//! - this file: [`ArmPlant`], its construction, its step (muscles, substeps, touches, gaze)
//!   and its outputs;
//! - [`world`]: the rapier world it simulates (bodies, colliders, joints) and its one rapier
//!   step;
//! - [`touches`]: the exact touch tests on the world (which part touches the cup or the
//!   handle), and the pass-through of a start inside them;
//! - [`substeps`]: the arm's parts and speeds as the impact rule ([`crate::impact`]) sees them;
//! - [`state`]: what is saved and restored (clone, reset, `to_bytes` / `from_bytes`);
//! - [`diagnostics`]: read-outs and test hooks for analyses and tests.

mod diagnostics;
mod state;
mod substeps;
mod touches;
mod world;

use crate::eye::{Eye, Gaze};
use crate::step::StepPlan;
use crate::{ArmConfig, ArmOutputs, Joint, ModelError, ELBOW_MAX, ELBOW_MIN, RING_FINGER, SHOULDER_MAX, SHOULDER_MIN};
use rapier3d::prelude::*;
use std::sync::Arc;
use world::{build_world, new_pipeline, Handles, World};

/// Plant state outside rapier.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
struct Extra {
    pub gaze: Gaze,
    pub handle_contact: bool,
    pub cup_contact: bool,
    pub handle_touch: Option<crate::HandTouch>,
    /// The arm started inside the cup or the handle and passes through them until it is
    /// clear of both (their contacts are off meanwhile; see `ArmPlant::new`).
    pub ghost: bool,
}

/// The divergence guard's margin beyond a joint's range, rad (the joint limits hold the
/// arm to within a few mrad of its range; see `ArmPlant::step`).
pub const DIVERGED_BEYOND_LIMIT: f64 = 0.5;
/// The divergence guard's speed bound, rad/s (about 8 x the PD arm's fastest motion).
pub const DIVERGED_SPEED: f64 = 500.0;

/// The plant: a rapier3d multibody arm (shoulder and elbow about z) with a hand, the cup
/// with its handle, two PD muscles and the eye with its foveation reflex.
///
/// Muscles: T = Kp (EP - q) - Kd q̇ per joint, realised as the multibody joint spring
/// (stiffness Kp, rest EP, set every step) plus the multibody's per-DOF damping Kd; rapier
/// integrates both implicitly (backward Euler in the generalized coordinates), which is
/// stable at 0.01 s. EPs are clamped to the joint ranges; joint limits are on.
///
/// Substeps (`ArmConfig::substeps`) are rapier steps of 0.01 / substeps s with one solver
/// iteration each; touches are tested after each. Measured max angle error vs the exact
/// 2-link reference ([`crate::analytic::AnalyticArm`], RK4 at 1e-5 s) over 5 s of an EP random
/// walk (`cargo run --release -p reach-models --example accuracy`): 1 substep 0.0130 rad,
/// 2: 0.0067, 4: 0.0034, 8: 0.0017 (first order in dt, the backward-Euler lag; against the
/// discrete backward-Euler recursion the plant matches to 3e-7 rad). A 0.5 rad EP step lags the
/// closed-form response by at most 0.017 rad (3.4 %) with 1 substep. Default 1: under a
/// degree, a tenth of the learner's map spacing (9 and 8 deg), at the per-step budget.
pub struct ArmPlant {
    cfg: ArmConfig,
    /// The configuration the physics runs ([`ArmConfig::simulated`]: `cfg` itself, or its
    /// mirror image).
    sim: ArmConfig,
    world: World,
    pipeline: PhysicsPipeline,
    extra: Extra,
    initial_world: Arc<World>,
    initial_extra: Extra,
    h: Arc<Handles>,
    eye: Eye,
    /// Diagnostics: the physics substeps of the last `step` call (summed over its physics
    /// steps); not part of the state.
    last_substeps: u32,
}

impl ArmPlant {
    /// Builds the plant at rest at the start posture (`shoulder_start`, `elbow_start`),
    /// gaze on `gaze_start_target`; outputs are valid immediately.
    pub fn new(cfg: &ArmConfig) -> Result<Self, ModelError> {
        Self::build(cfg, None)
    }

    /// For tests and analysis: a plant whose joint `locked` is welded (a fixed multibody
    /// joint) at its start angle, so the other joint moves as an exact 1-DOF system.
    /// Everything else is as in [`Self::new`].
    pub fn new_single_joint(cfg: &ArmConfig, locked: Joint) -> Result<Self, ModelError> {
        Self::build(cfg, Some(locked))
    }

    fn build(cfg: &ArmConfig, lock: Option<Joint>) -> Result<Self, ModelError> {
        cfg.validate()?;
        let sim = cfg.simulated();
        let (world, h) = build_world(&sim, lock);
        let eye = Eye::of(&sim);
        let extra = Extra {
            gaze: Gaze::start(&sim),
            handle_contact: false,
            cup_contact: false,
            handle_touch: None,
            ghost: false,
        };
        let initial_world = Arc::new(world.clone());
        let mut plant = Self {
            cfg: cfg.clone(),
            sim,
            world,
            pipeline: new_pipeline(),
            extra,
            initial_world,
            initial_extra: extra,
            h: Arc::new(h),
            eye,
            last_substeps: 0,
        };
        // The start posture's test uses every part of the arm, whatever `cup_contact_parts`.
        let (hc, cc) = plant.touches(true);
        plant.extra.handle_contact = hc;
        plant.extra.cup_contact = cc;
        if hc {
            plant.extra.handle_touch = plant.handle_touch();
        }
        // A start posture inside the cup or the handle cannot be pushed out gently: the
        // solver would launch the arm at whatever speed resolves the overlap in one step
        // (130-220 rad/s seen). Such an arm passes through both until it is clear of them.
        // The protocol never starts there (a posture that touches the cup or the handle at
        // initialization is invalid), but any controller of the FMU may.
        if plant.overlaps_cup_or_handle() {
            plant.set_ghost(true);
            plant.initial_world = Arc::new(plant.world.clone());
        }
        plant.initial_extra = plant.extra;
        Ok(plant)
    }

    /// The configuration this plant was built from.
    pub fn config(&self) -> &ArmConfig {
        &self.cfg
    }

    /// Advances the plant by `h` seconds with the muscles' EPs (rad, clamped to the joint
    /// ranges): `ceil(h / 0.01 - 1e-9)` equal physics steps (each of `substeps` rapier steps),
    /// one foveation-reflex update per physics step. Non-finite EPs or a bad `h` give an error
    /// and leave the state unchanged.
    pub fn step(&mut self, ep_shoulder: f64, ep_elbow: f64, h: f64) -> Result<(), ModelError> {
        let plan = StepPlan::new(ep_shoulder, ep_elbow, h)?;
        let (eps, epe) = (plan.ep_shoulder, plan.ep_elbow);
        let limited = (self.cfg.muscle_torque_max > 0.0 || self.cfg.joint_friction > 0.0) && self.cfg.kp > 0.0;
        self.set_muscles(eps, epe);
        let (mut hc, mut cc) = (false, false);
        let mut touch = None;
        let all_parts = self.cfg.cup_contact_parts == 0;
        self.last_substeps = 0;
        for _ in 0..plan.steps {
            let sub = self.substeps_for(eps, epe, plan.dt);
            self.last_substeps += sub as u32;
            self.world.params.dt = (plan.dt / sub as f64) as f32;
            for _ in 0..sub {
                if limited {
                    self.set_muscles(eps, epe);
                }
                self.world.step(&mut self.pipeline);
                let (a, b) = self.touches(all_parts);
                if a && !hc {
                    touch = self.handle_touch();
                }
                hc |= a;
                cc |= b;
            }
            if self.extra.ghost && !self.overlaps_cup_or_handle() {
                self.set_ghost(false);
            }
            self.extra.gaze.step(&mut self.eye);
        }
        self.extra.handle_contact = hc;
        self.extra.cup_contact = cc;
        self.extra.handle_touch = touch;
        self.check_diverged()
    }

    /// The divergence guard: rapier's one-iteration solver can blow up after a large EP
    /// jump (seen: the mirrored world with `hand_scale` 1.3, the arm driven at 24 rad/s into
    /// the cup by a 1.3 rad EP step, reaches joint angles of 1e5 rad two steps later; with
    /// `substeps` 2 it stays stable; EP sinusoids 1.3 rad from the start posture do it too,
    /// fmu-host/tests/memory.rs). The PD arm cannot physically exceed about
    /// Kp / Kd x range = 63 rad/s, and its joint limits hold it within its ranges, so a
    /// state beyond either bound by a wide margin is a numerical failure, reported instead
    /// of passed on as outputs.
    fn check_diverged(&self) -> Result<(), ModelError> {
        let (shoulder, elbow, shoulder_velocity, elbow_velocity) = self.joint_state();
        let out = |q: f64, lo: f64, hi: f64| !(q >= lo - DIVERGED_BEYOND_LIMIT && q <= hi + DIVERGED_BEYOND_LIMIT);
        let fast = |v: f64| v.is_nan() || v.abs() > DIVERGED_SPEED;
        if out(shoulder, SHOULDER_MIN, SHOULDER_MAX)
            || out(elbow, ELBOW_MIN, ELBOW_MAX)
            || fast(shoulder_velocity)
            || fast(elbow_velocity)
        {
            return Err(ModelError::Diverged { shoulder, elbow, shoulder_velocity, elbow_velocity });
        }
        Ok(())
    }

    /// Sets the muscles' springs to the EPs. With `joint_friction` or `muscle_torque_max`
    /// the spring's rest angle is moved, from the joint angle q at the start of the physics
    /// step: the offset d = EP - q shrinks by `joint_friction / kp` towards 0 (Coulomb friction
    /// against the muscle's elastic drive: |kp d| below the friction torque holds the joint),
    /// then is clamped to `muscle_torque_max / kp` (the elastic term's limit).
    fn set_muscles(&mut self, mut eps: f64, mut epe: f64) {
        let kp = self.cfg.kp as f32;
        if (self.cfg.muscle_torque_max > 0.0 || self.cfg.joint_friction > 0.0) && self.cfg.kp > 0.0 {
            let dead = self.cfg.joint_friction / self.cfg.kp;
            let cap =
                if self.cfg.muscle_torque_max > 0.0 { self.cfg.muscle_torque_max / self.cfg.kp } else { f64::INFINITY };
            let (s, e) = self.joint_angles();
            let shape = |ep: f64, q: f64| {
                let d = ep - q;
                q + d.signum() * (d.abs() - dead).max(0.0).min(cap)
            };
            eps = shape(eps, s);
            epe = shape(epe, e);
        }
        let mbj = &mut self.world.multibody_joints;
        if let Some((mb, id)) = mbj.get_mut(self.h.shoulder_joint) {
            if let Some(l) = mb.link_mut(id) {
                l.joint.set_spring(3, kp, eps as f32);
            }
        }
        if let Some((mb, id)) = mbj.get_mut(self.h.elbow_joint) {
            if let Some(l) = mb.link_mut(id) {
                l.joint.set_spring(3, kp, epe as f32);
            }
        }
    }

    /// The two controlled joint angles (rad) as the multibody holds them.
    fn joint_angles(&self) -> (f64, f64) {
        let (s, e, _, _) = self.joint_state();
        (s, e)
    }

    /// The controlled joints' angles (rad) and velocities (rad/s) as the multibody holds
    /// them: (shoulder, elbow, shoulder velocity, elbow velocity).
    fn joint_state(&self) -> (f64, f64, f64, f64) {
        let w = &self.world;
        let (mut s, mut e, mut vs, mut ve) = (0.0, 0.0, 0.0, 0.0);
        if let Some((mb, _)) = w.multibody_joints.get(self.h.shoulder_joint) {
            if let Some(l) = mb.link(self.h.shoulder_link) {
                s = l.joint().coords()[3] as f64;
            }
            if let Some(l) = mb.link(self.h.elbow_link) {
                e = l.joint().coords()[3] as f64;
            }
            let v = mb.generalized_velocity();
            let n = v.len();
            match self.h.locked {
                None if n > self.h.elbow_dof.max(self.h.shoulder_dof) => {
                    vs = v[self.h.shoulder_dof] as f64;
                    ve = v[self.h.elbow_dof] as f64;
                }
                Some((Joint::Shoulder, q)) if n > self.h.elbow_dof => {
                    s = q;
                    ve = v[self.h.elbow_dof] as f64;
                }
                Some((Joint::Elbow, q)) if n > self.h.shoulder_dof => {
                    e = q;
                    vs = v[self.h.shoulder_dof] as f64;
                }
                _ => {}
            }
        }
        (s, e, vs, ve)
    }

    /// The current outputs.
    pub fn outputs(&self) -> ArmOutputs {
        let w = &self.world;
        let (s, e, vs, ve) = self.joint_state();
        let hand = self.sim.hand();
        let tip = match self.h.ring {
            Some((r, y)) => {
                w.bodies[r].position().transform_point(Vector::new(hand.finger_length as f32, y as f32, 0.0))
            }
            None => w.bodies[self.h.forearm].position().transform_point(Vector::new(
                (self.sim.forearm_length + hand.length()) as f32,
                hand.finger_offsets[RING_FINGER] as f32,
                0.0,
            )),
        };
        // With `mirror` the physics runs the reflected world: reflect x and the pan back.
        let (tip_x, pan) =
            if self.cfg.mirror { (-tip.x as f64, -self.extra.gaze.pan) } else { (tip.x as f64, self.extra.gaze.pan) };
        ArmOutputs {
            shoulder: s,
            elbow: e,
            shoulder_velocity: vs,
            elbow_velocity: ve,
            gaze_pan: pan,
            gaze_tilt: self.extra.gaze.tilt,
            fingertip: [tip_x, tip.y as f64, tip.z as f64],
            handle_contact: self.extra.handle_contact,
            cup_contact: self.extra.cup_contact,
            handle_touch: self.extra.handle_touch,
        }
    }
}
