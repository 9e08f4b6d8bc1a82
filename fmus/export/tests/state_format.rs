//! The serialized FMU-state format (`fmus/export/src/state.rs`), field by field: bytes are
//! encoded here from the documented table (independently of `Snapshot::to_bytes`), checked
//! to equal the layer's, and then altered one field at a time with a *valid* checksum, so
//! each refusal is reached by its own check and not by the checksum. Includes the bytes of
//! another FMU (another GUID, a valid checksum), which only the GUID check refuses.

mod common;
use common::*;
use fmi_export_layer::state::{checksum, Snapshot, FORMAT_VERSION};
use fmi_export_layer::{BaseType, FmiVersion, Instance, Logger, Model, ModelInfo, Values};
use std::sync::OnceLock;

/// The fields of a serialized state, as the table in state.rs lists them.
#[derive(Clone)]
struct Fields {
    version: u32,
    guid: Vec<u8>,
    fsm: u8,
    dirty: u8,
    time: f64,
    values: Vec<f64>,
    /// (model-present flag, declared length, model bytes)
    model: Option<(u8, u64, Vec<u8>)>,
    trailing: Vec<u8>,
}

impl Fields {
    fn encode(&self) -> Vec<u8> {
        let mut b = b"FMI2SNAP".to_vec();
        b.extend_from_slice(&self.version.to_le_bytes());
        b.extend_from_slice(&(self.guid.len() as u32).to_le_bytes());
        b.extend_from_slice(&self.guid);
        b.push(self.fsm);
        b.push(self.dirty);
        b.extend_from_slice(&self.time.to_le_bytes());
        b.extend_from_slice(&(self.values.len() as u32).to_le_bytes());
        for v in &self.values {
            b.extend_from_slice(&v.to_le_bytes());
        }
        match &self.model {
            None => b.push(0),
            Some((flag, len, bytes)) => {
                b.push(*flag);
                b.extend_from_slice(&len.to_le_bytes());
                b.extend_from_slice(bytes);
            }
        }
        b.extend_from_slice(&self.trailing);
        let sum = checksum(&b);
        b.extend_from_slice(&sum.to_le_bytes());
        b
    }
}

fn stepped() -> Instance<Lag> {
    let sink = fmi_export_layer::instance::LogSink::silent();
    let mut i: Instance<Lag> = Instance::new(FmiVersion::V2, sink);
    i.setup_experiment(0.0, None).unwrap();
    i.enter_initialization_mode(None).unwrap();
    i.exit_initialization_mode().unwrap();
    i.set("fmi2SetReal", BaseType::Real, &[U], &[1.0]).unwrap();
    i.do_step(0.0, 0.1).unwrap();
    i
}

/// The expected fields of `stepped()`: y after one exact step of the lag from 0 towards 1.
fn stepped_fields() -> Fields {
    let y = 1.0 + (0.0 - 1.0) * (-0.1f64 / 0.5).exp();
    let mut model = y.to_le_bytes().to_vec();
    model.extend_from_slice(&0.5f64.to_le_bytes());
    Fields {
        version: FORMAT_VERSION,
        guid: table().guid().into_bytes(),
        fsm: 2, // StepComplete
        dirty: 0,
        time: 0.1,
        // u, y, tau, flag (y > 0.5: false), n, panic_at
        values: vec![1.0, y, 0.5, 0.0, 3.0, 1e9],
        model: Some((1, 16, model)),
        trailing: vec![],
    }
}

fn refused(f: &Fields, needle: &str) {
    let e = Snapshot::<Lag>::from_bytes(&f.encode()).err().unwrap_or_else(|| panic!("accepted; wanted {needle:?}"));
    assert!(e.contains(needle), "{e:?} lacks {needle:?}");
}

#[test]
fn the_documented_table_is_what_the_layer_writes() {
    assert_eq!(FORMAT_VERSION, 2);
    let f = stepped_fields();
    assert_eq!(stepped().snapshot().to_bytes(), f.encode());
    let s = Snapshot::<Lag>::from_bytes(&f.encode()).unwrap();
    assert_eq!(s.to_bytes(), f.encode());
    // restored into a fresh instance: the same outputs and the same next step
    let mut a = stepped();
    let mut b: Instance<Lag> = Instance::new(FmiVersion::V2, fmi_export_layer::instance::LogSink::silent());
    b.restore(&s);
    a.do_step(0.1, 0.1).unwrap();
    b.do_step(0.1, 0.1).unwrap();
    assert_eq!(a.snapshot().to_bytes(), b.snapshot().to_bytes());
}

#[test]
fn a_state_without_model_part_round_trips() {
    // Instantiated: no model yet, dirty (start values not yet taken)
    let i: Instance<Lag> = Instance::new(FmiVersion::V2, fmi_export_layer::instance::LogSink::silent());
    let f = Fields {
        fsm: 0,
        dirty: 1,
        time: 0.0,
        values: vec![0.0, 0.0, 0.5, 0.0, 3.0, 1e9],
        model: None,
        ..stepped_fields()
    };
    assert_eq!(i.snapshot().to_bytes(), f.encode());
    let s = Snapshot::<Lag>::from_bytes(&f.encode()).expect("a state without model part");
    assert_eq!(s.to_bytes(), f.encode());
    // initialization mode has no model part either
    let g = Fields { fsm: 1, ..f };
    assert_eq!(Snapshot::<Lag>::from_bytes(&g.encode()).unwrap().to_bytes(), g.encode());
}

/// Lag under another model identifier: another GUID, the same variables and model bytes.
#[derive(Clone)]
struct OtherLag(Lag);

fn other_table() -> &'static ModelInfo {
    static I: OnceLock<ModelInfo> = OnceLock::new();
    I.get_or_init(|| ModelInfo { model_identifier: "OtherLag", ..table().clone() })
}

impl Model for OtherLag {
    fn info() -> &'static ModelInfo {
        other_table()
    }
    fn initialize(v: &mut Values, l: &Logger) -> Result<Self, String> {
        Lag::initialize(v, l).map(OtherLag)
    }
    fn do_step(&mut self, v: &mut Values, t: f64, h: f64, l: &Logger) -> Result<(), String> {
        self.0.do_step(v, t, h, l)
    }
    fn serialize(&self, out: &mut Vec<u8>) {
        self.0.serialize(out)
    }
    fn deserialize(v: &Values, b: &[u8]) -> Result<Self, String> {
        Lag::deserialize(v, b).map(OtherLag)
    }
}

#[test]
fn bytes_of_another_fmu_with_a_valid_checksum_are_refused() {
    assert_ne!(other_table().guid(), table().guid());
    let sink = fmi_export_layer::instance::LogSink::silent();
    let mut i: Instance<OtherLag> = Instance::new(FmiVersion::V2, sink);
    i.setup_experiment(0.0, None).unwrap();
    i.enter_initialization_mode(None).unwrap();
    i.exit_initialization_mode().unwrap();
    let theirs = i.snapshot().to_bytes();
    // well formed for its own FMU ...
    assert!(Snapshot::<OtherLag>::from_bytes(&theirs).is_ok());
    // ... and refused by this one, naming both
    let e = Snapshot::<Lag>::from_bytes(&theirs).err().expect("another FMU's bytes were accepted");
    assert!(e.contains("another FMU") && e.contains(&other_table().guid()) && e.contains(&table().guid()), "{e}");
    // the same with a GUID of the same length (one hex digit changed)
    let mut guid = table().guid().into_bytes();
    guid[1] = if guid[1] == b'0' { b'1' } else { b'0' };
    refused(&Fields { guid, ..stepped_fields() }, "another FMU");
    refused(&Fields { guid: vec![], ..stepped_fields() }, "another FMU");
}

#[test]
fn each_field_is_checked_with_its_own_message() {
    let good = stepped_fields();
    refused(&Fields { version: 1, ..good.clone() }, "format version 1");
    refused(&Fields { version: 3, ..good.clone() }, "format version 3");
    refused(&Fields { guid: vec![b'{', 0xff, b'}'], ..good.clone() }, "GUID is not UTF-8");
    refused(&Fields { fsm: 7, ..good.clone() }, "invalid state-machine state");
    refused(&Fields { values: good.values[..5].to_vec(), ..good.clone() }, "has 5 variables, the FMU has 6");
    let mut seven = good.values.clone();
    seven.push(0.0);
    refused(&Fields { values: seven, ..good.clone() }, "has 7 variables");
    let (_, _, mb) = good.model.clone().unwrap();
    refused(&Fields { model: Some((2, 16, mb.clone())), ..good.clone() }, "invalid model-present flag");
    refused(&Fields { model: Some((1, 17, mb.clone())), ..good.clone() }, "truncated (model part)");
    refused(&Fields { model: Some((1, 15, mb.clone())), ..good.clone() }, "model state: expected 16 bytes, got 15");
    refused(&Fields { model: Some((1, 8, mb[..8].to_vec())), ..good.clone() }, "model state: expected 16 bytes, got 8");
    refused(&Fields { trailing: vec![0; 3], ..good.clone() }, "3 unexpected trailing bytes");
    // initialized states need their model part
    for fsm in [2u8, 3, 4] {
        refused(&Fields { fsm, model: None, ..good.clone() }, "initialized but has no model part");
    }
    // (Error and Fatal may have lost their model)
    for fsm in [5u8, 6] {
        let f = Fields { fsm, model: None, ..good.clone() };
        assert!(Snapshot::<Lag>::from_bytes(&f.encode()).is_ok(), "fsm {fsm}");
    }
    // a changed body with the old checksum
    let mut b = good.encode();
    let t = b.len() - 9;
    b[t] ^= 1;
    let e = Snapshot::<Lag>::from_bytes(&b).err().unwrap();
    assert!(e.contains("checksum mismatch"), "{e}");
    // the dirty flag is read back as written
    let d = Fields { dirty: 1, ..good.clone() };
    assert_eq!(Snapshot::<Lag>::from_bytes(&d.encode()).unwrap().to_bytes(), d.encode());
}

#[test]
fn short_and_foreign_bytes_name_the_magic() {
    let bad_magic = |b: &[u8]| {
        let e = Snapshot::<Lag>::from_bytes(b).err().expect("accepted");
        assert!(e.contains("bad magic"), "{e}");
    };
    bad_magic(b"");
    bad_magic(b"FMI2SNAP");
    // 19 bytes: too short for magic, version and checksum
    let mut b = b"FMI2SNAP".to_vec();
    b.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    b.extend_from_slice(&[0; 7]);
    bad_magic(&b);
    // 20 bytes is long enough to be read: a truncated state, not a bad magic
    b.push(0);
    let e = Snapshot::<Lag>::from_bytes(&b).err().unwrap();
    assert!(e.contains("truncated"), "{e}");
    // a long blob with another magic
    let mut good = stepped_fields().encode();
    good[0] = b'X';
    bad_magic(&good);
}
