//! The eye: a pinhole camera and the foveation reflex of paper eq. 1.
//!
//! Conventions:
//! - `pan` is a rotation about world +z. `pan = 0` looks along +y (forward); positive pan
//!   turns the gaze to the left (counter-clockwise seen from above, towards -x).
//! - `tilt` is the elevation of the gaze above the horizontal plane; negative looks down.
//! - Gaze direction: `d = (-sin(pan) cos(tilt), cos(pan) cos(tilt), sin(tilt))`.
//! - Image: 630 x 630 px, 120 x 120 deg field of view, pixel u to the right and v downwards,
//!   centre C = (315, 315), focal length f = 315 / tan(60 deg) px; the camera's up vector is
//!   the world-up component orthogonal to the gaze (no roll).
//!
//! The cup's pixels: the camera sees the cup *body* (a solid cylinder); its silhouette is
//! the convex hull of the projections of its top and bottom rims (exact for a pinhole camera
//! and a convex body in front of it), rims sampled as 64-gons. T is the area centroid of that
//! silhouette polygon clipped to the image square: the limit of the pixel-mask centroid at
//! infinite resolution, continuous in the gaze, so the reflex converges smoothly. The arm
//! does not occlude the cup (occlusion is ignored; the camera looks down from above the
//! shoulder) and the small handle is not counted. Since the cup is anchored, the gaze
//! trajectory therefore depends only on the start gaze. A cup entirely outside the image
//! gives no pixels and no eye movement.

use crate::ArmConfig;
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// A point or direction of the world frame, m.
type V3 = Vector3<f64>;

/// Image size, px (paper).
pub const IMAGE_SIZE: f64 = 630.0;
/// Field of view in each direction, rad (paper: 120 deg).
pub const FIELD_OF_VIEW: f64 = 120.0 * PI / 180.0;
/// Number of points sampled on each cup rim for the silhouette.
pub const RIM_SAMPLES: usize = 64;

/// Unit gaze direction for (`pan`, `tilt`).
pub fn gaze_direction(pan: f64, tilt: f64) -> [f64; 3] {
    [-pan.sin() * tilt.cos(), pan.cos() * tilt.cos(), tilt.sin()]
}

/// (pan, tilt) that look from `eye` exactly at `p`.
pub fn look_at(eye: [f64; 3], p: [f64; 3]) -> (f64, f64) {
    let d = [p[0] - eye[0], p[1] - eye[1], p[2] - eye[2]];
    let pan = (-d[0]).atan2(d[1]);
    let tilt = d[2].atan2(d[0].hypot(d[1]));
    (pan, tilt)
}

/// Focal length in px.
pub fn focal_length() -> f64 {
    (IMAGE_SIZE / 2.0) / (FIELD_OF_VIEW / 2.0).tan()
}

/// The cup as the eye sees it.
#[derive(Clone, Debug)]
pub struct Eye {
    eye: V3,
    rims: Vec<V3>,
    // scratch buffers (no per-step allocation)
    pts: Vec<[f64; 2]>,
    hull: Vec<[f64; 2]>,
    clip_a: Vec<[f64; 2]>,
    clip_b: Vec<[f64; 2]>,
    /// Memo of [`Eye::reflex`], keyed by the bits of (pan, tilt). The reflex is a pure
    /// function of the gaze (the cup is anchored, nothing occludes it), and every trial
    /// starts from the same gaze, so each trial replays the same sequence of reflex steps:
    /// after the first trial they are lookups. At most [`MEMO_CAP`] entries.
    memo: Memo,
    /// What the eye and its cup are (the bits of the camera position, the cup axis, radius and
    /// rim heights): two eyes with the same key compute the same reflex.
    key: [u64; 8],
    /// The memos of other cups (places) the plant this eye belongs to has seen, the most
    /// recent last, at most [`MEMO_PLACES`]: a plant reset to a cup place it had before takes
    /// its memo back (see [`Eye::keep_memo_of`]).
    bank: Vec<([u64; 8], Memo)>,
}

/// The reflex memo of one eye and cup: (pan, tilt) bits to the reflex's result.
type Memo = std::collections::HashMap<(u64, u64), (f64, f64)>;

/// Cup places whose reflex memos a plant keeps besides its current one (a training run over
/// a list of places revisits each; a continuous region never does, and its memos are dropped
/// oldest first).
pub const MEMO_PLACES: usize = 16;

/// Entries kept by the reflex memo (a trial's reflex converges in far fewer steps; a gaze
/// restored from an FMU state may start a new sequence).
const MEMO_CAP: usize = 4096;

impl Eye {
    /// Camera at `eye`, cup cylinder of `radius` with axis through (`cx`, `cy`) from `z0` to `z1`.
    pub fn new(eye: [f64; 3], cx: f64, cy: f64, radius: f64, z0: f64, z1: f64) -> Self {
        let mut rims = Vec::with_capacity(2 * RIM_SAMPLES);
        for z in [z0, z1] {
            for k in 0..RIM_SAMPLES {
                let a = 2.0 * PI * k as f64 / RIM_SAMPLES as f64;
                rims.push(V3::new(cx + radius * a.cos(), cy + radius * a.sin(), z));
            }
        }
        Self {
            eye: V3::from(eye),
            rims,
            pts: Vec::with_capacity(2 * RIM_SAMPLES),
            hull: Vec::with_capacity(2 * RIM_SAMPLES + 2),
            clip_a: Vec::with_capacity(4 * RIM_SAMPLES),
            clip_b: Vec::with_capacity(4 * RIM_SAMPLES),
            memo: Memo::new(),
            key: [eye[0], eye[1], eye[2], cx, cy, radius, z0, z1].map(f64::to_bits),
            bank: Vec::new(),
        }
    }

    /// The eye of a configuration: its camera at `eye_position`, looking at its cup body.
    pub(crate) fn of(cfg: &ArmConfig) -> Self {
        Self::new(cfg.eye_position, cfg.cup_x, cfg.cup_y, cfg.cup_radius, cfg.table_z, cfg.table_z + cfg.cup_height)
    }

    /// Projects a world point to pixel coordinates (u right, v down) for the gaze (pan, tilt);
    /// `None` when it is not in front of the camera.
    pub fn project(&self, pan: f64, tilt: f64, p: [f64; 3]) -> Option<[f64; 2]> {
        let (f, r, up) = basis(pan, tilt);
        project_with(self.eye, f, r, up, V3::from(p))
    }

    /// Centroid T (px) of the cup's pixels for the gaze (pan, tilt), `None` if the cup is
    /// not in the image.
    pub fn cup_centroid(&mut self, pan: f64, tilt: f64) -> Option<[f64; 2]> {
        let (f, r, up) = basis(pan, tilt);
        self.pts.clear();
        for &p in &self.rims {
            if let Some(q) = project_with(self.eye, f, r, up, p) {
                self.pts.push(q);
            }
        }
        if self.pts.len() < 3 {
            return None;
        }
        convex_hull(&mut self.pts, &mut self.hull);
        clip_to_square(&self.hull, IMAGE_SIZE, &mut self.clip_a, &mut self.clip_b);
        polygon_centroid(&self.clip_a)
    }

    /// Take over `old`'s reflex memos: its current one if it belongs to the same eye and cup
    /// (a plant rebuilt for a new start posture keeps its memo: the posture does not enter the
    /// reflex); else `old`'s memo is kept in the bank under its cup and this cup's memo is taken
    /// from the bank when `old` had one for it (a plant reset to a cup place it had before).
    /// A memo holds the bits [`Eye::reflex_uncached`] computes for its own eye and cup, so the
    /// reflex is unchanged.
    pub fn keep_memo_of(&mut self, old: &mut Eye) {
        let mut bank = std::mem::take(&mut old.bank);
        if self.key == old.key {
            self.memo = std::mem::take(&mut old.memo);
        } else {
            if !old.memo.is_empty() {
                bank.retain(|(k, _)| *k != old.key);
                bank.push((old.key, std::mem::take(&mut old.memo)));
            }
            if let Some(i) = bank.iter().position(|(k, _)| *k == self.key) {
                self.memo = bank.remove(i).1;
            }
            if bank.len() > MEMO_PLACES {
                bank.drain(..bank.len() - MEMO_PLACES);
            }
        }
        self.bank = bank;
    }

    /// Reflex results held in the memo of this eye's cup (for tests and diagnostics).
    pub fn memo_len(&self) -> usize {
        self.memo.len()
    }

    /// One application of eq. 1: returns the new (pan, tilt).
    /// Δ = (T - C) / 630 · 120 deg, with the signs of the conventions above.
    /// Memoized (see `memo`): the same bits as [`Eye::reflex_uncached`].
    pub fn reflex(&mut self, pan: f64, tilt: f64) -> (f64, f64) {
        let key = (pan.to_bits(), tilt.to_bits());
        if let Some(&r) = self.memo.get(&key) {
            return r;
        }
        let r = self.reflex_uncached(pan, tilt);
        if self.memo.len() < MEMO_CAP {
            self.memo.insert(key, r);
        }
        r
    }

    /// [`Eye::reflex`] computed from the image every time.
    pub fn reflex_uncached(&mut self, pan: f64, tilt: f64) -> (f64, f64) {
        match self.cup_centroid(pan, tilt) {
            None => (pan, tilt),
            Some(t) => {
                let c = IMAGE_SIZE / 2.0;
                let k = FIELD_OF_VIEW / IMAGE_SIZE;
                (pan - (t[0] - c) * k, tilt - (t[1] - c) * k)
            }
        }
    }
}

/// The camera's frame for the gaze (pan, tilt): forward (the gaze), right and up (no roll).
fn basis(pan: f64, tilt: f64) -> (V3, V3, V3) {
    let f = V3::from(gaze_direction(pan, tilt));
    let r = V3::new(pan.cos(), pan.sin(), 0.0);
    let up = r.cross(&f);
    (f, r, up)
}

fn project_with(eye: V3, f: V3, r: V3, up: V3, p: V3) -> Option<[f64; 2]> {
    let d = p - eye;
    let zc = d.dot(&f);
    if zc <= 1e-6 {
        return None;
    }
    let fl = focal_length();
    let c = IMAGE_SIZE / 2.0;
    Some([c + fl * d.dot(&r) / zc, c - fl * d.dot(&up) / zc])
}

fn cross(o: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
}

/// Andrew's monotone chain; `hull` gets the CCW hull (in u-right/v-down coordinates).
fn convex_hull(pts: &mut [[f64; 2]], hull: &mut Vec<[f64; 2]>) {
    pts.sort_unstable_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    hull.clear();
    for &p in pts.iter() {
        while hull.len() >= 2 && cross(hull[hull.len() - 2], hull[hull.len() - 1], p) <= 0.0 {
            hull.pop();
        }
        hull.push(p);
    }
    let lower = hull.len() + 1;
    for &p in pts.iter().rev().skip(1) {
        while hull.len() >= lower && cross(hull[hull.len() - 2], hull[hull.len() - 1], p) <= 0.0 {
            hull.pop();
        }
        hull.push(p);
    }
    hull.pop();
}

/// Sutherland-Hodgman clip of a convex polygon to [0, s]^2; result in `out`.
fn clip_to_square(poly: &[[f64; 2]], s: f64, out: &mut Vec<[f64; 2]>, tmp: &mut Vec<[f64; 2]>) {
    out.clear();
    out.extend_from_slice(poly);
    // (axis, bound, keep-if-greater)
    for (axis, bound, greater) in [(0usize, 0.0, true), (0, s, false), (1, 0.0, true), (1, s, false)] {
        tmp.clear();
        let n = out.len();
        if n == 0 {
            return;
        }
        let inside = |p: [f64; 2]| if greater { p[axis] >= bound } else { p[axis] <= bound };
        for i in 0..n {
            let a = out[i];
            let b = out[(i + 1) % n];
            let (ia, ib) = (inside(a), inside(b));
            if ia {
                tmp.push(a);
            }
            if ia != ib {
                let t = (bound - a[axis]) / (b[axis] - a[axis]);
                tmp.push([a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]);
            }
        }
        std::mem::swap(out, tmp);
    }
}

fn polygon_centroid(poly: &[[f64; 2]]) -> Option<[f64; 2]> {
    let n = poly.len();
    if n < 3 {
        return None;
    }
    let (mut a2, mut cx, mut cy) = (0.0, 0.0, 0.0);
    for i in 0..n {
        let p = poly[i];
        let q = poly[(i + 1) % n];
        let w = p[0] * q[1] - q[0] * p[1];
        a2 += w;
        cx += (p[0] + q[0]) * w;
        cy += (p[1] + q[1]) * w;
    }
    if a2.abs() < 1e-12 {
        return None;
    }
    Some([cx / (3.0 * a2), cy / (3.0 * a2)])
}

/// The gaze of a plant and its reflex's progress: the part of the plant's state the eye
/// owns, stepped the same way by both plants.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub(crate) struct Gaze {
    /// Pan, rad (see the module docs).
    pub pan: f64,
    /// Tilt, rad.
    pub tilt: f64,
    /// The reflex has converged and is no longer evaluated.
    pub settled: bool,
}

impl Gaze {
    /// Looking from the configuration's eye exactly at its `gaze_start_target`.
    pub(crate) fn start(cfg: &ArmConfig) -> Self {
        let (pan, tilt) = look_at(cfg.eye_position, cfg.gaze_start_target);
        Self { pan, tilt, settled: false }
    }

    /// One foveation-reflex update (once per 0.01 s physics step). Once a correction falls
    /// below 1e-12 rad the reflex has converged (the cup is anchored and not occluded, so
    /// nothing can change the centroid any more) and is no longer evaluated.
    pub(crate) fn step(&mut self, eye: &mut Eye) {
        if self.settled {
            return;
        }
        let (p, t) = eye.reflex(self.pan, self.tilt);
        if (p - self.pan).abs() < 1e-12 && (t - self.tilt).abs() < 1e-12 {
            self.settled = true;
        }
        self.pan = p;
        self.tilt = t;
    }
}

/// The range of gaze angles the learner's gaze map should cover (rad).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GazeRange {
    /// Smallest pan, rad.
    pub pan_min: f64,
    /// Largest pan, rad.
    pub pan_max: f64,
    /// Smallest tilt, rad.
    pub tilt_min: f64,
    /// Largest tilt, rad.
    pub tilt_max: f64,
}

/// The default gaze-map range for a configuration: the gaze angles that look from the eye at
/// any point of the working area x in [-0.30, 0.30] m, y in [0.20, 0.45] m at the cup's
/// mid-height (cups placed anywhere the hand can reach in front of the eye), together with the
/// start gaze, padded by 2 deg. For the defaults: pan ±73.6 deg, tilt -71.8..-23.5 deg (see the
/// README).
pub fn default_gaze_range(cfg: &ArmConfig) -> GazeRange {
    let eye = cfg.eye_position;
    let zc = cfg.table_z + cfg.cup_height / 2.0;
    let mut r = GazeRange {
        pan_min: f64::INFINITY,
        pan_max: f64::NEG_INFINITY,
        tilt_min: f64::INFINITY,
        tilt_max: f64::NEG_INFINITY,
    };
    let mut add = |(p, t): (f64, f64)| {
        r.pan_min = r.pan_min.min(p);
        r.pan_max = r.pan_max.max(p);
        r.tilt_min = r.tilt_min.min(t);
        r.tilt_max = r.tilt_max.max(t);
    };
    let n = 60;
    for i in 0..=n {
        for j in 0..=n {
            let x = -0.30 + 0.60 * i as f64 / n as f64;
            let y = 0.20 + 0.25 * j as f64 / n as f64;
            add(look_at(eye, [x, y, zc]));
        }
    }
    add(look_at(eye, cfg.gaze_start_target));
    let pad = 2.0_f64.to_radians();
    GazeRange {
        pan_min: r.pan_min - pad,
        pan_max: r.pan_max + pad,
        tilt_min: r.tilt_min - pad,
        tilt_max: r.tilt_max + pad,
    }
}

#[cfg(test)]
mod memo_tests {
    use super::*;

    #[test]
    fn memoized_reflex_gives_the_computed_bits_and_stays_bounded() {
        let eye = [0.0, 0.0, 0.35];
        let mut memo = Eye::new(eye, 0.12, 0.33, 0.04, 0.0, 0.1);
        let mut fresh = memo.clone();
        for (p0, t0) in [(0.0, 0.0), (0.4, -0.3), (-0.2, -0.8), (0.0, 0.0)] {
            let (mut p, mut t) = (p0, t0);
            for _ in 0..60 {
                let a = memo.reflex(p, t);
                let b = fresh.reflex_uncached(p, t);
                assert_eq!((a.0.to_bits(), a.1.to_bits()), (b.0.to_bits(), b.1.to_bits()), "at ({p}, {t})");
                (p, t) = a;
            }
        }
        // The second run from (0, 0) was all lookups: no new entries.
        let n = memo.memo.len();
        let (mut p, mut t) = (0.0, 0.0);
        for _ in 0..60 {
            (p, t) = memo.reflex(p, t);
        }
        assert_eq!(memo.memo.len(), n);
        // A gaze the reflex converged to is a fixed point of the memo as well.
        assert_eq!(memo.reflex(p, t), fresh.reflex_uncached(p, t));
        let n = memo.memo.len();
        // A rebuilt eye keeps the memo only if eye and cup are the same.
        let mut same = Eye::new(eye, 0.12, 0.33, 0.04, 0.0, 0.1);
        same.keep_memo_of(&mut memo);
        assert_eq!((same.memo.len(), memo.memo.len()), (n, 0));
        let mut moved = Eye::new(eye, 0.13, 0.33, 0.04, 0.0, 0.1);
        moved.keep_memo_of(&mut same);
        assert_eq!(moved.memo.len(), 0, "another cup starts with an empty memo");
        // ... and the first cup's memo waits in the bank: back at that cup, it is taken back.
        let mut back = Eye::new(eye, 0.12, 0.33, 0.04, 0.0, 0.1);
        back.keep_memo_of(&mut moved);
        assert_eq!((back.memo.len(), back.bank.len()), (n, 0));
        let mut memo = back;
        // Bounded: many distinct gazes fill it to the cap and no further.
        for k in 0..(MEMO_CAP + 100) {
            memo.reflex(1e-6 * k as f64, -0.5);
        }
        assert_eq!(memo.memo.len(), MEMO_CAP);
    }

    /// A plant that moves its cup between places keeps each place's memo: the reflex at a
    /// place seen before is all lookups, with the computed bits; at most [`MEMO_PLACES`] are
    /// kept, the oldest dropped first.
    #[test]
    fn the_memos_of_other_places_are_kept_and_bounded() {
        let eye = [0.0, 0.1, 0.25];
        let at = |x: f64| Eye::new(eye, x, 0.3, 0.04, -0.02, 0.08);
        let converge = |e: &mut Eye| {
            let (mut p, mut t) = (0.0, -0.8);
            for _ in 0..40 {
                (p, t) = e.reflex(p, t);
            }
            (p, t)
        };
        let mut cur = at(0.0);
        let home = converge(&mut cur);
        let n = cur.memo.len();
        assert!(n > 10, "{n} reflex steps memoized");
        for k in 1..=3 {
            let mut next = at(0.01 * k as f64);
            next.keep_memo_of(&mut cur);
            assert_eq!(next.memo.len(), 0);
            converge(&mut next);
            cur = next;
        }
        let mut again = at(0.0);
        again.keep_memo_of(&mut cur);
        assert_eq!((again.memo.len(), again.bank.len()), (n, 3), "the first place's memo is back");
        assert_eq!(converge(&mut again), home);
        assert_eq!(again.memo.len(), n, "all lookups");
        assert_eq!(converge(&mut at(0.0)), home, "the same bits as a fresh eye's");
        // many places: the bank stays bounded, the oldest dropped
        let mut cur = again;
        for k in 1..=(MEMO_PLACES + 5) {
            let mut next = at(-0.001 * k as f64);
            next.keep_memo_of(&mut cur);
            converge(&mut next);
            cur = next;
        }
        assert_eq!(cur.bank.len(), MEMO_PLACES);
        let mut first = at(0.0);
        first.keep_memo_of(&mut cur);
        assert_eq!(first.memo.len(), 0, "the oldest place's memo was dropped");
    }
}
