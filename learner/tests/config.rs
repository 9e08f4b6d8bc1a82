//! `LearnerConfig::validate` at the edges of every field: each bound accepted, the first
//! value beyond it and the non-finite values refused, with the field named.

use reach_learner::{LearnerConfig, LearnerError};

type Set = fn(&mut LearnerConfig, f64);

/// (field, setter, accepted values, refused values).
fn cases() -> Vec<(&'static str, Set, Vec<f64>, Vec<f64>)> {
    let nonfinite = [f64::NAN, f64::INFINITY, f64::NEG_INFINITY];
    let with = |mut v: Vec<f64>| {
        v.extend(nonfinite);
        v
    };
    let above = |x: f64| if x == 0.0 { f64::MIN_POSITIVE } else { x + x.abs() * 1e-12 };
    let below = |x: f64| if x == 0.0 { -f64::MIN_POSITIVE } else { x - x.abs() * 1e-12 };
    let closed = |lo: f64, hi: f64| (vec![lo, hi, (lo + hi) / 2.0], with(vec![below(lo), above(hi)]));
    let mut out: Vec<(&'static str, Set, Vec<f64>, Vec<f64>)> = Vec::new();
    let mut push = |name, set: Set, (ok, bad): (Vec<f64>, Vec<f64>)| out.push((name, set, ok, bad));
    push("eta", |c, x| c.eta = x, closed(0.0, 1e6));
    push("gamma", |c, x| c.gamma = x, closed(0.0, 1.0));
    push("lambda", |c, x| c.lambda = x, closed(0.0, 1.0));
    push("sigma", |c, x| c.sigma = x, closed(0.0, 1.0));
    push("noise_max", |c, x| c.noise_max = x, closed(0.0, 1e6));
    push("actor_weight_start", |c, x| c.actor_weight_start = x, closed(-1e6, 1e6));
    push("critic_weight_start", |c, x| c.critic_weight_start = x, closed(-1e6, 1e6));
    push("eval_noise_scale", |c, x| c.eval_noise_scale = x, closed(0.0, 1e3));
    // Any finite value.
    push("clamp_shoulder", |c, x| c.clamp_shoulder = x, (vec![-1e300, 0.0, 1e300], with(vec![])));
    push("clamp_elbow", |c, x| c.clamp_elbow = x, (vec![-1e300, 0.0, 1e300], with(vec![])));
    // Half open: [0, 1).
    push(
        "input_cutoff",
        |c, x| c.input_cutoff = x,
        (vec![0.0, 0.5, 1.0 - f64::EPSILON], with(vec![-1e-300, -0.5, 1.0, 2.0])),
    );
    // The upper end of a range must exceed the lower (default 0 for the shoulder).
    push("shoulder_max", |c, x| c.shoulder_max = x, (vec![1e-9, 3.0, 1e300], with(vec![0.0, -1.0])));
    push("elbow_max", |c, x| c.elbow_max = x, (vec![1e-9, 3.0], with(vec![0.0, -1.0])));
    // A lower end that is not finite is named itself.
    push("shoulder_min", |c, x| c.shoulder_min = x, (vec![-1e300, -1.0, 3.0], nonfinite.to_vec()));
    push("pan_min", |c, x| c.pan_min = x, (vec![-2.0], nonfinite.to_vec()));
    push("tilt_min", |c, x| c.tilt_min = x, (vec![-2.0], nonfinite.to_vec()));
    out
}

fn refused_field(c: &LearnerConfig) -> Option<&'static str> {
    match c.validate() {
        Ok(()) => None,
        Err(LearnerError::InvalidConfig { field, .. }) => Some(field),
        Err(e) => panic!("not a configuration error: {e}"),
    }
}

#[test]
fn every_field_is_checked_at_its_bounds() {
    assert_eq!(refused_field(&LearnerConfig::default()), None);
    for (name, set, ok, bad) in cases() {
        for x in ok {
            let mut c = LearnerConfig::default();
            set(&mut c, x);
            assert_eq!(refused_field(&c), None, "{name} = {x:e} must be accepted");
        }
        for x in bad {
            let mut c = LearnerConfig::default();
            set(&mut c, x);
            assert_eq!(refused_field(&c), Some(name), "{name} = {x:e} must be refused");
        }
    }
}

#[test]
fn a_range_must_have_a_finite_width() {
    // Width 2e308 overflows to infinity: refused, naming the upper end.
    let c = LearnerConfig { shoulder_min: -1e308, shoulder_max: 1e308, ..LearnerConfig::default() };
    assert_eq!(refused_field(&c), Some("shoulder_max"));
    // Both ends near the top of the f64 range, the width finite: accepted.
    let c = LearnerConfig { shoulder_min: 1e308, shoulder_max: 1.7e308, ..LearnerConfig::default() };
    assert_eq!(refused_field(&c), None);
    // The message says what is wrong.
    let c = LearnerConfig { pan_min: 1.0, pan_max: 1.0, ..LearnerConfig::default() };
    let e = c.validate().unwrap_err().to_string();
    assert!(e.contains("pan_max") && e.contains("must be greater than `pan_min` (1)"), "{e}");
}

#[test]
fn the_noise_buffer_is_one_of_four_readings() {
    for k in 0..4 {
        assert_eq!(refused_field(&LearnerConfig { noise_buffer: k, ..LearnerConfig::default() }), None, "{k}");
    }
    for k in [4, 5, u32::MAX] {
        assert_eq!(
            refused_field(&LearnerConfig { noise_buffer: k, ..LearnerConfig::default() }),
            Some("noise_buffer"),
            "{k}"
        );
    }
}
