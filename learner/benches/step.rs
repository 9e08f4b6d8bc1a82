//! µs per learner step, fast (sparse) and dense, on the toy task's closed loop.
//! Run: `cargo bench -p reach-learner --bench step`
use reach_learner::toy::ToyTask;
use reach_learner::{Learner, LearnerConfig};
use std::time::Instant;

/// Closed loop on the toy task: returns (best block, median block) in us/step and the
/// mean number of active inputs. Blocks of `block` steps, `blocks` of them, after `warm`.
fn run(dense: bool, warm: usize, block: usize, blocks: usize) -> (f64, f64, f64) {
    let cfg = LearnerConfig { dense_updates: dense, seed: 5, ..LearnerConfig::default() };
    let mut l = Learner::new(cfg.clone()).unwrap();
    let mut task = ToyTask::new(&cfg, 11, 0.5);
    let mut active = 0usize;
    for _ in 0..warm {
        let out = l.step(&task.input(true)).unwrap();
        task.advance(&out);
    }
    let mut times = Vec::new();
    for _ in 0..blocks {
        let t0 = Instant::now();
        for _ in 0..block {
            let out = l.step(&task.input(true)).unwrap();
            active += l.last_step().active_inputs;
            task.advance(&out);
        }
        times.push(t0.elapsed().as_secs_f64() * 1e6 / block as f64);
    }
    times.sort_by(|a, b| a.partial_cmp(b).unwrap());
    (times[0], times[times.len() / 2], active as f64 / (block * blocks) as f64)
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let only = |name: &str| !args.iter().any(|a| a == "fast" || a == "dense") || args.iter().any(|a| a == name);
    let quick = args.iter().any(|a| a == "--quick");
    let blocks = if quick { 3 } else { 10 };
    if args.iter().any(|a| a == "--avx2") {
        reach_learner::kernels::set_avx512_enabled(false);
    }
    if args.iter().any(|a| a == "--baseline") {
        reach_learner::kernels::set_simd_enabled(false);
    }
    println!("kernels: {}", reach_learner::kernels::simd_level());
    if only("dense") {
        let f: Vec<f64> = (0..blocks * 4).map(|_| floor_us(50)).collect();
        let fmin = f.iter().cloned().fold(f64::INFINITY, f64::min);
        println!("memory floor, one pass reading+writing 2 x 1.58 MB: best {fmin:8.2} us");
        let (best, med, act) = run(true, 1000, 50, blocks * 4);
        println!("dense: best {best:8.2} us/step, median {med:8.2} ({act:.1} active inputs/step); best/floor = {:.2}", best / fmin);
    }
    if only("fast") {
        let (best, med, act) = run(false, 5000, 100, blocks * 50);
        println!("fast : best {best:8.2} us/step, median {med:8.2} ({act:.1} active inputs/step)");
    }
}

/// Memory floor of one dense pass: read and write two 882 x 448 f32 matrices once.
#[allow(dead_code)]
fn floor_us(reps: usize) -> f64 {
    let n = 882 * 448;
    let mut w = vec![0.5f32; n];
    let mut e = vec![0.25f32; n];
    let t0 = Instant::now();
    for r in 0..reps {
        let c = 1e-3 * (r % 7) as f32;
        floor_pass(&mut w, &mut e, c);
    }
    std::hint::black_box(&w);
    t0.elapsed().as_secs_f64() * 1e6 / reps as f64
}

#[inline(never)]
fn floor_pass(w: &mut [f32], e: &mut [f32], c: f32) {
    #[cfg(target_arch = "x86_64")]
    {
        #[target_feature(enable = "avx2")]
        unsafe fn k(w: &mut [f32], e: &mut [f32], c: f32) {
            for (w, e) in w.iter_mut().zip(e.iter_mut()) {
                *w += c * *e;
                *e = 0.75 - 0.5 * *e;
            }
        }
        if std::arch::is_x86_feature_detected!("avx2") {
            return unsafe { k(w, e, c) };
        }
    }
    for (w, e) in w.iter_mut().zip(e.iter_mut()) {
        *w += c * *e;
        *e = 0.75 - 0.5 * *e;
    }
}
