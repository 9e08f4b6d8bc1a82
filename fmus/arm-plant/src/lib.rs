//! `ArmPlant.fmu`: binds [`reach_models::ArmPlant`] to the FMI 2.0 export layer.
//! This crate holds only the variable table (the interface contract of DESIGN.md) and
//! the mapping between variables and the model; the FMI machinery is in `fmi2-export`.

use fmi2_export::{export_fmu, Logger, Model, ModelInfo, Values, Variable};
use reach_models::{ArmConfig, ArmPlant};
use std::sync::OnceLock;

/// Value references, in table order (checked by a unit test against the names).
pub mod vr {
    #![allow(missing_docs)]
    pub const EP_SHOULDER: u32 = 0;
    pub const EP_ELBOW: u32 = 1;
    pub const SHOULDER: u32 = 2;
    pub const ELBOW: u32 = 3;
    pub const SHOULDER_VELOCITY: u32 = 4;
    pub const ELBOW_VELOCITY: u32 = 5;
    pub const GAZE_PAN: u32 = 6;
    pub const GAZE_TILT: u32 = 7;
    pub const FINGERTIP_X: u32 = 8;
    pub const FINGERTIP_Y: u32 = 9;
    pub const FINGERTIP_Z: u32 = 10;
    pub const HANDLE_CONTACT: u32 = 11;
    pub const CUP_CONTACT: u32 = 12;
    pub const REWARD: u32 = 13;
    pub const SHOULDER_START: u32 = 14;
    pub const ELBOW_START: u32 = 15;
    pub const KP: u32 = 16;
    pub const KD: u32 = 17;
    pub const UPPER_ARM_LENGTH: u32 = 18;
    pub const FOREARM_LENGTH: u32 = 19;
    pub const CUP_X: u32 = 20;
    pub const CUP_Y: u32 = 21;
    pub const CUP_RADIUS: u32 = 22;
    pub const HANDLE_RADIUS: u32 = 23;
    pub const SUBSTEPS: u32 = 24;
    pub const RIGID_HAND: u32 = 25;
}

const RAD: Option<&str> = Some("rad");
const RAD_S: Option<&str> = Some("rad/s");
const M: Option<&str> = Some("m");

/// The variable table of ArmPlant.
pub fn info() -> &'static ModelInfo {
    static INFO: OnceLock<ModelInfo> = OnceLock::new();
    INFO.get_or_init(|| {
        let d = ArmConfig::default();
        ModelInfo {
            model_identifier: "ArmPlant",
            description: "Planar two-joint iCub-like arm (rapier3d multibody) with PD muscles T = kp (EP - q) - kd qdot, \
                          a compliant hand, a cup with a handle on the table, and an eye with a foveation reflex.",
            version: env!("CARGO_PKG_VERSION"),
            default_stop_time: 6.0,
            default_step_size: 0.01,
            documentation: "Frame: shoulder joint at the origin, x right, y forward, z up; angles counter-clockwise \
                            seen from above. Shoulder 0 = upper arm along +x; elbow 0 = forearm straight. EPs outside \
                            the joint ranges (shoulder 0..180 deg, elbow 0..160 deg) are clamped. Gravity is off \
                            (the paper's gravity compensation).\n\nContacts are exact geometric intersection tests \
                            after each physics step; handle_contact and cup_contact report whether a touch happened \
                            during the last communication step; reward is 1 when handle_contact.",
            variables: vec![
                Variable::real_input("ep_shoulder", d.shoulder_start, RAD, "Equilibrium point of the shoulder muscle"),
                Variable::real_input("ep_elbow", d.elbow_start, RAD, "Equilibrium point of the elbow muscle"),
                Variable::real_output("shoulder", RAD, "Shoulder joint angle"),
                Variable::real_output("elbow", RAD, "Elbow joint angle"),
                Variable::real_output("shoulder_velocity", RAD_S, "Shoulder angular velocity"),
                Variable::real_output("elbow_velocity", RAD_S, "Elbow angular velocity"),
                Variable::real_output("gaze_pan", RAD, "Eye pan after the foveation reflex (paper eq. 1)"),
                Variable::real_output("gaze_tilt", RAD, "Eye tilt after the foveation reflex (paper eq. 1)"),
                Variable::real_output("fingertip_x", M, "Ring-finger tip, world x"),
                Variable::real_output("fingertip_y", M, "Ring-finger tip, world y"),
                Variable::real_output("fingertip_z", M, "Ring-finger tip, world z"),
                Variable::bool_output("handle_contact", "The hand touched the handle during the last step"),
                Variable::bool_output("cup_contact", "The arm or hand touched the cup body during the last step"),
                Variable::real_output("reward", None, "1 when handle_contact, else 0"),
                Variable::real_parameter("shoulder_start", d.shoulder_start, RAD, "Initial shoulder angle"),
                Variable::real_parameter("elbow_start", d.elbow_start, RAD, "Initial elbow angle"),
                Variable::real_parameter("kp", d.kp, Some("N.m/rad"), "Muscle stiffness (paper eq. 2)"),
                Variable::real_parameter("kd", d.kd, Some("N.m.s/rad"), "Muscle damping (paper eq. 2)"),
                Variable::real_parameter("upper_arm_length", d.upper_arm_length, M, "Shoulder-to-elbow length"),
                Variable::real_parameter("forearm_length", d.forearm_length, M, "Elbow-to-wrist length"),
                Variable::real_parameter("cup_x", d.cup_x, M, "Cup axis, world x"),
                Variable::real_parameter("cup_y", d.cup_y, M, "Cup axis, world y"),
                Variable::real_parameter("cup_radius", d.cup_radius, M, "Cup body radius"),
                Variable::real_parameter("handle_radius", d.handle_radius, M, "Handle radius (on the cup's +x side)"),
                Variable::int_parameter("substeps", d.substeps as i32, "Physics substeps per 0.01 s step"),
                Variable::bool_parameter("rigid_hand", d.rigid_hand, "Rigid hand (faster) instead of compliant fingers"),
            ],
        }
    })
}

/// The FMU's model: the plant.
#[derive(Clone)]
pub struct ArmPlantFmu {
    plant: ArmPlant,
}

fn config(v: &Values) -> ArmConfig {
    ArmConfig {
        kp: v.real(vr::KP),
        kd: v.real(vr::KD),
        upper_arm_length: v.real(vr::UPPER_ARM_LENGTH),
        forearm_length: v.real(vr::FOREARM_LENGTH),
        cup_x: v.real(vr::CUP_X),
        cup_y: v.real(vr::CUP_Y),
        cup_radius: v.real(vr::CUP_RADIUS),
        handle_radius: v.real(vr::HANDLE_RADIUS),
        shoulder_start: v.real(vr::SHOULDER_START),
        elbow_start: v.real(vr::ELBOW_START),
        substeps: v.integer(vr::SUBSTEPS).max(0) as u32,
        rigid_hand: v.boolean(vr::RIGID_HAND),
        ..ArmConfig::default()
    }
}

impl ArmPlantFmu {
    fn write(&self, v: &mut Values) {
        let o = self.plant.outputs();
        v.set_real(vr::SHOULDER, o.shoulder);
        v.set_real(vr::ELBOW, o.elbow);
        v.set_real(vr::SHOULDER_VELOCITY, o.shoulder_velocity);
        v.set_real(vr::ELBOW_VELOCITY, o.elbow_velocity);
        v.set_real(vr::GAZE_PAN, o.gaze_pan);
        v.set_real(vr::GAZE_TILT, o.gaze_tilt);
        v.set_real(vr::FINGERTIP_X, o.fingertip[0]);
        v.set_real(vr::FINGERTIP_Y, o.fingertip[1]);
        v.set_real(vr::FINGERTIP_Z, o.fingertip[2]);
        v.set_boolean(vr::HANDLE_CONTACT, o.handle_contact);
        v.set_boolean(vr::CUP_CONTACT, o.cup_contact);
        v.set_real(vr::REWARD, if o.handle_contact { 1.0 } else { 0.0 });
    }
}

impl Model for ArmPlantFmu {
    fn info() -> &'static ModelInfo {
        info()
    }

    fn initialize(values: &mut Values, _log: &Logger) -> Result<Self, String> {
        let cfg = config(values);
        if values.integer(vr::SUBSTEPS) < 1 {
            return Err(format!("parameter `substeps` = {} must be at least 1", values.integer(vr::SUBSTEPS)));
        }
        cfg.validate().map_err(|e| e.to_string())?;
        let plant = ArmPlant::new(&cfg).map_err(|e| e.to_string())?;
        let m = ArmPlantFmu { plant };
        m.write(values);
        Ok(m)
    }

    /// Same structural parameters (everything but the start posture): the plant is reset to
    /// the new posture with [`ArmPlant::reset_to`], bit-identical to a new plant.
    fn reinitialize(&mut self, values: &mut Values, log: &Logger) -> Result<(), String> {
        let cfg = config(values);
        let mut same = cfg.clone();
        same.shoulder_start = self.plant.config().shoulder_start;
        same.elbow_start = self.plant.config().elbow_start;
        if values.integer(vr::SUBSTEPS) < 1 || same != *self.plant.config() {
            *self = Self::initialize(values, log)?;
            return Ok(());
        }
        self.plant.reset_to(cfg.shoulder_start, cfg.elbow_start).map_err(|e| e.to_string())?;
        self.write(values);
        Ok(())
    }

    fn do_step(&mut self, values: &mut Values, _time: f64, h: f64, log: &Logger) -> Result<(), String> {
        self.plant
            .step(values.real(vr::EP_SHOULDER), values.real(vr::EP_ELBOW), h)
            .map_err(|e| e.to_string())?;
        self.write(values);
        if log.events_enabled() {
            let o = self.plant.outputs();
            if o.handle_contact {
                log.event("handle touched");
            }
            if o.cup_contact {
                log.event("cup touched");
            }
        }
        Ok(())
    }

    fn serialize(&self, out: &mut Vec<u8>) {
        out.extend_from_slice(&self.plant.to_bytes());
    }

    fn deserialize(values: &Values, bytes: &[u8]) -> Result<Self, String> {
        let plant = ArmPlant::from_bytes(&config(values), bytes).map_err(|e| e.to_string())?;
        Ok(ArmPlantFmu { plant })
    }
}

export_fmu!(ArmPlantFmu);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn value_references_match_the_table() {
        let i = info();
        i.check().unwrap();
        let names = [
            (vr::EP_SHOULDER, "ep_shoulder"), (vr::EP_ELBOW, "ep_elbow"), (vr::SHOULDER, "shoulder"),
            (vr::ELBOW, "elbow"), (vr::SHOULDER_VELOCITY, "shoulder_velocity"), (vr::ELBOW_VELOCITY, "elbow_velocity"),
            (vr::GAZE_PAN, "gaze_pan"), (vr::GAZE_TILT, "gaze_tilt"), (vr::FINGERTIP_X, "fingertip_x"),
            (vr::FINGERTIP_Y, "fingertip_y"), (vr::FINGERTIP_Z, "fingertip_z"), (vr::HANDLE_CONTACT, "handle_contact"),
            (vr::CUP_CONTACT, "cup_contact"), (vr::REWARD, "reward"), (vr::SHOULDER_START, "shoulder_start"),
            (vr::ELBOW_START, "elbow_start"), (vr::KP, "kp"), (vr::KD, "kd"), (vr::UPPER_ARM_LENGTH, "upper_arm_length"),
            (vr::FOREARM_LENGTH, "forearm_length"), (vr::CUP_X, "cup_x"), (vr::CUP_Y, "cup_y"),
            (vr::CUP_RADIUS, "cup_radius"), (vr::HANDLE_RADIUS, "handle_radius"), (vr::SUBSTEPS, "substeps"),
            (vr::RIGID_HAND, "rigid_hand"),
        ];
        assert_eq!(names.len(), i.variables.len());
        for (v, n) in names {
            assert_eq!(i.variables[v as usize].name, n);
        }
    }
}
