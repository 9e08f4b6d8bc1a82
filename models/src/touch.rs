//! Exact touch tests between the plant's collision shapes.
//!
//! Every shape of the scene but the palm is a ball or a capsule, i.e. a segment (a point,
//! for a ball) swept by a radius. Two such shapes intersect exactly when the distance of
//! their segments is at most the sum of the radii, which has a closed form (the
//! clamped closest points of two segments). That is exact up to rounding and several times
//! cheaper than parry's general GJK `intersection_test`, which this module falls back to for
//! every other pair (the palm cuboid). Measured on a recorded training run the touch tests
//! were 7 % of the plant's instructions with GJK for every pair.

use nalgebra::Vector3;
use rapier3d::parry::query::intersection_test;
use rapier3d::parry::shape::Shape;
use rapier3d::prelude::Pose;

/// A world point or direction in f64 (rapier's own vectors are f32).
type V = Vector3<f64>;

/// A shape as a world-frame segment and a radius (balls: both ends at the centre).
fn swept(pose: &Pose, s: &dyn Shape) -> Option<(V, V, f64)> {
    let w = |p: rapier3d::prelude::Vector| -> V {
        let q = pose.transform_point(p);
        V::new(q.x as f64, q.y as f64, q.z as f64)
    };
    if let Some(b) = s.as_ball() {
        let c = w(rapier3d::prelude::Vector::ZERO);
        return Some((c, c, b.radius as f64));
    }
    if let Some(c) = s.as_capsule() {
        return Some((w(c.segment.a), w(c.segment.b), c.radius as f64));
    }
    None
}

/// Squared distance between the segments p1-q1 and p2-q2 (closest points with the
/// parameters clamped to the segments; degenerate segments are points).
pub(crate) fn segment_distance2(p1: V, q1: V, p2: V, q2: V) -> f64 {
    const EPS: f64 = 1e-18;
    let d1 = q1 - p1;
    let d2 = q2 - p2;
    let r = p1 - p2;
    let a = d1.dot(&d1);
    let e = d2.dot(&d2);
    let f = d2.dot(&r);
    let (s, t);
    if a <= EPS && e <= EPS {
        return r.dot(&r);
    }
    if a <= EPS {
        s = 0.0;
        t = (f / e).clamp(0.0, 1.0);
    } else {
        let c = d1.dot(&r);
        if e <= EPS {
            t = 0.0;
            s = (-c / a).clamp(0.0, 1.0);
        } else {
            let b = d1.dot(&d2);
            let denom = a * e - b * b;
            let mut s0 = if denom > EPS * a * e { ((b * f - c * e) / denom).clamp(0.0, 1.0) } else { 0.0 };
            let mut t0 = (b * s0 + f) / e;
            if t0 < 0.0 {
                t0 = 0.0;
                s0 = (-c / a).clamp(0.0, 1.0);
            } else if t0 > 1.0 {
                t0 = 1.0;
                s0 = ((b - c) / a).clamp(0.0, 1.0);
            }
            s = s0;
            t = t0;
        }
    }
    let c1 = p1 + d1 * s;
    let c2 = p2 + d2 * t;
    let d = c1 - c2;
    d.dot(&d)
}

/// Whether the two shapes at their poses intersect (touching counts).
pub(crate) fn intersects(p1: &Pose, s1: &dyn Shape, p2: &Pose, s2: &dyn Shape) -> bool {
    match (swept(p1, s1), swept(p2, s2)) {
        (Some((a1, b1, r1)), Some((a2, b2, r2))) => {
            let r = r1 + r2;
            segment_distance2(a1, b1, a2, b2) <= r * r
        }
        _ => intersection_test(p1, s1, p2, s2).map(|r| r.intersecting).unwrap_or(false),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rapier3d::glamx::Quat;

    /// Squared segment distance of array points.
    fn dist2(p1: [f64; 3], q1: [f64; 3], p2: [f64; 3], q2: [f64; 3]) -> f64 {
        segment_distance2(V::from(p1), V::from(q1), V::from(p2), V::from(q2))
    }
    use rapier3d::parry::shape::{Ball, Capsule};
    use rapier3d::prelude::Vector;

    #[test]
    fn hand_derived_distances() {
        // Parallel segments 1 apart, overlapping in x.
        assert!((dist2([0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [1.0, 1.0, 0.0], [3.0, 1.0, 0.0]) - 1.0).abs() < 1e-15);
        // Crossing at right angles, 0.5 apart in z.
        assert!((dist2([-1.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, -1.0, 0.5], [0.0, 1.0, 0.5]) - 0.25).abs() < 1e-15);
        // End point to end point: (2,0,0) to (3,1,0) -> 2.
        assert!((dist2([0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [3.0, 1.0, 0.0], [5.0, 3.0, 0.0]) - 2.0).abs() < 1e-15);
        // Point to segment interior.
        assert!((dist2([1.0, 2.0, 0.0], [1.0, 2.0, 0.0], [0.0, 0.0, 0.0], [4.0, 0.0, 0.0]) - 4.0).abs() < 1e-15);
        // Point to point.
        assert!((dist2([1.0, 1.0, 1.0], [1.0, 1.0, 1.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]) - 3.0).abs() < 1e-15);
    }

    /// The closed form agrees with a brute-force distance (dense sampling of one segment,
    /// exact projection onto the other) on random segment pairs, and the touch decision
    /// agrees with parry's GJK `intersection_test` on random capsule and ball pairs more than
    /// 1 mm from touching, except for rare pairs a few mm apart that GJK (f32) calls
    /// intersecting (seen: 1.9 mm apart by closed form, brute force and parry's own AABBs;
    /// "intersecting", distance 0, for GJK).
    #[test]
    fn agrees_with_brute_force_and_parry_gjk() {
        let mut x = 0x9e3779b97f4a7c15u64;
        let mut rnd = move || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x >> 11) as f32 / (1u64 << 53) as f32
        };
        let (mut tested, mut hits, mut gjk_false_touch) = (0, 0, 0);
        for k in 0..20_000 {
            let shape = |rnd: &mut dyn FnMut() -> f32| -> Box<dyn Shape> {
                if rnd() < 0.3 {
                    Box::new(Ball::new(0.005 + 0.03 * rnd()))
                } else {
                    Box::new(Capsule::new_x(0.08 * rnd(), 0.005 + 0.03 * rnd()))
                }
            };
            let s1 = shape(&mut rnd);
            let s2 = shape(&mut rnd);
            let pose = |rnd: &mut dyn FnMut() -> f32| {
                let axis = Vector::new(rnd() - 0.5, rnd() - 0.5, rnd() - 0.5).normalize_or(Vector::Z);
                Pose::from_parts(
                    Vector::new(0.15 * rnd(), 0.15 * rnd(), 0.05 * rnd()),
                    Quat::from_axis_angle(axis, 6.0 * rnd()),
                )
            };
            let p1 = pose(&mut rnd);
            let p2 = pose(&mut rnd);
            let (a1, b1, r1) = swept(&p1, &*s1).unwrap();
            let (a2, b2, r2) = swept(&p2, &*s2).unwrap();
            let closed = segment_distance2(a1, b1, a2, b2).sqrt();
            // The world segments are parry's: its AABBs are the segments' boxes grown by r.
            for (p, sh, a, b, r) in [(&p1, &s1, a1, b1, r1), (&p2, &s2, a2, b2, r2)] {
                let bb = sh.compute_aabb(p);
                for i in 0..3 {
                    assert!((bb.mins[i] as f64 - (a[i].min(b[i]) - r)).abs() < 1e-6);
                    assert!((bb.maxs[i] as f64 - (a[i].max(b[i]) + r)).abs() < 1e-6);
                }
            }
            if k % 10 == 0 {
                let d2 = b2 - a2;
                let e = d2.dot(&d2);
                let brute = (0..=4000)
                    .map(|i| {
                        let p = a1 + (b1 - a1) * (i as f64 / 4000.0);
                        let t = if e > 0.0 { ((p - a2).dot(&d2) / e).clamp(0.0, 1.0) } else { 0.0 };
                        (p - (a2 + d2 * t)).norm()
                    })
                    .fold(f64::INFINITY, f64::min);
                // Sampling at 1/4000 of a <= 0.16 m segment: the minimum is found within 4e-5 m.
                assert!(brute >= closed - 1e-12 && brute - closed < 4e-5, "closed {closed} brute {brute}");
            }
            let signed = closed - r1 - r2;
            let ours = intersects(&p1, &*s1, &p2, &*s2);
            assert_eq!(ours, signed <= 0.0);
            if signed.abs() > 1e-3 {
                let gjk = intersection_test(&p1, &*s1, &p2, &*s2).unwrap().intersecting;
                if ours != gjk {
                    // Only ever GJK calling a pair a few mm apart "intersecting".
                    assert!(gjk && signed < 5e-3, "GJK {gjk} at signed distance {signed}");
                    gjk_false_touch += 1;
                }
                tested += 1;
                hits += ours as u32;
            }
        }
        eprintln!("{tested} pairs; GJK called {gjk_false_touch} separated pairs intersecting");
        assert!(gjk_false_touch * 100 < tested, "{gjk_false_touch} of {tested}");
        assert!(tested > 19_000 && hits > 2_000 && hits < 18_000, "{tested} {hits}");
    }
}
