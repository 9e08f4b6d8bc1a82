//! The key numbers of one run's report (report.json), also what a seed sweep aggregates.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::analysis::{Kinematics, Lead};
use crate::figures::Geometry;
use crate::runfolder::Condition;

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ReportNumbers {
    pub seed: u64,
    pub cycles: u64,
    /// By condition.
    pub conditions: BTreeMap<String, CondNumbers>,
    pub lead_shoulder: Option<Lead>,
    pub lead_elbow: Option<Lead>,
    /// Fig. 8 as the paper measures it: the delay of the joint's direction inversion
    /// after the EP's (s), see `analysis::inversion_lead`.
    pub inversion_lead_shoulder_s: Option<f64>,
    pub inversion_lead_elbow_s: Option<f64>,
    /// (ability, RMS spread of the fingertip around its mean, m)
    pub fig7_spread_m: Vec<(f64, f64)>,
    pub kinematics: Kinematics,
    /// `None`: the plant has no cup parameters.
    pub geometry: Option<Geometry>,
    /// Evaluation postures (of 64) touching the cup at the start.
    pub invalid_postures: u32,
    /// Arm-map cells (of 441, nearest unit) the Fig. 7 exploration visits at A = 0.1.
    #[serde(default)]
    pub fig7_cells_a01: Option<u32>,
    /// Arm-map cells the untrained evaluation visits, all trials together and per trial.
    #[serde(default)]
    pub untrained_cells: Option<u32>,
    #[serde(default)]
    pub untrained_cells_per_trial: Option<f64>,
    /// (trained handle touches with the ring-finger tip within 1 cm of the handle, touches).
    #[serde(default)]
    pub touches_tip_near_handle: Option<(u32, u32)>,
    /// Median distance of the ring-finger tip from the handle's surface at those touches, m.
    #[serde(default)]
    pub touch_tip_to_handle_median_m: Option<f64>,
    /// What the learner knows at each saved moment (`report::knowledge`).
    #[serde(default)]
    pub knowledge: BTreeMap<String, FieldNumbers>,
    /// The trained trial from 90/90 deg passes south of the cup before it touches the handle
    /// (`fig8::passes_south`; `None`: no such trial or no cup parameters).
    #[serde(default)]
    pub fig8_south: Option<bool>,
    /// The world check and the trained cup hits by kind of start (objective v3's C1, C2).
    #[serde(default)]
    pub world: Option<WorldNumbers>,
    /// The EP measures of the trained evaluation (`claims::ep`).
    #[serde(default)]
    pub ep: Option<crate::claims::ep::EpMeasures>,
    /// This run's measures by name (`claims::Measures`, the columns of a sweep's sweep.csv;
    /// the measured ones only).
    #[serde(default)]
    pub measures: BTreeMap<String, f64>,
}

/// The world check's counts ([`crate::world`], docs/calibration.md objective v3 C1) and the
/// trained evaluation's cup hits at the starts it classifies (C2).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WorldNumbers {
    pub c1: bool,
    pub c1_fails: Vec<String>,
    pub valid_starts: u32,
    pub forced_starts: u32,
    pub need_curve_starts: u32,
    /// Trained cup hits at forced starts and at starts that need a curve (`None`: no trained
    /// evaluation, or one on another grid).
    pub trained_hits_forced: Option<u32>,
    pub trained_hits_need_curve: Option<u32>,
}

impl WorldNumbers {
    /// The counts of `w`, and the cup hits of `trained` (its trials in the order of `w`'s
    /// starts, as the protocol runs them) at forced and need-curve starts.
    pub fn of(w: &crate::world::WorldFile, trained: Option<&Condition>) -> WorldNumbers {
        let k = w.count_at_starts(trained);
        WorldNumbers {
            c1: w.c1,
            c1_fails: w.c1_fails.clone(),
            valid_starts: w.valid_starts,
            forced_starts: w.forced_starts,
            need_curve_starts: w.need_curve_starts,
            trained_hits_forced: k.map(|k| k.hits_forced),
            trained_hits_need_curve: k.map(|k| k.hits_need_curve),
        }
    }
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct CondNumbers {
    pub mean_time_s: f64,
    pub cup_hits: u32,
    pub valid_postures: u32,
    pub timeouts: u32,
    pub ability: f64,
    pub at_cycle: u64,
    /// Which hand parts touched the handle in the reached trials, as the plant reports it
    /// (`handle_touch_part`); None when the plant does not.
    #[serde(default)]
    pub touches: Option<TouchCounts>,
}

/// The hand parts of a condition's handle touches (reached trials).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TouchCounts {
    /// Reached trials whose part the plant reported.
    pub reported: u32,
    /// Of them, touches with a finger's distal third (Fig. 6's "tip of the fingers").
    pub fingertip: u32,
    /// By part (`wrist`, `palm`, `index`, `middle`, `ring`, `little`).
    pub by_part: BTreeMap<String, u32>,
}

impl TouchCounts {
    /// The counts of a condition's trials; None without any reported part.
    pub fn of(c: &Condition) -> Option<TouchCounts> {
        let (fingertip, reported) = c.fingertip_touches()?;
        let mut by_part = BTreeMap::new();
        for t in &c.trials {
            if let (true, true, Some(p)) = (t.valid, t.reached, &t.touch_part) {
                *by_part.entry(p.clone()).or_insert(0) += 1;
            }
        }
        Some(TouchCounts { reported, fingertip, by_part })
    }
}

impl ReportNumbers {
    /// The evaluation numbers of a run (the figures add leads and spreads).
    pub fn new(
        seed: u64,
        cycles: u64,
        conds: &BTreeMap<String, Condition>,
        moments: &BTreeMap<String, (f64, u64)>,
        kinematics: Kinematics,
        geometry: Option<Geometry>,
    ) -> ReportNumbers {
        let mut n = ReportNumbers {
            seed,
            cycles,
            conditions: BTreeMap::new(),
            lead_shoulder: None,
            lead_elbow: None,
            inversion_lead_shoulder_s: None,
            inversion_lead_elbow_s: None,
            fig7_spread_m: Vec::new(),
            kinematics,
            geometry,
            invalid_postures: 0,
            fig7_cells_a01: None,
            untrained_cells: None,
            untrained_cells_per_trial: None,
            touches_tip_near_handle: None,
            touch_tip_to_handle_median_m: None,
            knowledge: BTreeMap::new(),
            fig8_south: None,
            world: None,
            ep: None,
            measures: BTreeMap::new(),
        };
        for (name, c) in conds {
            let (ability, at) = moments.get(name).copied().unwrap_or((f64::NAN, 0));
            n.conditions.insert(
                name.clone(),
                CondNumbers {
                    mean_time_s: c.mean_time_s,
                    cup_hits: c.cup_hits,
                    valid_postures: c.valid_postures,
                    timeouts: c.timeouts(),
                    ability,
                    at_cycle: at,
                    touches: TouchCounts::of(c),
                },
            );
            n.invalid_postures = c.trials.iter().filter(|t| !t.valid).count() as u32;
        }
        n
    }

    /// The mean time of a condition (NaN if it did not happen).
    pub fn time(&self, condition: &str) -> f64 {
        self.conditions.get(condition).map(|c| c.mean_time_s).unwrap_or(f64::NAN)
    }
}

/// The summary of one moment's field (report.json `knowledge`).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct FieldNumbers {
    /// Mean and standard deviation of EP_d over the postures, deg.
    pub ep_desired_mean_deg: [f64; 2],
    pub ep_desired_sd_deg: [f64; 2],
    /// The critic's value over the postures.
    pub value_min: f64,
    pub value_max: f64,
    /// The posture whose value is largest, deg.
    pub value_argmax_deg: [f64; 2],
    /// The plant started at the mean EP_d: fingertip (m), cup and handle contact.
    pub tip_at_mean_ep: [f64; 2],
    pub cup_at_mean_ep: bool,
    pub handle_at_mean_ep: bool,
    /// Of the points of the joint-space segment from the untrained mean EP_d to this one,
    /// how many start the plant on the cup (`None` for `before` itself).
    pub path_cup_points: Option<u32>,
}
