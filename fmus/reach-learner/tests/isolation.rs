//! ReachLearner through the C-ABI functions: FP environment untouched, instances independent.

use reach_learner_fmu::{vr, ReachLearnerFmu};

#[test]
fn floating_point_environment_and_threads() {
    let inputs = |k: usize| {
        let t = k as f64 * 0.01;
        vec![
            (vr::SHOULDER, 1.5 + 0.8 * (0.7 * t).sin()),
            (vr::ELBOW, 1.2 + 0.6 * (1.1 * t).cos()),
            (vr::REWARD, if k % 97 == 96 { 1.0 } else { 0.0 }),
            (vr::ABILITY, 0.5),
        ]
    };
    let outs = [vr::EP_SHOULDER, vr::EP_ELBOW, vr::VALUE, vr::SURPRISE];
    // long enough for idle traces to decay towards subnormals
    fmi_export_layer::testing::check_isolation::<ReachLearnerFmu>(&[], &inputs, 3000, &outs);
}
