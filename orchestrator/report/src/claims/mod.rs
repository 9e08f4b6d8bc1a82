//! The paper's claims, one definition each: what the paper says, the threshold and how it is
//! measured (docs/calibration.md, objective v3, v3.1). The report's phenomena table, a
//! sweep's `sweep.csv` and ranking, the screen, the optimizer and the README's table all read
//! this module, so they cannot disagree about a claim.
//!
//! | module | concept |
//! | --- | --- |
//! | [`measures`] | [`Measures`]: one run's numbers by name (the columns of `sweep.csv`) |
//! | [`ep`] | EP variability and the EP clusters of Fig. 5 from a trained evaluation |
//! | [`mod@judge`] | a setting judged over its seeds: each claim's verdict, the objective's key, the screen's key, the verdicts per claim of the paper |
//! | [`protocol`] | the departures from the printed protocol and the settings that contradict the paper's text |

pub mod ep;
pub mod judge;
pub mod measures;
pub mod protocol;

pub use judge::{judge, judge_screen, paper_verdicts, Judged, PaperVerdict, Reproduction, ScreenJudged, Verdict};
pub use measures::{Measures, SCREEN_COLUMNS, TRAIN_COLUMNS};

use reach_protocol::paper::{FIG7_ABILITIES, PAPER_CUP_HITS, PAPER_TIMES, PAPER_TRIALS};
use reach_protocol::world::WorldFile;

/// The numeric targets (v1's ranges: the paper's values +- 30 %), s.
pub const TARGET_BEFORE_S: (f64, f64) = (1.25, 2.33);
/// After the third contact, s (and below the untrained mean: C5).
pub const TARGET_AFTER_3_S: (f64, f64) = (0.98, 1.82);
/// After training, s.
pub const TARGET_TRAINED_S: (f64, f64) = (0.33, 0.61);
/// C1: at most this many forced starts.
pub const MAX_FORCED: f64 = 2.0;
/// C1's preference (ranked with the numbers): at least this many valid starts of 64.
pub const PREFERRED_VALID: f64 = 60.0;
/// C2: at most this many of 64 trained trials hit the cup (scaled to the valid starts).
pub const MAX_HITS_OF_64: f64 = 20.0;
/// C2: at most this many trained hits at forced starts.
pub const MAX_FORCED_HITS: f64 = 2.0;
/// C2d: the detours are tested only with at least this many need-curve starts.
pub const MIN_NEED_CURVE: f64 = 8.0;
/// C2d: at least this share of the need-curve starts reached without a cup hit.
pub const MIN_DETOUR_SHARE: f64 = 0.7;
/// C3: both Fig. 8 inversion leads lie in this range, s.
pub const LEAD_RANGE_S: (f64, f64) = (0.03, 0.15);
/// C3 and C5: the share of the seeds that must show them (8 of 10).
pub const SEED_SHARE: f64 = 0.8;
/// Arm-map cells (21 x 21).
pub const CELLS: f64 = 441.0;
/// C4: the share of the arm map's cells the exploration at A = 0.1 must visit.
pub const COVERAGE: f64 = 0.75;
/// C4: the spread at A = 0.9 must be below this share of A = 0.1's.
pub const MAX_SPREAD_RATIO: f64 = 0.5;
/// C4 compares the exploration at these two abilities of Fig. 7 (its lowest and highest):
/// the cells visited at the first, the spread at the second over the first's.
pub const C4_ABILITIES: (f64, f64) = (FIG7_ABILITIES[0], FIG7_ABILITIES[FIG7_ABILITIES.len() - 1]);
/// Fig. 5: the paper's number of EP clusters.
pub const PAPER_EP_CLUSTERS: f64 = 3.0;
/// Variable EPs: the within-trial RMS of EP_d must reach one arm-map unit of the shoulder
/// (180 deg / 20), deg.
pub const MIN_EP_WITHIN_TRIAL_DEG: f64 = 9.0;
/// Fig. 6: more than this share of the trained touches made by a fingertip.
pub const FINGERTIP_SHARE: f64 = 0.5;

/// The paper's trained cup-hit fraction, 13 / 64.
pub fn paper_hit_fraction() -> f64 {
    PAPER_CUP_HITS as f64 / PAPER_TRIALS as f64
}

/// `x` lies in the closed range.
pub fn within(x: f64, (lo, hi): (f64, f64)) -> bool {
    x >= lo && x <= hi
}

/// Both Fig. 8 leads lie in [`LEAD_RANGE_S`] (a missing lead does not).
pub fn leads_in_range(shoulder: Option<f64>, elbow: Option<f64>) -> bool {
    let ok = |l: Option<f64>| l.is_some_and(|l| within(l, LEAD_RANGE_S));
    ok(shoulder) && ok(elbow)
}

/// The value at ability `a` of (ability, value) pairs, e.g. Fig. 7's cells or spreads
/// (`None`: not measured at `a`).
pub fn at_ability<T: Copy>(v: &[(f64, T)], a: f64) -> Option<T> {
    v.iter().find(|(x, _)| (x - a).abs() < 1e-12).map(|p| p.1)
}

/// C4's spread ratio from Fig. 7's (ability, RMS spread) pairs: the spread at the highest
/// ability over the lowest's (`None`: either is missing, or the lowest is not positive).
pub fn spread_ratio(spread: &[(f64, f64)]) -> Option<f64> {
    match (at_ability(spread, C4_ABILITIES.0), at_ability(spread, C4_ABILITIES.1)) {
        (Some(lo), Some(hi)) if lo > 0.0 => Some(hi / lo),
        _ => None,
    }
}

/// The most trained cup hits C2 allows among `valid` starts.
pub fn max_hits(valid: f64) -> f64 {
    MAX_HITS_OF_64 / PAPER_TRIALS as f64 * valid
}

/// J (v1): the mean over (untrained, after 3, trained, hit fraction) of the squared relative
/// error against the paper.
pub fn j(before_s: f64, after_3_s: f64, trained_s: f64, hit_fraction: f64) -> f64 {
    let rel = |x: f64, p: f64| ((x - p) / p).powi(2);
    (rel(before_s, PAPER_TIMES[0].1)
        + rel(after_3_s, PAPER_TIMES[1].1)
        + rel(trained_s, PAPER_TIMES[2].1)
        + rel(hit_fraction, paper_hit_fraction()))
        / 4.0
}

/// J_screen (v3.1): the mean of the squared relative errors of the untrained time and of the
/// predicted hit fraction against the paper's.
pub fn j_screen(before_s: f64, predicted_hit_fraction: f64) -> f64 {
    let rel = |x: f64, p: f64| ((x - p) / p).powi(2);
    (rel(before_s, PAPER_TIMES[0].1) + rel(predicted_hit_fraction, paper_hit_fraction())) / 2.0
}

/// C1, the paper's geometry (objective v3, docs/calibration.md v3.1), judged from a world
/// check's measurement: what fails, empty when C1 holds.
pub fn c1_fails(w: &WorldFile) -> Vec<String> {
    let mut fails = Vec::new();
    if w.geometry.is_none() {
        fails.push("the plant has no cup parameters".to_owned());
    }
    if !w.hand_left_of_cup {
        fails.push(format!("the hand at 90/90 deg (x = {:.3} m) is not left of the cup", w.tip_90_90[0]));
    }
    if !w.handle_right_of_cup {
        fails.push("the handle is not on the cup's right".to_owned());
    }
    if w.geometry.is_some() && !w.segment_crosses_cup {
        fails.push("the straight segment from the hand at 90/90 deg to the handle misses the cup".to_owned());
    }
    if w.forced_starts as f64 > MAX_FORCED {
        fails.push(format!("{} forced starts (at most {MAX_FORCED})", w.forced_starts));
    }
    let s = w.start_90_90;
    if !s.valid || s.forced {
        fails.push(format!(
            "from 90/90 deg: {}",
            if !s.valid { "the posture touches the cup or the handle" } else { "no cup-free path to the handle" }
        ));
    }
    fails
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The world files kept in docs/results (the pipeline's own verdicts, written by the world
    /// check of their day).
    fn kept_worlds() -> Vec<(std::path::PathBuf, WorldFile)> {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/results");
        let mut out = Vec::new();
        let mut stack = vec![root];
        while let Some(d) = stack.pop() {
            for e in std::fs::read_dir(&d).unwrap().flatten() {
                let p = e.path();
                if p.is_dir() {
                    stack.push(p);
                } else if p.file_name().is_some_and(|n| n == "world.json") {
                    let w: WorldFile = serde_json::from_str(&std::fs::read_to_string(&p).unwrap()).unwrap();
                    out.push((p, w));
                }
            }
        }
        out
    }

    #[test]
    fn c1_is_the_verdict_the_kept_world_checks_wrote() {
        let worlds = kept_worlds();
        assert!(worlds.len() > 50, "{} world files", worlds.len());
        let mut judged = 0;
        for (p, w) in &worlds {
            if w.aim_line.is_none() {
                continue; // before objective v3: another C1
            }
            assert_eq!(c1_fails(w), w.c1_fails, "{}", p.display());
            assert_eq!(w.c1, w.c1_fails.is_empty());
            judged += 1;
        }
        // (every kept world of objective v3 holds C1; each_c1_condition_fails_on_its_own
        // has the failures)
        assert!(judged > 40, "{judged} world files of objective v3");
    }

    #[test]
    fn each_c1_condition_fails_on_its_own() {
        let (_, w) = kept_worlds().into_iter().find(|(_, w)| w.c1 && w.aim_line.is_some()).unwrap();
        assert!(c1_fails(&w).is_empty());
        let one = |f: &dyn Fn(&mut WorldFile)| {
            let mut v = w.clone();
            f(&mut v);
            let fails = c1_fails(&v);
            assert_eq!(fails.len(), 1, "{fails:?}");
            fails[0].clone()
        };
        assert_eq!(one(&|v| v.forced_starts = 3), "3 forced starts (at most 2)");
        assert!(c1_fails(&WorldFile { forced_starts: 2, ..w.clone() }).is_empty(), "2 forced starts are allowed");
        assert!(one(&|v| v.hand_left_of_cup = false).starts_with("the hand at 90/90 deg (x = "));
        assert_eq!(one(&|v| v.handle_right_of_cup = false), "the handle is not on the cup's right");
        assert!(one(&|v| v.segment_crosses_cup = false).contains("misses the cup"));
        assert_eq!(one(&|v| v.start_90_90.valid = false), "from 90/90 deg: the posture touches the cup or the handle");
        assert_eq!(one(&|v| v.start_90_90.forced = true), "from 90/90 deg: no cup-free path to the handle");
        // without cup parameters nothing about the cup is judged, but C1 fails
        let mut v = w.clone();
        v.geometry = None;
        assert_eq!(c1_fails(&v), vec!["the plant has no cup parameters".to_owned()]);
    }

    #[test]
    fn j_is_the_mean_squared_relative_error() {
        assert_eq!(j(1.79, 1.40, 0.47, 13.0 / 64.0), 0.0);
        // docs/calibration.md v1 section 5, the uncalibrated defaults over 10 seeds:
        // ((4.74-1.79)/1.79)^2 = 2.7161, ((4.41-1.40)/1.40)^2 = 4.6225,
        // ((0.501-0.47)/0.47)^2 = 0.00435, ((37.7/57-0.203125)/0.203125)^2 = 5.0902; mean 3.1083
        assert!((j(4.74, 4.41, 0.501, 37.7 / 57.0) - 3.1083).abs() < 1e-4);
        // ((3.58-1.79)/1.79)^2 = 1, ((0.40625-0.203125)/0.203125)^2 = 1
        assert!((j_screen(3.58, 26.0 / 64.0) - 1.0).abs() < 1e-12);
    }

    #[test]
    fn thresholds_on_their_boundaries() {
        assert!(within(2.33, TARGET_BEFORE_S) && !within(2.34, TARGET_BEFORE_S));
        assert!(leads_in_range(Some(0.03), Some(0.15)));
        assert!(!leads_in_range(Some(0.029), Some(0.1)) && !leads_in_range(Some(0.1), None));
        assert_eq!(max_hits(64.0), 20.0);
        assert!((max_hits(55.0) - 17.1875).abs() < 1e-12);
    }

    #[test]
    fn c4_reads_fig7_by_ability_not_by_position() {
        assert_eq!(C4_ABILITIES, (0.1, 0.9));
        let spread = [(0.9, 0.01), (0.3, 0.5), (0.1, 0.04)];
        assert_eq!(at_ability(&spread, 0.1), Some(0.04));
        assert_eq!(at_ability(&spread, 0.6), None);
        assert!((spread_ratio(&spread).unwrap() - 0.25).abs() < 1e-12);
        assert_eq!(spread_ratio(&[(0.1, 0.0), (0.9, 0.01)]), None);
        assert_eq!(spread_ratio(&[(0.1, 0.04)]), None);
    }
}
