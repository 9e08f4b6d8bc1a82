//! The rapier3d plant: arm, hand, cup, PD muscles, exact touch tests and the eye.

use crate::config::*;
use crate::eye::{look_at, Eye};
use crate::framing::bincode_opts;
use crate::impact::{self, Footprint, Obstacle, Part, Pivot, PREDICTION_DISTANCE};
use bincode::Options as _;
use rapier3d::glamx::Quat;
use rapier3d::prelude::*;
use serde::{Deserialize, Serialize};

use std::sync::Arc;

/// The divergence guard's margin beyond a joint's range, rad (the joint limits hold the
/// arm to within a few mrad of its range; see `ArmPlant::step`).
pub const DIVERGED_BEYOND_LIMIT: f64 = 0.5;
/// The divergence guard's speed bound, rad/s (about 8 x the PD arm's fastest motion).
pub const DIVERGED_SPEED: f64 = 500.0;

/// Outputs of the plant after the last step (or at construction), world frame, SI, rad.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArmOutputs {
    /// Shoulder angle, rad (0 = upper arm along +x, CCW positive).
    pub shoulder: f64,
    /// Elbow angle, rad (0 = straight, CCW positive = flexion).
    pub elbow: f64,
    /// Shoulder angular velocity, rad/s.
    pub shoulder_velocity: f64,
    /// Elbow angular velocity, rad/s.
    pub elbow_velocity: f64,
    /// Gaze pan after the foveation reflex, rad (0 = along +y, positive = to the left).
    pub gaze_pan: f64,
    /// Gaze tilt (elevation), rad (negative = looking down).
    pub gaze_tilt: f64,
    /// Ring-finger tip, world frame, m.
    pub fingertip: [f64; 3],
    /// The hand (wrist, palm or a finger) intersected the handle after some physics
    /// (sub)step of the last `step` call.
    pub handle_contact: bool,
    /// Some part of the arm or hand intersected the cup body after some physics (sub)step of
    /// the last `step` call (at construction: the start posture intersects the cup).
    pub cup_contact: bool,
    /// When `handle_contact`: which hand part touched the handle first during the last
    /// `step` call (on its first (sub)step with a touch), else None.
    pub handle_touch: Option<HandTouch>,
}

/// A part of the hand, as `handle_touch` names it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum HandPart {
    /// The wrist sphere.
    Wrist,
    /// The palm box.
    Palm,
    /// A finger, by its index in [`FINGER_OFFSETS`] (0 index, 1 middle, 2 ring, 3 little).
    Finger(u8),
}

impl HandPart {
    /// The FMU's `handle_touch_part` code: 1 wrist, 2 palm, 3 index, 4 middle, 5 ring,
    /// 6 little (0 is "no touch").
    pub fn code(self) -> i32 {
        match self {
            HandPart::Wrist => 1,
            HandPart::Palm => 2,
            HandPart::Finger(k) => 3 + k as i32,
        }
    }

    /// The part's name (`wrist`, `palm`, `index`, `middle`, `ring`, `little`).
    pub fn name(self) -> &'static str {
        match self {
            HandPart::Wrist => "wrist",
            HandPart::Palm => "palm",
            HandPart::Finger(k) => ["index", "middle", "ring", "little"][k as usize & 3],
        }
    }

    /// The part of a `handle_touch_part` code (None for 0 or an unknown code).
    pub fn from_code(code: i32) -> Option<Self> {
        match code {
            1 => Some(HandPart::Wrist),
            2 => Some(HandPart::Palm),
            3..=6 => Some(HandPart::Finger((code - 3) as u8)),
            _ => None,
        }
    }
}

/// The first touch of the handle in a step: the part, and for a finger whether the contact
/// point (the handle centre projected onto the finger's axis) lies in the finger's distal
/// third (the paper's Fig. 6: "the tip of the fingers").
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct HandTouch {
    /// The part; when several touch on the same (sub)step, the deepest.
    pub part: HandPart,
    /// A finger touched with its distal third.
    pub fingertip: bool,
}

/// Everything rapier needs to continue the simulation (the pipeline itself holds only
/// scratch space and is recreated on clone / restore).
#[derive(Clone, Serialize, Deserialize)]
struct World {
    params: IntegrationParameters,
    islands: IslandManager,
    broad_phase: BroadPhaseBvh,
    narrow_phase: NarrowPhase,
    bodies: RigidBodySet,
    colliders: ColliderSet,
    impulse_joints: ImpulseJointSet,
    multibody_joints: MultibodyJointSet,
    soft_bodies: SoftBodySet,
    ccd: CCDSolver,
}

/// Plant state outside rapier.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
struct Extra {
    pan: f64,
    tilt: f64,
    gaze_settled: bool,
    handle_contact: bool,
    cup_contact: bool,
    handle_touch: Option<HandTouch>,
    /// The arm started inside the cup or the handle and passes through them until it is
    /// clear of both (their contacts are off meanwhile; see `ArmPlant::new`).
    ghost: bool,
}

/// Handles into the world (identical for every plant built from the same config).
#[derive(Clone, Debug)]
struct Handles {
    upper: RigidBodyHandle,
    forearm: RigidBodyHandle,
    /// The body carrying the ring finger and the finger's lateral offset in that body's frame
    /// (compliant hand), or None (rigid hand: the tip is on the forearm).
    ring: Option<(RigidBodyHandle, f64)>,
    shoulder_joint: MultibodyJointHandle,
    elbow_joint: MultibodyJointHandle,
    shoulder_link: usize,
    elbow_link: usize,
    shoulder_dof: usize,
    elbow_dof: usize,
    /// All arm and hand colliders (tested against the cup body).
    arm_colliders: Vec<ColliderHandle>,
    /// Wrist, palm and finger colliders (tested against the handle).
    hand_colliders: Vec<ColliderHandle>,
    cup: ColliderHandle,
    /// The handle's physical collider (a vertical capsule).
    handle: ColliderHandle,
    /// The handle sphere the touch tests use, and its world pose.
    handle_ball: Ball,
    handle_pose: Pose,
    /// Per arm collider (order of `arm_colliders`): the joints it moves with, for the
    /// impact rule.
    moves_with: Vec<MovesWith>,
    n_bodies: usize,
    n_colliders: usize,
    n_links: usize,
    /// A joint welded at its start angle ([`ArmPlant::new_single_joint`]).
    locked: Option<(Joint, f64)>,
}

/// Which joints an arm collider moves with (see `Handles::moves_with`): the shoulder
/// always, the elbow unless it is the upper arm, and a finger on a compliant joint that
/// joint (its body, whose origin is the joint, and its DOF index).
#[derive(Clone, Copy, Debug)]
struct MovesWith {
    elbow: bool,
    finger: Option<(RigidBodyHandle, usize)>,
}

/// One of the two controlled joints.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Joint {
    /// The shoulder (joint between the fixed base and the upper arm).
    Shoulder,
    /// The elbow (joint between the upper arm and the forearm).
    Elbow,
}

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

impl Clone for ArmPlant {
    fn clone(&self) -> Self {
        Self {
            cfg: self.cfg.clone(),
            sim: self.sim.clone(),
            world: self.world.clone(),
            pipeline: new_pipeline(),
            extra: self.extra,
            initial_world: self.initial_world.clone(),
            initial_extra: self.initial_extra,
            h: self.h.clone(),
            eye: self.eye.clone(),
            last_substeps: self.last_substeps,
        }
    }
}

fn new_pipeline() -> PhysicsPipeline {
    let mut p = PhysicsPipeline::new();
    p.counters.disable();
    p
}

const ARM_GROUP: Group = Group::GROUP_1;
const CUP_GROUP: Group = Group::GROUP_2;
const STATE_MAGIC: &[u8; 8] = b"REACHARM";
/// 2: the plant state gained the first handle touch and the ghost flag.
const STATE_VERSION: u32 = 2;

fn arm_groups() -> InteractionGroups {
    InteractionGroups::new(ARM_GROUP, CUP_GROUP, InteractionTestMode::And)
}
fn cup_groups() -> InteractionGroups {
    InteractionGroups::new(CUP_GROUP, ARM_GROUP, InteractionTestMode::And)
}

/// An arm link along the body's local x from x0 to x0 + len: collision shape = capsule around
/// that segment (rounded ends at the joints; rapier's contact manifolds for capsules are
/// exact, its cylinder manifolds are polygonal approximations that stop bodies millimetres
/// early), mass properties = the paper's solid cylinder of that radius and length.
fn link_collider(x0: f64, len: f64, radius: f64, mass: f64) -> Collider {
    arm_material(link_collider_shape(x0, len, radius, mass))
}

/// The arm's side of every contact material: friction and restitution 1, combined with the
/// cup's and handle's by multiplication (their rule wins, see `cup_material`), so a contact's
/// coefficients are exactly the cup's or handle's parameters.
fn arm_material(b: ColliderBuilder) -> Collider {
    b.friction(1.0).restitution(1.0).build()
}

/// The cup's or the handle's side of the contact material.
fn cup_material(b: ColliderBuilder, friction: f64, restitution: f64) -> ColliderBuilder {
    b.friction(friction as f32)
        .friction_combine_rule(CoefficientCombineRule::Multiply)
        .restitution(restitution as f32)
        .restitution_combine_rule(CoefficientCombineRule::Multiply)
}

fn link_collider_shape(x0: f64, len: f64, radius: f64, mass: f64) -> ColliderBuilder {
    let (r, l) = (radius, len);
    let ia = mass * r * r / 2.0;
    let it = mass * (3.0 * r * r + l * l) / 12.0;
    ColliderBuilder::capsule_from_endpoints(
        Vector::new(x0 as f32, 0.0, 0.0),
        Vector::new((x0 + len) as f32, 0.0, 0.0),
        radius as f32,
    )
    .mass_properties(MassProperties::new(
        Vector::new((x0 + len / 2.0) as f32, 0.0, 0.0),
        mass as f32,
        Vector::new(ia as f32, it as f32, it as f32),
    ))
    .collision_groups(arm_groups())
}

/// A finger capsule along local x from `x0` (base) to `x0 + finger_length` at lateral `y`.
fn finger_capsule(hand: &HandGeometry, x0: f64, y: f64) -> Collider {
    let (len, r) = (hand.finger_length, hand.finger_radius);
    arm_material(
        ColliderBuilder::capsule_x((len / 2.0 - r) as f32, r as f32)
            .translation(Vector::new((x0 + len / 2.0) as f32, y as f32, 0.0))
            .mass(FINGER_MASS as f32)
            .collision_groups(arm_groups()),
    )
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
        let eye =
            Eye::new(sim.eye_position, sim.cup_x, sim.cup_y, sim.cup_radius, sim.table_z, sim.table_z + sim.cup_height);
        let (pan, tilt) = look_at(sim.eye_position, sim.gaze_start_target);
        let extra = Extra {
            pan,
            tilt,
            gaze_settled: false,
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

    /// For the contact-speed test: rapier's continuous collision detection (its automatic
    /// CCD of fast dynamic bodies against fixed colliders, `max_ccd_substeps` 1, or none,
    /// 0) and its contact prediction distance, m.
    #[doc(hidden)]
    pub fn set_contact_options(&mut self, ccd: bool, prediction_distance: f64) {
        let w = &mut self.world;
        w.params.normalized_prediction_distance = prediction_distance as f32 / w.params.length_unit;
        w.params.max_ccd_substeps = ccd as usize;
    }

    /// For tests of the divergence guard: sets the controlled joints' velocities, rad/s (a
    /// state no step of the physics reaches).
    #[doc(hidden)]
    pub fn set_joint_velocities(&mut self, shoulder: f64, elbow: f64) {
        let (sd, ed) = (self.h.shoulder_dof, self.h.elbow_dof);
        if let Some((mb, _)) = self.world.multibody_joints.get_mut(self.h.shoulder_joint) {
            let mut v = mb.generalized_velocity_mut();
            if let Some(x) = v.get_mut(sd) {
                *x = shoulder as f32;
            }
            if let Some(x) = v.get_mut(ed) {
                *x = elbow as f32;
            }
        }
    }

    /// Diagnostics: how many physics substeps the last [`Self::step`] used (at least
    /// `substeps` per 0.01 s; more on impact steps, see [`crate::impact`]).
    pub fn last_substeps(&self) -> u32 {
        self.last_substeps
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
        if !ep_shoulder.is_finite() {
            return Err(ModelError::NonFiniteInput { name: "ep_shoulder", value: ep_shoulder });
        }
        if !ep_elbow.is_finite() {
            return Err(ModelError::NonFiniteInput { name: "ep_elbow", value: ep_elbow });
        }
        if !(h.is_finite() && h > 0.0 && h <= 1.0e4) {
            return Err(ModelError::InvalidStepSize(h));
        }
        let n = ((h / STEP - 1e-9).ceil() as usize).max(1);
        let (eps, epe) = (clamp_shoulder(ep_shoulder), clamp_elbow(ep_elbow));
        let limited = (self.cfg.muscle_torque_max > 0.0 || self.cfg.joint_friction > 0.0) && self.cfg.kp > 0.0;
        self.set_muscles(eps, epe);
        let (mut hc, mut cc) = (false, false);
        let mut touch = None;
        let all_parts = self.cfg.cup_contact_parts == 0;
        self.last_substeps = 0;
        for _ in 0..n {
            let sub = self.substeps_for(eps, epe, h / n as f64);
            self.last_substeps += sub as u32;
            self.world.params.dt = (h / n as f64 / sub as f64) as f32;
            for _ in 0..sub {
                if limited {
                    self.set_muscles(eps, epe);
                }
                let w = &mut self.world;
                self.pipeline.step(
                    Vector::ZERO,
                    &w.params,
                    &mut w.islands,
                    &mut w.broad_phase,
                    &mut w.narrow_phase,
                    &mut w.bodies,
                    &mut w.colliders,
                    &mut w.impulse_joints,
                    &mut w.multibody_joints,
                    &mut w.soft_bodies,
                    &mut w.ccd,
                    &(),
                    &(),
                );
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
            self.gaze_step();
        }
        self.extra.handle_contact = hc;
        self.extra.cup_contact = cc;
        self.extra.handle_touch = touch;
        self.check_diverged()
    }

    /// The substeps of one physics step of `dt` with the EPs `eps`, `epe` (clamped): at
    /// least `substeps`, more when a part could reach the cup or the handle or the arm
    /// presses against a joint limit ([`crate::impact`]), at most `max_substeps`.
    fn substeps_for(&self, eps: f64, epe: f64, dt: f64) -> usize {
        let base = self.cfg.substeps as usize;
        let max = self.cfg.max_substeps as usize;
        if max <= base || self.extra.ghost {
            return base;
        }
        let (s, e, vs, ve) = self.joint_state();
        let (kp, kd) = (self.cfg.kp, self.cfg.kd);
        let step = dt / base as f64;
        let ws = impact::joint_speed_bound(kp, kd, step, eps, s, vs);
        let we = impact::joint_speed_bound(kp, kd, step, epe, e, ve);
        // A quick bound first: the farthest arm point moving at every joint's speed.
        let hand = self.sim.hand();
        let r_fore = self.sim.forearm_length + hand.length() + hand.palm_half_width;
        let wf = self.finger_speed();
        let travel = dt
            * (ws * (self.sim.upper_arm_length + r_fore)
                + we * r_fore
                + wf * (hand.finger_length + hand.finger_radius));
        if travel <= impact::IMPACT_SUBSTEP_TRAVEL * base as f64 {
            return base;
        }
        // The arm touched the cup or the handle during the last step and moves slowly: then
        // no part of it can move fast towards either (see `impact::assess`); only the jam
        // rule can ask for substeps. (The common case near the cup, and the cheap one.)
        let touched = self.extra.cup_contact || self.extra.handle_contact;
        let now = dt
            * (vs.abs() * (self.sim.upper_arm_length + r_fore)
                + ve.abs() * r_fore
                + wf * (hand.finger_length + hand.finger_radius));
        if touched && now <= impact::IMPACT_SUBSTEP_TRAVEL * base as f64 {
            let jam = impact::near_limit(s, e, ws * dt, we * dt);
            return if jam { (base * impact::JAM_SUBSTEPS).clamp(base, max) } else { base };
        }
        let (parts, count) = self.impact_parts([ws, we], [vs.abs(), ve.abs()]);
        let a = impact::assess(step, &parts[..count], &self.obstacles());
        let needed = if a.touching && impact::near_limit(s, e, ws * dt, we * dt) {
            a.substeps.max(impact::JAM_SUBSTEPS)
        } else {
            a.substeps
        };
        (base * needed).clamp(base, max)
    }

    /// The fastest finger joint's speed, rad/s (0 for the rigid hand).
    fn finger_speed(&self) -> f64 {
        let Some((mb, _)) = self.world.multibody_joints.get(self.h.shoulder_joint) else { return 0.0 };
        let v = mb.generalized_velocity();
        self.h
            .moves_with
            .iter()
            .filter_map(|m| m.finger)
            .filter_map(|(_, d)| v.get(d))
            .fold(0.0, |a, x| a.max(x.abs() as f64))
    }

    /// The arm's parts as the impact rule sees them, with the joints' speed bounds (free:
    /// `free`, shoulder and elbow; touching an obstacle: `now`), and their number.
    fn impact_parts(&self, free: [f64; 2], now: [f64; 2]) -> ([Part; impact::MAX_PARTS], usize) {
        let w = &self.world;
        let at = |b: RigidBodyHandle| {
            let t = w.bodies[b].position().translation;
            [t.x as f64, t.y as f64]
        };
        let (shoulder, elbow) = (at(self.h.upper), at(self.h.forearm));
        let v = w.multibody_joints.get(self.h.shoulder_joint).map(|(mb, _)| mb.generalized_velocity());
        let pivot = |at, free_speed, speed| Some(Pivot { at, free_speed, speed });
        let mut parts = [Part::default(); impact::MAX_PARTS];
        let mut n = 0;
        for (&ch, m) in self.h.arm_colliders.iter().zip(&self.h.moves_with) {
            let c = &w.colliders[ch];
            let Some(footprint) = footprint(&collider_pose(w, c), c.shape()) else { continue };
            let finger = m.finger.and_then(|(b, dof)| {
                let wf = v.as_ref().and_then(|v| v.get(dof)).map_or(0.0, |x| x.abs() as f64);
                pivot(at(b), wf, wf)
            });
            let elbow = if m.elbow { pivot(elbow, free[1], now[1]) } else { None };
            if let Some(slot) = parts.get_mut(n) {
                *slot = Part { footprint, pivots: [pivot(shoulder, free[0], now[0]), elbow, finger] };
                n += 1;
            }
        }
        (parts, n)
    }

    /// The cup and the handle seen from above (the simulated world).
    fn obstacles(&self) -> [Obstacle; 2] {
        let hc = self.sim.handle_centre();
        [
            Obstacle { centre: [self.sim.cup_x, self.sim.cup_y], radius: self.sim.cup_radius },
            Obstacle { centre: [hc[0], hc[1]], radius: self.sim.handle_radius },
        ]
    }

    /// Some arm or hand collider intersects the cup body or the handle sphere.
    fn overlaps_cup_or_handle(&self) -> bool {
        let w = &self.world;
        let cup = &w.colliders[self.h.cup];
        self.h.arm_colliders.iter().any(|&ch| {
            let c = &w.colliders[ch];
            let pose = collider_pose(w, c);
            crate::touch::intersects(&pose, c.shape(), cup.position(), cup.shape())
                || crate::touch::intersects(&pose, c.shape(), &self.h.handle_pose, &self.h.handle_ball)
        })
    }

    /// Turns the arm's contacts with the cup and the handle off (`ghost`) or on.
    fn set_ghost(&mut self, ghost: bool) {
        let groups = if ghost { InteractionGroups::none() } else { cup_groups() };
        for ch in [self.h.cup, self.h.handle] {
            if let Some(c) = self.world.colliders.get_mut(ch) {
                c.set_solver_groups(groups);
            }
        }
        self.extra.ghost = ghost;
    }

    /// Which hand part touches the handle now (the deepest of those that intersect it) and,
    /// for a finger, whether the handle centre projects onto its distal third.
    fn handle_touch(&self) -> Option<HandTouch> {
        let w = &self.world;
        let centre = self.h.handle_pose.translation;
        let r = self.h.handle_ball.radius;
        let mut best: Option<(f32, usize)> = None;
        for (k, &ch) in self.h.hand_colliders.iter().enumerate() {
            let c = &w.colliders[ch];
            let pose = collider_pose(w, c);
            if !crate::touch::intersects(&pose, c.shape(), &self.h.handle_pose, &self.h.handle_ball) {
                continue;
            }
            let depth = r - c.shape().distance_to_point(&pose, centre, true);
            if best.is_none_or(|(d, _)| depth > d) {
                best = Some((depth, k));
            }
        }
        let (_, k) = best?;
        let part = match k {
            0 => HandPart::Wrist,
            1 => HandPart::Palm,
            f => HandPart::Finger((f - 2) as u8),
        };
        let fingertip = match part {
            HandPart::Finger(_) => self.along_finger(self.h.hand_colliders[k]).is_some_and(|t| t >= 2.0 / 3.0),
            _ => false,
        };
        Some(HandTouch { part, fingertip })
    }

    /// Where the handle centre projects onto a finger's axis: 0 at the finger's base, 1 at
    /// its tip (the capsule's segment runs from base + radius to tip - radius).
    fn along_finger(&self, ch: ColliderHandle) -> Option<f64> {
        let w = &self.world;
        let c = &w.colliders[ch];
        let cap = c.shape().as_capsule()?;
        let pose = collider_pose(w, c);
        let (a, b) = (pose.transform_point(cap.segment.a), pose.transform_point(cap.segment.b));
        let h = self.h.handle_pose.translation;
        let (dx, dy) = ((b.x - a.x) as f64, (b.y - a.y) as f64);
        let t = (((h.x - a.x) as f64 * dx + (h.y - a.y) as f64 * dy) / (dx * dx + dy * dy)).clamp(0.0, 1.0);
        let hand = self.sim.hand();
        Some((hand.finger_radius + t * (hand.finger_length - 2.0 * hand.finger_radius)) / hand.finger_length)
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

    fn gaze_step(&mut self) {
        if self.extra.gaze_settled {
            return;
        }
        let (p, t) = self.eye.reflex(self.extra.pan, self.extra.tilt);
        // Below 1e-12 rad the reflex has converged (the cup is anchored and not occluded, so
        // nothing can change the centroid any more): stop evaluating it.
        if (p - self.extra.pan).abs() < 1e-12 && (t - self.extra.tilt).abs() < 1e-12 {
            self.extra.gaze_settled = true;
        }
        self.extra.pan = p;
        self.extra.tilt = t;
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

    /// Exact touch tests on the current poses: (hand vs handle, arm/hand vs cup body); the
    /// cup test uses every arm and hand collider when `all_parts`, else the hand's only.
    fn touches(&self, all_parts: bool) -> (bool, bool) {
        let w = &self.world;
        let cup = &w.colliders[self.h.cup];
        let cup_pose = *cup.position();
        let handle_pose = self.h.handle_pose;
        let handle_ball = &self.h.handle_ball;
        let hc_centre = handle_pose.translation;
        let handle_r = self.sim.handle_radius as f32;
        let (cx, cy, cr) = (self.sim.cup_x as f32, self.sim.cup_y as f32, self.sim.cup_radius as f32);
        let pose_of = |c: &Collider| -> Pose {
            match (c.parent(), c.position_wrt_parent()) {
                (Some(p), Some(rel)) => *w.bodies[p].position() * *rel,
                _ => *c.position(),
            }
        };
        let mut hand_touch = false;
        for &ch in &self.h.hand_colliders {
            let c = &w.colliders[ch];
            let pose = pose_of(c);
            let bs = c.shape().compute_local_bounding_sphere();
            let centre = pose.transform_point(bs.center);
            if (centre - hc_centre).length() > bs.radius + handle_r + 1e-3 {
                continue;
            }
            if crate::touch::intersects(&pose, c.shape(), &handle_pose, handle_ball) {
                hand_touch = true;
                break;
            }
        }
        let mut cup_touch = false;
        let parts = if all_parts { &self.h.arm_colliders } else { &self.h.hand_colliders };
        for &ch in parts {
            let c = &w.colliders[ch];
            let pose = pose_of(c);
            let bs = c.shape().compute_local_bounding_sphere();
            let centre = pose.transform_point(bs.center);
            if (centre.x - cx).hypot(centre.y - cy) > bs.radius + cr + 1e-3 {
                continue;
            }
            if crate::touch::intersects(&pose, c.shape(), &cup_pose, cup.shape()) {
                cup_touch = true;
                break;
            }
        }
        (hand_touch, cup_touch)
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
            if self.cfg.mirror { (-tip.x as f64, -self.extra.pan) } else { (tip.x as f64, self.extra.pan) };
        ArmOutputs {
            shoulder: s,
            elbow: e,
            shoulder_velocity: vs,
            elbow_velocity: ve,
            gaze_pan: pan,
            gaze_tilt: self.extra.tilt,
            fingertip: [tip_x, tip.y as f64, tip.z as f64],
            handle_contact: self.extra.handle_contact,
            cup_contact: self.extra.cup_contact,
            handle_touch: self.extra.handle_touch,
        }
    }

    /// Back to the state right after `new` with the same config: restores clones of all the
    /// rapier sets (teleporting is not history-independent) and a fresh pipeline, so the
    /// outputs are bit-identical to a fresh plant's.
    pub fn reset(&mut self) {
        self.world = (*self.initial_world).clone();
        self.pipeline = new_pipeline();
        self.extra = self.initial_extra;
    }

    /// Serializes the full dynamic state (rapier sets with bincode, gaze, contact flags) with a
    /// header: magic, version, a fingerprint of the config, length and checksum.
    pub fn to_bytes(&self) -> Vec<u8> {
        let payload =
            bincode_opts().serialize(&(&self.world, &self.extra)).expect("serializing the plant state cannot fail");
        crate::framing::frame(STATE_MAGIC, STATE_VERSION, &self.cfg, &payload)
    }

    /// Restores a plant saved by [`Self::to_bytes`] of a plant with the same config. Stepping
    /// the restored plant gives bit-identical outputs to stepping the original. Bytes that are
    /// not such a state give an error (never a panic).
    pub fn from_bytes(cfg: &ArmConfig, bytes: &[u8]) -> Result<Self, ModelError> {
        let bad = |m: &str| ModelError::BadState(m.to_string());
        let payload = crate::framing::unframe("ArmPlant", STATE_MAGIC, STATE_VERSION, cfg, bytes)?;
        let len = payload.len() as u64;
        let mut plant = Self::new(cfg)?;
        let decoded =
            std::panic::catch_unwind(|| bincode_opts().with_limit(len + 16).deserialize::<(World, Extra)>(payload));
        let (world, extra) = match decoded {
            Ok(Ok(x)) => x,
            Ok(Err(e)) => return Err(ModelError::BadState(format!("undecodable state: {e}"))),
            Err(_) => return Err(bad("undecodable state")),
        };
        // Structural check: same bodies, colliders and multibody as a fresh plant.
        let h = &plant.h;
        let ok = world.bodies.len() == h.n_bodies
            && world.colliders.len() == h.n_colliders
            && world.bodies.get(h.upper).is_some()
            && world.bodies.get(h.forearm).is_some()
            && h.ring.is_none_or(|(r, _)| world.bodies.get(r).is_some())
            && h.arm_colliders.iter().chain(h.hand_colliders.iter()).all(|&c| world.colliders.get(c).is_some())
            && world.colliders.get(h.cup).is_some()
            && world.colliders.get(h.handle).is_some()
            && world.multibody_joints.get(h.shoulder_joint).is_some_and(|(mb, _)| {
                mb.num_links() == h.n_links && mb.ndofs() == plant_ndofs(cfg) - h.locked.is_some() as usize
            })
            && world.multibody_joints.get(h.elbow_joint).is_some()
            && extra.pan.is_finite()
            && extra.tilt.is_finite();
        if !ok {
            return Err(bad("the state does not describe this plant's bodies"));
        }
        plant.world = world;
        plant.extra = extra;
        Ok(plant)
    }

    /// Which hand parts intersect the handle at the current poses: 0 wrist, 1 palm, 2..=5 the
    /// fingers in the order of [`FINGER_OFFSETS`] (index, middle, ring, little). The same exact
    /// tests as `handle_contact` (for analyses such as Fig. 6's "touches with the fingertips").
    pub fn handle_touching_parts(&self) -> Vec<usize> {
        let w = &self.world;
        let (handle, handle_pose) = (&self.h.handle_ball, self.h.handle_pose);
        let mut v = Vec::new();
        for (k, &ch) in self.h.hand_colliders.iter().enumerate() {
            let c = &w.colliders[ch];
            let pose = match (c.parent(), c.position_wrt_parent()) {
                (Some(p), Some(rel)) => *w.bodies[p].position() * *rel,
                _ => *c.position(),
            };
            if crate::touch::intersects(&pose, c.shape(), &handle_pose, handle) {
                v.push(k);
            }
        }
        v
    }

    /// Diagnostics: for every arm/cup contact pair rapier's narrow phase holds, the collider
    /// index in the arm list and the deepest manifold point's distance, m.
    #[doc(hidden)]
    pub fn debug_contacts(&self) -> Vec<(usize, f32)> {
        let mut v = Vec::new();
        for (i, &c) in self.h.arm_colliders.iter().enumerate() {
            for other in [self.h.cup, self.h.handle] {
                if let Some(pair) = self.world.narrow_phase.contact_pair(c, other) {
                    for m in pair.manifolds() {
                        for pt in &m.points {
                            v.push((i + if other == self.h.handle { 100 } else { 0 }, pt.dist));
                        }
                    }
                }
            }
        }
        v
    }

    /// Resets to a new start posture (rad): equivalent to `new` with those start angles.
    pub fn reset_to(&mut self, shoulder_start: f64, elbow_start: f64) -> Result<(), ModelError> {
        let mut cfg = self.cfg.clone();
        cfg.shoulder_start = shoulder_start;
        cfg.elbow_start = elbow_start;
        let mut fresh = Self::new(&cfg)?;
        fresh.eye.keep_memo_of(&mut self.eye);
        *self = fresh;
        Ok(())
    }

    /// Finger joint deflections, rad (empty for the rigid hand); order of [`FINGER_OFFSETS`].
    pub fn finger_deflections(&self) -> Vec<f64> {
        let mut v = Vec::new();
        if let Some((mb, _)) = self.world.multibody_joints.get(self.h.shoulder_joint) {
            for l in mb.links().skip(3) {
                v.push(l.joint().coords()[3] as f64);
            }
        }
        v
    }

    /// Minimum distance, m, between the hand colliders (wrist, palm, fingers) and the handle
    /// at the current poses (negative values are clamped to 0 by parry: intersecting).
    pub fn hand_handle_distance(&self) -> f64 {
        let w = &self.world;
        let mut d = f64::INFINITY;
        for &ch in &self.h.hand_colliders {
            let c = &w.colliders[ch];
            let pose = match (c.parent(), c.position_wrt_parent()) {
                (Some(p), Some(rel)) => *w.bodies[p].position() * *rel,
                _ => *c.position(),
            };
            if let Ok(x) = rapier3d::parry::query::distance(&pose, c.shape(), &self.h.handle_pose, &self.h.handle_ball)
            {
                d = d.min(x.distance as f64);
            }
        }
        d
    }

    /// How deep, m, the deepest arm or hand collider reaches into the cup body at the
    /// current poses (0 when apart): parry's contact query of each arm collider against
    /// the cup collider.
    pub fn cup_penetration(&self) -> f64 {
        let cup = &self.world.colliders[self.h.cup];
        self.penetration_into(cup.position(), cup.shape(), &self.h.arm_colliders)
    }

    /// How deep, m, the deepest hand collider reaches into the handle sphere (0 when apart).
    pub fn handle_penetration(&self) -> f64 {
        self.penetration_into(&self.h.handle_pose, &self.h.handle_ball, &self.h.hand_colliders)
    }

    fn penetration_into(&self, target_pose: &Pose, target: &dyn Shape, parts: &[ColliderHandle]) -> f64 {
        let w = &self.world;
        let mut depth = 0.0f64;
        for &ch in parts {
            let c = &w.colliders[ch];
            let pose = match (c.parent(), c.position_wrt_parent()) {
                (Some(p), Some(rel)) => *w.bodies[p].position() * *rel,
                _ => *c.position(),
            };
            if let Ok(Some(k)) = rapier3d::parry::query::contact(&pose, c.shape(), target_pose, target, 0.0) {
                depth = depth.max(-k.dist as f64);
            }
        }
        depth
    }

    /// World poses of every arm/hand collider as (shape, pose) pairs, for geometric checks.
    pub fn arm_collider_poses(&self) -> Vec<(rapier3d::parry::shape::SharedShape, Pose)> {
        let w = &self.world;
        self.h
            .arm_colliders
            .iter()
            .map(|&ch| {
                let c = &w.colliders[ch];
                let pose = match (c.parent(), c.position_wrt_parent()) {
                    (Some(p), Some(rel)) => *w.bodies[p].position() * *rel,
                    _ => *c.position(),
                };
                (c.shared_shape().clone(), pose)
            })
            .collect()
    }
}

/// A collider's world pose (from its parent body's pose, not the collider's cached one).
fn collider_pose(w: &World, c: &Collider) -> Pose {
    match (c.parent(), c.position_wrt_parent()) {
        (Some(p), Some(rel)) => *w.bodies[p].position() * *rel,
        _ => *c.position(),
    }
}

/// The footprint in the plane z = 0 of an arm collider (ball, capsule along its local x,
/// or the palm box) at `pose`.
fn footprint(pose: &Pose, shape: &dyn Shape) -> Option<Footprint> {
    let xy = |p: Vector| {
        let q = pose.transform_point(p);
        [q.x as f64, q.y as f64]
    };
    if let Some(b) = shape.as_ball() {
        let c = xy(Vector::ZERO);
        return Some(Footprint::Swept { a: c, b: c, radius: b.radius as f64 });
    }
    if let Some(c) = shape.as_capsule() {
        return Some(Footprint::Swept { a: xy(c.segment.a), b: xy(c.segment.b), radius: c.radius as f64 });
    }
    let b = shape.as_cuboid()?;
    let (c, x) = (xy(Vector::ZERO), xy(Vector::X));
    let (ux, uy) = (x[0] - c[0], x[1] - c[1]);
    let n = ux.hypot(uy);
    Some(Footprint::Rect {
        centre: c,
        axis: [ux / n, uy / n],
        half_length: b.half_extents.x as f64,
        half_width: b.half_extents.y as f64,
    })
}

fn plant_ndofs(cfg: &ArmConfig) -> usize {
    2 + cfg.finger_joints as usize
}

fn build_world(cfg: &ArmConfig, lock: Option<Joint>) -> (World, Handles) {
    let mut bodies = RigidBodySet::new();
    let mut colliders = ColliderSet::new();
    let mut mbj = MultibodyJointSet::new();
    let (l1, l2) = (cfg.upper_arm_length, cfg.forearm_length);

    let base = bodies.insert(RigidBodyBuilder::fixed());
    let upper = bodies.insert(RigidBodyBuilder::dynamic().can_sleep(false));
    let forearm = bodies.insert(RigidBodyBuilder::dynamic().can_sleep(false));
    let mut arm_colliders = Vec::new();
    let mut hand_colliders = Vec::new();
    arm_colliders.push(colliders.insert_with_parent(
        link_collider(0.0, l1, UPPER_ARM_RADIUS, UPPER_ARM_MASS),
        upper,
        &mut bodies,
    ));
    arm_colliders.push(colliders.insert_with_parent(
        link_collider(0.0, l2, FOREARM_RADIUS, FOREARM_MASS),
        forearm,
        &mut bodies,
    ));
    let hand = cfg.hand();
    let wrist = colliders.insert_with_parent(
        arm_material(
            ColliderBuilder::ball(WRIST_RADIUS as f32)
                .translation(Vector::new(l2 as f32, 0.0, 0.0))
                .mass(WRIST_MASS as f32)
                .collision_groups(arm_groups()),
        ),
        forearm,
        &mut bodies,
    );
    let palm = colliders.insert_with_parent(
        arm_material(
            ColliderBuilder::cuboid(
                (hand.palm_length / 2.0) as f32,
                hand.palm_half_width as f32,
                hand.palm_half_thickness as f32,
            )
            .translation(Vector::new((l2 + hand.palm_start + hand.palm_length / 2.0) as f32, 0.0, 0.0))
            .mass(PALM_MASS as f32)
            .collision_groups(arm_groups()),
        ),
        forearm,
        &mut bodies,
    );
    hand_colliders.push(wrist);
    hand_colliders.push(palm);
    // Finger bodies, each with its joint's anchor on the forearm (local y of the knuckle)
    // and the number of fingers it carries. Finger colliders sit in their body's frame,
    // whose origin is the anchor.
    let mut finger_bodies: Vec<(RigidBodyHandle, f64, usize)> = Vec::new();
    let mut ring = None;
    for (k, &off) in hand.finger_offsets.iter().enumerate() {
        let c = match cfg.finger_joints {
            0 => {
                colliders.insert_with_parent(finger_capsule(&hand, l2 + hand.finger_base(), off), forearm, &mut bodies)
            }
            1 => {
                if finger_bodies.is_empty() {
                    finger_bodies.push((bodies.insert(RigidBodyBuilder::dynamic().can_sleep(false)), 0.0, 0));
                }
                finger_bodies[0].2 += 1;
                colliders.insert_with_parent(finger_capsule(&hand, 0.0, off), finger_bodies[0].0, &mut bodies)
            }
            _ => {
                let fb = bodies.insert(RigidBodyBuilder::dynamic().can_sleep(false));
                finger_bodies.push((fb, off, 1));
                colliders.insert_with_parent(finger_capsule(&hand, 0.0, 0.0), fb, &mut bodies)
            }
        };
        if k == RING_FINGER {
            if let Some(&(fb, anchor_y, _)) = finger_bodies.last() {
                ring = Some((fb, off - anchor_y));
            }
        }
        hand_colliders.push(c);
    }
    arm_colliders.extend_from_slice(&hand_colliders);

    // Cup: fixed body at the cup axis; cylinder along z standing on the table, handle sphere
    // centred on the +x wall at the arm's height.
    let cup_body =
        bodies.insert(RigidBodyBuilder::fixed().translation(Vector::new(cfg.cup_x as f32, cfg.cup_y as f32, 0.0)));
    // The physical cup: a vertical capsule of the cup's radius whose lower end is buried in
    // the table; between the table and `top - radius` its cross-section is exactly the cup's
    // disc, so for the arm (|z| <= 0.02) it is the cylinder, with exact contact manifolds.
    let cup_r = cfg.cup_radius as f32;
    let cup = colliders.insert_with_parent(
        cup_material(
            ColliderBuilder::capsule_from_endpoints(
                Vector::new(0.0, 0.0, (cfg.table_z - 0.05) as f32),
                Vector::new(0.0, 0.0, ((cfg.table_z + cfg.cup_height) as f32 - cup_r).max(0.021)),
                cup_r,
            ),
            cfg.cup_friction,
            cfg.cup_restitution,
        )
        .collision_groups(cup_groups()),
        cup_body,
        &mut bodies,
    );
    // The handle's centre on the cup wall at `handle_angle` (0: the +x wall, offset exactly
    // (radius, 0)). The touch tests use the handle sphere; its physical collider is a
    // vertical capsule of the same radius through the sphere's centre, reaching 5 cm above
    // and below the arm's plane. Every arm collider spans that plane z = 0 symmetrically, so
    // where the two shapes meet the arm they have the same cross-section and the same first
    // contacts; but a sphere's contact normal tilts out of the plane when the flat palm sinks
    // more than its half-thickness into it, and a planar arm has no mass along z to answer
    // such a constraint: rapier diverged there (1e5 rad in one step). A vertical collider
    // keeps every normal in the plane.
    let (ha_s, ha_c) = cfg.handle_angle.sin_cos();
    let handle_offset = Vector::new((cfg.cup_radius * ha_c) as f32, (cfg.cup_radius * ha_s) as f32, 0.0);
    let handle = colliders.insert_with_parent(
        cup_material(
            ColliderBuilder::capsule_z(0.05, cfg.handle_radius as f32).translation(handle_offset),
            cfg.handle_friction,
            cfg.handle_restitution,
        )
        .collision_groups(cup_groups()),
        cup_body,
        &mut bodies,
    );
    let handle_pose = Pose::from_translation(Vector::new(cfg.cup_x as f32, cfg.cup_y as f32, 0.0) + handle_offset);

    let rev = |a1: Vector| {
        RevoluteJointBuilder::new(Vector::Z).local_anchor1(a1).local_anchor2(Vector::ZERO).contacts_enabled(false)
    };

    let weld = |a1: Vector, q: f64| -> GenericJoint {
        FixedJointBuilder::new()
            .local_frame1(Pose::from_parts(a1, Quat::from_rotation_z(q as f32)))
            .local_frame2(Pose::IDENTITY)
            .contacts_enabled(false)
            .build()
            .into()
    };
    let shoulder_data: GenericJoint = if lock == Some(Joint::Shoulder) {
        weld(Vector::ZERO, cfg.shoulder_start)
    } else {
        rev(Vector::ZERO).limits([SHOULDER_MIN as f32, SHOULDER_MAX as f32]).build().into()
    };
    let elbow_a1 = Vector::new(l1 as f32, 0.0, 0.0);
    let elbow_data: GenericJoint = if lock == Some(Joint::Elbow) {
        weld(elbow_a1, cfg.elbow_start)
    } else {
        rev(elbow_a1).limits([ELBOW_MIN as f32, ELBOW_MAX as f32]).build().into()
    };
    let shoulder_joint = mbj.insert(base, upper, shoulder_data, true).expect("shoulder joint");
    let elbow_joint = mbj.insert(upper, forearm, elbow_data, true).expect("elbow joint");
    let mut finger_joints = Vec::new();
    for &(fb, anchor_y, _) in &finger_bodies {
        let a1 = Vector::new((l2 + hand.finger_base()) as f32, anchor_y as f32, 0.0);
        finger_joints.push(mbj.insert(forearm, fb, rev(a1), true).expect("finger joint"));
    }

    // Collapse the fixed root's DOFs, set the start posture, springs and damping.
    let (shoulder_link, elbow_link, shoulder_dof, elbow_dof, n_links);
    let finger_dofs: Vec<(RigidBodyHandle, usize)>;
    {
        let sl = mbj.get(shoulder_joint).unwrap().1;
        let el = mbj.get(elbow_joint).unwrap().1;
        let fl: Vec<usize> = finger_joints.iter().map(|&j| mbj.get(j).unwrap().1).collect();
        let (mb, _) = mbj.get_mut(shoulder_joint).unwrap();
        mb.set_self_contacts_enabled(false);
        mb.forward_kinematics(&bodies, true);
        if lock != Some(Joint::Shoulder) {
            mb.link_mut(sl).unwrap().joint.apply_displacement(&[cfg.shoulder_start as f32]);
        }
        if lock != Some(Joint::Elbow) {
            mb.link_mut(el).unwrap().joint.apply_displacement(&[cfg.elbow_start as f32]);
        }
        mb.link_mut(sl).unwrap().joint.set_spring(3, cfg.kp as f32, cfg.shoulder_start as f32);
        mb.link_mut(el).unwrap().joint.set_spring(3, cfg.kp as f32, cfg.elbow_start as f32);
        for (&f, &(_, _, n)) in fl.iter().zip(&finger_bodies) {
            mb.link_mut(f).unwrap().joint.set_spring(3, (cfg.finger_stiffness * n as f64) as f32, 0.0);
        }
        mb.forward_kinematics(&bodies, true);
        mb.update_rigid_bodies(&mut bodies, true);
        let dof_of = |mb: &Multibody, id: usize| -> usize { mb.links().take(id).map(|l| l.joint().ndofs()).sum() };
        shoulder_dof = dof_of(mb, sl);
        elbow_dof = dof_of(mb, el);
        let fdofs: Vec<usize> = fl.iter().map(|&f| dof_of(mb, f)).collect();
        let fdofs_all = fdofs.clone();
        let damping = mb.damping_mut();
        if lock != Some(Joint::Shoulder) {
            damping[shoulder_dof] = cfg.kd as f32;
        }
        if lock != Some(Joint::Elbow) {
            damping[elbow_dof] = cfg.kd as f32;
        }
        for (d, &(_, _, n)) in fdofs.into_iter().zip(&finger_bodies) {
            damping[d] = (cfg.finger_damping * n as f64) as f32;
        }
        shoulder_link = sl;
        elbow_link = el;
        n_links = mb.num_links();
        finger_dofs = finger_bodies.iter().map(|&(b, _, _)| b).zip(fdofs_all).collect();
    }
    let moves_with: Vec<MovesWith> = arm_colliders
        .iter()
        .enumerate()
        .map(|(i, &c)| {
            let parent = colliders[c].parent();
            let finger = finger_dofs.iter().find(|(b, _)| Some(*b) == parent).copied();
            MovesWith { elbow: i > 0, finger }
        })
        .collect();

    let mut params = IntegrationParameters {
        num_solver_iterations: 1,
        // Recycled contact pairs keep stale points for up to 5 cm of relative motion: at this
        // scale that stops the hand centimetres early. Always recompute.
        contact_recycling: false,
        // Contacts are predicted 2 cm ahead, and fast bodies are swept against the fixed
        // cup and handle (rapier's automatic CCD, one pass): both rapier's defaults, stated
        // so that they stay. At 0.5 cm, or without CCD, a fast hand sinks up to about 1 cm
        // deeper into the cup or the handle at the speeds training reaches; 4 cm buys
        // nothing. Decided by tests/contact_speed.rs.
        normalized_prediction_distance: PREDICTION_DISTANCE as f32,
        max_ccd_substeps: 1,
        dt: 0.0,
        ..IntegrationParameters::default()
    };
    params.static_contact_softness.natural_frequency = cfg.contact_frequency as f32;
    let n_bodies = bodies.len();
    let n_colliders = colliders.len();
    let mut world = World {
        params,
        islands: IslandManager::new(),
        broad_phase: BroadPhaseBvh::new(),
        narrow_phase: NarrowPhase::new(),
        bodies,
        colliders,
        impulse_joints: ImpulseJointSet::new(),
        multibody_joints: mbj,
        soft_bodies: SoftBodySet::new(),
        ccd: CCDSolver::new(),
    };
    // A zero-dt step applies the user changes (collider poses, broad and narrow phase)
    // without advancing time.
    let mut pipeline = new_pipeline();
    let w = &mut world;
    pipeline.step(
        Vector::ZERO,
        &w.params,
        &mut w.islands,
        &mut w.broad_phase,
        &mut w.narrow_phase,
        &mut w.bodies,
        &mut w.colliders,
        &mut w.impulse_joints,
        &mut w.multibody_joints,
        &mut w.soft_bodies,
        &mut w.ccd,
        &(),
        &(),
    );

    let handles = Handles {
        upper,
        forearm,
        ring,
        shoulder_joint,
        elbow_joint,
        shoulder_link,
        elbow_link,
        shoulder_dof,
        elbow_dof,
        arm_colliders,
        hand_colliders,
        cup,
        handle,
        handle_ball: Ball::new(cfg.handle_radius as f32),
        handle_pose,
        moves_with,
        n_bodies,
        n_colliders,
        n_links,
        locked: lock.map(|j| (j, if j == Joint::Shoulder { cfg.shoulder_start } else { cfg.elbow_start })),
    };
    (world, handles)
}
