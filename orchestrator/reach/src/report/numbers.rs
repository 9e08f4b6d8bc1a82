//! The key numbers of one run's report (report.json), also what a seed sweep aggregates.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use super::knowledge::FieldNumbers;
use super::paper::PAPER_TIMES;
use crate::analysis::{self, Kinematics, Lead, MeanCi};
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

    /// The share of fingertip touches.
    pub fn fingertip_share(&self) -> f64 {
        if self.reported == 0 {
            f64::NAN
        } else {
            self.fingertip as f64 / self.reported as f64
        }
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

/// Mean and 95 % CI over seeds of each condition's time and cup hits.
pub fn ci_rows(per_seed: &[ReportNumbers]) -> Vec<(String, MeanCi, MeanCi)> {
    let mut out = Vec::new();
    for (name, _) in PAPER_TIMES {
        let times: Vec<f64> = per_seed.iter().map(|r| r.time(name)).collect();
        let hits: Vec<f64> =
            per_seed.iter().map(|r| r.conditions.get(name).map(|c| c.cup_hits as f64).unwrap_or(f64::NAN)).collect();
        out.push((name.to_owned(), analysis::mean_ci(&times), analysis::mean_ci(&hits)));
    }
    out
}
