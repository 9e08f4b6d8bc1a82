//! What a setting changes of the printed protocol (objective v3, docs/calibration.md v3.1):
//! *departures* (readings the paper leaves open or repairs, allowed, counted and shown) and
//! *contradictions* (settings the paper's text rules out: such a setting is an experiment,
//! never the default). Both are read from a run's bound parameters (run.json's
//! `parameters`, by component and name).

use std::collections::BTreeMap;

/// A run's bound parameters by component and name (run.json's `parameters`).
pub type Parameters = BTreeMap<String, BTreeMap<String, serde_json::Value>>;

fn number(p: &Parameters, c: &str, n: &str) -> Option<f64> {
    let v = p.get(c)?.get(n)?;
    v.as_f64().or_else(|| v.as_bool().map(|b| b as u8 as f64))
}

fn differs(p: &Parameters, c: &str, n: &str, printed: f64, out: &mut Vec<String>) {
    if let Some(x) = number(p, c, n).filter(|x| (x - printed).abs() > 1e-12) {
        out.push(format!("{c}.{n}={x}"));
    }
}

/// The departures from the printed protocol, as `component.name=value`.
pub fn departures(p: &Parameters) -> Vec<String> {
    let mut d = Vec::new();
    differs(p, "learner", "eval_noise_scale", 1.0, &mut d);
    differs(p, "learner", "noise_buffer", 0.0, &mut d);
    differs(p, "learner", "actor_trace_sign", 0.0, &mut d);
    differs(p, "plant", "muscle_torque_max", 0.0, &mut d);
    differs(p, "plant", "joint_friction", 0.0, &mut d);
    differs(p, "plant", "cup_contact_parts", 0.0, &mut d);
    differs(p, "plant", "upper_arm_length", 0.15, &mut d);
    differs(p, "plant", "forearm_length", 0.13, &mut d);
    if number(p, "plant", "mirror") == Some(1.0) {
        d.push("plant.mirror=true".into());
    }
    d
}

/// The settings that contradict the paper's text, as `component.name=value`: a reward
/// other than the paper's (`plant.cup_contact_reward`), the gaze input removed
/// (`learner.gaze_input` false).
pub fn contradictions(p: &Parameters) -> Vec<String> {
    let mut d = Vec::new();
    differs(p, "plant", "cup_contact_reward", 0.0, &mut d);
    if number(p, "learner", "gaze_input") == Some(0.0) {
        d.push("learner.gaze_input=false".into());
    }
    d
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn departures_and_contradictions_of_a_run() {
        let p: Parameters = serde_json::from_str(
            r#"{"learner": {"eta": 0.06, "eval_noise_scale": 2.0, "noise_buffer": 0, "gaze_input": false},
                "plant": {"mirror": true, "kp": 800.0, "upper_arm_length": 0.15, "muscle_torque_max": 400.0,
                          "cup_contact_reward": -0.05}}"#,
        )
        .unwrap();
        assert_eq!(departures(&p), ["learner.eval_noise_scale=2", "plant.muscle_torque_max=400", "plant.mirror=true"]);
        assert_eq!(contradictions(&p), ["plant.cup_contact_reward=-0.05", "learner.gaze_input=false"]);
        assert!(departures(&Default::default()).is_empty() && contradictions(&Default::default()).is_empty());
        let paper: Parameters =
            serde_json::from_str(r#"{"learner": {"gaze_input": true}, "plant": {"cup_contact_reward": 0.0}}"#).unwrap();
        assert!(contradictions(&paper).is_empty());
    }
}
