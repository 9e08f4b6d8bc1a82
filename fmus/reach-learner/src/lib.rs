//! `ReachLearner.fmu`: binds [`reach_learner::Learner`] to the export layer (FMI 2.0 and 3.0 co-simulation).
//! This crate holds only the variable table (the contract of docs/design.md) and the mapping
//! between variables and the library; the FMI machinery is in `fmi-export-layer`.

use fmi_export_layer::{export_fmu, variable_table, Logger, Model, ModelInfo, Values};
use reach_learner::{Learner, LearnerConfig, StepInput, StepOutput};
use std::sync::OnceLock;

const RAD: Option<&str> = Some("rad");

variable_table! {
    /// The variables of ReachLearner, with the defaults of [`LearnerConfig`]; the inputs
    /// start at the middle of their map's range.
    pub mod table(first 0, defaults d = LearnerConfig::default(), parameters LearnerConfig, outputs StepOutput);
    SHOULDER = real_input("shoulder", 0.5 * (d.shoulder_min + d.shoulder_max), RAD, "Shoulder joint angle (proprioception)");
    ELBOW = real_input("elbow", 0.5 * (d.elbow_min + d.elbow_max), RAD, "Elbow joint angle (proprioception)");
    GAZE_PAN = real_input("gaze_pan", 0.5 * (d.pan_min + d.pan_max), RAD, "Eye pan");
    GAZE_TILT = real_input("gaze_tilt", 0.5 * (d.tilt_min + d.tilt_max), RAD, "Eye tilt");
    REWARD = real_input("reward", 0.0, None, "Reward r_t");
    TRIAL_START = bool_input("trial_start", false, "True on the first step of a trial (traces zeroed, surprise 0)");
    ABILITY = real_input("ability", 0.1, None, "Ability A of eq. 3 (0 = all noise, 1 = no noise)").with_range(0.0, 1.0);
    LEARNING = bool_input("learning", true, "False freezes every weight and trace (evaluation)");
    EP_SHOULDER = real_output("ep_shoulder", RAD, "Noisy shoulder EP_n sent to the muscles") => |o| o.ep_shoulder;
    EP_ELBOW = real_output("ep_elbow", RAD, "Noisy elbow EP_n sent to the muscles") => |o| o.ep_elbow;
    EP_DESIRED_SHOULDER = real_output("ep_desired_shoulder", RAD, "Actor's desired shoulder EP_d")
        => |o| o.ep_desired_shoulder;
    EP_DESIRED_ELBOW = real_output("ep_desired_elbow", RAD, "Actor's desired elbow EP_d") => |o| o.ep_desired_elbow;
    VALUE = real_output("value", None, "Critic's evaluation v_t") => |o| o.value;
    SURPRISE = real_output("surprise", None, "TD error s_t (eq. 4)") => |o| o.surprise;
    ETA = real_parameter("eta", d.eta, None, "Learning rate").with_range(0.0, 10.0) => |c, x| c.eta = x;
    GAMMA = real_parameter("gamma", d.gamma, None, "Discount factor").with_range(0.0, 1.0) => |c, x| c.gamma = x;
    LAMBDA = real_parameter("lambda", d.lambda, None, "Trace decay").with_range(0.0, 1.0) => |c, x| c.lambda = x;
    SIGMA = real_parameter("sigma", d.sigma, None, "Noise buffer blend (eq. 3)").with_range(0.0, 1.0)
        => |c, x| c.sigma = x;
    NOISE_MAX = real_parameter("noise_max", d.noise_max, None, "N^max, grid units (eq. 3)").with_range(0.0, 1e3)
        => |c, x| c.noise_max = x;
    ACTOR_WEIGHT_START = real_parameter("actor_weight_start", d.actor_weight_start, None, "Initial actor weights")
        => |c, x| c.actor_weight_start = x;
    CRITIC_WEIGHT_START = real_parameter("critic_weight_start", d.critic_weight_start, None, "Initial critic weights")
        => |c, x| c.critic_weight_start = x;
    // the Integer seed's 32 bits, as an unsigned number
    SEED = int_parameter("seed", d.seed as i32, "Seed of the noise generator") => |c, x| c.seed = u64::from(x as u32);
    SHOULDER_MIN = real_parameter("shoulder_min", d.shoulder_min, RAD, "Arm and output maps: shoulder range start")
        => |c, x| c.shoulder_min = x;
    SHOULDER_MAX = real_parameter("shoulder_max", d.shoulder_max, RAD, "Arm and output maps: shoulder range end")
        => |c, x| c.shoulder_max = x;
    ELBOW_MIN = real_parameter("elbow_min", d.elbow_min, RAD, "Arm and output maps: elbow range start")
        => |c, x| c.elbow_min = x;
    ELBOW_MAX = real_parameter("elbow_max", d.elbow_max, RAD, "Arm and output maps: elbow range end")
        => |c, x| c.elbow_max = x;
    PAN_MIN = real_parameter("pan_min", d.pan_min, RAD, "Gaze map: pan range start") => |c, x| c.pan_min = x;
    PAN_MAX = real_parameter("pan_max", d.pan_max, RAD, "Gaze map: pan range end") => |c, x| c.pan_max = x;
    TILT_MIN = real_parameter("tilt_min", d.tilt_min, RAD, "Gaze map: tilt range start") => |c, x| c.tilt_min = x;
    TILT_MAX = real_parameter("tilt_max", d.tilt_max, RAD, "Gaze map: tilt range end") => |c, x| c.tilt_max = x;
    CLAMP_DESIRED = bool_parameter("clamp_desired", d.clamp_desired, "Hold EP_d at the clamp values (paper Fig. 7)")
        => |c, x| c.clamp_desired = x;
    CLAMP_SHOULDER = real_parameter("clamp_shoulder", d.clamp_shoulder, RAD, "Clamped shoulder EP_d")
        => |c, x| c.clamp_shoulder = x;
    CLAMP_ELBOW = real_parameter("clamp_elbow", d.clamp_elbow, RAD, "Clamped elbow EP_d") => |c, x| c.clamp_elbow = x;
    DENSE_UPDATES = bool_parameter(
        "dense_updates",
        d.dense_updates,
        "Use the dense reference updates instead of the fast sparse path"
    ) => |c, x| c.dense_updates = x;
    INPUT_CUTOFF = real_parameter(
        "input_cutoff",
        d.input_cutoff,
        None,
        "Fast path: inputs below this are treated as 0"
    ).with_range(0.0, 1.0) => |c, x| c.input_cutoff = x;
    NOISE_BUFFER = int_parameter(
        "noise_buffer",
        d.noise_buffer as i32,
        "Reading of eq. 3's noise buffer: 0 as printed (default), 1 unit power (N^rand a random direction of \
         length sqrt((2 - sigma) / sigma)), 2 accumulating (N^b = N^n + sigma N^rand), 3 unit length (N^n always normalised)"
    ) => |c, x| c.noise_buffer = u32::try_from(x).unwrap_or(u32::MAX);
    EVAL_NOISE_SCALE = real_parameter(
        "eval_noise_scale",
        d.eval_noise_scale,
        None,
        "Factor on the noise of eq. 3 in steps with learning off (evaluations; not with clamp_desired); 1 = as in training"
    ).with_range(0.0, 1e3) => |c, x| c.eval_noise_scale = x;
    GAZE_INPUT = bool_parameter(
        "gaze_input",
        d.gaze_input,
        "The actor reads the gaze map (default); false: the gaze map is all zeros, the actor reads the posture alone"
    ) => |c, x| c.gaze_input = x;
    ACTOR_TRACE_SIGN = int_parameter(
        "actor_trace_sign",
        d.actor_trace_sign as i32,
        "Reading of eq. 6's traces: 0 as printed (the form by the sign of the trace's own step's surprise), 1 two traces, the form by the sign of the surprise that uses it (always the dense pass)"
    ) => |c, x| c.actor_trace_sign = u32::try_from(x).unwrap_or(u32::MAX);
}

/// Value references, in table order.
pub use table::vr;

/// The variable table of ReachLearner.
pub fn info() -> &'static ModelInfo {
    static INFO: OnceLock<ModelInfo> = OnceLock::new();
    INFO.get_or_init(|| ModelInfo {
        model_identifier: "ReachLearner",
        description: "Actor-critic reinforcement learner with 21x21 neural maps (Caligiore et al. 2010, eqs. 3-6): \
                      issues noisy equilibrium points to an arm and learns from a reward.",
        version: env!("CARGO_PKG_VERSION"),
        default_stop_time: 6.0,
        default_step_size: 0.01,
        documentation: "One doStep is one learner cycle: encode the inputs on the arm and gaze maps, compute the \
                        critic's value and the surprise (eq. 4), update the weights with the previous step's \
                        eligibility traces (eqs. 5, 6) if learning, read out the actor's EP, add exploration \
                        noise (eq. 3), update the traces if learning, and output the EPs. With learning \
                        off no weight or trace changes, not even on a trial start. All angles in rad. The whole \
                        learner (weights, traces, noise buffer, random generator) is the FMU state: \
                        fmi2GetFMUstate / fmi2SerializeFMUstate save and restore it exactly.",
        variables: table::variables(),
    })
}

/// The FMU's model: the learner.
#[derive(Clone)]
pub struct ReachLearnerFmu {
    learner: Learner,
}

/// The learner's configuration: every field is a parameter of the table.
fn config(v: &Values) -> LearnerConfig {
    let mut c = LearnerConfig::default();
    table::apply_parameters(&mut c, v);
    c
}

impl ReachLearnerFmu {
    fn write(&self, v: &mut Values) {
        table::write_outputs(v, &self.learner.outputs());
    }
}

impl Model for ReachLearnerFmu {
    fn info() -> &'static ModelInfo {
        info()
    }

    fn initialize(values: &mut Values, _log: &Logger) -> Result<Self, String> {
        let cfg = config(values);
        cfg.validate().map_err(|e| e.to_string())?;
        let learner = Learner::new(cfg).map_err(|e| e.to_string())?;
        let m = ReachLearnerFmu { learner };
        m.write(values);
        Ok(m)
    }

    fn do_step(&mut self, values: &mut Values, _time: f64, _h: f64, _log: &Logger) -> Result<(), String> {
        // One doStep is one learner cycle whatever h is: the learner is a discrete-time
        // system clocked by the master (docs/design.md: 0.01 s master step).
        let input = StepInput {
            shoulder: values.real(vr::SHOULDER),
            elbow: values.real(vr::ELBOW),
            gaze_pan: values.real(vr::GAZE_PAN),
            gaze_tilt: values.real(vr::GAZE_TILT),
            reward: values.real(vr::REWARD),
            trial_start: values.boolean(vr::TRIAL_START),
            ability: values.real(vr::ABILITY),
            learning: values.boolean(vr::LEARNING),
        };
        self.learner.step(&input).map_err(|e| e.to_string())?;
        self.write(values);
        Ok(())
    }

    fn serialize(&self, out: &mut Vec<u8>) {
        out.extend_from_slice(&self.learner.to_bytes());
    }

    fn deserialize(values: &Values, bytes: &[u8]) -> Result<Self, String> {
        let learner = Learner::from_bytes(bytes).map_err(|e| e.to_string())?;
        if learner.config() != &config(values) {
            return Err("learner bytes were saved with other parameters than the serialized variables".into());
        }
        Ok(ReachLearnerFmu { learner })
    }
}

export_fmu!(ReachLearnerFmu);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn value_references_match_the_table() {
        let i = info();
        i.check().unwrap();
        table::check(&i.variables).unwrap();
        assert_eq!(i.variables.len(), table::END as usize);
        assert_eq!((vr::LEARNING, vr::ETA, vr::SEED, vr::EVAL_NOISE_SCALE), (7, 14, 21, 36));
        assert_eq!(i.vr("seed"), Some(vr::SEED));
        assert_eq!(i.vr("input_cutoff"), Some(vr::INPUT_CUTOFF));
    }

    /// The open-choice parameters reach the learner's configuration; the start values are
    /// the defaults.
    #[test]
    fn open_choice_parameters_map_onto_the_config() {
        let mut v = Values::start(info());
        assert_eq!(config(&v), LearnerConfig::default());
        v.set_integer(vr::NOISE_BUFFER, 2);
        v.set_real(vr::EVAL_NOISE_SCALE, 0.5);
        let c = config(&v);
        assert_eq!((c.noise_buffer, c.eval_noise_scale), (2, 0.5));
        c.validate().unwrap();
        v.set_integer(vr::SEED, -1);
        v.set_integer(vr::NOISE_BUFFER, -1);
        v.set_boolean(vr::CLAMP_DESIRED, true);
        let c = config(&v);
        assert_eq!((c.seed, c.noise_buffer, c.clamp_desired), (u64::from(u32::MAX), u32::MAX, true));
    }
}
