//! An analytic 2-link reference plant (rigid hand, no cup, no contacts): the exact planar
//! manipulator equations M(q) q̈ + c(q, q̇) = T with the muscles of eq. 2, integrated with
//! classical RK4 at a small internal step. Used to measure the rapier plant's accuracy (and as
//! a cheap cross-check plant); joint limits are not modelled, EPs are clamped.

use crate::config::*;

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

/// The analytic plant's state.
#[derive(Clone, Debug)]
pub struct AnalyticArm {
    /// Joint angles (shoulder, elbow), rad.
    pub q: [f64; 2],
    /// Joint velocities, rad/s.
    pub qd: [f64; 2],
    kp: f64,
    kd: f64,
    l1: f64,
    li: LinkInertia,
    /// Internal RK4 step, s.
    pub dt: f64,
}

impl AnalyticArm {
    /// At rest at the config's start posture, internal step `dt`.
    pub fn new(cfg: &ArmConfig, dt: f64) -> Self {
        Self {
            q: [cfg.shoulder_start, cfg.elbow_start],
            qd: [0.0; 2],
            kp: cfg.kp,
            kd: cfg.kd,
            l1: cfg.upper_arm_length,
            li: link_inertia(cfg),
            dt,
        }
    }

    fn accel(&self, q: [f64; 2], qd: [f64; 2], ep: [f64; 2]) -> [f64; 2] {
        let LinkInertia { i1, i2, m2, c2 } = self.li;
        let (c, s) = (q[1].cos(), q[1].sin());
        let hh = m2 * self.l1 * c2;
        let m11 = i1 + i2 + m2 * self.l1 * self.l1 + 2.0 * hh * c;
        let m12 = i2 + hh * c;
        let m22 = i2;
        let t1 = self.kp * (ep[0] - q[0]) - self.kd * qd[0] + hh * s * (2.0 * qd[0] * qd[1] + qd[1] * qd[1]);
        let t2 = self.kp * (ep[1] - q[1]) - self.kd * qd[1] - hh * s * qd[0] * qd[0];
        let det = m11 * m22 - m12 * m12;
        [(m22 * t1 - m12 * t2) / det, (m11 * t2 - m12 * t1) / det]
    }

    /// Advances `h` seconds with EPs (clamped to the joint ranges).
    pub fn step(&mut self, ep_shoulder: f64, ep_elbow: f64, h: f64) {
        let ep = [clamp_shoulder(ep_shoulder), clamp_elbow(ep_elbow)];
        let n = ((h / self.dt) - 1e-9).ceil().max(1.0) as usize;
        let dt = h / n as f64;
        for _ in 0..n {
            let (q, v) = (self.q, self.qd);
            let add = |a: [f64; 2], b: [f64; 2], k: f64| [a[0] + k * b[0], a[1] + k * b[1]];
            let a1 = self.accel(q, v, ep);
            let (q2, v2) = (add(q, v, dt / 2.0), add(v, a1, dt / 2.0));
            let a2 = self.accel(q2, v2, ep);
            let (q3, v3) = (add(q, v2, dt / 2.0), add(v, a2, dt / 2.0));
            let a3 = self.accel(q3, v3, ep);
            let (q4, v4) = (add(q, v3, dt), add(v, a3, dt));
            let a4 = self.accel(q4, v4, ep);
            for i in 0..2 {
                self.q[i] += dt / 6.0 * (v[i] + 2.0 * v2[i] + 2.0 * v3[i] + v4[i]);
                self.qd[i] += dt / 6.0 * (a1[i] + 2.0 * a2[i] + 2.0 * a3[i] + a4[i]);
            }
        }
    }
}
