//! The checks `Learner::from_bytes` makes behind the checksum: bytes with a valid checksum
//! but impossible content (a non-finite weight or trace, a row of the fast actor ahead of
//! the clock or further behind than the coefficient history) are refused, and a state
//! shorter than its header is reported with the shortest valid length. The byte offsets
//! follow the format table in `learner/src/state.rs`.

use reach_learner::maps::{INPUTS, UNITS};
use reach_learner::sparse::RING;
use reach_learner::toy::ToyTask;
use reach_learner::{checksum, Learner, LearnerConfig, LearnerError, FORMAT_VERSION, MAGIC};

fn trained(dense: bool, steps: usize) -> Learner {
    let c = LearnerConfig { dense_updates: dense, seed: 5, ..LearnerConfig::default() };
    let mut l = Learner::new(c.clone()).unwrap();
    let mut task = ToyTask::new(&c, 2, 0.5);
    for _ in 0..steps {
        let out = l.step(&task.input(true)).unwrap();
        task.advance(&out);
    }
    l
}

/// Rewrites the trailing checksum after an edit.
fn reseal(b: &mut [u8]) {
    let n = b.len() - 8;
    let c = checksum(&b[..n]);
    b[n..].copy_from_slice(&c.to_le_bytes());
}

/// Bytes of the dense tail (pending flag, pc: 441 f32, px: 882 f32) and of the sparse
/// bookkeeping before it (last: 882 u64, dirty: 882 bytes, ring: RING f64).
const DENSE_TAIL: usize = 1 + UNITS * 4 + INPUTS * 4;
const SPARSE_BOOKS: usize = INPUTS * 8 + INPUTS + RING * 8;
/// Actor weights then traces: 882 x 441 f32 each, ending where the tails begin.
const ACTOR: usize = 2 * INPUTS * UNITS * 4;

fn corrupt_message(b: &[u8]) -> String {
    match Learner::from_bytes(b) {
        Err(LearnerError::Corrupt(m)) => m,
        other => panic!("expected a Corrupt error, got {:?}", other.map(|_| ())),
    }
}

#[test]
fn a_state_shorter_than_its_header_names_the_shortest_valid_length() {
    let dense_len = trained(true, 3).to_bytes().len();
    let mut b = MAGIC.to_vec();
    b.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    match Learner::from_bytes(&b) {
        Err(LearnerError::WrongLength { found, expected }) => assert_eq!((found, expected), (12, dense_len)),
        other => panic!("{:?}", other.map(|_| ())),
    }
    // Eleven bytes cannot even hold the version.
    assert!(matches!(Learner::from_bytes(&b[..11]), Err(LearnerError::BadMagic)));
}

#[test]
fn a_non_finite_weight_or_trace_is_refused_even_with_a_valid_checksum() {
    for dense in [true, false] {
        let good = trained(dense, 50).to_bytes();
        let tail = if dense { DENSE_TAIL } else { SPARSE_BOOKS + DENSE_TAIL };
        let actor = good.len() - 8 - tail - ACTOR;
        for (at, what, bad) in [
            (actor + 4 * 1234, "actor weights", f32::NAN),
            (actor + ACTOR / 2 + 4 * 777, "actor traces", f32::INFINITY),
        ] {
            let mut b = good.clone();
            b[at..at + 4].copy_from_slice(&bad.to_le_bytes());
            reseal(&mut b);
            let m = corrupt_message(&b);
            assert!(m.contains(what) && m.contains("non-finite"), "dense {dense}: {m}");
        }
        // The same edit with a finite value is accepted: the position was right.
        let mut b = good.clone();
        b[actor + 4 * 1234..actor + 4 * 1235].copy_from_slice(&0.5f32.to_le_bytes());
        reseal(&mut b);
        let l = Learner::from_bytes(&b).unwrap();
        assert_eq!(l.actor_weights()[1234], 0.5, "dense {dense}");
    }
}

#[test]
fn rows_of_the_fast_actor_must_be_within_the_coefficient_history() {
    let steps = RING + 200;
    let l = trained(false, steps);
    let t = l.steps();
    assert_eq!(t, steps as u64);
    let good = l.to_bytes();
    let last_at = good.len() - 8 - DENSE_TAIL - SPARSE_BOOKS;
    let dirty_at = last_at + INPUTS * 8;
    let last = |b: &[u8], i: usize| u64::from_le_bytes(b[last_at + 8 * i..last_at + 8 * i + 8].try_into().unwrap());
    // Row 881 (the last gaze unit, never active) is clean, at a step <= t (trial starts
    // bring every row to their step).
    assert!(good[dirty_at + 881] == 0 && last(&good, 881) <= t);

    let edit = |i: usize, step: u64, dirty: u8| {
        let mut b = good.clone();
        b[last_at + 8 * i..last_at + 8 * i + 8].copy_from_slice(&step.to_le_bytes());
        b[dirty_at + i] = dirty;
        reseal(&mut b);
        b
    };
    // Ahead of the clock, clean or dirty: refused.
    for dirty in [0, 1] {
        let m = corrupt_message(&edit(881, t + 1, dirty));
        assert!(m.contains("row 881 is at step"), "{m}");
    }
    // Dirty and exactly RING steps behind: its catch-up would need coefficients the
    // history no longer holds.
    let m = corrupt_message(&edit(881, t - RING as u64, 1));
    assert!(m.contains("row 881"), "{m}");
    // One step less behind, or clean (nothing to catch up): accepted.
    Learner::from_bytes(&edit(881, t - RING as u64 + 1, 1)).unwrap();
    Learner::from_bytes(&edit(881, 5, 0)).unwrap();
}
