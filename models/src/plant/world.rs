//! The plant's rapier world: the arm, the hand, the cup and the handle as rapier bodies,
//! colliders and multibody joints ([`build_world`]), the handles into them, and the one
//! rapier step every (sub)step of the plant runs ([`World::step`]).

use crate::impact::PREDICTION_DISTANCE;
use crate::{
    ArmConfig, HandGeometry, Joint, ELBOW_MAX, ELBOW_MIN, FINGER_MASS, FOREARM_MASS, FOREARM_RADIUS, PALM_MASS,
    RING_FINGER, SHOULDER_MAX, SHOULDER_MIN, UPPER_ARM_MASS, UPPER_ARM_RADIUS, WRIST_MASS, WRIST_RADIUS,
};
use rapier3d::glamx::Quat;
use rapier3d::prelude::*;
use serde::{Deserialize, Serialize};

/// Everything rapier needs to continue the simulation (the pipeline itself holds only
/// scratch space and is recreated on clone / restore).
#[derive(Clone, Serialize, Deserialize)]
pub(super) struct World {
    pub params: IntegrationParameters,
    pub islands: IslandManager,
    pub broad_phase: BroadPhaseBvh,
    pub narrow_phase: NarrowPhase,
    pub bodies: RigidBodySet,
    pub colliders: ColliderSet,
    pub impulse_joints: ImpulseJointSet,
    pub multibody_joints: MultibodyJointSet,
    pub soft_bodies: SoftBodySet,
    pub ccd: CCDSolver,
}

impl World {
    /// One rapier step of `params.dt`: no gravity (the paper's gravity compensation), no
    /// physics hooks, no events.
    pub(super) fn step(&mut self, pipeline: &mut PhysicsPipeline) {
        pipeline.step(
            Vector::ZERO,
            &self.params,
            &mut self.islands,
            &mut self.broad_phase,
            &mut self.narrow_phase,
            &mut self.bodies,
            &mut self.colliders,
            &mut self.impulse_joints,
            &mut self.multibody_joints,
            &mut self.soft_bodies,
            &mut self.ccd,
            &(),
            &(),
        );
    }

    /// The world of these sets, with the user changes (collider poses, broad and narrow
    /// phase) applied by a zero-dt step that does not advance time.
    fn settled(params: IntegrationParameters, sets: Sets, multibody_joints: MultibodyJointSet) -> Self {
        let mut world = World {
            params,
            islands: IslandManager::new(),
            broad_phase: BroadPhaseBvh::new(),
            narrow_phase: NarrowPhase::new(),
            bodies: sets.bodies,
            colliders: sets.colliders,
            impulse_joints: ImpulseJointSet::new(),
            multibody_joints,
            soft_bodies: SoftBodySet::new(),
            ccd: CCDSolver::new(),
        };
        world.step(&mut new_pipeline());
        world
    }
}

/// A fresh physics pipeline (scratch space only) without its performance counters.
pub(super) fn new_pipeline() -> PhysicsPipeline {
    let mut p = PhysicsPipeline::new();
    p.counters.disable();
    p
}

/// Handles into the world (identical for every plant built from the same config).
#[derive(Clone, Debug)]
pub(super) struct Handles {
    pub upper: RigidBodyHandle,
    pub forearm: RigidBodyHandle,
    /// The body carrying the ring finger and the finger's lateral offset in that body's frame
    /// (compliant hand), or None (rigid hand: the tip is on the forearm).
    pub ring: Option<(RigidBodyHandle, f64)>,
    pub shoulder_joint: MultibodyJointHandle,
    pub elbow_joint: MultibodyJointHandle,
    pub shoulder_link: usize,
    pub elbow_link: usize,
    pub shoulder_dof: usize,
    pub elbow_dof: usize,
    /// All arm and hand colliders (tested against the cup body).
    pub arm_colliders: Vec<ColliderHandle>,
    /// Wrist, palm and finger colliders (tested against the handle).
    pub hand_colliders: Vec<ColliderHandle>,
    pub cup: ColliderHandle,
    /// The handle's physical collider (a vertical capsule).
    pub handle: ColliderHandle,
    /// The handle sphere the touch tests use, and its world pose.
    pub handle_ball: Ball,
    pub handle_pose: Pose,
    /// Per arm collider (order of `arm_colliders`): the joints it moves with, for the
    /// impact rule.
    pub moves_with: Vec<MovesWith>,
    pub n_bodies: usize,
    pub n_colliders: usize,
    pub n_links: usize,
    /// A joint welded at its start angle ([`super::ArmPlant::new_single_joint`]).
    pub locked: Option<(Joint, f64)>,
}

/// Which joints an arm collider moves with (see `Handles::moves_with`): the shoulder
/// always, the elbow unless it is the upper arm, and a finger on a compliant joint that
/// joint (its body, whose origin is the joint, and its DOF index).
#[derive(Clone, Copy, Debug)]
pub(super) struct MovesWith {
    pub elbow: bool,
    pub finger: Option<(RigidBodyHandle, usize)>,
}

/// The multibody's degrees of freedom: shoulder, elbow and one per finger joint.
pub(super) fn plant_ndofs(cfg: &ArmConfig) -> usize {
    2 + cfg.finger_joints as usize
}

const ARM_GROUP: Group = Group::GROUP_1;
const CUP_GROUP: Group = Group::GROUP_2;

fn arm_groups() -> InteractionGroups {
    InteractionGroups::new(ARM_GROUP, CUP_GROUP, InteractionTestMode::And)
}

/// The cup's and the handle's interaction groups: they meet the arm and nothing else.
pub(super) fn cup_groups() -> InteractionGroups {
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

/// The bodies and colliders while the world is built.
struct Sets {
    bodies: RigidBodySet,
    colliders: ColliderSet,
}

impl Sets {
    /// A dynamic body that never sleeps.
    fn moving_body(&mut self) -> RigidBodyHandle {
        self.bodies.insert(RigidBodyBuilder::dynamic().can_sleep(false))
    }

    /// Attaches a collider to the body `parent`.
    fn attach(&mut self, collider: impl Into<Collider>, parent: RigidBodyHandle) -> ColliderHandle {
        self.colliders.insert_with_parent(collider, parent, &mut self.bodies)
    }
}

/// The arm's bodies: the fixed base, the upper arm and the forearm, and the two links'
/// colliders.
struct Arm {
    base: RigidBodyHandle,
    upper: RigidBodyHandle,
    forearm: RigidBodyHandle,
    links: [ColliderHandle; 2],
}

/// A body carrying fingers on a compliant joint: its joint's anchor on the forearm (the
/// knuckle's local y) and how many fingers it carries. Its finger colliders sit in its
/// frame, whose origin is the anchor.
struct FingerBody {
    body: RigidBodyHandle,
    anchor_y: f64,
    fingers: usize,
}

/// The hand's colliders (wrist, palm, then the fingers in the order of
/// [`crate::FINGER_OFFSETS`]), its finger bodies (none for the rigid hand) and where the
/// ring finger sits (see `Handles::ring`).
struct Hand {
    colliders: Vec<ColliderHandle>,
    finger_bodies: Vec<FingerBody>,
    ring: Option<(RigidBodyHandle, f64)>,
}

/// The cup body's physical collider, the handle's, and the handle sphere's world pose.
struct Cup {
    cup: ColliderHandle,
    handle: ColliderHandle,
    handle_pose: Pose,
}

/// The multibody joints: shoulder, elbow and one per finger body.
struct Joints {
    shoulder: MultibodyJointHandle,
    elbow: MultibodyJointHandle,
    fingers: Vec<MultibodyJointHandle>,
}

/// Where the controlled joints sit in the multibody (link indices, DOF indices), its link
/// count, and each finger body with its DOF index.
struct Layout {
    shoulder_link: usize,
    elbow_link: usize,
    shoulder_dof: usize,
    elbow_dof: usize,
    n_links: usize,
    finger_dofs: Vec<(RigidBodyHandle, usize)>,
}

/// The plant's world for the (simulated) configuration `cfg`, at rest at its start posture,
/// with the joint `lock` welded at its start angle; and the handles into it.
pub(super) fn build_world(cfg: &ArmConfig, lock: Option<Joint>) -> (World, Handles) {
    let mut sets = Sets { bodies: RigidBodySet::new(), colliders: ColliderSet::new() };
    let arm = insert_arm(&mut sets, cfg);
    let hand = insert_hand(&mut sets, cfg, arm.forearm);
    let mut arm_colliders = arm.links.to_vec();
    arm_colliders.extend_from_slice(&hand.colliders);
    let cup = insert_cup(&mut sets, cfg);

    let mut mbj = MultibodyJointSet::new();
    let joints = insert_joints(&mut mbj, cfg, lock, &arm, &hand.finger_bodies);
    let layout = set_up_multibody(&mut mbj, &mut sets.bodies, cfg, lock, &joints, &hand.finger_bodies);
    let moves_with = moves_with(&sets.colliders, &arm_colliders, &layout.finger_dofs);

    let n_bodies = sets.bodies.len();
    let n_colliders = sets.colliders.len();
    let world = World::settled(integration_parameters(cfg), sets, mbj);
    let handles = Handles {
        upper: arm.upper,
        forearm: arm.forearm,
        ring: hand.ring,
        shoulder_joint: joints.shoulder,
        elbow_joint: joints.elbow,
        shoulder_link: layout.shoulder_link,
        elbow_link: layout.elbow_link,
        shoulder_dof: layout.shoulder_dof,
        elbow_dof: layout.elbow_dof,
        arm_colliders,
        hand_colliders: hand.colliders,
        cup: cup.cup,
        handle: cup.handle,
        handle_ball: Ball::new(cfg.handle_radius as f32),
        handle_pose: cup.handle_pose,
        moves_with,
        n_bodies,
        n_colliders,
        n_links: layout.n_links,
        locked: lock.map(|j| (j, if j == Joint::Shoulder { cfg.shoulder_start } else { cfg.elbow_start })),
    };
    (world, handles)
}

/// The base, the upper arm and the forearm, with the links' capsules.
fn insert_arm(sets: &mut Sets, cfg: &ArmConfig) -> Arm {
    let base = sets.bodies.insert(RigidBodyBuilder::fixed());
    let upper = sets.moving_body();
    let forearm = sets.moving_body();
    let links = [
        sets.attach(link_collider(0.0, cfg.upper_arm_length, UPPER_ARM_RADIUS, UPPER_ARM_MASS), upper),
        sets.attach(link_collider(0.0, cfg.forearm_length, FOREARM_RADIUS, FOREARM_MASS), forearm),
    ];
    Arm { base, upper, forearm, links }
}

/// The wrist sphere and the palm box on the forearm, then the fingers.
fn insert_hand(sets: &mut Sets, cfg: &ArmConfig, forearm: RigidBodyHandle) -> Hand {
    let l2 = cfg.forearm_length;
    let hand = cfg.hand();
    let wrist = sets.attach(
        arm_material(
            ColliderBuilder::ball(WRIST_RADIUS as f32)
                .translation(Vector::new(l2 as f32, 0.0, 0.0))
                .mass(WRIST_MASS as f32)
                .collision_groups(arm_groups()),
        ),
        forearm,
    );
    let palm = sets.attach(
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
    );
    let mut h = Hand { colliders: vec![wrist, palm], finger_bodies: Vec::new(), ring: None };
    insert_fingers(sets, cfg, forearm, &mut h);
    h
}

/// The four fingers by `finger_joints`: welded to the forearm (0), all on one finger body
/// (1) or each on its own (4).
fn insert_fingers(sets: &mut Sets, cfg: &ArmConfig, forearm: RigidBodyHandle, h: &mut Hand) {
    let hand = cfg.hand();
    let l2 = cfg.forearm_length;
    for (k, &off) in hand.finger_offsets.iter().enumerate() {
        let c = match cfg.finger_joints {
            0 => sets.attach(finger_capsule(&hand, l2 + hand.finger_base(), off), forearm),
            1 => {
                if h.finger_bodies.is_empty() {
                    let body = sets.moving_body();
                    h.finger_bodies.push(FingerBody { body, anchor_y: 0.0, fingers: 0 });
                }
                h.finger_bodies[0].fingers += 1;
                sets.attach(finger_capsule(&hand, 0.0, off), h.finger_bodies[0].body)
            }
            _ => {
                let body = sets.moving_body();
                h.finger_bodies.push(FingerBody { body, anchor_y: off, fingers: 1 });
                sets.attach(finger_capsule(&hand, 0.0, 0.0), body)
            }
        };
        if k == RING_FINGER {
            if let Some(f) = h.finger_bodies.last() {
                h.ring = Some((f.body, off - f.anchor_y));
            }
        }
        h.colliders.push(c);
    }
}

/// The cup: a fixed body at the cup axis, the cylinder along z standing on the table, and
/// the handle on its wall.
fn insert_cup(sets: &mut Sets, cfg: &ArmConfig) -> Cup {
    let cup_body =
        sets.bodies.insert(RigidBodyBuilder::fixed().translation(Vector::new(cfg.cup_x as f32, cfg.cup_y as f32, 0.0)));
    // The physical cup: a vertical capsule of the cup's radius whose lower end is buried in
    // the table; between the table and `top - radius` its cross-section is exactly the cup's
    // disc, so for the arm (|z| <= 0.02) it is the cylinder, with exact contact manifolds.
    let cup_r = cfg.cup_radius as f32;
    let cup = sets.attach(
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
    );
    let (handle, handle_pose) = insert_handle(sets, cfg, cup_body);
    Cup { cup, handle, handle_pose }
}

/// The handle's physical collider on the cup body, and the handle sphere's world pose.
///
/// The handle's centre is on the cup wall at `handle_angle` (0: the +x wall, offset exactly
/// (radius, 0)). The touch tests use the handle sphere; its physical collider is a vertical
/// capsule of the same radius through the sphere's centre, reaching 5 cm above and below
/// the arm's plane. Every arm collider spans that plane z = 0 symmetrically, so where the
/// two shapes meet the arm they have the same cross-section and the same first contacts;
/// but a sphere's contact normal tilts out of the plane when the flat palm sinks more than
/// its half-thickness into it, and a planar arm has no mass along z to answer such a
/// constraint: rapier diverged there (1e5 rad in one step). A vertical collider keeps every
/// normal in the plane.
fn insert_handle(sets: &mut Sets, cfg: &ArmConfig, cup_body: RigidBodyHandle) -> (ColliderHandle, Pose) {
    let (ha_s, ha_c) = cfg.handle_angle.sin_cos();
    let handle_offset = Vector::new((cfg.cup_radius * ha_c) as f32, (cfg.cup_radius * ha_s) as f32, 0.0);
    let handle = sets.attach(
        cup_material(
            ColliderBuilder::capsule_z(0.05, cfg.handle_radius as f32).translation(handle_offset),
            cfg.handle_friction,
            cfg.handle_restitution,
        )
        .collision_groups(cup_groups()),
        cup_body,
    );
    let handle_pose = Pose::from_translation(Vector::new(cfg.cup_x as f32, cfg.cup_y as f32, 0.0) + handle_offset);
    (handle, handle_pose)
}

/// A revolute joint about z with its anchor at `a1` on the parent body and at the child's
/// origin, its bodies not colliding.
fn revolute(a1: Vector) -> RevoluteJointBuilder {
    RevoluteJointBuilder::new(Vector::Z).local_anchor1(a1).local_anchor2(Vector::ZERO).contacts_enabled(false)
}

/// A fixed joint at `a1` on the parent body, turned by `q` about z.
fn weld(a1: Vector, q: f64) -> GenericJoint {
    FixedJointBuilder::new()
        .local_frame1(Pose::from_parts(a1, Quat::from_rotation_z(q as f32)))
        .local_frame2(Pose::IDENTITY)
        .contacts_enabled(false)
        .build()
        .into()
}

/// The shoulder (base to upper arm), the elbow (upper arm to forearm), both limited to
/// their ranges or the `lock`ed one welded, and a finger joint per finger body.
fn insert_joints(
    mbj: &mut MultibodyJointSet,
    cfg: &ArmConfig,
    lock: Option<Joint>,
    arm: &Arm,
    finger_bodies: &[FingerBody],
) -> Joints {
    let shoulder_data: GenericJoint = if lock == Some(Joint::Shoulder) {
        weld(Vector::ZERO, cfg.shoulder_start)
    } else {
        revolute(Vector::ZERO).limits([SHOULDER_MIN as f32, SHOULDER_MAX as f32]).build().into()
    };
    let elbow_a1 = Vector::new(cfg.upper_arm_length as f32, 0.0, 0.0);
    let elbow_data: GenericJoint = if lock == Some(Joint::Elbow) {
        weld(elbow_a1, cfg.elbow_start)
    } else {
        revolute(elbow_a1).limits([ELBOW_MIN as f32, ELBOW_MAX as f32]).build().into()
    };
    let shoulder = mbj.insert(arm.base, arm.upper, shoulder_data, true).expect("shoulder joint");
    let elbow = mbj.insert(arm.upper, arm.forearm, elbow_data, true).expect("elbow joint");
    let knuckles = cfg.forearm_length + cfg.hand().finger_base();
    let mut fingers = Vec::new();
    for f in finger_bodies {
        let a1 = Vector::new(knuckles as f32, f.anchor_y as f32, 0.0);
        fingers.push(mbj.insert(arm.forearm, f.body, revolute(a1), true).expect("finger joint"));
    }
    Joints { shoulder, elbow, fingers }
}

/// Collapses the fixed root's DOFs, sets the start posture, the springs (muscles and
/// fingers) and the damping, and moves the bodies to the start posture.
fn set_up_multibody(
    mbj: &mut MultibodyJointSet,
    bodies: &mut RigidBodySet,
    cfg: &ArmConfig,
    lock: Option<Joint>,
    joints: &Joints,
    finger_bodies: &[FingerBody],
) -> Layout {
    let sl = mbj.get(joints.shoulder).unwrap().1;
    let el = mbj.get(joints.elbow).unwrap().1;
    let fl: Vec<usize> = joints.fingers.iter().map(|&j| mbj.get(j).unwrap().1).collect();
    let (mb, _) = mbj.get_mut(joints.shoulder).unwrap();
    mb.set_self_contacts_enabled(false);
    mb.forward_kinematics(bodies, true);
    if lock != Some(Joint::Shoulder) {
        mb.link_mut(sl).unwrap().joint.apply_displacement(&[cfg.shoulder_start as f32]);
    }
    if lock != Some(Joint::Elbow) {
        mb.link_mut(el).unwrap().joint.apply_displacement(&[cfg.elbow_start as f32]);
    }
    mb.link_mut(sl).unwrap().joint.set_spring(3, cfg.kp as f32, cfg.shoulder_start as f32);
    mb.link_mut(el).unwrap().joint.set_spring(3, cfg.kp as f32, cfg.elbow_start as f32);
    for (&f, fb) in fl.iter().zip(finger_bodies) {
        mb.link_mut(f).unwrap().joint.set_spring(3, (cfg.finger_stiffness * fb.fingers as f64) as f32, 0.0);
    }
    mb.forward_kinematics(bodies, true);
    mb.update_rigid_bodies(bodies, true);
    let dof_of = |mb: &Multibody, id: usize| -> usize { mb.links().take(id).map(|l| l.joint().ndofs()).sum() };
    let shoulder_dof = dof_of(mb, sl);
    let elbow_dof = dof_of(mb, el);
    let fdofs: Vec<usize> = fl.iter().map(|&f| dof_of(mb, f)).collect();
    let damping = mb.damping_mut();
    if lock != Some(Joint::Shoulder) {
        damping[shoulder_dof] = cfg.kd as f32;
    }
    if lock != Some(Joint::Elbow) {
        damping[elbow_dof] = cfg.kd as f32;
    }
    for (&d, fb) in fdofs.iter().zip(finger_bodies) {
        damping[d] = (cfg.finger_damping * fb.fingers as f64) as f32;
    }
    Layout {
        shoulder_link: sl,
        elbow_link: el,
        shoulder_dof,
        elbow_dof,
        n_links: mb.num_links(),
        finger_dofs: finger_bodies.iter().map(|f| f.body).zip(fdofs).collect(),
    }
}

/// Per arm collider, the joints it moves with (see [`MovesWith`]).
fn moves_with(
    colliders: &ColliderSet,
    arm_colliders: &[ColliderHandle],
    finger_dofs: &[(RigidBodyHandle, usize)],
) -> Vec<MovesWith> {
    arm_colliders
        .iter()
        .enumerate()
        .map(|(i, &c)| {
            let parent = colliders[c].parent();
            let finger = finger_dofs.iter().find(|(b, _)| Some(*b) == parent).copied();
            MovesWith { elbow: i > 0, finger }
        })
        .collect()
}

/// The solver settings: one iteration, no contact recycling, the contact prediction
/// distance and CCD stated, the contact stiffness of `contact_frequency`; `dt` is set per
/// (sub)step.
fn integration_parameters(cfg: &ArmConfig) -> IntegrationParameters {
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
    params
}
