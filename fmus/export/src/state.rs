//! FMU state snapshots (`fmi2GetFMUstate`, `fmi3GetFMUState`) and their versioned byte
//! format (`fmi2SerializeFMUstate`, `fmi3SerializeFMUState`): the same for both versions, so
//! bytes serialized through one restore an instance of the other.
//!
//! Byte format, little endian:
//!
//! | field | bytes |
//! | --- | --- |
//! | magic `b"FMI2SNAP"` | 8 |
//! | format version ([`FORMAT_VERSION`]) | u32 |
//! | GUID length + GUID (UTF-8) | u32 + n |
//! | FSM state | u8 |
//! | dirty flag | u8 |
//! | time | f64 |
//! | number of values + values (f64 each: [`crate::values::Value::to_f64`]) | u32 + 8 n |
//! | model present | u8 |
//! | model bytes length + bytes | u64 + n |
//! | checksum: [`checksum`] (word-wise FNV-1a 64) of everything before | u64 |
//!
//! Bytes from another FMU (other GUID), another format version, truncated or altered
//! bytes are rejected with a message saying which.

use crate::instance::{FsmState, Instance, Model, Values};

/// Magic number at the start of a live snapshot handle.
pub(crate) const SNAPSHOT_MAGIC: u64 = 0x5041_4e53_3249_4d46; // "FMI2SNAP"
/// Version of the serialized byte format (2: word-wise checksum; 1 had a byte-wise one).
pub const FORMAT_VERSION: u32 = 2;
const BYTES_MAGIC: &[u8; 8] = b"FMI2SNAP";

/// A complete copy of an instance's simulation state.
#[repr(C)]
#[derive(Clone)]
pub struct Snapshot<M: Model> {
    pub(crate) magic: u64,
    pub(crate) fsm: FsmState,
    pub(crate) time: f64,
    pub(crate) values: Values,
    pub(crate) model: Option<M>,
    pub(crate) dirty: bool,
    /// The encoding, made on first use: a master asks for the size
    /// (fmi2SerializedFMUstateSize), then for the bytes, and a snapshot never changes
    /// (fmi2GetFMUstate on an existing handle replaces the whole snapshot).
    pub(crate) encoded: std::cell::OnceCell<Vec<u8>>,
}

/// The snapshot checksum: FNV-1a 64 over little-endian 8-byte words, then the tail bytes,
/// then the length (the `state-checksum` crate, shared with the learner's state format).
pub use state_checksum::fnv1a_words as checksum;

impl<M: Model> Snapshot<M> {
    /// The encoded snapshot (computed once per snapshot).
    pub fn bytes(&self) -> &[u8] {
        self.encoded.get_or_init(|| self.to_bytes())
    }

    /// Encodes the snapshot.
    pub fn to_bytes(&self) -> Vec<u8> {
        let guid = M::info().guid();
        let mut out = Vec::with_capacity(256);
        out.extend_from_slice(BYTES_MAGIC);
        out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
        out.extend_from_slice(&(guid.len() as u32).to_le_bytes());
        out.extend_from_slice(guid.as_bytes());
        out.push(self.fsm as u8);
        out.push(self.dirty as u8);
        out.extend_from_slice(&self.time.to_le_bytes());
        let raw = self.values.to_f64s();
        out.extend_from_slice(&(raw.len() as u32).to_le_bytes());
        for x in raw {
            out.extend_from_slice(&x.to_le_bytes());
        }
        match &self.model {
            None => out.push(0),
            Some(m) => {
                out.push(1);
                let at = out.len();
                out.extend_from_slice(&0u64.to_le_bytes());
                m.serialize(&mut out);
                let n = (out.len() - at - 8) as u64;
                out[at..at + 8].copy_from_slice(&n.to_le_bytes());
            }
        }
        let sum = checksum(&out);
        out.extend_from_slice(&sum.to_le_bytes());
        out
    }

    /// Decodes bytes written by [`Snapshot::to_bytes`] of the same FMU and version.
    pub fn from_bytes(bytes: &[u8]) -> Result<Self, String> {
        if bytes.len() < BYTES_MAGIC.len() + 12 || &bytes[..8] != BYTES_MAGIC {
            return Err("not a serialized FMU state of this export layer (bad magic)".into());
        }
        let (body, sum) = bytes.split_at(bytes.len() - 8);
        let mut r = Reader { b: &body[8..] };
        let version = r.u32()?;
        if version != FORMAT_VERSION {
            return Err(format!("serialized state has format version {version}, this FMU reads {FORMAT_VERSION}"));
        }
        let glen = r.u32()? as usize;
        let guid = std::str::from_utf8(r.take(glen)?).map_err(|_| "GUID is not UTF-8".to_string())?;
        let ours = M::info().guid();
        if guid != ours {
            return Err(format!(
                "serialized state belongs to another FMU (GUID {guid}), this is {} {ours}",
                M::info().model_identifier
            ));
        }
        if checksum(body) != u64::from_le_bytes(sum.try_into().unwrap()) {
            return Err("serialized state is corrupt (checksum mismatch)".into());
        }
        let fsm = FsmState::from_u8(r.u8()?).ok_or("invalid state-machine state")?;
        let dirty = r.u8()? != 0;
        let time = r.f64()?;
        let n = r.u32()? as usize;
        if n != M::info().variables.len() {
            return Err(format!("serialized state has {n} variables, the FMU has {}", M::info().variables.len()));
        }
        let mut v = Vec::with_capacity(n);
        for _ in 0..n {
            v.push(r.f64()?);
        }
        let values = Values::from_f64s(M::info(), &v).ok_or("serialized state has the wrong number of values")?;
        let model = match r.u8()? {
            0 => None,
            1 => {
                let len = r.u64()?;
                if len > r.b.len() as u64 {
                    return Err("serialized state is truncated (model part)".into());
                }
                let mb = r.take(len as usize)?;
                Some(M::deserialize(&values, mb).map_err(|e| format!("model state: {e}"))?)
            }
            _ => return Err("invalid model-present flag".into()),
        };
        if !r.b.is_empty() {
            return Err(format!("{} unexpected trailing bytes in serialized state", r.b.len()));
        }
        if matches!(fsm, FsmState::StepComplete | FsmState::StepFailed | FsmState::Terminated) && model.is_none() {
            return Err("serialized state is initialized but has no model part".into());
        }
        Ok(Snapshot { magic: SNAPSHOT_MAGIC, fsm, time, values, model, dirty, encoded: Default::default() })
    }
}

/// A bounds-checked little-endian reader.
pub struct Reader<'a> {
    /// Remaining bytes.
    pub b: &'a [u8],
}

impl<'a> Reader<'a> {
    /// Takes `n` bytes.
    pub fn take(&mut self, n: usize) -> Result<&'a [u8], String> {
        if n > self.b.len() {
            return Err("serialized state is truncated".into());
        }
        let (a, rest) = self.b.split_at(n);
        self.b = rest;
        Ok(a)
    }
    /// Reads a byte.
    pub fn u8(&mut self) -> Result<u8, String> {
        Ok(self.take(1)?[0])
    }
    /// Reads a u32.
    pub fn u32(&mut self) -> Result<u32, String> {
        Ok(u32::from_le_bytes(self.take(4)?.try_into().unwrap()))
    }
    /// Reads a u64.
    pub fn u64(&mut self) -> Result<u64, String> {
        Ok(u64::from_le_bytes(self.take(8)?.try_into().unwrap()))
    }
    /// Reads an f64.
    pub fn f64(&mut self) -> Result<f64, String> {
        Ok(f64::from_le_bytes(self.take(8)?.try_into().unwrap()))
    }
}

impl<M: Model> Instance<M> {
    /// A snapshot of the whole instance (everything but logging settings).
    pub fn snapshot(&self) -> Snapshot<M> {
        Snapshot {
            magic: SNAPSHOT_MAGIC,
            fsm: self.fsm,
            time: self.time,
            values: self.values.clone(),
            model: self.model.clone(),
            dirty: self.dirty,
            encoded: Default::default(),
        }
    }

    /// Restores a snapshot.
    pub fn restore(&mut self, s: &Snapshot<M>) {
        self.fsm = s.fsm;
        self.time = s.time;
        self.values = s.values.clone();
        self.model = s.model.clone();
        self.dirty = s.dirty;
    }
}
