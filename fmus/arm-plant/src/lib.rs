//! `ArmPlant.fmu`: binds [`reach_models::ArmPlant`] to the FMI 2.0 export layer.
//! This crate holds only the variable table (the interface contract of DESIGN.md) and
//! the mapping between variables and the model; the FMI machinery is in `fmi2-export`.

use fmi2_export::{export_fmu, Logger, Model, ModelInfo, Values, Variable};
use reach_models::{ArmConfig, ArmPlant};
use std::sync::OnceLock;

/// Value references: the contract's ([`plant_contract::vr`]), then ArmPlant's own parameters.
pub mod vr {
    #![allow(missing_docs)]
    pub use plant_contract::vr::*;
    pub const SUBSTEPS: u32 = CONTRACT_END;
    pub const FINGER_JOINTS: u32 = CONTRACT_END + 1;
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
        ..plant_contract::config(v)
    }
}

impl ArmPlantFmu {
    fn write(&self, v: &mut Values) {
        plant_contract::write_outputs(v, &self.plant.outputs());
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
        let o = self.plant.outputs();
        plant_contract::write_outputs(values, &o);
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
        assert_eq!(i.variables.len(), vr::FINGER_JOINTS as usize + 1);
    }
}
