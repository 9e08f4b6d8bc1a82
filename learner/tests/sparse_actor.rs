//! The fast actor's lazy bookkeeping, driven directly against the dense reference with
//! hand-chosen inputs: a trial start with a non-zero weight-update coefficient, evaluation
//! (frozen) steps on rows that idled, and the periodic sweep that zeroes long-idle rows.
//! Idle periods here stay within K_EXACT, where the fast actor repeats the dense
//! operations exactly, so results are compared for equality.

use reach_learner::dense::DenseActor;
use reach_learner::maps::{INPUTS, STRIDE, UNITS};
use reach_learner::sparse::{SparseActor, K_IDLE, SWEEP_EVERY};
use reach_learner::traces::coef32;

const DECAY: f32 = (0.99 * 0.94) as f32;

/// An input vector with `value` at the rows `active`.
fn inputs(active: &[u32], value: f32) -> Vec<f32> {
    let mut x = vec![0.0f32; INPUTS];
    for &i in active {
        x[i as usize] = value;
    }
    x
}

/// Eligibility coefficients c_j of a step: a fixed pattern of both signs, scaled.
fn coefficients(scale: f32) -> Vec<f32> {
    let mut c = vec![0.0f32; STRIDE];
    for (j, v) in c.iter_mut().take(UNITS).enumerate() {
        *v = scale * (((j * 37) % 23) as f32 / 11.0 - 1.0);
    }
    c
}

struct Pair {
    dense: DenseActor,
    fast: SparseActor,
    t: u64,
}

impl Pair {
    fn new() -> Self {
        Pair { dense: DenseActor::new(0.001), fast: SparseActor::new(0.001), t: 0 }
    }

    /// One learning step of both, with the given active rows, trial start and
    /// coefficient eta s_t; returns the input sums (equal, or the test fails).
    fn learn(&mut self, active: &[u32], trial_start: bool, coef: f64, c_scale: f32) -> Vec<f32> {
        self.t += 1;
        let x = inputs(active, 0.8);
        let (mut yd, mut yf) = (vec![0.0f32; STRIDE], vec![0.0f32; STRIDE]);
        self.dense.forward(&x, trial_start, coef32(coef), DECAY, &mut yd);
        self.fast.forward(self.t, &x, active, trial_start, coef, DECAY, &mut yf);
        assert!(yd == yf, "input sums differ at learning step {}", self.t);
        let c = coefficients(c_scale);
        self.dense.record(&x, &c);
        self.fast.record(self.t, &x, active, &c, DECAY);
        yd
    }

    /// One step with learning off (the clock stands still).
    fn frozen(&mut self, active: &[u32]) -> Vec<f32> {
        let x = inputs(active, 0.8);
        let (mut yd, mut yf) = (vec![0.0f32; STRIDE], vec![0.0f32; STRIDE]);
        self.dense.forward_frozen(&x, &mut yd);
        self.fast.forward_frozen(self.t, &x, active, DECAY, &mut yf);
        assert!(yd == yf, "input sums differ at a frozen step after learning step {}", self.t);
        yd
    }

    fn assert_same(&self, what: &str) {
        let (w, e) = self.fast.snapshot(self.t, DECAY);
        assert!(self.dense.w == w, "{what}: weights differ");
        assert!(self.dense.traces(DECAY) == e, "{what}: traces differ");
    }
}

const A: [u32; 2] = [3, 4];
const B: [u32; 2] = [100, 101];
const GAZE: [u32; 1] = [500];

fn with_gaze(rows: &[u32]) -> Vec<u32> {
    let mut v = rows.to_vec();
    v.extend_from_slice(&GAZE);
    v
}

#[test]
fn a_trial_start_applies_no_update_of_its_own_step_to_idle_rows() {
    // The learner's surprise is 0 at a trial start, but the actor's contract does not
    // depend on it: traces are zeroed first, so this step's coefficient changes nothing.
    let mut p = Pair::new();
    for k in 0..12 {
        p.learn(&with_gaze(&A), false, 0.02 * (k as f64 - 5.0), 0.5);
    }
    for _ in 0..6 {
        p.learn(&with_gaze(&B), false, 0.03, 0.5);
    }
    // A's rows have idled for 6 steps, are dirty and not pending.
    p.learn(&with_gaze(&B), true, 0.5, 0.5);
    p.assert_same("after the trial start");
    for _ in 0..4 {
        p.learn(&with_gaze(&A), false, -0.04, 0.5);
    }
    p.assert_same("after the next steps");
}

#[test]
fn frozen_steps_read_idle_rows_as_caught_up() {
    let mut p = Pair::new();
    for k in 0..10 {
        p.learn(&with_gaze(&A), false, 0.05 - 0.01 * k as f64, 0.7);
    }
    for k in 0..8 {
        p.learn(&with_gaze(&B), false, 0.01 * k as f64, 0.7);
    }
    // An evaluation at A: A's rows idled 8 steps; their weights must include those
    // steps' updates. Repeated frozen steps read the same.
    let y1 = p.frozen(&with_gaze(&A));
    let y2 = p.frozen(&with_gaze(&A));
    assert!(y1 == y2);
    assert!(y1.iter().any(|&v| v != y1[0]), "the sums vary over j");
    // B's rows are pending (active at the last learning step): frozen steps leave that.
    p.frozen(&with_gaze(&B));
    p.assert_same("after the frozen steps");
    for _ in 0..5 {
        p.learn(&with_gaze(&A), false, 0.02, 0.7);
    }
    p.assert_same("after learning again");
}

#[test]
fn the_sweep_zeroes_rows_idle_for_k_idle_steps_at_multiples_of_sweep_every() {
    let mut fast = SparseActor::new(0.001);
    let c = coefficients(0.5);
    let mut y = vec![0.0f32; STRIDE];
    // Row 3 is active at steps 5 and 6 only; row 500 at every step.
    let first_sweep = (6 + K_IDLE).div_ceil(SWEEP_EVERY) * SWEEP_EVERY;
    assert_eq!(first_sweep, 768);
    for t in 1..=first_sweep + 1 {
        let active: Vec<u32> = if t == 5 || t == 6 { vec![3, 500] } else { vec![500] };
        let x = inputs(&active, 0.8);
        fast.forward(t, &x, &active, false, 0.01, DECAY, &mut y);
        fast.record(t, &x, &active, &c, DECAY);
        if t == first_sweep - 1 {
            assert!(fast.dirty[3] && fast.last[3] == 6, "row 3 waits for the sweep (t = {t})");
        }
        if t == first_sweep {
            assert!(!fast.dirty[3], "row 3 idled {} >= {K_IDLE} steps: zeroed at t = {t}", t - 6);
            assert_eq!(fast.last[3], first_sweep);
            assert!(fast.e[3 * STRIDE..4 * STRIDE].iter().all(|&e| e == 0.0));
        }
    }
    assert!(fast.dirty[500] && fast.last[500] == first_sweep + 1, "an active row is never swept");
    // A row that was never active, read in an evaluation long after: nothing to catch up
    // (its bookkeeping step is 0, further back than the coefficient history).
    let t = 1100;
    for tt in first_sweep + 2..=t {
        let x = inputs(&[500], 0.8);
        fast.forward(tt, &x, &[500], false, 0.01, DECAY, &mut y);
        fast.record(tt, &x, &[500], &c, DECAY);
    }
    assert_eq!(fast.last[200], 0);
    let x = inputs(&[200, 500], 0.8);
    fast.forward_frozen(t, &x, &[200, 500], DECAY, &mut y);
    assert!(!fast.dirty[200]);
}
