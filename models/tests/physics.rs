//! Physics of the plant against independent expectations (closed forms, hand-computed
//! inertias, analytic geometry).

use reach_models::*;
use std::f64::consts::PI;

/// The cup moved behind the shoulder, out of reach: free-space tests.
fn free_cfg() -> ArmConfig {
    ArmConfig { cup_x: 0.0, cup_y: -1.0, ..ArmConfig::default() }
}

/// Closed-form response of I q'' + Kd q' + Kp q = Kp EP from rest at q0 (overdamped).
fn closed_form(i: f64, kp: f64, kd: f64, q0: f64, ep: f64, t: f64) -> f64 {
    let disc = kd * kd - 4.0 * i * kp;
    assert!(disc > 0.0, "not overdamped");
    let r1 = (-kd + disc.sqrt()) / (2.0 * i);
    let r2 = (-kd - disc.sqrt()) / (2.0 * i);
    ep + (q0 - ep) * (r2 * (r1 * t).exp() - r1 * (r2 * t).exp()) / (r2 - r1)
}

/// Backward-Euler recursion of the same ODE (what rapier's implicit spring + damping
/// integrate): (I + dt Kd + dt^2 Kp) a = Kp (EP - q) - Kd v - Kp dt v; v += dt a; q += dt v.
fn backward_euler(i: f64, kp: f64, kd: f64, q0: f64, ep: f64, dt: f64, n: usize) -> Vec<f64> {
    let (mut q, mut v) = (q0, 0.0);
    let mut out = Vec::with_capacity(n);
    for _ in 0..n {
        let a = (kp * (ep - q) - kd * v - kp * dt * v) / (i + dt * kd + dt * dt * kp);
        v += dt * a;
        q += dt * v;
        out.push(q);
    }
    out
}

// Hand-computed inertias (solid-body formulas + parallel axis), rigid hand, default lengths.
fn cyl(m: f64, r: f64, l: f64) -> f64 {
    m * (3.0 * r * r + l * l) / 12.0
}
fn capsule(m: f64, r: f64, l: f64) -> f64 {
    // cylinder of length h = l - 2r plus two hemispheres, uniform density
    let h = l - 2.0 * r;
    let (vc, vs) = (PI * r * r * h, 4.0 / 3.0 * PI * r.powi(3));
    let (mc, ms) = (m * vc / (vc + vs), m * vs / (vc + vs));
    mc * (h * h / 12.0 + r * r / 4.0) + ms * (2.0 * r * r / 5.0 + h * h / 4.0 + 3.0 * h * r / 8.0)
}
/// (inertia of forearm + hand about the elbow, its mass, its COM distance from the elbow)
fn forearm_about_elbow() -> (f64, f64, f64) {
    let l2 = 0.13;
    let mut parts = vec![
        (0.625, l2 / 2.0, 0.0, cyl(0.625, 0.015, l2)), // forearm cylinder
        (0.01, l2, 0.0, 0.4 * 0.01 * 0.015 * 0.015),   // wrist sphere
        (0.05, l2 + 0.05, 0.0, 0.05 * (0.07f64.powi(2) + 0.06f64.powi(2)) / 12.0), // palm box
    ];
    for o in [0.0225, 0.0075, -0.0075, -0.0225] {
        parts.push((0.01, l2 + 0.085 + 0.03, o, capsule(0.01, 0.007, 0.06))); // fingers
    }
    let m: f64 = parts.iter().map(|p| p.0).sum();
    let c = parts.iter().map(|p| p.0 * p.1).sum::<f64>() / m;
    let i = parts.iter().map(|p| p.3 + p.0 * (p.1 * p.1 + p.2 * p.2)).sum();
    (i, m, c)
}

fn step_response(locked: Joint, substeps: u32) -> (f64, f64, f64) {
    // returns (max error vs closed form, max error vs backward Euler, step size)
    let (s0, e0) = (1.2, 0.8);
    let cfg = ArmConfig { finger_joints: 0, substeps, shoulder_start: s0, elbow_start: e0, ..free_cfg() };
    let (i2, m2, c2) = forearm_about_elbow();
    let l1 = 0.15;
    let (inertia, q0, ep) = match locked {
        // elbow moves, about the elbow axis
        Joint::Shoulder => (i2, e0, e0 + 0.5),
        // shoulder moves with the elbow welded at e0: upper arm + forearm assembly about the shoulder
        Joint::Elbow => {
            let i1 = cyl(0.575, 0.02, l1) + 0.575 * (l1 / 2.0).powi(2);
            let d2 = l1 * l1 + c2 * c2 + 2.0 * l1 * c2 * e0.cos(); // |shoulder -> forearm COM|^2
            (i1 + i2 - m2 * c2 * c2 + m2 * d2, s0, s0 + 0.5)
        }
    };
    let mut p = ArmPlant::new_single_joint(&cfg, locked).unwrap();
    let n = 100;
    let dt = 0.01 / substeps as f64;
    let be = backward_euler(inertia, 800.0, 40.0, q0, ep, dt, n * substeps as usize);
    let (mut e_cf, mut e_be) = (0.0f64, 0.0f64);
    for k in 1..=n {
        let (eps, epe) = if locked == Joint::Shoulder { (s0, ep) } else { (ep, e0) };
        p.step(eps, epe, 0.01).unwrap();
        let o = p.outputs();
        let q = if locked == Joint::Shoulder { o.elbow } else { o.shoulder };
        let t = k as f64 * 0.01;
        e_cf = e_cf.max((q - closed_form(inertia, 800.0, 40.0, q0, ep, t)).abs());
        e_be = e_be.max((q - be[k * substeps as usize - 1]).abs());
    }
    (e_cf, e_be, (ep - q0).abs())
}

/// Step response of one joint (other welded) vs the closed form. Tolerance: rapier integrates
/// the PD implicitly (backward Euler); for the slow pole (about Kp/Kd = 20 1/s) one step of
/// 0.01 s decays by 1/(1 + 0.2) = 0.833 instead of exp(-0.2) = 0.819, which makes the step
/// response lag by at most about 3.5 % of the step (at t = 0.05 s) with 1 substep, and
/// proportionally less with n substeps (first order). We allow 5 % / n. Against the discrete
/// backward-Euler recursion of the same ODE the match must be at float (f32) precision.
#[test]
fn single_joint_step_response_matches_closed_form() {
    for locked in [Joint::Shoulder, Joint::Elbow] {
        for sub in [1u32, 4] {
            let (e_cf, e_be, step) = step_response(locked, sub);
            eprintln!("{locked:?} welded, substeps {sub}: err vs closed form {e_cf:.5} rad, vs BE {e_be:.2e} rad");
            assert!(e_cf < 0.05 * step / sub as f64, "{locked:?} welded, {sub} substeps: {e_cf}");
            assert!(e_be < 2e-4, "{locked:?} welded, {sub} substeps: vs backward Euler {e_be}");
        }
    }
}

/// Full 2-joint dynamics vs the exact reference (analytic 2-link equations, RK4 1e-5 s), EP
/// jumps of up to 1.2 rad. Tolerance as for the single joint: the backward-Euler lag is at most
/// about 3.5 % of a jump with 1 substep (0.042 rad here), a quarter of that with 4.
#[test]
fn two_link_dynamics_match_analytic_reference() {
    for (sub, tol) in [(1u32, 0.05), (4, 0.015)] {
        let cfg = ArmConfig { finger_joints: 0, substeps: sub, shoulder_start: 1.0, elbow_start: 1.2, ..free_cfg() };
        let mut p = ArmPlant::new(&cfg).unwrap();
        let mut a = analytic::AnalyticArm::new(&cfg, 1e-5);
        let mut err = 0.0f64;
        for k in 0..200 {
            let (s, e) = if (k / 50) % 2 == 0 { (1.6, 0.6) } else { (0.9, 1.8) };
            p.step(s, e, 0.01).unwrap();
            a.step(s, e, 0.01);
            let o = p.outputs();
            err = err.max((o.shoulder - a.q[0]).abs()).max((o.elbow - a.q[1]).abs());
        }
        eprintln!("substeps {sub}: max error vs analytic 2-link: {err:.4} rad");
        assert!(err < tol, "{sub} substeps: {err}");
    }
}

#[test]
fn starts_at_rest_at_start_posture_with_fk_fingertip() {
    for joints in [1u32, 4, 0] {
        let cfg = ArmConfig { shoulder_start: 0.7, elbow_start: 1.1, finger_joints: joints, ..free_cfg() };
        let o = ArmPlant::new(&cfg).unwrap().outputs();
        assert!((o.shoulder - 0.7).abs() < 1e-6 && (o.elbow - 1.1).abs() < 1e-6, "{o:?}");
        assert_eq!((o.shoulder_velocity, o.elbow_velocity), (0.0, 0.0));
        let fk = cfg.fingertip_at(0.7, 1.1);
        for k in 0..3 {
            assert!((o.fingertip[k] - fk[k]).abs() < 1e-5, "{:?} vs {fk:?}", o.fingertip);
        }
        assert!(!o.cup_contact && !o.handle_contact);
    }
}

#[test]
fn hold_still_at_ep_equal_q() {
    for joints in [1u32, 4, 0] {
        let cfg = ArmConfig { shoulder_start: 0.4, elbow_start: 1.3, finger_joints: joints, ..ArmConfig::default() };
        let mut p = ArmPlant::new(&cfg).unwrap();
        let o0 = p.outputs();
        assert!(!o0.cup_contact);
        for _ in 0..500 {
            p.step(0.4, 1.3, 0.01).unwrap();
        }
        let o = p.outputs();
        assert!((o.shoulder - 0.4).abs() < 1e-5 && (o.elbow - 1.3).abs() < 1e-5, "{o:?}");
        assert!(o.shoulder_velocity.abs() < 1e-4 && o.elbow_velocity.abs() < 1e-4);
        for k in 0..3 {
            assert!((o.fingertip[k] - o0.fingertip[k]).abs() < 1e-5);
        }
    }
}

#[test]
fn eps_beyond_range_are_clamped_and_limits_hold() {
    let cfg = ArmConfig { shoulder_start: 2.8, elbow_start: 0.3, ..free_cfg() };
    let mut p = ArmPlant::new(&cfg).unwrap();
    let (mut smax, mut emin) = (f64::MIN, f64::MAX);
    for _ in 0..200 {
        p.step(10.0, -10.0, 0.01).unwrap();
        let o = p.outputs();
        smax = smax.max(o.shoulder);
        emin = emin.min(o.elbow);
    }
    let o = p.outputs();
    eprintln!("shoulder max {smax}, elbow min {emin}, final {:?}", (o.shoulder, o.elbow));
    assert!((o.shoulder - PI).abs() < 2e-3, "{}", o.shoulder);
    assert!(o.elbow.abs() < 2e-3, "{}", o.elbow);
    assert!(smax < PI + 0.01 && emin > -0.01, "{smax} {emin}");
    // the other ends
    let cfg = ArmConfig { shoulder_start: 0.3, elbow_start: 2.5, ..free_cfg() };
    let mut p = ArmPlant::new(&cfg).unwrap();
    for _ in 0..200 {
        p.step(-5.0, 5.0, 0.01).unwrap();
        let o = p.outputs();
        assert!(o.shoulder > -0.01 && o.elbow < ELBOW_MAX + 0.01, "{o:?}");
    }
}

/// Penetration depth between the arm colliders and the cup cylinder (0 if apart).
fn penetration(p: &ArmPlant, cfg: &ArmConfig) -> f64 {
    use rapier3d::glamx::Quat;
    use rapier3d::prelude::*;
    let cup = SharedShape::cylinder((cfg.cup_height / 2.0) as f32, cfg.cup_radius as f32);
    let cup_pose = Pose::from_parts(
        Vector::new(cfg.cup_x as f32, cfg.cup_y as f32, (cfg.table_z + cfg.cup_height / 2.0) as f32),
        Quat::from_rotation_x(std::f32::consts::FRAC_PI_2),
    );
    let mut depth = 0.0f64;
    for (shape, pose) in p.arm_collider_poses() {
        if let Ok(Some(c)) = rapier3d::parry::query::contact(&pose, &*shape, &cup_pose, &*cup, 0.0) {
            depth = depth.max(-c.dist as f64);
        }
    }
    depth
}

/// The arm is deflected by the cup: a hard push into it (EP far behind the cup) is stopped
/// with bounded penetration, and `cup_contact` reports it.
#[test]
fn hand_stopped_by_cup() {
    for joints in [1u32, 4, 0] {
        // start on the left of the cup, EP sweeps the hand through the cup to the right
        let cfg = ArmConfig { shoulder_start: 1.5, elbow_start: 1.0, finger_joints: joints, ..ArmConfig::default() };
        let mut p = ArmPlant::new(&cfg).unwrap();
        assert!(!p.outputs().cup_contact);
        let (mut max_pen, mut contacts, mut worst_diff) = (0.0f64, 0, 0.0f64);
        for _ in 0..150 {
            p.step(0.5, 1.0, 0.01).unwrap();
            let pen = penetration(&p, &cfg);
            // the plant's own measure (its cup is a capsule, exact), against this one from
            // the configuration (parry's cylinder: polygonal contacts, tens of um off)
            assert!((p.cup_penetration() - pen).abs() < 5e-5, "cup_penetration {} vs {pen}", p.cup_penetration());
            worst_diff = worst_diff.max((p.cup_penetration() - pen).abs());
            max_pen = max_pen.max(pen);
            contacts += p.outputs().cup_contact as usize;
        }
        let o = p.outputs();
        eprintln!("finger_joints {joints}: max penetration {:.2} mm, {contacts} contact steps, final shoulder {:.3}; cup_penetration within {worst_diff:e} m", max_pen * 1e3, o.shoulder);
        assert!(contacts > 50, "the hand should rest on the cup");
        assert!(o.cup_contact);
        assert!(o.shoulder > 0.5 + 0.2, "the cup must stop the arm: shoulder {}", o.shoulder);
        assert!(max_pen < 0.004, "penetration {max_pen}");
    }
}

/// Point-segment distance in 3D.
fn seg_dist(p: [f64; 3], a: [f64; 3], b: [f64; 3]) -> f64 {
    let d = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
    let w = [p[0] - a[0], p[1] - a[1], p[2] - a[2]];
    let dd = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    let t = if dd > 0.0 { ((w[0] * d[0] + w[1] * d[1] + w[2] * d[2]) / dd).clamp(0.0, 1.0) } else { 0.0 };
    ((w[0] - t * d[0]).powi(2) + (w[1] - t * d[1]).powi(2) + (w[2] - t * d[2]).powi(2)).sqrt()
}

/// Analytic distance from the hand (wrist ball, palm box, finger capsules, at the plant's joint
/// and finger angles) to the handle sphere surface; negative inside.
fn hand_handle_distance(cfg: &ArmConfig, s: f64, e: f64, fingers: &[f64]) -> f64 {
    let h = cfg.handle_centre();
    let (l1, l2) = (cfg.upper_arm_length, cfg.forearm_length);
    let a = s + e;
    let (u, n) = ([a.cos(), a.sin(), 0.0], [-a.sin(), a.cos(), 0.0]);
    let w = [l1 * s.cos() + l2 * u[0], l1 * s.sin() + l2 * u[1], 0.0];
    let at = |x: f64, y: f64| [w[0] + x * u[0] + y * n[0], w[1] + x * u[1] + y * n[1], 0.0];
    let mut d = seg_dist(h, w, w) - 0.015 - cfg.handle_radius;
    // palm box: centre at 0.05 along u, half extents (0.035, 0.03, 0.01); distance from a point to a box
    let c = at(0.05, 0.0);
    let rel = [h[0] - c[0], h[1] - c[1], h[2] - c[2]];
    let lx = rel[0] * u[0] + rel[1] * u[1];
    let ly = rel[0] * n[0] + rel[1] * n[1];
    let q = [(lx.abs() - 0.035).max(0.0), (ly.abs() - 0.03).max(0.0), (rel[2].abs() - 0.01).max(0.0)];
    let box_d = (q[0] * q[0] + q[1] * q[1] + q[2] * q[2]).sqrt();
    // (the handle centre is never inside the palm in this test)
    d = d.min(box_d - cfg.handle_radius);
    // Finger joints: none (rigid), one at the middle of the knuckle line carrying all four
    // fingers, or one at each finger's base.
    for (k, off) in [0.0225, 0.0075, -0.0075, -0.0225].into_iter().enumerate() {
        let (pivot_y, defl) = match fingers.len() {
            0 => (off, 0.0),
            1 => (0.0, fingers[0]),
            _ => (off, fingers[k]),
        };
        let fa = a + defl;
        let fu = [fa.cos(), fa.sin(), 0.0];
        let fnrm = [-fa.sin(), fa.cos(), 0.0];
        let pivot = at(0.085, pivot_y);
        let lat = off - pivot_y;
        let base = [pivot[0] + lat * fnrm[0], pivot[1] + lat * fnrm[1], 0.0];
        let p0 = [base[0] + 0.007 * fu[0], base[1] + 0.007 * fu[1], 0.0];
        let p1 = [base[0] + 0.053 * fu[0], base[1] + 0.053 * fu[1], 0.0];
        d = d.min(seg_dist(h, p0, p1) - 0.007 - cfg.handle_radius);
    }
    d
}

/// `handle_contact` is true exactly when the geometry intersects, on a slow approach: the
/// shoulder's EP creeps from 20 to 40 deg at elbow 70 deg, bringing the side of the hand onto
/// the handle from the right.
#[test]
fn handle_touch_exactly_when_geometry_intersects() {
    for joints in [1u32, 4, 0] {
        let cfg = ArmConfig {
            shoulder_start: 20f64.to_radians(),
            elbow_start: 70f64.to_radians(),
            finger_joints: joints,
            ..ArmConfig::default()
        };
        let mut p = ArmPlant::new(&cfg).unwrap();
        let (mut agree, mut touched, mut free, mut first_touch_cup) = (0, 0, 0, None);
        for k in 0..400 {
            let ep = (20.0 + 20.0 * (k as f64 / 400.0)).to_radians();
            p.step(ep, 70f64.to_radians(), 0.01).unwrap();
            let o = p.outputs();
            let d = hand_handle_distance(&cfg, o.shoulder, o.elbow, &p.finger_deflections());
            // f32 physics: a band of 20 um around the surface is ambiguous
            if d.abs() > 2e-5 {
                assert_eq!(o.handle_contact, d < 0.0, "step {k}: analytic distance {d}, flag {}", o.handle_contact);
                agree += 1;
            }
            assert!(
                (p.hand_handle_distance() - d.max(0.0)).abs() < 1e-4,
                "parry {} vs analytic {d}",
                p.hand_handle_distance()
            );
            if o.handle_contact {
                touched += 1;
                first_touch_cup.get_or_insert(o.cup_contact);
            } else {
                free += 1;
            }
        }
        eprintln!("finger_joints {joints}: {agree} decided steps, {touched} touching, {free} free");
        assert!(touched > 10 && free > 10, "the approach must cross the surface ({touched}, {free})");
        assert_eq!(first_touch_cup, Some(false), "the handle is touched without touching the cup body");
    }
}

/// Under a fast move the compliant fingers deflect (the fingertip leaves the rigid-hand
/// kinematics); the rigid hand's fingertip follows the kinematics exactly.
#[test]
fn fingertip_deflects_under_fast_move_only_with_compliant_hand() {
    for joints in [1u32, 4, 0] {
        let cfg = ArmConfig { shoulder_start: 0.5, elbow_start: 0.5, finger_joints: joints, ..free_cfg() };
        let mut p = ArmPlant::new(&cfg).unwrap();
        let (mut dev, mut defl) = (0.0f64, 0.0f64);
        for _ in 0..60 {
            p.step(2.0, 1.5, 0.01).unwrap();
            let o = p.outputs();
            let fk = cfg.fingertip_at(o.shoulder, o.elbow);
            dev = dev.max(((o.fingertip[0] - fk[0]).powi(2) + (o.fingertip[1] - fk[1]).powi(2)).sqrt());
            for f in p.finger_deflections() {
                defl = defl.max(f.abs());
            }
        }
        eprintln!(
            "finger_joints {joints}: max fingertip deviation from rigid FK {:.2} mm, max finger angle {defl:.4} rad",
            dev * 1e3
        );
        if joints == 0 {
            assert!(dev < 2e-5, "{dev}");
        } else {
            assert!(dev > 1e-3, "fingertip deflection too small: {dev}");
            assert!(defl > 0.01 && defl < 0.5, "{defl}");
        }
    }
}
