//! The plant's state: how the whole state (rapier's and what it holds outside rapier,
//! `Extra`) is copied ([`Clone`]), reset and saved and restored (`to_bytes` / `from_bytes`, framed by
//! [`crate::framing`]).

use super::world::{new_pipeline, plant_ndofs, World};
use super::{ArmPlant, Extra};
use crate::framing::{bincode_opts, frame, unframe};
use crate::{ArmConfig, ModelError};
use bincode::Options as _;

const STATE_MAGIC: &[u8; 8] = b"REACHARM";
/// 2: the plant state gained the first handle touch and the ghost flag.
const STATE_VERSION: u32 = 2;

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

impl ArmPlant {
    /// Back to the state right after `new` with the same config: restores clones of all the
    /// rapier sets (teleporting is not history-independent) and a fresh pipeline, so the
    /// outputs are bit-identical to a fresh plant's.
    pub fn reset(&mut self) {
        self.world = (*self.initial_world).clone();
        self.pipeline = new_pipeline();
        self.extra = self.initial_extra;
    }

    /// Resets to a new start posture (rad): equivalent to `new` with those start angles.
    pub fn reset_to(&mut self, shoulder_start: f64, elbow_start: f64) -> Result<(), ModelError> {
        self.reset_to_place(shoulder_start, elbow_start, self.cfg.cup_x, self.cfg.cup_y)
    }

    /// Resets to a new start posture (rad) with the cup at (`cup_x`, `cup_y`) (m, world
    /// frame): equivalent to `new` with those values (the rapier world is built anew, as for a
    /// new posture: teleporting is not history-independent), keeping the eye's reflex memos:
    /// the memo of this place when the plant had the cup there before (up to
    /// [`crate::eye::MEMO_PLACES`] places; see [`crate::eye::Eye::keep_memo_of`]), so a trial
    /// at a place seen before computes no reflex step again. An invalid place (not finite)
    /// gives an error and leaves the plant unchanged.
    pub fn reset_to_place(
        &mut self,
        shoulder_start: f64,
        elbow_start: f64,
        cup_x: f64,
        cup_y: f64,
    ) -> Result<(), ModelError> {
        let mut cfg = self.cfg.clone();
        cfg.shoulder_start = shoulder_start;
        cfg.elbow_start = elbow_start;
        cfg.cup_x = cup_x;
        cfg.cup_y = cup_y;
        let mut fresh = Self::new(&cfg)?;
        fresh.eye.keep_memo_of(&mut self.eye);
        *self = fresh;
        Ok(())
    }

    /// Reflex results memoized for the current cup place (diagnostics and tests).
    pub fn reflex_memo_len(&self) -> usize {
        self.eye.memo_len()
    }

    /// Serializes the full dynamic state (rapier sets with bincode, gaze, contact flags) with a
    /// header: magic, version, a fingerprint of the config, length and checksum.
    pub fn to_bytes(&self) -> Vec<u8> {
        let payload =
            bincode_opts().serialize(&(&self.world, &self.extra)).expect("serializing the plant state cannot fail");
        frame(STATE_MAGIC, STATE_VERSION, &self.cfg, &payload)
    }

    /// Restores a plant saved by [`Self::to_bytes`] of a plant with the same config. Stepping
    /// the restored plant gives bit-identical outputs to stepping the original. Bytes that are
    /// not such a state give an error (never a panic).
    pub fn from_bytes(cfg: &ArmConfig, bytes: &[u8]) -> Result<Self, ModelError> {
        let bad = |m: &str| ModelError::BadState(m.to_string());
        let payload = unframe("ArmPlant", STATE_MAGIC, STATE_VERSION, cfg, bytes)?;
        let len = payload.len() as u64;
        let mut plant = Self::new(cfg)?;
        let decoded =
            std::panic::catch_unwind(|| bincode_opts().with_limit(len + 16).deserialize::<(World, Extra)>(payload));
        let (world, extra) = match decoded {
            Ok(Ok(x)) => x,
            Ok(Err(e)) => return Err(ModelError::BadState(format!("undecodable state: {e}"))),
            Err(_) => return Err(bad("undecodable state")),
        };
        let ok = plant.same_structure(&world) && extra.gaze.pan.is_finite() && extra.gaze.tilt.is_finite();
        if !ok {
            return Err(bad("the state does not describe this plant's bodies"));
        }
        plant.world = world;
        plant.extra = extra;
        Ok(plant)
    }

    /// Structural check of a decoded world: the same bodies, colliders and multibody as
    /// this (fresh) plant's.
    fn same_structure(&self, world: &World) -> bool {
        let h = &self.h;
        world.bodies.len() == h.n_bodies
            && world.colliders.len() == h.n_colliders
            && world.bodies.get(h.upper).is_some()
            && world.bodies.get(h.forearm).is_some()
            && h.ring.is_none_or(|(r, _)| world.bodies.get(r).is_some())
            && h.arm_colliders.iter().chain(h.hand_colliders.iter()).all(|&c| world.colliders.get(c).is_some())
            && world.colliders.get(h.cup).is_some()
            && world.colliders.get(h.handle).is_some()
            && world.multibody_joints.get(h.shoulder_joint).is_some_and(|(mb, _)| {
                mb.num_links() == h.n_links && mb.ndofs() == plant_ndofs(&self.cfg) - h.locked.is_some() as usize
            })
            && world.multibody_joints.get(h.elbow_joint).is_some()
    }
}
