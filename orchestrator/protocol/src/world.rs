//! The world check's measurement (docs/calibration.md, objective v3, C1): what a plant's world
//! is, computed through FMI without training; the verdict, whether it is the paper's, is the
//! claims' (`reach_report::claims::c1_fails`, applied by `reach_report::world::check`). The plant is initialized at every posture
//! of a grid over the joint space and its `cup_contact` / `handle_contact` read right after
//! initialization; from that map:
//!
//! - *handle postures*: the hand on the handle and the arm off the cup;
//! - *forced* starts: valid evaluation starts with no cup-free joint-space path (grid cells
//!   joined by edges, 4-neighbourhood) to a handle posture: every way to the handle goes
//!   through the cup, at any speed;
//! - starts that *need a curve*: no straight joint-space line from them to any handle posture
//!   stays off the cup (the line sampled every half cell);
//! - the hand (ring-finger tip) at 90/90 deg left of the cup's left edge, the handle's centre
//!   right of the cup's axis, the straight segment in the plane between them across the cup
//!   (the paper: the hand "cannot reach the handle along a straight line"); 90/90 deg a valid
//!   start with a cup-free path;
//! - the straight joint-space line from 90/90 deg to the *aim*, the handle posture nearest the
//!   handle postures' mean (what a learner that reaches straight to about one posture does,
//!   docs/calibration.md v3.0): whether it stays off the cup and passes south of it.
//!
//! `reach world` prints it and writes `world.json` and `world.png`; `reach sweep` writes one
//! per setting and adds its counts to every row; the trainer reads it to refuse a cup place
//! ([`crate::protocol::places::check_region`]).

use std::collections::VecDeque;
use std::path::Path;

use anyhow::Result;
use serde::{Deserialize, Serialize};

use crate::geometry::Geometry;
use crate::protocol::probes;
use crate::protocol::{Ranges, Rig, GRID};
use crate::runfolder::{read_json, Condition, EvalTrial};

/// The file of a world check.
pub const WORLD_FILE: &str = "world.json";
/// The default grid resolution, deg.
pub const RESOLUTION_DEG: f64 = 1.0;
/// Samples of the straight joint-space line from 90/90 deg to the aim.
const AIM_SAMPLES: usize = 64;

/// One evaluation start, classified.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Start {
    pub shoulder_deg: f64,
    pub elbow_deg: f64,
    /// No contact right after initialization (the protocol runs it).
    pub valid: bool,
    /// No cup-free path to a handle posture.
    pub forced: bool,
    /// No cup-free straight line to a handle posture.
    pub needs_curve: bool,
}

/// The straight joint-space line from 90/90 deg to the aim (see the module's doc).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct AimLine {
    /// The aim: the handle posture nearest the handle postures' mean, deg.
    pub aim_deg: [f64; 2],
    /// No posture of the line touches the cup (sampled every half cell, as `needs_curve`).
    pub cup_free: bool,
    /// The ring-finger tip along the line passes south of the cup (below its lowest point
    /// while within its x-range), as Fig. 8's trial must.
    pub south: bool,
}

/// world.json.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct WorldFile {
    pub resolution_deg: f64,
    /// Grid cells (shoulder x elbow) and how many touch the cup, the handle without the cup.
    pub cells: [usize; 2],
    pub cup_cells: usize,
    pub handle_cells: usize,
    /// `None`: the plant has no cup parameters (then only the map is known).
    pub geometry: Option<Geometry>,
    /// The ring-finger tip at 90/90 deg, m.
    pub tip_90_90: [f64; 2],
    pub hand_left_of_cup: bool,
    pub handle_right_of_cup: bool,
    /// The straight segment in the plane from the hand at 90/90 deg to the handle's centre
    /// crosses the cup (absent in world files before objective v3).
    #[serde(default)]
    pub segment_crosses_cup: bool,
    /// The straight joint-space line from 90/90 deg to the aim (`None`: no handle posture,
    /// or a world file before objective v3).
    #[serde(default)]
    pub aim_line: Option<AimLine>,
    /// The 64 evaluation starts, in grid order.
    pub starts: Vec<Start>,
    pub valid_starts: u32,
    pub forced_starts: u32,
    pub need_curve_starts: u32,
    /// 90/90 deg as a start.
    pub start_90_90: Start,
    /// C1 (objective v3: docs/calibration.md v3.1) holds: the claims' verdict, false (and
    /// `c1_fails` empty) in a file that [`measure`] alone made.
    pub c1: bool,
    /// What fails, when it does not.
    pub c1_fails: Vec<String>,
    /// The map's cells for the figure: (shoulder0, elbow0, shoulder1, elbow1 deg, kind: 0 on
    /// the cup, 1 on the handle, 2 cut off from the handle); not in world.json.
    #[serde(skip)]
    pub map: Vec<(f64, f64, f64, f64, u8)>,
}

/// A trained evaluation's trials counted by the kind of start the world check found
/// (objective v3's C2 and C2d): the one count the report and the sweep read.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StartCounts {
    /// Cup hits at starts where every path to the handle crosses the cup.
    pub hits_forced: u32,
    /// Cup hits at starts whose straight joint-space segment crosses the cup.
    pub hits_need_curve: u32,
    /// Need-curve starts reached without a cup hit (learned detours).
    pub learned_detours: u32,
}

impl WorldFile {
    /// The trials of `trained` (in the order of this check's starts, as the protocol runs
    /// them) counted by kind of start; `None` without a condition or when its trials are not
    /// this check's starts. Invalid trials count nowhere.
    pub fn count_at_starts(&self, trained: Option<&Condition>) -> Option<StartCounts> {
        let c = trained.filter(|c| c.trials.len() == self.starts.len())?;
        let count = |f: &dyn Fn(&EvalTrial, &Start) -> bool| {
            c.trials.iter().zip(&self.starts).filter(|(t, s)| t.valid && f(t, s)).count() as u32
        };
        Some(StartCounts {
            hits_forced: count(&|t, s| t.cup_hit && s.forced),
            hits_need_curve: count(&|t, s| t.cup_hit && s.needs_curve),
            learned_detours: count(&|t, s| t.reached && !t.cup_hit && s.needs_curve),
        })
    }

    pub fn read(dir: &Path) -> Result<WorldFile> {
        read_json(&dir.join(WORLD_FILE))
    }
}

/// The contact map of the joint space.
struct Map {
    ranges: Ranges,
    n: [usize; 2],
    cup: Vec<bool>,
    handle: Vec<bool>,
}

impl Map {
    fn measure(rig: &mut Rig, resolution_deg: f64) -> Result<Map> {
        let ranges = rig.ranges;
        let count = |(lo, hi): (f64, f64)| ((hi - lo).to_degrees() / resolution_deg).round() as usize + 1;
        let n = [count(ranges.shoulder), count(ranges.elbow)];
        let mut map = Map { ranges, n, cup: vec![false; n[0] * n[1]], handle: vec![false; n[0] * n[1]] };
        for i in 0..n[0] {
            for j in 0..n[1] {
                let (s, e) = map.posture(i as f64, j as f64);
                rig.start_plant(s, e)?;
                let (cup, handle) = rig.plant_contacts();
                let k = map.idx(i, j);
                map.cup[k] = cup;
                map.handle[k] = handle;
            }
        }
        Ok(map)
    }

    fn idx(&self, i: usize, j: usize) -> usize {
        i * self.n[1] + j
    }

    /// The posture (rad) of fractional grid coordinates.
    fn posture(&self, i: f64, j: f64) -> (f64, f64) {
        let at = |(lo, hi): (f64, f64), k: f64, n: usize| lo + (hi - lo) * k / (n - 1).max(1) as f64;
        (at(self.ranges.shoulder, i, self.n[0]), at(self.ranges.elbow, j, self.n[1]))
    }

    /// The fractional grid coordinates of a posture.
    fn coords(&self, (s, e): (f64, f64)) -> (f64, f64) {
        let at = |(lo, hi): (f64, f64), x: f64, n: usize| (x - lo) / (hi - lo) * (n - 1) as f64;
        (at(self.ranges.shoulder, s, self.n[0]), at(self.ranges.elbow, e, self.n[1]))
    }

    /// The nearest cell of fractional coordinates, clamped to the grid.
    fn cell(&self, (i, j): (f64, f64)) -> (usize, usize) {
        let c = |x: f64, n: usize| (x.round().max(0.0) as usize).min(n - 1);
        (c(i, self.n[0]), c(j, self.n[1]))
    }

    fn goal(&self, k: usize) -> bool {
        self.handle[k] && !self.cup[k]
    }

    /// The cells joined to a handle posture through cup-free cells.
    fn reachable(&self) -> Vec<bool> {
        let mut seen: Vec<bool> = (0..self.cup.len()).map(|k| self.goal(k)).collect();
        let mut queue: VecDeque<(usize, usize)> = (0..self.n[0])
            .flat_map(|i| (0..self.n[1]).map(move |j| (i, j)))
            .filter(|&(i, j)| seen[self.idx(i, j)])
            .collect();
        while let Some((i, j)) = queue.pop_front() {
            let mut next = Vec::with_capacity(4);
            if i > 0 {
                next.push((i - 1, j));
            }
            if i + 1 < self.n[0] {
                next.push((i + 1, j));
            }
            if j > 0 {
                next.push((i, j - 1));
            }
            if j + 1 < self.n[1] {
                next.push((i, j + 1));
            }
            for (a, b) in next {
                let k = self.idx(a, b);
                if !seen[k] && !self.cup[k] {
                    seen[k] = true;
                    queue.push_back((a, b));
                }
            }
        }
        seen
    }

    /// A straight joint-space line from `from` (fractional coordinates) to cell `to` stays
    /// off the cup (sampled every half cell, the start's own cell excluded: the start is
    /// valid whatever its nearest cell).
    fn straight_free(&self, from: (f64, f64), to: (usize, usize)) -> bool {
        let (dx, dy) = (to.0 as f64 - from.0, to.1 as f64 - from.1);
        let steps = (2.0 * dx.abs().max(dy.abs())).ceil().max(1.0) as usize;
        let start = self.cell(from);
        (1..=steps).all(|s| {
            let t = s as f64 / steps as f64;
            let c = self.cell((from.0 + t * dx, from.1 + t * dy));
            c == start || !self.cup[self.idx(c.0, c.1)]
        })
    }

    /// The aim: the handle posture (goal cell) nearest the goal cells' mean, in grid
    /// distance (ties: the first in shoulder-major order). `None` without goal cells.
    fn aim(&self, goals: &[(usize, usize)]) -> Option<(usize, usize)> {
        if goals.is_empty() {
            return None;
        }
        let n = goals.len() as f64;
        let m = goals.iter().fold((0.0, 0.0), |a, g| (a.0 + g.0 as f64 / n, a.1 + g.1 as f64 / n));
        let d = |g: &(usize, usize)| (g.0 as f64 - m.0).powi(2) + (g.1 as f64 - m.1).powi(2);
        goals.iter().copied().min_by(|a, b| d(a).total_cmp(&d(b)))
    }

    /// Classify a start (rad) that is `valid`.
    fn classify(&self, posture: (f64, f64), valid: bool, reachable: &[bool], goals: &[(usize, usize)]) -> Start {
        let from = self.coords(posture);
        let (i, j) = self.cell(from);
        // the start's nearest cell, or a cup-free neighbour of it when the start itself is
        // valid but its cell touches (the cell is up to half a degree away)
        let joined = std::iter::once((i, j))
            .chain([(i.wrapping_sub(1), j), (i + 1, j), (i, j.wrapping_sub(1)), (i, j + 1)])
            .filter(|&(a, b)| a < self.n[0] && b < self.n[1])
            .any(|(a, b)| reachable[self.idx(a, b)]);
        let forced = valid && !joined;
        let needs_curve = valid && !goals.iter().any(|&g| self.straight_free(from, g));
        Start { shoulder_deg: posture.0.to_degrees(), elbow_deg: posture.1.to_degrees(), valid, forced, needs_curve }
    }
}

/// The segment from `a` to `b` (m) comes within `r` of the centre `c`.
fn segment_meets_disc(a: (f64, f64), b: (f64, f64), c: (f64, f64), r: f64) -> bool {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let len2 = dx * dx + dy * dy;
    let t = if len2 > 0.0 { (((c.0 - a.0) * dx + (c.1 - a.1) * dy) / len2).clamp(0.0, 1.0) } else { 0.0 };
    let (px, py) = (a.0 + t * dx - c.0, a.1 + t * dy - c.1);
    px * px + py * py < r * r
}

/// The straight joint-space line from `from` (rad) to the goal cell `aim`: cup-free on the
/// map, and where the ring-finger tip goes along it (the plant initialized at each sample).
fn aim_line(rig: &mut Rig, map: &Map, from: (f64, f64), aim: (usize, usize), g: &Geometry) -> Result<AimLine> {
    let a = map.posture(aim.0 as f64, aim.1 as f64);
    let mut south = false;
    for k in 0..=AIM_SAMPLES {
        let t = k as f64 / AIM_SAMPLES as f64;
        rig.start_plant(from.0 + t * (a.0 - from.0), from.1 + t * (a.1 - from.1))?;
        let tip = rig.sample(0).tip;
        south |= tip[1] < g.cup_y - g.cup_radius && (tip[0] - g.cup_x).abs() <= g.cup_radius;
    }
    Ok(AimLine {
        aim_deg: [a.0.to_degrees(), a.1.to_degrees()],
        cup_free: map.straight_free(map.coords(from), aim),
        south,
    })
}

/// The world check's measurement of the rig's plant (with the rig's system parameters), with
/// no verdict (`c1` false).
pub fn measure(rig: &mut Rig, resolution_deg: f64) -> Result<WorldFile> {
    let map = Map::measure(rig, resolution_deg)?;
    let geometry = probes::geometry(rig)?;
    let reachable = map.reachable();
    let goals: Vec<(usize, usize)> = (0..map.n[0])
        .flat_map(|i| (0..map.n[1]).map(move |j| (i, j)))
        .filter(|&(i, j)| map.goal(map.idx(i, j)))
        .collect();
    let mut starts = Vec::with_capacity(64);
    for (s, e) in rig.ranges.evaluation(GRID, rig.eval_grid) {
        let valid = rig.start_plant(s, e)?;
        starts.push(map.classify((s, e), valid, &reachable, &goals));
    }
    let p9090 = (std::f64::consts::FRAC_PI_2, std::f64::consts::FRAC_PI_2);
    let valid_9090 = rig.start_plant(p9090.0, p9090.1)?;
    let tip = rig.sample(0).tip;
    let start_90_90 = map.classify(p9090, valid_9090, &reachable, &goals);
    let (hand_left_of_cup, handle_right_of_cup, segment_crosses_cup) = match geometry {
        Some(g) => (
            tip[0] < g.cup_x - g.cup_radius,
            g.handle_centre().0 > g.cup_x,
            segment_meets_disc((tip[0], tip[1]), g.handle_centre(), (g.cup_x, g.cup_y), g.cup_radius),
        ),
        None => (false, false, false),
    };
    let aim_line = match (geometry, map.aim(&goals)) {
        (Some(g), Some(aim)) => Some(aim_line(rig, &map, p9090, aim, &g)?),
        _ => None,
    };
    let count = |f: &dyn Fn(&Start) -> bool| starts.iter().filter(|s| f(s)).count() as u32;
    let (valid, forced, curve) = (count(&|s| s.valid), count(&|s| s.forced), count(&|s| s.needs_curve));
    Ok(WorldFile {
        resolution_deg,
        cells: map.n,
        cup_cells: map.cup.iter().filter(|&&c| c).count(),
        handle_cells: goals.len(),
        geometry,
        tip_90_90: [tip[0], tip[1]],
        hand_left_of_cup,
        handle_right_of_cup,
        segment_crosses_cup,
        aim_line,
        valid_starts: valid,
        forced_starts: forced,
        need_curve_starts: curve,
        start_90_90,
        c1: false,
        c1_fails: Vec::new(),
        starts,
        map: map_cells(&map, &reachable),
    })
}

/// The map's cells as rectangles in degrees with their kind (see [`WorldFile::map`]).
fn map_cells(map: &Map, reachable: &[bool]) -> Vec<(f64, f64, f64, f64, u8)> {
    let mut v = Vec::new();
    for i in 0..map.n[0] {
        for j in 0..map.n[1] {
            let k = map.idx(i, j);
            let kind = if map.cup[k] {
                0
            } else if map.goal(k) {
                1
            } else if !reachable[k] {
                2
            } else {
                continue;
            };
            let (s0, e0) = map.posture(i as f64 - 0.5, j as f64 - 0.5);
            let (s1, e1) = map.posture(i as f64 + 0.5, j as f64 + 0.5);
            v.push((s0.to_degrees(), e0.to_degrees(), s1.to_degrees(), e1.to_degrees(), kind));
        }
    }
    v
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 5 x 5 map with a cup wall across the middle column but one gap.
    fn wall(gap: Option<usize>) -> Map {
        let n = [5, 5];
        let r = Ranges { shoulder: (0.0, 4f64.to_radians()), elbow: (0.0, 4f64.to_radians()) };
        let mut m = Map { ranges: r, n, cup: vec![false; 25], handle: vec![false; 25] };
        for j in 0..5 {
            if Some(j) != gap {
                let k = m.idx(2, j);
                m.cup[k] = true;
            }
        }
        let k = m.idx(4, 2);
        m.handle[k] = true;
        m
    }

    #[test]
    fn a_wall_cuts_the_starts_behind_it_off() {
        let m = wall(None);
        let r = m.reachable();
        assert!(r[m.idx(4, 2)] && r[m.idx(3, 0)] && r[m.idx(3, 4)]);
        assert!(!r[m.idx(0, 0)] && !r[m.idx(1, 4)], "behind the wall");
        assert!(!r[m.idx(2, 1)], "the wall itself");
        let goals = [(4usize, 2usize)];
        let behind = m.classify(m.posture(0.0, 2.0), true, &r, &goals);
        assert!(behind.forced && behind.needs_curve);
        let front = m.classify(m.posture(3.0, 0.0), true, &r, &goals);
        assert!(!front.forced && !front.needs_curve);
        // an invalid start is neither
        let invalid = m.classify(m.posture(0.0, 2.0), false, &r, &goals);
        assert!(!invalid.forced && !invalid.needs_curve);
    }

    #[test]
    fn a_gap_joins_them_and_only_a_curve_goes_through_it() {
        let m = wall(Some(4));
        let r = m.reachable();
        assert!(r[m.idx(0, 0)], "through the gap at elbow 4");
        let goals = [(4usize, 2usize)];
        // (0, 2) -> (4, 2) is straight through the wall: a curve round the gap is needed
        let s = m.classify(m.posture(0.0, 2.0), true, &r, &goals);
        assert!(!s.forced && s.needs_curve);
        // (1, 4) -> (4, 2): the line passes (2, 3.33) -> cell (2, 3), on the wall
        let s = m.classify(m.posture(1.0, 4.0), true, &r, &goals);
        assert!(s.needs_curve);
        // (3, 4) -> (4, 2) stays right of the wall
        let s = m.classify(m.posture(3.0, 4.0), true, &r, &goals);
        assert!(!s.forced && !s.needs_curve);
    }

    #[test]
    fn the_segment_test_is_the_distance_to_the_disc() {
        // a horizontal segment at y = 0.3 from x = -0.3 to 0.1, a disc of radius 0.04 at (0, r)
        let (a, b) = ((-0.3, 0.3), (0.1, 0.3));
        assert!(segment_meets_disc(a, b, (0.0, 0.3), 0.04));
        assert!(segment_meets_disc(a, b, (0.0, 0.339), 0.04), "0.039 from the segment");
        assert!(!segment_meets_disc(a, b, (0.0, 0.341), 0.04), "0.041 from the segment");
        // beyond the end: the distance to the end point (0.1, 0.3) is 0.05
        assert!(!segment_meets_disc(a, b, (0.15, 0.3), 0.04));
        assert!(segment_meets_disc(a, b, (0.13, 0.3), 0.04));
        // a segment of length zero is its point
        assert!(segment_meets_disc(a, a, (-0.28, 0.3), 0.04) && !segment_meets_disc(a, a, (-0.2, 0.3), 0.04));
    }

    #[test]
    fn the_aim_is_the_goal_nearest_the_goals_mean() {
        let m = wall(None);
        assert_eq!(m.aim(&[]), None);
        // mean (2, 2): the nearest of these is (2, 1) at distance 1 ((4, 2) is at 2)
        assert_eq!(m.aim(&[(0, 0), (4, 2), (2, 1), (2, 5)]), Some((2, 1)));
        assert_eq!(m.aim(&[(4, 2)]), Some((4, 2)));
    }

    #[test]
    fn postures_and_coordinates_are_inverse() {
        let m = wall(None);
        let (s, e) = m.posture(1.5, 3.0);
        assert!((s.to_degrees() - 1.5).abs() < 1e-12 && (e.to_degrees() - 3.0).abs() < 1e-12);
        let (i, j) = m.coords((s, e));
        assert!((i - 1.5).abs() < 1e-12 && (j - 3.0).abs() < 1e-12);
        assert_eq!(m.cell((1.49, 3.51)), (1, 4));
        assert_eq!(m.cell((-3.0, 9.0)), (0, 4));
    }
}
