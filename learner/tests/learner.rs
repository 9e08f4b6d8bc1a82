//! Behaviour of the whole learner: step order, trial starts, frozen learning, the clamp,
//! input errors, reset, state save/restore, and the fast path against the dense reference.

use reach_learner::toy::ToyTask;
use reach_learner::{Learner, LearnerConfig, LearnerError, OpenLoop, StepInput};

fn cfg(dense: bool) -> LearnerConfig {
    LearnerConfig { dense_updates: dense, ..LearnerConfig::default() }
}

/// Angles of grid point (g1, g2) of the arm map and of the gaze map for the default config.
fn arm_rad(c: &LearnerConfig, g: [f64; 2]) -> [f64; 2] {
    [
        c.shoulder_min + g[0] * (c.shoulder_max - c.shoulder_min) / 20.0,
        c.elbow_min + g[1] * (c.elbow_max - c.elbow_min) / 20.0,
    ]
}
fn gaze_rad(c: &LearnerConfig, g: [f64; 2]) -> [f64; 2] {
    [c.pan_min + g[0] * (c.pan_max - c.pan_min) / 20.0, c.tilt_min + g[1] * (c.tilt_max - c.tilt_min) / 20.0]
}

fn input(c: &LearnerConfig, arm: [f64; 2], gaze: [f64; 2], reward: f64, start: bool, ability: f64) -> StepInput {
    let a = arm_rad(c, arm);
    let g = gaze_rad(c, gaze);
    StepInput {
        shoulder: a[0],
        elbow: a[1],
        gaze_pan: g[0],
        gaze_tilt: g[1],
        reward,
        trial_start: start,
        ability,
        learning: true,
    }
}

/// Runs the closed loop on the toy task for `n` steps.
fn run_toy(l: &mut Learner, task: &mut ToyTask, n: usize, learning: bool) {
    for _ in 0..n {
        let out = l.step(&task.input(learning)).unwrap();
        task.advance(&out);
    }
}

#[test]
fn step_order_matches_design() {
    for dense in [true, false] {
        let c = cfg(dense);
        let mut l = Learner::new(c.clone()).unwrap();
        let p = [10.0, 10.0];
        let gz = [10.0, 15.0];
        // Step 1: trial start. v_1 = 0, s_1 = 0; traces become x_1 (critic) and c_j x_i (actor).
        let o1 = l.step(&input(&c, p, gz, 0.0, true, 0.5)).unwrap();
        assert_eq!((o1.value, o1.surprise), (0.0, 0.0));
        let x: Vec<f64> = l.inputs().iter().map(|&v| v as f64).collect();
        let a1 = l.last_step().activations.clone();
        let ep1 = l.last_step().ep_noisy_grid;
        // Initial activations: y = 0.001 * sum_i x_i for every j.
        let s1: f64 = x.iter().sum();
        assert!((a1[0] - (0.001 * s1).tanh()).abs() < 1e-6, "{} vs {}", a1[0], (0.001 * s1).tanh());
        // Critic traces = x (arm part), actor trace of (j, i) = (aEP_j - a_j) x_i (s_1 = 0 >= 0).
        assert_eq!(l.critic_traces()[10 * 21 + 10], 1.0);
        let aep = |j: usize| {
            let (j1, j2) = ((j / 21) as f64, (j % 21) as f64);
            (-((ep1[0] - j1).powi(2) + (ep1[1] - j2).powi(2)) / 2.0).exp()
        };
        let i0 = 10 * 21 + 10;
        for j in [0usize, 200, 220, 440] {
            let want = (aep(j) - a1[j]) * x[i0];
            assert!((l.actor_trace(j, i0) - want).abs() < 1e-6, "trace {j}");
        }

        // Step 2: same posture, reward 1. v_2 is computed with the weights before the update
        // (still 0); s_2 = r - v_1 = 1; then w_i += eta * 1 * e_i (the step-1 trace = x_1).
        let o2 = l.step(&input(&c, p, gz, 1.0, false, 0.5)).unwrap();
        assert_eq!(o2.value, 0.0);
        assert_eq!(o2.surprise, 1.0);
        for i in [i0, i0 + 1, i0 + 21, 0] {
            assert!((l.critic_weights()[i] - 0.06 * x[i]).abs() < 1e-15);
        }
        // The actor's activations of step 2 use the *updated* weights:
        // y_j = sum_i (0.001 + eta * 1 * e_ji) x_i = 0.001 S1 + eta c_j S2.
        let s2: f64 = x.iter().map(|v| v * v).sum();
        let a2 = &l.last_step().activations;
        for j in [0usize, 100, 220, 300, 440] {
            let y = 0.001 * s1 + 0.06 * (aep(j) - a1[j]) * s2;
            let want = if y > 0.0 { y.tanh() } else { 0.0 };
            assert!((a2[j] - want).abs() < 2e-6, "a2[{j}] = {} want {want}", a2[j]);
        }
        // Weights: w_ji = 0.001 + eta * e_ji(step 1).
        assert!((l.actor_weight(220, i0) - (0.001 + 0.06 * (aep(220) - a1[220]) * x[i0])).abs() < 1e-7);

        // Step 3: reward 0, s_3 = 0 + gamma v_3 - v_2 with v_3 = eta * sum x_i^2 (arm map).
        let o3 = l.step(&input(&c, p, gz, 0.0, false, 0.5)).unwrap();
        let s2_arm: f64 = x[..441].iter().map(|v| v * v).sum();
        assert!((o3.value - 0.06 * s2_arm).abs() < 1e-12);
        assert!((o3.surprise - 0.99 * o3.value).abs() < 1e-15);
    }
}

#[test]
fn trial_start_zeroes_traces_and_does_not_learn() {
    for dense in [true, false] {
        let c = cfg(dense);
        let mut l = Learner::new(c.clone()).unwrap();
        let mut task = ToyTask::new(&c, 3, 0.3);
        run_toy(&mut l, &mut task, 300, true);
        let w_before = l.actor_weights();
        let cw_before = l.critic_weights().to_vec();
        // A trial start at a far posture: every trace restarts from 0.
        let o = l.step(&input(&c, [2.0, 18.0], [10.0, 15.0], 1.0, true, 0.3)).unwrap();
        assert_eq!(o.surprise, 0.0);
        assert_eq!(l.actor_weights(), w_before, "no actor learning on a trial start");
        assert_eq!(l.critic_weights(), &cw_before[..]);
        let x = l.inputs().to_vec();
        for (i, &e) in l.critic_traces().iter().enumerate() {
            assert_eq!(e, x[i] as f64, "critic trace {i} is x_i only");
        }
        let a = l.last_step().activations.clone();
        let ep = l.last_step().ep_noisy_grid;
        let e = l.actor_traces();
        for i in 0..882 {
            for j in (0..441).step_by(20) {
                let (j1, j2) = ((j / 21) as f64, (j % 21) as f64);
                let aep = (-((ep[0] - j1).powi(2) + (ep[1] - j2).powi(2)) / 2.0).exp();
                let want = ((aep - a[j]) as f32 * x[i]) as f64;
                let got = e[i * 441 + j] as f64;
                assert!(
                    (got - if want.abs() < 1e-20 { 0.0 } else { want }).abs() <= 1e-6 * want.abs().max(1e-12),
                    "e[{j},{i}]"
                );
            }
        }
    }
}

/// `learning = false` freezes every weight and trace (docs/design.md 2.2), trial starts
/// included, and the step count stands still; the frozen steps' outputs are computed from
/// the learned weights: the activations are positive tanh of sum_i x_i w_ji, summed here
/// from the learner's reported weights and inputs.
#[test]
fn learning_false_freezes_weights_and_traces() {
    for dense in [true, false] {
        let c = cfg(dense);
        let mut l = Learner::new(c.clone()).unwrap();
        let mut task = ToyTask::new(&c, 5, 0.2);
        run_toy(&mut l, &mut task, 500, true);
        let (w, cw) = (l.actor_weights(), l.critic_weights().to_vec());
        let (e, ce) = (l.actor_traces(), l.critic_traces().to_vec());
        let steps = l.steps();
        let mut starts = 0;
        for _ in 0..1500 {
            let inp = task.input(false);
            starts += inp.trial_start as usize;
            let out = l.step(&inp).unwrap();
            task.advance(&out);
            let x = l.inputs();
            let a = &l.last_step().activations;
            for j in (0..441).step_by(10) {
                let mut y = 0.0f32;
                for i in (0..882).filter(|&i| x[i] != 0.0) {
                    y += x[i] * w[i * 441 + j];
                }
                let want = if y > 0.0 { reach_learner::kernels::tanh_f32(y) } else { 0.0 };
                assert_eq!(a[j], want as f64, "activation {j} (dense {dense})");
            }
        }
        assert!(starts >= 3, "the frozen steps cross trial starts ({starts})");
        // also a rewarded step with learning off
        let mut inp = task.input(false);
        inp.reward = 1.0;
        l.step(&inp).unwrap();
        assert_eq!(l.actor_weights(), w);
        assert_eq!(l.critic_weights(), &cw[..]);
        assert_eq!(l.actor_traces(), e, "actor traces moved with learning off (dense {dense})");
        assert_eq!(l.critic_traces(), &ce[..], "critic traces moved with learning off");
        assert_eq!(l.steps(), steps, "frozen steps counted as learning steps");
    }
}

/// Learning resumes after frozen steps exactly where it stopped: from the next trial
/// start on, the dense reference, fed the same inputs and actions, continues bit for bit
/// as a copy that never froze (the noise is replaced by the same EP through the open
/// loop, as the frozen steps drew noise of their own). The fast implementation matches
/// within the f32 rounding of its long catch-ups. (Mid-trial the first surprise would
/// differ: v_{t-1} is the last step's value, frozen or not.)
#[test]
fn learning_resumes_after_frozen_steps() {
    for dense in [true, false] {
        let c = cfg(dense);
        let mut l = Learner::new(c.clone()).unwrap();
        let mut task = ToyTask::new(&c, 9, 0.2);
        run_toy(&mut l, &mut task, 800, true);
        let mut never = l.clone();
        let mut frozen_task = ToyTask::new(&c, 10, 0.2);
        run_toy(&mut l, &mut frozen_task, 300, false);
        for k in 0..600 {
            let mut inp = task.input(true);
            inp.trial_start |= k == 0;
            let a = never.step(&inp).unwrap();
            let ep = never.last_step().ep_noisy_grid;
            let b = l
                .step_open_loop(&inp, &reach_learner::OpenLoop { activations: None, ep_noisy_grid: Some(ep) })
                .unwrap();
            if dense {
                assert_eq!((a.ep_desired_shoulder, a.value, a.surprise), (b.ep_desired_shoulder, b.value, b.surprise));
            }
            task.advance(&a);
        }
        let (wa, wb) = (never.actor_weights(), l.actor_weights());
        let worst = wa.iter().zip(&wb).map(|(x, y)| (x - y).abs()).fold(0.0f32, f32::max);
        if dense {
            assert_eq!(wa, wb, "dense: learning after frozen steps differs from never freezing");
        } else {
            assert!(worst < 1e-5, "fast: weights differ by {worst:e} after frozen steps");
        }
        assert_eq!(never.critic_weights(), l.critic_weights(), "critic (shared f64 code) differs");
    }
}

#[test]
fn clamp_desired_holds_ep_d() {
    for dense in [true, false] {
        let c = LearnerConfig { clamp_desired: true, ..cfg(dense) };
        let mut l = Learner::new(c.clone()).unwrap();
        assert_eq!(l.outputs().ep_desired_shoulder, c.clamp_shoulder);
        let mut task = ToyTask::new(&c, 9, 0.6);
        for k in 0..2000 {
            let out = l.step(&task.input(true)).unwrap();
            assert_eq!(out.ep_desired_shoulder, c.clamp_shoulder, "step {k}");
            assert_eq!(out.ep_desired_elbow, c.clamp_elbow);
            task.advance(&out);
        }
        // With A = 1 the muscles get exactly the clamp (up to rounding).
        let mut inp = task.input(true);
        inp.ability = 1.0;
        let out = l.step(&inp).unwrap();
        assert!((out.ep_shoulder - c.clamp_shoulder).abs() < 1e-12);
        assert!((out.ep_elbow - c.clamp_elbow).abs() < 1e-12);
    }
}

#[test]
fn readout_falls_back_to_posture_when_all_activations_are_zero() {
    let c = LearnerConfig { actor_weight_start: -0.01, ..cfg(false) };
    let mut l = Learner::new(c.clone()).unwrap();
    let inp = input(&c, [3.0, 7.0], [10.0, 15.0], 0.0, true, 1.0);
    let out = l.step(&inp).unwrap();
    assert!(l.last_step().activations.iter().all(|&a| a == 0.0));
    assert_eq!(out.ep_desired_shoulder, inp.shoulder);
    assert_eq!(out.ep_desired_elbow, inp.elbow);
    // A = 1: EP_n = EP_d = the posture.
    assert!((out.ep_shoulder - inp.shoulder).abs() < 1e-12 && (out.ep_elbow - inp.elbow).abs() < 1e-12);
}

#[test]
fn noisy_ep_follows_eq3_and_is_clamped() {
    let c = cfg(false);
    let mut l = Learner::new(c.clone()).unwrap();
    // A = 0: EP_n = J + N (grid units), N = N^max * N^n, N^n = sigma * rand on the first step.
    let o = l.step(&input(&c, [10.0, 10.0], [10.0, 15.0], 0.0, true, 0.0)).unwrap();
    let d = l.last_step().clone();
    let first = [0.40584366631770097, 0.04087323987771385]; // seed 1, see rng tests
    assert!((d.noise[0] - 10.0 * 0.05 * first[0]).abs() < 1e-15);
    assert!((d.noise[1] - 10.0 * 0.05 * first[1]).abs() < 1e-15);
    assert!((d.ep_noisy_grid[0] - (10.0 + d.noise[0])).abs() < 1e-12);
    assert!((o.ep_shoulder - arm_rad(&c, d.ep_noisy_grid)[0]).abs() < 1e-15);
    // At the edge of the range with noise pushing outwards, EP_n is clamped.
    let mut l = Learner::new(c.clone()).unwrap();
    let mut clamped = 0;
    for k in 0..3000 {
        let o = l.step(&input(&c, [0.0, 20.0], [10.0, 15.0], 0.0, k == 0, 0.0)).unwrap();
        assert!(o.ep_shoulder >= c.shoulder_min && o.ep_shoulder <= c.shoulder_max);
        assert!(o.ep_elbow >= c.elbow_min && o.ep_elbow <= c.elbow_max);
        if o.ep_shoulder == c.shoulder_min || o.ep_elbow == c.elbow_max {
            clamped += 1;
        }
    }
    assert!(clamped > 100);
}

#[test]
fn bad_inputs_are_errors_and_leave_the_state_unchanged() {
    let c = cfg(false);
    let mut l = Learner::new(c.clone()).unwrap();
    let mut task = ToyTask::new(&c, 1, 0.5);
    run_toy(&mut l, &mut task, 50, true);
    let before = l.to_bytes();
    let good = task.input(true);
    for bad in [
        StepInput { shoulder: f64::NAN, ..good },
        StepInput { elbow: f64::INFINITY, ..good },
        StepInput { gaze_pan: f64::NAN, ..good },
        StepInput { gaze_tilt: f64::NEG_INFINITY, ..good },
        StepInput { reward: f64::NAN, ..good },
        StepInput { ability: 1.5, ..good },
        StepInput { ability: -0.1, ..good },
        StepInput { ability: f64::NAN, ..good },
    ] {
        let err = l.step(&bad).unwrap_err();
        assert!(matches!(err, LearnerError::InvalidInput { .. }), "{err}");
        assert!(err.to_string().contains("unchanged"));
    }
    assert_eq!(l.to_bytes(), before);
    l.step(&good).unwrap();
}

#[test]
fn config_validation_names_the_field() {
    let bad = LearnerConfig { gamma: 1.5, ..LearnerConfig::default() };
    match Learner::new(bad) {
        Err(LearnerError::InvalidConfig { field, .. }) => assert_eq!(field, "gamma"),
        other => panic!("{other:?}"),
    }
    let bad = LearnerConfig { elbow_max: -1.0, ..LearnerConfig::default() };
    let e = bad.validate().unwrap_err();
    assert!(e.to_string().contains("elbow_max"), "{e}");
    let bad = LearnerConfig { input_cutoff: f64::NAN, ..LearnerConfig::default() };
    assert!(bad.validate().unwrap_err().to_string().contains("input_cutoff"));
    LearnerConfig::default().validate().unwrap();
}

#[test]
fn initial_outputs_and_reset() {
    let c = cfg(false);
    let mut l = Learner::new(c.clone()).unwrap();
    let o = l.outputs();
    assert!((o.ep_shoulder - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
    assert!((o.ep_elbow - 80f64.to_radians()).abs() < 1e-15);
    assert_eq!((o.value, o.surprise), (0.0, 0.0));
    let fresh = l.to_bytes();
    let mut task = ToyTask::new(&c, 2, 0.5);
    run_toy(&mut l, &mut task, 200, true);
    assert_ne!(l.to_bytes(), fresh);
    l.reset();
    assert_eq!(l.to_bytes(), fresh);
    assert_eq!(l.outputs(), o);
}

#[test]
fn save_restore_continues_bit_identically() {
    for dense in [false, true] {
        let c = LearnerConfig { seed: 77, ..cfg(dense) };
        let mut a = Learner::new(c.clone()).unwrap();
        let mut task = ToyTask::new(&c, 4, 0.4);
        run_toy(&mut a, &mut task, if dense { 700 } else { 3000 }, true);
        let bytes = a.to_bytes();
        let mut b = Learner::from_bytes(&bytes).unwrap();
        assert_eq!(b.to_bytes(), bytes);
        assert_eq!(b.config(), a.config());
        assert_eq!(b.outputs(), a.outputs());
        let mut task_b = task.clone();
        for _ in 0..(if dense { 300 } else { 2500 }) {
            let oa = a.step(&task.input(true)).unwrap();
            let ob = b.step(&task_b.input(true)).unwrap();
            assert_eq!(oa, ob);
            task.advance(&oa);
            task_b.advance(&ob);
        }
        assert_eq!(a.to_bytes(), b.to_bytes());
    }
}

#[test]
fn corrupt_states_are_rejected() {
    let c = cfg(false);
    let mut l = Learner::new(c.clone()).unwrap();
    let mut task = ToyTask::new(&c, 6, 0.5);
    run_toy(&mut l, &mut task, 100, true);
    let good = l.to_bytes();
    assert!(matches!(Learner::from_bytes(&[]), Err(LearnerError::BadMagic)));
    assert!(matches!(Learner::from_bytes(b"garbage garbage garbage"), Err(LearnerError::BadMagic)));
    let mut v = good.clone();
    v[8] = 5; // format version 5
    assert!(matches!(Learner::from_bytes(&v), Err(LearnerError::UnsupportedVersion { found: 5, .. })));
    v[8] = 3; // format version 3 (before gaze_input)
    assert!(matches!(Learner::from_bytes(&v), Err(LearnerError::UnsupportedVersion { found: 3, .. })));
    v[8] = 2; // format version 2 (before noise_buffer and eval_noise_scale)
    assert!(matches!(Learner::from_bytes(&v), Err(LearnerError::UnsupportedVersion { found: 2, .. })));
    for cut in [13, 100, good.len() / 2, good.len() - 1] {
        assert!(matches!(Learner::from_bytes(&good[..cut]), Err(LearnerError::WrongLength { .. })), "cut {cut}");
    }
    let mut v = good.clone();
    v.push(0);
    assert!(matches!(Learner::from_bytes(&v), Err(LearnerError::WrongLength { .. })));
    for pos in [13, 200, 5000, good.len() / 2, good.len() - 9, good.len() - 1] {
        let mut v = good.clone();
        v[pos] ^= 0x40;
        assert!(Learner::from_bytes(&v).is_err(), "flip at {pos}");
    }
    // Implementation byte flipped: the length no longer fits.
    let mut v = good.clone();
    v[12] = 0;
    assert!(Learner::from_bytes(&v).is_err());
    // A consistent checksum over inconsistent content (gamma = 7): rejected as corrupt.
    let mut v = good.clone();
    let gamma_at = 13 + 8;
    v[gamma_at..gamma_at + 8].copy_from_slice(&7.0f64.to_le_bytes());
    let n = v.len();
    let sum = reach_learner::checksum(&v[..n - 8]);
    v[n - 8..].copy_from_slice(&sum.to_le_bytes());
    match Learner::from_bytes(&v) {
        Err(LearnerError::Corrupt(m)) => assert!(m.contains("gamma"), "{m}"),
        other => panic!("{other:?}"),
    }
    Learner::from_bytes(&good).unwrap();
}

#[test]
fn simd_and_baseline_kernels_agree_bit_for_bit() {
    let c = LearnerConfig { seed: 3, ..cfg(false) };
    let run = || {
        let mut l = Learner::new(c.clone()).unwrap();
        let mut task = ToyTask::new(&c, 8, 0.5);
        run_toy(&mut l, &mut task, 1500, true);
        l.to_bytes()
    };
    let wide = run();
    reach_learner::kernels::set_simd_enabled(false);
    let base = run();
    reach_learner::kernels::set_simd_enabled(true);
    assert_eq!(wide, base);
}

/// Fast (sparse) against dense in open loop: the dense learner runs the toy task in
/// closed loop; the fast learner gets the same inputs and, through `OpenLoop`, the dense
/// learner's activations and noisy EPs, so both apply eqs. 4-6 to the same numbers.
///
/// The bound. Rows idle for <= K_EXACT steps are replayed with the dense implementation's
/// exact f32 operations (bit-identical), so differences come only from rows caught up after
/// a longer idle period, where one multiply by the f32-rounded (gamma lambda)^k replaces k
/// multiplies by gamma lambda, and one summed coefficient replaces k separate updates. Such a
/// catch-up changes a trace by at most ~k/2 ulps of a value that has decayed below
/// (gamma lambda)^32 < 0.1, and a weight by at most ~k roundings of the weight, each
/// 2^-24 |w|, i.e. at most ~2^-24 (k + 1) max|w| per catch-up (k <= 764) — and these
/// rounding errors are independent and mostly cancel. Asserted: max |dw| <= 256 ulps of
/// max |w| (256 * 2^-24 * max|w|, about 2.6e-6 here; measured: about 2.8e-7, ~27 ulps),
/// and max |de| <= 1e-6 (traces are <= 1 in magnitude; measured ~1.7e-8). A bookkeeping
/// error (a missed, doubled or misplaced update) would be of order eta |s| |e| >= 1e-5.
#[test]
fn fast_matches_dense_in_open_loop() {
    let steps = 20_000;
    let dc = LearnerConfig { seed: 21, ..cfg(true) };
    let fc = LearnerConfig { dense_updates: false, ..dc.clone() };
    let mut dense = Learner::new(dc.clone()).unwrap();
    let mut fast = Learner::new(fc).unwrap();
    let mut task = ToyTask::new(&dc, 13, 0.1);
    let mut max_dw = 0.0f64;
    let mut max_w = 0.0f64;
    let mut max_de = 0.0f64;
    let mut rewards = 0;
    for k in 0..steps {
        task.ability = 0.1 + 0.8 * k as f64 / steps as f64;
        let inp = task.input(true);
        let od = dense.step(&inp).unwrap();
        let a = dense.last_step().activations.clone();
        let ep = dense.last_step().ep_noisy_grid;
        let of = fast.step_open_loop(&inp, &OpenLoop { activations: Some(&a), ep_noisy_grid: Some(ep) }).unwrap();
        // The critic is shared code on identical inputs: bit-identical.
        assert_eq!(od.value.to_bits(), of.value.to_bits(), "value at step {k}");
        assert_eq!(od.surprise.to_bits(), of.surprise.to_bits(), "surprise at step {k}");
        if inp.reward == 1.0 {
            rewards += 1;
        }
        if k % 2000 == 1999 || k == steps - 1 {
            let wd = dense.actor_weights();
            let wf = fast.actor_weights();
            for (x, y) in wd.iter().zip(&wf) {
                max_dw = max_dw.max((x - y).abs() as f64);
                max_w = max_w.max(x.abs() as f64);
            }
            let ed = dense.actor_traces();
            let ef = fast.actor_traces();
            for (x, y) in ed.iter().zip(&ef) {
                max_de = max_de.max((x - y).abs() as f64);
            }
        }
        task.advance(&od);
    }
    eprintln!(
        "fast vs dense over {steps} steps ({rewards} rewards): max |dw| = {max_dw:e} (max |w| = {max_w:e}), max |de| = {max_de:e}"
    );
    assert!(rewards >= 5, "the run must contain rewarded steps ({rewards})");
    assert!(max_w > 0.01, "weights must have moved");
    let ulp = (2.0f64).powi(-24) * max_w;
    assert!(max_dw <= 256.0 * ulp, "max |dw| = {max_dw:e} > 256 ulps of {max_w:e}");
    assert!(max_de <= 1e-6, "max |de| = {max_de:e}");
}

#[test]
fn fast_and_dense_agree_in_closed_loop_while_bit_identical() {
    // In closed loop the two implementations stay bit-identical until the first lazy
    // catch-up of a row idle for more than K_EXACT steps (rounding-level differences then
    // grow through eq. 6's discontinuous keep rule, see NOTES); over a short run nearly
    // every step is identical.
    let dc = LearnerConfig { seed: 2, ..cfg(true) };
    let fc = LearnerConfig { dense_updates: false, ..dc.clone() };
    let mut d = Learner::new(dc.clone()).unwrap();
    let mut f = Learner::new(fc).unwrap();
    let mut task = ToyTask::new(&dc, 12, 0.5);
    let mut same = 0;
    for _ in 0..300 {
        let inp = task.input(true);
        let od = d.step(&inp).unwrap();
        let of = f.step(&inp).unwrap();
        if od == of {
            same += 1;
        }
        task.advance(&od);
    }
    assert!(same >= 250, "{same} of 300 steps identical");
}

#[test]
fn one_trace_reads_as_the_whole_trace_matrix_in_both_implementations() {
    // After a learning step the actor's trace update is pending (applied lazily); the
    // single-element accessor and the whole matrix must both include it.
    for dense in [true, false] {
        let c = cfg(dense);
        let mut l = Learner::new(c.clone()).unwrap();
        let mut task = ToyTask::new(&c, 5, 0.5);
        run_toy(&mut l, &mut task, 30, true);
        let all = l.actor_traces();
        let mut nonzero = 0;
        for i in (0..882).step_by(5) {
            for j in (0..441).step_by(3) {
                let one = l.actor_trace(j, i);
                assert_eq!(one.to_bits(), f64::from(all[i * 441 + j]).to_bits(), "dense {dense}: e[{j}][{i}]");
                nonzero += (one != 0.0) as usize;
            }
        }
        assert!(nonzero > 100, "dense {dense}: only {nonzero} non-zero traces sampled");
    }
}

#[test]
fn fast_equals_dense_exactly_while_no_row_idles_longer_than_k_exact() {
    // Open loop (the fast learner gets the dense one's activations and noisy EPs). The arm
    // alternates every 10 steps between two postures whose codes do not overlap, so each
    // arm-map row idles for 10 steps at a time: every lazy catch-up is a replay of
    // <= K_EXACT = 32 steps, which repeats the dense operations exactly.
    const { assert!(10 < reach_learner::sparse::K_EXACT) };
    let dc = LearnerConfig { seed: 4, ..cfg(true) };
    let fc = LearnerConfig { dense_updates: false, ..dc.clone() };
    let mut dense = Learner::new(dc.clone()).unwrap();
    let mut fast = Learner::new(fc).unwrap();
    for k in 0..400 {
        let posture = if (k / 10) % 2 == 0 { [5.0, 5.0] } else { [15.0, 15.0] };
        let reward = if k % 25 == 24 { 1.0 } else { 0.0 };
        let inp = input(&dc, posture, [10.0, 10.0], reward, k % 25 == 0, 0.4);
        dense.step(&inp).unwrap();
        let a = dense.last_step().activations.clone();
        let ep = dense.last_step().ep_noisy_grid;
        fast.step_open_loop(&inp, &OpenLoop { activations: Some(&a), ep_noisy_grid: Some(ep) }).unwrap();
        if k % 50 == 49 {
            // Equal as numbers: a trace the dense update leaves at -0 (c_j * 0 with c_j < 0)
            // is +0 in a row the fast one never touched.
            assert!(dense.actor_weights() == fast.actor_weights(), "weights differ after step {k}");
            assert!(dense.actor_traces() == fast.actor_traces(), "traces differ after step {k}");
        }
    }
    // The run learned something (otherwise equality would be trivial).
    let moved = dense.actor_weights().iter().filter(|&&w| w != 0.001f32).count();
    assert!(moved > 1000, "only {moved} weights moved");
}

#[test]
fn a_restored_learner_applies_the_saved_steps_pending_update_when_the_posture_jumps() {
    // The trace update of the last step before saving is pending (applied lazily in the
    // next step, to the rows that step leaves as well as to those it keeps). After a
    // restore the next step jumps to a posture whose code does not overlap.
    for dense in [false, true] {
        let c = LearnerConfig { seed: 9, ..cfg(dense) };
        let mut a = Learner::new(c.clone()).unwrap();
        for k in 0..40 {
            a.step(&input(&c, [5.0 + 0.1 * k as f64, 5.0], [10.0, 10.0], if k == 30 { 1.0 } else { 0.0 }, false, 0.4))
                .unwrap();
        }
        let mut b = Learner::from_bytes(&a.to_bytes()).unwrap();
        for k in 0..5 {
            let inp = input(&c, [16.0, 16.0], [10.0, 10.0], if k == 2 { 1.0 } else { 0.0 }, false, 0.4);
            assert_eq!(a.step(&inp).unwrap(), b.step(&inp).unwrap(), "dense {dense}, step {k}");
        }
        assert!(a.actor_traces() == b.actor_traces(), "dense {dense}: traces");
        assert!(a.to_bytes() == b.to_bytes(), "dense {dense}: state");
    }
}
