//! The analytic plant: the same arm as [`crate::ArmPlant`] written as the planar 2-link
//! manipulator equations (nalgebra), with the hand lumped rigidly onto the forearm.
//!
//! - [`Dynamics`]: the Lagrangian equations `M(q) q̈ + c(q, q̇) = T` with the mass matrix,
//!   the Coriolis/centrifugal vector and the PD muscles of paper eq. 2,
//!   `T = Kp (EP - q) - Kd q̇`.
//! - [`ArmPlantAnalytic`]: a complete plant with the same outputs as `ArmPlant` (joint
//!   angles and velocities, gaze, fingertip, `handle_contact`, `cup_contact`), integrated
//!   with classical RK4; the cup and handle are geometric touch tests without collision
//!   response (the arm passes through the cup), and the gaze is the same eye and reflex
//!   ([`crate::eye`]). It is the plant of `ArmPlantAnalytic.fmu`.
//! - [`AnalyticArm`]: the bare dynamics with a caller-chosen RK4 step (no cup, no eye), the
//!   accuracy reference of the rapier plant's tests.
//!
//! ## The equations
//!
//! Generalized coordinates q = (shoulder, elbow), both counter-clockwise about +z; gravity
//! is off, so the Lagrangian is the kinetic energy `T = ½ q̇ᵀ M(q) q̇`. Link 1 (upper arm)
//! has inertia `I1` about the shoulder axis; link 2 (forearm + wrist + palm + four fingers
//! as one rigid body, [`link_inertia`]) has mass `m2`, centre of mass at distance `c2` from
//! the elbow on the forearm axis (the finger offsets are symmetric) and inertia `I2` about
//! the elbow axis. With `h = m2 l1 c2`:
//!
//! ```text
//! M(q) = | I1 + I2 + m2 l1² + 2 h cos q2    I2 + h cos q2 |
//!        | I2 + h cos q2                    I2            |
//! c(q, q̇) = h sin q2 · ( -(2 q̇1 q̇2 + q̇2²),  q̇1² )
//! ```
//!
//! Energy check (a test): with `Kd = 0` the energy `½ q̇ᵀ M q̇ + ½ Kp |q - EP|²` is
//! conserved, and with `Kp = Kd = 0` so is the angular momentum `(M q̇)_1` about the shoulder.
//!
//! ## The integrator and its accuracy
//!
//! Classical RK4 at a fixed internal step. The system is stiff: the fastest mode, the
//! damping of the light forearm, decays at `|λ| ≈ Kd / m_min` (27,000 1/s for the defaults,
//! `m_min` the smallest eigenvalue of M over all elbow angles), while the arm itself moves
//! at `Kp / Kd = 20` 1/s. The internal step is chosen from the parameters so that
//! `|λ|max · dt ≤ 2` ([`ArmPlantAnalytic::internal_steps`]: 138 RK4 steps per 0.01 s for
//! the defaults), inside RK4's stability limit on the negative real axis (2.785; at 70
//! steps the defaults diverge, at 100 they are stable). Measured against RK4 at 1e-6 s over
//! 2 s of an EP random walk with jumps of up to 0.6 rad every 0.03 s: max angle error
//! 6e-8 rad (test `analytic_integrator_accuracy` asserts 1e-6 rad). Cost: about 20-40 us
//! per 0.01 s step (release build, shared 2-core machine). Joint limits
//! are not modelled (the EPs are clamped to the ranges, as in `ArmPlant`, so the arm
//! overshoots a range end by at most a few tenths of a degree).
//!
//! ## Touches (geometric, no collision response)
//!
//! The bodies are those of `ArmPlant` with the rigid hand: upper arm and forearm capsules
//! (radii 2 and 1.5 cm), the wrist sphere, the palm box and four finger capsules, all
//! centred on the plane z = 0; the cup is a vertical cylinder that spans the arm's height,
//! the handle a sphere centred at z = 0 on the cup's +x wall. So every 3-D intersection test
//! is exactly a 2-D distance test in the plane z = 0 (capsule = segment + radius, box =
//! rectangle). The tests run every 0.5 ms of simulated time (every
//! `internal_steps / 20`-th RK4 step, and at the end of each 0.01 s physics step);
//! `handle_contact` (hand: wrist, palm, fingers vs handle) and `cup_contact` (any body vs
//! cup) are true if some test of the last `step` call intersected. Nothing pushes back: the arm passes through the
//! cup, so a hand can reach the handle from the far side, which `ArmPlant` forbids.

use crate::eye::{Eye, Gaze};
use crate::step::StepPlan;
use crate::*;
use nalgebra::{Matrix2, Vector2};

/// Mass properties of the two links about their proximal joints (rigid hand lumped into the
/// forearm), from the solid-body formulas.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinkInertia {
    /// Upper arm inertia about the shoulder axis, kg m^2.
    pub i1: f64,
    /// Forearm + wrist + palm + fingers inertia about the elbow axis, kg m^2.
    pub i2: f64,
    /// Forearm assembly mass, kg.
    pub m2: f64,
    /// Distance from the elbow to the forearm assembly's centre of mass, m.
    pub c2: f64,
}

/// Transverse moment of inertia of a solid cylinder (axis along its length) about its centre.
pub fn cylinder_transverse(m: f64, r: f64, len: f64) -> f64 {
    m * (3.0 * r * r + len * len) / 12.0
}

/// Transverse moment of inertia of a solid capsule (total length `len` incl. caps, radius `r`,
/// uniform density) about its centre.
pub fn capsule_transverse(m: f64, r: f64, len: f64) -> f64 {
    let h = len - 2.0 * r; // cylinder part
    let vc = std::f64::consts::PI * r * r * h;
    let vs = 4.0 / 3.0 * std::f64::consts::PI * r * r * r;
    let mc = m * vc / (vc + vs);
    let ms = m * vs / (vc + vs);
    mc * (h * h / 12.0 + r * r / 4.0) + ms * (2.0 * r * r / 5.0 + h * h / 4.0 + 3.0 * h * r / 8.0)
}

/// Link inertias for a configuration (rigid hand: fingers as solid capsules on the forearm).
pub fn link_inertia(cfg: &ArmConfig) -> LinkInertia {
    let (l1, l2) = (cfg.upper_arm_length, cfg.forearm_length);
    let i1 = cylinder_transverse(UPPER_ARM_MASS, UPPER_ARM_RADIUS, l1) + UPPER_ARM_MASS * (l1 / 2.0).powi(2);
    // parts of the forearm assembly: (mass, distance from elbow along the axis, lateral offset, own inertia)
    let palm_i = PALM_MASS * ((PALM_LENGTH).powi(2) + (2.0 * PALM_HALF_WIDTH).powi(2)) / 12.0;
    let mut parts = vec![
        (FOREARM_MASS, l2 / 2.0, 0.0, cylinder_transverse(FOREARM_MASS, FOREARM_RADIUS, l2)),
        (WRIST_MASS, l2, 0.0, 0.4 * WRIST_MASS * WRIST_RADIUS * WRIST_RADIUS),
        (PALM_MASS, l2 + PALM_START + PALM_LENGTH / 2.0, 0.0, palm_i),
    ];
    for &o in FINGER_OFFSETS.iter() {
        parts.push((
            FINGER_MASS,
            l2 + FINGER_BASE + FINGER_LENGTH / 2.0,
            o,
            capsule_transverse(FINGER_MASS, FINGER_RADIUS, FINGER_LENGTH),
        ));
    }
    let m2: f64 = parts.iter().map(|p| p.0).sum();
    let c2 = parts.iter().map(|p| p.0 * p.1).sum::<f64>() / m2;
    let i2 = parts.iter().map(|p| p.3 + p.0 * (p.1 * p.1 + p.2 * p.2)).sum();
    LinkInertia { i1, i2, m2, c2 }
}

/// The Lagrangian 2-link equations with the PD muscles (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dynamics {
    /// Link mass properties.
    pub li: LinkInertia,
    /// Upper arm length l1, m.
    pub l1: f64,
    /// Muscle stiffness Kp, N m / rad.
    pub kp: f64,
    /// Muscle damping Kd, N m s / rad.
    pub kd: f64,
}

impl Dynamics {
    /// The dynamics of a configuration.
    pub fn new(cfg: &ArmConfig) -> Self {
        Self { li: link_inertia(cfg), l1: cfg.upper_arm_length, kp: cfg.kp, kd: cfg.kd }
    }

    fn h(&self) -> f64 {
        self.li.m2 * self.l1 * self.li.c2
    }

    /// Mass matrix M(q); it depends on the elbow angle only.
    pub fn mass_matrix(&self, elbow: f64) -> Matrix2<f64> {
        let LinkInertia { i1, i2, m2, .. } = self.li;
        let hc = self.h() * elbow.cos();
        let m12 = i2 + hc;
        Matrix2::new(i1 + i2 + m2 * self.l1 * self.l1 + 2.0 * hc, m12, m12, i2)
    }

    /// Coriolis and centrifugal vector c(q, q̇) of `M q̈ + c = T`.
    pub fn coriolis(&self, q: &Vector2<f64>, qd: &Vector2<f64>) -> Vector2<f64> {
        let hs = self.h() * q[1].sin();
        Vector2::new(-hs * (2.0 * qd[0] * qd[1] + qd[1] * qd[1]), hs * qd[0] * qd[0])
    }

    /// Muscle torques of eq. 2.
    pub fn muscle_torque(&self, q: &Vector2<f64>, qd: &Vector2<f64>, ep: &Vector2<f64>) -> Vector2<f64> {
        (ep - q) * self.kp - qd * self.kd
    }

    /// Joint accelerations q̈ = M⁻¹ (T - c).
    pub fn acceleration(&self, q: &Vector2<f64>, qd: &Vector2<f64>, ep: &Vector2<f64>) -> Vector2<f64> {
        let m = self.mass_matrix(q[1]);
        let rhs = self.muscle_torque(q, qd, ep) - self.coriolis(q, qd);
        // 2 x 2 solve by the closed-form inverse (M is symmetric positive definite).
        let det = m[(0, 0)] * m[(1, 1)] - m[(0, 1)] * m[(1, 0)];
        Vector2::new((m[(1, 1)] * rhs[0] - m[(0, 1)] * rhs[1]) / det, (m[(0, 0)] * rhs[1] - m[(1, 0)] * rhs[0]) / det)
    }

    /// Kinetic energy ½ q̇ᵀ M q̇, J.
    pub fn kinetic_energy(&self, q: &Vector2<f64>, qd: &Vector2<f64>) -> f64 {
        0.5 * qd.dot(&(self.mass_matrix(q[1]) * qd))
    }

    /// An upper bound of the fastest decay rate |λ| of the linearized system, 1/s:
    /// `max(Kd / m_min, sqrt(Kp / m_min))` with `m_min` the smallest eigenvalue of M over
    /// all elbow angles (the Coriolis terms add a velocity-dependent `2 h |q̇|`, negligible
    /// next to `Kd` at the arm's speeds).
    pub fn fastest_rate(&self) -> f64 {
        let mut m_min = f64::INFINITY;
        for k in 0..=256 {
            let e = std::f64::consts::PI * k as f64 / 256.0;
            let m = self.mass_matrix(e);
            let (a, b, d) = (m[(0, 0)], m[(0, 1)], m[(1, 1)]);
            let lo = 0.5 * (a + d) - (0.25 * (a - d) * (a - d) + b * b).sqrt();
            m_min = m_min.min(lo);
        }
        // a small margin for the sampling of the elbow angle
        let m_min = 0.98 * m_min;
        (self.kd / m_min).max((self.kp / m_min).sqrt())
    }

    /// One classical RK4 step of length `dt` with constant EPs.
    #[inline]
    pub fn rk4(&self, q: &mut Vector2<f64>, qd: &mut Vector2<f64>, ep: &Vector2<f64>, dt: f64) {
        let (q0, v0) = (*q, *qd);
        let a1 = self.acceleration(&q0, &v0, ep);
        let (q2, v2) = (q0 + v0 * (dt / 2.0), v0 + a1 * (dt / 2.0));
        let a2 = self.acceleration(&q2, &v2, ep);
        let (q3, v3) = (q0 + v2 * (dt / 2.0), v0 + a2 * (dt / 2.0));
        let a3 = self.acceleration(&q3, &v3, ep);
        let (q4, v4) = (q0 + v3 * dt, v0 + a3 * dt);
        let a4 = self.acceleration(&q4, &v4, ep);
        *q = q0 + (v0 + v2 * 2.0 + v3 * 2.0 + v4) * (dt / 6.0);
        *qd = v0 + (a1 + a2 * 2.0 + a3 * 2.0 + a4) * (dt / 6.0);
    }
}

/// The bare analytic arm (no cup, no eye) with a caller-chosen internal RK4 step: the
/// accuracy reference of the rapier plant's tests. EPs are clamped to the joint ranges.
#[derive(Clone, Debug)]
pub struct AnalyticArm {
    /// Joint angles (shoulder, elbow), rad.
    pub q: [f64; 2],
    /// Joint velocities, rad/s.
    pub qd: [f64; 2],
    dynamics: Dynamics,
    /// Internal RK4 step, s.
    pub dt: f64,
}

impl AnalyticArm {
    /// At rest at the config's start posture, internal step `dt`.
    pub fn new(cfg: &ArmConfig, dt: f64) -> Self {
        Self { q: [cfg.shoulder_start, cfg.elbow_start], qd: [0.0; 2], dynamics: Dynamics::new(cfg), dt }
    }

    /// Advances `h` seconds with EPs (clamped to the joint ranges).
    pub fn step(&mut self, ep_shoulder: f64, ep_elbow: f64, h: f64) {
        let ep = Vector2::new(clamp_shoulder(ep_shoulder), clamp_elbow(ep_elbow));
        let n = ((h / self.dt) - 1e-9).ceil().max(1.0) as usize;
        let dt = h / n as f64;
        let (mut q, mut v) = (Vector2::from(self.q), Vector2::from(self.qd));
        for _ in 0..n {
            self.dynamics.rk4(&mut q, &mut v, &ep, dt);
        }
        self.q = [q[0], q[1]];
        self.qd = [v[0], v[1]];
    }
}

/// `|λ|max · dt` of the internal RK4 step of [`ArmPlantAnalytic`].
pub const RK4_STEP_FACTOR: f64 = 2.0;

/// Touch tests per 0.01 s physics step (every 0.5 ms, and always at the step's end).
pub const TOUCH_TESTS_PER_STEP: usize = 20;

/// Dynamic state of [`ArmPlantAnalytic`].
#[derive(Clone, Copy, Debug, PartialEq)]
struct State {
    q: Vector2<f64>,
    qd: Vector2<f64>,
    gaze: Gaze,
    handle_contact: bool,
    cup_contact: bool,
}

/// The analytic plant (see the module docs): 2-link Lagrangian dynamics with the PD muscles,
/// RK4, geometric touches, the eye. Same outputs as [`crate::ArmPlant`].
#[derive(Clone, Debug)]
pub struct ArmPlantAnalytic {
    cfg: ArmConfig,
    dynamics: Dynamics,
    /// RK4 steps per 0.01 s physics step.
    internal: usize,
    s: State,
    initial: State,
    eye: Eye,
}

const STATE_MAGIC: &[u8; 8] = b"REACHANL";
const STATE_VERSION: u32 = 1;
const PAYLOAD_LEN: usize = 6 * 8 + 3;

impl ArmPlantAnalytic {
    /// Builds the plant at rest at the start posture (`shoulder_start`, `elbow_start`),
    /// gaze on `gaze_start_target`; outputs are valid immediately. The config's `substeps`
    /// and `finger_joints` are ignored (the hand is always rigid; see `internal_steps`).
    pub fn new(cfg: &ArmConfig) -> Result<Self, ModelError> {
        cfg.validate()?;
        // Choices only the rapier plant implements (its contacts, muscles and hand).
        let d = ArmConfig::default();
        for (field, value, default) in [
            ("hand_scale", cfg.hand_scale, d.hand_scale),
            ("muscle_torque_max", cfg.muscle_torque_max, d.muscle_torque_max),
            ("joint_friction", cfg.joint_friction, d.joint_friction),
            ("mirror", cfg.mirror as u8 as f64, 0.0),
            ("cup_contact_parts", cfg.cup_contact_parts as f64, 0.0),
            ("cup_contact_reward", cfg.cup_contact_reward, d.cup_contact_reward),
        ] {
            if value != default {
                return Err(ModelError::InvalidConfig {
                    field,
                    value,
                    reason: "is not implemented by the analytic plant (only by ArmPlant)",
                });
            }
        }
        let dynamics = Dynamics::new(cfg);
        let rate = dynamics.fastest_rate();
        let internal = ((STEP * rate / RK4_STEP_FACTOR).ceil() as usize).clamp(10, 100_000);
        let eye = Eye::of(cfg);
        let q = Vector2::new(cfg.shoulder_start, cfg.elbow_start);
        let mut s =
            State { q, qd: Vector2::zeros(), gaze: Gaze::start(cfg), handle_contact: false, cup_contact: false };
        let mut plant = Self { cfg: cfg.clone(), dynamics, internal, s, initial: s, eye };
        let (hc, cc) = plant.touches(&q);
        s.handle_contact = hc;
        s.cup_contact = cc;
        plant.s = s;
        plant.initial = s;
        Ok(plant)
    }

    /// The configuration this plant was built from.
    pub fn config(&self) -> &ArmConfig {
        &self.cfg
    }

    /// The dynamics (mass matrix, Coriolis vector, muscles).
    pub fn dynamics(&self) -> &Dynamics {
        &self.dynamics
    }

    /// RK4 steps per 0.01 s physics step: `ceil(0.01 s · |λ|max / RK4_STEP_FACTOR)`, at
    /// least 10 (138 for the defaults).
    pub fn internal_steps(&self) -> usize {
        self.internal
    }

    /// Uses `n` RK4 steps per 0.01 s physics step instead (for accuracy studies).
    pub fn set_internal_steps(&mut self, n: usize) {
        self.internal = n.max(1);
    }

    /// Advances the plant by `h` seconds with the muscles' EPs (rad, clamped to the joint
    /// ranges): `ceil(h / 0.01 - 1e-9)` equal physics steps, each of `internal_steps` RK4
    /// steps with touch tests every 0.5 ms, and one foveation-reflex update per physics step
    /// (as in `ArmPlant`). Non-finite EPs or a bad `h` give an error and change nothing.
    pub fn step(&mut self, ep_shoulder: f64, ep_elbow: f64, h: f64) -> Result<(), ModelError> {
        let plan = StepPlan::new(ep_shoulder, ep_elbow, h)?;
        let ep = Vector2::new(plan.ep_shoulder, plan.ep_elbow);
        let dt = plan.dt / self.internal as f64;
        let (mut q, mut qd) = (self.s.q, self.s.qd);
        let (mut hc, mut cc) = (false, false);
        let every = self.internal.div_ceil(TOUCH_TESTS_PER_STEP).max(1);
        for _ in 0..plan.steps {
            for i in 0..self.internal {
                self.dynamics.rk4(&mut q, &mut qd, &ep, dt);
                if (i + 1) % every == 0 || i + 1 == self.internal {
                    let (a, b) = self.touches(&q);
                    hc |= a;
                    cc |= b;
                }
            }
            self.s.gaze.step(&mut self.eye);
        }
        self.s.q = q;
        self.s.qd = qd;
        self.s.handle_contact = hc;
        self.s.cup_contact = cc;
        Ok(())
    }

    /// The current outputs (the fingertip is the ring-finger tip of the rigid hand).
    pub fn outputs(&self) -> ArmOutputs {
        let (q, qd) = (self.s.q, self.s.qd);
        ArmOutputs {
            shoulder: q[0],
            elbow: q[1],
            shoulder_velocity: qd[0],
            elbow_velocity: qd[1],
            gaze_pan: self.s.gaze.pan,
            gaze_tilt: self.s.gaze.tilt,
            fingertip: self.cfg.fingertip_at(q[0], q[1]),
            handle_contact: self.s.handle_contact,
            cup_contact: self.s.cup_contact,
            // The analytic plant does not say which hand part touched (its FMU leaves the
            // handle_touch_* outputs out).
            handle_touch: None,
        }
    }

    /// Back to the state right after `new` (bit-identical outputs).
    pub fn reset(&mut self) {
        self.s = self.initial;
    }

    /// Signed clearances at joint angles `q`, m: (hand vs handle, arm and hand vs cup body);
    /// negative = intersecting (penetration depth).
    pub fn clearances(&self, q: [f64; 2]) -> (f64, f64) {
        let g = Bodies::at(&self.cfg, q[0], q[1]);
        let hcen = {
            let h = self.cfg.handle_centre();
            [h[0], h[1]]
        };
        let cup = [self.cfg.cup_x, self.cfg.cup_y];
        (g.hand_distance(hcen) - self.cfg.handle_radius, g.arm_distance(cup) - self.cfg.cup_radius)
    }

    /// Exact touch tests at joint angles `q`: (hand vs handle, arm/hand vs cup body).
    fn touches(&self, q: &Vector2<f64>) -> (bool, bool) {
        let cfg = &self.cfg;
        let cup = [cfg.cup_x, cfg.cup_y];
        let hcen = {
            let h = cfg.handle_centre();
            [h[0], h[1]]
        };
        // Quick rejection: the forearm + hand lie within REACH2 of the elbow, the upper arm is
        // a segment from the origin; if both are far from the cup's and handle's discs, no test.
        let (s1, c1) = q[0].sin_cos();
        let elbow = [cfg.upper_arm_length * c1, cfg.upper_arm_length * s1];
        let far2 = cfg.forearm_length + HAND_LENGTH + PALM_HALF_WIDTH + 0.01; // bounds every forearm/hand point
        let d_cup = dist(elbow, cup) - cfg.cup_radius - 2.0 * cfg.handle_radius;
        let d_up = seg_point_distance([0.0, 0.0], elbow, cup) - UPPER_ARM_RADIUS - cfg.cup_radius;
        if d_cup > far2 && d_up > 0.0 {
            return (false, false);
        }
        let g = Bodies::at(cfg, q[0], q[1]);
        let hc = g.hand_distance(hcen) < cfg.handle_radius;
        let cc = g.arm_distance(cup) < cfg.cup_radius;
        (hc, cc)
    }

    /// The full dynamic state with a header: magic, version, config fingerprint, length,
    /// checksum, then q, q̇, gaze (f64 little endian) and three flags.
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut p = Vec::with_capacity(PAYLOAD_LEN);
        for x in [self.s.q[0], self.s.q[1], self.s.qd[0], self.s.qd[1], self.s.gaze.pan, self.s.gaze.tilt] {
            p.extend_from_slice(&x.to_le_bytes());
        }
        p.push(self.s.gaze.settled as u8);
        p.push(self.s.handle_contact as u8);
        p.push(self.s.cup_contact as u8);
        crate::framing::frame(STATE_MAGIC, STATE_VERSION, &self.cfg, &p)
    }

    /// Restores a plant saved by [`Self::to_bytes`] of a plant with the same config;
    /// anything else is an error (never a panic).
    pub fn from_bytes(cfg: &ArmConfig, bytes: &[u8]) -> Result<Self, ModelError> {
        let bad = |m: &str| ModelError::BadState(m.to_string());
        let payload = crate::framing::unframe("ArmPlantAnalytic", STATE_MAGIC, STATE_VERSION, cfg, bytes)?;
        if payload.len() != PAYLOAD_LEN {
            return Err(bad("truncated or padded state (length mismatch)"));
        }
        let f = |k: usize| f64::from_le_bytes(payload[8 * k..8 * k + 8].try_into().unwrap());
        let x: Vec<f64> = (0..6).map(f).collect();
        let flags = &payload[48..51];
        if x.iter().any(|v| !v.is_finite()) || flags.iter().any(|&b| b > 1) {
            return Err(bad("the state holds non-finite values or bad flags"));
        }
        let mut plant = Self::new(cfg)?;
        plant.s = State {
            q: Vector2::new(x[0], x[1]),
            qd: Vector2::new(x[2], x[3]),
            gaze: Gaze { pan: x[4], tilt: x[5], settled: flags[0] == 1 },
            handle_contact: flags[1] == 1,
            cup_contact: flags[2] == 1,
        };
        Ok(plant)
    }
}

/// The arm's bodies in the plane z = 0 at one posture.
struct Bodies {
    elbow: [f64; 2],
    wrist: [f64; 2],
    /// Forearm axis (unit) and its left normal.
    u: [f64; 2],
    n: [f64; 2],
    l2: f64,
}

impl Bodies {
    fn at(cfg: &ArmConfig, s: f64, e: f64) -> Self {
        let l1 = cfg.upper_arm_length;
        let l2 = cfg.forearm_length;
        let (ss, cs) = s.sin_cos();
        let (sa, ca) = (s + e).sin_cos();
        let elbow = [l1 * cs, l1 * ss];
        let u = [ca, sa];
        let wrist = [elbow[0] + l2 * u[0], elbow[1] + l2 * u[1]];
        Bodies { elbow, wrist, u, n: [-sa, ca], l2 }
    }

    /// A point of the forearm frame: `x` along the axis from the elbow, `y` to the left.
    fn point(&self, x: f64, y: f64) -> [f64; 2] {
        [self.elbow[0] + x * self.u[0] + y * self.n[0], self.elbow[1] + x * self.u[1] + y * self.n[1]]
    }

    /// Distance from `p` to the hand's surface (wrist, palm, fingers); negative inside.
    fn hand_distance(&self, p: [f64; 2]) -> f64 {
        let mut d = dist(self.wrist, p) - WRIST_RADIUS;
        // palm: rectangle in the forearm frame
        let rel = [p[0] - self.elbow[0], p[1] - self.elbow[1]];
        let px = rel[0] * self.u[0] + rel[1] * self.u[1] - (self.l2 + PALM_START + PALM_LENGTH / 2.0);
        let py = rel[0] * self.n[0] + rel[1] * self.n[1];
        d = d.min(rect_distance(px, py, PALM_LENGTH / 2.0, PALM_HALF_WIDTH));
        for &o in FINGER_OFFSETS.iter() {
            let a = self.point(self.l2 + FINGER_BASE + FINGER_RADIUS, o);
            let b = self.point(self.l2 + FINGER_BASE + FINGER_LENGTH - FINGER_RADIUS, o);
            d = d.min(seg_point_distance(a, b, p) - FINGER_RADIUS);
        }
        d
    }

    /// Distance from `p` to any body of the arm or hand; negative inside.
    fn arm_distance(&self, p: [f64; 2]) -> f64 {
        let up = seg_point_distance([0.0, 0.0], self.elbow, p) - UPPER_ARM_RADIUS;
        let fore = seg_point_distance(self.elbow, self.wrist, p) - FOREARM_RADIUS;
        up.min(fore).min(self.hand_distance(p))
    }
}

fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

fn seg_point_distance(a: [f64; 2], b: [f64; 2], p: [f64; 2]) -> f64 {
    let ab = [b[0] - a[0], b[1] - a[1]];
    let ap = [p[0] - a[0], p[1] - a[1]];
    let l2 = ab[0] * ab[0] + ab[1] * ab[1];
    let t = if l2 > 0.0 { ((ap[0] * ab[0] + ap[1] * ab[1]) / l2).clamp(0.0, 1.0) } else { 0.0 };
    dist([a[0] + t * ab[0], a[1] + t * ab[1]], p)
}

/// Signed distance from (x, y) to an axis-aligned rectangle of half sizes (hx, hy) at the origin.
fn rect_distance(x: f64, y: f64, hx: f64, hy: f64) -> f64 {
    let dx = x.abs() - hx;
    let dy = y.abs() - hy;
    if dx <= 0.0 && dy <= 0.0 {
        dx.max(dy)
    } else {
        dx.max(0.0).hypot(dy.max(0.0))
    }
}
