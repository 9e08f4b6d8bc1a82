//! The calibration objective of docs/calibration.md section 1, fixed before any sweep: the
//! targets of its v1 (means over seeds) and J, the mean squared relative error of the four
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
        let h = Headline {
            before_s: 4.74,
            after_3_s: 4.41,
            trained_s: 0.501,
            trained_cup_hits: 37.7,
            valid_postures: 57.0,
            ..at_paper()
        };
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

/// Objective v2 (docs/calibration.md, "v2.1"): the paper's world first. The constraints of
/// one setting from its finished seeds' measures (sweep.csv's columns, by name), the numeric
/// targets met, J and the departures from the printed protocol.
pub mod v2 {
    use super::*;

    /// Arm-map cells (21 x 21).
    pub const CELLS: f64 = 441.0;
    /// C4: the share of the cells the exploration at A = 0.1 must visit.
    pub const COVERAGE: f64 = 0.75;
    /// C3 and C5: the share of seeds that must show them (8 of 10).
    pub const SEED_SHARE: f64 = 0.8;
    /// C2: forced starts that may hit the cup, and the share of need-curve starts.
    pub const MAX_FORCED_HITS: f64 = 2.0;
    pub const MAX_CURVE_HIT_SHARE: f64 = 0.3;
    /// C3: the range of both Fig. 8 inversion leads, s.
    pub const LEAD_RANGE_S: (f64, f64) = (0.03, 0.15);

    /// A constraint's verdict: held, failed, or not measured (counts as failed), with what
    /// was seen.
    #[derive(Debug, Clone, PartialEq)]
    pub struct Verdict {
        pub holds: bool,
        pub seen: String,
    }

    /// One setting judged by objective v2.
    #[derive(Debug, Clone, PartialEq)]
    pub struct Judged {
        /// C1..C5.
        pub constraints: [Verdict; 5],
        /// Untrained, after 3, trained within their ranges.
        pub numbers_met: usize,
        pub j: f64,
        /// The departures from the printed protocol (`component.name=value`).
        pub departures: Vec<String>,
    }

    /// The finished seeds of a setting: `seeds[k][m]` is measure `m` of seed `k`, by name
    /// through `col`.
    pub fn judge(seeds: &[Vec<f64>], col: &dyn Fn(&str) -> usize, departures: Vec<String>) -> Judged {
        let n = seeds.len() as f64;
        let mean = |m: &str| {
            let v: Vec<f64> = seeds.iter().map(|s| s[col(m)]).filter(|x| x.is_finite()).collect();
            if v.is_empty() {
                f64::NAN
            } else {
                v.iter().sum::<f64>() / v.len() as f64
            }
        };
        let share = |f: &dyn Fn(&[f64]) -> bool| seeds.iter().filter(|s| f(s)).count() as f64 / n.max(1.0);
        let v = |holds: bool, seen: String| Verdict { holds, seen };
        let c1 = v(
            mean("c1") == 1.0,
            format!("forced {:.0}, need a curve {:.0}", mean("forced_starts"), mean("need_curve_starts")),
        );
        let (hits, valid, forced_hits, curve_hits, curve) = (
            mean("trained_cup_hits"),
            mean("valid_postures"),
            mean("trained_hits_forced"),
            mean("trained_hits_need_curve"),
            mean("need_curve_starts"),
        );
        let c2 = v(
            hits <= TARGET_HITS_OF_64 / PAPER_TRIALS as f64 * valid && forced_hits <= MAX_FORCED_HITS && curve_hits <= MAX_CURVE_HIT_SHARE * curve,
            format!("hits {hits:.1} of {valid:.0}, at forced starts {forced_hits:.1}, at need-curve starts {curve_hits:.1} of {curve:.0}"),
        );
        let fig8 = share(&|s| s[col("fig8_leads_in_range")] == 1.0 && s[col("fig8_south")] == 1.0);
        let c3 = v(fig8 >= SEED_SHARE - 1e-9, format!("{:.0} of {} seeds", fig8 * n, seeds.len()));
        let (cells, ratio) = (mean("fig7_cells_a01"), mean("fig7_spread_ratio"));
        let c4 =
            v(cells >= COVERAGE * CELLS && ratio < 0.5, format!("{cells:.0} of 441 cells, spread ratio {ratio:.2}"));
        let below = share(&|s| s[col("after_3_below_before")] == 1.0);
        let c5 = v(below >= SEED_SHARE - 1e-9, format!("{:.0} of {} seeds", below * n, seeds.len()));
        let h = Headline {
            before_s: mean("before_s"),
            after_3_s: mean("after_3_contacts_s"),
            trained_s: mean("trained_s"),
            trained_cup_hits: hits,
            valid_postures: valid,
            lead_shoulder_s: f64::NAN,
            lead_elbow_s: f64::NAN,
        };
        let numbers_met = [
            within(h.before_s, TARGET_BEFORE_S),
            within(h.after_3_s, TARGET_AFTER_3_S),
            within(h.trained_s, TARGET_TRAINED_S),
        ]
        .iter()
        .filter(|&&b| b)
        .count();
        Judged { constraints: [c1, c2, c3, c4, c5], numbers_met, j: h.j(), departures }
    }

    impl Judged {
        /// The lexicographic key (smaller is better): each constraint in order (failing
        /// first), numbers met (more), J (less), departures (fewer).
        pub fn key(&self) -> (Vec<bool>, usize, f64, usize) {
            (
                self.constraints.iter().map(|c| !c.holds).collect(),
                3 - self.numbers_met,
                if self.j.is_finite() { self.j } else { f64::MAX },
                self.departures.len(),
            )
        }

        /// `Ordering` by [`Self::key`].
        pub fn cmp_by_key(&self, other: &Judged) -> std::cmp::Ordering {
            let (a, b) = (self.key(), other.key());
            a.0.cmp(&b.0).then(a.1.cmp(&b.1)).then(a.2.total_cmp(&b.2)).then(a.3.cmp(&b.3))
        }
    }

    /// The departures from the printed protocol among a run's bound parameters (run.json's
    /// `parameters`, by component and name).
    pub fn departures(
        params: &std::collections::BTreeMap<String, std::collections::BTreeMap<String, serde_json::Value>>,
    ) -> Vec<String> {
        let get = |c: &str, n: &str| params.get(c).and_then(|p| p.get(n));
        let num = |c: &str, n: &str| get(c, n).and_then(|v| v.as_f64());
        let mut d = Vec::new();
        let mut check = |c: &str, n: &str, printed: f64| {
            if let Some(x) = num(c, n).filter(|x| (x - printed).abs() > 1e-12) {
                d.push(format!("{c}.{n}={x}"));
            }
        };
        check("learner", "eval_noise_scale", 1.0);
        check("learner", "noise_buffer", 0.0);
        check("plant", "muscle_torque_max", 0.0);
        check("plant", "joint_friction", 0.0);
        check("plant", "cup_contact_parts", 0.0);
        check("plant", "upper_arm_length", 0.15);
        check("plant", "forearm_length", 0.13);
        if get("plant", "mirror").and_then(|v| v.as_bool()) == Some(true) {
            d.push("plant.mirror=true".into());
        }
        d
    }

    #[cfg(test)]
    mod tests {
        use super::*;
        use crate::sweep::collect::{measure, MEASURES};

        /// A seed at the paper: every constraint held.
        fn paper_seed() -> Vec<f64> {
            let mut s = vec![f64::NAN; MEASURES.len()];
            for (m, x) in [
                ("before_s", 1.79),
                ("after_3_contacts_s", 1.40),
                ("trained_s", 0.47),
                ("trained_cup_hits", 13.0),
                ("valid_postures", 64.0),
                ("c1", 1.0),
                ("forced_starts", 1.0),
                ("need_curve_starts", 40.0),
                ("trained_hits_forced", 1.0),
                ("trained_hits_need_curve", 12.0),
                ("fig8_leads_in_range", 1.0),
                ("fig8_south", 1.0),
                ("fig7_cells_a01", 400.0),
                ("fig7_spread_ratio", 0.1),
                ("after_3_below_before", 1.0),
            ] {
                s[measure(m)] = x;
            }
            s
        }

        #[test]
        fn the_paper_holds_every_constraint_and_number() {
            let j = judge(&vec![paper_seed(); 10], &measure, Vec::new());
            assert!(j.constraints.iter().all(|c| c.holds), "{j:?}");
            assert!(j.numbers_met == 3 && j.j < 1e-20, "{j:?}");
        }

        #[test]
        fn each_constraint_fails_on_its_own() {
            let fails = |seeds: Vec<Vec<f64>>| {
                let j = judge(&seeds, &measure, Vec::new());
                j.constraints.iter().enumerate().filter(|(_, c)| !c.holds).map(|(k, _)| k + 1).collect::<Vec<_>>()
            };
            let with = |m: &str, x: f64| {
                let mut s = paper_seed();
                s[measure(m)] = x;
                s
            };
            assert_eq!(fails(vec![with("c1", 0.0); 10]), [1]);
            assert_eq!(fails(vec![with("trained_hits_forced", 3.0); 10]), [2]);
            // 30 % of 40 need-curve starts is 12: 12 holds, 13 fails
            assert_eq!(fails(vec![with("trained_hits_need_curve", 13.0); 10]), [2]);
            // 20 of 64 allowed; scaled to 55 valid postures 17.19
            assert_eq!(
                fails(vec![
                    {
                        let mut s = with("valid_postures", 55.0);
                        s[measure("trained_cup_hits")] = 17.5;
                        s
                    };
                    10
                ]),
                [2]
            );
            // C3 and C5 need 8 of 10 seeds
            let mut seeds = vec![paper_seed(); 8];
            seeds.extend(vec![with("fig8_south", 0.0); 2]);
            assert_eq!(fails(seeds), Vec::<usize>::new());
            let mut seeds = vec![paper_seed(); 7];
            seeds.extend(vec![with("fig8_leads_in_range", 0.0); 3]);
            assert_eq!(fails(seeds), [3]);
            let mut seeds = vec![paper_seed(); 7];
            seeds.extend(vec![with("after_3_below_before", 0.0); 3]);
            assert_eq!(fails(seeds), [5]);
            // C4: 75 % of 441 is 330.75
            assert_eq!(fails(vec![with("fig7_cells_a01", 330.0); 10]), [4]);
            assert_eq!(fails(vec![with("fig7_spread_ratio", 0.5); 10]), [4]);
            // not measured fails
            assert_eq!(fails(vec![with("fig8_south", f64::NAN); 10]), [3]);
        }

        #[test]
        fn the_order_is_constraints_then_numbers_then_j_then_departures() {
            let seed = |t: f64| {
                let mut s = paper_seed();
                s[measure("trained_s")] = t;
                s
            };
            let a = judge(&vec![seed(0.47); 4], &measure, vec!["learner.eval_noise_scale=2".into()]);
            let b = judge(&vec![seed(0.50); 4], &measure, Vec::new());
            assert_eq!(a.cmp_by_key(&b), std::cmp::Ordering::Less, "J before departures");
            let c = judge(&vec![seed(0.70); 4], &measure, Vec::new());
            assert_eq!(b.cmp_by_key(&c), std::cmp::Ordering::Less, "a number met");
            let mut broken = paper_seed();
            broken[measure("c1")] = 0.0;
            let d = judge(&vec![broken; 4], &measure, Vec::new());
            assert_eq!(c.cmp_by_key(&d), std::cmp::Ordering::Less, "C1 before everything");
            let e = judge(&vec![seed(0.47); 4], &measure, Vec::new());
            assert_eq!(e.cmp_by_key(&a), std::cmp::Ordering::Less, "fewer departures at the same J");
        }

        #[test]
        fn departures_from_the_printed_protocol() {
            let p: std::collections::BTreeMap<String, std::collections::BTreeMap<String, serde_json::Value>> =
                serde_json::from_str(
                    r#"{"learner": {"eta": 0.06, "eval_noise_scale": 2.0, "noise_buffer": 0},
                    "plant": {"mirror": true, "kp": 800.0, "upper_arm_length": 0.15, "muscle_torque_max": 400.0}}"#,
                )
                .unwrap();
            assert_eq!(
                departures(&p),
                ["learner.eval_noise_scale=2", "plant.muscle_torque_max=400", "plant.mirror=true"]
            );
            assert!(departures(&Default::default()).is_empty());
        }
    }
}
