//! `ArmPlantAnalytic.fmu`: binds [`reach_models::ArmPlantAnalytic`] (the Lagrangian 2-link
//! arm, hand lumped rigidly onto the forearm, RK4, geometric touches without collision
//! response, the same eye) to the export layer (FMI 2.0 and 3.0). Its variables are ArmPlant's
//! contract (docs/design.md) with the same names, causalities, types, units and defaults, less
//! ArmPlant's rapier-specific `substeps` and `finger_joints`, so it can replace ArmPlant in
//! any system.

use fmi_export_layer::{export_fmu, Logger, Model, ModelInfo, Values};
use reach_models::{ArmConfig, ArmPlantAnalytic};
use std::sync::OnceLock;

/// Value references: exactly the contract's.
pub use plant_contract::vr;

/// The variable table of ArmPlantAnalytic (ArmPlant's contract).
pub fn info() -> &'static ModelInfo {
    static INFO: OnceLock<ModelInfo> = OnceLock::new();
    INFO.get_or_init(|| {
        ModelInfo {
            model_identifier: "ArmPlantAnalytic",
            description: "Planar two-link iCub-like arm as the Lagrangian equations M(q) q'' + c(q, q') = T (mass matrix, \
                          Coriolis), PD muscles T = kp (EP - q) - kd qdot, the hand lumped rigidly onto the forearm, RK4; \
                          the cup and handle as geometric touch tests without collision response; the same eye and foveation \
                          reflex as ArmPlant.",
            version: env!("CARGO_PKG_VERSION"),
            default_stop_time: 6.0,
            default_step_size: 0.01,
            documentation: "Frame: shoulder joint at the origin, x right, y forward, z up; angles counter-clockwise \
                            seen from above. Shoulder 0 = upper arm along +x; elbow 0 = forearm straight. EPs outside \
                            the joint ranges (shoulder 0..180 deg, elbow 0..160 deg) are clamped; joint limits are \
                            not modelled. Gravity is off (the paper's gravity compensation).\n\nIntegrator: classical \
                            RK4 with an internal step chosen from kp, kd and the link inertias so that the fastest \
                            mode satisfies |lambda| dt <= 2 (138 steps per 0.01 s for the defaults); error vs RK4 at \
                            1e-6 s below 1e-7 rad.\n\nTouches are exact 2-D distance tests every 0.5 ms with no \
                            collision response (the arm passes through the cup); handle_contact and cup_contact \
                            report whether a touch happened during the last communication step; reward is 1 when \
                            handle_contact.",
            variables: plant_contract::variables(),
        }
    })
}

/// The FMU's model: the plant.
#[derive(Clone)]
pub struct ArmPlantAnalyticFmu {
    plant: ArmPlantAnalytic,
}

fn config(v: &Values) -> ArmConfig {
    ArmConfig { finger_joints: 0, ..plant_contract::config(v) }
}

impl ArmPlantAnalyticFmu {
    fn write(&self, v: &mut Values) {
        plant_contract::write_outputs(v, &self.plant.outputs());
    }
}

impl Model for ArmPlantAnalyticFmu {
    fn info() -> &'static ModelInfo {
        info()
    }

    fn initialize(values: &mut Values, _log: &Logger) -> Result<Self, String> {
        let cfg = config(values);
        cfg.validate().map_err(|e| e.to_string())?;
        let plant = ArmPlantAnalytic::new(&cfg).map_err(|e| e.to_string())?;
        let m = ArmPlantAnalyticFmu { plant };
        m.write(values);
        Ok(m)
    }

    fn do_step(&mut self, values: &mut Values, _time: f64, h: f64, log: &Logger) -> Result<(), String> {
        self.plant.step(values.real(vr::EP_SHOULDER), values.real(vr::EP_ELBOW), h).map_err(|e| e.to_string())?;
        let o = self.plant.outputs();
        plant_contract::write_outputs(values, &o);
        plant_contract::log_touches(log, &o);
        Ok(())
    }

    fn serialize(&self, out: &mut Vec<u8>) {
        out.extend_from_slice(&self.plant.to_bytes());
    }

    fn deserialize(values: &Values, bytes: &[u8]) -> Result<Self, String> {
        let plant = ArmPlantAnalytic::from_bytes(&config(values), bytes).map_err(|e| e.to_string())?;
        Ok(ArmPlantAnalyticFmu { plant })
    }
}

export_fmu!(ArmPlantAnalyticFmu);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn value_references_match_the_table() {
        let i = info();
        i.check().unwrap();
        plant_contract::check_table(&i.variables).unwrap();
        assert_eq!(i.variables.len(), plant_contract::NAMES.len());
    }
}
