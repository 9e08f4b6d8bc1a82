//! The population code against hand-derived numbers: angles to grid units on ranges that do
//! not start at 0, the Gaussian profile and its cut-off, the 2-D code against a brute-force
//! evaluation, where each map's peak lands for a given posture and gaze, the critic's
//! restriction to the arm map, the step counter and the open-loop input checks.

use reach_learner::critic::Critic;
use reach_learner::maps::{encode, profile, Axis, SIDE, UNITS};
use reach_learner::toy::ToyTask;
use reach_learner::{Learner, LearnerConfig, LearnerError, OpenLoop, StepInput};

#[test]
fn an_axis_maps_its_ends_to_0_and_20() {
    let a = Axis { min: -1.0, max: 3.0 };
    for (angle, g) in [(-1.0, 0.0), (3.0, 20.0), (1.0, 10.0), (0.0, 5.0), (-2.0, -5.0)] {
        assert_eq!(a.to_grid(angle), g, "to_grid({angle})");
        assert_eq!(a.from_grid(g), angle, "from_grid({g})");
    }
}

#[test]
fn the_profile_is_a_unit_gaussian_cut_below_the_floor() {
    let p = profile(10.0, 1e-3);
    assert_eq!(p[10], 1.0);
    // exp(-d^2/2) for d = 1, 2, 3 stays above 1e-3; d = 4 gives exp(-8) = 3.4e-4 < 1e-3.
    for d in 1..=3 {
        let want = (-0.5 * (d * d) as f64).exp();
        assert_eq!(p[10 + d], want, "d = {d}");
        assert_eq!(p[10 - d], want, "d = -{d}");
    }
    for k in (0..=6).chain(14..SIDE) {
        assert_eq!(p[k], 0.0, "unit {k}");
    }
    // Off-grid centre, no floor: every unit is positive.
    let p = profile(3.5, 0.0);
    assert_eq!(p[3], (-0.125f64).exp());
    assert_eq!(p[4], p[3]);
    assert!(p.iter().all(|&v| v > 0.0), "{p:?}");
    assert_eq!(p[20], (-0.5 * 16.5f64 * 16.5).exp());
}

/// The 2-D code evaluated unit by unit: exp(-d1^2/2) exp(-d2^2/2), kept where it is at
/// least `floor`.
fn brute_force(g1: f64, g2: f64, floor: f64) -> Vec<f32> {
    let mut out = vec![0.0f32; UNITS];
    for k1 in 0..SIDE {
        for k2 in 0..SIDE {
            let (d1, d2) = (g1 - k1 as f64, g2 - k2 as f64);
            let v = (-0.5 * (d1 * d1)).exp() * (-0.5 * (d2 * d2)).exp();
            if v >= floor {
                out[k1 * SIDE + k2] = v as f32;
            }
        }
    }
    out
}

#[test]
fn the_map_code_is_the_product_of_two_profiles_cut_below_the_floor() {
    for (g1, g2, floor) in [(3.3, 17.8, 1e-3), (10.0, 10.0, 1e-3), (0.2, 20.0, 1e-9), (7.5, 2.25, 0.0)] {
        let mut out = vec![f32::NAN; UNITS];
        let mut active = vec![7];
        encode(g1, g2, floor, &mut out, 1000, &mut active);
        let want = brute_force(g1, g2, floor);
        assert_eq!(out, want, "({g1}, {g2}), floor {floor}");
        // The indices of the non-zero units, plus the offset, appended in increasing order.
        let nz: Vec<u32> = (0..UNITS).filter(|&k| want[k] != 0.0).map(|k| 1000 + k as u32).collect();
        assert_eq!(active[0], 7);
        assert_eq!(&active[1..], &nz[..], "({g1}, {g2}), floor {floor}");
        if floor > 0.0 {
            assert!(out.iter().all(|&v| v == 0.0 || f64::from(v) >= floor * (1.0 - 1e-7)));
            assert!(nz.len() < UNITS, "the floor cuts some units");
        }
    }
}

fn input(shoulder: f64, elbow: f64, pan: f64, tilt: f64, learning: bool) -> StepInput {
    StepInput {
        shoulder,
        elbow,
        gaze_pan: pan,
        gaze_tilt: tilt,
        reward: 0.0,
        trial_start: false,
        ability: 0.5,
        learning,
    }
}

fn peak(x: &[f32]) -> (usize, usize) {
    let k = (0..x.len()).max_by(|&a, &b| x[a].total_cmp(&x[b])).unwrap();
    (k / SIDE, k % SIDE)
}

#[test]
fn each_map_peaks_at_the_posture_and_the_gaze() {
    let deg = std::f64::consts::PI / 180.0;
    let mut l = Learner::new(LearnerConfig::default()).unwrap();
    // Arm ranges 0..180 and 0..160 deg; gaze -60..60 pan, -90..0 tilt: 20 grid intervals each.
    l.step(&input(90.0 * deg, 40.0 * deg, 30.0 * deg, -67.5 * deg, true)).unwrap();
    let x = l.inputs();
    assert_eq!(peak(&x[..UNITS]), (10, 5));
    assert_eq!(peak(&x[UNITS..]), (15, 5));
    assert_eq!(x[10 * SIDE + 5], 1.0);
    assert_eq!(x[UNITS + 15 * SIDE + 5], 1.0);
    l.step(&input(0.0, 160.0 * deg, -60.0 * deg, 0.0, true)).unwrap();
    let x = l.inputs();
    assert_eq!(peak(&x[..UNITS]), (0, 20));
    assert_eq!(peak(&x[UNITS..]), (0, 20));
}

#[test]
fn the_critic_reads_only_the_arm_map() {
    let c = Critic::new(0.5);
    let mut x = vec![0.0f32; 2 * UNITS];
    x[5] = 0.25;
    x[UNITS] = 9.0;
    x[UNITS + 100] = 9.0;
    // Indices from the gaze map (>= 441) are ignored, however many follow.
    assert_eq!(c.value(&x, &[5, UNITS as u32, UNITS as u32 + 100]), 0.5 * 0.25);
    assert_eq!(c.value(&x, &[UNITS as u32]), 0.0);
}

#[test]
fn the_step_counter_counts_learning_steps_only() {
    let mut l = Learner::new(LearnerConfig::default()).unwrap();
    let mut task = ToyTask::new(&LearnerConfig::default(), 3, 0.5);
    assert_eq!(l.steps(), 0);
    for k in 0..12 {
        let learning = k % 3 != 2;
        let out = l.step(&task.input(learning)).unwrap();
        task.advance(&out);
    }
    assert_eq!(l.steps(), 8);
    l.reset();
    assert_eq!(l.steps(), 0);
}

#[test]
fn open_loop_activations_must_be_441_finite_non_negative_values() {
    let mut l = Learner::new(LearnerConfig::default()).unwrap();
    let inp = input(1.0, 1.0, 0.0, -0.5, true);
    let short = vec![0.0; UNITS - 1];
    let long = vec![0.0; UNITS + 1];
    let with = |k: usize, v: f64| {
        let mut a = vec![0.1; UNITS];
        a[k] = v;
        a
    };
    for a in [short, long, with(3, f64::NAN), with(440, f64::INFINITY), with(0, -1e-300), with(7, f64::NEG_INFINITY)] {
        let before = l.to_bytes();
        match l.step_open_loop(&inp, &OpenLoop { activations: Some(&a), ep_noisy_grid: None }) {
            Err(LearnerError::InvalidInput { field: "activations", .. }) => {}
            other => panic!("{} values, {:?}: {other:?}", a.len(), a.iter().find(|v| !(v.is_finite() && **v >= 0.0))),
        }
        assert!(l.to_bytes() == before, "a refused step changes nothing");
    }
    let ok = with(220, 0.0);
    l.step_open_loop(&inp, &OpenLoop { activations: Some(&ok), ep_noisy_grid: None }).unwrap();
    assert_eq!(l.steps(), 1);
}
