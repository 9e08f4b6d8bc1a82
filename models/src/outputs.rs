//! What both plants report after a step: [`ArmOutputs`], and which hand part touched the
//! handle ([`HandTouch`], [`HandPart`]).

use serde::{Deserialize, Serialize};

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
    /// A finger, by its index in [`crate::FINGER_OFFSETS`] (0 index, 1 middle, 2 ring, 3 little).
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
