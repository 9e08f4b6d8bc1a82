//! Numbers behind the report: the EP lead (time shift), smoothing, spread, mean and
//! 95% confidence intervals, and the planar forward kinematics used to draw postures.
//!
//! Nothing here talks to an FMU; the kinematics are calibrated through FMI by the
//! report (link lengths from the plant's parameters, the hand offset from its
//! `fingertip_*` outputs at a known posture).

use serde::{Deserialize, Serialize};

/// The result of [`lead_time`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Lead {
    /// Shift in samples: the change of `leader` at sample t shows in `follower` at t + shift.
    pub shift: i64,
    /// Shift in seconds (shift x dt).
    pub seconds: f64,
    /// Pearson correlation of the two velocity signals at that shift.
    pub correlation: f64,
}

/// Pearson correlation of two equally long slices (None if either is constant).
pub fn pearson(a: &[f64], b: &[f64]) -> Option<f64> {
    let n = a.len().min(b.len());
    if n < 3 {
        return None;
    }
    let ma = a[..n].iter().sum::<f64>() / n as f64;
    let mb = b[..n].iter().sum::<f64>() / n as f64;
    let (mut sab, mut saa, mut sbb) = (0.0, 0.0, 0.0);
    for i in 0..n {
        let (x, y) = (a[i] - ma, b[i] - mb);
        sab += x * y;
        saa += x * x;
        sbb += y * y;
    }
    if saa <= 0.0 || sbb <= 0.0 {
        return None;
    }
    Some(sab / (saa * sbb).sqrt())
}

/// How long `follower` lags behind `leader` (both sampled every `dt`): the shift
/// tau in [-max_shift, max_shift] samples that maximises the correlation of the
/// first differences (velocities) leader'(t) and follower'(t + tau). Differences are
/// used because a joint and its EP share the trend of the movement, which would
/// dominate a correlation of the raw angles. Positive: the leader leads.
/// None if the signals are too short or constant.
pub fn lead_time(leader: &[f64], follower: &[f64], dt: f64, max_shift: usize) -> Option<Lead> {
    let n = leader.len().min(follower.len());
    if n < 4 {
        return None;
    }
    let d = |s: &[f64]| -> Vec<f64> { s[..n].windows(2).map(|w| w[1] - w[0]).collect() };
    let (a, b) = (d(leader), d(follower));
    let m = a.len();
    let max_shift = max_shift.min(m.saturating_sub(3));
    let mut best: Option<Lead> = None;
    for tau in -(max_shift as i64)..=(max_shift as i64) {
        // pairs a[t], b[t + tau]
        let (a0, b0) = if tau >= 0 { (0usize, tau as usize) } else { ((-tau) as usize, 0usize) };
        let len = m - a0.max(b0);
        if len < 3 {
            continue;
        }
        if let Some(r) = pearson(&a[a0..a0 + len], &b[b0..b0 + len]) {
            if best.is_none_or(|x| r > x.correlation) {
                best = Some(Lead { shift: tau, seconds: tau as f64 * dt, correlation: r });
            }
        }
    }
    best
}

/// A turning point of a signal: index, +1 for a maximum / -1 for a minimum, and the
/// swing that confirmed it (how far the signal moved back afterwards).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TurningPoint {
    pub index: usize,
    pub kind: i8,
    pub swing: f64,
}

/// Turning points (direction inversions) of `x`, ignoring wiggles smaller than
/// `min_swing`: a zig-zag filter. A running extreme becomes a turning point once the
/// signal has moved back from it by at least `min_swing` (the end of the signal counts).
pub fn turning_points(x: &[f64], min_swing: f64) -> Vec<TurningPoint> {
    let mut out = Vec::new();
    if x.len() < 3 {
        return out;
    }
    // direction: +1 rising (tracking a maximum), -1 falling, 0 undecided
    let mut dir = 0i8;
    let mut ext = 0usize;
    for k in 1..x.len() {
        match dir {
            0 => {
                if x[k] - x[0] >= min_swing {
                    dir = 1;
                    ext = k;
                } else if x[0] - x[k] >= min_swing {
                    dir = -1;
                    ext = k;
                }
            }
            1 => {
                if x[k] >= x[ext] {
                    ext = k;
                } else if x[ext] - x[k] >= min_swing {
                    out.push(TurningPoint { index: ext, kind: 1, swing: 0.0 });
                    dir = -1;
                    ext = k;
                }
            }
            _ => {
                if x[k] <= x[ext] {
                    ext = k;
                } else if x[k] - x[ext] >= min_swing {
                    out.push(TurningPoint { index: ext, kind: -1, swing: 0.0 });
                    dir = 1;
                    ext = k;
                }
            }
        }
    }
    // swing: the move back to the next turning point (or the end)
    for i in 0..out.len() {
        let a = x[out[i].index];
        let seg_end = out.get(i + 1).map(|t| t.index).unwrap_or(x.len() - 1);
        let seg = &x[out[i].index..=seg_end];
        out[i].swing = if out[i].kind > 0 {
            a - seg.iter().cloned().fold(f64::INFINITY, f64::min)
        } else {
            seg.iter().cloned().fold(f64::NEG_INFINITY, f64::max) - a
        };
    }
    out
}

/// The paper's Fig. 8 measure: how much later the follower inverts its direction than
/// the leader. The leader's turning points are taken by decreasing swing; for each, the
/// follower's first turning point of the same kind at most `max_shift` samples later
/// (not earlier) is looked for; the first match gives the lead (seconds, >= 0).
pub fn inversion_lead(leader: &[f64], follower: &[f64], dt: f64, min_swing: f64, max_shift: usize) -> Option<f64> {
    let mut tl = turning_points(leader, min_swing);
    let tf = turning_points(follower, min_swing);
    tl.sort_by(|a, b| b.swing.total_cmp(&a.swing));
    for l in &tl {
        if let Some(f) = tf.iter().find(|f| f.kind == l.kind && f.index >= l.index && f.index - l.index <= max_shift) {
            return Some((f.index - l.index) as f64 * dt);
        }
    }
    None
}

/// Centred moving average over `window` samples (shorter at the ends).
pub fn moving_average(x: &[f64], window: usize) -> Vec<f64> {
    let w = window.max(1);
    let half = w / 2;
    let mut pre = Vec::with_capacity(x.len() + 1);
    pre.push(0.0);
    for v in x {
        pre.push(pre.last().unwrap() + v);
    }
    (0..x.len())
        .map(|i| {
            let lo = i.saturating_sub(half);
            let hi = (i + w - half).min(x.len());
            (pre[hi] - pre[lo]) / (hi - lo) as f64
        })
        .collect()
}

/// Root-mean-square distance of 2-D points from their centroid.
pub fn rms_spread(points: &[(f64, f64)]) -> f64 {
    if points.is_empty() {
        return f64::NAN;
    }
    let n = points.len() as f64;
    let cx = points.iter().map(|p| p.0).sum::<f64>() / n;
    let cy = points.iter().map(|p| p.1).sum::<f64>() / n;
    (points.iter().map(|p| (p.0 - cx).powi(2) + (p.1 - cy).powi(2)).sum::<f64>() / n).sqrt()
}

/// Student's t quantile t_{0.975, df} (two-sided 95%).
pub fn t975(df: usize) -> f64 {
    const T: [f64; 30] = [
        12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179, 2.160, 2.145, 2.131,
        2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064, 2.060, 2.056, 2.052, 2.048, 2.045, 2.042,
    ];
    match df {
        0 => f64::NAN,
        1..=30 => T[df - 1],
        31..=60 => 2.000 + (2.042 - 2.000) * (60 - df) as f64 / 30.0,
        61..=120 => 1.980 + (2.000 - 1.980) * (120 - df) as f64 / 60.0,
        _ => 1.960,
    }
}

/// Mean, sample standard deviation and 95% confidence interval (t distribution).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MeanCi {
    pub n: usize,
    pub mean: f64,
    pub sd: f64,
    /// Half-width of the 95% interval (NaN for n < 2).
    pub half_width: f64,
    pub lo: f64,
    pub hi: f64,
}

pub fn mean_ci(x: &[f64]) -> MeanCi {
    let v: Vec<f64> = x.iter().copied().filter(|v| v.is_finite()).collect();
    let n = v.len();
    let mean = if n == 0 { f64::NAN } else { v.iter().sum::<f64>() / n as f64 };
    let sd = if n < 2 { f64::NAN } else { (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt() };
    let hw = if n < 2 { f64::NAN } else { t975(n - 1) * sd / (n as f64).sqrt() };
    MeanCi { n, mean, sd, half_width: hw, lo: mean - hw, hi: mean + hw }
}

/// Planar kinematics of the arm's ring-finger tip: shoulder at the origin,
/// tip = M (L1 (cos s, sin s) + R(s + e) (a, b)), where (a, b) is the tip in the
/// forearm's frame (forearm length plus the hand, and the ring finger's side offset) and
/// M mirrors x for a left arm.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Kinematics {
    pub upper_arm_length: f64,
    /// The tip in the forearm frame (x along the forearm, y to its left), m.
    pub tip_offset: (f64, f64),
    /// A left arm: x mirrored (shoulder angle 0 along -x).
    #[serde(default)]
    pub mirrored: bool,
}

impl Kinematics {
    /// From the tip measured at (s, e) = (0, 0), which is (L1 + a, b), and at (0, 90 deg),
    /// which is (L1 - b, a).
    /// A left arm shows as a negative x at (0, 0) and is measured in its mirrored frame.
    pub fn from_tips(tip_0_0: (f64, f64), tip_0_90: (f64, f64)) -> Kinematics {
        Kinematics::from_tips_side(tip_0_0, tip_0_90, Kinematics::side_of(tip_0_0))
    }
    /// The side the tip at (0, 0) shows: a left (mirrored) arm's is at negative x.
    pub fn side_of(tip_0_0: (f64, f64)) -> bool {
        tip_0_0.0 < 0.0
    }
    /// [`Kinematics::from_tips`] for an arm whose side is known (e.g. the plant's declared
    /// `mirror` parameter).
    pub fn from_tips_side(tip_0_0: (f64, f64), tip_0_90: (f64, f64), mirrored: bool) -> Kinematics {
        let m = if mirrored { -1.0 } else { 1.0 };
        let b = tip_0_0.1;
        let a = tip_0_90.1;
        Kinematics { upper_arm_length: m * tip_0_90.0 + b, tip_offset: (a, b), mirrored }
    }
    fn world(&self, p: (f64, f64)) -> (f64, f64) {
        if self.mirrored {
            (-p.0, p.1)
        } else {
            p
        }
    }
    pub fn elbow(&self, s: f64) -> (f64, f64) {
        self.world((self.upper_arm_length * s.cos(), self.upper_arm_length * s.sin()))
    }
    /// The point `d` along the forearm's axis from the elbow (the wrist at d = the
    /// forearm's length).
    pub fn along_forearm(&self, s: f64, e: f64, d: f64) -> (f64, f64) {
        let l = self.upper_arm_length;
        self.world((l * s.cos() + d * (s + e).cos(), l * s.sin() + d * (s + e).sin()))
    }
    pub fn tip(&self, s: f64, e: f64) -> (f64, f64) {
        let l = self.upper_arm_length;
        let (c, si) = ((s + e).cos(), (s + e).sin());
        let (a, b) = self.tip_offset;
        self.world((l * s.cos() + c * a - si * b, l * s.sin() + si * a + c * b))
    }
    /// The edge of the working space: the tip along the border of the joint-range
    /// rectangle (a closed polyline).
    pub fn workspace_edge(&self, sr: (f64, f64), er: (f64, f64), n: usize) -> Vec<(f64, f64)> {
        let n = n.max(2);
        let lerp = |r: (f64, f64), k: usize| r.0 + (r.1 - r.0) * k as f64 / n as f64;
        let mut pts = Vec::with_capacity(4 * n + 1);
        for k in 0..n {
            pts.push(self.tip(lerp(sr, k), er.0));
        }
        for k in 0..n {
            pts.push(self.tip(sr.1, lerp(er, k)));
        }
        for k in (1..=n).rev() {
            pts.push(self.tip(lerp(sr, k), er.1));
        }
        for k in (1..=n).rev() {
            pts.push(self.tip(sr.0, lerp(er, k)));
        }
        pts.push(pts[0]);
        pts
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lead_of_a_delayed_copy() {
        // follower = leader delayed by 7 samples, through a smooth curved movement
        let dt = 0.01;
        let f = |t: f64| (3.0 * t).sin() + 0.5 * (7.3 * t).sin() + 0.2 * t;
        let leader: Vec<f64> = (0..300).map(|k| f(k as f64 * dt)).collect();
        let follower: Vec<f64> = (0..300).map(|k| f((k as f64 - 7.0) * dt)).collect();
        let l = lead_time(&leader, &follower, dt, 40).unwrap();
        assert_eq!(l.shift, 7);
        assert!((l.seconds - 0.07).abs() < 1e-12);
        assert!(l.correlation > 0.999);
        // and the other way round: a negative lead
        let l = lead_time(&follower, &leader, dt, 40).unwrap();
        assert_eq!(l.shift, -7);
    }

    #[test]
    fn lead_of_a_lagging_first_order_follower() {
        // a PD-like follower: y' = (x - y) / T lags by about T for a slow input
        let dt = 0.01;
        let x: Vec<f64> = (0..400).map(|k| (2.0 * k as f64 * dt).sin()).collect();
        let mut y = vec![0.0; x.len()];
        for k in 1..x.len() {
            y[k] = y[k - 1] + dt / 0.05 * (x[k - 1] - y[k - 1]);
        }
        let l = lead_time(&x, &y, dt, 30).unwrap();
        assert!(l.shift >= 4 && l.shift <= 7, "{l:?}");
    }

    #[test]
    fn inversion_lead_of_a_delayed_reversal() {
        // the EP rises, inverts at sample 40 and falls; the joint follows 9 samples later
        let ep: Vec<f64> = (0..80).map(|k| if k <= 40 { k as f64 } else { 80.0 - k as f64 }).collect();
        let joint: Vec<f64> =
            (0..80).map(|k| if k <= 49 { 0.8 * k as f64 } else { 0.8 * 49.0 - 0.5 * (k - 49) as f64 }).collect();
        let tp = turning_points(&ep, 2.0);
        assert_eq!(tp.len(), 1);
        assert_eq!((tp[0].index, tp[0].kind), (40, 1));
        let l = inversion_lead(&ep, &joint, 0.01, 2.0, 30).unwrap();
        assert!((l - 0.09).abs() < 1e-12, "{l}");
        // small wiggles are ignored; no inversion in the follower: no lead
        let wiggle: Vec<f64> = (0..80).map(|k| k as f64 + if k % 2 == 0 { 0.5 } else { 0.0 }).collect();
        assert!(turning_points(&wiggle, 2.0).is_empty());
        assert!(inversion_lead(&ep, &wiggle, 0.01, 2.0, 30).is_none());
    }

    #[test]
    fn lead_rejects_constant_signals() {
        assert!(lead_time(&[1.0; 50], &[2.0; 50], 0.01, 10).is_none());
        assert!(lead_time(&[1.0, 2.0], &[2.0, 3.0], 0.01, 10).is_none());
    }

    #[test]
    fn ci_and_smoothing() {
        let c = mean_ci(&[1.0, 2.0, 3.0]);
        assert_eq!(c.n, 3);
        assert!((c.mean - 2.0).abs() < 1e-12);
        assert!((c.sd - 1.0).abs() < 1e-12);
        assert!((c.half_width - 4.303 / 3f64.sqrt()).abs() < 1e-9);
        assert!(mean_ci(&[1.0]).half_width.is_nan());
        let m = moving_average(&[0.0, 0.0, 3.0, 0.0, 0.0], 3);
        assert_eq!(m, vec![0.0, 1.0, 1.0, 1.0, 0.0]);
        assert!((rms_spread(&[(1.0, 0.0), (-1.0, 0.0)]) - 1.0).abs() < 1e-12);
    }

    #[test]
    fn kinematics_from_two_measured_tips() {
        // An arm with L1 = 0.15 and the tip 0.28 along / 0.01 to the right of the forearm.
        let truth = Kinematics { upper_arm_length: 0.15, tip_offset: (0.28, -0.01), mirrored: false };
        let (t0, t1) = (truth.tip(0.0, 0.0), truth.tip(0.0, std::f64::consts::FRAC_PI_2));
        // by hand: (0.15 + 0.28, -0.01) and (0.15 + 0.01, 0.28)
        assert!((t0.0 - 0.43).abs() < 1e-15 && (t0.1 + 0.01).abs() < 1e-15);
        assert!((t1.0 - 0.16).abs() < 1e-15 && (t1.1 - 0.28).abs() < 1e-15);
        let k = Kinematics::from_tips(t0, t1);
        assert!((k.upper_arm_length - 0.15).abs() < 1e-15);
        assert!((k.tip_offset.0 - 0.28).abs() < 1e-15 && (k.tip_offset.1 + 0.01).abs() < 1e-15);
        let (x, y) = k.tip(std::f64::consts::FRAC_PI_2, 0.0);
        assert!((x - 0.01).abs() < 1e-12 && (y - 0.43).abs() < 1e-12);
        let (wx, wy) = k.along_forearm(0.0, std::f64::consts::FRAC_PI_2, 0.13);
        assert!((wx - 0.15).abs() < 1e-12 && (wy - 0.13).abs() < 1e-12);
        let edge = k.workspace_edge((0.0, 3.0), (0.0, 2.7), 10);
        assert_eq!(edge.first(), edge.last());
        // a left arm: every point mirrored in x, recognised from its measured tips
        let left = Kinematics { mirrored: true, ..truth };
        let (m0, m1) = (left.tip(0.0, 0.0), left.tip(0.0, std::f64::consts::FRAC_PI_2));
        assert!((m0.0 + 0.43).abs() < 1e-15 && (m0.1 + 0.01).abs() < 1e-15);
        let km = Kinematics::from_tips(m0, m1);
        assert!(km.mirrored && (km.upper_arm_length - 0.15).abs() < 1e-15);
        let (s, e) = (1.1, 0.7);
        assert!(
            (km.tip(s, e).0 + truth.tip(s, e).0).abs() < 1e-12 && (km.tip(s, e).1 - truth.tip(s, e).1).abs() < 1e-12
        );
        assert!((km.along_forearm(s, e, 0.1).0 + truth.along_forearm(s, e, 0.1).0).abs() < 1e-12);
        // the declared side gives the same model; a wrong declaration is visible at a third
        // posture (the report's check residual)
        let kd = Kinematics::from_tips_side(m0, m1, true);
        assert!((kd.tip(s, e).0 - km.tip(s, e).0).abs() < 1e-15 && (kd.upper_arm_length - 0.15).abs() < 1e-15);
        let wrong = Kinematics::from_tips_side(m0, m1, false);
        let miss = (wrong.tip(s, e).0 - left.tip(s, e).0).hypot(wrong.tip(s, e).1 - left.tip(s, e).1);
        assert!(miss > 0.1, "{miss}");
    }
}
