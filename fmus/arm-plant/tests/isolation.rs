//! ArmPlant through the C-ABI functions: FP environment untouched, instances independent.

use arm_plant_fmu::{vr, ArmPlantFmu};

#[test]
fn floating_point_environment_and_threads() {
    let inputs = |k: usize| {
        let s = 0.3 + 2.5 * ((k / 50) as f64 * 0.37).fract();
        let e = 0.2 + 2.4 * ((k / 50) as f64 * 0.61).fract();
        vec![(vr::EP_SHOULDER, s), (vr::EP_ELBOW, e)]
    };
    let outs = [vr::SHOULDER, vr::ELBOW, vr::FINGERTIP_X, vr::FINGERTIP_Y, vr::GAZE_PAN, vr::REWARD];
    fmi_export_layer::testing::check_isolation::<ArmPlantFmu>(&[(vr::SHOULDER_START, 1.0)], &inputs, 400, &outs);
}
