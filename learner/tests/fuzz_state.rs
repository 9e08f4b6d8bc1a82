//! Property-based fuzzing of `Learner::from_bytes`: flipped, truncated and arbitrary bytes
//! are refused with an error, never a panic or a huge allocation.

use proptest::prelude::*;
use reach_learner::{Learner, LearnerConfig, StepInput};
use std::sync::OnceLock;

fn good() -> &'static [u8] {
    static B: OnceLock<Vec<u8>> = OnceLock::new();
    B.get_or_init(|| {
        let mut l = Learner::new(LearnerConfig::default()).unwrap();
        for k in 0..50 {
            let input = StepInput {
                shoulder: 1.0 + 0.01 * k as f64,
                elbow: 1.2,
                gaze_pan: 0.0,
                gaze_tilt: -0.8,
                reward: if k == 49 { 1.0 } else { 0.0 },
                trial_start: k == 0,
                ability: 0.5,
                learning: true,
            };
            l.step(&input).unwrap();
        }
        l.to_bytes()
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 400, ..ProptestConfig::default() })]

    #[test]
    fn flipped_or_truncated_bytes_are_refused(at in any::<prop::sample::Index>(), flip in 1u8..=255, cut in any::<prop::sample::Index>()) {
        let g = good();
        let mut b = g.to_vec();
        let i = at.index(b.len());
        b[i] ^= flip;
        prop_assert!(Learner::from_bytes(&b).is_err(), "flip at {} accepted", i);
        let c = cut.index(g.len());
        prop_assert!(Learner::from_bytes(&g[..c]).is_err());
    }

    #[test]
    fn arbitrary_bytes_never_panic(b in prop::collection::vec(any::<u8>(), 0..512)) {
        let _ = Learner::from_bytes(&b);
        let mut m = good()[..16.min(good().len())].to_vec();
        m.extend_from_slice(&b);
        let _ = Learner::from_bytes(&m);
    }
}

#[test]
fn good_bytes_restore() {
    let l = Learner::from_bytes(good()).unwrap();
    assert_eq!(l.to_bytes(), good());
}
