//! Property-based fuzzing of the SSP parsers (stable toolchain: proptest). Arbitrary text
//! and mutations of the shipped system files must give `Ok` or a clean `Err`, never a
//! panic. `PROPTEST_CASES` raises the number of cases (CI runs the default, bounded).

use proptest::prelude::*;
use ssp::{parse_ssv, SystemStructure};
use std::path::Path;

const SSD: &str = include_str!("../../../systems/paper/SystemStructure.ssd");
const SSV: &str = include_str!("../../../systems/paper/learner.ssv");

/// A mutation of `base`: delete, insert or replace a byte range, or truncate.
fn mutate(base: &'static str) -> impl Strategy<Value = String> {
    let n = base.len();
    (0..n, 0..64usize, prop::collection::vec(any::<u8>(), 0..16), 0..4u8).prop_map(move |(at, len, bytes, op)| {
        let mut b = base.as_bytes().to_vec();
        let end = (at + len).min(b.len());
        match op {
            0 => {
                b.drain(at..end);
            }
            1 => {
                b.splice(at..at, bytes);
            }
            2 => {
                b.splice(at..end, bytes);
            }
            _ => b.truncate(at),
        }
        String::from_utf8_lossy(&b).into_owned()
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 1500, ..ProptestConfig::default() })]

    #[test]
    fn ssd_mutations_never_panic(text in mutate(SSD)) {
        // the real folder, so that references to the .ssv resolve as they do in use
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../systems/paper");
        let _ = SystemStructure::parse(&dir.join("SystemStructure.ssd"), &text);
    }

    #[test]
    fn ssv_mutations_never_panic(text in mutate(SSV)) {
        let _ = parse_ssv(Path::new("fuzz.ssv"), &text);
    }

    #[test]
    fn arbitrary_xml_like_text_never_panics(text in "(<[a-zA-Z:]{0,12}( [a-z]{1,8}=\"[^\"]{0,10}\")*/?>|[^<]{0,10}|</[a-zA-Z:]{0,12}>){0,40}") {
        let _ = SystemStructure::parse(Path::new("fuzz.ssd"), &text);
        let _ = parse_ssv(Path::new("fuzz.ssv"), &text);
    }
}

#[test]
fn the_shipped_files_parse() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../systems/paper");
    SystemStructure::parse(&dir.join("SystemStructure.ssd"), SSD).unwrap();
    assert!(!parse_ssv(Path::new("learner.ssv"), SSV).unwrap().is_empty());
}
