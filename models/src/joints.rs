//! The two controlled joints: their names and ranges, and the clamping of EPs to them.

use std::f64::consts::PI;

/// Lower end of the shoulder range, rad (0 deg: upper arm along +x).
pub const SHOULDER_MIN: f64 = 0.0;
/// Upper end of the shoulder range, rad (180 deg).
pub const SHOULDER_MAX: f64 = PI;
/// Lower end of the elbow range, rad (0 deg: forearm straight).
pub const ELBOW_MIN: f64 = 0.0;
/// Upper end of the elbow range, rad (160 deg).
pub const ELBOW_MAX: f64 = 160.0 * PI / 180.0;

/// One of the two controlled joints.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Joint {
    /// The shoulder (joint between the fixed base and the upper arm).
    Shoulder,
    /// The elbow (joint between the upper arm and the forearm).
    Elbow,
}

/// Clamps an EP to the shoulder range.
pub fn clamp_shoulder(x: f64) -> f64 {
    x.clamp(SHOULDER_MIN, SHOULDER_MAX)
}

/// Clamps an EP to the elbow range.
pub fn clamp_elbow(x: f64) -> f64 {
    x.clamp(ELBOW_MIN, ELBOW_MAX)
}
