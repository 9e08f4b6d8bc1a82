//! Fast hands against the cup and the handle: does the plant need
//! continuous collision detection, and which contact prediction distance?
//!
//! The speeds training reaches were measured on a recorded run of the shipped protocol
//! (`reach train --trace`, then `cargo run --release -p reach-models --example
//! contact_speeds -- RUN`): the hand's speed at the onset of a cup contact was at most
//! 3.80 m/s (p99.9 2.79), at a handle contact 4.59 m/s (p99.9 3.89); 8.79 m/s at most in
//! free motion. The scenarios here drive the hand into the cup from its left and into the
//! handle from its right with EP jumps, and keep those whose contact begins at up to
//! [`TRAINING_MAX`] m/s.
//!
//! Findings, asserted below (the plant as shipped: impact substeps, `crate::impact`):
//! - Impact substeps halve the worst penetration at training speeds: cup 10.9 mm and handle
//!   9.0 mm against 21.8 / 24.4 mm with a fixed single substep (`max_substeps` 1, the plant
//!   before them), and over all the scenarios' speeds 35 mm against 67 mm. Four fixed
//!   substeps do better still (5 / 6 mm) at four times the cost of every step.
//! - CCD still helps: this rapier (0.36) sweeps fast dynamic bodies against fixed colliders on
//!   its own (`max_ccd_substeps` 1, its default); switched off (0), the hand sinks up to
//!   5 mm deeper into the cup and 9 mm into the handle at training speeds. It stays on
//!   (about 6 % of the plant's instructions, callgrind on a replay).
//! - The prediction distance: at 0.005 m the contacts come too late and the arm sinks about
//!   5 mm deeper into the cup than at the shipped 0.02 m (rapier's default), which the
//!   impact rule's substep travel is tied to (`impact::PREDICTION_DISTANCE`).

use reach_models::*;

/// The fastest contact onset in the recorded training run (handle, 4.59 m/s), rounded up.
const TRAINING_MAX: f64 = 4.6;

/// Deepest penetrations of one scenario, and the hand's speed when contact began.
struct Hit {
    onset_speed: f64,
    cup: f64,
    handle: f64,
    trajectory: Vec<u64>,
}

fn wrist(cfg: &ArmConfig, s: f64, e: f64) -> [f64; 2] {
    let (l1, l2) = (cfg.upper_arm_length, cfg.forearm_length);
    [l1 * s.cos() + l2 * (s + e).cos(), l1 * s.sin() + l2 * (s + e).sin()]
}

/// One second of a constant EP from a start posture, with rapier's CCD on or off and a
/// prediction distance; `None` when the start touches or nothing is touched.
fn drive(substeps: u32, start: (f64, f64), ep: (f64, f64), ccd: bool, prediction: f64) -> Option<Hit> {
    drive_with(ArmConfig { substeps, ..ArmConfig::default() }, start, ep, ccd, prediction)
}

fn drive_with(cfg: ArmConfig, start: (f64, f64), ep: (f64, f64), ccd: bool, prediction: f64) -> Option<Hit> {
    let cfg = ArmConfig { shoulder_start: start.0, elbow_start: start.1, ..cfg };
    let mut p = ArmPlant::new(&cfg).ok()?;
    let o = p.outputs();
    if o.cup_contact || o.handle_contact {
        return None;
    }
    p.set_contact_options(ccd, prediction);
    let (mut pw, mut pt) = (wrist(&cfg, o.shoulder, o.elbow), [o.fingertip[0], o.fingertip[1]]);
    let mut hit = Hit { onset_speed: f64::NAN, cup: 0.0, handle: 0.0, trajectory: Vec::new() };
    for _ in 0..100 {
        // A diverged step (ModelError::Diverged: these EP jumps are up to 2 rad) ends the
        // scenario unused, like one that touches nothing: its state is not physics.
        match p.step(ep.0, ep.1, 0.01) {
            Ok(()) => {}
            Err(ModelError::Diverged { .. }) => return None,
            Err(e) => panic!("{e}"),
        }
        let o = p.outputs();
        let (w, t) = (wrist(&cfg, o.shoulder, o.elbow), [o.fingertip[0], o.fingertip[1]]);
        let v = (w[0] - pw[0]).hypot(w[1] - pw[1]).max((t[0] - pt[0]).hypot(t[1] - pt[1])) / 0.01;
        (pw, pt) = (w, t);
        if (o.cup_contact || o.handle_contact) && hit.onset_speed.is_nan() {
            hit.onset_speed = v;
        }
        hit.cup = hit.cup.max(p.cup_penetration());
        hit.handle = hit.handle.max(p.handle_penetration());
        hit.trajectory.extend([o.shoulder.to_bits(), o.elbow.to_bits(), o.cup_contact as u64, o.handle_contact as u64]);
    }
    (!hit.onset_speed.is_nan()).then_some(hit)
}

/// Start postures and EPs (rad): from the cup's left towards it, from the handle's right
/// towards it.
fn scenarios() -> Vec<((f64, f64), (f64, f64))> {
    let mut v = Vec::new();
    for s0 in [1.2, 1.6, 2.0, 2.4] {
        for e0 in [0.3, 0.8, 1.4] {
            for eps in [0.0, 0.4, 0.8] {
                for epe in [0.0, 0.7, 1.4, 2.0] {
                    v.push(((s0, e0), (eps, epe)));
                }
            }
        }
    }
    for s0 in [0.0, 0.3, 0.6] {
        for e0 in [0.3, 0.8, 1.4] {
            for eps in [1.2, 1.8, 2.4] {
                for epe in [0.0, 0.7, 1.4, 2.0] {
                    v.push(((s0, e0), (eps, epe)));
                }
            }
        }
    }
    v
}

/// Without rapier's automatic CCD (fast dynamic bodies swept against the fixed cup and
/// handle) contacts at training speeds begin later and the hand sinks deeper: compared
/// scenario by scenario, CCD prevents several millimetres more penetration, into the cup
/// and into the handle, than it ever adds. So it stays on.
#[test]
fn ccd_keeps_fast_hands_out_of_cup_and_handle() {
    let (mut compared, mut prevented, mut added) = (0, [0.0f64; 2], [0.0f64; 2]);
    for (start, ep) in scenarios() {
        let (Some(on), Some(off)) = (drive(1, start, ep, true, 0.02), drive(1, start, ep, false, 0.02)) else {
            continue;
        };
        if on.onset_speed > TRAINING_MAX {
            continue;
        }
        compared += 1;
        for (k, (a, b)) in [(off.cup, on.cup), (off.handle, on.handle)].into_iter().enumerate() {
            prevented[k] = prevented[k].max(a - b);
            added[k] = added[k].max(b - a);
        }
    }
    let mm = |v: [f64; 2]| format!("cup {:.1} mm, handle {:.1} mm", v[0] * 1e3, v[1] * 1e3);
    eprintln!("{compared} contacts at training speeds: CCD prevents up to {}, adds up to {}", mm(prevented), mm(added));
    assert!(compared > 50, "only {compared} contacts at training speeds");
    for k in 0..2 {
        assert!(
            prevented[k] > 0.004 && added[k] < 0.5 * prevented[k],
            "CCD prevents {}, adds {}",
            mm(prevented),
            mm(added)
        );
    }
}

/// The worst penetrations over the scenarios: (at training speeds: count, fastest onset,
/// cup, handle; at any speed: the deepest of both), m.
fn worst_of(cfg: &ArmConfig, ccd: bool, prediction: f64) -> (usize, f64, f64, f64, f64) {
    let mut w = (0, 0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for (start, ep) in scenarios() {
        if let Some(h) = drive_with(cfg.clone(), start, ep, ccd, prediction) {
            w.4 = w.4.max(h.cup).max(h.handle);
            if h.onset_speed <= TRAINING_MAX {
                w = (w.0 + 1, w.1.max(h.onset_speed), w.2.max(h.cup), w.3.max(h.handle), w.4);
            }
        }
    }
    eprintln!(
        "substeps {}..{}, CCD {ccd}, prediction {prediction} m: {} contacts up to {:.2} m/s; deepest: cup {:.1} mm, handle {:.1} mm; at any speed {:.1} mm",
        cfg.substeps,
        cfg.max_substeps,
        w.0,
        w.1,
        w.2 * 1e3,
        w.3 * 1e3,
        w.4 * 1e3
    );
    w
}

#[test]
fn impact_substeps_keep_fast_hands_out_of_the_cup_and_the_handle() {
    let cfg = ArmConfig::default();
    let shipped = worst_of(&cfg, true, 0.02);
    assert!(shipped.0 > 50 && shipped.1 > 0.8 * TRAINING_MAX, "the scenarios must reach training speeds: {shipped:?}");
    // no pass-through: the deepest point stays well short of the cup's axis
    assert!(shipped.2 < 0.4 * cfg.cup_radius, "the arm sank {:.1} mm into the cup", shipped.2 * 1e3);
    let fixed = worst_of(&ArmConfig { max_substeps: 1, ..cfg.clone() }, true, 0.02);
    for (k, what) in [(2, "cup"), (3, "handle"), (4, "any speed")] {
        let (a, b) = ([shipped.2, shipped.3, shipped.4][k - 2], [fixed.2, fixed.3, fixed.4][k - 2]);
        assert!(a < 0.67 * b, "{what}: {:.1} mm with impact substeps against {:.1} mm with one", a * 1e3, b * 1e3);
    }
    // a shorter prediction distance lets the arm sink clearly deeper
    let short = worst_of(&cfg, true, 0.005);
    assert!(short.2 > shipped.2 + 0.003, "0.005 m: cup {:.1} mm against {:.1} mm", short.2 * 1e3, shipped.2 * 1e3);
    // for the record: what four fixed substeps buy
    let four = worst_of(&ArmConfig { substeps: 4, max_substeps: 4, ..cfg.clone() }, true, 0.02);
    assert!(
        four.2 < shipped.2 && four.3 < shipped.3,
        "4 substeps: cup {:.1} mm, handle {:.1} mm",
        four.2 * 1e3,
        four.3 * 1e3
    );
}
