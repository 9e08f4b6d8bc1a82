//! Saving and restoring the complete learner state: [`Learner::to_bytes`] and
//! [`Learner::from_bytes`].
//!
//! Format (little-endian throughout):
//!
//! | bytes | content |
//! | --- | --- |
//! | 8 | magic `b"REACHLRN"` |
//! | 4 | format version (u32, currently 4; version 3 had no `gaze_input` and `actor_trace_sign` bytes, version 2 no `noise_buffer` / `eval_noise_scale` (reserved zeros in their places), version 1 a byte-wise checksum) |
//! | 1 | implementation: 0 dense, 1 sparse (must agree with `dense_updates`), 2 the dual traces of `actor_trace_sign` 1 |
//! | ... | configuration (fixed field order), step counter, previous value, last outputs, noise buffer, RNG state, critic weights and traces, actor weights and traces (882 x 441 f32 each, input-major), then the implementation's bookkeeping (dense: the pending trace update; sparse: per-row step and dirty flag, and the coefficient ring; dual: the e^ns traces, then the pending update with both coefficient vectors) |
//! | 8 | [`checksum`] (word-wise FNV-1a 64) of everything before it |
//!
//! Every size follows from the two constants 21 x 21 and the implementation byte, so no
//! length is read from the data: a corrupt state cannot cause a large allocation. Any
//! wrong magic, version, length, checksum or inconsistent content is an error; nothing
//! panics. A restored learner continues bit for bit like the one that was saved.

use crate::critic::Critic;
use crate::dense::DenseActor;
use crate::dual::DualActor;
use crate::learner::{Actor, Learner, StepOutput};
use crate::maps::{INPUTS, STRIDE, UNITS};
use crate::noise::NoiseGenerator;
use crate::rng::Xoshiro256;
use crate::sparse::{SparseActor, RING};
use crate::{LearnerConfig, LearnerError};

/// Magic header of a saved learner state.
pub const MAGIC: &[u8; 8] = b"REACHLRN";
/// Format version written by this build (and the only one it reads).
pub const FORMAT_VERSION: u32 = 4;

const CONFIG_BYTES: usize = 20 * 8 + 8 + 5;
const COMMON_BYTES: usize = 8 + 4 + 1 + CONFIG_BYTES
    + 8 + 8 + 6 * 8 + 2 * 8 + 4 * 8   // t, prev value, outputs, buffer, rng
    + 2 * UNITS * 8                  // critic
    + 2 * INPUTS * UNITS * 4; // actor w, e
const DENSE_EXTRA: usize = 1 + UNITS * 4 + INPUTS * 4;
const SPARSE_EXTRA: usize = INPUTS * 8 + INPUTS + RING * 8 + DENSE_EXTRA;
const DUAL_EXTRA: usize = INPUTS * UNITS * 4 + DENSE_EXTRA + UNITS * 4;

/// The state checksum: FNV-1a 64 over little-endian 8-byte words, then the tail bytes,
/// then the length (the `state-checksum` crate, shared with the export layer's snapshots).
pub use state_checksum::fnv1a_words as checksum;

struct W(Vec<u8>);
impl W {
    fn u8(&mut self, v: u8) {
        self.0.push(v);
    }
    fn b(&mut self, v: bool) {
        self.0.push(v as u8);
    }
    fn u32(&mut self, v: u32) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    fn u64(&mut self, v: u64) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    fn f64(&mut self, v: f64) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    fn f32(&mut self, v: f32) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    /// The first `width` values of every STRIDE-wide row (`to_bytes` allocated the whole
    /// state's length up front).
    fn padded(&mut self, m: &[f32], width: usize) {
        for r in m.chunks_exact(STRIDE) {
            self.0.extend(r[..width].iter().flat_map(|v| v.to_le_bytes()));
        }
    }
}

struct R<'a> {
    b: &'a [u8],
    pos: usize,
}
impl R<'_> {
    fn take<const N: usize>(&mut self) -> Result<[u8; N], LearnerError> {
        let end = self.pos.checked_add(N).filter(|&e| e <= self.b.len());
        let end = end.ok_or_else(|| LearnerError::Corrupt("unexpected end of data".into()))?;
        let mut out = [0u8; N];
        out.copy_from_slice(&self.b[self.pos..end]);
        self.pos = end;
        Ok(out)
    }
    fn u8(&mut self) -> Result<u8, LearnerError> {
        Ok(self.take::<1>()?[0])
    }
    fn b(&mut self, what: &str) -> Result<bool, LearnerError> {
        match self.u8()? {
            0 => Ok(false),
            1 => Ok(true),
            v => Err(LearnerError::Corrupt(format!("{what}: boolean byte {v}"))),
        }
    }
    fn u64(&mut self) -> Result<u64, LearnerError> {
        Ok(u64::from_le_bytes(self.take()?))
    }
    fn f64(&mut self) -> Result<f64, LearnerError> {
        Ok(f64::from_le_bytes(self.take()?))
    }
    fn f64_finite(&mut self, what: &str) -> Result<f64, LearnerError> {
        let v = self.f64()?;
        if v.is_finite() {
            Ok(v)
        } else {
            Err(LearnerError::Corrupt(format!("{what} is not finite")))
        }
    }
    fn f32(&mut self) -> Result<f32, LearnerError> {
        Ok(f32::from_le_bytes(self.take()?))
    }
    /// `rows` rows of `width` finite f32 into a STRIDE-padded matrix.
    fn padded(&mut self, rows: usize, width: usize, what: &str) -> Result<Vec<f32>, LearnerError> {
        let n = rows * width * 4;
        let end = self.pos.checked_add(n).filter(|&e| e <= self.b.len());
        let end = end.ok_or_else(|| LearnerError::Corrupt("unexpected end of data".into()))?;
        let mut m = vec![0.0f32; rows * STRIDE];
        let src = self.b[self.pos..end].chunks_exact(width * 4);
        let mut finite = true;
        for (r, b) in m.chunks_exact_mut(STRIDE).zip(src) {
            for (v, x) in r[..width].iter_mut().zip(b.chunks_exact(4)) {
                *v = f32::from_le_bytes([x[0], x[1], x[2], x[3]]);
                finite &= v.is_finite();
            }
        }
        if !finite {
            return Err(LearnerError::Corrupt(format!("{what} contains a non-finite value")));
        }
        self.pos = end;
        Ok(m)
    }
}

fn write_config(w: &mut W, c: &LearnerConfig) {
    for v in [
        c.eta,
        c.gamma,
        c.lambda,
        c.sigma,
        c.noise_max,
        c.actor_weight_start,
        c.critic_weight_start,
        c.shoulder_min,
        c.shoulder_max,
        c.elbow_min,
        c.elbow_max,
        c.pan_min,
        c.pan_max,
        c.tilt_min,
        c.tilt_max,
        c.clamp_shoulder,
        c.clamp_elbow,
        c.input_cutoff,
        c.eval_noise_scale,
        0.0, // reserved
    ] {
        w.f64(v);
    }
    w.u64(c.seed);
    w.b(c.clamp_desired);
    w.b(c.dense_updates);
    w.u8(c.noise_buffer as u8);
    w.b(c.gaze_input);
    w.u8(c.actor_trace_sign as u8);
}

fn read_config(r: &mut R) -> Result<LearnerConfig, LearnerError> {
    let mut f = [0.0f64; 20];
    for v in &mut f {
        *v = r.f64()?;
    }
    let seed = r.u64()?;
    let clamp_desired = r.b("clamp_desired")?;
    let dense_updates = r.b("dense_updates")?;
    let noise_buffer = r.u8()? as u32;
    let gaze_input = r.b("gaze_input")?;
    let actor_trace_sign = r.u8()? as u32;
    if f[19] != 0.0 {
        return Err(LearnerError::Corrupt("reserved configuration bytes are not zero".into()));
    }
    let cfg = LearnerConfig {
        eta: f[0],
        gamma: f[1],
        lambda: f[2],
        sigma: f[3],
        noise_max: f[4],
        actor_weight_start: f[5],
        critic_weight_start: f[6],
        seed,
        shoulder_min: f[7],
        shoulder_max: f[8],
        elbow_min: f[9],
        elbow_max: f[10],
        pan_min: f[11],
        pan_max: f[12],
        tilt_min: f[13],
        tilt_max: f[14],
        clamp_desired,
        clamp_shoulder: f[15],
        clamp_elbow: f[16],
        dense_updates,
        input_cutoff: f[17],
        noise_buffer,
        eval_noise_scale: f[18],
        gaze_input,
        actor_trace_sign,
    };
    cfg.validate().map_err(|e| LearnerError::Corrupt(format!("stored configuration: {e}")))?;
    Ok(cfg)
}

fn read_pending(r: &mut R) -> Result<(bool, Vec<f32>, Vec<f32>), LearnerError> {
    let pending = r.b("pending flag")?;
    let mut pc = vec![0.0f32; STRIDE];
    for v in &mut pc[..UNITS] {
        *v = r.f32()?;
    }
    let mut px = vec![0.0f32; INPUTS];
    for v in &mut px {
        *v = r.f32()?;
    }
    if pc.iter().chain(&px).any(|v| !v.is_finite()) {
        return Err(LearnerError::Corrupt("pending trace update is not finite".into()));
    }
    Ok((pending, pc, px))
}

impl Learner {
    /// Serialise the complete state (configuration, weights, traces, noise buffer, RNG
    /// state, previous value, step counter, bookkeeping of the fast path).
    pub fn to_bytes(&self) -> Vec<u8> {
        let extra = match &self.actor {
            Actor::Dense(_) => DENSE_EXTRA,
            Actor::Sparse(_) => SPARSE_EXTRA,
            Actor::Dual(_) => DUAL_EXTRA,
        };
        let mut w = W(Vec::with_capacity(COMMON_BYTES + extra + 8));
        w.0.extend_from_slice(MAGIC);
        w.u32(FORMAT_VERSION);
        w.u8(match self.actor {
            Actor::Dense(_) => 0,
            Actor::Sparse(_) => 1,
            Actor::Dual(_) => 2,
        });
        write_config(&mut w, &self.cfg);
        w.u64(self.t);
        w.f64(self.prev_value);
        let o = &self.out;
        for v in [o.ep_shoulder, o.ep_elbow, o.ep_desired_shoulder, o.ep_desired_elbow, o.value, o.surprise] {
            w.f64(v);
        }
        w.f64(self.noise.buffer[0]);
        w.f64(self.noise.buffer[1]);
        for s in self.noise.rng.s {
            w.u64(s);
        }
        for &v in self.critic.w.iter().chain(&self.critic.e) {
            w.f64(v);
        }
        match &self.actor {
            Actor::Dense(d) => {
                w.padded(&d.w, UNITS);
                w.padded(&d.e, UNITS);
                w.b(d.pending);
                for &v in &d.pc[..UNITS] {
                    w.f32(v);
                }
                for &v in &d.px {
                    w.f32(v);
                }
            }
            Actor::Dual(d) => {
                w.padded(&d.w, UNITS);
                w.padded(&d.eps, UNITS);
                w.padded(&d.ens, UNITS);
                w.b(d.pending);
                for &v in d.pc_ps[..UNITS].iter().chain(&d.pc_ns[..UNITS]) {
                    w.f32(v);
                }
                for &v in &d.px {
                    w.f32(v);
                }
            }
            Actor::Sparse(s) => {
                w.padded(&s.w, UNITS);
                w.padded(&s.e, UNITS);
                for &l in &s.last {
                    w.u64(l);
                }
                for &d in &s.dirty {
                    w.b(d);
                }
                for &c in &s.ring {
                    w.f64(c);
                }
                w.b(s.pending);
                for &v in &s.pc[..UNITS] {
                    w.f32(v);
                }
                for &v in &s.px {
                    w.f32(v);
                }
            }
        }
        let sum = checksum(&w.0);
        w.u64(sum);
        w.0
    }

    /// Restore a state written by [`Learner::to_bytes`]; rejects anything else with an error.
    pub fn from_bytes(bytes: &[u8]) -> Result<Self, LearnerError> {
        if bytes.len() < 12 || &bytes[..8] != MAGIC {
            return Err(LearnerError::BadMagic);
        }
        let version = u32::from_le_bytes(bytes[8..12].try_into().expect("4 bytes"));
        if version != FORMAT_VERSION {
            return Err(LearnerError::UnsupportedVersion { found: version, expected: FORMAT_VERSION });
        }
        let kind = match bytes.get(12) {
            Some(&k @ 0..=2) => k,
            Some(v) => return Err(LearnerError::Corrupt(format!("implementation byte {v}"))),
            // Shorter than any state: name the shortest (a dense learner's).
            None => {
                return Err(LearnerError::WrongLength { found: bytes.len(), expected: COMMON_BYTES + DENSE_EXTRA + 8 })
            }
        };
        let (sparse, dual) = (kind == 1, kind == 2);
        let expected = COMMON_BYTES + [DENSE_EXTRA, SPARSE_EXTRA, DUAL_EXTRA][kind as usize] + 8;
        if bytes.len() != expected {
            return Err(LearnerError::WrongLength { found: bytes.len(), expected });
        }
        let (body, tail) = bytes.split_at(expected - 8);
        if checksum(body) != u64::from_le_bytes(tail.try_into().expect("8 bytes")) {
            return Err(LearnerError::Checksum);
        }
        let mut r = R { b: body, pos: 13 };
        let cfg = read_config(&mut r)?;
        if dual != (cfg.actor_trace_sign == 1) || (!dual && cfg.dense_updates == sparse) {
            return Err(LearnerError::Corrupt(
                "implementation byte disagrees with dense_updates and actor_trace_sign".into(),
            ));
        }
        let mut l = Learner::new(cfg)?;
        l.t = r.u64()?;
        l.prev_value = r.f64_finite("previous value")?;
        let mut o = [0.0; 6];
        for v in &mut o {
            *v = r.f64_finite("outputs")?;
        }
        l.out = StepOutput {
            ep_shoulder: o[0],
            ep_elbow: o[1],
            ep_desired_shoulder: o[2],
            ep_desired_elbow: o[3],
            value: o[4],
            surprise: o[5],
        };
        let buffer = [r.f64_finite("noise buffer")?, r.f64_finite("noise buffer")?];
        let mut s = [0u64; 4];
        for v in &mut s {
            *v = r.u64()?;
        }
        if s == [0; 4] {
            return Err(LearnerError::Corrupt("all-zero RNG state".into()));
        }
        l.noise = NoiseGenerator { buffer, rng: Xoshiro256::from_state(s) };
        let mut critic = Critic::new(0.0);
        for v in critic.w.iter_mut().chain(critic.e.iter_mut()) {
            *v = r.f64_finite("critic")?;
        }
        l.critic = critic;
        let w = r.padded(INPUTS, UNITS, "actor weights")?;
        let e = r.padded(INPUTS, UNITS, "actor traces")?;
        if dual {
            let ens = r.padded(INPUTS, UNITS, "actor traces")?;
            let pending = r.b("pending flag")?;
            let mut pc_ps = vec![0.0f32; STRIDE];
            let mut pc_ns = vec![0.0f32; STRIDE];
            for v in pc_ps[..UNITS].iter_mut().chain(pc_ns[..UNITS].iter_mut()) {
                *v = r.f32()?;
            }
            let mut px = vec![0.0f32; INPUTS];
            for v in &mut px {
                *v = r.f32()?;
            }
            if pc_ps.iter().chain(&pc_ns).chain(&px).any(|v| !v.is_finite()) {
                return Err(LearnerError::Corrupt("pending trace update is not finite".into()));
            }
            l.actor = Actor::Dual(DualActor { w, eps: e, ens, pending, pc_ps, pc_ns, px });
        } else if sparse {
            let mut last = vec![0u64; INPUTS];
            for v in &mut last {
                *v = r.u64()?;
            }
            let mut dirty = vec![false; INPUTS];
            for d in &mut dirty {
                *d = r.b("dirty flag")?;
            }
            for i in 0..INPUTS {
                if last[i] > l.t || (dirty[i] && l.t - last[i] >= RING as u64) {
                    return Err(LearnerError::Corrupt(format!("row {i} is at step {} of {}", last[i], l.t)));
                }
            }
            let mut ring = vec![0.0f64; RING];
            for c in &mut ring {
                *c = r.f64_finite("coefficient history")?;
            }
            let (pending, pc, px) = read_pending(&mut r)?;
            if pending && (0..INPUTS).any(|i| px[i] != 0.0 && last[i] != l.t) {
                return Err(LearnerError::Corrupt("pending row is not at the last step".into()));
            }
            let mut sp = SparseActor { w, e, last, dirty, ring, pending, pc, px, plist: Vec::new() };
            sp.rebuild_pending_list();
            l.actor = Actor::Sparse(sp);
        } else {
            let (pending, pc, px) = read_pending(&mut r)?;
            l.actor = Actor::Dense(DenseActor { w, e, pending, pc, px });
        }
        if r.pos != body.len() {
            return Err(LearnerError::Corrupt("trailing bytes".into()));
        }
        Ok(l)
    }
}
