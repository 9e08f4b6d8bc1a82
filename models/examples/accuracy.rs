//! Accuracy of the rapier plant against the exact 2-link reference (analytic::AnalyticArm,
//! RK4 at 1e-5 s): max joint-angle error over 5 s of an EP random walk (rigid hand, cup moved
//! out of reach, EPs kept away from the limits, which the reference does not model).
//!
//! `cargo run --release -p reach-models --example accuracy`

use reach_models::analytic::AnalyticArm;
use reach_models::{ArmConfig, ArmPlant};

fn walk(n: usize, seed: u64) -> Vec<(f64, f64)> {
    let mut x = seed;
    let mut rnd = move || {
        x = x.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((x >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    };
    let (mut s, mut e) = (1.2, 1.0);
    let mut v = Vec::with_capacity(n);
    for i in 0..n {
        if i % 10 == 0 {
            s = (s + 0.3 * rnd()).clamp(0.3, 2.8);
            e = (e + 0.3 * rnd()).clamp(0.3, 2.5);
        }
        v.push((s, e));
    }
    v
}

fn main() {
    let eps = walk(500, 7);
    println!("max |q - q_exact| over 5 s, EP random walk (rad)");
    for joints in [0u32, 1, 4] {
        for sub in [1u32, 2, 4, 8] {
            let cfg = ArmConfig {
                substeps: sub,
                finger_joints: joints,
                cup_x: 0.0,
                cup_y: -1.0,
                shoulder_start: 1.2,
                elbow_start: 1.0,
                ..ArmConfig::default()
            };
            let mut p = ArmPlant::new(&cfg).unwrap();
            let mut a = AnalyticArm::new(&cfg, 1e-5);
            let (mut es, mut ee) = (0.0f64, 0.0f64);
            for &(s, e) in &eps {
                p.step(s, e, 0.01).unwrap();
                a.step(s, e, 0.01);
                let o = p.outputs();
                es = es.max((o.shoulder - a.q[0]).abs());
                ee = ee.max((o.elbow - a.q[1]).abs());
            }
            println!("finger_joints {joints}, substeps {sub}: shoulder {es:.5}  elbow {ee:.5}  max {:.5}", es.max(ee));
        }
    }
}
