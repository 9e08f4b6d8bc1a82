//! The calibration objective of docs/calibration.md section 1, fixed before any sweep: the
//! targets of issue 15 (means over seeds) and J, the mean squared relative error of the four
//! headline numbers against the paper's. The report checks one run against the targets, a
//! sweep each setting's means.

use crate::report::paper::{PAPER_CUP_HITS, PAPER_TIMES, PAPER_TRIALS};

/// Untrained mean time to reach, s.
pub const TARGET_BEFORE_S: (f64, f64) = (1.25, 2.33);
/// After the third contact, s (and below the untrained mean).
pub const TARGET_AFTER_3_S: (f64, f64) = (0.98, 1.82);
/// After training, s.
pub const TARGET_TRAINED_S: (f64, f64) = (0.33, 0.61);
/// At most 20 of 64 trained trials hit the cup (scaled to the valid postures).
pub const TARGET_HITS_OF_64: f64 = 20.0;

/// The numbers the objective reads: means over the seeds of a setting.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Headline {
    pub before_s: f64,
    pub after_3_s: f64,
    pub trained_s: f64,
    pub trained_cup_hits: f64,
    pub valid_postures: f64,
    /// Fig. 8's inversion leads of the trained learner, s (NaN: no inversion).
    pub lead_shoulder_s: f64,
    pub lead_elbow_s: f64,
}

fn within(x: f64, (lo, hi): (f64, f64)) -> bool {
    x >= lo && x <= hi
}

impl Headline {
    /// The trained cup-hit fraction of the valid postures (the paper: 13 / 64).
    pub fn hit_fraction(&self) -> f64 {
        self.trained_cup_hits / self.valid_postures
    }

    /// J = mean over (untrained, after 3, trained, hit fraction) of ((x - paper) / paper)^2.
    pub fn j(&self) -> f64 {
        let paper_h = PAPER_CUP_HITS as f64 / PAPER_TRIALS as f64;
        let rel = |x: f64, p: f64| ((x - p) / p).powi(2);
        (rel(self.before_s, PAPER_TIMES[0].1)
            + rel(self.after_3_s, PAPER_TIMES[1].1)
            + rel(self.trained_s, PAPER_TIMES[2].1)
            + rel(self.hit_fraction(), paper_h))
            / 4.0
    }

    /// The targets a sweep can check, in order: untrained, after 3 (in range and below
    /// untrained), trained, cup hits, both Fig. 8 leads positive. (The sixth, fingertip
    /// touches, needs a replay of the plant: docs/calibration.md.)
    pub fn targets(&self) -> [(&'static str, bool); 5] {
        [
            ("untrained", within(self.before_s, TARGET_BEFORE_S)),
            ("after 3", within(self.after_3_s, TARGET_AFTER_3_S) && self.after_3_s < self.before_s),
            ("trained", within(self.trained_s, TARGET_TRAINED_S)),
            ("cup hits", self.trained_cup_hits <= TARGET_HITS_OF_64 / PAPER_TRIALS as f64 * self.valid_postures),
            ("Fig. 8 leads", self.lead_shoulder_s > 0.0 && self.lead_elbow_s > 0.0),
        ]
    }

    /// "k of 5: names met".
    pub fn targets_met(&self) -> String {
        let t = self.targets();
        let met: Vec<&str> = t.iter().filter(|(_, ok)| *ok).map(|(n, _)| *n).collect();
        if met.is_empty() {
            format!("0 of {}", t.len())
        } else {
            format!("{} of {}: {}", met.len(), t.len(), met.join(", "))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at_paper() -> Headline {
        Headline {
            before_s: 1.79,
            after_3_s: 1.40,
            trained_s: 0.47,
            trained_cup_hits: 13.0,
            valid_postures: 64.0,
            lead_shoulder_s: 0.10,
            lead_elbow_s: 0.06,
        }
    }

    #[test]
    fn the_paper_itself_scores_zero_and_meets_every_target() {
        assert_eq!(at_paper().j(), 0.0);
        assert_eq!(at_paper().targets_met(), "5 of 5: untrained, after 3, trained, cup hits, Fig. 8 leads");
    }

    #[test]
    fn j_is_the_mean_squared_relative_error() {
        // docs/calibration.md section 5, the uncalibrated defaults over 10 seeds:
        // ((4.74-1.79)/1.79)^2 = 2.7161, ((4.41-1.40)/1.40)^2 = 4.6225,
        // ((0.501-0.47)/0.47)^2 = 0.00435, ((37.7/57-0.203125)/0.203125)^2 = 5.0902; mean 3.1083
        let h = Headline { before_s: 4.74, after_3_s: 4.41, trained_s: 0.501, trained_cup_hits: 37.7, valid_postures: 57.0, ..at_paper() };
        assert!((h.j() - 3.1083).abs() < 1e-4, "{}", h.j());
        assert_eq!(h.targets_met(), "2 of 5: trained, Fig. 8 leads");
    }

    #[test]
    fn each_target_fails_on_its_own_boundary() {
        let p = at_paper();
        let names = |h: Headline| h.targets().iter().filter(|t| !t.1).map(|t| t.0).collect::<Vec<_>>();
        assert_eq!(names(Headline { before_s: 2.34, ..p }), ["untrained"]);
        assert_eq!(names(Headline { before_s: 2.33, ..p }), Vec::<&str>::new());
        // after 3 in range but not below untrained
        assert_eq!(names(Headline { after_3_s: 1.79, ..p }), ["after 3"]);
        assert_eq!(names(Headline { after_3_s: 0.97, ..p }), ["after 3"]);
        assert_eq!(names(Headline { trained_s: 0.32, ..p }), ["trained"]);
        assert_eq!(names(Headline { trained_s: 0.61, ..p }), Vec::<&str>::new());
        // 20 of 64 is allowed, of 55 valid postures 17.19
        assert_eq!(names(Headline { trained_cup_hits: 20.0, ..p }), Vec::<&str>::new());
        assert_eq!(names(Headline { trained_cup_hits: 17.5, valid_postures: 55.0, ..p }), ["cup hits"]);
        assert_eq!(names(Headline { lead_elbow_s: f64::NAN, ..p }), ["Fig. 8 leads"]);
        assert_eq!(names(Headline { lead_shoulder_s: 0.0, ..p }), ["Fig. 8 leads"]);
    }
}
