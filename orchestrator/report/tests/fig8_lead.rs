//! The Fig. 8 measure on a real trained trial (systems/paper-v2, seed 1, 400,000 cycles:
//! tests/data/fig8-paper-v2-seed1, the report's fig8.csv and fig8_lead.json of that run):
//! the inversion leads computed again from the CSV equal the ones the report wrote, so the
//! committed file is the current algorithm's answer, which tests/python/test_gym_asks_rust.py
//! holds the Python port (reach_gym.evaluate) to.

use std::path::PathBuf;

use reach_protocol::protocol::DT;
use reach_report::analysis::inversion_lead;
use reach_report::report::fig8::{INVERSION_MIN_SWING_DEG, LEAD_MAX_SHIFT};

fn data() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../tests/data/fig8-paper-v2-seed1")
}

/// The columns of fig8.csv by name, in radians, over the rows with an EP_d.
fn columns(names: &[&str]) -> Vec<Vec<f64>> {
    let text = std::fs::read_to_string(data().join("fig8.csv")).unwrap();
    let mut lines = text.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let idx: Vec<usize> = names.iter().map(|n| head.iter().position(|h| h == n).unwrap()).collect();
    let mut out = vec![Vec::new(); names.len()];
    for l in lines {
        let cells: Vec<&str> = l.split(',').collect();
        if cells[idx[0]].is_empty() {
            break;
        }
        for (k, &i) in idx.iter().enumerate() {
            out[k].push(cells[i].parse::<f64>().unwrap().to_radians());
        }
    }
    out
}

#[test]
fn the_committed_leads_are_the_algorithms_answer_on_the_committed_trial() {
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(data().join("fig8_lead.json")).unwrap()).unwrap();
    for joint in ["shoulder", "elbow"] {
        let ep_name = format!("ep_desired_{joint}_deg");
        let q_name = format!("{joint}_deg");
        let c = columns(&[&ep_name, &q_name]);
        assert!(c[0].len() > 50, "a whole trial");
        let lead = inversion_lead(&c[0], &c[1], DT, INVERSION_MIN_SWING_DEG.to_radians(), LEAD_MAX_SHIFT);
        let want = json[format!("inversion_lead_{joint}_s")].as_f64();
        assert!(want.is_some(), "the trial has Fig. 8's {joint} inversion");
        assert_eq!(lead, want, "{joint}");
    }
}
