//! "Do the paper's phenomena appear?": one row per claim of the paper (paper value, this run,
//! verdict), the world constraints of objective v2 (docs/calibration.md) first, and the numbers only this table needs: the arm-map cells the
//! exploration visits (Fig. 7) and where the ring-finger tip is when the handle is touched.

use std::collections::BTreeSet;

use super::cosims::Sims;
use super::doc::Doc;
use super::inputs::RunInputs;
use super::knowledge::SIDE;
use super::numbers::ReportNumbers;
use super::paper::*;
use crate::protocol::Ranges;
use crate::runfolder::trajectory::Sample;

/// The calibration's targets (docs/calibration.md; means over seeds; here checked on one run).
pub use crate::objective::{TARGET_AFTER_3_S, TARGET_BEFORE_S, TARGET_HITS_OF_64, TARGET_TRAINED_S};
/// Fig. 7 "covers the whole space": our criterion, at least this share of the arm map's
/// cells visited at A = 0.1 (the paper gives no number).
pub const COVERAGE_MIN: f64 = 0.75;
/// A handle touch counts as near the ring-finger tip within this distance of the handle's
/// surface (top view), m.
pub const TIP_NEAR_M: f64 = 0.01;
/// The command that replays an evaluation through the model crate and tells which hand
/// part touched (for plants that do not report it; it agrees with ArmPlant's outputs).
pub const TOUCHES_CMD: &str = "cargo run --release -p reach-models --example touches -- replay RUN trained";

/// The arm-map cell (nearest unit, 21 x 21) of each posture; the number of distinct ones.
pub fn cells_visited(joints: impl Iterator<Item = (f64, f64)>, r: &Ranges) -> usize {
    let unit = |x: f64, (a, b): (f64, f64)| ((x - a) / (b - a) * (SIDE - 1) as f64).round() as i64;
    joints
        .filter(|p| p.0.is_finite() && p.1.is_finite())
        .map(|p| (unit(p.0, r.shoulder), unit(p.1, r.elbow)))
        .collect::<BTreeSet<_>>()
        .len()
}

/// The ring-finger tip's distance (top view) from the handle's surface when the handle is
/// touched, m: the first sample of each trained trial with `handle_contact`.
fn tip_to_handle(rows: &[Sample], n: &ReportNumbers) -> Vec<f64> {
    let Some(g) = n.geometry else { return Vec::new() };
    let h = g.handle_centre();
    let mut seen = BTreeSet::new();
    let mut d: Vec<f64> = rows
        .iter()
        .filter(|r| r.handle_contact && seen.insert(r.trial))
        .map(|r| (r.x - h.0).hypot(r.y - h.1) - g.handle_radius)
        .collect();
    d.sort_by(f64::total_cmp);
    d
}

/// The numbers of this table that the figures do not compute.
pub fn measure(n: &mut ReportNumbers, inp: &RunInputs, sims: &Sims) {
    if let Some(runs) = &sims.fig7 {
        n.fig7_cells_a01 = runs
            .iter()
            .find(|(a, _)| (*a - FIG7_ABILITIES[0]).abs() < 1e-12)
            .map(|(_, rows)| cells_visited(rows.iter().map(|r| (r.shoulder, r.elbow)), &sims.ranges) as u32);
    }
    if !inp.before_rows.is_empty() {
        let trials: BTreeSet<usize> = inp.before_rows.iter().map(|r| r.trial).collect();
        let per: usize = trials
            .iter()
            .map(|&k| cells_visited(inp.before_rows.iter().filter(|r| r.trial == k).map(|r| r.joints), &sims.ranges))
            .sum();
        n.untrained_cells = Some(cells_visited(inp.before_rows.iter().map(|r| r.joints), &sims.ranges) as u32);
        n.untrained_cells_per_trial = Some(per as f64 / trials.len() as f64);
    }
    let d = tip_to_handle(&inp.trained_rows, n);
    if !d.is_empty() {
        n.touches_tip_near_handle = Some((d.iter().filter(|&&x| x <= TIP_NEAR_M).count() as u32, d.len() as u32));
        n.touch_tip_to_handle_median_m = Some(d[d.len() / 2]);
    }
}

fn verdict(ok: bool, why: &str) -> String {
    if ok {
        "yes".into()
    } else {
        format!("**no** ({why})")
    }
}

fn in_range(x: f64, r: (f64, f64)) -> bool {
    (r.0..=r.1).contains(&x)
}

/// The rows on the times and the cup hits.
fn time_rows(n: &ReportNumbers) -> Vec<Vec<String>> {
    let mut rows = Vec::new();
    let cond = |c: &str| n.conditions.get(c);
    let to =
        |c: &str| cond(c).map(|c| format!(", {} of {} time out", c.timeouts, c.valid_postures)).unwrap_or_default();
    let (tb, t3, tt) = (n.time("before"), n.time("after_3_contacts"), n.time("trained"));
    let r = TARGET_BEFORE_S;
    rows.push(vec![
        "untrained exploration is \"rather good\" (time to reach before learning)".into(),
        format!("{:.2} s", PAPER_TIMES[0].1),
        format!("{tb:.2} s{}", to("before")),
        verdict(in_range(tb, r), &format!("target {}-{} s", r.0, r.1)),
    ]);
    let r = TARGET_AFTER_3_S;
    rows.push(match cond("after_3_contacts") {
        Some(_) => vec![
            "three contacts already speed reaching up (\"scaffolding\": after 3 below untrained)".into(),
            format!("{:.2} s, below untrained", PAPER_TIMES[1].1),
            format!("{t3:.2} s ({:+.2} s against untrained){}", t3 - tb, to("after_3_contacts")),
            match (t3 < tb, in_range(t3, r)) {
                (true, true) => "yes".into(),
                (true, false) => format!("yes, below untrained; **no** in time (target {}-{} s)", r.0, r.1),
                (false, _) => verdict(false, "not below untrained"),
            },
        ],
        None => vec![
            "three contacts already speed reaching up".into(),
            format!("{:.2} s", PAPER_TIMES[1].1),
            "no third contact".into(),
            "**no** (not measured)".into(),
        ],
    });
    let r = TARGET_TRAINED_S;
    rows.push(vec![
        "trained reaching".into(),
        format!("{:.2} s", PAPER_TIMES[2].1),
        format!("{tt:.2} s{}", to("trained")),
        verdict(in_range(tt, r) && (t3.is_nan() || tt < t3), &format!("target {}-{} s, below after 3", r.0, r.1)),
    ]);
    if let Some(c) = cond("trained") {
        let max = TARGET_HITS_OF_64 / PAPER_TRIALS as f64 * c.valid_postures as f64;
        rows.push(vec![
            "trained trajectories curve around the cup: a minority hit it".into(),
            format!("{PAPER_CUP_HITS} of {PAPER_TRIALS}"),
            format!("{} of {}", c.cup_hits, c.valid_postures),
            verdict(
                c.cup_hits as f64 <= max,
                &format!("target at most {TARGET_HITS_OF_64} of 64, {max:.1} of {}", c.valid_postures),
            ),
        ]);
    }
    rows
}

/// The rows on Figs. 6, 8 and 7.
fn figure_rows(n: &ReportNumbers) -> Vec<Vec<String>> {
    let mut rows = Vec::new();
    let tip = match n.touches_tip_near_handle {
        Some((k, m)) => format!(
            "the ring-finger tip (the plant's fingertip output) is within {:.0} cm of the handle's surface at {k} of {m} trained touches (median {:.1} cm); ",
            TIP_NEAR_M * 100.0,
            n.touch_tip_to_handle_median_m.unwrap_or(f64::NAN) * 100.0
        ),
        None => String::new(),
    };
    let touches = n.conditions.get("trained").and_then(|c| c.touches.as_ref());
    rows.push(match touches {
        Some(t) => vec![
            "trained touches with the fingertips (Fig. 6)".into(),
            "yes".into(),
            format!(
                "{} of {} trained touches with a fingertip (a finger's distal third; the plant's `handle_touch_fingertip`); by part: {}",
                t.fingertip,
                t.reported,
                t.by_part.iter().map(|(p, k)| format!("{p} {k}")).collect::<Vec<_>>().join(", ")
            ),
            verdict(2 * t.fingertip > t.reported, "fewer than half"),
        ],
        None => vec![
            "trained touches with the fingertips (Fig. 6)".into(),
            "yes".into(),
            format!("{tip}which hand part touched is not reported by this plant (no `handle_touch_part` output): `{TOUCHES_CMD}` replays the evaluation through ArmPlant's model and tells"),
            "not reported by this plant".into(),
        ],
    });
    let inv = |v: Option<f64>| v.map(|x| format!("{x:.2} s")).unwrap_or_else(|| "none".into());
    let xc =
        |l: &Option<crate::analysis::Lead>| l.map(|l| format!("{:+.2}", l.seconds)).unwrap_or_else(|| "n/a".into());
    let (s, e) = (n.inversion_lead_shoulder_s, n.inversion_lead_elbow_s);
    rows.push(vec![
        "EPs lead both joints (Fig. 8, inversion lead shoulder / elbow)".into(),
        format!("about {PAPER_LEAD_SHOULDER_S:.2} / {PAPER_LEAD_ELBOW_S:.2} s"),
        format!(
            "{} / {} (velocity cross-correlation {} / {} s)",
            inv(s),
            inv(e),
            xc(&n.lead_shoulder),
            xc(&n.lead_elbow)
        ),
        verdict(s.is_some_and(|l| l > 0.0) && e.is_some_and(|l| l > 0.0), "both must be positive"),
    ]);
    if let Some(south) = n.fig8_south {
        rows.push(vec![
            "the trained reach from 90/90 deg passes below the cup (Fig. 8)".into(),
            "\"the EPs first move in the second cluster (the one below the cup)\"".into(),
            if south { "the ring-finger tip passes south of the cup" } else { "it does not pass south of the cup" }
                .into(),
            verdict(south, "not south of the cup"),
        ]);
    }
    let cells = (SIDE * SIDE) as u32;
    let spread = n.fig7_spread_m.first().map(|s| format!("RMS spread {:.1} cm around 90/90 deg", s.1 * 100.0));
    let cover = n.fig7_cells_a01.map(|c| format!("{c} of {cells} arm-map cells visited in {FIG7_CYCLES} cycles"));
    let eval = match (n.untrained_cells, n.untrained_cells_per_trial) {
        (Some(c), Some(p)) => format!("; the untrained evaluation visits {c} of {cells} ({p:.0} per trial)"),
        _ => String::new(),
    };
    rows.push(vec![
        "exploration at A = 0.1 covers the working space (Fig. 7)".into(),
        "\"the whole space\"".into(),
        match (spread, cover) {
            (Some(s), Some(c)) => format!("{s}; {c}{eval}"),
            _ => format!("not measured{eval}"),
        },
        match n.fig7_cells_a01 {
            Some(c) => verdict(
                c as f64 >= COVERAGE_MIN * cells as f64,
                &format!("criterion: at least {:.0} % of the cells", COVERAGE_MIN * 100.0),
            ),
            None => "**no** (not measured)".into(),
        },
    ]);
    let shrinks = n.fig7_spread_m.len() == 4 && n.fig7_spread_m[3].1 < 0.5 * n.fig7_spread_m[0].1;
    rows.push(vec![
        "exploration shrinks as A rises (Fig. 7)".into(),
        "whole space -> focused -> little".into(),
        if n.fig7_spread_m.is_empty() {
            "not measured".into()
        } else {
            n.fig7_spread_m.iter().map(|(_, s)| format!("{:.1}", s * 100.0)).collect::<Vec<_>>().join(" / ")
                + " cm at A = 0.1 / 0.3 / 0.6 / 0.9"
        },
        verdict(shrinks, "spread at 0.9 not below half of 0.1"),
    ]);
    rows
}

/// The rows on the world (objective v2's C1) and on avoiding the cup where the world needs a
/// curve (C2): docs/calibration.md.
fn world_rows(n: &ReportNumbers) -> Vec<Vec<String>> {
    use crate::objective::v2::{MAX_CURVE_HIT_SHARE, MAX_FORCED_HITS};
    use crate::world::MAX_FORCED;
    let Some(w) = &n.world else { return Vec::new() };
    let mut rows = vec![vec![
        "the paper's world: the hand at 90/90 deg left of the cup, the handle on its right, most starts need a curve (C1)".into(),
        "\"the hand cannot reach the handle along a straight line\" from the left of the cup".into(),
        format!(
            "{} of 64 starts valid, {} with no cup-free path to the handle (forced), {} need a curve (`world.json`, `world.png`)",
            w.valid_starts, w.forced_starts, w.need_curve_starts
        ),
        if w.c1 { "yes".into() } else { verdict(false, &w.c1_fails.join("; ")) },
    ]];
    if let (Some(hf), Some(hc), Some(c)) =
        (w.trained_hits_forced, w.trained_hits_need_curve, n.conditions.get("trained"))
    {
        let max = TARGET_HITS_OF_64 / PAPER_TRIALS as f64 * c.valid_postures as f64;
        let ok = c.cup_hits as f64 <= max
            && hf as f64 <= MAX_FORCED_HITS
            && hc as f64 <= MAX_CURVE_HIT_SHARE * w.need_curve_starts as f64;
        rows.push(vec![
            "trained reaches go round the cup where a curve is needed (C2)".into(),
            format!("{PAPER_CUP_HITS} of {PAPER_TRIALS} hit the cup"),
            format!(
                "{} of {} hit the cup; at forced starts {hf} of {}, at starts that need a curve {hc} of {}",
                c.cup_hits, c.valid_postures, w.forced_starts, w.need_curve_starts
            ),
            verdict(
                ok,
                &format!(
                    "at most {TARGET_HITS_OF_64} of 64, {MAX_FORCED_HITS:.0} at forced starts (C1 allows {MAX_FORCED}) and {:.0} % of the need-curve starts",
                    MAX_CURVE_HIT_SHARE * 100.0
                ),
            ),
        ]);
    }
    rows
}

/// The table.
pub fn table(d: &mut Doc, n: &ReportNumbers) {
    d.h(3, "Do the paper's phenomena appear?");
    let mut rows = world_rows(n);
    rows.extend(time_rows(n));
    rows.extend(figure_rows(n));
    d.table(&["phenomenon", "paper", "this run", "verdict"], rows);
    d.p("Verdicts on the times use the calibration's targets (docs/calibration.md; meant for means over 10 seeds; this is one run). RUN is this folder.");
}
