//! Cost of one 0.01 s plant step (plain std::time, no criterion).
//!
//! `cargo bench -p reach-models`

use reach_models::{ArmConfig, ArmPlant};
use std::time::Instant;

fn eps(n: usize) -> Vec<(f64, f64)> {
    let mut x = 12345u64;
    let mut rnd = move || {
        x = x.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((x >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    };
    let (mut s, mut e) = (1.57, 1.57);
    (0..n)
        .map(|i| {
            if i % 20 == 0 {
                s = (s + 0.5 * rnd()).clamp(0.0, std::f64::consts::PI);
                e = (e + 0.5 * rnd()).clamp(0.0, 2.79);
            }
            (s, e)
        })
        .collect()
}

/// CPU time of this thread, ns (Linux schedstat), so that other processes on a loaded machine
/// do not inflate the numbers; `None` elsewhere.
fn thread_cpu_ns() -> Option<u64> {
    std::fs::read_to_string("/proc/thread-self/schedstat").ok()?.split_whitespace().next()?.parse().ok()
}

/// (wall us/step, cpu us/step)
fn bench(cfg: &ArmConfig, seq: &[(f64, f64)]) -> (f64, f64) {
    let mut p = ArmPlant::new(cfg).unwrap();
    // warm-up
    for &(s, e) in seq.iter().take(200) {
        p.step(s, e, 0.01).unwrap();
    }
    let (mut best, mut best_cpu) = (f64::INFINITY, f64::INFINITY);
    for _ in 0..5 {
        p.reset();
        let c0 = thread_cpu_ns();
        let t = Instant::now();
        for (i, &(s, e)) in seq.iter().enumerate() {
            if i % 600 == 599 {
                p.reset();
            }
            p.step(s, e, 0.01).unwrap();
        }
        best = best.min(t.elapsed().as_secs_f64() * 1e6 / seq.len() as f64);
        if let (Some(a), Some(b)) = (c0, thread_cpu_ns()) {
            best_cpu = best_cpu.min((b - a) as f64 * 1e-3 / seq.len() as f64);
        }
    }
    std::hint::black_box(p.outputs());
    (best, best_cpu)
}

fn main() {
    let seq = eps(20_000);
    println!("ArmPlant: microseconds per 0.01 s step (EP random walk incl. cup contacts, best of 5; wall and thread CPU time)");
    for sub in [1u32, 2, 4] {
        for joints in [1u32, 4, 0] {
            let cfg = ArmConfig { substeps: sub, finger_joints: joints, ..ArmConfig::default() };
            let (us, cpu) = bench(&cfg, &seq);
            println!(
                "  {:<28} substeps {sub}: {us:7.2} us/step wall, {cpu:7.2} us/step cpu",
                match joints {
                    0 => "rigid hand",
                    1 => "default hand (1 finger joint)",
                    _ => "4 finger joints",
                }
            );
        }
    }
    let cfg = ArmConfig::default();
    let mut p = ArmPlant::new(&cfg).unwrap();
    for &(s, e) in seq.iter().take(300) {
        p.step(s, e, 0.01).unwrap();
    }
    let n = 2000;
    let t = Instant::now();
    for _ in 0..n {
        p.reset();
    }
    println!("  reset: {:.2} us", t.elapsed().as_secs_f64() * 1e6 / n as f64);
    let t = Instant::now();
    for _ in 0..200 {
        std::hint::black_box(ArmPlant::new(&cfg).unwrap());
    }
    println!("  new: {:.2} us", t.elapsed().as_secs_f64() * 1e6 / 200.0);
    let b = p.to_bytes();
    let t = Instant::now();
    for _ in 0..200 {
        std::hint::black_box(p.to_bytes());
    }
    let ts = t.elapsed().as_secs_f64() * 1e6 / 200.0;
    let t = Instant::now();
    for _ in 0..200 {
        std::hint::black_box(ArmPlant::from_bytes(&cfg, &b).unwrap());
    }
    let tf = t.elapsed().as_secs_f64() * 1e6 / 200.0;
    println!("  to_bytes: {ts:.1} us ({} bytes), from_bytes: {tf:.1} us", b.len());
}
