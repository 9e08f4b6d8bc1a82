//! The plant parameters of the paper's open choices (docs/calibration.md): each one changes what it
//! says it changes, and its default keeps the documented plant.

use reach_models::*;
use std::f64::consts::PI;

fn deg(d: f64) -> f64 {
    d.to_radians()
}

/// The cup moved behind the shoulder, out of reach: free-space tests.
fn free_cfg() -> ArmConfig {
    ArmConfig { cup_x: 0.0, cup_y: -1.0, ..ArmConfig::default() }
}

fn at(cfg: &ArmConfig, s: f64, e: f64) -> ArmPlant {
    ArmPlant::new(&ArmConfig { shoulder_start: s, elbow_start: e, ..cfg.clone() }).unwrap()
}

/// Postures of a fine grid over the joint ranges, deg.
fn grid(n: usize) -> Vec<(f64, f64)> {
    let mut v = Vec::new();
    for i in 0..=n {
        for j in 0..=n {
            v.push((180.0 * i as f64 / n as f64, 160.0 * j as f64 / n as f64));
        }
    }
    v
}

#[test]
fn handle_angle_moves_the_handle_round_the_cup() {
    let d = ArmConfig::default();
    let west = ArmConfig { handle_angle: PI, ..d.clone() };
    let h = west.handle_centre();
    assert!((h[0] - (d.cup_x - d.cup_radius)).abs() < 1e-15 && (h[1] - d.cup_y).abs() < 1e-15);
    assert_eq!(d.handle_centre(), [d.cup_x + d.cup_radius, d.cup_y, 0.0]);
    // (30, 70) deg touches the default (+x) handle from the right; not the -x one.
    assert!(at(&d, deg(30.0), deg(70.0)).outputs().handle_contact);
    assert!(!at(&west, deg(30.0), deg(70.0)).outputs().handle_contact);
    // Some postures touch the -x handle; there the hand is left of the cup axis and does not
    // touch the default handle.
    let mut found = 0;
    for (s, e) in grid(60) {
        let p = at(&west, deg(s), deg(e));
        if p.outputs().handle_contact && !p.outputs().cup_contact {
            found += 1;
            assert!(p.hand_handle_distance() < 1e-4);
            assert!(!at(&d, deg(s), deg(e)).outputs().handle_contact, "({s}, {e}) touches both handles");
            assert!(p.outputs().fingertip[0] < d.cup_x + 0.03, "({s}, {e}): tip {:?}", p.outputs().fingertip);
        }
    }
    assert!(found >= 5, "only {found} grid postures touch the -x handle");
}

fn ep_walk(n: usize) -> Vec<(f64, f64)> {
    // a deterministic sweep that drives the hand across the cup region and back
    (0..n)
        .map(|k| {
            let t = k as f64 * 0.01;
            (1.4 - 0.9 * (0.8 * t).sin(), 1.3 + 0.6 * (1.3 * t).cos())
        })
        .collect()
}

#[test]
fn mirror_is_the_reflected_world() {
    // The left arm with the cup at x = +0.05, handle on its +x wall, gaze target at x = +0.02
    // moves exactly like the right arm with everything reflected, and reports its fingertip
    // and pan reflected back.
    let base = ArmConfig {
        cup_x: 0.05,
        gaze_start_target: [0.02, 0.20, -0.02],
        shoulder_start: 2.0,
        elbow_start: 1.4,
        ..ArmConfig::default()
    };
    let left = ArmConfig { mirror: true, ..base.clone() };
    let reflected = ArmConfig {
        cup_x: -0.05,
        handle_angle: PI,
        gaze_start_target: [-0.02, 0.20, -0.02],
        eye_position: [-0.0, 0.10, 0.25],
        ..base.clone()
    };
    let mut a = ArmPlant::new(&left).unwrap();
    let mut b = ArmPlant::new(&reflected).unwrap();
    let mut c = ArmPlant::new(&base).unwrap();
    let (mut cups, mut differs) = (0, 0);
    for (es, ee) in ep_walk(500) {
        for p in [&mut a, &mut b, &mut c] {
            p.step(es, ee, 0.01).unwrap();
        }
        let (oa, ob, oc) = (a.outputs(), b.outputs(), c.outputs());
        assert_eq!(oa.shoulder.to_bits(), ob.shoulder.to_bits());
        assert_eq!(oa.elbow.to_bits(), ob.elbow.to_bits());
        assert_eq!(oa.fingertip[0], -ob.fingertip[0]);
        assert_eq!(oa.fingertip[1], ob.fingertip[1]);
        assert!((oa.gaze_pan + ob.gaze_pan).abs() < 1e-12 && (oa.gaze_tilt - ob.gaze_tilt).abs() < 1e-12);
        assert_eq!((oa.cup_contact, oa.handle_contact), (ob.cup_contact, ob.handle_contact));
        cups += oa.cup_contact as usize;
        differs += (oa.shoulder - oc.shoulder).abs().max((oa.elbow - oc.elbow).abs()).gt(&1e-3) as usize;
        // the left arm's fingertip is the mirrored forward kinematics (fingers deflect a little)
        let fk = left.fingertip_at(oa.shoulder, oa.elbow);
        // (in contact with the cup or the handle the fingers bend: up to a finger's length)
        let dev = (fk[0] - oa.fingertip[0]).hypot(fk[1] - oa.fingertip[1]);
        let touching = oa.cup_contact || oa.handle_contact;
        assert!(
            dev < if touching { FINGER_LENGTH } else { 0.03 },
            "fingertip {dev} m off the kinematics, touching {touching}"
        );
    }
    assert!(cups > 10, "the sweep should meet the cup ({cups} contact steps)");
    assert!(differs > 50, "mirroring must change the motion through the cup ({differs} steps differ)");
    // at the start, the left arm's fingertip is left of the shoulder where the right arm's is right
    let l0 = ArmPlant::new(&ArmConfig { shoulder_start: 0.3, elbow_start: 0.2, ..left }).unwrap().outputs();
    let r0 = ArmPlant::new(&ArmConfig { shoulder_start: 0.3, elbow_start: 0.2, ..base }).unwrap().outputs();
    assert!(l0.fingertip[0] < -0.3 && r0.fingertip[0] > 0.3 && (l0.fingertip[0] + r0.fingertip[0]).abs() < 1e-6);
}

#[test]
fn hand_scale_scales_the_hand() {
    for k in [0.7, 1.0, 1.3] {
        let cfg = ArmConfig { hand_scale: k, ..free_cfg() };
        let p = at(&cfg, 0.0, 0.0);
        let tip = p.outputs().fingertip;
        let expect = cfg.upper_arm_length + cfg.forearm_length + HAND_LENGTH * k;
        assert!((tip[0] - expect).abs() < 1e-5, "scale {k}: tip {tip:?}, expected x {expect}");
        assert!((tip[1] - FINGER_OFFSETS[RING_FINGER] * k).abs() < 1e-6);
        let fk = cfg.fingertip_at(0.0, 0.0);
        assert!((fk[0] - tip[0]).abs() < 1e-5 && (fk[1] - tip[1]).abs() < 1e-6);
    }
    // A bigger hand touches the handle from postures the default hand does not reach.
    let d = ArmConfig::default();
    let big = ArmConfig { hand_scale: 1.5, ..d.clone() };
    let (mut only_big, mut only_default) = (0, 0);
    for (s, e) in grid(40) {
        let a = at(&d, deg(s), deg(e)).outputs().handle_contact;
        let b = at(&big, deg(s), deg(e)).outputs().handle_contact;
        only_big += (b && !a) as usize;
        only_default += (a && !b) as usize;
    }
    assert!(only_big > only_default + 5, "bigger hand: {only_big} postures more, {only_default} fewer");
}

/// The push of the physics test `hand_stopped_by_cup`: the arm swept clockwise into the cup.
fn push(cfg: &ArmConfig, steps: usize) -> (ArmPlant, usize) {
    let mut p = at(cfg, 1.5, 1.0);
    let mut contacts = 0;
    for _ in 0..steps {
        p.step(0.5, 1.0, 0.01).unwrap();
        contacts += p.outputs().cup_contact as usize;
    }
    (p, contacts)
}

#[test]
fn cup_friction_holds_the_arm_on_the_cup() {
    // The pushed arm slides along the cup wall towards its EP; friction holds it back.
    let slide = |mu: f64| {
        let (p, contacts) = push(&ArmConfig { cup_friction: mu, ..ArmConfig::default() }, 150);
        assert!(contacts > 50, "mu {mu}: the arm should rest on the cup");
        p.outputs().shoulder
    };
    let (s0, s_def, s2) = (slide(0.0), slide(0.5), slide(2.0));
    eprintln!("final shoulder: mu 0 {s0:.4}, 0.5 {s_def:.4}, 2 {s2:.4}");
    assert!(s0 < s_def - 0.02 && s_def <= s2, "more friction must stop the slide earlier: {s0} {s_def} {s2}");
}

#[test]
fn cup_restitution_makes_the_arm_bounce() {
    // A fast swing into the cup (shoulder at -14 rad/s) with the EP held just behind the cup
    // wall: with restitution the arm swings back out. The bounce comes at rapier's
    // speculative contact, before the hand intersects the cup (so before `cup_contact`):
    // the rebound is the largest outward (positive) shoulder speed of the whole trial.
    let bounce = |e: f64| {
        let cfg = ArmConfig { cup_restitution: e, ..ArmConfig::default() };
        let mut p = at(&cfg, 1.9, 0.9);
        let (mut touched, mut max_out_vel) = (false, 0.0f64);
        for _ in 0..80 {
            p.step(1.0, 0.9, 0.01).unwrap();
            let o = p.outputs();
            touched |= o.cup_contact;
            max_out_vel = max_out_vel.max(o.shoulder_velocity);
        }
        assert!(touched, "restitution {e}: the swing must reach the cup");
        max_out_vel
    };
    let (v0, v1) = (bounce(0.0), bounce(1.0));
    eprintln!("rebound shoulder velocity: restitution 0 {v0:.3} rad/s, 1 {v1:.3} rad/s");
    assert!(v1 > v0 + 2.0, "restitution 1 must bounce the arm back: {v0} vs {v1}");
}

#[test]
fn contact_frequency_sets_the_contact_stiffness() {
    let pen = |f: f64| {
        let cfg = ArmConfig { contact_frequency: f, ..ArmConfig::default() };
        let mut p = at(&cfg, 1.5, 1.0);
        let mut m = 0.0f64;
        for _ in 0..150 {
            p.step(0.5, 1.0, 0.01).unwrap();
            m = m.max(p.cup_penetration());
        }
        m
    };
    let (soft, stiff) = (pen(10.0), pen(240.0));
    eprintln!("max penetration: 10 Hz {:.2} mm, 240 Hz {:.2} mm", soft * 1e3, stiff * 1e3);
    assert!(soft > 3.0 * stiff && soft > 0.002, "a soft contact must let the arm in deeper: {soft} vs {stiff}");
}

#[test]
fn muscle_torque_max_caps_the_speed() {
    let run = |tmax: f64| {
        let cfg = ArmConfig { muscle_torque_max: tmax, shoulder_start: 0.5, elbow_start: 0.5, ..free_cfg() };
        let mut p = ArmPlant::new(&cfg).unwrap();
        let mut vmax: f64 = 0.0;
        for _ in 0..800 {
            p.step(1.5, 0.5, 0.01).unwrap();
            vmax = vmax.max(p.outputs().shoulder_velocity.abs());
        }
        (vmax, p.outputs().shoulder)
    };
    let (v_free, q_free) = run(0.0);
    let (v_lim, q_lim) = run(10.0);
    eprintln!("max shoulder speed: no limit {v_free:.2} rad/s, 10 N m {v_lim:.3} rad/s");
    assert!(v_free > 5.0, "the unlimited PD moves fast: {v_free}");
    // steady speed of the overdamped arm = T / kd = 0.25 rad/s
    assert!(v_lim < 0.3 && v_lim > 0.2, "limited speed {v_lim}");
    assert!((q_free - 1.5).abs() < 1e-3 && (q_lim - 1.5).abs() < 0.01, "both reach the EP: {q_free} {q_lim}");
}

#[test]
fn joint_friction_holds_small_offsets() {
    let run = |mu: f64, offset: f64| {
        let cfg = ArmConfig { joint_friction: mu, shoulder_start: 1.0, elbow_start: 1.0, ..free_cfg() };
        let mut p = ArmPlant::new(&cfg).unwrap();
        for _ in 0..300 {
            p.step(1.0 + offset, 1.0 - offset, 0.01).unwrap();
        }
        let o = p.outputs();
        (o.shoulder - 1.0, 1.0 - o.elbow)
    };
    // 0.01 rad = 8 N m of spring torque: below 20 N m of friction nothing moves; without
    // friction both joints reach the EP.
    let (s, e) = run(20.0, 0.01);
    assert!(s.abs() < 1e-3 && e.abs() < 1e-3, "friction must hold: moved {s} {e}");
    let (s, e) = run(0.0, 0.01);
    assert!((s - 0.01).abs() < 1e-4 && (e - 0.01).abs() < 1e-4, "no friction: moved {s} {e}");
    // 0.2 rad = 160 N m: the joint moves and stops about friction / kp = 0.025 rad short
    let (s, e) = run(20.0, 0.2);
    for m in [s, e] {
        assert!(m > 0.2 - 0.035 && m < 0.2 - 0.015, "stops short by about 0.025 rad: moved {m}");
    }
}

#[test]
fn cup_contact_parts_can_ignore_the_arm() {
    // the start test uses every part in both
    let all = ArmConfig::default();
    let hand = ArmConfig { cup_contact_parts: 1, ..all.clone() };
    let mut starts = 0;
    for (s, e) in grid(36) {
        let (a, h) = (at(&all, deg(s), deg(e)).outputs(), at(&hand, deg(s), deg(e)).outputs());
        assert_eq!(a.cup_contact, h.cup_contact);
        starts += a.cup_contact as usize;
    }
    assert!(starts > 10);
    // Sweeps into the cup: the motion is the same, only the report differs. At the default
    // place (y = 0.30) the hand is in almost every contact; with the cup at y = 0.20 the
    // forearm lies on it with the hand beyond.
    let (mut arm_only, mut hand_extra, mut both) = (0, 0, 0);
    for (cup_y, s0, e0, es, ee) in
        [(0.30, 1.5, 1.0, 0.5, 1.0), (0.30, 2.0, 1.4, 1.0, 1.4), (0.20, 1.2, 0.3, 2.2, 0.3), (0.20, 2.2, 0.2, 1.0, 0.2)]
    {
        let all = ArmConfig { cup_y, ..ArmConfig::default() };
        let hand = ArmConfig { cup_contact_parts: 1, ..all.clone() };
        let mut a = at(&all, s0, e0);
        let mut h = at(&hand, s0, e0);
        for _ in 0..150 {
            a.step(es, ee, 0.01).unwrap();
            h.step(es, ee, 0.01).unwrap();
            let (oa, oh) = (a.outputs(), h.outputs());
            assert_eq!(oa.shoulder.to_bits(), oh.shoulder.to_bits(), "the parameter must not change the physics");
            arm_only += (oa.cup_contact && !oh.cup_contact) as usize;
            hand_extra += (oh.cup_contact && !oa.cup_contact) as usize;
            both += (oa.cup_contact && oh.cup_contact) as usize;
        }
    }
    eprintln!("contact steps: arm only {arm_only}, hand {both}");
    assert!(arm_only >= 10, "steps where only the arm touches the cup: {arm_only}");
    assert!(both >= 10, "steps where the hand touches the cup: {both}");
    assert_eq!(hand_extra, 0, "the hand is part of the arm");
}

#[test]
fn gaze_start_target_sets_the_first_gaze() {
    let d = ArmConfig::default();
    let right = ArmConfig { gaze_start_target: [0.15, 0.20, -0.02], ..d.clone() };
    let mut a = ArmPlant::new(&d).unwrap();
    let mut b = ArmPlant::new(&right).unwrap();
    let (a0, b0) = (a.outputs(), b.outputs());
    assert!(a0.gaze_pan.abs() < 1e-12);
    assert!(b0.gaze_pan < deg(-20.0), "looking right is a negative pan: {}", b0.gaze_pan);
    for _ in 0..300 {
        a.step(PI / 2.0, PI / 2.0, 0.01).unwrap();
        b.step(PI / 2.0, PI / 2.0, 0.01).unwrap();
    }
    // the reflex brings both to the cup
    assert!((a.outputs().gaze_pan - b.outputs().gaze_pan).abs() < 1e-6);
    assert!((a.outputs().gaze_tilt - b.outputs().gaze_tilt).abs() < 1e-6);
}

#[test]
fn finger_stiffness_sets_the_fingertip_deflection() {
    let defl = |k: f64| {
        let cfg = ArmConfig { finger_stiffness: k, shoulder_start: 0.3, elbow_start: 0.3, ..free_cfg() };
        let mut p = ArmPlant::new(&cfg).unwrap();
        let mut m: f64 = 0.0;
        for _ in 0..60 {
            p.step(2.5, 2.0, 0.01).unwrap();
            m = m.max(p.finger_deflections()[0].abs());
        }
        m
    };
    let (soft, stiff) = (defl(0.25), defl(1.0));
    eprintln!("max finger deflection: 0.25 N m/rad {soft:.3} rad, 1.0 {stiff:.3} rad");
    assert!(soft > 1.3 * stiff, "softer fingers deflect more: {soft} vs {stiff}");
}

#[test]
fn rapier_only_choices_are_refused_by_the_analytic_plant() {
    for cfg in [
        ArmConfig { mirror: true, ..ArmConfig::default() },
        ArmConfig { hand_scale: 1.2, ..ArmConfig::default() },
        ArmConfig { muscle_torque_max: 50.0, ..ArmConfig::default() },
        ArmConfig { joint_friction: 1.0, ..ArmConfig::default() },
        ArmConfig { cup_contact_parts: 1, ..ArmConfig::default() },
    ] {
        assert!(ArmPlantAnalytic::new(&cfg).is_err());
    }
    assert!(ArmPlantAnalytic::new(&ArmConfig::default()).is_ok());
}

#[test]
fn new_choices_are_validated() {
    let d = ArmConfig::default();
    for (cfg, field) in [
        (ArmConfig { hand_scale: 0.0, ..d.clone() }, "hand_scale"),
        (ArmConfig { cup_friction: -0.1, ..d.clone() }, "cup_friction"),
        (ArmConfig { handle_restitution: 1.5, ..d.clone() }, "handle_restitution"),
        (ArmConfig { muscle_torque_max: f64::NAN, ..d.clone() }, "muscle_torque_max"),
        (ArmConfig { joint_friction: -1.0, ..d.clone() }, "joint_friction"),
        (ArmConfig { cup_contact_parts: 2, ..d.clone() }, "cup_contact_parts"),
        (ArmConfig { handle_angle: f64::INFINITY, ..d.clone() }, "handle_angle"),
    ] {
        match cfg.validate() {
            Err(ModelError::InvalidConfig { field: f, .. }) => assert_eq!(f, field),
            other => panic!("{field}: {other:?}"),
        }
    }
}
