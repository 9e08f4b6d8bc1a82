//! The step contract both plants share: the checks of a `step(ep_shoulder, ep_elbow, h)`
//! call and its split into equal physics steps of about [`STEP`].

use crate::{clamp_elbow, clamp_shoulder, ModelError};

/// The communication / physics step of the paper, s. `step(h)` runs `ceil(h / STEP)`
/// equal physics steps.
pub const STEP: f64 = 0.01;

/// A checked `step` call: the EPs clamped to the joint ranges, and `h` split into `steps`
/// equal physics steps of `dt` (`ceil(h / STEP - 1e-9)` of them, so that an fmpy step of
/// 0.010000000000000009 s is one step). Each plant runs one foveation-reflex update
/// ([`crate::eye::Gaze::step`]) per physics step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct StepPlan {
    /// The shoulder's EP, clamped, rad.
    pub ep_shoulder: f64,
    /// The elbow's EP, clamped, rad.
    pub ep_elbow: f64,
    /// The number of physics steps.
    pub steps: usize,
    /// The length of each physics step, s.
    pub dt: f64,
}

impl StepPlan {
    /// Checks the inputs of a `step` call: non-finite EPs or an `h` that is not finite and
    /// in (0, 1e4] are errors (and the plant must then stay unchanged).
    pub(crate) fn new(ep_shoulder: f64, ep_elbow: f64, h: f64) -> Result<Self, ModelError> {
        if !ep_shoulder.is_finite() {
            return Err(ModelError::NonFiniteInput { name: "ep_shoulder", value: ep_shoulder });
        }
        if !ep_elbow.is_finite() {
            return Err(ModelError::NonFiniteInput { name: "ep_elbow", value: ep_elbow });
        }
        if !(h.is_finite() && h > 0.0 && h <= 1.0e4) {
            return Err(ModelError::InvalidStepSize(h));
        }
        let steps = ((h / STEP - 1e-9).ceil() as usize).max(1);
        Ok(Self {
            ep_shoulder: clamp_shoulder(ep_shoulder),
            ep_elbow: clamp_elbow(ep_elbow),
            steps,
            dt: h / steps as f64,
        })
    }
}
