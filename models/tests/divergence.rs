//! The divergence guard of `ArmPlant::step`: a hard impact that rapier's one-iteration
//! solver cannot integrate is reported as `ModelError::Diverged`, never passed on as
//! outputs. The scenario was found by `reach run --fmpy-like` on the calibrated system
//! (connectors start at 0, so the learner's first EP is a 1.3 rad step away from the arm).

use reach_models::*;
use std::f64::consts::FRAC_PI_2;

/// The EPs of that run's first five steps, rad (Jacobi: the first step sees the input's 0).
const EPS: [(f64, f64); 5] = [
    (0.0, 0.0),
    (0.03187488701524092, 0.0028534904472942045),
    (1.3702421420378967, 1.3054099506094936),
    (1.1841748875400846, 1.0351208365786744),
    (1.1335477922896442, 1.0448519308201794),
];

fn calibrated(substeps: u32) -> ArmPlant {
    ArmPlant::new(&ArmConfig {
        mirror: true,
        hand_scale: 1.3,
        substeps,
        shoulder_start: FRAC_PI_2,
        elbow_start: FRAC_PI_2,
        ..ArmConfig::default()
    })
    .unwrap()
}

fn sane(o: &ArmOutputs) -> bool {
    let within = |q: f64, lo: f64, hi: f64| q >= lo - DIVERGED_BEYOND_LIMIT && q <= hi + DIVERGED_BEYOND_LIMIT;
    within(o.shoulder, SHOULDER_MIN, SHOULDER_MAX)
        && within(o.elbow, ELBOW_MIN, ELBOW_MAX)
        && o.shoulder_velocity.abs() <= DIVERGED_SPEED
        && o.elbow_velocity.abs() <= DIVERGED_SPEED
}

#[test]
fn a_diverging_impact_is_an_error_not_an_output() {
    let mut p = calibrated(1);
    for (k, &(s, e)) in EPS.iter().enumerate() {
        match p.step(s, e, 0.01) {
            Ok(()) => {
                assert!(k < 3, "step {k} should have diverged (rapier blew up here); outputs {:?}", p.outputs());
                assert!(sane(&p.outputs()), "step {k}: {:?}", p.outputs());
            }
            Err(ModelError::Diverged { shoulder, elbow, .. }) => {
                assert_eq!(k, 3, "diverged early, at step {k}");
                assert!(shoulder.abs() > 10.0 || elbow.abs() > 10.0, "{shoulder} {elbow}");
                let msg = p.step(s, e, 0.01).unwrap_err().to_string();
                assert!(msg.contains("the physics diverged") && msg.contains("substeps"), "{msg}");
                // fmi2Reset starts over from a sane state
                p.reset();
                assert!(sane(&p.outputs()));
                p.step(FRAC_PI_2, FRAC_PI_2, 0.01).unwrap();
                return;
            }
            Err(e) => panic!("step {k}: {e}"),
        }
    }
    panic!("no divergence");
}

#[test]
fn two_substeps_integrate_the_same_impact_stably() {
    let mut p = calibrated(2);
    for &(s, e) in EPS.iter().chain([(1.1335, 1.0449); 100].iter()) {
        p.step(s, e, 0.01).unwrap();
        assert!(sane(&p.outputs()), "{:?}", p.outputs());
    }
}
