//! The divergence guard of `ArmPlant::step` and the impact that used to trip it.
//!
//! The scenario was found by `reach run --fmpy-like` on the calibrated system (connectors
//! start at 0, so the learner's first EP is a 1.3 rad step away from the arm): rapier's
//! one-iteration solve reached joint angles of 1e5 rad two steps after the palm sank into
//! the handle sphere, whose contact normal then pointed out of the arm's plane. The handle's
//! vertical capsule collider and the impact substeps integrate it now; the guard stays as
//! the last line of defence and is tested with a state no physics step reaches.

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

fn calibrated(substeps: u32, max_substeps: u32) -> ArmPlant {
    ArmPlant::new(&ArmConfig {
        mirror: true,
        hand_scale: 1.3,
        substeps,
        max_substeps,
        shoulder_start: FRAC_PI_2,
        elbow_start: FRAC_PI_2,
        ..ArmConfig::default()
    })
    .unwrap()
}

/// Within the joint ranges +- 0.1 rad and the PD arm's speeds (Kp / Kd x range = 63 rad/s).
fn sane(o: &ArmOutputs) -> bool {
    let within = |q: f64, lo: f64, hi: f64| q >= lo - 0.1 && q <= hi + 0.1;
    within(o.shoulder, SHOULDER_MIN, SHOULDER_MAX)
        && within(o.elbow, ELBOW_MIN, ELBOW_MAX)
        && o.shoulder_velocity.abs() <= 70.0
        && o.elbow_velocity.abs() <= 70.0
}

#[test]
fn the_impact_that_diverged_integrates_stably() {
    // as shipped (impact substeps), with a single substep (the capsule handle alone) and
    // with two fixed substeps
    for (sub, max) in [(1, 16), (1, 1), (2, 2)] {
        let mut p = calibrated(sub, max);
        let mut touched = false;
        for (k, &(s, e)) in EPS.iter().chain([(1.1335, 1.0449); 100].iter()).enumerate() {
            p.step(s, e, 0.01).unwrap_or_else(|err| panic!("substeps {sub}..{max}, step {k}: {err}"));
            assert!(sane(&p.outputs()), "substeps {sub}..{max}, step {k}: {:?}", p.outputs());
            touched |= p.outputs().handle_contact;
        }
        assert!(touched, "the scenario must reach the handle");
    }
}

#[test]
fn a_state_beyond_the_bounds_is_an_error_not_an_output() {
    let mut p = calibrated(1, 16);
    p.step(1.4, 1.4, 0.01).unwrap();
    let before = p.outputs();
    // 1e4 rad/s: the step moves the shoulder about 100 rad
    p.set_joint_velocities(1.0e4, 0.0);
    match p.step(1.4, 1.4, 0.01) {
        Err(ModelError::Diverged { shoulder, shoulder_velocity, .. }) => {
            let beyond =
                !(SHOULDER_MIN - DIVERGED_BEYOND_LIMIT..=SHOULDER_MAX + DIVERGED_BEYOND_LIMIT).contains(&shoulder);
            assert!(beyond || shoulder_velocity.abs() > DIVERGED_SPEED, "{shoulder} {shoulder_velocity}");
        }
        other => panic!("expected Diverged, got {other:?} with {:?}", p.outputs()),
    }
    let msg = p.step(1.4, 1.4, 0.01).unwrap_err().to_string();
    assert!(msg.contains("the physics diverged") && msg.contains("substeps"), "{msg}");
    // fmi2Reset starts over from a sane state, the one a fresh plant has
    p.reset();
    let fresh = calibrated(1, 16);
    assert_eq!(p.outputs(), fresh.outputs());
    assert!(sane(&p.outputs()) && before != p.outputs());
    p.step(FRAC_PI_2, FRAC_PI_2, 0.01).unwrap();
}

/// The case a PPO agent found through the FMU (reach_gym): the hand starts next to the
/// handle, the elbow's EP jumps from near its maximum to near 0 while the shoulder's stays
/// positive; the reaction swung the shoulder 0.57-0.7 rad through its lower limit within one
/// step at one substep ("the physics diverged"). The jam rule's prediction (a touching joint
/// that can reach its limit within the step) integrates it.
#[test]
fn an_elbow_jump_with_the_hand_at_the_handle_keeps_the_shoulder_at_its_limit() {
    let cfg =
        ArmConfig { shoulder_start: 0.12847174090114885, elbow_start: 1.7991188366561823, ..ArmConfig::default() };
    let mut p = ArmPlant::new(&cfg).unwrap();
    assert!(!p.outputs().cup_contact && !p.outputs().handle_contact, "a valid start");
    for (k, (s, e)) in [
        (2.288448100258023, 2.5675437417134686),
        (1.8369671297765549, 0.026439594664655716),
        (0.952578213482492, 1.3406817218374327),
    ]
    .into_iter()
    .enumerate()
    {
        p.step(s, e, 0.01).unwrap_or_else(|err| panic!("step {k}: {err}"));
        let o = p.outputs();
        assert!(sane(&o), "step {k}: {o:?}");
        assert!(o.shoulder > -0.1 && o.elbow > -0.1, "step {k}: shoulder {} elbow {} rad", o.shoulder, o.elbow);
    }
}
