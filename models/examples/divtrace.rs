//! scratch: trace one diverging case
use reach_models::*;
fn main() {
    let a: Vec<f64> = std::env::args().skip(1).map(|s| s.parse().unwrap()).collect();
    let mut cfg = ArmConfig::default();
    cfg.shoulder_start = a[0]; cfg.elbow_start = a[1];
    if a.len() > 4 { cfg.finger_joints = a[4] as u32; }
    let mut p = ArmPlant::new(&cfg).unwrap();
    for k in 0..40 {
        let r = p.step(a[2], a[3], 0.01);
        let o = p.outputs();
        println!("{k:3} q {:8.4} {:8.4} v {:8.2} {:8.2} cup {} h {} pen {:.4} {:.4} fd {:?} contacts {:?} {}", o.shoulder, o.elbow, o.shoulder_velocity, o.elbow_velocity, o.cup_contact as u8, o.handle_contact as u8, p.cup_penetration(), p.handle_penetration(), p.finger_deflections(), p.debug_contacts().iter().map(|(i,d)| format!("{i}:{d:.4}")).collect::<Vec<_>>(), if r.is_err() {"ERR"} else {""});
        if r.is_err() { break }
    }
}
