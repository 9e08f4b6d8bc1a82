//! The paper's numbers the report compares with (Caligiore et al. 2010, Sect. III;
//! summarised in docs/paper.md).

/// Mean time to reach in the three evaluation conditions (Fig. 3a), s.
pub const PAPER_TIMES: [(&str, f64); 3] = [("before", 1.79), ("after_3_contacts", 1.40), ("trained", 0.47)];
/// Trained trials of 64 that hit the cup before the handle (Fig. 4b).
pub const PAPER_CUP_HITS: u32 = 13;
pub const PAPER_TRIALS: u32 = 64;
/// Fig. 8: the actual angle follows the EP's inversion about 0.1 s (shoulder) and
/// 0.06 s (elbow) later.
pub const PAPER_LEAD_SHOULDER_S: f64 = 0.10;
pub const PAPER_LEAD_ELBOW_S: f64 = 0.06;
/// Fig. 7: ability levels and cycles of the exploration test.
pub const FIG7_ABILITIES: [f64; 4] = [0.1, 0.3, 0.6, 0.9];
pub const FIG7_CYCLES: u32 = 3000;
/// The paper's eye: 25 cm above the shoulder, leaning forward 10 cm (Sect. II-A1).
pub const PAPER_EYE_XY: (f64, f64) = (0.0, 0.10);
/// The posture of Fig. 7's clamped EP and Fig. 8's trial: 90/90 deg.
pub const POSTURE_90_90_DEG: (f64, f64) = (90.0, 90.0);

/// The label of an evaluation condition in tables and figures.
pub fn condition_label(c: &str) -> &'static str {
    match c {
        "before" => "before learning",
        "after_3_contacts" => "after 3 contacts",
        "trained" => "after training",
        _ => "other",
    }
}
