//! The critic: v = w . x over the arm map, the surprise of eq. 4, TD(lambda) of eq. 5.
//!
//! The critic has 441 weights only, so both implementations share this plain f64 code
//! (its cost is below a microsecond); only the actor has a dense and a sparse version.

use crate::maps::UNITS;
use crate::traces::critic_rule;

/// Critic weights w_i and replacing eligibility traces e_i over the arm map (f64).
#[derive(Clone, Debug, PartialEq)]
pub struct Critic {
    /// Weights w_i, one per arm-map unit.
    pub w: Vec<f64>,
    /// Eligibility traces e_i (eq. 5), as left by the previous step.
    pub e: Vec<f64>,
}

/// Surprise s_t of eq. 4. `reward >= 1` is the paper's "r_t = 1" case (its rewards are 0
/// or 1); any other reward takes the general TD form r_t + gamma v_t - v_{t-1}, which for
/// r_t = 0 is the paper's second case.
#[inline]
pub fn surprise(trial_start: bool, reward: f64, v: f64, v_prev: f64, gamma: f64) -> f64 {
    if trial_start {
        0.0
    } else if reward >= 1.0 {
        reward - v_prev
    } else {
        (reward + gamma * v) - v_prev
    }
}

impl Critic {
    /// All weights at `w0`, traces 0.
    pub fn new(w0: f64) -> Self {
        Critic { w: vec![w0; UNITS], e: vec![0.0; UNITS] }
    }

    /// v = sum_i w_i x_i over the arm map, summed in increasing i over the non-zero inputs
    /// listed in `active` (indices >= 441 are ignored). Skipping the zero inputs does not
    /// change a single bit: each skipped term is w_i * 0 = +-0, and adding +-0 to a sum
    /// leaves it unchanged.
    #[inline]
    pub fn value(&self, x_arm: &[f32], active: &[u32]) -> f64 {
        let mut v = 0.0;
        for &i in active.iter().take_while(|&&i| (i as usize) < UNITS) {
            v += self.w[i as usize] * x_arm[i as usize] as f64;
        }
        v
    }

    /// Eq. 5 weight update with the previous step's traces: w += coef * e (coef = eta s_t).
    #[inline]
    pub fn update_weights(&mut self, coef: f64) {
        if coef == 0.0 {
            return;
        }
        for (w, e) in self.w.iter_mut().zip(&self.e) {
            *w += coef * e;
        }
    }

    /// Eq. 5 trace update with this step's input: e = max(decay e, x).
    #[inline]
    pub fn update_traces(&mut self, x_arm: &[f32], decay: f64) {
        for (e, &x) in self.e.iter_mut().zip(x_arm) {
            *e = critic_rule(*e, decay, x as f64);
        }
    }

    /// Zero every trace (trial start).
    pub fn zero_traces(&mut self) {
        self.e.fill(0.0);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eq4_three_cases() {
        // trial start: 0 whatever the reward and values
        assert_eq!(surprise(true, 1.0, 0.5, 0.2, 0.99), 0.0);
        // r = 1: r - v_prev = 1 - 0.2 = 0.8 (v_t not used)
        assert_eq!(surprise(false, 1.0, 0.5, 0.2, 0.99), 0.8);
        // r = 0: 0 + 0.99 * 0.5 - 0.2 = 0.295
        assert!((surprise(false, 0.0, 0.5, 0.2, 0.99) - 0.295).abs() < 1e-15);
    }

    #[test]
    fn eq5_delayed_update_uses_previous_traces() {
        let mut c = Critic::new(0.0);
        let mut x = vec![0.0f32; UNITS];
        x[3] = 0.5;
        // step 1: traces are 0, so no weight change; then e_3 = 0.5
        c.update_weights(0.06 * 1.0);
        assert!(c.w.iter().all(|&w| w == 0.0));
        c.update_traces(&x, 0.9306);
        assert_eq!(c.e[3], 0.5);
        // step 2: w_3 += 0.06 * s * e_prev = 0.06 * 0.8 * 0.5 = 0.024, before the trace moves
        c.update_weights(0.06 * 0.8);
        assert!((c.w[3] - 0.024).abs() < 1e-15);
        // v = 0.024 * 0.5
        assert!((c.value(&x, &[3]) - 0.012).abs() < 1e-15);
        // no input: trace decays to 0.4653
        c.update_traces(&vec![0.0; UNITS], 0.9306);
        assert!((c.e[3] - 0.4653).abs() < 1e-15);
    }
}
