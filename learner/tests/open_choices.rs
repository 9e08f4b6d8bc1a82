//! The learner parameters of the paper's open choices (docs/calibration.md): the reading of eq. 3's
//! noise buffer and the noise of the evaluations.

use reach_learner::noise::{buffer_update, buffer_update_reading, NoiseGenerator, NoiseReading};
use reach_learner::{Learner, LearnerConfig, StepInput};

fn norm(b: [f64; 2]) -> f64 {
    b[0].hypot(b[1])
}

/// (mean |N^n|, share of steps with |N^n| = 1, max |N^n|) over n steps of one reading.
fn buffer_stats(reading: NoiseReading, n: usize) -> (f64, f64, f64) {
    let mut g = NoiseGenerator::new(11);
    let (mut sum, mut at_one, mut max) = (0.0, 0usize, 0.0f64);
    for _ in 0..n {
        let v = g.next_reading(0.05, 10.0, reading);
        let r = norm(v) / 10.0;
        sum += r;
        at_one += ((r - 1.0).abs() < 1e-12) as usize;
        max = max.max(r);
    }
    (sum / n as f64, at_one as f64 / n as f64, max)
}

#[test]
fn the_printed_buffer_stays_far_below_its_clip() {
    let (mean, at_one, max) = buffer_stats(NoiseReading::Printed, 100_000);
    eprintln!("printed: mean |N^n| {mean:.3}, clipped {at_one:.3}, max {max:.3}");
    assert!(max < 0.5 && at_one == 0.0 && mean > 0.05 && mean < 0.25);
}

#[test]
fn unit_power_reaches_the_clip() {
    let (mean, at_one, max) = buffer_stats(NoiseReading::UnitPower, 100_000);
    eprintln!("unit power: mean |N^n| {mean:.3}, clipped {at_one:.3}, max {max:.3}");
    assert!(mean > 0.6 && mean < 1.0, "mean {mean}");
    assert!(at_one > 0.05 && at_one < 0.5, "share clipped {at_one}");
    assert!((max - 1.0).abs() < 1e-12);
    // without the clip the stationary E|N^b|^2 is 1: a check of the length sqrt((2 - s) / s)
    let mut g = NoiseGenerator::new(3);
    let (mut b, mut sq) = ([0.0f64; 2], 0.0);
    let sigma: f64 = 0.05;
    let len = ((2.0 - sigma) / sigma).sqrt();
    for k in 0..200_000 {
        let u = [g.rng.uniform_pm1(), g.rng.uniform_pm1()];
        let (s, c) = (std::f64::consts::PI * u[0]).sin_cos();
        b = [(1.0 - sigma) * b[0] + sigma * len * c, (1.0 - sigma) * b[1] + sigma * len * s];
        if k > 1000 {
            sq += b[0] * b[0] + b[1] * b[1];
        }
    }
    let m = sq / 199_000.0;
    assert!((m - 1.0).abs() < 0.05, "E|N^b|^2 = {m}");
}

#[test]
fn accumulating_buffer_lives_on_its_clip() {
    let (mean, at_one, _) = buffer_stats(NoiseReading::Accumulating, 100_000);
    eprintln!("accumulating: mean |N^n| {mean:.3}, clipped {at_one:.3}");
    // a random walk of step sigma |U| (about 0.03) over the unit disc: its size is of order 1,
    // five times the printed buffer's, and it reaches the clip
    assert!(at_one > 0.01 && mean > 0.5, "mean {mean}, clipped {at_one}");
    // one step by hand: N^b = N^n + sigma N^rand
    let b = buffer_update_reading([0.3, -0.2], [1.0, 0.5], 0.1, NoiseReading::Accumulating);
    assert!((b[0] - 0.4).abs() < 1e-15 && (b[1] + 0.15).abs() < 1e-15);
}

#[test]
fn unit_length_is_always_normalised() {
    let (mean, at_one, _) = buffer_stats(NoiseReading::UnitLength, 20_000);
    assert!((mean - 1.0).abs() < 1e-12 && at_one == 1.0);
    // same direction as the printed update
    let p = buffer_update([0.1, 0.05], [0.3, -0.9], 0.05);
    let u = buffer_update_reading([0.1, 0.05], [0.3, -0.9], 0.05, NoiseReading::UnitLength);
    let n = norm(p);
    assert!((u[0] - p[0] / n).abs() < 1e-15 && (u[1] - p[1] / n).abs() < 1e-15);
}

#[test]
fn every_reading_draws_the_same_random_stream() {
    let mut gs: Vec<NoiseGenerator> = (0..4).map(|_| NoiseGenerator::new(5)).collect();
    for _ in 0..1000 {
        for (k, g) in gs.iter_mut().enumerate() {
            g.next_reading(0.05, 10.0, NoiseReading::from_index(k as u32).unwrap());
        }
    }
    for g in &gs[1..] {
        assert_eq!(g.rng, gs[0].rng);
    }
    // and the printed reading is what `next` always was
    let mut a = NoiseGenerator::new(9);
    let mut b = NoiseGenerator::new(9);
    for _ in 0..1000 {
        assert_eq!(a.next(0.05, 10.0), b.next_reading(0.05, 10.0, NoiseReading::Printed));
    }
}

fn input(k: usize, learning: bool) -> StepInput {
    let t = k as f64 * 0.01;
    StepInput {
        shoulder: 1.2 + 0.3 * t.sin(),
        elbow: 1.0 + 0.2 * (2.0 * t).cos(),
        gaze_pan: 0.0,
        gaze_tilt: -0.8,
        reward: if k % 97 == 96 { 1.0 } else { 0.0 },
        trial_start: k % 97 == 0,
        ability: 0.3,
        learning,
    }
}

#[test]
fn noise_buffer_changes_the_learners_eps() {
    let run = |noise_buffer: u32| {
        let mut l = Learner::new(LearnerConfig { noise_buffer, ..LearnerConfig::default() }).unwrap();
        (0..300).map(|k| l.step(&input(k, true)).unwrap().ep_shoulder).collect::<Vec<_>>()
    };
    let printed = run(0);
    assert_eq!(printed, run(0));
    for r in 1..4 {
        let other = run(r);
        let diff = printed.iter().zip(&other).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        assert!(diff > 0.05, "reading {r}: EPs differ by at most {diff} rad");
    }
    assert!(Learner::new(LearnerConfig { noise_buffer: 4, ..LearnerConfig::default() }).is_err());
}

#[test]
fn eval_noise_scale_acts_on_frozen_steps_only() {
    let mk = |eval_noise_scale: f64, clamp_desired: bool| {
        Learner::new(LearnerConfig { eval_noise_scale, clamp_desired, ..LearnerConfig::default() }).unwrap()
    };
    // learning on: the scale changes nothing
    let (mut a, mut b) = (mk(1.0, false), mk(0.0, false));
    for k in 0..200 {
        assert_eq!(a.step(&input(k, true)).unwrap(), b.step(&input(k, true)).unwrap());
    }
    // learning off: with scale 0, EP_n = J + A (EP_d - J) exactly (grid units, clamped)
    let mut moved = 0.0f64;
    for k in 200..400 {
        let i = input(k, false);
        let oa = a.step(&i).unwrap();
        let ob = b.step(&i).unwrap();
        let d = b.last_step();
        let cfg = b.config();
        let j = [
            20.0 * (i.shoulder - cfg.shoulder_min) / (cfg.shoulder_max - cfg.shoulder_min),
            20.0 * (i.elbow - cfg.elbow_min) / (cfg.elbow_max - cfg.elbow_min),
        ];
        for (q, &jq) in j.iter().enumerate() {
            let expect = (jq + i.ability * (d.ep_desired_grid[q] - jq)).clamp(0.0, 20.0);
            assert!((d.ep_noisy_grid[q] - expect).abs() < 1e-12, "step {k}: {} vs {expect}", d.ep_noisy_grid[q]);
        }
        assert_eq!(d.noise, [0.0, 0.0]);
        moved = moved.max((oa.ep_shoulder - ob.ep_shoulder).abs());
    }
    assert!(moved > 0.01, "scale 1 keeps the noise: EPs differ by {moved}");
    // the Fig. 7 test (clamp_desired) keeps its noise
    let (mut a, mut b) = (mk(1.0, true), mk(0.0, true));
    for k in 0..200 {
        assert_eq!(a.step(&input(k, false)).unwrap(), b.step(&input(k, false)).unwrap());
    }
}

#[test]
fn the_new_parameters_survive_the_state_round_trip() {
    let cfg = LearnerConfig { noise_buffer: 3, eval_noise_scale: 0.25, gaze_input: false, ..LearnerConfig::default() };
    let mut l = Learner::new(cfg.clone()).unwrap();
    for k in 0..50 {
        l.step(&input(k, true)).unwrap();
    }
    let mut r = Learner::from_bytes(&l.to_bytes()).unwrap();
    assert_eq!(r.config(), &cfg);
    for k in 50..100 {
        assert_eq!(l.step(&input(k, false)).unwrap(), r.step(&input(k, false)).unwrap());
    }
}

/// `gaze_input` false: the gaze map's 441 inputs are zero, so the learner's steps do not
/// depend on the gaze at all (and equal those of a learner whose gaze lies far outside its
/// map, the earlier trick); true: the gaze moves the actor's EP_d.
#[test]
fn gaze_input_off_removes_the_gaze_map() {
    let run = |gaze_input: bool, tilt: f64, tilt_range: (f64, f64)| {
        let cfg =
            LearnerConfig { gaze_input, tilt_min: tilt_range.0, tilt_max: tilt_range.1, ..LearnerConfig::default() };
        let mut l = Learner::new(cfg).unwrap();
        let mut out = Vec::new();
        for k in 0..400 {
            let o = l.step(&StepInput { gaze_tilt: tilt, ..input(k, true) }).unwrap();
            assert!(gaze_input || l.inputs()[441..].iter().all(|&x| x == 0.0), "step {k}: a gaze input is not zero");
            out.push((o.ep_desired_shoulder, o.ep_desired_elbow, o.value));
        }
        out
    };
    let paper = (-std::f64::consts::FRAC_PI_2, 0.0);
    let off = run(false, -0.8, paper);
    assert_eq!(off, run(false, -0.2, paper), "gaze off: the gaze changes nothing");
    // the trick of moving the gaze off its map gives the same steps
    assert_eq!(off, run(true, -0.8, (0.5, 1.0)));
    let on = run(true, -0.8, paper);
    let diff = on.iter().zip(&off).map(|(a, b)| (a.0 - b.0).abs().max((a.1 - b.1).abs())).fold(0.0, f64::max);
    assert!(diff > 1e-3, "gaze on: EP_d differs from gaze off by {diff} rad only");
}
