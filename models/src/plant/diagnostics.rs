//! Read-outs of the plant for analyses and tests (which parts touch, distances,
//! penetrations, finger deflections, rapier's contacts, the substeps used) and the hooks
//! tests use to reach states no step of the physics reaches.

use super::touches::collider_pose;
use super::ArmPlant;
use crate::touch::intersects;
use rapier3d::prelude::*;

impl ArmPlant {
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
    /// `substeps` per 0.01 s; more on impact steps, see the `impact` module).
    pub fn last_substeps(&self) -> u32 {
        self.last_substeps
    }

    /// Which hand parts intersect the handle at the current poses: 0 wrist, 1 palm, 2..=5 the
    /// fingers in the order of [`FINGER_OFFSETS`](crate::config::FINGER_OFFSETS) (index, middle, ring, little). The same exact
    /// tests as `handle_contact` (for analyses such as Fig. 6's "touches with the fingertips").
    pub fn handle_touching_parts(&self) -> Vec<usize> {
        let w = &self.world;
        let (handle, handle_pose) = (&self.h.handle_ball, self.h.handle_pose);
        let mut v = Vec::new();
        for (k, &ch) in self.h.hand_colliders.iter().enumerate() {
            let c = &w.colliders[ch];
            let pose = collider_pose(w, c);
            if intersects(&pose, c.shape(), &handle_pose, handle) {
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

    /// Finger joint deflections, rad (empty for the rigid hand); order of [`FINGER_OFFSETS`](crate::config::FINGER_OFFSETS).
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
            let pose = collider_pose(w, c);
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
            let pose = collider_pose(w, c);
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
                let pose = collider_pose(w, c);
                (c.shared_shape().clone(), pose)
            })
            .collect()
    }
}
