//! Learner parameters ([`LearnerConfig`]) with the paper's defaults and their validation.

use crate::LearnerError;

/// All parameters of a learner. Angles are in radians; `noise_max` is in grid units.
///
/// The defaults are the paper's values (Sect. II-B, II-C): eta 0.06, gamma 0.99,
/// lambda 0.94, sigma 0.05, N^max 10 grid units, initial actor weights 0.001, critic 0;
/// shoulder 0..180 deg, elbow 0..160 deg. The gaze-map range (pan -60..60 deg,
/// tilt -90..0 deg) is this crate's choice and should match the plant's gaze reflex.
#[derive(Clone, Debug, PartialEq)]
pub struct LearnerConfig {
    /// Learning rate eta of eqs. 5 and 6.
    pub eta: f64,
    /// Discount factor gamma of eq. 4.
    pub gamma: f64,
    /// Trace decay lambda of eqs. 5 and 6 (traces decay by gamma * lambda per step).
    pub lambda: f64,
    /// Noise-buffer update rate sigma of eq. 3.
    pub sigma: f64,
    /// Maximum noise amplitude N^max of eq. 3, in grid units.
    pub noise_max: f64,
    /// Initial value of every actor weight.
    pub actor_weight_start: f64,
    /// Initial value of every critic weight.
    pub critic_weight_start: f64,
    /// Seed of the noise generator (xoshiro256** seeded through SplitMix64).
    pub seed: u64,
    /// Lower end of the shoulder range (arm map and output map), rad.
    pub shoulder_min: f64,
    /// Upper end of the shoulder range, rad.
    pub shoulder_max: f64,
    /// Lower end of the elbow range, rad.
    pub elbow_min: f64,
    /// Upper end of the elbow range, rad.
    pub elbow_max: f64,
    /// Lower end of the gaze-pan range (gaze map), rad.
    pub pan_min: f64,
    /// Upper end of the gaze-pan range, rad.
    pub pan_max: f64,
    /// Lower end of the gaze-tilt range, rad.
    pub tilt_min: f64,
    /// Upper end of the gaze-tilt range, rad.
    pub tilt_max: f64,
    /// Hold the actor's output fixed at (`clamp_shoulder`, `clamp_elbow`) (the paper's Fig. 7 test).
    pub clamp_desired: bool,
    /// Shoulder angle of the clamped desired EP, rad.
    pub clamp_shoulder: f64,
    /// Elbow angle of the clamped desired EP, rad.
    pub clamp_elbow: f64,
    /// Use the plain dense reference implementation of the updates instead of the fast sparse one.
    pub dense_updates: bool,
    /// Population-code activations below this value are set to exactly 0 (in both
    /// implementations, so that they compute the same model). 0 keeps every activation.
    pub input_cutoff: f64,
    /// The reading of eq. 3's noise buffer ([`crate::noise::NoiseReading`] as its number):
    /// 0 (default) the printed form, N^b = (1 - sigma) N^n + sigma N^rand with N^rand
    /// uniform in [-1, 1]^2; 1 unit power: N^rand a random direction of length
    /// sqrt((2 - sigma) / sigma), so that E|N^b|^2 = 1 before the clip; 2 accumulating:
    /// N^b = N^n + sigma N^rand; 3 unit length: the printed update, then N^n = N^b / |N^b|
    /// always (the noise always has size N^max, only its direction drifts).
    pub noise_buffer: u32,
    /// Factor on the noise N_t of eq. 3 in steps with learning off (the evaluations), except
    /// with `clamp_desired` (the Fig. 7 noise test). The paper says only that the learning
    /// rate is set to zero for its tests. Default 1: the evaluation explores as training does
    /// at the same ability; 0: EP_n = J + A (EP_d - J), no noise.
    pub eval_noise_scale: f64,
    /// Whether the actor reads the gaze map (the paper's second input map, Sect. II-B).
    /// Default true; false encodes the gaze map as all zeros, so the actor reads the arm's
    /// posture alone (the control of the gaze claim, docs/generalization.md; a departure
    /// from the paper's architecture).
    pub gaze_input: bool,
    /// The reading of eq. 6's eligibility traces: 0 (default) as printed, the trace of
    /// step t in the form the sign of s_t selects (e_ps or e_ns), whatever the sign of the
    /// surprise that later multiplies it; 1 as its rationale words it, two traces (e_ps and
    /// e_ns) and the update with s_t uses the one of s_t's sign ([`crate::dual`]; always the
    /// plain dense pass, whatever `dense_updates`).
    pub actor_trace_sign: u32,
}

impl Default for LearnerConfig {
    fn default() -> Self {
        let deg = std::f64::consts::PI / 180.0;
        LearnerConfig {
            eta: 0.06,
            gamma: 0.99,
            lambda: 0.94,
            sigma: 0.05,
            noise_max: 10.0,
            actor_weight_start: 0.001,
            critic_weight_start: 0.0,
            seed: 1,
            shoulder_min: 0.0,
            shoulder_max: std::f64::consts::PI,
            elbow_min: 0.0,
            elbow_max: 160.0 * deg,
            pan_min: -60.0 * deg,
            pan_max: 60.0 * deg,
            tilt_min: -90.0 * deg,
            tilt_max: 0.0,
            clamp_desired: false,
            clamp_shoulder: 90.0 * deg,
            clamp_elbow: 90.0 * deg,
            dense_updates: false,
            input_cutoff: 1e-3,
            noise_buffer: 0,
            eval_noise_scale: 1.0,
            gaze_input: true,
            actor_trace_sign: 0,
        }
    }
}

fn bad(field: &'static str, reason: impl Into<String>) -> LearnerError {
    LearnerError::InvalidConfig { field, reason: reason.into() }
}

fn finite(field: &'static str, v: f64) -> Result<(), LearnerError> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(bad(field, format!("must be finite, got {v}")))
    }
}

fn in_range(field: &'static str, v: f64, lo: f64, hi: f64) -> Result<(), LearnerError> {
    if v.is_finite() && v >= lo && v <= hi {
        Ok(())
    } else {
        Err(bad(field, format!("must lie in [{lo}, {hi}], got {v}")))
    }
}

fn range(min_f: &'static str, min: f64, max_f: &'static str, max: f64) -> Result<(), LearnerError> {
    finite(min_f, min)?;
    finite(max_f, max)?;
    if max.partial_cmp(&min) != Some(std::cmp::Ordering::Greater) || !(max - min).is_finite() {
        return Err(bad(max_f, format!("must be greater than `{min_f}` ({min}), got {max}")));
    }
    Ok(())
}

impl LearnerConfig {
    /// Check every field; the error names the first bad field.
    pub fn validate(&self) -> Result<(), LearnerError> {
        in_range("eta", self.eta, 0.0, 1e6)?;
        in_range("gamma", self.gamma, 0.0, 1.0)?;
        in_range("lambda", self.lambda, 0.0, 1.0)?;
        in_range("sigma", self.sigma, 0.0, 1.0)?;
        in_range("noise_max", self.noise_max, 0.0, 1e6)?;
        in_range("actor_weight_start", self.actor_weight_start, -1e6, 1e6)?;
        in_range("critic_weight_start", self.critic_weight_start, -1e6, 1e6)?;
        range("shoulder_min", self.shoulder_min, "shoulder_max", self.shoulder_max)?;
        range("elbow_min", self.elbow_min, "elbow_max", self.elbow_max)?;
        range("pan_min", self.pan_min, "pan_max", self.pan_max)?;
        range("tilt_min", self.tilt_min, "tilt_max", self.tilt_max)?;
        finite("clamp_shoulder", self.clamp_shoulder)?;
        finite("clamp_elbow", self.clamp_elbow)?;
        // NaN and the infinities fail one of the two comparisons.
        if !(self.input_cutoff >= 0.0 && self.input_cutoff < 1.0) {
            return Err(bad("input_cutoff", format!("must lie in [0, 1), got {}", self.input_cutoff)));
        }
        if crate::noise::NoiseReading::from_index(self.noise_buffer).is_none() {
            return Err(bad(
                "noise_buffer",
                format!(
                    "must be 0 (printed), 1 (unit power), 2 (accumulating) or 3 (unit length), got {}",
                    self.noise_buffer
                ),
            ));
        }
        in_range("eval_noise_scale", self.eval_noise_scale, 0.0, 1e3)?;
        if self.actor_trace_sign > 1 {
            return Err(bad(
                "actor_trace_sign",
                format!(
                    "must be 0 (printed: the trace's form by the sign of its own step's surprise) or 1 (two traces, the form by the surprise that uses it), got {}",
                    self.actor_trace_sign
                ),
            ));
        }
        Ok(())
    }
}
