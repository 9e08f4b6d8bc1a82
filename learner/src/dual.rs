//! Eq. 6 read by its rationale (`actor_trace_sign` 1): two eligibility traces per weight.
//!
//! As printed, eq. 6 builds the trace of step t in the form the sign of that step's surprise
//! s_t selects (e_ps = (aEP_j - a_j) x_i for s_t >= 0, e_ns = aEP_j a_j x_i for s_t < 0), and
//! the next step's update w += eta s_{t+1} e_t uses it whatever the sign of s_{t+1}. The text
//! that explains the equation says instead that "when current surprise s_t is positive using
//! e_ps to update the weights implies that they change so that a_{jt-1} gets progressively
//! closer to a_j EP_{nt-1}", and that with a negative surprise e_ns is used: the form is chosen
//! by the surprise the trace is multiplied with. This reading keeps both forms: e^ps and e^ns,
//! each updated every step by the printed replacement rule (keep gamma lambda e if it is at
//! least as large in magnitude as the new one), and the update with s_t uses e^ps_{t-1} when
//! s_t >= 0 and e^ns_{t-1} when s_t < 0. The critic, the noise and everything else are
//! unchanged. One plain pass over all 882 x 441 weights per step (the trace update of step t
//! deferred into the pass of step t+1, as in [`crate::dense`]); there is no sparse version.

use crate::kernels;
use crate::maps::{INPUTS, STRIDE, UNITS};
use crate::traces::actor_rule;

/// The dual-trace actor's state.
#[derive(Clone, Debug, PartialEq)]
pub struct DualActor {
    /// Weights w_ji at `i * STRIDE + j`.
    pub w: Vec<f32>,
    /// The positive-surprise traces e^ps, before the pending update.
    pub eps: Vec<f32>,
    /// The negative-surprise traces e^ns, before the pending update.
    pub ens: Vec<f32>,
    /// Whether the previous step's trace updates are still to be applied.
    pub pending: bool,
    /// Pending coefficients: aEP_j - a_j (STRIDE values, padding 0).
    pub pc_ps: Vec<f32>,
    /// Pending coefficients: aEP_j a_j.
    pub pc_ns: Vec<f32>,
    /// Pending inputs x_i (882).
    pub px: Vec<f32>,
}

impl DualActor {
    /// All weights `w0`, traces 0.
    pub fn new(w0: f32) -> Self {
        let mut w = vec![0.0f32; INPUTS * STRIDE];
        for r in w.chunks_exact_mut(STRIDE) {
            r[..UNITS].fill(w0);
        }
        DualActor {
            w,
            eps: vec![0.0; INPUTS * STRIDE],
            ens: vec![0.0; INPUTS * STRIDE],
            pending: false,
            pc_ps: vec![0.0; STRIDE],
            pc_ns: vec![0.0; STRIDE],
            px: vec![0.0; INPUTS],
        }
    }

    /// Trace zeroing on a trial start, the weight update with `coef` = eta s_t and the trace
    /// of the sign of s_t (`positive`: s_t >= 0), and the input sum into `y`; the previous
    /// step's deferred trace updates on the way. A learning step.
    pub fn forward(&mut self, x: &[f32], trial_start: bool, coef: f32, positive: bool, decay: f32, y: &mut [f32]) {
        y.fill(0.0);
        if trial_start {
            self.pending = false;
            self.eps.fill(0.0);
            self.ens.fill(0.0);
            return self.forward_frozen(x, y);
        }
        let pending = self.pending;
        for i in 0..INPUTS {
            let r = i * STRIDE..(i + 1) * STRIDE;
            let (w, eps, ens) = (&mut self.w[r.clone()], &mut self.eps[r.clone()], &mut self.ens[r]);
            let (pxi, xi) = (self.px[i], x[i]);
            for j in 0..STRIDE {
                if pending {
                    eps[j] = actor_rule(eps[j], decay, self.pc_ps[j] * pxi);
                    ens[j] = actor_rule(ens[j], decay, self.pc_ns[j] * pxi);
                }
                let e = if positive { eps[j] } else { ens[j] };
                let wj = w[j] + coef * e;
                w[j] = wj;
                y[j] += xi * wj;
            }
        }
        self.pending = false;
    }

    /// The input sum alone (learning off: nothing changes).
    pub fn forward_frozen(&self, x: &[f32], y: &mut [f32]) {
        y.fill(0.0);
        for (i, w) in self.w.chunks_exact(STRIDE).enumerate() {
            kernels::accumulate(w, x[i], y);
        }
    }

    /// The deferred trace updates of this step: both coefficient vectors and the inputs.
    pub fn record(&mut self, x: &[f32], c_ps: &[f32], c_ns: &[f32]) {
        self.px.copy_from_slice(x);
        self.pc_ps.copy_from_slice(c_ps);
        self.pc_ns.copy_from_slice(c_ns);
        self.pending = true;
    }

    /// Weight w_ji.
    pub fn weight(&self, j: usize, i: usize) -> f32 {
        self.w[i * STRIDE + j]
    }

    /// Traces (e^ps, e^ns) of w_ji as left by the last step (the pending update applied).
    pub fn traces_of(&self, j: usize, i: usize, decay: f32) -> (f32, f32) {
        let k = i * STRIDE + j;
        if self.pending {
            (
                actor_rule(self.eps[k], decay, self.pc_ps[j] * self.px[i]),
                actor_rule(self.ens[k], decay, self.pc_ns[j] * self.px[i]),
            )
        } else {
            (self.eps[k], self.ens[k])
        }
    }

    /// All e^ps traces as left by the last step, `i * STRIDE + j`.
    pub fn traces_ps(&self, decay: f32) -> Vec<f32> {
        let mut e = self.eps.clone();
        if self.pending {
            for (i, r) in e.chunks_exact_mut(STRIDE).enumerate() {
                kernels::trace(r, &self.pc_ps, self.px[i], decay);
            }
        }
        e
    }
}
