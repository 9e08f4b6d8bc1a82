//! Plant parameters: [`ArmConfig`], its checks and the geometry derived from it, and the
//! fixed body dimensions it scales.

use crate::{ModelError, ELBOW_MAX, ELBOW_MIN, SHOULDER_MAX, SHOULDER_MIN};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Upper arm: solid cylinder radius, m (paper).
pub const UPPER_ARM_RADIUS: f64 = 0.02;
/// Upper arm mass, kg (paper).
pub const UPPER_ARM_MASS: f64 = 0.575;
/// Forearm: solid cylinder radius, m (paper).
pub const FOREARM_RADIUS: f64 = 0.015;
/// Forearm mass, kg (paper).
pub const FOREARM_MASS: f64 = 0.625;
/// Wrist: solid sphere radius, m (paper), centred at the distal end of the forearm.
pub const WRIST_RADIUS: f64 = 0.015;
/// Wrist mass, kg (paper).
pub const WRIST_MASS: f64 = 0.01;
/// Palm (solid box) starts this far beyond the wrist centre along the forearm axis, m.
pub const PALM_START: f64 = 0.015;
/// Palm length along the forearm axis, m.
pub const PALM_LENGTH: f64 = 0.07;
/// Palm half width (across the fingers, in the table plane), m.
pub const PALM_HALF_WIDTH: f64 = 0.03;
/// Palm half thickness (vertical), m.
pub const PALM_HALF_THICKNESS: f64 = 0.01;
/// Palm mass, kg ("palm and fingers lighter": our choice).
pub const PALM_MASS: f64 = 0.05;
/// Finger length (solid capsule, base to tip), m.
pub const FINGER_LENGTH: f64 = 0.06;
/// Finger capsule radius, m.
pub const FINGER_RADIUS: f64 = 0.007;
/// Mass of one finger, kg.
pub const FINGER_MASS: f64 = 0.01;
/// Lateral offsets of the finger bases from the forearm axis, m, in the hand's left
/// direction (CCW normal of the forearm axis): index, middle, ring, little (a right hand,
/// palm down: the index is on the left). The thumb is not modelled.
pub const FINGER_OFFSETS: [f64; 4] = [0.0225, 0.0075, -0.0075, -0.0225];
/// Index of the ring finger in [`FINGER_OFFSETS`]; its tip is the reported fingertip.
pub const RING_FINGER: usize = 2;
/// Distance from the wrist centre to the finger bases along the forearm axis, m.
pub const FINGER_BASE: f64 = PALM_START + PALM_LENGTH;
/// Distance from the wrist centre to the fingertips along the forearm axis, m
/// (hand straight).
pub const HAND_LENGTH: f64 = FINGER_BASE + FINGER_LENGTH;

/// Parameters of the plant. All SI (m, kg, s), angles in rad. `Default` is the documented
/// default setup (see the crate README): paper values where the paper has them.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ArmConfig {
    /// Muscle stiffness Kp of eq. 2, N m / rad (paper: 800).
    pub kp: f64,
    /// Muscle damping Kd of eq. 2, N m s / rad (paper: 40).
    pub kd: f64,
    /// Shoulder-to-elbow length, m. Default 0.15: the paper's 7.5 cm read as a half-length
    /// (iCub's upper arm segment is about 0.15 m).
    pub upper_arm_length: f64,
    /// Elbow-to-wrist length, m. Default 0.13: the paper's 6.5 cm read as a half-length.
    pub forearm_length: f64,
    /// Cup axis x, m (world frame, shoulder at the origin). Default 0.0.
    pub cup_x: f64,
    /// Cup axis y, m. Default 0.30.
    pub cup_y: f64,
    /// Cup (solid cylinder) radius, m. Default 0.04.
    pub cup_radius: f64,
    /// Handle radius, m: a sphere centred on the cup wall at (cup_x + cup_radius, cup_y, 0),
    /// i.e. a half-sphere sticking out on the +x side. Default 0.02. (The touch tests use
    /// the sphere; its physical collider is a vertical capsule of the same radius, whose
    /// cross-section in the arm's plane is the sphere's equator: see `ArmPlant`.)
    pub handle_radius: f64,
    /// Cup height, m; the cup stands on the table (z from `table_z` to `table_z + cup_height`).
    /// Default 0.10.
    pub cup_height: f64,
    /// Height of the table surface, m (the arm moves in the plane z = 0). Default -0.02
    /// (the upper arm's radius: the arm slides just above the table).
    pub table_z: f64,
    /// Initial shoulder angle, rad, within 0..180 deg. Default 90 deg.
    pub shoulder_start: f64,
    /// Initial elbow angle, rad, within 0..160 deg. Default 90 deg.
    pub elbow_start: f64,
    /// Physics substeps per 0.01 s step (rapier pipeline steps of 0.01 / substeps s, touches
    /// tested after each). Default 1 (see README for the measured accuracy). It is the least
    /// number a step uses; an impact step may use more, up to `max_substeps`.
    pub substeps: u32,
    /// The most substeps an impact step may use (the `impact` module): when some part of the
    /// arm that rapier does not yet see as a contact could reach the cup or the handle during
    /// the step, the step is cut into `ceil(travel / IMPACT_SUBSTEP_TRAVEL)` substeps (at
    /// least `substeps`, at most this), so that no part moves more than half the contact
    /// prediction distance per substep and none sinks into the cup. `max_substeps <=
    /// substeps` turns the adaptation off. Default 16.
    pub max_substeps: u32,
    /// How the four fingers are jointed to the palm (all joints revolute about z at the
    /// knuckles, held open by a stiff implicit spring, not controlled):
    /// - 0: rigid hand, fingers welded to the palm;
    /// - 1 (default): one compliant joint carrying all four fingers (a mitten: the fingers
    ///   deflect together under inertia and contact);
    /// - 4: one compliant joint per finger.
    ///
    /// Every finger collides in all three. Each extra joint is a multibody DOF; on the
    /// bench machine 1 joint costs about 9 us per step and 4 joints about 20 us (rigid: 8).
    pub finger_joints: u32,
    /// Spring stiffness per finger, N m / rad (holds the hand open; a joint carrying n
    /// fingers gets n times this). Default 1.0.
    pub finger_stiffness: f64,
    /// Damping per finger, N m s / rad (n times this on a joint carrying n fingers).
    /// Default 0.01.
    pub finger_damping: f64,
    /// Natural frequency of the arm-vs-cup contact constraint, Hz (rapier's static contact
    /// softness; larger = stiffer, less penetration). Default 240.
    pub contact_frequency: f64,
    /// Eye (camera centre) position, m. Default (0, 0.10, 0.25): 25 cm above the shoulder,
    /// 10 cm forward.
    pub eye_position: [f64; 3],
    /// The point the gaze looks at when a trial starts (the centre of the working plane,
    /// south of the cup), m. Default (0, 0.20, table_z).
    pub gaze_start_target: [f64; 3],
    /// Where the handle sits on the cup wall: the angle of its centre about the cup axis,
    /// rad, counter-clockwise from +x seen from above. Default 0 (the +x wall: "a handle on
    /// the right hand side", paper Sect. II-A); pi puts it on the -x wall, facing a hand
    /// that starts at the central posture.
    pub handle_angle: f64,
    /// Simulate the mirror image: a left arm whose angles are mirrored (shoulder 0 along -x,
    /// both joints growing clockwise seen from above), in the world described by the other
    /// fields (cup, handle, gaze target and eye in the world frame, x right). Internally the
    /// plant runs the right arm in the world reflected at x = 0 and reflects its outputs
    /// back (`fingertip` x and `gaze_pan` change sign; the joint angles are the same
    /// numbers). So `mirror` with the cup at `cup_x` and the handle at `handle_angle`
    /// moves exactly like the unmirrored plant with the cup at `-cup_x` and the handle at
    /// `pi - handle_angle` (tested bit for bit). The paper does not say which arm it
    /// simulates or which way its angles run. Default false.
    pub mirror: bool,
    /// Scale of the hand (palm and fingers: every length, width and radius; masses
    /// unchanged). The paper gives only "the palm and fingers are formed by shorter and
    /// lighter segments". Default 1 (palm 7 x 6 x 2 cm, fingers 6 cm, r 0.7 cm).
    pub hand_scale: f64,
    /// Coulomb friction coefficient of the arm's contacts with the cup body. Default 0.5
    /// (rapier's default; the paper's Newton engine value is not given).
    pub cup_friction: f64,
    /// Restitution of the arm's contacts with the cup body (0: no bounce). Default 0.
    pub cup_restitution: f64,
    /// Coulomb friction coefficient of the arm's contacts with the handle. Default 0.5.
    pub handle_friction: f64,
    /// Restitution of the arm's contacts with the handle. Default 0.
    pub handle_restitution: f64,
    /// Largest torque of a muscle's elastic term, N m: |Kp (EP - q)| is kept at or below it
    /// by holding the spring's rest angle within `muscle_torque_max / Kp` of the joint angle
    /// at the start of each physics step (the damping term is not limited). It caps the
    /// steady joint speed at about `muscle_torque_max / Kd`. 0 (the default) = no limit,
    /// the paper's eq. 2 as printed. (Limiting the net PD torque instead changes little:
    /// the arm is overdamped; docs/calibration.md.)
    pub muscle_torque_max: f64,
    /// Coulomb friction torque of each controlled joint, N m, acting against the muscle's
    /// elastic drive: the spring's rest angle is moved `joint_friction / Kp` towards the
    /// joint angle at the start of each physics step, so a drive |Kp (EP - q)| below it
    /// holds the joint and a larger one loses this much torque. (The arm is overdamped, so
    /// it never coasts on its own inertia; motion pushed by a contact alone is not
    /// resisted.) Default 0 (none). Implemented this way because a rapier velocity motor
    /// with a torque bound creeps the coupled joints with one solver iteration.
    pub joint_friction: f64,
    /// Which parts count for `cup_contact` during a step: 0 (default) any part of the arm
    /// or hand; 1 the hand only (wrist, palm, fingers: the paper's "the hand hits the
    /// cup"). The start posture's test (at construction) always uses every part, so a
    /// start with the forearm in the cup stays invalid.
    pub cup_contact_parts: u32,
    /// The reward the plant reports on a step with `cup_contact` and no `handle_contact`
    /// (the reward is 1 on a step with `handle_contact`, else 0 or this). Default 0: the
    /// paper's reward ("a reward of one, otherwise it does not get any reward"); a negative
    /// value is the detour experiment's penalty (docs/calibration.md v3), a departure from
    /// the paper. Lies in -10..10. The physics does not read it.
    pub cup_contact_reward: f64,
}

/// The hand's dimensions for a configuration (the constants above times `hand_scale`), m.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HandGeometry {
    /// Palm start beyond the wrist centre along the forearm axis.
    pub palm_start: f64,
    /// Palm length along the forearm axis.
    pub palm_length: f64,
    /// Palm half width.
    pub palm_half_width: f64,
    /// Palm half thickness.
    pub palm_half_thickness: f64,
    /// Finger length (capsule, base to tip).
    pub finger_length: f64,
    /// Finger radius.
    pub finger_radius: f64,
    /// Lateral finger offsets (index, middle, ring, little).
    pub finger_offsets: [f64; 4],
}

impl HandGeometry {
    /// Distance from the wrist centre to the finger bases.
    pub fn finger_base(&self) -> f64 {
        self.palm_start + self.palm_length
    }
    /// Distance from the wrist centre to the fingertips (hand straight).
    pub fn length(&self) -> f64 {
        self.finger_base() + self.finger_length
    }
}

impl Default for ArmConfig {
    fn default() -> Self {
        Self {
            kp: 800.0,
            kd: 40.0,
            upper_arm_length: 0.15,
            forearm_length: 0.13,
            cup_x: 0.0,
            cup_y: 0.30,
            cup_radius: 0.04,
            handle_radius: 0.02,
            cup_height: 0.10,
            table_z: -0.02,
            shoulder_start: PI / 2.0,
            elbow_start: PI / 2.0,
            substeps: 1,
            max_substeps: 16,
            finger_joints: 1,
            finger_stiffness: 1.0,
            finger_damping: 0.01,
            contact_frequency: 240.0,
            eye_position: [0.0, 0.10, 0.25],
            gaze_start_target: [0.0, 0.20, -0.02],
            handle_angle: 0.0,
            mirror: false,
            hand_scale: 1.0,
            cup_friction: 0.5,
            cup_restitution: 0.0,
            handle_friction: 0.5,
            handle_restitution: 0.0,
            muscle_torque_max: 0.0,
            joint_friction: 0.0,
            cup_contact_parts: 0,
            cup_contact_reward: 0.0,
        }
    }
}

fn bad(field: &'static str, value: f64, reason: &'static str) -> ModelError {
    ModelError::InvalidConfig { field, value, reason }
}

impl ArmConfig {
    /// Checks every field; the error names the first bad one (in the order: finiteness,
    /// signs and unit ranges, sizes, the start posture, the hand's joints and the substeps,
    /// then where the table, the cup and the gaze target lie).
    pub fn validate(&self) -> Result<(), ModelError> {
        self.check_finite()?;
        self.check_signs()?;
        self.check_sizes()?;
        self.check_start_posture()?;
        self.check_counts()?;
        self.check_scene()
    }

    /// Every real-valued field is finite.
    fn check_finite(&self) -> Result<(), ModelError> {
        let finite: [(&'static str, f64); 28] = [
            ("kp", self.kp),
            ("kd", self.kd),
            ("upper_arm_length", self.upper_arm_length),
            ("forearm_length", self.forearm_length),
            ("cup_x", self.cup_x),
            ("cup_y", self.cup_y),
            ("cup_radius", self.cup_radius),
            ("handle_radius", self.handle_radius),
            ("cup_height", self.cup_height),
            ("table_z", self.table_z),
            ("shoulder_start", self.shoulder_start),
            ("elbow_start", self.elbow_start),
            ("finger_stiffness", self.finger_stiffness),
            ("finger_damping", self.finger_damping),
            ("contact_frequency", self.contact_frequency),
            ("eye_position[0]", self.eye_position[0]),
            ("eye_position[1]", self.eye_position[1]),
            ("eye_position[2]", self.eye_position[2]),
            ("gaze_start_target[2]", self.gaze_start_target[2]),
            ("handle_angle", self.handle_angle),
            ("hand_scale", self.hand_scale),
            ("cup_friction", self.cup_friction),
            ("cup_restitution", self.cup_restitution),
            ("handle_friction", self.handle_friction),
            ("handle_restitution", self.handle_restitution),
            ("muscle_torque_max", self.muscle_torque_max),
            ("joint_friction", self.joint_friction),
            ("cup_contact_reward", self.cup_contact_reward),
        ];
        let gaze_xy =
            [("gaze_start_target[0]", self.gaze_start_target[0]), ("gaze_start_target[1]", self.gaze_start_target[1])];
        for (f, v) in finite.into_iter().chain(gaze_xy) {
            if !v.is_finite() {
                return Err(bad(f, v, "must be finite"));
            }
        }
        Ok(())
    }

    /// Gains, damping, friction and torque limits are not negative; restitutions lie in
    /// 0..1, the hand's scale in 0.25..3 and the cup-contact reward in -10..10;
    /// `cup_contact_parts` is 0 or 1.
    fn check_signs(&self) -> Result<(), ModelError> {
        for (f, v) in [
            ("kp", self.kp),
            ("kd", self.kd),
            ("finger_damping", self.finger_damping),
            ("cup_friction", self.cup_friction),
            ("handle_friction", self.handle_friction),
            ("muscle_torque_max", self.muscle_torque_max),
            ("joint_friction", self.joint_friction),
        ] {
            if v < 0.0 {
                return Err(bad(f, v, "must be >= 0"));
            }
        }
        for (f, v) in [("cup_restitution", self.cup_restitution), ("handle_restitution", self.handle_restitution)] {
            if !(0.0..=1.0).contains(&v) {
                return Err(bad(f, v, "must lie in 0..1"));
            }
        }
        if !(0.25..=3.0).contains(&self.hand_scale) {
            return Err(bad("hand_scale", self.hand_scale, "must lie in 0.25..3"));
        }
        if !(-10.0..=10.0).contains(&self.cup_contact_reward) {
            return Err(bad("cup_contact_reward", self.cup_contact_reward, "must lie in -10..10"));
        }
        if self.cup_contact_parts > 1 {
            return Err(bad(
                "cup_contact_parts",
                self.cup_contact_parts as f64,
                "must be 0 (any part of the arm) or 1 (the hand only)",
            ));
        }
        Ok(())
    }

    /// Lengths, radii, the finger stiffness and the contact frequency are positive and
    /// plausible for this plant; each link is longer than it is thick.
    fn check_sizes(&self) -> Result<(), ModelError> {
        for (f, v, max) in [
            ("upper_arm_length", self.upper_arm_length, 2.0),
            ("forearm_length", self.forearm_length, 2.0),
            ("cup_radius", self.cup_radius, 1.0),
            ("handle_radius", self.handle_radius, 1.0),
            ("cup_height", self.cup_height, 2.0),
            ("finger_stiffness", self.finger_stiffness, 1e6),
            ("contact_frequency", self.contact_frequency, 1e5),
        ] {
            if v <= 0.0 {
                return Err(bad(f, v, "must be > 0"));
            }
            if v > max {
                return Err(bad(f, v, "is implausibly large for this plant"));
            }
        }
        if self.upper_arm_length <= 2.0 * UPPER_ARM_RADIUS {
            return Err(bad(
                "upper_arm_length",
                self.upper_arm_length,
                "must exceed the upper arm's diameter (0.04 m)",
            ));
        }
        if self.forearm_length <= 2.0 * FOREARM_RADIUS {
            return Err(bad("forearm_length", self.forearm_length, "must exceed the forearm's diameter (0.03 m)"));
        }
        Ok(())
    }

    /// The start posture lies in the joint ranges.
    fn check_start_posture(&self) -> Result<(), ModelError> {
        if !(SHOULDER_MIN..=SHOULDER_MAX).contains(&self.shoulder_start) {
            return Err(bad("shoulder_start", self.shoulder_start, "must lie in 0..pi (0..180 deg)"));
        }
        if !(ELBOW_MIN..=ELBOW_MAX).contains(&self.elbow_start) {
            return Err(bad("elbow_start", self.elbow_start, "must lie in 0..160 deg (0..2.7925 rad)"));
        }
        Ok(())
    }

    /// The hand's joint count is 0, 1 or 4; the substep counts are in their ranges.
    fn check_counts(&self) -> Result<(), ModelError> {
        if !matches!(self.finger_joints, 0 | 1 | 4) {
            return Err(bad(
                "finger_joints",
                self.finger_joints as f64,
                "must be 0 (rigid hand), 1 (one joint for all fingers) or 4 (one per finger)",
            ));
        }
        if self.substeps == 0 || self.substeps > 64 {
            return Err(bad("substeps", self.substeps as f64, "must be in 1..=64"));
        }
        if self.max_substeps == 0 || self.max_substeps > 256 {
            return Err(bad("max_substeps", self.max_substeps as f64, "must be in 1..=256"));
        }
        Ok(())
    }

    /// The table is below the arm, the cup reaches above it, clear of the shoulder and not
    /// far out of reach, and the gaze target is not the eye.
    fn check_scene(&self) -> Result<(), ModelError> {
        if self.table_z > -UPPER_ARM_RADIUS + 1e-12 || self.table_z < -1.0 {
            return Err(bad(
                "table_z",
                self.table_z,
                "must be at or below -0.02 (the arm, radius 2 cm, moves in z = 0) and above -1",
            ));
        }
        if self.table_z + self.cup_height < UPPER_ARM_RADIUS {
            return Err(bad(
                "cup_height",
                self.cup_height,
                "the cup must reach above the arm (table_z + cup_height >= 0.02)",
            ));
        }
        let reach = self.upper_arm_length + self.forearm_length + self.hand().length();
        let d = self.cup_x.hypot(self.cup_y);
        if d - self.cup_radius < UPPER_ARM_RADIUS + 0.005 {
            return Err(bad("cup_x", self.cup_x, "the cup must not contain the shoulder"));
        }
        if d > 4.0 * reach {
            return Err(bad("cup_y", self.cup_y, "the cup is far outside the arm's reach"));
        }
        let e = self.eye_position;
        let t = self.gaze_start_target;
        if ((t[0] - e[0]).powi(2) + (t[1] - e[1]).powi(2) + (t[2] - e[2]).powi(2)).sqrt() < 1e-6 {
            return Err(bad("gaze_start_target", t[0], "must differ from eye_position"));
        }
        Ok(())
    }

    /// Forward kinematics of the straight (undeflected) hand: the ring-finger tip in the world
    /// frame for joint angles (`shoulder`, `elbow`), m (with `mirror`, the left arm's).
    pub fn fingertip_at(&self, shoulder: f64, elbow: f64) -> [f64; 3] {
        let (l1, l2) = (self.upper_arm_length, self.forearm_length);
        let a = shoulder + elbow;
        let (ux, uy) = (a.cos(), a.sin());
        let (nx, ny) = (-uy, ux);
        let hand = self.hand();
        let r = l2 + hand.length();
        let o = hand.finger_offsets[RING_FINGER];
        let x = l1 * shoulder.cos() + r * ux + o * nx;
        [if self.mirror { -x } else { x }, l1 * shoulder.sin() + r * uy + o * ny, 0.0]
    }

    /// Centre of the handle sphere in the world frame, m: on the cup wall at `handle_angle`.
    pub fn handle_centre(&self) -> [f64; 3] {
        [
            self.cup_x + self.cup_radius * self.handle_angle.cos(),
            self.cup_y + self.cup_radius * self.handle_angle.sin(),
            0.0,
        ]
    }

    /// The hand's dimensions (the documented constants scaled by `hand_scale`).
    pub fn hand(&self) -> HandGeometry {
        let k = self.hand_scale;
        HandGeometry {
            palm_start: PALM_START * k,
            palm_length: PALM_LENGTH * k,
            palm_half_width: PALM_HALF_WIDTH * k,
            palm_half_thickness: PALM_HALF_THICKNESS * k,
            finger_length: FINGER_LENGTH * k,
            finger_radius: FINGER_RADIUS * k,
            finger_offsets: FINGER_OFFSETS.map(|o| o * k),
        }
    }

    /// The configuration the physics runs: the same, or for `mirror` the right arm in the
    /// world reflected at x = 0 (cup, handle, eye and gaze target mirrored, `mirror` off).
    pub fn simulated(&self) -> ArmConfig {
        if !self.mirror {
            return self.clone();
        }
        let mut c = self.clone();
        c.mirror = false;
        c.cup_x = -self.cup_x;
        c.handle_angle = std::f64::consts::PI - self.handle_angle;
        c.eye_position[0] = -self.eye_position[0];
        c.gaze_start_target[0] = -self.gaze_start_target[0];
        c
    }
}
