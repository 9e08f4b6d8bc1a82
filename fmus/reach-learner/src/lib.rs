//! `ReachLearner.fmu`: binds [`reach_learner::Learner`] to the export layer (FMI 2.0 and 3.0 co-simulation).
//! This crate holds only the variable table (the contract of docs/design.md) and the mapping
//! between variables and the library; the FMI machinery is in `fmi-export-layer`.

use fmi_export_layer::{export_fmu, Logger, Model, ModelInfo, Values, Variable};
use reach_learner::{Learner, LearnerConfig, StepInput};
use std::sync::OnceLock;

/// Value references, in table order (checked by a unit test against the names).
pub mod vr {
    #![allow(missing_docs)]
    pub const SHOULDER: u32 = 0;
    pub const ELBOW: u32 = 1;
    pub const GAZE_PAN: u32 = 2;
    pub const GAZE_TILT: u32 = 3;
    pub const REWARD: u32 = 4;
    pub const TRIAL_START: u32 = 5;
    pub const ABILITY: u32 = 6;
    pub const LEARNING: u32 = 7;
    pub const EP_SHOULDER: u32 = 8;
    pub const EP_ELBOW: u32 = 9;
    pub const EP_DESIRED_SHOULDER: u32 = 10;
    pub const EP_DESIRED_ELBOW: u32 = 11;
    pub const VALUE: u32 = 12;
    pub const SURPRISE: u32 = 13;
    pub const ETA: u32 = 14;
    pub const GAMMA: u32 = 15;
    pub const LAMBDA: u32 = 16;
    pub const SIGMA: u32 = 17;
    pub const NOISE_MAX: u32 = 18;
    pub const ACTOR_WEIGHT_START: u32 = 19;
    pub const CRITIC_WEIGHT_START: u32 = 20;
    pub const SEED: u32 = 21;
    pub const SHOULDER_MIN: u32 = 22;
    pub const SHOULDER_MAX: u32 = 23;
    pub const ELBOW_MIN: u32 = 24;
    pub const ELBOW_MAX: u32 = 25;
    pub const PAN_MIN: u32 = 26;
    pub const PAN_MAX: u32 = 27;
    pub const TILT_MIN: u32 = 28;
    pub const TILT_MAX: u32 = 29;
    pub const CLAMP_DESIRED: u32 = 30;
    pub const CLAMP_SHOULDER: u32 = 31;
    pub const CLAMP_ELBOW: u32 = 32;
    pub const DENSE_UPDATES: u32 = 33;
    pub const INPUT_CUTOFF: u32 = 34;
    pub const NOISE_BUFFER: u32 = 35;
    pub const EVAL_NOISE_SCALE: u32 = 36;
}

const RAD: Option<&str> = Some("rad");

/// The variable table of ReachLearner.
pub fn info() -> &'static ModelInfo {
    static INFO: OnceLock<ModelInfo> = OnceLock::new();
    INFO.get_or_init(|| {
        let d = LearnerConfig::default();
        let mid_s = 0.5 * (d.shoulder_min + d.shoulder_max);
        let mid_e = 0.5 * (d.elbow_min + d.elbow_max);
        ModelInfo {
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
            variables: vec![
                Variable::real_input("shoulder", mid_s, RAD, "Shoulder joint angle (proprioception)"),
                Variable::real_input("elbow", mid_e, RAD, "Elbow joint angle (proprioception)"),
                Variable::real_input("gaze_pan", 0.5 * (d.pan_min + d.pan_max), RAD, "Eye pan"),
                Variable::real_input("gaze_tilt", 0.5 * (d.tilt_min + d.tilt_max), RAD, "Eye tilt"),
                Variable::real_input("reward", 0.0, None, "Reward r_t"),
                Variable::bool_input("trial_start", false, "True on the first step of a trial (traces zeroed, surprise 0)"),
                Variable::real_input("ability", 0.1, None, "Ability A of eq. 3 (0 = all noise, 1 = no noise)").with_range(0.0, 1.0),
                Variable::bool_input("learning", true, "False freezes every weight and trace (evaluation)"),
                Variable::real_output("ep_shoulder", RAD, "Noisy shoulder EP_n sent to the muscles"),
                Variable::real_output("ep_elbow", RAD, "Noisy elbow EP_n sent to the muscles"),
                Variable::real_output("ep_desired_shoulder", RAD, "Actor's desired shoulder EP_d"),
                Variable::real_output("ep_desired_elbow", RAD, "Actor's desired elbow EP_d"),
                Variable::real_output("value", None, "Critic's evaluation v_t"),
                Variable::real_output("surprise", None, "TD error s_t (eq. 4)"),
                Variable::real_parameter("eta", d.eta, None, "Learning rate").with_range(0.0, 10.0),
                Variable::real_parameter("gamma", d.gamma, None, "Discount factor").with_range(0.0, 1.0),
                Variable::real_parameter("lambda", d.lambda, None, "Trace decay").with_range(0.0, 1.0),
                Variable::real_parameter("sigma", d.sigma, None, "Noise buffer blend (eq. 3)").with_range(0.0, 1.0),
                Variable::real_parameter("noise_max", d.noise_max, None, "N^max, grid units (eq. 3)").with_range(0.0, 1e3),
                Variable::real_parameter("actor_weight_start", d.actor_weight_start, None, "Initial actor weights"),
                Variable::real_parameter("critic_weight_start", d.critic_weight_start, None, "Initial critic weights"),
                Variable::int_parameter("seed", d.seed as i32, "Seed of the noise generator"),
                Variable::real_parameter("shoulder_min", d.shoulder_min, RAD, "Arm and output maps: shoulder range start"),
                Variable::real_parameter("shoulder_max", d.shoulder_max, RAD, "Arm and output maps: shoulder range end"),
                Variable::real_parameter("elbow_min", d.elbow_min, RAD, "Arm and output maps: elbow range start"),
                Variable::real_parameter("elbow_max", d.elbow_max, RAD, "Arm and output maps: elbow range end"),
                Variable::real_parameter("pan_min", d.pan_min, RAD, "Gaze map: pan range start"),
                Variable::real_parameter("pan_max", d.pan_max, RAD, "Gaze map: pan range end"),
                Variable::real_parameter("tilt_min", d.tilt_min, RAD, "Gaze map: tilt range start"),
                Variable::real_parameter("tilt_max", d.tilt_max, RAD, "Gaze map: tilt range end"),
                Variable::bool_parameter("clamp_desired", d.clamp_desired, "Hold EP_d at the clamp values (paper Fig. 7)"),
                Variable::real_parameter("clamp_shoulder", d.clamp_shoulder, RAD, "Clamped shoulder EP_d"),
                Variable::real_parameter("clamp_elbow", d.clamp_elbow, RAD, "Clamped elbow EP_d"),
                Variable::bool_parameter("dense_updates", d.dense_updates, "Use the dense reference updates instead of the fast sparse path"),
                Variable::real_parameter("input_cutoff", d.input_cutoff, None, "Fast path: inputs below this are treated as 0").with_range(0.0, 1.0),
                Variable::int_parameter(
                    "noise_buffer",
                    d.noise_buffer as i32,
                    "Reading of eq. 3's noise buffer: 0 as printed (default), 1 unit power (N^rand a random direction of \
                     length sqrt((2 - sigma) / sigma)), 2 accumulating (N^b = N^n + sigma N^rand), 3 unit length (N^n always normalised)",
                ),
                Variable::real_parameter(
                    "eval_noise_scale",
                    d.eval_noise_scale,
                    None,
                    "Factor on the noise of eq. 3 in steps with learning off (evaluations; not with clamp_desired); 1 = as in training",
                )
                .with_range(0.0, 1e3),
            ],
        }
    })
}

/// The FMU's model: the learner.
#[derive(Clone)]
pub struct ReachLearnerFmu {
    learner: Learner,
}

fn config(v: &Values) -> LearnerConfig {
    LearnerConfig {
        eta: v.real(vr::ETA),
        gamma: v.real(vr::GAMMA),
        lambda: v.real(vr::LAMBDA),
        sigma: v.real(vr::SIGMA),
        noise_max: v.real(vr::NOISE_MAX),
        actor_weight_start: v.real(vr::ACTOR_WEIGHT_START),
        critic_weight_start: v.real(vr::CRITIC_WEIGHT_START),
        // the Integer seed's 32 bits, as an unsigned number
        seed: u64::from(v.integer(vr::SEED) as u32),
        shoulder_min: v.real(vr::SHOULDER_MIN),
        shoulder_max: v.real(vr::SHOULDER_MAX),
        elbow_min: v.real(vr::ELBOW_MIN),
        elbow_max: v.real(vr::ELBOW_MAX),
        pan_min: v.real(vr::PAN_MIN),
        pan_max: v.real(vr::PAN_MAX),
        tilt_min: v.real(vr::TILT_MIN),
        tilt_max: v.real(vr::TILT_MAX),
        clamp_desired: v.boolean(vr::CLAMP_DESIRED),
        clamp_shoulder: v.real(vr::CLAMP_SHOULDER),
        clamp_elbow: v.real(vr::CLAMP_ELBOW),
        dense_updates: v.boolean(vr::DENSE_UPDATES),
        input_cutoff: v.real(vr::INPUT_CUTOFF),
        noise_buffer: u32::try_from(v.integer(vr::NOISE_BUFFER)).unwrap_or(u32::MAX),
        eval_noise_scale: v.real(vr::EVAL_NOISE_SCALE),
    }
}

impl ReachLearnerFmu {
    fn write(&self, v: &mut Values) {
        let o = self.learner.outputs();
        v.set_real(vr::EP_SHOULDER, o.ep_shoulder);
        v.set_real(vr::EP_ELBOW, o.ep_elbow);
        v.set_real(vr::EP_DESIRED_SHOULDER, o.ep_desired_shoulder);
        v.set_real(vr::EP_DESIRED_ELBOW, o.ep_desired_elbow);
        v.set_real(vr::VALUE, o.value);
        v.set_real(vr::SURPRISE, o.surprise);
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
        let names = [
            "shoulder",
            "elbow",
            "gaze_pan",
            "gaze_tilt",
            "reward",
            "trial_start",
            "ability",
            "learning",
            "ep_shoulder",
            "ep_elbow",
            "ep_desired_shoulder",
            "ep_desired_elbow",
            "value",
            "surprise",
            "eta",
            "gamma",
            "lambda",
            "sigma",
            "noise_max",
            "actor_weight_start",
            "critic_weight_start",
            "seed",
            "shoulder_min",
            "shoulder_max",
            "elbow_min",
            "elbow_max",
            "pan_min",
            "pan_max",
            "tilt_min",
            "tilt_max",
            "clamp_desired",
            "clamp_shoulder",
            "clamp_elbow",
            "dense_updates",
            "input_cutoff",
            "noise_buffer",
            "eval_noise_scale",
        ];
        assert_eq!(names.len(), i.variables.len());
        for (k, n) in names.iter().enumerate() {
            assert_eq!(i.variables[k].name, *n, "vr {k}");
        }
        assert_eq!(i.vr("seed"), Some(vr::SEED));
        assert_eq!(i.vr("input_cutoff"), Some(vr::INPUT_CUTOFF));
    }

    /// The open-choice parameters reach the learner's configuration; the start values are
    /// the defaults.
    #[test]
    fn open_choice_parameters_map_onto_the_config() {
        let mut v = Values::start(info());
        assert_eq!(config(&v), LearnerConfig::default());
        v.set_real(vr::NOISE_BUFFER, 2.0);
        v.set_real(vr::EVAL_NOISE_SCALE, 0.5);
        let c = config(&v);
        assert_eq!((c.noise_buffer, c.eval_noise_scale), (2, 0.5));
        c.validate().unwrap();
    }
}
