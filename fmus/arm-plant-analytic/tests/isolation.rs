//! ArmPlantAnalytic through the C-ABI functions: the floating-point environment is left as
//! it was, and two instances on two threads (one FMI 2.0, one FMI 3.0) give exactly the
//! outputs of one instance run alone.

use arm_plant_analytic_fmu::{vr, ArmPlantAnalyticFmu};

#[test]
fn floating_point_environment_and_threads() {
    // EPs that swing the arm across the workspace (into the cup and past the handle)
    let inputs = |k: usize| {
        let s = 0.3 + 2.5 * ((k / 50) as f64 * 0.37).fract();
        let e = 0.2 + 2.4 * ((k / 50) as f64 * 0.61).fract();
        vec![(vr::EP_SHOULDER, s), (vr::EP_ELBOW, e)]
    };
    let outs = [vr::SHOULDER, vr::ELBOW, vr::FINGERTIP_X, vr::FINGERTIP_Y, vr::GAZE_PAN, vr::GAZE_TILT, vr::REWARD];
    fmi_export_layer::testing::check_isolation::<ArmPlantAnalyticFmu>(
        &[(vr::SHOULDER_START, 1.0)],
        &inputs,
        400,
        &outs,
    );
}
