//! Property-based fuzzing of the FMU-state deserializer (`fmi2DeSerializeFMUstate`):
//! mutated, truncated and arbitrary bytes are refused cleanly or, if accepted, decode to
//! exactly what was encoded. Never a panic, never a huge allocation.

mod common;
use common::*;
use fmi_export_layer::state::Snapshot;
use fmi_export_layer::{Instance, Model};
use proptest::prelude::*;

fn valid_bytes() -> Vec<u8> {
    let sink = fmi_export_layer::instance::LogSink::silent();
    let mut i: Instance<Lag> = Instance::new(fmi_export_layer::FmiVersion::V2, sink);
    i.setup_experiment(0.0, None).unwrap();
    i.enter_initialization_mode(None).unwrap();
    i.exit_initialization_mode().unwrap();
    i.set("fmi2SetReal", fmi_export_layer::BaseType::Real, &[U], &[1.0]).unwrap();
    i.do_step(0.0, 0.1).unwrap();
    i.snapshot().to_bytes()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 3000, ..ProptestConfig::default() })]

    #[test]
    fn mutated_state_bytes_are_refused_or_exact(at in 0usize..200, flip in 1u8..=255, cut in 0usize..200) {
        let good = valid_bytes();
        let mut b = good.clone();
        let at = at % b.len();
        b[at] ^= flip;
        prop_assert!(Snapshot::<Lag>::from_bytes(&b).is_err(), "a flipped byte at {} was accepted", at);
        let cut = cut % good.len();
        prop_assert!(Snapshot::<Lag>::from_bytes(&good[..cut]).is_err());
    }

    #[test]
    fn arbitrary_bytes_never_panic(b in prop::collection::vec(any::<u8>(), 0..300)) {
        let _ = Snapshot::<Lag>::from_bytes(&b);
        let mut with_magic = b"FMI2SNAP".to_vec();
        with_magic.extend_from_slice(&b);
        let _ = Snapshot::<Lag>::from_bytes(&with_magic);
    }
}

#[test]
fn valid_bytes_round_trip() {
    let b = valid_bytes();
    let s = Snapshot::<Lag>::from_bytes(&b).unwrap();
    assert_eq!(s.to_bytes(), b);
    let _ = <Lag as Model>::info();
}
