//! µs per learner step, fast (sparse) and dense, on the toy task's closed loop.
//! Run: `cargo bench -p reach-learner --bench step`
use reach_learner::toy::ToyTask;
use reach_learner::{Learner, LearnerConfig};
use std::time::Instant;

/// Closed loop on the toy task: returns (best block, median block, mean) in us/step and
/// the mean number of active inputs. Blocks of `block` steps, `blocks` of them, after `warm`.
fn run(dense: bool, warm: usize, block: usize, blocks: usize) -> (f64, f64, f64, f64) {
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
    let mean = times.iter().sum::<f64>() / times.len() as f64;
    times.sort_by(|a, b| a.partial_cmp(b).unwrap());
    (times[0], times[times.len() / 2], mean, active as f64 / (block * blocks) as f64)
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
        let (best, med, _, act) = run(true, 1000, 50, blocks * 4);
        println!(
            "dense: best {best:8.2} us/step, median {med:8.2} ({act:.1} active inputs/step); best/floor = {:.2}",
            best / fmin
        );
    }
    if only("fast") {
        let (best, med, mean, act) = run(false, 5000, 100, blocks * 50);
        println!("fast : best {best:8.2} us/step, median {med:8.2}, mean {mean:8.2} (blocks of 100 steps; {act:.1} active inputs/step)");
        let sets = active_sets(5000, 20_000);
        let f: Vec<f64> = (0..blocks).map(|_| sparse_floor_us(&sets)).collect();
        let fmin = f.iter().cloned().fold(f64::INFINITY, f64::min);
        println!(
            "sparse floor (one pass reading and writing the weights and traces of each step's active rows, {} steps): {fmin:8.2} us/step; fast mean / floor = {:.2}",
            sets.len(),
            mean / fmin
        );
    }
}

/// The active input rows of `n` steps of the toy closed loop (after `warm` steps).
fn active_sets(warm: usize, n: usize) -> Vec<Vec<u32>> {
    let cfg = LearnerConfig { seed: 5, ..LearnerConfig::default() };
    let mut l = Learner::new(cfg.clone()).unwrap();
    let mut task = ToyTask::new(&cfg, 11, 0.5);
    let mut sets = Vec::with_capacity(n);
    for k in 0..warm + n {
        let out = l.step(&task.input(true)).unwrap();
        task.advance(&out);
        if k >= warm {
            sets.push((0..882u32).filter(|&i| l.inputs()[i as usize] != 0.0).collect());
        }
    }
    sets
}

/// The sparse floor: per step, each active row's 448 weights and 448 traces read and
/// written once (w += c e, e = 0.75 - 0.5 e), in the fast path's row layout and at its SIMD width;
/// the least memory traffic of any exact step (eq. 6 changes every weight and trace of an
/// active row). Mean us per step over `sets`.
fn sparse_floor_us(sets: &[Vec<u32>]) -> f64 {
    const S: usize = 448;
    let mut w = vec![0.5f32; 882 * S];
    let mut e = vec![0.25f32; 882 * S];
    let row = floor_row_kernel();
    let t0 = Instant::now();
    for (k, set) in sets.iter().enumerate() {
        let c = 1e-3 * (k % 7) as f32;
        for &i in set {
            let r = i as usize * S..(i as usize + 1) * S;
            row(&mut w[r.clone()], &mut e[r], c);
        }
    }
    std::hint::black_box((&w, &e));
    t0.elapsed().as_secs_f64() * 1e6 / sets.len() as f64
}

#[inline(always)]
fn floor_body(w: &mut [f32], e: &mut [f32], c: f32) {
    for (w, e) in w.iter_mut().zip(e.iter_mut()) {
        *w += c * *e;
        // (not a pure decay, which would run into subnormals over the replay)
        *e = 0.75 - 0.5 * *e;
    }
}

/// The floor's row pass at the fast path's SIMD level, chosen once.
fn floor_row_kernel() -> fn(&mut [f32], &mut [f32], f32) {
    #[cfg(target_arch = "x86_64")]
    {
        #[target_feature(enable = "avx512f,avx2")]
        unsafe fn k512(w: &mut [f32], e: &mut [f32], c: f32) {
            floor_body(w, e, c)
        }
        #[target_feature(enable = "avx2")]
        unsafe fn k2(w: &mut [f32], e: &mut [f32], c: f32) {
            floor_body(w, e, c)
        }
        fn safe512(w: &mut [f32], e: &mut [f32], c: f32) {
            // SAFETY: chosen only when simd_level() (run-time detection) reports AVX-512F.
            unsafe { k512(w, e, c) }
        }
        fn safe2(w: &mut [f32], e: &mut [f32], c: f32) {
            // SAFETY: chosen only when simd_level() (run-time detection) reports AVX2.
            unsafe { k2(w, e, c) }
        }
        match reach_learner::kernels::simd_level() {
            "avx512f" => return safe512,
            "avx2" => return safe2,
            _ => {}
        }
    }
    floor_body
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
