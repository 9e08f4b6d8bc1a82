//! `ArmPlant.fmu`: binds [`reach_models::ArmPlant`] to the export layer (FMI 2.0 and 3.0 co-simulation).
//! This crate holds only the variable table (the interface contract of docs/design.md, then
//! ArmPlant's own variables) and the mapping between variables and the model; the FMU model
//! is [`plant_contract::PlantFmu`], the FMI machinery is in `fmi-export-layer`.

use fmi_export_layer::{export_fmu, variable_table, ModelInfo, Values};
use plant_contract::{contract, Binding, PlantFmu};
use reach_models::{ArmConfig, ArmOutputs, ArmPlant, ModelError};
use std::sync::OnceLock;

variable_table! {
    /// ArmPlant's own variables, after the contract's. The open choices (models/README.md
    /// "Open choices"): the defaults keep the documented plant.
    pub mod own(first contract::END, defaults d = ArmConfig::default(), parameters ArmConfig, outputs ArmOutputs);
    SUBSTEPS = int_parameter("substeps", d.substeps as i32, "Physics substeps per 0.01 s step")
        => |c, x| c.substeps = x.max(0) as u32;
    FINGER_JOINTS = int_parameter(
        "finger_joints",
        d.finger_joints as i32,
        "Compliant finger joints: 0 rigid hand, 1 one joint for all four fingers (default), 4 one per finger"
    ) => |c, x| c.finger_joints = u32::try_from(x).unwrap_or(u32::MAX);
    HANDLE_ANGLE = real_parameter(
        "handle_angle",
        d.handle_angle,
        Some("rad"),
        "Handle centre on the cup wall, angle about the cup axis counter-clockwise from +x (0: the +x wall, pi: the -x wall)"
    ) => |c, x| c.handle_angle = x;
    MIRROR = bool_parameter(
        "mirror",
        d.mirror,
        "Left arm: the mirror image of the plant (angles mirrored); cup, handle and gaze target stay in the world frame"
    ) => |c, x| c.mirror = x;
    HAND_SCALE = real_parameter(
        "hand_scale",
        d.hand_scale,
        None,
        "Scale of the palm and fingers (lengths, widths, radii; masses unchanged)"
    ).with_range(0.25, 3.0) => |c, x| c.hand_scale = x;
    CUP_FRICTION = real_parameter("cup_friction", d.cup_friction, None, "Friction coefficient of arm-cup contacts")
        .with_range(0.0, 1e3) => |c, x| c.cup_friction = x;
    CUP_RESTITUTION = real_parameter("cup_restitution", d.cup_restitution, None, "Restitution of arm-cup contacts")
        .with_range(0.0, 1.0) => |c, x| c.cup_restitution = x;
    HANDLE_FRICTION = real_parameter(
        "handle_friction",
        d.handle_friction,
        None,
        "Friction coefficient of hand-handle contacts"
    ).with_range(0.0, 1e3) => |c, x| c.handle_friction = x;
    HANDLE_RESTITUTION = real_parameter(
        "handle_restitution",
        d.handle_restitution,
        None,
        "Restitution of hand-handle contacts"
    ).with_range(0.0, 1.0) => |c, x| c.handle_restitution = x;
    CONTACT_FREQUENCY = real_parameter(
        "contact_frequency",
        d.contact_frequency,
        Some("Hz"),
        "Natural frequency of the contact constraints (stiffness: larger = less penetration)"
    ).with_range(1.0, 1e5) => |c, x| c.contact_frequency = x;
    MUSCLE_TORQUE_MAX = real_parameter(
        "muscle_torque_max",
        d.muscle_torque_max,
        Some("N.m"),
        "Limit of the muscles' elastic torque |kp (EP - q)|; 0 = no limit (eq. 2 as printed)"
    ).with_range(0.0, 1e6) => |c, x| c.muscle_torque_max = x;
    JOINT_FRICTION = real_parameter(
        "joint_friction",
        d.joint_friction,
        Some("N.m"),
        "Coulomb friction torque of shoulder and elbow; 0 = none"
    ).with_range(0.0, 1e6) => |c, x| c.joint_friction = x;
    CUP_CONTACT_PARTS = int_parameter(
        "cup_contact_parts",
        d.cup_contact_parts as i32,
        "Parts whose touch sets cup_contact during a step: 0 any part of the arm or hand (default), 1 the hand only"
    ) => |c, x| c.cup_contact_parts = u32::try_from(x).unwrap_or(u32::MAX);
    GAZE_START_X = real_parameter(
        "gaze_start_x",
        d.gaze_start_target[0],
        Some("m"),
        "Point the gaze looks at when a trial starts, world x"
    ) => |c, x| c.gaze_start_target[0] = x;
    GAZE_START_Y = real_parameter(
        "gaze_start_y",
        d.gaze_start_target[1],
        Some("m"),
        "Point the gaze looks at when a trial starts, world y"
    ) => |c, x| c.gaze_start_target[1] = x;
    GAZE_START_Z = real_parameter(
        "gaze_start_z",
        d.gaze_start_target[2],
        Some("m"),
        "Point the gaze looks at when a trial starts, world z"
    ) => |c, x| c.gaze_start_target[2] = x;
    FINGER_STIFFNESS = real_parameter(
        "finger_stiffness",
        d.finger_stiffness,
        Some("N.m/rad"),
        "Spring holding each finger open"
    ).with_range(1e-3, 1e6) => |c, x| c.finger_stiffness = x;
    MAX_SUBSTEPS = int_parameter(
        "max_substeps",
        d.max_substeps as i32,
        "The most physics substeps an impact step may use (at least `substeps`; equal to it: no adaptation)"
    ) => |c, x| c.max_substeps = u32::try_from(x).unwrap_or(0);
    HANDLE_TOUCH_PART = int_output(
        "handle_touch_part",
        "The hand part that touched the handle first during the last step: 0 none, 1 wrist, 2 palm, 3 index, 4 middle, 5 ring, 6 little finger"
    ) => |o| o.handle_touch.map_or(0, |t| t.part.code());
    HANDLE_TOUCH_FINGERTIP = bool_output(
        "handle_touch_fingertip",
        "The first touch of the handle during the last step was made with the distal third of a finger (paper Fig. 6)"
    ) => |o| o.handle_touch.is_some_and(|t| t.fingertip);
    CUP_CONTACT_REWARD = real_parameter(
        "cup_contact_reward",
        d.cup_contact_reward,
        None,
        "Reward on a step with cup_contact and no handle_contact; 0 = the paper's reward, negative = a penalty (a departure)"
    ).with_range(-10.0, 10.0) => |c, x| c.cup_contact_reward = x;
}

/// Value references: the contract's ([`plant_contract::vr`]), then ArmPlant's own ([`own`]).
pub mod vr {
    pub use crate::own::vr::*;
    pub use plant_contract::vr::*;
}

/// The variable table of ArmPlant.
pub fn info() -> &'static ModelInfo {
    static INFO: OnceLock<ModelInfo> = OnceLock::new();
    INFO.get_or_init(|| ModelInfo {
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
        variables: [contract::variables(), own::variables()].concat(),
    })
}

/// ArmPlant's mapping onto [`ArmPlant`].
pub struct ArmPlantBinding;

/// The FMU's model: the plant.
pub type ArmPlantFmu = PlantFmu<ArmPlantBinding>;

fn config(v: &Values) -> ArmConfig {
    let mut c = plant_contract::config(v);
    own::apply_parameters(&mut c, v);
    c
}

impl Binding for ArmPlantBinding {
    type Plant = ArmPlant;

    fn info() -> &'static ModelInfo {
        info()
    }

    fn config(values: &Values) -> ArmConfig {
        config(values)
    }

    fn check(values: &Values) -> Result<(), String> {
        match values.integer(vr::SUBSTEPS) {
            n if n < 1 => Err(format!("parameter `substeps` = {n} must be at least 1")),
            _ => Ok(()),
        }
    }

    /// The contract's outputs and ArmPlant's own (which hand part touched the handle); on a
    /// step with a cup contact and no handle contact the reward is `cup_contact_reward`.
    fn write_outputs(values: &mut Values, outputs: &ArmOutputs) {
        contract::write_outputs(values, outputs);
        own::write_outputs(values, outputs);
        if outputs.cup_contact && !outputs.handle_contact {
            let r = values.real(vr::CUP_CONTACT_REWARD);
            values.set_real(vr::REWARD, r);
        }
    }

    /// Same structural parameters (everything but the start posture and the cup's place
    /// `cup_x`, `cup_y`): the plant is reset to the new posture and place with
    /// [`ArmPlant::reset_to_place`], bit-identical to a new plant, keeping the eye's reflex
    /// memo of each place it has seen.
    fn reset(plant: &mut ArmPlant, cfg: &ArmConfig) -> Option<Result<(), ModelError>> {
        let old = plant.config();
        let mut same = cfg.clone();
        same.shoulder_start = old.shoulder_start;
        same.elbow_start = old.elbow_start;
        same.cup_x = old.cup_x;
        same.cup_y = old.cup_y;
        (same == *old).then(|| plant.reset_to_place(cfg.shoulder_start, cfg.elbow_start, cfg.cup_x, cfg.cup_y))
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
        contract::check(&i.variables).unwrap();
        own::check(&i.variables).unwrap();
        assert_eq!(
            (vr::SUBSTEPS, vr::MAX_SUBSTEPS, vr::HANDLE_TOUCH_FINGERTIP, vr::CUP_CONTACT_REWARD),
            (24, 41, 43, 44)
        );
        assert_eq!(i.variables.len(), own::END as usize);
    }

    /// Every open-choice parameter reaches its field of the plant's configuration, and the
    /// start values are the documented defaults.
    #[test]
    fn open_choice_parameters_map_onto_the_config() {
        let mut v = Values::start(info());
        assert_eq!(config(&v), ArmConfig::default());
        let reals: [(u32, f64); 13] = [
            (vr::HANDLE_ANGLE, 3.0),
            (vr::HAND_SCALE, 1.25),
            (vr::CUP_FRICTION, 0.9),
            (vr::CUP_RESTITUTION, 0.3),
            (vr::HANDLE_FRICTION, 0.1),
            (vr::HANDLE_RESTITUTION, 0.2),
            (vr::CONTACT_FREQUENCY, 60.0),
            (vr::MUSCLE_TORQUE_MAX, 70.0),
            (vr::JOINT_FRICTION, 2.0),
            (vr::GAZE_START_X, -0.1),
            (vr::GAZE_START_Y, 0.25),
            (vr::GAZE_START_Z, -0.03),
            (vr::FINGER_STIFFNESS, 0.5),
        ];
        for (r, x) in reals {
            v.set_real(r, x);
        }
        v.set_boolean(vr::MIRROR, true);
        v.set_integer(vr::CUP_CONTACT_PARTS, 1);
        v.set_integer(vr::MAX_SUBSTEPS, 7);
        let c = config(&v);
        let got = [
            c.handle_angle,
            c.hand_scale,
            c.cup_friction,
            c.cup_restitution,
            c.handle_friction,
            c.handle_restitution,
            c.contact_frequency,
            c.muscle_torque_max,
            c.joint_friction,
            c.gaze_start_target[0],
            c.gaze_start_target[1],
            c.gaze_start_target[2],
            c.finger_stiffness,
        ];
        for ((r, x), g) in reals.iter().zip(got) {
            assert_eq!(*x, g, "vr {r} ({})", info().variables[*r as usize].name);
        }
        assert_eq!((c.mirror, c.cup_contact_parts, c.max_substeps), (true, 1, 7));
        c.validate().unwrap();
    }

    /// The integer parameters' conversions: a negative count is invalid, never wrapped.
    #[test]
    fn integer_parameters_convert_without_wrapping() {
        let mut v = Values::start(info());
        v.set_integer(vr::SUBSTEPS, -3);
        v.set_integer(vr::FINGER_JOINTS, -1);
        v.set_integer(vr::CUP_CONTACT_PARTS, -1);
        v.set_integer(vr::MAX_SUBSTEPS, -1);
        let c = config(&v);
        assert_eq!((c.substeps, c.finger_joints, c.cup_contact_parts, c.max_substeps), (0, u32::MAX, u32::MAX, 0));
        assert_eq!(ArmPlantBinding::check(&v).unwrap_err(), "parameter `substeps` = -3 must be at least 1");
        v.set_integer(vr::SUBSTEPS, 4);
        v.set_integer(vr::FINGER_JOINTS, 4);
        assert_eq!((config(&v).substeps, config(&v).finger_joints), (4, 4));
        ArmPlantBinding::check(&v).unwrap();
    }

    /// The outputs ArmPlant adds to the contract's.
    #[test]
    fn handle_touch_outputs() {
        let mut v = Values::start(info());
        let ring = reach_models::HandPart::Finger(2);
        let mut o = ArmOutputs {
            shoulder: 1.0,
            elbow: 2.0,
            shoulder_velocity: 0.0,
            elbow_velocity: 0.0,
            gaze_pan: 0.0,
            gaze_tilt: 0.0,
            fingertip: [0.0; 3],
            handle_contact: true,
            cup_contact: false,
            handle_touch: Some(reach_models::HandTouch { part: ring, fingertip: true }),
        };
        ArmPlantBinding::write_outputs(&mut v, &o);
        assert_eq!(v.integer(vr::HANDLE_TOUCH_PART), 5);
        assert!(v.boolean(vr::HANDLE_TOUCH_FINGERTIP));
        assert_eq!(v.real(vr::SHOULDER), o.shoulder);
        o.handle_touch = None;
        ArmPlantBinding::write_outputs(&mut v, &o);
        assert_eq!(v.integer(vr::HANDLE_TOUCH_PART), 0);
        assert!(!v.boolean(vr::HANDLE_TOUCH_FINGERTIP));
    }

    /// The reward: 1 on a handle contact (with or without a cup contact), else 0, or
    /// `cup_contact_reward` on a step with a cup contact only.
    #[test]
    fn the_reward_of_a_cup_contact_is_the_parameter() {
        let mut v = Values::start(info());
        let o = |handle_contact, cup_contact| ArmOutputs {
            shoulder: 0.0,
            elbow: 0.0,
            shoulder_velocity: 0.0,
            elbow_velocity: 0.0,
            gaze_pan: 0.0,
            gaze_tilt: 0.0,
            fingertip: [0.0; 3],
            handle_contact,
            cup_contact,
            handle_touch: None,
        };
        let reward = |v: &mut Values, h, c| {
            ArmPlantBinding::write_outputs(v, &o(h, c));
            v.real(vr::REWARD)
        };
        assert_eq!([reward(&mut v, false, true), reward(&mut v, false, false)], [0.0, 0.0], "the paper's reward");
        v.set_real(vr::CUP_CONTACT_REWARD, -0.05);
        assert_eq!(config(&v).cup_contact_reward, -0.05);
        assert_eq!(
            [
                reward(&mut v, false, true),
                reward(&mut v, true, true),
                reward(&mut v, true, false),
                reward(&mut v, false, false)
            ],
            [-0.05, 1.0, 1.0, 0.0]
        );
    }

    /// A new start posture and cup place take the reset path (the plant reset in place, its
    /// reflex memos kept), equal to a new plant there; any other parameter builds anew.
    #[test]
    fn a_new_cup_place_resets_in_place_and_other_parameters_rebuild() {
        let mut v = Values::start(info());
        let mut plant = ArmPlant::new(&config(&v)).unwrap();
        v.set_real(vr::SHOULDER_START, 1.1);
        v.set_real(vr::CUP_X, 0.05);
        v.set_real(vr::CUP_Y, 0.33);
        let cfg = config(&v);
        ArmPlantBinding::reset(&mut plant, &cfg).expect("the reset path").unwrap();
        assert_eq!(plant.config(), &cfg);
        assert_eq!(plant.to_bytes(), ArmPlant::new(&cfg).unwrap().to_bytes());
        v.set_real(vr::CUP_RADIUS, 0.05);
        assert!(ArmPlantBinding::reset(&mut plant, &config(&v)).is_none(), "a new cup radius builds the plant anew");
    }
}
