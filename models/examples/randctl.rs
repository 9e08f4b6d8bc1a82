//! scratch: random controller divergence census
use reach_models::*;
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let trials: usize = args.get(1).map(|s| s.parse().unwrap()).unwrap_or(200);
    let mode: &str = args.get(2).map(|s| s.as_str()).unwrap_or("default");
    let mut x = 12345u64;
    let mut rnd = move || {
        x = x.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (x >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut cfg = ArmConfig::default();
    for kv in std::env::var("CFG").unwrap_or_default().split_whitespace() { let (k,v)=kv.split_once("=").unwrap(); let v: f64 = v.parse().unwrap(); match k { "fj" => cfg.finger_joints = v as u32, "cf" => cfg.contact_frequency = v, "sub" => cfg.substeps = v as u32, "fs" => cfg.finger_stiffness = v, "tmax" => cfg.muscle_torque_max = v, "mss" => cfg.max_substeps = v as u32, "cx" => cfg.cup_x = v, "cy" => cfg.cup_y = v, _ => panic!("{k}") } }
    if mode == "cal" { cfg.mirror = true; cfg.hand_scale = 1.3; cfg.handle_radius = 0.03; }
    let mut div = 0; let mut npen = 0; let mut maxpen: f64 = 0.0; let mut nf = 0; let mut maxf: f64 = 0.0; let mut maxf_in: f64 = 0.0; let mut maxv_out: f64 = 0.0; let mut nbeyond = 0; let mut ncup = 0; let mut divcup = 0; let mode2: &str = args.get(3).map(|s| s.as_str()).unwrap_or("all");
    let mut maxv: f64 = 0.0; let mut maxout: f64 = 0.0;
    for t in 0..trials {
        cfg.shoulder_start = rnd() * SHOULDER_MAX;
        cfg.elbow_start = rnd() * ELBOW_MAX;
        let mut p = match ArmPlant::new(&cfg) { Ok(p) => p, Err(e) => { eprintln!("{e}"); continue } };
        let incup = p.outputs().cup_contact || p.outputs().handle_contact; if incup { ncup += 1; } if incup && mode2 == "skip" { continue; }
        let (mut s, mut e) = (0.0, 0.0);
        let mut hold = 0;
        let mut hist: Vec<(f64,f64,ArmOutputs)> = vec![];
        for k in 0..300 {
            if hold == 0 { s = -1.0 + rnd() * (SHOULDER_MAX + 2.0); e = -1.0 + rnd() * (ELBOW_MAX + 2.0); hold = 1 + (rnd() * 60.0) as usize; }
            hold -= 1;
            let r = p.step(s, e, 0.01); if std::env::var("TRACE").ok().and_then(|v| v.parse::<usize>().ok()) == Some(t) { let o = p.outputs(); eprintln!("{k:3} ep {s:.3} {e:.3} q {:8.4} {:8.4} v {:8.2} {:8.2} cup {} h {} pen {:.4} {:.4} fd {:?} c {:?}", o.shoulder, o.elbow, o.shoulder_velocity, o.elbow_velocity, o.cup_contact as u8, o.handle_contact as u8, p.cup_penetration(), p.handle_penetration(), p.finger_deflections(), p.debug_contacts().iter().map(|(i,d)| format!("{i}:{d:.3}")).collect::<Vec<_>>()); }
            match r {
                Ok(()) => { let o = p.outputs(); if !incup { let pen = p.cup_penetration().max(p.handle_penetration()); maxpen = maxpen.max(pen); if pen > 0.02 && npen < 5 { npen += 1; eprintln!("pen {pen:.4} trial {t} step {k} cup {:.4} handle {:.4}", p.cup_penetration(), p.handle_penetration()); } } let vv = o.shoulder_velocity.abs().max(o.elbow_velocity.abs()); for f in p.finger_deflections() { if f.abs() > 3.0 && !incup && nf < 3 { nf += 1; eprintln!("finger {f:.2} trial {t} step {k}"); } if incup { maxf_in = maxf_in.max(f.abs()); } else { maxf = maxf.max(f.abs()); } } if !incup { maxv_out = maxv_out.max(vv); } if vv > 70.0 { eprintln!("fast {vv:.1} trial {t} step {k} incup {incup}"); } maxv = maxv.max(vv);
                    let b = (-o.shoulder).max(o.shoulder - SHOULDER_MAX).max(-o.elbow).max(o.elbow-ELBOW_MAX); maxout = maxout.max(b); if b > 0.1 { nbeyond += 1; if nbeyond < 6 { eprintln!("beyond {b:.3} trial {t} step {k} incup {incup} q {:.3} {:.3}", o.shoulder, o.elbow); } }
                    hist.push((s,e,o)); }
                Err(err) => { div += 1; if incup { divcup += 1; } if div <= 8 && !incup { eprintln!("trial {t} step {k}: start {:.3},{:.3}: {err}", cfg.shoulder_start, cfg.elbow_start);
                    for h in hist.iter().rev().take(4).rev() { eprintln!("   ep {:.3} {:.3} q {:.4} {:.4} v {:.2} {:.2} cup {} h {}", h.0,h.1,h.2.shoulder,h.2.elbow,h.2.shoulder_velocity,h.2.elbow_velocity,h.2.cup_contact,h.2.handle_contact); } }
                    break }
            }
        }
    }
    println!("max penetration (outside-cup starts) {maxpen:.4} m");
    println!("max finger deflection {maxf:.3} (in-cup starts {maxf_in:.3}); max |v| outside-cup starts {maxv_out:.1}");
    println!("{mode}: steps beyond 0.1: {nbeyond}; starts in cup {ncup}, diverged among them {divcup}; {div} of {trials} trials diverged; max |v| {maxv:.1} rad/s, max beyond range {maxout:.4} rad");
}
