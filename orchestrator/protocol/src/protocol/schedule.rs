//! The ability schedule: A rises linearly from its start to its end value over the
//! training cycles (the paper: 0.1 -> 0.9 over 400,000 cycles, Sect. II-B).

/// A(c) = start + (end - start) c / cycles.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Schedule {
    pub start: f64,
    pub end: f64,
    /// The cycles the schedule spans (the run's training cycles); also the training
    /// budget: a trial ends when the cycle counter reaches it.
    pub cycles: u64,
}

impl Schedule {
    /// A schedule over `cycles` cycles (at least 1).
    pub fn new(start: f64, end: f64, cycles: u64) -> Schedule {
        Schedule { start, end, cycles: cycles.max(1) }
    }

    /// The ability at global training cycle `c`.
    #[inline]
    pub fn at(&self, c: u64) -> f64 {
        self.start + (self.end - self.start) * (c as f64) / (self.cycles as f64)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linear_from_start_to_end() {
        let s = Schedule::new(0.1, 0.9, 400_000);
        assert_eq!(s.at(0), 0.1);
        assert_eq!(s.at(400_000), 0.9);
        assert!((s.at(200_000) - 0.5).abs() < 1e-15);
        assert_eq!(Schedule::new(0.2, 0.2, 0).cycles, 1);
    }
}
