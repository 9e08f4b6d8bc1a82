//! The fast implementation of the actor's per-step update: only the rows of active
//! inputs are touched; every other row is brought up to date lazily.
//!
//! Layout as in [`crate::dense`]: row i holds the 441 (+7 padding) weights w_ji and traces
//! e_ji of input i. Per row we keep `last[i]`, the step up to which the row is current
//! (weights include the updates of steps <= last, traces are e^(last)), and `dirty[i]`
//! (the row's traces may be non-zero). `ring` holds the last [`RING`] weight-update
//! coefficients C_tau = eta s_tau (0 when learning was off).
//!
//! # Why an idle row can be caught up with two scalars
//!
//! Let x_{tau,i} = 0 for tau in (t0, t] (input i inactive; with `input_cutoff` such inputs
//! are *exactly* 0 in the model, in both implementations). Eq. 6 at such a step: the new
//! eligibility is c_j x_i = c_j * 0 = +-0 for every j and for both signs of s_tau (c_j is
//! finite), and the keep rule "e_d if |e_d| >= |new|" holds because |e_d| >= 0 = |new|:
//! so e^(tau) = flush(D e^(tau-1)) with D = gamma lambda, independently of s_tau, a_tau and
//! aEP_tau. (For the critic's eq. 5 the same holds: traces are >= 0 since x >= 0, so
//! max(e_d, 0) = e_d.) Hence all entries of the row decay by the same factor:
//! e^(tau) = D^(tau-t0) e^(t0), and the weight updates of eq. 6 over those steps are
//! sum_{tau=t0+1..t} eta s_tau e^(tau-1) = [sum_{m=0..k-1} C_{t0+1+m} D^m] e^(t0), k = t - t0:
//! one scalar times the stored row. Flushing commutes with this up to rounding: magnitudes
//! only shrink, so "flushed on the way" and "flushed at the end" agree.
//!
//! # Exactness against the dense reference
//!
//! For k <= [`K_EXACT`] idle steps the row is *replayed* step by step (w += C_tau e;
//! e = flush(D e)), which is the dense implementation's exact sequence of f32 operations:
//! bit-identical results. The replay is one pass over the row ([`kernels::replay`]: each
//! chunk of 16 elements goes through all k steps while it is in registers). For longer idle periods the two-scalar form above is used
//! (one multiply by the f32-rounded D^k instead of k multiplies by D, and one summed
//! coefficient): the results then differ from dense by f32 rounding only.
//!
//! # One pass per active row
//!
//! As in the dense implementation, the trace update of step t (eq. 6, which needs all of
//! step t's activations) is deferred into step t+1: `record` stores c_j and x, and the next
//! `forward` applies it row by row in the same pass that updates the weights and sums the
//! inputs, so every active row is loaded and stored once per step. Rows active at t but
//! not at t+1 get the deferred update alone. Accessors and serialisation include it.
//!
//! # Idle rows are flushed, so the history stays short
//!
//! |e| <= 1 always (|c_j| <= 1 and x <= 1), and D^700 < 1.3e-22 < TRACE_FLUSH, so a row
//! idle for [`K_IDLE`] = 700 steps is exactly 0 in the dense reference too. Every
//! [`SWEEP_EVERY`] steps such rows are caught up and zeroed (`dirty = false`); therefore no
//! dirty row is ever more than K_IDLE + SWEEP_EVERY < RING steps behind, and `ring` covers
//! every catch-up. Zeroed rows need no catch-up at all. In f32, this is also what keeps the
//! idle traces away from subnormals.

use crate::kernels;
use crate::maps::{INPUTS, STRIDE, UNITS};
use crate::traces::coef32;

/// Length of the coefficient history (a power of two).
pub const RING: usize = 1024;
/// Rows idle for at least this many steps are zeroed by the sweep.
pub const K_IDLE: u64 = 700;
/// The sweep runs on steps that are multiples of this.
pub const SWEEP_EVERY: u64 = 64;
/// Rows idle for at most this many steps are replayed exactly (bit-identical to dense).
pub const K_EXACT: u64 = 32;

/// Sparse actor state.
#[derive(Clone, Debug, PartialEq)]
pub struct SparseActor {
    /// Weights w_ji at `i * STRIDE + j`, current up to step `last[i]`.
    pub w: Vec<f32>,
    /// Traces `e_ji^(last[i])` at `i * STRIDE + j`.
    pub e: Vec<f32>,
    /// Per row: the step the row is current at.
    pub last: Vec<u64>,
    /// Per row: whether its traces may be non-zero.
    pub dirty: Vec<bool>,
    /// C_tau = eta s_tau (or 0) at index tau % RING.
    pub ring: Vec<f64>,
    /// Whether the last step's trace update is still to be applied (to the rows with px != 0).
    pub pending: bool,
    /// Pending new-eligibility coefficients c_j (STRIDE values, padding 0).
    pub pc: Vec<f32>,
    /// Pending inputs x_i (882 values; the rows with a non-zero input are the pending rows).
    pub px: Vec<f32>,
    /// The pending rows (increasing): the indices with px != 0, kept as a list.
    pub plist: Vec<u32>,
}

/// Bring one row from step `from` to step `to` (> `from`) assuming its input was 0 at
/// steps from+1..=to: weights get the updates of those steps, traces become e^(to).
fn advance(w: &mut [f32], e: &mut [f32], from: u64, to: u64, ring: &[f64], decay: f32) {
    debug_assert!(to >= from && to - from < RING as u64);
    let k = to - from;
    if k == 0 {
        return;
    }
    if k <= K_EXACT {
        let mut coefs = [0f32; K_EXACT as usize];
        for (m, tau) in (from + 1..=to).enumerate() {
            coefs[m] = coef32(ring[(tau % RING as u64) as usize]);
        }
        kernels::replay(w, e, &coefs[..k as usize], decay);
    } else {
        let d = decay as f64;
        let mut dm = 1.0f64;
        let mut sum = 0.0f64;
        for tau in from + 1..=to {
            sum += ring[(tau % RING as u64) as usize] * dm;
            dm *= d;
        }
        let c = coef32(sum);
        if c != 0.0 {
            kernels::update(w, e, c);
        }
        kernels::decay(e, dm as f32);
    }
}

impl SparseActor {
    /// All weights `w0`, traces 0.
    pub fn new(w0: f32) -> Self {
        let mut w = vec![0.0f32; INPUTS * STRIDE];
        for r in w.chunks_exact_mut(STRIDE) {
            r[..UNITS].fill(w0);
        }
        SparseActor {
            w,
            e: vec![0.0; INPUTS * STRIDE],
            last: vec![0; INPUTS],
            dirty: vec![false; INPUTS],
            ring: vec![0.0; RING],
            pending: false,
            pc: vec![0.0; STRIDE],
            px: vec![0.0; INPUTS],
            plist: Vec::with_capacity(INPUTS),
        }
    }

    /// Rebuild `plist` from `px` (after restoring a state).
    pub fn rebuild_pending_list(&mut self) {
        self.plist = (0..INPUTS as u32).filter(|&i| self.px[i as usize] != 0.0).collect();
    }

    fn is_pending(&self, i: usize) -> bool {
        self.pending && self.px[i] != 0.0
    }

    /// Apply the pending trace update alone to the pending rows `plist[*k..]` below `to`.
    fn pending_only(&mut self, plist: &[u32], k: &mut usize, to: usize, pc: &[f32], decay: f32) {
        while *k < plist.len() && (plist[*k] as usize) < to {
            let i = plist[*k] as usize;
            *k += 1;
            let pxi = self.px[i];
            let (_, e) = self.rows(i);
            kernels::trace(e, pc, pxi, decay);
        }
    }

    fn rows(&mut self, i: usize) -> (&mut [f32], &mut [f32]) {
        let r = i * STRIDE..(i + 1) * STRIDE;
        (&mut self.w[r.clone()], &mut self.e[r])
    }

    /// Steps 1, 4 and the input sum of step 5 at step `t` (see [`crate::dense::DenseActor::forward`]),
    /// touching only the rows in `active` (increasing indices of the non-zero inputs) and
    /// the rows of the pending trace update. `coef` is eta s_t, or 0 when learning is off.
    pub fn forward(
        &mut self,
        t: u64,
        x: &[f32],
        active: &[u32],
        trial_start: bool,
        coef: f64,
        decay: f32,
        y: &mut [f32],
    ) {
        self.ring[(t % RING as u64) as usize] = coef;
        y.fill(0.0);
        let ring = std::mem::take(&mut self.ring);
        let pc = std::mem::take(&mut self.pc);
        if trial_start {
            // Catch up every dirty row to the end of the previous step, then zero its
            // traces (the pending trace update is moot: it would be zeroed too).
            for i in 0..INPUTS {
                if self.dirty[i] {
                    let from = self.last[i];
                    let (w, e) = self.rows(i);
                    advance(w, e, from, t - 1, &ring, decay);
                    e.fill(0.0);
                    self.dirty[i] = false;
                }
                self.last[i] = t;
            }
            self.pending = false;
        }
        let c = coef32(coef);
        let pending = self.pending;
        // Walk the increasing lists "active now" and "pending" (px != 0) together.
        let plist = std::mem::take(&mut self.plist);
        let plist_now: &[u32] = if pending { &plist } else { &[] };
        let mut k = 0usize;
        for &i in active {
            let i = i as usize;
            self.pending_only(plist_now, &mut k, i, &pc, decay);
            let xi = x[i];
            if k < plist_now.len() && plist_now[k] as usize == i {
                k += 1;
                // Active at t-1 and t: deferred eq. 6 of t-1, update of t, input sum, one pass.
                let pxi = self.px[i];
                let (w, e) = self.rows(i);
                kernels::dense_fused(w, e, &pc, pxi, c, c != 0.0, xi, decay, y);
            } else if self.dirty[i] {
                // Idle steps from+1..t-1, then this step's update with e^(t-1).
                let from = self.last[i];
                let (w, e) = self.rows(i);
                advance(w, e, from, t - 1, &ring, decay);
                if c != 0.0 {
                    kernels::update_accumulate(w, e, c, xi, y);
                } else {
                    kernels::accumulate(w, xi, y);
                }
            } else {
                let (w, _) = self.rows(i);
                kernels::accumulate(w, xi, y);
            }
        }
        self.pending_only(plist_now, &mut k, INPUTS, &pc, decay);
        self.plist = plist;
        self.pending = false;
        self.ring = ring;
        self.pc = pc;
    }

    /// The input sum of step 5 alone at a step with learning off, `t` being the last
    /// learning step: the active rows' weights as after step `t`, nothing learned, the
    /// deferred trace update still pending. A dirty row that is not pending is brought up
    /// to date at `t` in place, so that it is caught up once per evaluation rather than
    /// on a copy at every step: the weights and traces it holds afterwards are exactly
    /// those [`SparseActor::snapshot`] gave for it before. Only the lazy bookkeeping
    /// moves, which can change the f32 rounding of a later long catch-up (the
    /// two-scalar form over k1 + k2 steps against k1 then k2), the kind of difference
    /// this implementation has from the dense one anyway.
    pub fn forward_frozen(&mut self, t: u64, x: &[f32], active: &[u32], decay: f32, y: &mut [f32]) {
        y.fill(0.0);
        let ring = std::mem::take(&mut self.ring);
        for &i in active {
            let i = i as usize;
            if self.dirty[i] && !self.is_pending(i) && self.last[i] < t {
                let from = self.last[i];
                let (w, e) = self.rows(i);
                advance(w, e, from, t, &ring, decay);
                self.last[i] = t;
            }
            let (w, _) = self.rows(i);
            kernels::accumulate(w, x[i], y);
        }
        self.ring = ring;
    }

    /// Step 6 at step `t`: remember c_j and x for the deferred trace update of the active
    /// rows, then run the periodic sweep of long-idle rows.
    pub fn record(&mut self, t: u64, x: &[f32], active: &[u32], c: &[f32], decay: f32) {
        self.pc.copy_from_slice(c);
        self.px.copy_from_slice(x);
        self.plist.clear();
        self.plist.extend_from_slice(active);
        self.pending = true;
        for &i in active {
            self.last[i as usize] = t;
            self.dirty[i as usize] = true;
        }
        #[allow(clippy::manual_is_multiple_of)] // is_multiple_of needs Rust 1.87 (MSRV 1.85)
        if t % SWEEP_EVERY == 0 {
            let ring = std::mem::take(&mut self.ring);
            for i in 0..INPUTS {
                if self.dirty[i] && t - self.last[i] >= K_IDLE {
                    let from = self.last[i];
                    let (w, e) = self.rows(i);
                    advance(w, e, from, t, &ring, decay);
                    e.fill(0.0);
                    self.dirty[i] = false;
                    self.last[i] = t;
                }
            }
            self.ring = ring;
        }
    }

    /// Bring a copy of row i to the state after step `t`.
    fn catch_up_copy(&self, i: usize, t: u64, decay: f32, w: &mut [f32], e: &mut [f32]) {
        if self.is_pending(i) {
            kernels::trace(e, &self.pc, self.px[i], decay);
        } else if self.dirty[i] {
            advance(w, e, self.last[i], t, &self.ring, decay);
        }
    }

    /// Row i's weights and traces as they are after step `t` (caught up on a copy).
    pub fn row_at(&self, i: usize, t: u64, decay: f32) -> (Vec<f32>, Vec<f32>) {
        let r = i * STRIDE..(i + 1) * STRIDE;
        let mut w = self.w[r.clone()].to_vec();
        let mut e = self.e[r].to_vec();
        self.catch_up_copy(i, t, decay, &mut w, &mut e);
        (w, e)
    }

    /// Weight w_ji after step `t`.
    pub fn weight(&self, j: usize, i: usize, t: u64, decay: f32) -> f32 {
        self.row_at(i, t, decay).0[j]
    }

    /// Trace e_ji after step `t`.
    pub fn trace(&self, j: usize, i: usize, t: u64, decay: f32) -> f32 {
        self.row_at(i, t, decay).1[j]
    }

    /// All weights and traces after step `t`, `i * STRIDE + j`.
    pub fn snapshot(&self, t: u64, decay: f32) -> (Vec<f32>, Vec<f32>) {
        let mut w = self.w.clone();
        let mut e = self.e.clone();
        for i in 0..INPUTS {
            let r = i * STRIDE..(i + 1) * STRIDE;
            self.catch_up_copy(i, t, decay, &mut w[r.clone()], &mut e[r]);
        }
        (w, e)
    }
}
