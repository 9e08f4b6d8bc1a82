//! Prints a plant trajectory as CSV (step, shoulder, elbow, tip x, tip y, handle, cup) for an
//! EP random walk with jumps every 0.2 s, to compare two plant versions step by step.
//!
//! `cargo run --release -p reach-models --example trajectory -- [rigid] > traj.csv`

use reach_models::{ArmConfig, ArmPlant};

fn main() {
    let rigid = std::env::args().any(|a| a == "rigid");
    let free = std::env::args().any(|a| a == "free");
    let mut x = 12345u64;
    let mut rnd = move || {
        x = x.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((x >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    };
    let mut cfg = ArmConfig { finger_joints: if rigid { 0 } else { 1 }, ..ArmConfig::default() };
    if free {
        cfg.cup_y = -1.0;
    }
    let mut p = ArmPlant::new(&cfg).unwrap();
    let (mut s, mut e) = (cfg.shoulder_start, cfg.elbow_start);
    println!("step,shoulder,elbow,tip_x,tip_y,handle,cup");
    for k in 0..3000 {
        if k % 20 == 0 {
            s = (s + 0.6 * rnd()).clamp(0.0, std::f64::consts::PI);
            e = (e + 0.6 * rnd()).clamp(0.0, 2.79);
        }
        if k % 600 == 0 {
            p.reset();
        }
        p.step(s, e, 0.01).unwrap();
        let o = p.outputs();
        println!(
            "{k},{},{},{},{},{},{}",
            o.shoulder, o.elbow, o.fingertip[0], o.fingertip[1], o.handle_contact as u8, o.cup_contact as u8
        );
    }
}
