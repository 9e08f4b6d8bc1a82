//! [`Measures`]: what one run (or one screened world and seed) measured, by name. The
//! columns of `sweep.csv` are these names (a sweep of training runs: [`TRAIN_COLUMNS`], a
//! screen: [`SCREEN_COLUMNS`]), and everything that reads a run's numbers (the claims'
//! verdicts, the objective, the sweep's tables) reads them by field, never by position.

/// Declares the measures once: the struct's fields, their names and their descriptions.
macro_rules! measures {
    ($( $(#[doc = $doc:literal])* $name:ident ),* $(,)?) => {
        /// One run's measures (NaN: not measured). Counts are stored as numbers; flags as
        /// 1 or 0.
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub struct Measures {
            $( $(#[doc = $doc])* pub $name: f64, )*
        }

        impl Measures {
            /// Every measure's name, in declaration order.
            pub const NAMES: &'static [&'static str] = &[$(stringify!($name)),*];

            /// Nothing measured.
            pub fn none() -> Measures {
                Measures { $($name: f64::NAN),* }
            }

            /// Each measure from its name.
            pub fn from_fn(f: impl Fn(&'static str) -> f64) -> Measures {
                Measures { $($name: f(stringify!($name))),* }
            }

            /// The measure called `name` (`None`: no such measure).
            pub fn get(&self, name: &str) -> Option<f64> {
                match name {
                    $(stringify!($name) => Some(self.$name),)*
                    _ => None,
                }
            }

            /// The description of the measure called `name`.
            pub fn describe(name: &str) -> Option<&'static str> {
                match name {
                    $(stringify!($name) => Some(concat!($($doc),*).trim()),)*
                    _ => None,
                }
            }
        }
    };
}

measures! {
    /// untrained (before learning) mean time to reach, s (a timeout counts 6 s)
    before_s,
    /// mean time to reach after the third contact, s
    after_3_contacts_s,
    /// mean time to reach after training, s
    trained_s,
    /// untrained trials that timed out
    before_timeouts,
    /// untrained trials that hit the cup before the handle
    before_cup_hits,
    /// trained trials that hit the cup before the handle
    trained_cup_hits,
    /// trained trials that timed out
    trained_timeouts,
    /// valid evaluation starts (of 64)
    valid_postures,
    /// need-curve starts reached after training without touching the cup (learned detours)
    learned_detours,
    /// Fig. 8: inversion lead of the shoulder, s
    inversion_lead_shoulder_s,
    /// Fig. 8: inversion lead of the elbow, s
    inversion_lead_elbow_s,
    /// training trials
    trials,
    /// training trials that ended on the handle
    contacts,
    /// start postures drawn on the cup and drawn again
    invalid_draws,
    /// trained touches whose hand part the plant reported
    trained_touches_reported,
    /// trained touches made with a finger's distal third (Fig. 6)
    trained_fingertip_touches,
    /// C1 of objective v3 holds (1) or not (0)
    c1,
    /// valid starts with no cup-free path to the handle
    forced_starts,
    /// valid starts with no cup-free straight joint-space line to the handle
    need_curve_starts,
    /// trained cup hits at forced starts
    trained_hits_forced,
    /// trained cup hits at need-curve starts
    trained_hits_need_curve,
    /// the straight segment in the plane from the hand at 90/90 deg to the handle crosses the cup
    segment_crosses_cup,
    /// 90/90 deg needs a curve: no straight joint-space line from it to the handle is cup-free
    needs_curve_9090,
    /// the straight joint-space line from 90/90 deg to the aim is cup-free
    aim_cup_free,
    /// that line's fingertip passes south of the cup
    aim_south,
    /// both Fig. 8 inversion leads within 0.03-0.15 s
    fig8_leads_in_range,
    /// the trained trial from 90/90 deg passes south of the cup
    fig8_south,
    /// arm-map cells the Fig. 7 exploration visits at A = 0.1 (of 441)
    fig7_cells_a01,
    /// arm-map cells the Fig. 7 exploration visits at A = 0.9
    fig7_cells_a09,
    /// Fig. 7's RMS fingertip spread at A = 0.9 over A = 0.1's
    fig7_spread_ratio,
    /// the time after 3 contacts is below the untrained time
    after_3_below_before,
    /// EP variability: RMS distance of EP_d from its trial mean within trained trials, deg
    ep_within_trial_deg,
    /// EP variability: RMS distance of the trained trials' mean EP_d from their mean, deg
    ep_between_starts_deg,
    /// Fig. 5: EP_d clusters of the trained trials (DBSCAN, 3 deg, 10 samples)
    ep_clusters,
    /// Fig. 5: share of the EP_d samples in the largest cluster
    ep_largest_cluster_share,
    /// wall time of the run, s
    wall_s,
}

/// The columns of a training sweep's `sweep.csv`, in order.
pub const TRAIN_COLUMNS: &[&str] = &[
    "before_s",
    "after_3_contacts_s",
    "trained_s",
    "before_timeouts",
    "trained_cup_hits",
    "trained_timeouts",
    "valid_postures",
    "learned_detours",
    "inversion_lead_shoulder_s",
    "inversion_lead_elbow_s",
    "trials",
    "contacts",
    "invalid_draws",
    "trained_touches_reported",
    "trained_fingertip_touches",
    "c1",
    "forced_starts",
    "need_curve_starts",
    "trained_hits_forced",
    "trained_hits_need_curve",
    "segment_crosses_cup",
    "needs_curve_9090",
    "aim_cup_free",
    "aim_south",
    "fig8_leads_in_range",
    "fig8_south",
    "fig7_cells_a01",
    "fig7_spread_ratio",
    "after_3_below_before",
    "ep_within_trial_deg",
    "ep_between_starts_deg",
    "ep_clusters",
    "ep_largest_cluster_share",
    "wall_s",
];

/// The columns of a screen's `sweep.csv` (no training: docs/calibration.md v3.2), in order.
pub const SCREEN_COLUMNS: &[&str] = &[
    "before_s",
    "before_timeouts",
    "before_cup_hits",
    "valid_postures",
    "c1",
    "forced_starts",
    "need_curve_starts",
    "segment_crosses_cup",
    "needs_curve_9090",
    "aim_cup_free",
    "aim_south",
    "fig7_cells_a01",
    "fig7_cells_a09",
    "fig7_spread_ratio",
    "wall_s",
];

use std::collections::BTreeMap;

use super::ep::EpMeasures;
use crate::runfolder::{Condition, Summary};
use reach_protocol::paper::FIG7_ABILITIES;
use reach_protocol::world::WorldFile;

/// What a trained run's measures are made of: its evaluations, its summary, its setting's
/// world check and the co-simulations of its trained learner (Figs. 7 and 8) and the EP
/// measures. The sweep (from the run's files) and the report (from its own
/// co-simulations) both build a run's [`Measures`] from these with [`of_run`].
#[derive(Debug, Clone, Copy)]
pub struct RunFacts<'a> {
    /// The evaluation conditions that happened, by name.
    pub conditions: &'a BTreeMap<String, Condition>,
    pub summary: Option<&'a Summary>,
    pub world: Option<&'a WorldFile>,
    /// Fig. 8's inversion leads (shoulder, elbow), s.
    pub leads: [Option<f64>; 2],
    /// The Fig. 8 trial passes south of the cup.
    pub south: Option<bool>,
    /// Fig. 7's arm-map cells at A = 0.1.
    pub fig7_cells_a01: Option<u32>,
    /// Fig. 7's RMS spread at A = 0.1, 0.3, 0.6, 0.9, m.
    pub fig7_spread_m: &'a [f64],
    pub ep: Option<EpMeasures>,
}

fn nan_or<T: Into<f64>>(x: Option<T>) -> f64 {
    x.map(Into::into).unwrap_or(f64::NAN)
}

/// 1 or 0.
pub fn flag(b: bool) -> f64 {
    if b {
        1.0
    } else {
        0.0
    }
}

/// The world check's counts into `m`, and the trained hits and learned detours at the
/// starts it classifies when `trained` has one trial per start (in the world's order).
pub fn world_measures(m: &mut Measures, w: &WorldFile, trained: Option<&Condition>) {
    m.c1 = flag(w.c1);
    m.forced_starts = w.forced_starts as f64;
    m.need_curve_starts = w.need_curve_starts as f64;
    m.segment_crosses_cup = flag(w.segment_crosses_cup);
    m.needs_curve_9090 = flag(w.start_90_90.needs_curve);
    m.aim_cup_free = nan_or(w.aim_line.map(|l| flag(l.cup_free)));
    m.aim_south = nan_or(w.aim_line.map(|l| flag(l.south)));
    if let Some(k) = w.count_at_starts(trained) {
        m.trained_hits_forced = k.hits_forced as f64;
        m.trained_hits_need_curve = k.hits_need_curve as f64;
        m.learned_detours = k.learned_detours as f64;
    }
}

/// The measures of a trained run (wall time aside).
pub fn of_run(f: &RunFacts) -> Measures {
    let mut m = Measures::none();
    let cond = |c: &str| f.conditions.get(c);
    let t = |c: &str| nan_or(cond(c).map(|c| c.mean_time_s));
    m.before_s = t("before");
    m.after_3_contacts_s = t("after_3_contacts");
    m.trained_s = t("trained");
    m.before_timeouts = nan_or(cond("before").map(|c| c.timeouts()));
    m.before_cup_hits = nan_or(cond("before").map(|c| c.cup_hits));
    m.trained_cup_hits = nan_or(cond("trained").map(|c| c.cup_hits));
    m.trained_timeouts = nan_or(cond("trained").map(|c| c.timeouts()));
    m.valid_postures = nan_or(cond("trained").map(|c| c.valid_postures));
    m.inversion_lead_shoulder_s = nan_or(f.leads[0]);
    m.inversion_lead_elbow_s = nan_or(f.leads[1]);
    if let Some(s) = f.summary {
        m.trials = s.trials as f64;
        m.contacts = s.contacts as f64;
        m.invalid_draws = s.invalid_draws as f64;
    }
    let touches = cond("trained").and_then(|c| c.fingertip_touches());
    m.trained_touches_reported = nan_or(touches.map(|t| t.1));
    m.trained_fingertip_touches = nan_or(touches.map(|t| t.0));
    if let Some(w) = f.world {
        world_measures(&mut m, w, cond("trained"));
    }
    m.fig8_leads_in_range = flag(super::leads_in_range(f.leads[0], f.leads[1]));
    m.fig8_south = nan_or(f.south.map(flag));
    m.fig7_cells_a01 = nan_or(f.fig7_cells_a01);
    if f.fig7_spread_m.len() == FIG7_ABILITIES.len() {
        let pairs: Vec<(f64, f64)> = FIG7_ABILITIES.iter().copied().zip(f.fig7_spread_m.iter().copied()).collect();
        m.fig7_spread_ratio = nan_or(super::spread_ratio(&pairs));
    }
    if m.before_s.is_finite() && m.after_3_contacts_s.is_finite() {
        m.after_3_below_before = flag(m.after_3_contacts_s < m.before_s);
    }
    if let Some(e) = f.ep {
        m.ep_within_trial_deg = e.within_trial_deg;
        m.ep_between_starts_deg = e.between_starts_deg;
        m.ep_clusters = e.clusters as f64;
        m.ep_largest_cluster_share = e.largest_share;
    }
    m
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_column_is_a_measure_with_a_description_once() {
        for cols in [TRAIN_COLUMNS, SCREEN_COLUMNS] {
            for (k, c) in cols.iter().enumerate() {
                assert!(Measures::NAMES.contains(c), "{c}");
                assert!(!Measures::describe(c).unwrap().is_empty(), "{c}");
                assert!(!cols[..k].contains(c), "{c} twice");
            }
        }
        assert_eq!(Measures::none().get("nope"), None);
    }

    #[test]
    fn get_reads_the_field_of_that_name() {
        let m = Measures { trained_s: 0.5, learned_detours: 7.0, ..Measures::none() };
        assert_eq!(m.get("trained_s"), Some(0.5));
        assert_eq!(m.get("learned_detours"), Some(7.0));
        assert!(m.get("before_s").unwrap().is_nan());
        assert_eq!(Measures::describe("trained_s"), Some("mean time to reach after training, s"));
    }
}
