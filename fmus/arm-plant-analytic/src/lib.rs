//! `ArmPlantAnalytic.fmu`: binds [`reach_models::ArmPlantAnalytic`] (the Lagrangian 2-link
//! arm, hand lumped rigidly onto the forearm, RK4, geometric touches without collision
//! response, the same eye) to the export layer (FMI 2.0 and 3.0). Its variables are ArmPlant's
//! contract (docs/design.md) with the same names, causalities, types, units and defaults, less
//! ArmPlant's rapier-specific `substeps` and `finger_joints`, so it can replace ArmPlant in
//! any system.

use fmi_export_layer::{export_fmu, ModelInfo, Values};
use plant_contract::{contract, Binding, PlantFmu};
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
            variables: contract::variables(),
        }
    })
}

/// ArmPlantAnalytic's mapping onto [`ArmPlantAnalytic`]: the contract's, with a rigid hand.
pub struct ArmPlantAnalyticBinding;

/// The FMU's model: the plant.
pub type ArmPlantAnalyticFmu = PlantFmu<ArmPlantAnalyticBinding>;

impl Binding for ArmPlantAnalyticBinding {
    type Plant = ArmPlantAnalytic;

    fn info() -> &'static ModelInfo {
        info()
    }

    fn config(values: &Values) -> ArmConfig {
        ArmConfig { finger_joints: 0, ..plant_contract::config(values) }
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
        contract::check(&i.variables).unwrap();
        assert_eq!(i.variables.len(), contract::END as usize);
    }
}
