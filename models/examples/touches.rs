//! Geometry and touch analyses for the calibration (docs/calibration.md).
//!
//! ```sh
//! # replay a run's evaluation trajectories through the plant: which hand part touched the
//! # handle (Fig. 6: fingers or palm; the plant's own report, `ArmOutputs::handle_touch`,
//! # beside one computed here from the geometry after the step), cup-contact steps, and a
//! # check that the replay is exact
//! cargo run --release -p reach-models --example touches -- replay RUN [trained|before|after_3_contacts]
//! # the joint space: share of postures on the cup / on the handle, the handle region
//! cargo run --release -p reach-models --example touches -- map [name=value ...]
//! # one posture (deg): fingertip, cup and handle touches, the touching hand parts
//! cargo run --release -p reach-models --example touches -- posture S_DEG E_DEG [name=value ...]
//! ```
//!
//! `name=value` sets an ArmPlant parameter by its FMU name (as `reach --set plant.NAME=VALUE`);
//! `replay` takes the plant overrides from RUN/run.json.

use reach_models::{ArmConfig, ArmPlant};

fn set(cfg: &mut ArmConfig, name: &str, value: &str) {
    let v: f64 = match value {
        "true" => 1.0,
        "false" => 0.0,
        _ => value.parse().unwrap_or_else(|_| panic!("{name}={value}: not a number")),
    };
    match name {
        "kp" => cfg.kp = v,
        "kd" => cfg.kd = v,
        "upper_arm_length" => cfg.upper_arm_length = v,
        "forearm_length" => cfg.forearm_length = v,
        "cup_x" => cfg.cup_x = v,
        "cup_y" => cfg.cup_y = v,
        "cup_radius" => cfg.cup_radius = v,
        "handle_radius" => cfg.handle_radius = v,
        "substeps" => cfg.substeps = v as u32,
        "finger_joints" => cfg.finger_joints = v as u32,
        "handle_angle" => cfg.handle_angle = v,
        "mirror" => cfg.mirror = v != 0.0,
        "hand_scale" => cfg.hand_scale = v,
        "cup_friction" => cfg.cup_friction = v,
        "cup_restitution" => cfg.cup_restitution = v,
        "handle_friction" => cfg.handle_friction = v,
        "handle_restitution" => cfg.handle_restitution = v,
        "contact_frequency" => cfg.contact_frequency = v,
        "muscle_torque_max" => cfg.muscle_torque_max = v,
        "joint_friction" => cfg.joint_friction = v,
        "cup_contact_parts" => cfg.cup_contact_parts = v as u32,
        "gaze_start_x" => cfg.gaze_start_target[0] = v,
        "gaze_start_y" => cfg.gaze_start_target[1] = v,
        "gaze_start_z" => cfg.gaze_start_target[2] = v,
        "finger_stiffness" => cfg.finger_stiffness = v,
        "max_substeps" => cfg.max_substeps = v as u32,
        _ => panic!("unknown ArmPlant parameter {name}"),
    }
}

fn config_from(args: &[String]) -> ArmConfig {
    let mut cfg = ArmConfig::default();
    for a in args {
        let (n, v) = a.split_once('=').unwrap_or_else(|| panic!("{a}: expected name=value"));
        set(&mut cfg, n.trim_start_matches("plant."), v);
    }
    cfg.validate().unwrap();
    cfg
}

/// The plant's parameters of a run: run.json's `parameters.plant` (the system's bindings
/// after `--set`), or for run folders written before those were recorded, the
/// `plant.NAME=VALUE` entries of its `set` list. As `name=value` strings.
fn run_overrides(run_json: &str) -> Vec<String> {
    let run: serde_json::Value = serde_json::from_str(run_json).expect("run.json is not JSON");
    if let Some(p) = run["parameters"]["plant"].as_object() {
        return p.iter().map(|(k, v)| format!("{k}={v}")).collect();
    }
    run["config"]["set"]
        .as_array()
        .into_iter()
        .flatten()
        .filter_map(|s| s.as_str())
        .filter(|s| s.starts_with("plant."))
        .map(str::to_owned)
        .collect()
}

const PART: [&str; 6] = ["wrist", "palm", "index", "middle", "ring", "little"];

fn replay(dir: &str, cond: &str) {
    let run = std::fs::read_to_string(format!("{dir}/run.json")).expect("run.json");
    let over = run_overrides(&run);
    let cfg = config_from(&over);
    let text = std::fs::read_to_string(format!("{dir}/eval_{cond}.csv")).expect("eval csv");
    let mut lines = text.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |n: &str| head.iter().position(|h| *h == n).unwrap_or_else(|| panic!("column {n}"));
    let (ct, cs0, ce0, cs, ce, eps, epe) = (
        col("trial"),
        col("start_shoulder_deg"),
        col("start_elbow_deg"),
        col("shoulder"),
        col("elbow"),
        col("ep_shoulder"),
        col("ep_elbow"),
    );
    let mut trials: Vec<(usize, Vec<Vec<f64>>)> = Vec::new();
    for l in lines {
        let f: Vec<f64> = l.split(',').map(|x| x.parse().unwrap_or(f64::NAN)).collect();
        let t = f[ct] as usize;
        if trials.last().map(|x| x.0) != Some(t) {
            trials.push((t, Vec::new()));
        }
        trials.last_mut().unwrap().1.push(f);
    }
    let (mut fingers, mut palm, mut wrist, mut reached, mut max_err) = (0, 0, 0, 0, 0.0f64);
    let mut cup_steps_total = 0;
    let mut per_part = [0usize; 6];
    let mut along: Vec<f64> = Vec::new();
    println!("trial,start_shoulder_deg,start_elbow_deg,reached,cycles,cup_steps,first_part,fingertip,geometric_part,geometric_fingertip,substeps,parts,tip_x,tip_y");
    for (t, rows) in &trials {
        let r0 = &rows[0];
        let c = ArmConfig { shoulder_start: r0[cs0].to_radians(), elbow_start: r0[ce0].to_radians(), ..cfg.clone() };
        let mut p = ArmPlant::new(&c).unwrap();
        let (mut cup_steps, mut parts, mut touched) = (0, Vec::new(), false);
        let (mut reported, mut geometric, mut substeps) = (None, None, 0);
        for k in 0..rows.len() - 1 {
            p.step(rows[k][eps], rows[k][epe], 0.01).unwrap();
            let o = p.outputs();
            max_err = max_err.max((o.shoulder - rows[k + 1][cs]).abs()).max((o.elbow - rows[k + 1][ce]).abs());
            cup_steps += o.cup_contact as usize;
            if o.handle_contact {
                parts = p.handle_touching_parts();
                touched = true;
                reported = o.handle_touch;
                substeps = p.last_substeps();
                geometric =
                    deepest(&p, &c, &parts).map(|q| (q, finger_position(&p, &c, &[q]).is_some_and(|t| t >= 2.0 / 3.0)));
                if let Some(t) = finger_position(&p, &c, &parts) {
                    along.push(t);
                }
                break;
            }
        }
        cup_steps_total += cup_steps;
        if touched {
            reached += 1;
            for &q in &parts {
                per_part[q] += 1;
            }
            if parts.iter().any(|&q| q >= 2) {
                fingers += 1;
            } else if parts.contains(&1) {
                palm += 1;
            } else {
                wrist += 1;
            }
        }
        let o = p.outputs();
        println!(
            "{t},{:.2},{:.2},{},{},{cup_steps},{},{},{},{},{substeps},{},{:.4},{:.4}",
            r0[cs0],
            r0[ce0],
            touched as u8,
            rows.len() - 1,
            reported.map(|h| h.part.name()).unwrap_or("-"),
            reported.map(|h| (h.fingertip as u8).to_string()).unwrap_or_default(),
            geometric.map(|(q, _)| PART[q]).unwrap_or("-"),
            geometric.map(|(_, tip)| (tip as u8).to_string()).unwrap_or_default(),
            parts.iter().map(|&q| PART[q]).collect::<Vec<_>>().join("+"),
            o.fingertip[0],
            o.fingertip[1]
        );
    }
    eprintln!(
        "{dir} {cond}: {} trials, {reached} reached; the handle touched by a finger in {fingers}, by the palm only in {palm}, the wrist only in {wrist}; \
         parts {:?}; {cup_steps_total} cup-contact steps; replay max angle error {max_err:.2e} rad; plant overrides {over:?}",
        trials.len(),
        PART.iter().zip(per_part).map(|(n, c)| format!("{n} {c}")).collect::<Vec<_>>()
    );
    let tips = along.iter().filter(|&&t| t >= 2.0 / 3.0).count();
    eprintln!(
        "  finger touches: the handle centre projects onto the finger at {} (0 base, 1 tip); in the distal third (fingertip touches): {tips} of {reached} reached trials",
        along.iter().map(|t| format!("{t:.2}")).collect::<Vec<_>>().join(" ")
    );
}

/// Of the hand parts that intersect the handle (`handle_touching_parts` indices), the one
/// reaching deepest into it: the smallest distance from the part to the handle's centre
/// (parry's point query on the part's shape), as the handle's radius minus that is its depth.
fn deepest(p: &ArmPlant, cfg: &ArmConfig, parts: &[usize]) -> Option<usize> {
    let poses = p.arm_collider_poses();
    let h = cfg.simulated().handle_centre();
    let centre = rapier3d::prelude::Vector::new(h[0] as f32, h[1] as f32, h[2] as f32);
    parts
        .iter()
        .map(|&q| {
            let (shape, pose) = &poses[2 + q];
            (q, shape.distance_to_point(pose, centre, true))
        })
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(q, _)| q)
}

/// For a touch by a finger: where the handle centre projects onto that finger's axis,
/// 0 at the base and 1 at the tip (the first touching finger).
fn finger_position(p: &ArmPlant, cfg: &ArmConfig, parts: &[usize]) -> Option<f64> {
    let q = *parts.iter().find(|&&q| q >= 2)?;
    let poses = p.arm_collider_poses();
    // arm colliders: upper arm, forearm, then the hand's (wrist, palm, 4 fingers)
    let (shape, pose) = &poses[2 + q];
    let c = shape.as_capsule()?;
    let a = pose.transform_point(c.segment.a);
    let b = pose.transform_point(c.segment.b);
    let h = cfg.simulated().handle_centre();
    let (dx, dy) = ((b.x - a.x) as f64, (b.y - a.y) as f64);
    let t = (((h[0] - a.x as f64) * dx + (h[1] - a.y as f64) * dy) / (dx * dx + dy * dy)).clamp(0.0, 1.0);
    // the segment runs from base + r to tip - r; express t over the whole finger
    let len = cfg.hand().finger_length;
    let r = cfg.hand().finger_radius;
    Some((r + t * (len - 2.0 * r)) / len)
}

fn map(cfg: &ArmConfig) {
    let (ns, ne) = (181usize, 161usize);
    let (mut cup, mut handle, mut handle_free) = (0usize, 0usize, 0usize);
    let (mut ms, mut me) = (0.0, 0.0);
    for i in 0..ns {
        for j in 0..ne {
            let (s, e) = ((i as f64).to_radians(), (j as f64).to_radians());
            let o = ArmPlant::new(&ArmConfig { shoulder_start: s, elbow_start: e, ..cfg.clone() }).unwrap().outputs();
            cup += o.cup_contact as usize;
            handle += o.handle_contact as usize;
            if o.handle_contact && !o.cup_contact {
                handle_free += 1;
                ms += i as f64;
                me += j as f64;
            }
        }
    }
    let n = (ns * ne) as f64;
    println!(
        "joint space (1 deg grid): {:.1} % on the cup, {:.2} % on the handle, {:.2} % on the handle without the cup; handle region centred at ({:.1}, {:.1}) deg",
        100.0 * cup as f64 / n,
        100.0 * handle as f64 / n,
        100.0 * handle_free as f64 / n,
        ms / handle_free.max(1) as f64,
        me / handle_free.max(1) as f64
    );
    let g = (0..8).flat_map(|i| (0..8).map(move |j| ((i as f64 + 0.5) * 22.5, (j as f64 + 0.5) * 20.0)));
    let bad: Vec<(f64, f64)> = g
        .filter(|&(s, e)| {
            ArmPlant::new(&ArmConfig { shoulder_start: s.to_radians(), elbow_start: e.to_radians(), ..cfg.clone() })
                .unwrap()
                .outputs()
                .cup_contact
        })
        .collect();
    println!("{} of the 64 evaluation postures touch the cup: {bad:?}", bad.len());
    let c = cfg.fingertip_at(std::f64::consts::FRAC_PI_2, 80f64.to_radians());
    let h = cfg.handle_centre();
    println!(
        "central posture (90, 80) deg: fingertip ({:.3}, {:.3}) m; handle centre ({:.3}, {:.3}) m; cup ({:.3}, {:.3}) r {:.3}",
        c[0], c[1], h[0], h[1], cfg.cup_x, cfg.cup_y, cfg.cup_radius
    );
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.first().map(|s| s.as_str()) {
        Some("replay") => replay(&args[1], args.get(2).map(|s| s.as_str()).unwrap_or("trained")),
        Some("map") => map(&config_from(&args[1..])),
        Some("posture") => {
            let (s, e): (f64, f64) = (args[1].parse().unwrap(), args[2].parse().unwrap());
            let cfg = config_from(&args[3..]);
            let p = ArmPlant::new(&ArmConfig { shoulder_start: s.to_radians(), elbow_start: e.to_radians(), ..cfg })
                .unwrap();
            let o = p.outputs();
            println!(
                "({s}, {e}) deg: fingertip ({:.4}, {:.4}) m, cup {}, handle {} {:?}",
                o.fingertip[0],
                o.fingertip[1],
                o.cup_contact,
                o.handle_contact,
                p.handle_touching_parts().iter().map(|&q| PART[q]).collect::<Vec<_>>()
            );
        }
        _ => eprintln!("usage: touches replay RUN [condition] | map [name=value ...] | posture S E [name=value ...]"),
    }
}
