//! The analytic plant (`ArmPlantAnalytic`): its equations (energy and momentum), its
//! integrator's accuracy, its touch geometry against the rapier plant's, state handling, and
//! the cross-check with `ArmPlant` (rigid hand) on contact-free EP sequences.

use reach_models::analytic::{AnalyticArm, Dynamics};
use reach_models::{evaluation_postures, ArmConfig, ArmPlant, ArmPlantAnalytic};

use rapier3d::na::Vector2;

/// The cup far out of reach (for contact-free runs).
fn free_cfg() -> ArmConfig {
    ArmConfig { cup_x: 0.0, cup_y: -1.0, ..ArmConfig::default() }
}

/// A deterministic EP random walk: a new EP pair every `hold` steps, each joint moving by
/// up to `amp` rad, kept inside (0.3, 2.8) x (0.3, 2.5) rad (away from the range ends).
fn walk(n: usize, seed: u64, hold: usize, amp: f64, start: (f64, f64)) -> Vec<(f64, f64)> {
    let mut x = seed;
    let mut rnd = move || {
        x = x.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((x >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    };
    let (mut s, mut e) = start;
    let mut v = Vec::with_capacity(n);
    for i in 0..n {
        if i % hold == 0 {
            s = (s + amp * rnd()).clamp(0.3, 2.8);
            e = (e + amp * rnd()).clamp(0.3, 2.5);
        }
        v.push((s, e));
    }
    v
}

/// Lagrangian check: with Kd = 0 and a fixed EP, kinetic + spring energy is conserved; with
/// Kp = Kd = 0 the angular momentum about the shoulder, (M q̇)_1, is conserved. A wrong sign
/// or factor in the Coriolis vector breaks both.
#[test]
fn energy_and_momentum_are_conserved() {
    let cfg = ArmConfig { kd: 0.0, ..free_cfg() };
    let d = Dynamics::new(&cfg);
    let ep = Vector2::new(1.2, 1.4);
    let (mut q, mut v) = (Vector2::new(0.4, 0.3), Vector2::zeros());
    let energy = |q: &Vector2<f64>, v: &Vector2<f64>| d.kinetic_energy(q, v) + 0.5 * cfg.kp * (ep - q).norm_squared();
    let e0 = energy(&q, &v);
    let mut drift = 0.0f64;
    for _ in 0..20_000 {
        d.rk4(&mut q, &mut v, &ep, 1e-5);
        drift = drift.max((energy(&q, &v) - e0).abs() / e0);
    }
    eprintln!("Kd = 0: relative energy drift over 0.2 s: {drift:.2e} (E0 = {e0:.3} J)");
    assert!(drift < 1e-9, "energy drift {drift}");

    let d = Dynamics::new(&ArmConfig { kp: 0.0, kd: 0.0, ..free_cfg() });
    let (mut q, mut v) = (Vector2::new(0.4, 0.3), Vector2::new(2.0, -5.0));
    let p = |q: &Vector2<f64>, v: &Vector2<f64>| (d.mass_matrix(q[1]) * v)[0];
    let (p0, k0) = (p(&q, &v), d.kinetic_energy(&q, &v));
    let (mut dp, mut dk) = (0.0f64, 0.0f64);
    for _ in 0..20_000 {
        d.rk4(&mut q, &mut v, &Vector2::zeros(), 1e-5);
        dp = dp.max((p(&q, &v) - p0).abs());
        dk = dk.max((d.kinetic_energy(&q, &v) - k0).abs() / k0);
    }
    eprintln!("free motion: momentum drift {dp:.2e} (p0 = {p0:.4}), energy drift {dk:.2e}");
    assert!(dp < 1e-9 * p0.abs().max(1e-3) && dk < 1e-9);
    // the elbow really swung (the test is not vacuous)
    assert!((q[1] - 0.3).abs() > 0.5, "elbow {}", q[1]);
}

/// The integrator's documented accuracy: the plant's RK4 step vs RK4 at 1e-6 s, 2 s of an
/// EP random walk with jumps of up to 0.6 rad every 0.03 s.
#[test]
fn analytic_integrator_accuracy() {
    let cfg = ArmConfig { shoulder_start: 1.2, elbow_start: 1.0, ..free_cfg() };
    let mut p = ArmPlantAnalytic::new(&cfg).unwrap();
    let mut r = AnalyticArm::new(&cfg, 1e-6);
    eprintln!("internal RK4 steps per 0.01 s: {}", p.internal_steps());
    assert!((100..300).contains(&p.internal_steps()), "{}", p.internal_steps());
    let mut err = 0.0f64;
    for &(s, e) in &walk(200, 7, 3, 0.6, (1.2, 1.0)) {
        p.step(s, e, 0.01).unwrap();
        r.step(s, e, 0.01);
        let o = p.outputs();
        err = err.max((o.shoulder - r.q[0]).abs()).max((o.elbow - r.q[1]).abs());
    }
    eprintln!("max |q - q_ref| over 2 s vs RK4 at 1e-6 s: {err:.2e} rad");
    assert!(err < 1e-6, "{err}");
}

/// ArmPlant with the rigid hand vs ArmPlantAnalytic on the same contact-free EP sequences.
///
/// Bound asserted: 0.5 deg over 2 s with `substeps` 4 and 1.0 deg with the default 1 substep.
/// Why: both plants have the same inertias and muscles; the analytic one is exact to 1e-7 rad,
/// so the difference is the rapier plant's backward-Euler lag, first order in its step (the
/// crate README's accuracy table: 0.0130 rad max over 5 s with 1 substep, 0.0034 with 4). The
/// paper's 0.5 deg is met with 4 substeps; with 1 substep the lag alone is about 0.7 deg.
#[test]
fn rapier_rigid_hand_agrees_with_analytic_on_contact_free_sequences() {
    let seqs: Vec<Vec<(f64, f64)>> =
        vec![walk(200, 7, 10, 0.3, (1.2, 1.0)), walk(200, 11, 20, 0.5, (1.2, 1.0)), walk(200, 23, 5, 0.2, (1.2, 1.0))];
    for (sub, bound_deg) in [(4u32, 0.5), (1, 1.0)] {
        let mut worst = 0.0f64;
        for eps in &seqs {
            let cfg =
                ArmConfig { finger_joints: 0, substeps: sub, shoulder_start: 1.2, elbow_start: 1.0, ..free_cfg() };
            let mut r = ArmPlant::new(&cfg).unwrap();
            let mut a = ArmPlantAnalytic::new(&cfg).unwrap();
            let mut err = 0.0f64;
            for &(s, e) in eps {
                r.step(s, e, 0.01).unwrap();
                a.step(s, e, 0.01).unwrap();
                let (or, oa) = (r.outputs(), a.outputs());
                assert!(!or.cup_contact && !oa.cup_contact && !or.handle_contact && !oa.handle_contact);
                err = err.max((or.shoulder - oa.shoulder).abs()).max((or.elbow - oa.elbow).abs());
                // same eye, same cup: the gaze is identical
                assert_eq!((or.gaze_pan, or.gaze_tilt), (oa.gaze_pan, oa.gaze_tilt));
            }
            worst = worst.max(err);
        }
        eprintln!("substeps {sub}: max |q_rapier - q_analytic| over 2 s: {:.3} deg", worst.to_degrees());
        assert!(worst.to_degrees() < bound_deg, "substeps {sub}: {} deg", worst.to_degrees());
    }
}

/// The geometric touch tests agree with the rapier plant's parry tests at rest: the same 6
/// of the 64 evaluation postures collide with the cup, and on a 60 x 60 grid of postures the
/// flags agree except within 0.1 mm of a surface (rapier's geometry is f32).
#[test]
fn touch_geometry_matches_rapier_plant() {
    let mut colliding = Vec::new();
    for (s, e) in evaluation_postures() {
        let cfg = ArmConfig { shoulder_start: s, elbow_start: e, ..ArmConfig::default() };
        let a = ArmPlantAnalytic::new(&cfg).unwrap().outputs();
        if a.cup_contact {
            colliding.push((s.to_degrees().round(), e.to_degrees().round()));
        }
    }
    assert_eq!(colliding.len(), 6, "{colliding:?}");
    let (mut agree, mut cup, mut handle) = (0, 0, 0);
    for i in 0..60 {
        for j in 0..60 {
            let (s, e) = (3f64.to_radians() * i as f64, (160.0 / 60.0 * j as f64).to_radians());
            let cfg = ArmConfig { shoulder_start: s, elbow_start: e, finger_joints: 0, ..ArmConfig::default() };
            let r = ArmPlant::new(&cfg).unwrap().outputs();
            let ap = ArmPlantAnalytic::new(&cfg).unwrap();
            let a = ap.outputs();
            let (dh, dc) = ap.clearances([s, e]);
            if dc.abs() > 1e-4 {
                assert_eq!(r.cup_contact, a.cup_contact, "cup at ({s}, {e}): clearance {dc}");
            }
            if dh.abs() > 1e-4 {
                assert_eq!(r.handle_contact, a.handle_contact, "handle at ({s}, {e}): clearance {dh}");
            }
            agree += 1;
            cup += a.cup_contact as u32;
            handle += a.handle_contact as u32;
            assert_eq!(a.fingertip, cfg.fingertip_at(s, e));
        }
    }
    eprintln!("{agree} postures: {cup} touch the cup, {handle} the handle; flags agree with rapier");
    assert!(cup > 50 && handle > 5);
}

/// No collision response: driven into the cup, the arm passes through it, and the flag shows
/// the touch while it lasts.
#[test]
fn the_arm_passes_through_the_cup() {
    // forearm sweeping over the cup at (0, 0.30): shoulder 60 -> 120 deg at elbow 40 deg
    let cfg = ArmConfig { shoulder_start: 40f64.to_radians(), elbow_start: 40f64.to_radians(), ..ArmConfig::default() };
    let mut a = ArmPlantAnalytic::new(&cfg).unwrap();
    assert!(!a.outputs().cup_contact);
    let mut touched = 0;
    for _ in 0..150 {
        a.step(150f64.to_radians(), 40f64.to_radians(), 0.01).unwrap();
        touched += a.outputs().cup_contact as u32;
    }
    let o = a.outputs();
    assert!(touched > 0, "never touched the cup");
    assert!((o.shoulder - 150f64.to_radians()).abs() < 0.01, "stopped at {} deg", o.shoulder.to_degrees());
    assert!(!o.cup_contact);
}

#[test]
fn reset_state_bytes_and_bad_input() {
    let cfg = ArmConfig::default();
    let mut a = ArmPlantAnalytic::new(&cfg).unwrap();
    let fresh = a.outputs();
    let eps = walk(120, 3, 7, 0.4, (1.5, 1.5));
    for &(s, e) in &eps[..60] {
        a.step(s, e, 0.01).unwrap();
    }
    let bytes = a.to_bytes();
    let mut b = ArmPlantAnalytic::from_bytes(&cfg, &bytes).unwrap();
    for &(s, e) in &eps[60..] {
        a.step(s, e, 0.01).unwrap();
        b.step(s, e, 0.01).unwrap();
        assert_eq!(a.outputs(), b.outputs());
    }
    a.reset();
    assert_eq!(a.outputs(), fresh);
    // bad bytes
    assert!(ArmPlantAnalytic::from_bytes(&cfg, b"garbage").is_err());
    assert!(ArmPlantAnalytic::from_bytes(&cfg, &bytes[..bytes.len() - 1]).is_err());
    let mut c = bytes.clone();
    *c.last_mut().unwrap() ^= 1;
    assert!(ArmPlantAnalytic::from_bytes(&cfg, &c).is_err());
    let other = ArmConfig { kp: 700.0, ..cfg.clone() };
    assert!(ArmPlantAnalytic::from_bytes(&other, &bytes).is_err());
    // non-finite input: error, nothing changes
    let before = b.outputs();
    assert!(b.step(f64::NAN, 1.0, 0.01).is_err());
    assert!(b.step(1.0, 1.0, -0.01).is_err());
    assert_eq!(b.outputs(), before);
    // an fmpy-style step of 0.010000000000000009 is one physics step
    let mut x = ArmPlantAnalytic::new(&cfg).unwrap();
    let mut y = ArmPlantAnalytic::new(&cfg).unwrap();
    x.step(1.0, 1.0, 0.010000000000000009).unwrap();
    y.step(1.0, 1.0, 0.01).unwrap();
    assert!((x.outputs().shoulder - y.outputs().shoulder).abs() < 1e-12);
}

/// Cost of one 0.01 s step (printed; asserted loosely, the machine is shared).
#[test]
fn step_cost() {
    let cfg = ArmConfig::default();
    let mut a = ArmPlantAnalytic::new(&cfg).unwrap();
    let eps = walk(2000, 5, 10, 0.3, (1.5, 1.5));
    let t = std::time::Instant::now();
    for &(s, e) in &eps {
        a.step(s, e, 0.01).unwrap();
    }
    let us = t.elapsed().as_secs_f64() * 1e6 / eps.len() as f64;
    eprintln!("ArmPlantAnalytic: {us:.1} us per 0.01 s step ({} RK4 steps)", a.internal_steps());
    assert!(us < 2000.0);
}
