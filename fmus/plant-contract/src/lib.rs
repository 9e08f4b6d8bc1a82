//! The ArmPlant interface contract of docs/design.md, written once for every plant FMU binding
//! (`ArmPlant.fmu`, `ArmPlantAnalytic.fmu`): the value references and variable table of the
//! 24 contract variables, the mapping of their parameters onto [`ArmConfig`], and the writer
//! of [`ArmOutputs`] into the variable store. A binding appends its own parameters after
//! [`vr::CONTRACT_END`] and supplies only its physics.
//!
//! (A plain library crate: FMU crates cannot depend on each other, since each one exports
//! the same 34 `fmi2*` symbols.)

use fmi_export_layer::{Logger, Values, Variable};
use reach_models::{ArmConfig, ArmOutputs};

/// Value references of the contract variables, in table order.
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
    /// The first value reference after the contract (a binding's own parameters).
    pub const CONTRACT_END: u32 = 24;
}

/// (value reference, name) of every contract variable, for the bindings' table checks.
pub const NAMES: [(u32, &str); 24] = [
    (vr::EP_SHOULDER, "ep_shoulder"),
    (vr::EP_ELBOW, "ep_elbow"),
    (vr::SHOULDER, "shoulder"),
    (vr::ELBOW, "elbow"),
    (vr::SHOULDER_VELOCITY, "shoulder_velocity"),
    (vr::ELBOW_VELOCITY, "elbow_velocity"),
    (vr::GAZE_PAN, "gaze_pan"),
    (vr::GAZE_TILT, "gaze_tilt"),
    (vr::FINGERTIP_X, "fingertip_x"),
    (vr::FINGERTIP_Y, "fingertip_y"),
    (vr::FINGERTIP_Z, "fingertip_z"),
    (vr::HANDLE_CONTACT, "handle_contact"),
    (vr::CUP_CONTACT, "cup_contact"),
    (vr::REWARD, "reward"),
    (vr::SHOULDER_START, "shoulder_start"),
    (vr::ELBOW_START, "elbow_start"),
    (vr::KP, "kp"),
    (vr::KD, "kd"),
    (vr::UPPER_ARM_LENGTH, "upper_arm_length"),
    (vr::FOREARM_LENGTH, "forearm_length"),
    (vr::CUP_X, "cup_x"),
    (vr::CUP_Y, "cup_y"),
    (vr::CUP_RADIUS, "cup_radius"),
    (vr::HANDLE_RADIUS, "handle_radius"),
];

const RAD: Option<&str> = Some("rad");
const RAD_S: Option<&str> = Some("rad/s");
const M: Option<&str> = Some("m");

/// The contract variables in value-reference order, with the defaults of [`ArmConfig`].
pub fn variables() -> Vec<Variable> {
    let d = ArmConfig::default();
    vec![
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
    ]
}

/// The contract's parameters mapped onto an [`ArmConfig`]; every other field keeps its
/// default (a binding overrides its own parameters on the result).
pub fn config(v: &Values) -> ArmConfig {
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
        ..ArmConfig::default()
    }
}

/// Write the plant's outputs into the contract's output variables (`reward` = 1 exactly
/// when `handle_contact`).
pub fn write_outputs(v: &mut Values, o: &ArmOutputs) {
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

/// Check that `table` starts with the contract variables at their value references
/// (for the bindings' unit tests).
pub fn check_table(table: &[Variable]) -> Result<(), String> {
    for (vr, name) in NAMES {
        match table.get(vr as usize) {
            Some(v) if v.name == name => {}
            Some(v) => return Err(format!("value reference {vr} is `{}`, the contract says `{name}`", v.name)),
            None => return Err(format!("value reference {vr} (`{name}`) is missing")),
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_table_matches_the_value_references() {
        let v = variables();
        assert_eq!(v.len(), vr::CONTRACT_END as usize);
        check_table(&v).unwrap();
        let mut swapped = v.clone();
        swapped.swap(2, 3);
        assert_eq!(check_table(&swapped).unwrap_err(), "value reference 2 is `elbow`, the contract says `shoulder`");
        assert!(check_table(&v[..10]).unwrap_err().contains("missing"));
    }
}
