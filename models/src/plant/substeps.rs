//! The arm as the impact rule ([`crate::impact`]) sees it: the joints' speed bounds, each
//! part's footprint in the plane z = 0 and the joints it moves with, the cup and the handle
//! as obstacles; and from those the substeps of a physics step.

use super::touches::collider_pose;
use super::ArmPlant;
use crate::impact::{self, Footprint, Obstacle, Part, Pivot};
use rapier3d::prelude::*;

impl ArmPlant {
    /// The substeps of one physics step of `dt` with the EPs `eps`, `epe` (clamped): at
    /// least `substeps`, more when a part could reach the cup or the handle or the arm
    /// presses against a joint limit ([`crate::impact`]), at most `max_substeps`.
    pub(super) fn substeps_for(&self, eps: f64, epe: f64, dt: f64) -> usize {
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
