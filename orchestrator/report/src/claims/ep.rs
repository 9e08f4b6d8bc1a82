//! The EP measures of a trained evaluation (objective v3, docs/calibration.md v3.1): how much
//! the actor's EP_d varies within a trial and between starts, and its clusters (the paper's
//! Fig. 5), from the trajectories of `eval_trained.csv`.
//!
//! Clusters are found by DBSCAN (Ester et al. 1996; the `dbscan` crate) on every EP_d sample
//! of every trial in joint space (degrees), with a neighbourhood of [`CLUSTER_EPS_DEG`] and
//! [`CLUSTER_MIN_POINTS`] samples to a core point (as the crate counts them): dense regions
//! where the EPs dwell become clusters, the samples in transit between them noise.

use std::collections::BTreeMap;

use dbscan::Classification;
use serde::{Deserialize, Serialize};

use crate::runfolder::trajectory::Sample;

/// DBSCAN's neighbourhood, deg.
pub const CLUSTER_EPS_DEG: f64 = 3.0;
/// DBSCAN's samples to a core point.
pub const CLUSTER_MIN_POINTS: usize = 10;

/// The EP measures of one evaluation (in a sweep's `sweep-run.json` and a report's
/// `report.json`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct EpMeasures {
    /// RMS distance of EP_d from its trial mean, averaged over the trials, deg.
    pub within_trial_deg: f64,
    /// RMS distance of the trials' mean EP_d from the mean of those, deg.
    pub between_starts_deg: f64,
    /// DBSCAN clusters of all EP_d samples.
    pub clusters: usize,
    /// Share of the samples in the largest cluster.
    #[serde(rename = "largest_cluster_share")]
    pub largest_share: f64,
}

fn rms_about_mean(points: &[[f64; 2]]) -> f64 {
    if points.is_empty() {
        return f64::NAN;
    }
    let n = points.len() as f64;
    let m = points.iter().fold([0.0, 0.0], |a, p| [a[0] + p[0] / n, a[1] + p[1] / n]);
    (points.iter().map(|p| (p[0] - m[0]).powi(2) + (p[1] - m[1]).powi(2)).sum::<f64>() / n).sqrt()
}

/// The EP measures of the samples of an evaluation (EP_d in rad; samples without an EP are
/// skipped). `None` without any sample that has one.
pub fn measure(samples: &[Sample]) -> Option<EpMeasures> {
    let mut by_trial: BTreeMap<usize, Vec<[f64; 2]>> = BTreeMap::new();
    for s in samples.iter().filter(|s| s.epd.0.is_finite() && s.epd.1.is_finite()) {
        by_trial.entry(s.trial).or_default().push([s.epd.0.to_degrees(), s.epd.1.to_degrees()]);
    }
    if by_trial.is_empty() {
        return None;
    }
    let within = by_trial.values().map(|p| rms_about_mean(p)).sum::<f64>() / by_trial.len() as f64;
    let means: Vec<[f64; 2]> = by_trial
        .values()
        .map(|p| {
            let n = p.len() as f64;
            p.iter().fold([0.0, 0.0], |a, q| [a[0] + q[0] / n, a[1] + q[1] / n])
        })
        .collect();
    let all: Vec<Vec<f64>> = by_trial.values().flatten().map(|p| p.to_vec()).collect();
    let (clusters, largest) = clusters(&all);
    Some(EpMeasures {
        within_trial_deg: within,
        between_starts_deg: rms_about_mean(&means),
        clusters,
        largest_share: largest as f64 / all.len() as f64,
    })
}

/// (the number of DBSCAN clusters, the size of the largest) of points in degrees.
pub fn clusters(points: &Vec<Vec<f64>>) -> (usize, usize) {
    let mut size: BTreeMap<usize, usize> = BTreeMap::new();
    for c in dbscan::cluster(CLUSTER_EPS_DEG, CLUSTER_MIN_POINTS, points) {
        match c {
            Classification::Core(k) | Classification::Edge(k) => *size.entry(k).or_default() += 1,
            Classification::Noise => {}
        }
    }
    (size.len(), size.values().copied().max().unwrap_or(0))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(trial: usize, s_deg: f64, e_deg: f64) -> Sample {
        Sample {
            trial,
            start: (0.0, 0.0),
            time: 0.0,
            x: 0.0,
            y: 0.0,
            epd: (s_deg.to_radians(), e_deg.to_radians()),
            joints: (0.0, 0.0),
            handle_contact: false,
        }
    }

    /// Three dense blobs 20 deg apart and a sparse line of transit samples between them:
    /// three clusters, the line noise.
    #[test]
    fn three_blobs_are_three_clusters_and_transit_is_noise() {
        let mut pts = Vec::new();
        for (k, c) in [(10.0, 10.0), (30.0, 10.0), (30.0, 30.0)].iter().enumerate() {
            for i in 0..30 {
                let a = i as f64 * 0.7;
                pts.push(vec![c.0 + 1.2 * a.cos() * (i % 3) as f64 / 2.0, c.1 + 1.2 * a.sin() * (i % 3) as f64 / 2.0]);
            }
            let _ = k;
        }
        let n_blobs = pts.len();
        for i in 0..8 {
            pts.push(vec![12.0 + 2.2 * i as f64, 20.0]); // 2.2 deg apart, fewer than 10 in any 3 deg
        }
        let (n, largest) = clusters(&pts);
        assert_eq!((n, largest), (3, 30), "{pts:?}");
        assert_eq!(n_blobs, 90);
    }

    #[test]
    fn variability_within_and_between_trials() {
        // trial 0 dwells at (10, 10) and (14, 10): mean (12, 10), RMS 2; trial 1 at (20, 20)
        // with no spread. Between the means (12, 10) and (20, 20): RMS about their mean
        // = half their distance = sqrt(64 + 100) / 2.
        let s = [sample(0, 10.0, 10.0), sample(0, 14.0, 10.0), sample(1, 20.0, 20.0), sample(1, 20.0, 20.0)];
        let m = measure(&s).unwrap();
        assert!((m.within_trial_deg - 1.0).abs() < 1e-9, "{m:?}"); // (2 + 0) / 2
        assert!((m.between_starts_deg - 164f64.sqrt() / 2.0).abs() < 1e-9, "{m:?}");
        // samples without an EP are skipped; none at all is None
        let nan = Sample { epd: (f64::NAN, f64::NAN), ..sample(2, 0.0, 0.0) };
        assert_eq!(measure(&[s[0], s[1], s[2], s[3], nan]), Some(m));
        assert_eq!(measure(&[nan]), None);
    }
}
