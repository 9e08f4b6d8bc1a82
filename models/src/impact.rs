//! Impact substeps: how many physics substeps a 0.01 s step needs so that no part of the
//! arm sinks into the cup or the handle.
//!
//! Rapier's multibody links are not swept by its continuous collision detection (that
//! clamps rigid bodies only), so a contact exists for the solver only once a part is within
//! the contact prediction distance ([`PREDICTION_DISTANCE`], 2 cm) at the start of a
//! (sub)step. Driven by an EP 3 rad away, the PD arm reaches 50 rad/s and its hand moves
//! about 15 cm in one step: it lands several centimetres inside the cup, and resolving
//! that with one solver iteration pushed the joints up to 0.5 rad beyond their limits and,
//! wedged against the limits, made the physics diverge (8 of 100 random-controller trials
//! under fmpy; `tests/random_controller.rs`). Cutting such a step into substeps of at most
//! [`IMPACT_SUBSTEP_TRAVEL`] (half the prediction distance) lets the contact appear before
//! the part arrives.
//!
//! The rule, evaluated once per step from the state at its start and the step's EPs:
//!
//! - each controlled joint's speed during the step is bounded by
//!   `max(|v0|, Kp |EP - q0| / (Kd + dt Kp))`: backward Euler of eq. 2 makes the end
//!   velocity a weighted mean of `v0` and that drive term, whatever the link inertia;
//!   a finger joint's by its current speed;
//! - a part (capsule, ball or the palm box, seen from above: every part spans the arm's
//!   plane z = 0 symmetrically, and the cup and the handle's physical collider are vertical
//!   there, so the planar distance is the 3-D one) travels at most
//!   `dt (w_s r_s + w_e r_e + w_f r_f)`, `r_*` its farthest point from each joint it
//!   hangs on;
//! - a part farther than the prediction distance from the cup and the handle that could
//!   come within half of it needs `ceil(travel / IMPACT_SUBSTEP_TRAVEL)` substeps; a part
//!   already within it (rapier will see the contact) needs them only if it travels more
//!   than the prediction distance (a fast slide along the cup).
//!
//! Steps far from the cup, and slow ones, keep `substeps` (the default 1): the rule
//! changes nothing there.

/// Rapier's contact prediction distance in this plant, m (its default, stated so that it
/// stays; see `build_world`).
pub const PREDICTION_DISTANCE: f64 = 0.02;

/// The most a part may travel in one impact substep, m: three quarters of the prediction
/// distance, so that a part that rapier does not yet see as a contact cannot reach the cup
/// within a substep. (Half of it cost 60 % more extra substeps for the same robustness;
/// nine tenths let the random controller push a joint 0.3 rad past its limit.)
pub const IMPACT_SUBSTEP_TRAVEL: f64 = 0.75 * PREDICTION_DISTANCE;

/// A part that could come this close to the cup or the handle within the step, m, needs
/// impact substeps.
pub const IMPACT_MARGIN: f64 = 0.005;

/// How close to a joint limit, rad, a joint of an arm that touches the cup or the handle
/// counts as jammed (see [`JAM_SUBSTEPS`]).
pub const JAM_MARGIN: f64 = 0.05;

/// The least substeps of a step whose arm touches the cup or the handle with a joint
/// within [`JAM_MARGIN`] of its limit. Rapier's joint limit acts only once the joint is
/// beyond it, one (sub)step late; a contact pressing the arm against its stop (the hand on
/// the handle with the elbow straight and the shoulder's spring pulling 1,000 N m) pushed
/// the joint 0.1-0.13 rad past the limit every few steps at one substep. Four substeps
/// keep it within 0.06 rad (`tests/random_controller.rs`).
pub const JAM_SUBSTEPS: usize = 4;

/// A vertical obstacle seen from above: the cup axis or the handle centre, and its radius.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Obstacle {
    pub centre: [f64; 2],
    pub radius: f64,
}

/// The planar footprint of one arm part.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Footprint {
    /// A segment swept by a radius (capsules; a ball is a segment of length 0).
    Swept { a: [f64; 2], b: [f64; 2], radius: f64 },
    /// A rectangle: centre, unit axis along its length, half length, half width.
    Rect { centre: [f64; 2], axis: [f64; 2], half_length: f64, half_width: f64 },
}

impl Default for Footprint {
    fn default() -> Self {
        Footprint::Swept { a: [0.0; 2], b: [0.0; 2], radius: 0.0 }
    }
}

impl Footprint {
    /// Distance from the footprint to a point (0 inside).
    pub fn distance_to(&self, p: [f64; 2]) -> f64 {
        match *self {
            Footprint::Swept { a, b, radius } => (segment_point_distance(a, b, p) - radius).max(0.0),
            Footprint::Rect { centre, axis, half_length, half_width } => {
                let (dx, dy) = (p[0] - centre[0], p[1] - centre[1]);
                let u = (dx * axis[0] + dy * axis[1]).abs() - half_length;
                let w = (-dx * axis[1] + dy * axis[0]).abs() - half_width;
                norm(u.max(0.0), w.max(0.0))
            }
        }
    }

    /// The farthest distance of the footprint's points from `p`.
    pub fn reach_from(&self, p: [f64; 2]) -> f64 {
        let d = |q: [f64; 2]| norm(q[0] - p[0], q[1] - p[1]);
        match *self {
            Footprint::Swept { a, b, radius } => d(a).max(d(b)) + radius,
            Footprint::Rect { centre, axis, half_length, half_width } => {
                let (ux, uy) = (axis[0] * half_length, axis[1] * half_length);
                let (nx, ny) = (-axis[1] * half_width, axis[0] * half_width);
                [(1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)]
                    .iter()
                    .map(|&(s, t)| d([centre[0] + s * ux + t * nx, centre[1] + s * uy + t * ny]))
                    .fold(0.0, f64::max)
            }
        }
    }
}

/// One part with the joints it moves with: the footprint, and for each joint it hangs on
/// (shoulder, elbow, finger) the joint's position and two bounds on its speed during the
/// step, rad/s: the free arm's (the PD drive included) and the arm's when it already
/// touches the obstacle (the speed it has: the contact takes up the drive). None: the part
/// does not move with that joint.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub(crate) struct Part {
    pub footprint: Footprint,
    pub pivots: [Option<Pivot>; 3],
}

/// A joint a part moves with (see [`Part`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Pivot {
    pub at: [f64; 2],
    pub free_speed: f64,
    pub speed: f64,
}

/// The length of (x, y): `sqrt`, not `hypot` (libm's hypot guards against overflow at
/// several times the cost; these are lengths of centimetres).
fn norm(x: f64, y: f64) -> f64 {
    (x * x + y * y).sqrt()
}

fn segment_point_distance(a: [f64; 2], b: [f64; 2], p: [f64; 2]) -> f64 {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let l2 = dx * dx + dy * dy;
    let t = if l2 > 0.0 { (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / l2).clamp(0.0, 1.0) } else { 0.0 };
    norm(a[0] + t * dx - p[0], a[1] + t * dy - p[1])
}

/// The bound on a PD joint's speed during a step of `dt` (see the module docs).
pub(crate) fn joint_speed_bound(kp: f64, kd: f64, dt: f64, ep: f64, q: f64, v: f64) -> f64 {
    let drive = if kd + dt * kp > 0.0 { kp * (ep - q) / (kd + dt * kp) } else { 0.0 };
    v.abs().max(drive.abs())
}

/// A controlled joint within [`JAM_MARGIN`] of a limit (or beyond it), or able to reach that
/// band within the step: `reach_s`, `reach_e` are how far each joint can turn in it (its speed
/// bound times the step, rad). The predictive part matters when a contact and a large EP jump
/// throw a joint at its stop within one step: the hand wedged against the handle while the
/// elbow's EP jumps across its range swung the shoulder 0.7 rad through its lower limit in one
/// 0.01 s step at one substep ("the physics diverged"), found by a PPO agent driving the FMU.
// Not `!(..).contains()`: a NaN angle is not near a limit here, `!contains` would say it is.
#[allow(clippy::manual_range_contains)]
pub(crate) fn near_limit(shoulder: f64, elbow: f64, reach_s: f64, reach_e: f64) -> bool {
    use crate::{ELBOW_MAX, ELBOW_MIN, SHOULDER_MAX, SHOULDER_MIN};
    let (ms, me) = (JAM_MARGIN + reach_s, JAM_MARGIN + reach_e);
    shoulder < SHOULDER_MIN + ms || shoulder > SHOULDER_MAX - ms || elbow < ELBOW_MIN + me || elbow > ELBOW_MAX - me
}

/// What the impact rule finds for one step: the substeps it needs (before clamping to the
/// configured bounds; 1 when no part can reach an obstacle) and whether some part already
/// touches an obstacle (is within the prediction distance: rapier sees the contact).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Assessment {
    pub substeps: usize,
    pub touching: bool,
}

/// The impact rule for `parts` (at most [`MAX_PARTS`]) near `obstacles` over a step of `dt`.
pub(crate) fn assess(dt: f64, parts: &[Part], obstacles: &[Obstacle]) -> Assessment {
    let mut clearance = [0.0; MAX_PARTS];
    let parts = &parts[..parts.len().min(MAX_PARTS)];
    for (c, p) in clearance.iter_mut().zip(parts) {
        *c = obstacles.iter().map(|o| p.footprint.distance_to(o.centre) - o.radius).fold(f64::INFINITY, f64::min);
    }
    // While some part of the arm touches the cup or the handle, the arm moves only as fast
    // as it moves now (the contact takes up the drive).
    let touching = clearance[..parts.len()].iter().any(|&c| c < PREDICTION_DISTANCE);
    let mut n = 1usize;
    for (part, &c) in parts.iter().zip(&clearance) {
        if c < PREDICTION_DISTANCE {
            continue;
        }
        let travel = dt
            * part
                .pivots
                .iter()
                .flatten()
                .map(|p| if touching { p.speed } else { p.free_speed } * part.footprint.reach_from(p.at))
                .sum::<f64>();
        if travel > IMPACT_SUBSTEP_TRAVEL && travel > c - IMPACT_MARGIN {
            n = n.max((travel / IMPACT_SUBSTEP_TRAVEL).ceil().min(1e6) as usize);
        }
    }
    Assessment { substeps: n, touching }
}

/// The most parts [`assess`] looks at: upper arm, forearm, wrist, palm and four fingers.
pub(crate) const MAX_PARTS: usize = 8;

#[cfg(test)]
mod tests {
    use super::*;

    const CUP: Obstacle = Obstacle { centre: [0.0, 0.30], radius: 0.04 };

    fn pivot(at: [f64; 2], w: f64) -> Option<Pivot> {
        Some(Pivot { at, free_speed: w, speed: w })
    }

    /// A stick on the shoulder turning at `w` rad/s.
    fn stick(a: [f64; 2], b: [f64; 2], w: f64) -> Part {
        Part { footprint: Footprint::Swept { a, b, radius: 0.01 }, pivots: [pivot([0.0, 0.0], w), None, None] }
    }

    #[test]
    fn distances_of_the_footprints_by_hand() {
        let s = Footprint::Swept { a: [0.0, 0.0], b: [0.1, 0.0], radius: 0.01 };
        assert!((s.distance_to([0.05, 0.05]) - 0.04).abs() < 1e-15);
        assert!((s.distance_to([0.13, 0.04]) - 0.04).abs() < 1e-15); // beyond the end: 3-4-5
        assert_eq!(s.distance_to([0.05, 0.005]), 0.0);
        assert!((s.reach_from([0.0, 0.0]) - 0.11).abs() < 1e-15);
        // a 0.2 x 0.1 rectangle turned by 90 degrees: its length along y
        let r = Footprint::Rect { centre: [1.0, 1.0], axis: [0.0, 1.0], half_length: 0.1, half_width: 0.05 };
        assert!((r.distance_to([1.0, 1.2]) - 0.1).abs() < 1e-15);
        assert!((r.distance_to([1.1, 1.0]) - 0.05).abs() < 1e-15);
        assert!((r.distance_to([1.08, 1.14]) - 0.05).abs() < 1e-12); // corner (1.05, 1.1): 3-4-5
        assert_eq!(r.distance_to([1.01, 1.02]), 0.0);
        assert!((r.reach_from([1.0, 1.0]) - 0.05f64.hypot(0.1)).abs() < 1e-15);
    }

    #[test]
    fn the_speed_bound_is_the_backward_euler_drive() {
        // Kp 800, Kd 40, dt 0.01: the drive of a 3 rad EP offset is 800 * 3 / 48 = 50 rad/s
        assert!((joint_speed_bound(800.0, 40.0, 0.01, 3.0, 0.0, 1.0) - 50.0).abs() < 1e-12);
        assert_eq!(joint_speed_bound(800.0, 40.0, 0.01, 0.0, 0.0, -7.0), 7.0);
        assert_eq!(joint_speed_bound(0.0, 0.0, 0.01, 1.0, 0.0, 0.0), 0.0);
    }

    #[test]
    fn the_constants_are_the_documented_ones() {
        // 0.75 x 2 cm and 5 mm: the hand numbers below rely on them
        assert_eq!((PREDICTION_DISTANCE, IMPACT_SUBSTEP_TRAVEL, IMPACT_MARGIN), (0.02, 0.015, 0.005));
    }

    #[test]
    fn slow_or_distant_parts_need_no_substeps() {
        // a stick from the shoulder along +x, 0.3 m long, the cup 0.26 m away from its tip
        // 4 rad/s moves the tip (reach 0.31 m) 12.4 mm: below the 15 mm substep travel
        let p = stick([0.0, 0.0], [0.3, 0.0], 4.0);
        assert_eq!(assess(0.01, &[p], &[CUP]).substeps, 1);
        // 50 rad/s moves it 15.5 cm, but the cup is 0.3 - 0.04 - 0.01 = 0.25 m away at the
        // closest (the stick's end at (0, 0) is nearest to the cup)
        let clearance = p.footprint.distance_to(CUP.centre) - CUP.radius;
        assert!((clearance - 0.25).abs() < 1e-12);
        assert_eq!(assess(0.01, &[stick([0.0, 0.0], [0.3, 0.0], 50.0)], &[CUP]).substeps, 1);
    }

    #[test]
    fn a_fast_part_near_the_cup_is_cut_into_substeps() {
        // the stick's tip 5 cm from the cup wall: (0, 0.21) is 0.09 from the centre
        let tip = |w| [stick([0.0, 0.0], [0.0, 0.20], w)];
        let clearance = tip(0.0)[0].footprint.distance_to(CUP.centre) - CUP.radius;
        assert!((clearance - 0.05).abs() < 1e-12);
        // travel = 0.01 * 25 * 0.21 = 5.25 cm > 5 cm - 0.5 cm: ceil(5.25 / 1.5) = 4 substeps
        assert_eq!(assess(0.01, &tip(25.0), &[CUP]).substeps, 4);
        // 4.4 cm stays 6 mm away: none
        assert_eq!(assess(0.01, &tip(4.4 / 0.21), &[CUP]).substeps, 1);
        // already within the prediction distance (1 cm away): rapier sees the contact, and
        // a part that touches never asks for substeps
        let near = |w| stick([0.0, 0.0], [0.0, 0.24], w);
        assert_eq!(assess(0.01, &[near(1.0 / 0.25)], &[CUP]), Assessment { substeps: 1, touching: true });
        assert_eq!(assess(0.01, &[near(20.0)], &[CUP]), Assessment { substeps: 1, touching: true });
        // while one part touches, another moves at its current speed, not the drive's: the
        // tip of `tip` 5 cm away, free speed 25 rad/s (5.25 cm), current 10 rad/s (2.1 cm)
        let mut other = tip(25.0)[0];
        other.pivots[0] = Some(Pivot { at: [0.0, 0.0], free_speed: 25.0, speed: 10.0 });
        assert_eq!(assess(0.01, &[other], &[CUP]), Assessment { substeps: 4, touching: false });
        assert_eq!(assess(0.01, &[other, near(0.0)], &[CUP]), Assessment { substeps: 1, touching: true });
        // current 24 rad/s: 5.04 cm, ceil(3.36) = 4
        other.pivots[0] = Some(Pivot { at: [0.0, 0.0], free_speed: 25.0, speed: 24.0 });
        assert_eq!(assess(0.01, &[other, near(0.0)], &[CUP]).substeps, 4);
    }

    #[test]
    fn every_joint_a_part_hangs_on_adds_its_travel() {
        // 2.5 cm from the cup: 0.30 - 0.225 - 0.01 - 0.04
        let p = |ws, we| {
            let mut p = stick([0.0, 0.15], [0.0, 0.225], ws);
            p.pivots[1] = pivot([0.0, 0.15], we);
            [p]
        };
        // shoulder 10 rad/s * 0.235 m + elbow 10 rad/s * 0.085 m = 3.2 cm per step
        assert_eq!(assess(0.01, &p(10.0, 10.0), &[CUP]).substeps, 3);
        assert_eq!(assess(0.01, &p(10.0, 0.0), &[CUP]).substeps, 2); // 2.35 cm
        assert_eq!(assess(0.01, &p(0.0, 10.0), &[CUP]).substeps, 1); // 0.85 cm: below 1.5 cm
    }

    #[test]
    fn a_joint_near_its_limit_counts_as_jammed() {
        use crate::{ELBOW_MAX, SHOULDER_MAX};
        assert!(!near_limit(1.0, 1.0, 0.0, 0.0));
        assert!(near_limit(0.049, 1.0, 0.0, 0.0) && near_limit(SHOULDER_MAX - 0.049, 1.0, 0.0, 0.0));
        assert!(near_limit(1.0, 0.049, 0.0, 0.0) && near_limit(1.0, ELBOW_MAX - 0.049, 0.0, 0.0));
        assert!(near_limit(-0.2, 1.0, 0.0, 0.0) && near_limit(1.0, ELBOW_MAX + 0.2, 0.0, 0.0));
        assert!(!near_limit(0.051, 0.051, 0.0, 0.0) && !near_limit(SHOULDER_MAX - 0.051, ELBOW_MAX - 0.051, 0.0, 0.0));
        // a joint that can turn 0.2 rad within the step is near a limit 0.24 rad away
        assert!(near_limit(0.24, 1.0, 0.2, 0.0) && !near_limit(0.26, 1.0, 0.2, 0.0));
        assert!(near_limit(1.0, ELBOW_MAX - 0.24, 0.0, 0.2) && !near_limit(1.0, ELBOW_MAX - 0.26, 0.0, 0.2));
    }
}
