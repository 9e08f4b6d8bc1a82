//! The ArmPlant interface contract of docs/design.md, written once for every plant FMU binding
//! (`ArmPlant.fmu`, `ArmPlantAnalytic.fmu`): the table of the 24 contract variables
//! ([`contract`]: value references, descriptions, the mapping of the parameters onto
//! [`ArmConfig`] and of [`ArmOutputs`] onto the outputs), and the one FMU model of every
//! plant, [`PlantFmu`]. A binding implements [`Binding`]: its table (the contract, then its
//! own variables from [`contract::END`]) and its mapping onto the plant; the stepping, the
//! state encoding and the logging are here.
//!
//! (A plain library crate: FMU crates cannot depend on each other, since each one exports
//! the same 34 `fmi2*` symbols.)

use fmi_export_layer::{variable_table, Logger, Model, ModelInfo, Values};
use reach_models::{ArmConfig, ArmOutputs, ArmPlant, ArmPlantAnalytic, ModelError};
use std::marker::PhantomData;

const RAD: Option<&str> = Some("rad");
const RAD_S: Option<&str> = Some("rad/s");
const M: Option<&str> = Some("m");

variable_table! {
    /// The contract variables (value references 0 to 23), with the defaults of [`ArmConfig`].
    pub mod contract(first 0, defaults d = ArmConfig::default(), parameters ArmConfig, outputs ArmOutputs);
    EP_SHOULDER = real_input("ep_shoulder", d.shoulder_start, RAD, "Equilibrium point of the shoulder muscle");
    EP_ELBOW = real_input("ep_elbow", d.elbow_start, RAD, "Equilibrium point of the elbow muscle");
    SHOULDER = real_output("shoulder", RAD, "Shoulder joint angle") => |o| o.shoulder;
    ELBOW = real_output("elbow", RAD, "Elbow joint angle") => |o| o.elbow;
    SHOULDER_VELOCITY = real_output("shoulder_velocity", RAD_S, "Shoulder angular velocity") => |o| o.shoulder_velocity;
    ELBOW_VELOCITY = real_output("elbow_velocity", RAD_S, "Elbow angular velocity") => |o| o.elbow_velocity;
    GAZE_PAN = real_output("gaze_pan", RAD, "Eye pan after the foveation reflex (paper eq. 1)") => |o| o.gaze_pan;
    GAZE_TILT = real_output("gaze_tilt", RAD, "Eye tilt after the foveation reflex (paper eq. 1)") => |o| o.gaze_tilt;
    FINGERTIP_X = real_output("fingertip_x", M, "Ring-finger tip, world x") => |o| o.fingertip[0];
    FINGERTIP_Y = real_output("fingertip_y", M, "Ring-finger tip, world y") => |o| o.fingertip[1];
    FINGERTIP_Z = real_output("fingertip_z", M, "Ring-finger tip, world z") => |o| o.fingertip[2];
    HANDLE_CONTACT = bool_output("handle_contact", "The hand touched the handle during the last step")
        => |o| o.handle_contact;
    CUP_CONTACT = bool_output("cup_contact", "The arm or hand touched the cup body during the last step")
        => |o| o.cup_contact;
    REWARD = real_output("reward", None, "1 when handle_contact, else 0")
        => |o| if o.handle_contact { 1.0 } else { 0.0 };
    SHOULDER_START = real_parameter("shoulder_start", d.shoulder_start, RAD, "Initial shoulder angle")
        => |c, x| c.shoulder_start = x;
    ELBOW_START = real_parameter("elbow_start", d.elbow_start, RAD, "Initial elbow angle") => |c, x| c.elbow_start = x;
    KP = real_parameter("kp", d.kp, Some("N.m/rad"), "Muscle stiffness (paper eq. 2)") => |c, x| c.kp = x;
    KD = real_parameter("kd", d.kd, Some("N.m.s/rad"), "Muscle damping (paper eq. 2)") => |c, x| c.kd = x;
    UPPER_ARM_LENGTH = real_parameter("upper_arm_length", d.upper_arm_length, M, "Shoulder-to-elbow length")
        => |c, x| c.upper_arm_length = x;
    FOREARM_LENGTH = real_parameter("forearm_length", d.forearm_length, M, "Elbow-to-wrist length")
        => |c, x| c.forearm_length = x;
    CUP_X = real_parameter("cup_x", d.cup_x, M, "Cup axis, world x") => |c, x| c.cup_x = x;
    CUP_Y = real_parameter("cup_y", d.cup_y, M, "Cup axis, world y") => |c, x| c.cup_y = x;
    CUP_RADIUS = real_parameter("cup_radius", d.cup_radius, M, "Cup body radius") => |c, x| c.cup_radius = x;
    HANDLE_RADIUS = real_parameter("handle_radius", d.handle_radius, M, "Handle radius (on the cup's +x side)")
        => |c, x| c.handle_radius = x;
}

/// Value references of the contract variables.
pub use contract::vr;

/// The contract's parameters mapped onto an [`ArmConfig`]; every other field keeps its
/// default (a binding maps its own parameters onto the result).
pub fn config(v: &Values) -> ArmConfig {
    let mut c = ArmConfig::default();
    contract::apply_parameters(&mut c, v);
    c
}

/// Log the step's touches in the `logEvents` category (when it is enabled).
pub fn log_touches(log: &Logger, o: &ArmOutputs) {
    if log.events_enabled() {
        if o.handle_contact {
            log.event("handle touched");
        }
        if o.cup_contact {
            log.event("cup touched");
        }
    }
}

/// The plant models of `reach_models` as [`PlantFmu`] drives them (both have these
/// methods; the trait only names them once).
pub trait Plant: Clone + Send + Sized + 'static {
    /// Builds the plant at rest at the start posture.
    fn new(cfg: &ArmConfig) -> Result<Self, ModelError>;
    /// One communication step with the muscles' equilibrium points.
    fn step(&mut self, ep_shoulder: f64, ep_elbow: f64, h: f64) -> Result<(), ModelError>;
    /// The contract's outputs after the last step.
    fn outputs(&self) -> ArmOutputs;
    /// The exact dynamic state.
    fn to_bytes(&self) -> Vec<u8>;
    /// Restores a state of [`Plant::to_bytes`] of a plant with the same configuration.
    fn from_bytes(cfg: &ArmConfig, bytes: &[u8]) -> Result<Self, ModelError>;
}

macro_rules! plant {
    ($t:ty) => {
        impl Plant for $t {
            fn new(cfg: &ArmConfig) -> Result<Self, ModelError> {
                <$t>::new(cfg)
            }
            fn step(&mut self, ep_shoulder: f64, ep_elbow: f64, h: f64) -> Result<(), ModelError> {
                <$t>::step(self, ep_shoulder, ep_elbow, h)
            }
            fn outputs(&self) -> ArmOutputs {
                <$t>::outputs(self)
            }
            fn to_bytes(&self) -> Vec<u8> {
                <$t>::to_bytes(self)
            }
            fn from_bytes(cfg: &ArmConfig, bytes: &[u8]) -> Result<Self, ModelError> {
                <$t>::from_bytes(cfg, bytes)
            }
        }
    };
}
plant!(ArmPlant);
plant!(ArmPlantAnalytic);

/// What a plant FMU crate supplies: its table and its mapping between variables and plant.
pub trait Binding: 'static {
    /// The plant model.
    type Plant: Plant;
    /// The FMU's description: the contract's table, then the binding's own variables.
    fn info() -> &'static ModelInfo;
    /// The plant's configuration from the parameters (the contract's: [`config`]).
    fn config(values: &Values) -> ArmConfig;
    /// Checks of the parameters before [`ArmConfig::validate`] (a message says which is wrong).
    fn check(_values: &Values) -> Result<(), String> {
        Ok(())
    }
    /// Writes the outputs (the contract's: [`contract::write_outputs`]).
    fn write_outputs(values: &mut Values, outputs: &ArmOutputs) {
        contract::write_outputs(values, outputs);
    }
    /// Resets `plant` to the start posture of `cfg` when nothing but the posture changed,
    /// bit-identical to a new plant; `None`: the plant is built anew.
    fn reset(_plant: &mut Self::Plant, _cfg: &ArmConfig) -> Option<Result<(), ModelError>> {
        None
    }
}

/// The FMU model of a plant binding `B`: the plant, stepped with the contract's inputs.
pub struct PlantFmu<B: Binding> {
    plant: B::Plant,
    binding: PhantomData<fn() -> B>,
}

impl<B: Binding> Clone for PlantFmu<B> {
    fn clone(&self) -> Self {
        PlantFmu { plant: self.plant.clone(), binding: PhantomData }
    }
}

impl<B: Binding> PlantFmu<B> {
    fn new(plant: B::Plant) -> Self {
        PlantFmu { plant, binding: PhantomData }
    }
}

impl<B: Binding> Model for PlantFmu<B> {
    fn info() -> &'static ModelInfo {
        B::info()
    }

    fn initialize(values: &mut Values, _log: &Logger) -> Result<Self, String> {
        let cfg = B::config(values);
        B::check(values)?;
        cfg.validate().map_err(|e| e.to_string())?;
        let plant = B::Plant::new(&cfg).map_err(|e| e.to_string())?;
        B::write_outputs(values, &plant.outputs());
        Ok(Self::new(plant))
    }

    fn reinitialize(&mut self, values: &mut Values, log: &Logger) -> Result<(), String> {
        let cfg = B::config(values);
        let reset = if B::check(values).is_ok() { B::reset(&mut self.plant, &cfg) } else { None };
        match reset {
            Some(r) => {
                r.map_err(|e| e.to_string())?;
                B::write_outputs(values, &self.plant.outputs());
            }
            None => *self = Self::initialize(values, log)?,
        }
        Ok(())
    }

    fn do_step(&mut self, values: &mut Values, _time: f64, h: f64, log: &Logger) -> Result<(), String> {
        self.plant.step(values.real(vr::EP_SHOULDER), values.real(vr::EP_ELBOW), h).map_err(|e| e.to_string())?;
        let o = self.plant.outputs();
        B::write_outputs(values, &o);
        log_touches(log, &o);
        Ok(())
    }

    fn serialize(&self, out: &mut Vec<u8>) {
        out.extend_from_slice(&self.plant.to_bytes());
    }

    fn deserialize(values: &Values, bytes: &[u8]) -> Result<Self, String> {
        let plant = B::Plant::from_bytes(&B::config(values), bytes).map_err(|e| e.to_string())?;
        Ok(Self::new(plant))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_table_matches_the_value_references() {
        let v = contract::variables();
        assert_eq!(v.len(), contract::END as usize);
        assert_eq!(contract::END, 24);
        assert_eq!((vr::EP_SHOULDER, vr::REWARD, vr::HANDLE_RADIUS), (0, 13, 23));
        contract::check(&v).unwrap();
        let mut swapped = v.clone();
        swapped.swap(2, 3);
        assert_eq!(contract::check(&swapped).unwrap_err(), "value reference 2 is `elbow`, the table says `shoulder`");
        assert!(contract::check(&v[..10]).unwrap_err().contains("missing"));
    }

    /// Every contract parameter reaches its field of the configuration, and every output is
    /// written from its field of the outputs.
    #[test]
    fn parameters_and_outputs_map_onto_the_model() {
        let info = ModelInfo {
            model_identifier: "Contract",
            description: "",
            version: "0",
            variables: contract::variables(),
            default_stop_time: 1.0,
            default_step_size: 0.01,
            documentation: "",
        };
        info.check().unwrap();
        let mut v = Values::start(&info);
        assert_eq!(config(&v), ArmConfig::default());
        let set = [
            (vr::SHOULDER_START, 0.5),
            (vr::ELBOW_START, 0.6),
            (vr::KP, 7.0),
            (vr::KD, 0.7),
            (vr::UPPER_ARM_LENGTH, 0.2),
            (vr::FOREARM_LENGTH, 0.25),
            (vr::CUP_X, 0.1),
            (vr::CUP_Y, 0.3),
            (vr::CUP_RADIUS, 0.04),
            (vr::HANDLE_RADIUS, 0.01),
        ];
        for (r, x) in set {
            v.set_real(r, x);
        }
        let c = config(&v);
        let got = [
            c.shoulder_start,
            c.elbow_start,
            c.kp,
            c.kd,
            c.upper_arm_length,
            c.forearm_length,
            c.cup_x,
            c.cup_y,
            c.cup_radius,
            c.handle_radius,
        ];
        for ((r, x), g) in set.iter().zip(got) {
            assert_eq!(*x, g, "vr {r}");
        }

        let o = ArmOutputs {
            shoulder: 1.0,
            elbow: 2.0,
            shoulder_velocity: 3.0,
            elbow_velocity: 4.0,
            gaze_pan: 5.0,
            gaze_tilt: 6.0,
            fingertip: [7.0, 8.0, 9.0],
            handle_contact: true,
            cup_contact: false,
            handle_touch: None,
        };
        contract::write_outputs(&mut v, &o);
        let reals = [vr::SHOULDER, vr::ELBOW, vr::SHOULDER_VELOCITY, vr::ELBOW_VELOCITY, vr::GAZE_PAN, vr::GAZE_TILT];
        for (k, r) in reals.into_iter().chain([vr::FINGERTIP_X, vr::FINGERTIP_Y, vr::FINGERTIP_Z]).enumerate() {
            assert_eq!(v.real(r), (k + 1) as f64, "vr {r}");
        }
        assert!(v.boolean(vr::HANDLE_CONTACT) && !v.boolean(vr::CUP_CONTACT));
        assert_eq!(v.real(vr::REWARD), 1.0);
        contract::write_outputs(&mut v, &ArmOutputs { handle_contact: false, cup_contact: true, ..o });
        assert!(!v.boolean(vr::HANDLE_CONTACT) && v.boolean(vr::CUP_CONTACT));
        assert_eq!(v.real(vr::REWARD), 0.0);
    }
}
