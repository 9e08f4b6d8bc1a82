//! scratch: substep census of a replayed run
#[path = "recorded/mod.rs"]
mod recorded;
use reach_models::*;
fn main() {
    let mut args = std::env::args().skip(1);
    let dir = std::path::PathBuf::from(args.next().unwrap());
    let recorded::Recorded { starts, steps } = recorded::load(&dir);
    let mut cfg = ArmConfig { mirror: true, hand_scale: 1.3, handle_radius: 0.03, ..ArmConfig::default() };
    if let Some(m) = args.next() { cfg.max_substeps = m.parse().unwrap(); }
    let mut p = ArmPlant::new(&cfg).unwrap();
    let mut hist = [0u64; 20];
    let mut cur = usize::MAX; let mut contacts = 0;
    for &(trial, s, e) in &steps {
        if trial != cur { cur = trial; let (a, b) = starts[trial]; p.reset_to(a, b).unwrap(); }
        p.step(s, e, 0.01).unwrap();
        hist[(p.last_substeps() as usize).min(19)] += 1;
        contacts += p.outputs().cup_contact as u64;
    }
    let total: u64 = hist.iter().enumerate().map(|(k, c)| k as u64 * c).sum();
        println!("{} steps, {contacts} with cup contact; substeps histogram {:?}; mean {:.3}", steps.len(), &hist[..], total as f64 / steps.len() as f64);
}
