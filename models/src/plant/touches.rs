//! The plant's exact touch tests on the world's current poses ([`crate::touch`] for each
//! pair of shapes): whether the hand touches the handle and the arm the cup, which hand part
//! touches the handle first, and the pass-through (`ghost`) of an arm started inside them.

use super::world::{cup_groups, World};
use super::ArmPlant;
use crate::touch::intersects;
use crate::{HandPart, HandTouch};
use rapier3d::prelude::*;

/// A collider's world pose (from its parent body's pose, not the collider's cached one).
pub(super) fn collider_pose(w: &World, c: &Collider) -> Pose {
    match (c.parent(), c.position_wrt_parent()) {
        (Some(p), Some(rel)) => *w.bodies[p].position() * *rel,
        _ => *c.position(),
    }
}

impl ArmPlant {
    /// Exact touch tests on the current poses: (hand vs handle, arm/hand vs cup body); the
    /// cup test uses every arm and hand collider when `all_parts`, else the hand's only.
    pub(super) fn touches(&self, all_parts: bool) -> (bool, bool) {
        let w = &self.world;
        let cup = &w.colliders[self.h.cup];
        let cup_pose = *cup.position();
        let handle_pose = self.h.handle_pose;
        let handle_ball = &self.h.handle_ball;
        let hc_centre = handle_pose.translation;
        let handle_r = self.sim.handle_radius as f32;
        let (cx, cy, cr) = (self.sim.cup_x as f32, self.sim.cup_y as f32, self.sim.cup_radius as f32);
        let mut hand_touch = false;
        for &ch in &self.h.hand_colliders {
            let c = &w.colliders[ch];
            let pose = collider_pose(w, c);
            let bs = c.shape().compute_local_bounding_sphere();
            let centre = pose.transform_point(bs.center);
            if (centre - hc_centre).length() > bs.radius + handle_r + 1e-3 {
                continue;
            }
            if intersects(&pose, c.shape(), &handle_pose, handle_ball) {
                hand_touch = true;
                break;
            }
        }
        let mut cup_touch = false;
        let parts = if all_parts { &self.h.arm_colliders } else { &self.h.hand_colliders };
        for &ch in parts {
            let c = &w.colliders[ch];
            let pose = collider_pose(w, c);
            let bs = c.shape().compute_local_bounding_sphere();
            let centre = pose.transform_point(bs.center);
            if (centre.x - cx).hypot(centre.y - cy) > bs.radius + cr + 1e-3 {
                continue;
            }
            if intersects(&pose, c.shape(), &cup_pose, cup.shape()) {
                cup_touch = true;
                break;
            }
        }
        (hand_touch, cup_touch)
    }

    /// Some arm or hand collider intersects the cup body or the handle sphere.
    pub(super) fn overlaps_cup_or_handle(&self) -> bool {
        let w = &self.world;
        let cup = &w.colliders[self.h.cup];
        self.h.arm_colliders.iter().any(|&ch| {
            let c = &w.colliders[ch];
            let pose = collider_pose(w, c);
            intersects(&pose, c.shape(), cup.position(), cup.shape())
                || intersects(&pose, c.shape(), &self.h.handle_pose, &self.h.handle_ball)
        })
    }

    /// Turns the arm's contacts with the cup and the handle off (`ghost`) or on.
    pub(super) fn set_ghost(&mut self, ghost: bool) {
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
    pub(super) fn handle_touch(&self) -> Option<HandTouch> {
        let w = &self.world;
        let centre = self.h.handle_pose.translation;
        let r = self.h.handle_ball.radius;
        let mut best: Option<(f32, usize)> = None;
        for (k, &ch) in self.h.hand_colliders.iter().enumerate() {
            let c = &w.colliders[ch];
            let pose = collider_pose(w, c);
            if !intersects(&pose, c.shape(), &self.h.handle_pose, &self.h.handle_ball) {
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
}
