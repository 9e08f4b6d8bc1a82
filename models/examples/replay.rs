//! Replays a recorded training run (`reach train --trace`: trials.csv + trace.csv) through
//! the plant alone and prints the cost per step: the plant's share of the real closed loop,
//! without the learner or FMI.
//!
//! `cargo run --release -p reach-models --example replay -- RUN_DIR [finger_joints [max_steps]]`
//! (`REPLAY_REPS` sets the number of repetitions, default 3)

mod recorded;

use reach_models::{ArmConfig, ArmPlant};
use std::time::Instant;

fn main() {
    let mut args = std::env::args().skip(1);
    let dir = std::path::PathBuf::from(args.next().expect("usage: replay RUN_DIR [finger_joints]"));
    let joints: u32 = args.next().map(|s| s.parse().expect("finger_joints")).unwrap_or(1);
    let recorded::Recorded { starts, mut steps } = recorded::load(&dir);
    if let Some(n) = args.next() {
        steps.truncate(n.parse().expect("max steps"));
    }
    let cfg = ArmConfig { finger_joints: joints, ..ArmConfig::default() };
    let mut p = ArmPlant::new(&cfg).unwrap();
    for rep in 0..std::env::var("REPLAY_REPS").map(|v| v.parse().unwrap()).unwrap_or(3) {
        let mut cur = usize::MAX;
        let (mut contacts, mut t_step) = (0u64, 0.0f64);
        let t0 = Instant::now();
        for &(trial, s, e) in &steps {
            if trial != cur {
                cur = trial;
                let (a, b) = starts[trial];
                p.reset_to(a, b).unwrap();
            }
            let t = Instant::now();
            p.step(s, e, 0.01).unwrap();
            t_step += t.elapsed().as_secs_f64();
            contacts += p.outputs().cup_contact as u64;
        }
        let total = t0.elapsed().as_secs_f64();
        println!(
            "rep {rep}: finger_joints {joints}: {:.2} us/step ({:.2} incl. resets), {} steps, {:.1} % with cup contact",
            t_step * 1e6 / steps.len() as f64,
            total * 1e6 / steps.len() as f64,
            steps.len(),
            100.0 * contacts as f64 / steps.len() as f64
        );
    }
}
