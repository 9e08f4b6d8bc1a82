//! Reset, clone and serialization round trips; the task geometry (evaluation postures, the
//! straight line through the cup); the eye; input validation.

use reach_models::*;

fn ep_sequence(n: usize, seed: u64) -> Vec<(f64, f64)> {
    let mut x = seed;
    let mut rnd = move || {
        x = x.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((x >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    };
    let (mut s, mut e) = (1.57, 1.57);
    (0..n)
        .map(|i| {
            if i % 15 == 0 {
                s = (s + 0.6 * rnd()).clamp(0.0, 3.2);
                e = (e + 0.6 * rnd()).clamp(-0.1, 2.9);
            }
            (s, e)
        })
        .collect()
}

fn run(p: &mut ArmPlant, seq: &[(f64, f64)]) -> Vec<ArmOutputs> {
    seq.iter()
        .map(|&(s, e)| {
            p.step(s, e, 0.01).unwrap();
            p.outputs()
        })
        .collect()
}

fn bits(o: &[ArmOutputs]) -> Vec<u64> {
    o.iter()
        .flat_map(|o| {
            [
                o.shoulder.to_bits(),
                o.elbow.to_bits(),
                o.shoulder_velocity.to_bits(),
                o.elbow_velocity.to_bits(),
                o.gaze_pan.to_bits(),
                o.gaze_tilt.to_bits(),
                o.fingertip[0].to_bits(),
                o.fingertip[1].to_bits(),
                o.fingertip[2].to_bits(),
                o.handle_contact as u64,
                o.cup_contact as u64,
            ]
        })
        .collect()
}

#[test]
fn reset_is_bit_identical_to_fresh_plant() {
    for joints in [1u32, 4, 0] {
        let cfg = ArmConfig { finger_joints: joints, ..ArmConfig::default() };
        // sweep the hand into the cup first (contacts in the history), then a random walk
        let mut seq = vec![(1.5, 1.0); 40];
        seq.extend(vec![(0.5, 1.0); 60]);
        seq.extend(ep_sequence(300, 3));
        let mut fresh = ArmPlant::new(&cfg).unwrap();
        let o_fresh0 = fresh.outputs();
        let ref_run = run(&mut fresh, &seq);
        assert!(ref_run.iter().any(|o| o.cup_contact), "the sequence should involve cup contacts");
        // a plant with a different history, then reset
        let mut p = ArmPlant::new(&cfg).unwrap();
        run(&mut p, &ep_sequence(777, 99));
        p.reset();
        assert_eq!(bits(&[p.outputs()]), bits(&[o_fresh0]));
        assert_eq!(bits(&run(&mut p, &seq)), bits(&ref_run), "finger_joints {joints}");
        p.reset();
        assert_eq!(bits(&run(&mut p, &seq)), bits(&ref_run), "second reset, finger_joints {joints}");
    }
}

/// A plant reset to a new cup place (and posture) is bit-identical to a plant built there:
/// its state bytes and every output over a sequence with cup contacts; back at a place it had
/// before, the eye's reflex is all lookups (its memo came back) and the outputs are still
/// those of a fresh plant. Also for the mirrored arm, whose physics runs the reflected world.
#[test]
fn reset_to_a_new_place_is_bit_identical_to_a_plant_built_there() {
    for mirror in [false, true] {
        let base = ArmConfig { mirror, handle_angle: 0.6, ..ArmConfig::default() };
        let mut seq = vec![(1.5, 1.0); 40];
        seq.extend(vec![(0.5, 1.0); 60]);
        seq.extend(ep_sequence(300, 7));
        let mut p = ArmPlant::new(&base).unwrap();
        run(&mut p, &ep_sequence(200, 11));
        let places = [(0.04, 0.33), (-0.03, 0.27), (0.0, 0.30), (0.04, 0.33)];
        let mut memo_at_first = 0;
        for (k, &(x, y)) in places.iter().enumerate() {
            let cfg = ArmConfig { cup_x: x, cup_y: y, shoulder_start: 1.2, elbow_start: 0.9, ..base.clone() };
            p.reset_to_place(cfg.shoulder_start, cfg.elbow_start, x, y).unwrap();
            let mut fresh = ArmPlant::new(&cfg).unwrap();
            assert_eq!(p.config(), &cfg);
            assert_eq!(p.to_bytes(), fresh.to_bytes(), "state bytes at ({x}, {y}), mirror {mirror}");
            let memo = p.reflex_memo_len();
            let a = run(&mut p, &seq);
            assert!(a.iter().any(|o| o.cup_contact), "the sequence touches the cup at ({x}, {y})");
            assert_eq!(bits(&a), bits(&run(&mut fresh, &seq)), "outputs at ({x}, {y}), mirror {mirror}");
            match k {
                0 => {
                    assert_eq!(memo, 0, "a new place starts with an empty memo");
                    memo_at_first = p.reflex_memo_len();
                    assert!(memo_at_first > 5, "the reflex converged in {memo_at_first} memoized steps");
                }
                3 => {
                    assert_eq!(memo, memo_at_first, "back at the first place: its memo came back");
                    assert_eq!(p.reflex_memo_len(), memo_at_first, "all lookups");
                }
                _ => {}
            }
        }
        // a non-finite place is refused and leaves the plant as it was
        let before = p.to_bytes();
        assert!(p.reset_to_place(1.0, 1.0, f64::NAN, 0.3).is_err());
        assert_eq!(p.to_bytes(), before);
    }
}

#[test]
fn clone_and_bytes_round_trips_are_bit_identical() {
    for joints in [1u32, 4, 0] {
        let cfg = ArmConfig { finger_joints: joints, ..ArmConfig::default() };
        let seq = ep_sequence(600, 5);
        let mut p = ArmPlant::new(&cfg).unwrap();
        run(&mut p, &seq[..300]);
        let bytes = p.to_bytes();
        let mut cloned = p.clone();
        let mut restored = ArmPlant::from_bytes(&cfg, &bytes).unwrap();
        assert_eq!(bits(&[restored.outputs()]), bits(&[p.outputs()]));
        let a = run(&mut p, &seq[300..]);
        assert_eq!(bits(&run(&mut restored, &seq[300..])), bits(&a), "from_bytes, finger_joints {joints}");
        assert_eq!(bits(&run(&mut cloned, &seq[300..])), bits(&a), "clone, finger_joints {joints}");
        // re-serialising after identical histories gives identical bytes
        assert_eq!(restored.to_bytes(), p.to_bytes());
        // the restored plant resets like the original
        restored.reset();
        let mut fresh = ArmPlant::new(&cfg).unwrap();
        assert_eq!(bits(&run(&mut restored, &seq[..50])), bits(&run(&mut fresh, &seq[..50])));
    }
}

#[test]
fn bad_bytes_are_rejected_without_panic() {
    let cfg = ArmConfig::default();
    let mut p = ArmPlant::new(&cfg).unwrap();
    run(&mut p, &ep_sequence(50, 1));
    let good = p.to_bytes();
    assert!(ArmPlant::from_bytes(&cfg, &[]).is_err());
    assert!(ArmPlant::from_bytes(&cfg, b"hello world, not a state at all......").is_err());
    assert!(ArmPlant::from_bytes(&cfg, &good[..good.len() - 1]).is_err());
    let mut flipped = good.clone();
    let k = flipped.len() / 2;
    flipped[k] ^= 0x40;
    assert!(ArmPlant::from_bytes(&cfg, &flipped).is_err());
    let mut x = 1u64;
    for len in [36usize, 100, 1000, good.len()] {
        let junk: Vec<u8> = (0..len)
            .map(|_| {
                x = x.wrapping_mul(6364136223846793005).wrapping_add(1);
                (x >> 56) as u8
            })
            .collect();
        assert!(ArmPlant::from_bytes(&cfg, &junk).is_err());
        // junk with a valid header (magic, version, fingerprint, length, checksum) but garbage payload
        let mut forged = good[..12].to_vec();
        forged.extend_from_slice(&good[12..20]);
        forged.extend_from_slice(&(junk.len() as u64).to_le_bytes());
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        for &b in &junk {
            h ^= b as u64;
            h = h.wrapping_mul(0x100_0000_01b3);
        }
        forged.extend_from_slice(&h.to_le_bytes());
        forged.extend_from_slice(&junk);
        assert!(ArmPlant::from_bytes(&cfg, &forged).is_err(), "forged payload of {len} bytes accepted");
    }
    // a state of another configuration
    let other = ArmConfig { finger_joints: 0, ..ArmConfig::default() };
    let err = ArmPlant::from_bytes(&other, &good).err().unwrap();
    assert!(err.to_string().contains("different configuration"), "{err}");
    // and the good bytes still work
    assert!(ArmPlant::from_bytes(&cfg, &good).is_ok());
}

#[test]
fn non_finite_input_is_an_error_and_changes_nothing() {
    let cfg = ArmConfig::default();
    let mut p = ArmPlant::new(&cfg).unwrap();
    run(&mut p, &ep_sequence(30, 2));
    let before = p.to_bytes();
    let o = p.outputs();
    assert!(matches!(p.step(f64::NAN, 1.0, 0.01), Err(ModelError::NonFiniteInput { name: "ep_shoulder", .. })));
    assert!(matches!(p.step(1.0, f64::INFINITY, 0.01), Err(ModelError::NonFiniteInput { name: "ep_elbow", .. })));
    assert!(p.step(1.0, 1.0, 0.0).is_err());
    assert!(p.step(1.0, 1.0, -0.01).is_err());
    assert!(p.step(1.0, 1.0, f64::NAN).is_err());
    assert_eq!(p.to_bytes(), before);
    assert_eq!(bits(&[p.outputs()]), bits(&[o]));
}

#[test]
fn step_size_is_split_into_equal_physics_steps() {
    let cfg = ArmConfig::default();
    let mut a = ArmPlant::new(&cfg).unwrap();
    let mut b = ArmPlant::new(&cfg).unwrap();
    for _ in 0..20 {
        a.step(1.0, 0.5, 0.03).unwrap();
        for _ in 0..3 {
            b.step(1.0, 0.5, 0.01).unwrap();
        }
        let (oa, ob) = (a.outputs(), b.outputs());
        assert_eq!(
            bits(&[ArmOutputs { handle_contact: false, cup_contact: false, ..oa }]),
            bits(&[ArmOutputs { handle_contact: false, cup_contact: false, ..ob }])
        );
    }
    // fmpy-style step sizes from subtractions still make one physics step
    let mut c = ArmPlant::new(&cfg).unwrap();
    let mut d = ArmPlant::new(&cfg).unwrap();
    c.step(1.0, 0.5, 0.010000000000000009).unwrap();
    d.step(1.0, 0.5, 0.01).unwrap();
    assert!((c.outputs().shoulder - d.outputs().shoulder).abs() < 1e-6);
}

#[test]
fn validate_names_the_bad_field() {
    let cases: Vec<(ArmConfig, &str)> = vec![
        (ArmConfig { kp: f64::NAN, ..ArmConfig::default() }, "kp"),
        (ArmConfig { kd: -1.0, ..ArmConfig::default() }, "kd"),
        (ArmConfig { upper_arm_length: -0.1, ..ArmConfig::default() }, "upper_arm_length"),
        (ArmConfig { forearm_length: 0.0, ..ArmConfig::default() }, "forearm_length"),
        (ArmConfig { cup_radius: -0.04, ..ArmConfig::default() }, "cup_radius"),
        (ArmConfig { handle_radius: f64::INFINITY, ..ArmConfig::default() }, "handle_radius"),
        (ArmConfig { shoulder_start: 3.5, ..ArmConfig::default() }, "shoulder_start"),
        (ArmConfig { elbow_start: -0.1, ..ArmConfig::default() }, "elbow_start"),
        (ArmConfig { substeps: 0, ..ArmConfig::default() }, "substeps"),
        (ArmConfig { cup_x: 0.0, cup_y: 0.0, ..ArmConfig::default() }, "cup_x"),
    ];
    for (cfg, field) in cases {
        let e = cfg.validate().err().unwrap_or_else(|| panic!("{field} accepted"));
        assert!(matches!(&e, ModelError::InvalidConfig { field: f, .. } if *f == field), "{field}: {e}");
        assert!(e.to_string().contains(field));
        assert!(ArmPlant::new(&cfg).is_err());
    }
    ArmConfig::default().validate().unwrap();
}

/// Number of the 64 evaluation postures that intersect the cup with the default geometry
/// (documented in the README: these are skipped by the evaluation and counted).
const COLLIDING_EVAL_POSTURES: usize = 6;

#[test]
fn evaluation_postures_vs_cup() {
    for joints in [1u32, 4, 0] {
        let mut colliding = Vec::new();
        for (k, (s, e)) in evaluation_postures().into_iter().enumerate() {
            let cfg = ArmConfig { shoulder_start: s, elbow_start: e, finger_joints: joints, ..ArmConfig::default() };
            if ArmPlant::new(&cfg).unwrap().outputs().cup_contact {
                colliding.push((k, s.to_degrees(), e.to_degrees()));
            }
        }
        eprintln!("finger_joints {joints}: {} colliding: {colliding:?}", colliding.len());
        assert_eq!(colliding.len(), COLLIDING_EVAL_POSTURES, "{colliding:?}");
    }
}

/// The paper's point: from a start with the hand on the left of the cup, the straight line in
/// fingertip space to the handle passes through the cup.
#[test]
fn straight_line_from_left_start_to_handle_crosses_the_cup() {
    let cfg = ArmConfig::default();
    let h = cfg.handle_centre();
    let mut left_starts = 0;
    for (s, e) in evaluation_postures() {
        let c = ArmConfig { shoulder_start: s, elbow_start: e, ..ArmConfig::default() };
        let p = ArmPlant::new(&c).unwrap();
        let o = p.outputs();
        let t = o.fingertip;
        // on the left of the cup, within the cup's band of y
        if o.cup_contact || t[0] > cfg.cup_x - cfg.cup_radius || (t[1] - cfg.cup_y).abs() > cfg.cup_radius {
            continue;
        }
        left_starts += 1;
        // distance from the cup axis to the segment tip -> handle centre, in the plane
        let (dx, dy) = (h[0] - t[0], h[1] - t[1]);
        let u = (((cfg.cup_x - t[0]) * dx + (cfg.cup_y - t[1]) * dy) / (dx * dx + dy * dy)).clamp(0.0, 1.0);
        let d = (t[0] + u * dx - cfg.cup_x).hypot(t[1] + u * dy - cfg.cup_y);
        assert!(
            d < cfg.cup_radius,
            "start ({:.0}, {:.0}) deg: line passes {d} m from the axis",
            s.to_degrees(),
            e.to_degrees()
        );
    }
    assert!(left_starts >= 1, "no evaluation posture has the hand on the left of the cup");
    eprintln!("{left_starts} evaluation postures start on the left of the cup");
}

#[test]
fn gaze_reflex_converges_to_the_cup() {
    let cfg = ArmConfig::default();
    let mut p = ArmPlant::new(&cfg).unwrap();
    let o0 = p.outputs();
    let (p0, t0) = eye::look_at(cfg.eye_position, cfg.gaze_start_target);
    assert_eq!((o0.gaze_pan, o0.gaze_tilt), (p0, t0), "gaze starts on the working plane centre");
    let mut traj = vec![];
    for _ in 0..100 {
        p.step(1.0, 1.0, 0.01).unwrap();
        let o = p.outputs();
        traj.push((o.gaze_pan, o.gaze_tilt));
    }
    let (pan, tilt) = *traj.last().unwrap();
    // analytic direction to the cup's centre (axis, mid-height)
    let (ap, at) = eye::look_at(cfg.eye_position, [cfg.cup_x, cfg.cup_y, cfg.table_z + cfg.cup_height / 2.0]);
    eprintln!(
        "start ({:.2}, {:.2}) deg, after 100 steps ({:.3}, {:.3}) deg, direction to cup centre ({:.3}, {:.3}) deg; first steps {:?}",
        p0.to_degrees(), t0.to_degrees(), pan.to_degrees(), tilt.to_degrees(), ap.to_degrees(), at.to_degrees(),
        &traj[..4].iter().map(|(a, b)| (a.to_degrees(), b.to_degrees())).collect::<Vec<_>>()
    );
    // converged: the centroid of the cup's pixels is at the image centre
    let mut e = eye::Eye::new(
        cfg.eye_position,
        cfg.cup_x,
        cfg.cup_y,
        cfg.cup_radius,
        cfg.table_z,
        cfg.table_z + cfg.cup_height,
    );
    let c = e.cup_centroid(pan, tilt).unwrap();
    assert!((c[0] - 315.0).abs() < 1e-6 && (c[1] - 315.0).abs() < 1e-6, "{c:?}");
    // and the gaze points at the cup (the silhouette centroid is not exactly the centre's image:
    // perspective: 0.96 deg with the defaults; within 1.5 deg)
    assert!((pan - ap).abs() < 1.5f64.to_radians() && (tilt - at).abs() < 1.5f64.to_radians());
    // the cup is symmetric about the eye's x = 0 plane with the default geometry: pan = 0
    assert!(pan.abs() < 1e-9, "{pan}");
    // the gaze does not depend on the arm
    let mut q = ArmPlant::new(&ArmConfig { shoulder_start: 0.3, elbow_start: 2.0, ..cfg.clone() }).unwrap();
    for _ in 0..100 {
        q.step(2.5, 0.2, 0.01).unwrap();
    }
    assert_eq!((q.outputs().gaze_pan, q.outputs().gaze_tilt), (pan, tilt));
    // the default gaze range contains the whole trajectory
    let r = default_gaze_range(&cfg);
    for (a, b) in traj.iter().chain([(p0, t0)].iter()) {
        assert!(*a >= r.pan_min && *a <= r.pan_max && *b >= r.tilt_min && *b <= r.tilt_max);
    }
    eprintln!(
        "default gaze range: pan {:.2}..{:.2} deg, tilt {:.2}..{:.2} deg",
        r.pan_min.to_degrees(),
        r.pan_max.to_degrees(),
        r.tilt_min.to_degrees(),
        r.tilt_max.to_degrees()
    );
}

#[test]
fn gaze_pan_sign_convention() {
    // a cup on the left of the eye is foveated with positive pan
    let cfg = ArmConfig { cup_x: -0.15, cup_y: 0.30, ..ArmConfig::default() };
    let mut p = ArmPlant::new(&cfg).unwrap();
    for _ in 0..100 {
        p.step(1.57, 1.57, 0.01).unwrap();
    }
    let o = p.outputs();
    let (ap, at) = eye::look_at(cfg.eye_position, [cfg.cup_x, cfg.cup_y, cfg.table_z + cfg.cup_height / 2.0]);
    assert!(o.gaze_pan > 0.1 && (o.gaze_pan - ap).abs() < 2f64.to_radians(), "{} vs {ap}", o.gaze_pan);
    assert!(o.gaze_tilt < 0.0 && (o.gaze_tilt - at).abs() < 2f64.to_radians());
}
