//! `ArmPlant.fmu`: binds [`reach_models::ArmPlant`] to the export layer (FMI 2.0 and 3.0 co-simulation).
//! This crate holds only the variable table (the interface contract of docs/design.md) and
//! the mapping between variables and the model; the FMI machinery is in `fmi-export-layer`.

use fmi_export_layer::{export_fmu, Logger, Model, ModelInfo, Values, Variable};
use reach_models::{ArmConfig, ArmOutputs, ArmPlant};
use std::sync::OnceLock;

/// Value references: the contract's ([`plant_contract::vr`]), then ArmPlant's own parameters.
pub mod vr {
    #![allow(missing_docs)]
    pub use plant_contract::vr::*;
    pub const SUBSTEPS: u32 = CONTRACT_END;
    pub const FINGER_JOINTS: u32 = CONTRACT_END + 1;
    pub const HANDLE_ANGLE: u32 = CONTRACT_END + 2;
    pub const MIRROR: u32 = CONTRACT_END + 3;
    pub const HAND_SCALE: u32 = CONTRACT_END + 4;
    pub const CUP_FRICTION: u32 = CONTRACT_END + 5;
    pub const CUP_RESTITUTION: u32 = CONTRACT_END + 6;
    pub const HANDLE_FRICTION: u32 = CONTRACT_END + 7;
    pub const HANDLE_RESTITUTION: u32 = CONTRACT_END + 8;
    pub const CONTACT_FREQUENCY: u32 = CONTRACT_END + 9;
    pub const MUSCLE_TORQUE_MAX: u32 = CONTRACT_END + 10;
    pub const JOINT_FRICTION: u32 = CONTRACT_END + 11;
    pub const CUP_CONTACT_PARTS: u32 = CONTRACT_END + 12;
    pub const GAZE_START_X: u32 = CONTRACT_END + 13;
    pub const GAZE_START_Y: u32 = CONTRACT_END + 14;
    pub const GAZE_START_Z: u32 = CONTRACT_END + 15;
    pub const FINGER_STIFFNESS: u32 = CONTRACT_END + 16;
    pub const MAX_SUBSTEPS: u32 = CONTRACT_END + 17;
    pub const HANDLE_TOUCH_PART: u32 = CONTRACT_END + 18;
    pub const HANDLE_TOUCH_FINGERTIP: u32 = CONTRACT_END + 19;
    /// One past the last value reference.
    pub const END: u32 = CONTRACT_END + 20;
}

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
            variables: {
                let mut v = plant_contract::variables();
                v.push(Variable::int_parameter("substeps", d.substeps as i32, "Physics substeps per 0.01 s step"));
                v.push(Variable::int_parameter(
                    "finger_joints",
                    d.finger_joints as i32,
                    "Compliant finger joints: 0 rigid hand, 1 one joint for all four fingers (default), 4 one per finger",
                ));
                // The open choices (models/README.md "Open choices"): defaults keep
                // the documented plant.
                let m = Some("m");
                v.push(Variable::real_parameter(
                    "handle_angle",
                    d.handle_angle,
                    Some("rad"),
                    "Handle centre on the cup wall, angle about the cup axis counter-clockwise from +x (0: the +x wall, pi: the -x wall)",
                ));
                v.push(Variable::bool_parameter(
                    "mirror",
                    d.mirror,
                    "Left arm: the mirror image of the plant (angles mirrored); cup, handle and gaze target stay in the world frame",
                ));
                v.push(
                    Variable::real_parameter("hand_scale", d.hand_scale, None, "Scale of the palm and fingers (lengths, widths, radii; masses unchanged)")
                        .with_range(0.25, 3.0),
                );
                v.push(Variable::real_parameter("cup_friction", d.cup_friction, None, "Friction coefficient of arm-cup contacts").with_range(0.0, 1e3));
                v.push(Variable::real_parameter("cup_restitution", d.cup_restitution, None, "Restitution of arm-cup contacts").with_range(0.0, 1.0));
                v.push(Variable::real_parameter("handle_friction", d.handle_friction, None, "Friction coefficient of hand-handle contacts").with_range(0.0, 1e3));
                v.push(Variable::real_parameter("handle_restitution", d.handle_restitution, None, "Restitution of hand-handle contacts").with_range(0.0, 1.0));
                v.push(
                    Variable::real_parameter(
                        "contact_frequency",
                        d.contact_frequency,
                        Some("Hz"),
                        "Natural frequency of the contact constraints (stiffness: larger = less penetration)",
                    )
                    .with_range(1.0, 1e5),
                );
                v.push(
                    Variable::real_parameter(
                        "muscle_torque_max",
                        d.muscle_torque_max,
                        Some("N.m"),
                        "Limit of the muscles' elastic torque |kp (EP - q)|; 0 = no limit (eq. 2 as printed)",
                    )
                    .with_range(0.0, 1e6),
                );
                v.push(Variable::real_parameter("joint_friction", d.joint_friction, Some("N.m"), "Coulomb friction torque of shoulder and elbow; 0 = none").with_range(0.0, 1e6));
                v.push(Variable::int_parameter(
                    "cup_contact_parts",
                    d.cup_contact_parts as i32,
                    "Parts whose touch sets cup_contact during a step: 0 any part of the arm or hand (default), 1 the hand only",
                ));
                v.push(Variable::real_parameter("gaze_start_x", d.gaze_start_target[0], m, "Point the gaze looks at when a trial starts, world x"));
                v.push(Variable::real_parameter("gaze_start_y", d.gaze_start_target[1], m, "Point the gaze looks at when a trial starts, world y"));
                v.push(Variable::real_parameter("gaze_start_z", d.gaze_start_target[2], m, "Point the gaze looks at when a trial starts, world z"));
                v.push(
                    Variable::real_parameter("finger_stiffness", d.finger_stiffness, Some("N.m/rad"), "Spring holding each finger open")
                        .with_range(1e-3, 1e6),
                );
                v.push(Variable::int_parameter(
                    "max_substeps",
                    d.max_substeps as i32,
                    "The most physics substeps an impact step may use (at least `substeps`; equal to it: no adaptation)",
                ));
                v.push(Variable::int_output(
                    "handle_touch_part",
                    "The hand part that touched the handle first during the last step: 0 none, 1 wrist, 2 palm, 3 index, 4 middle, 5 ring, 6 little finger",
                ));
                v.push(Variable::bool_output(
                    "handle_touch_fingertip",
                    "The first touch of the handle during the last step was made with the distal third of a finger (paper Fig. 6)",
                ));
                v
            },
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
        substeps: v.integer(vr::SUBSTEPS).max(0) as u32,
        finger_joints: u32::try_from(v.integer(vr::FINGER_JOINTS)).unwrap_or(u32::MAX),
        handle_angle: v.real(vr::HANDLE_ANGLE),
        mirror: v.boolean(vr::MIRROR),
        hand_scale: v.real(vr::HAND_SCALE),
        cup_friction: v.real(vr::CUP_FRICTION),
        cup_restitution: v.real(vr::CUP_RESTITUTION),
        handle_friction: v.real(vr::HANDLE_FRICTION),
        handle_restitution: v.real(vr::HANDLE_RESTITUTION),
        contact_frequency: v.real(vr::CONTACT_FREQUENCY),
        muscle_torque_max: v.real(vr::MUSCLE_TORQUE_MAX),
        joint_friction: v.real(vr::JOINT_FRICTION),
        cup_contact_parts: u32::try_from(v.integer(vr::CUP_CONTACT_PARTS)).unwrap_or(u32::MAX),
        gaze_start_target: [v.real(vr::GAZE_START_X), v.real(vr::GAZE_START_Y), v.real(vr::GAZE_START_Z)],
        finger_stiffness: v.real(vr::FINGER_STIFFNESS),
        max_substeps: u32::try_from(v.integer(vr::MAX_SUBSTEPS)).unwrap_or(0),
        ..plant_contract::config(v)
    }
}

impl ArmPlantFmu {
    fn write(&self, v: &mut Values) {
        write_outputs(v, &self.plant.outputs());
    }
}

/// The contract's outputs and ArmPlant's own (which hand part touched the handle).
fn write_outputs(v: &mut Values, o: &ArmOutputs) {
    plant_contract::write_outputs(v, o);
    v.set_integer(vr::HANDLE_TOUCH_PART, o.handle_touch.map_or(0, |t| t.part.code()));
    v.set_boolean(vr::HANDLE_TOUCH_FINGERTIP, o.handle_touch.is_some_and(|t| t.fingertip));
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
        self.plant.step(values.real(vr::EP_SHOULDER), values.real(vr::EP_ELBOW), h).map_err(|e| e.to_string())?;
        let o = self.plant.outputs();
        write_outputs(values, &o);
        plant_contract::log_touches(log, &o);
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
        plant_contract::check_table(&i.variables).unwrap();
        assert_eq!(i.variables[vr::SUBSTEPS as usize].name, "substeps");
        assert_eq!(i.variables[vr::FINGER_JOINTS as usize].name, "finger_joints");
        for (r, name) in [
            (vr::HANDLE_ANGLE, "handle_angle"),
            (vr::MIRROR, "mirror"),
            (vr::HAND_SCALE, "hand_scale"),
            (vr::CUP_FRICTION, "cup_friction"),
            (vr::CUP_RESTITUTION, "cup_restitution"),
            (vr::HANDLE_FRICTION, "handle_friction"),
            (vr::HANDLE_RESTITUTION, "handle_restitution"),
            (vr::CONTACT_FREQUENCY, "contact_frequency"),
            (vr::MUSCLE_TORQUE_MAX, "muscle_torque_max"),
            (vr::JOINT_FRICTION, "joint_friction"),
            (vr::CUP_CONTACT_PARTS, "cup_contact_parts"),
            (vr::GAZE_START_X, "gaze_start_x"),
            (vr::GAZE_START_Y, "gaze_start_y"),
            (vr::GAZE_START_Z, "gaze_start_z"),
            (vr::FINGER_STIFFNESS, "finger_stiffness"),
            (vr::MAX_SUBSTEPS, "max_substeps"),
            (vr::HANDLE_TOUCH_PART, "handle_touch_part"),
            (vr::HANDLE_TOUCH_FINGERTIP, "handle_touch_fingertip"),
        ] {
            assert_eq!(i.variables[r as usize].name, name, "vr {r}");
        }
        assert_eq!(i.variables.len(), vr::END as usize);
    }

    /// Every open-choice parameter reaches its field of the plant's configuration, and the
    /// start values are the documented defaults.
    #[test]
    fn open_choice_parameters_map_onto_the_config() {
        let mut v = Values::start(info());
        assert_eq!(config(&v), ArmConfig::default());
        let set: [(u32, f64); 16] = [
            (vr::HANDLE_ANGLE, 3.0),
            (vr::MIRROR, 1.0),
            (vr::HAND_SCALE, 1.25),
            (vr::CUP_FRICTION, 0.9),
            (vr::CUP_RESTITUTION, 0.3),
            (vr::HANDLE_FRICTION, 0.1),
            (vr::HANDLE_RESTITUTION, 0.2),
            (vr::CONTACT_FREQUENCY, 60.0),
            (vr::MUSCLE_TORQUE_MAX, 70.0),
            (vr::JOINT_FRICTION, 2.0),
            (vr::CUP_CONTACT_PARTS, 1.0),
            (vr::GAZE_START_X, -0.1),
            (vr::GAZE_START_Y, 0.25),
            (vr::GAZE_START_Z, -0.03),
            (vr::FINGER_STIFFNESS, 0.5),
            (vr::MAX_SUBSTEPS, 7.0),
        ];
        for (r, x) in set {
            v.set_real(r, x);
        }
        let c = config(&v);
        let got = [
            c.handle_angle,
            c.mirror as u8 as f64,
            c.hand_scale,
            c.cup_friction,
            c.cup_restitution,
            c.handle_friction,
            c.handle_restitution,
            c.contact_frequency,
            c.muscle_torque_max,
            c.joint_friction,
            c.cup_contact_parts as f64,
            c.gaze_start_target[0],
            c.gaze_start_target[1],
            c.gaze_start_target[2],
            c.finger_stiffness,
            c.max_substeps as f64,
        ];
        for ((r, x), g) in set.iter().zip(got) {
            assert_eq!(*x, g, "vr {r} ({})", info().variables[*r as usize].name);
        }
        c.validate().unwrap();
    }
}
