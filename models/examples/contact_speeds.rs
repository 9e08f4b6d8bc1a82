//! How fast the hand is when it meets the cup or the handle in a recorded training run,
//! and how deep it sinks in: the measurement behind the contact test of
//! `tests/contact_speed.rs` (is continuous collision detection needed, and
//! which contact prediction distance).
//!
//! ```sh
//! reach train --trace --no-report --out RUN
//! cargo run --release -p reach-models --example contact_speeds -- RUN [substeps]
//! ```
//!
//! Replays the run's EPs (trace.csv) from each trial's start posture (trials.csv) through
//! the plant, and prints, for the steps at which a cup or handle contact begins, the
//! distribution of the hand's speed (the fastest of wrist and fingertip over the step
//! before) and the deepest penetration of the arm into the cup and of the hand into the
//! handle over the run.

mod recorded;

use reach_models::{ArmConfig, ArmPlant};

fn wrist(cfg: &ArmConfig, s: f64, e: f64) -> [f64; 2] {
    let (l1, l2) = (cfg.upper_arm_length, cfg.forearm_length);
    [l1 * s.cos() + l2 * (s + e).cos(), l1 * s.sin() + l2 * (s + e).sin()]
}

fn pct(v: &mut [f64], p: f64) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    v[((v.len() - 1) as f64 * p).round() as usize]
}

fn main() {
    let mut args = std::env::args().skip(1);
    let dir = std::path::PathBuf::from(args.next().expect("usage: contact_speeds RUN_DIR [substeps]"));
    let substeps: u32 = args.next().map(|s| s.parse().expect("substeps")).unwrap_or(1);
    let run = recorded::load(&dir);
    let cfg = ArmConfig { substeps, ..ArmConfig::default() };
    let mut p = ArmPlant::new(&cfg).unwrap();
    let (mut cur, mut prev_w, mut prev_tip) = (usize::MAX, [0.0; 2], [0.0; 2]);
    let (mut was_cup, mut was_handle) = (false, false);
    let (mut cup_speeds, mut handle_speeds, mut all_speeds) = (Vec::new(), Vec::new(), Vec::new());
    let (mut cup_depth, mut handle_depth, mut steps) = (0.0f64, 0.0f64, 0usize);
    for &(trial, s, e) in &run.steps {
        if trial != cur {
            cur = trial;
            p.reset_to(run.starts[trial].0, run.starts[trial].1).unwrap();
            let o = p.outputs();
            prev_w = wrist(&cfg, o.shoulder, o.elbow);
            prev_tip = [o.fingertip[0], o.fingertip[1]];
            (was_cup, was_handle) = (o.cup_contact, o.handle_contact);
        }
        p.step(s, e, 0.01).unwrap();
        steps += 1;
        let o = p.outputs();
        let w = wrist(&cfg, o.shoulder, o.elbow);
        let tip = [o.fingertip[0], o.fingertip[1]];
        let v =
            ((w[0] - prev_w[0]).hypot(w[1] - prev_w[1])).max((tip[0] - prev_tip[0]).hypot(tip[1] - prev_tip[1])) / 0.01;
        all_speeds.push(v);
        if o.cup_contact && !was_cup {
            cup_speeds.push(v);
        }
        if o.handle_contact && !was_handle {
            handle_speeds.push(v);
        }
        cup_depth = cup_depth.max(p.cup_penetration());
        handle_depth = handle_depth.max(p.handle_penetration());
        (was_cup, was_handle, prev_w, prev_tip) = (o.cup_contact, o.handle_contact, w, tip);
    }
    println!("{steps} steps, {} trials, substeps {substeps}", cur + 1);
    for (what, v) in [
        ("every step", &mut all_speeds),
        ("cup contact onset", &mut cup_speeds),
        ("handle contact onset", &mut handle_speeds),
    ] {
        let n = v.len();
        println!(
            "hand speed at {what} (n {n}): median {:.2}, p99 {:.2}, p99.9 {:.2}, max {:.2} m/s",
            pct(v, 0.5),
            pct(v, 0.99),
            pct(v, 0.999),
            pct(v, 1.0)
        );
    }
    println!("deepest penetration: cup {:.1} mm, handle {:.1} mm", cup_depth * 1e3, handle_depth * 1e3);
}
