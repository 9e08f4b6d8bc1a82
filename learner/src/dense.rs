//! The dense reference implementation of the actor's per-step update: plain loops over
//! all 882 x 441 weights and traces every step.
//!
//! Memory layout: input-major rows, `w[i * STRIDE + j]` (STRIDE = 448; the 7 padding
//! entries per row stay 0). One learner step needs, for every (i, j): the previous step's
//! trace update (eq. 6, which needs the previous step's activations, hence it cannot run
//! before the previous step's input sum is complete), this step's weight update
//! w += eta s_t e (eq. 6, with the trace of the previous step), and this step's input sum
//! y_j += x_i w_ji. To stream the two 1.6 MB matrices once per step instead of twice, the
//! trace update of step t is *deferred* into the pass of step t+1: `record` stores the
//! step's coefficients c_j and inputs x_i, and the next `forward` applies
//! e = rule(gamma lambda e, c_j x_i) element by element just before using e. This is the
//! same sequence of operations on every element as running step 6 at the end of step t;
//! accessors and serialisation account for the pending update.

use crate::kernels;
use crate::maps::{INPUTS, STRIDE, UNITS};
use crate::traces::actor_rule;

/// Dense actor state.
#[derive(Clone, Debug, PartialEq)]
pub struct DenseActor {
    /// Weights w_ji at `i * STRIDE + j`.
    pub w: Vec<f32>,
    /// Traces e_ji at `i * STRIDE + j`, before the pending update (if any).
    pub e: Vec<f32>,
    /// Whether the previous step's trace update is still to be applied.
    pub pending: bool,
    /// Pending new-eligibility coefficients c_j (STRIDE values, padding 0).
    pub pc: Vec<f32>,
    /// Pending inputs x_i (882 values).
    pub px: Vec<f32>,
}

impl DenseActor {
    /// All weights `w0`, traces 0.
    pub fn new(w0: f32) -> Self {
        let mut w = vec![0.0f32; INPUTS * STRIDE];
        for r in w.chunks_exact_mut(STRIDE) {
            r[..UNITS].fill(w0);
        }
        DenseActor { w, e: vec![0.0; INPUTS * STRIDE], pending: false, pc: vec![0.0; STRIDE], px: vec![0.0; INPUTS] }
    }

    /// Steps 1 (trace zeroing on a trial start), 4 (weight update with `coef` = eta s_t)
    /// and the input sum of step 5 (into `y`, STRIDE values), in one pass over all rows;
    /// the previous step's deferred trace update is applied on the way. A learning step.
    pub fn forward(&mut self, x: &[f32], trial_start: bool, coef: f32, decay: f32, y: &mut [f32]) {
        y.fill(0.0);
        if trial_start {
            // Zeroing the traces first makes the pending update and this step's weight
            // update irrelevant (s_t = 0 at a trial start anyway).
            self.pending = false;
            self.e.fill(0.0);
            for (i, w) in self.w.chunks_exact(STRIDE).enumerate() {
                kernels::accumulate(w, x[i], y);
            }
            return;
        }
        let rows = self.w.chunks_exact_mut(STRIDE).zip(self.e.chunks_exact_mut(STRIDE));
        for (i, (w, e)) in rows.enumerate() {
            if self.pending {
                kernels::dense_fused(w, e, &self.pc, self.px[i], coef, true, x[i], decay, y);
            } else {
                kernels::update_accumulate(w, e, coef, x[i], y);
            }
        }
        self.pending = false;
    }

    /// The input sum of step 5 alone, for a step with learning off: weights and traces
    /// are frozen (the deferred trace update stays pending for the next learning step).
    pub fn forward_frozen(&self, x: &[f32], y: &mut [f32]) {
        y.fill(0.0);
        for (i, w) in self.w.chunks_exact(STRIDE).enumerate() {
            kernels::accumulate(w, x[i], y);
        }
    }

    /// Step 6, deferred: remember this step's coefficients c_j and inputs x_i.
    pub fn record(&mut self, x: &[f32], c: &[f32]) {
        self.px.copy_from_slice(x);
        self.pc.copy_from_slice(c);
        self.pending = true;
    }

    /// Weight w_ji.
    pub fn weight(&self, j: usize, i: usize) -> f32 {
        self.w[i * STRIDE + j]
    }

    /// Trace e_ji as left by the last step (the pending update applied).
    pub fn trace(&self, j: usize, i: usize, decay: f32) -> f32 {
        let e = self.e[i * STRIDE + j];
        if self.pending {
            actor_rule(e, decay, self.pc[j] * self.px[i])
        } else {
            e
        }
    }

    /// All traces as left by the last step, `i * STRIDE + j`.
    pub fn traces(&self, decay: f32) -> Vec<f32> {
        let mut e = self.e.clone();
        if self.pending {
            for (i, r) in e.chunks_exact_mut(STRIDE).enumerate() {
                kernels::trace(r, &self.pc, self.px[i], decay);
            }
        }
        e
    }
}
