//! "Do the paper's phenomena appear?": one row per claim of objective v3 (paper value, this
//! run, verdict), every verdict and threshold from [`crate::claims`] (the same judgement a
//! sweep makes over its seeds, here on one seed), then the verdict per claim of the paper;
//! and the numbers only this table needs: the arm-map cells the exploration visits (Fig. 7),
//! where the ring-finger tip is when the handle is touched and the EP measures.

use std::collections::BTreeSet;

use super::cosims::Sims;
use super::doc::Doc;
use super::inputs::RunInputs;
use super::knowledge::SIDE;
use super::numbers::ReportNumbers;
use crate::claims::{self, Judged, Verdict};
use crate::protocol::Ranges;
use crate::runfolder::trajectory::Sample;
use crate::runfolder::TrajRow;
use reach_protocol::paper::*;

/// A handle touch counts as near the ring-finger tip within this distance of the handle's
/// surface (top view), m.
pub const TIP_NEAR_M: f64 = 0.01;
/// The command that replays an evaluation through the model crate and tells which hand
/// part touched (for plants that do not report it; it agrees with ArmPlant's outputs).
pub const TOUCHES_CMD: &str = "cargo run --release -p reach-models --example touches -- replay RUN trained";

/// Fig. 7's arm-map cells visited at each ability: (ability, cells of 441), from the
/// exploration test's runs (the report's and the screen's one count).
pub fn fig7_cells(runs: &[(f64, Vec<TrajRow>)], ranges: &Ranges) -> Vec<(f64, u32)> {
    runs.iter()
        .map(|(a, rows)| (*a, cells_visited(rows.iter().map(|r| (r.shoulder, r.elbow)), ranges) as u32))
        .collect()
}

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
        n.fig7_cells_a01 = claims::at_ability(&fig7_cells(runs, &sims.ranges), claims::C4_ABILITIES.0);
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
    n.ep = claims::ep::measure(&inp.trained_rows);
}

fn verdict(v: &Verdict) -> String {
    if v.holds {
        "yes".into()
    } else {
        format!("**no** ({})", v.seen)
    }
}

fn find<'a>(j: &'a Judged, id: &str) -> &'a Verdict {
    j.constraints.iter().chain(&j.numbers).chain(&j.held_out).find(|v| v.id == id).expect("a claim of objective v3")
}

/// The table's rows: (phenomenon, paper, this run, the claim it is judged by).
fn rows(n: &ReportNumbers, j: &Judged) -> Vec<Vec<String>> {
    let m = &j.means;
    let cond = |c: &str| n.conditions.get(c);
    let to =
        |c: &str| cond(c).map(|c| format!(", {} of {} time out", c.timeouts, c.valid_postures)).unwrap_or_default();
    let row =
        |what: &str, paper: String, seen: String, id: &str| vec![what.to_owned(), paper, seen, verdict(find(j, id))];
    let mut out = Vec::new();
    if let Some(w) = &n.world {
        out.push(row(
            "the paper's world: the hand at 90/90 deg left of the cup, the handle on its right, the straight way blocked (C1)",
            "\"the hand cannot reach the handle along a straight line\" from the left of the cup".into(),
            format!(
                "{} of 64 starts valid, {} with no cup-free path to the handle (forced), {} need a curve in joint space (`world.json`, `world.png`)",
                w.valid_starts, w.forced_starts, w.need_curve_starts
            ),
            "C1",
        ));
    }
    let (tb, t3, tt) = (n.time("before"), n.time("after_3_contacts"), n.time("trained"));
    out.push(row(
        "untrained exploration is \"rather good\" (time to reach before learning)",
        format!("{:.2} s", PAPER_TIMES[0].1),
        format!("{tb:.2} s{}", to("before")),
        "untrained",
    ));
    out.push(match cond("after_3_contacts") {
        Some(_) => row(
            "three contacts already speed reaching up (\"scaffolding\": after 3 below untrained, C5)",
            format!("{:.2} s, below untrained", PAPER_TIMES[1].1),
            format!("{t3:.2} s ({:+.2} s against untrained){}", t3 - tb, to("after_3_contacts")),
            "C5",
        ),
        None => row(
            "three contacts already speed reaching up (C5)",
            format!("{:.2} s", PAPER_TIMES[1].1),
            "no third contact".into(),
            "C5",
        ),
    });
    if cond("after_3_contacts").is_some() {
        out.push(row(
            "the time after three contacts",
            format!("{:.2} s", PAPER_TIMES[1].1),
            format!("{t3:.2} s"),
            "after 3",
        ));
    }
    out.push(row(
        "trained reaching",
        format!("{:.2} s", PAPER_TIMES[2].1),
        format!("{tt:.2} s{}", to("trained")),
        "trained",
    ));
    if let Some(c) = cond("trained") {
        out.push(row(
            "trained trajectories curve around the cup: a minority hit it (C2)",
            format!("{PAPER_CUP_HITS} of {PAPER_TRIALS}"),
            format!(
                "{} of {} hit the cup; {:.0} at forced starts",
                c.cup_hits, c.valid_postures, m.trained_hits_forced
            ),
            "C2",
        ));
        out.push(row(
            "where the straight joint-space way is blocked, the trained hand goes round the cup (learned detours, C2d)",
            "51 of 64 reach the handle without colliding with the cup".into(),
            format!(
                "{:.0} of the {:.0} need-curve starts reached without a cup hit, {:.0} hit the cup",
                m.learned_detours, m.need_curve_starts, m.trained_hits_need_curve
            ),
            "C2d",
        ));
    }
    let tip = match n.touches_tip_near_handle {
        Some((k, t)) => format!(
            "the ring-finger tip (the plant's fingertip output) is within {:.0} cm of the handle's surface at {k} of {t} trained touches (median {:.1} cm); ",
            TIP_NEAR_M * 100.0,
            n.touch_tip_to_handle_median_m.unwrap_or(f64::NAN) * 100.0
        ),
        None => String::new(),
    };
    let touches = n.conditions.get("trained").and_then(|c| c.touches.as_ref());
    out.push(row(
        "trained touches with the fingertips (Fig. 6, held out)",
        "yes".into(),
        match touches {
            Some(t) => format!(
                "{tip}{} of {} trained touches with a fingertip (a finger's distal third; the plant's `handle_touch_fingertip`); by part: {}",
                t.fingertip,
                t.reported,
                t.by_part.iter().map(|(p, k)| format!("{p} {k}")).collect::<Vec<_>>().join(", ")
            ),
            None => format!("{tip}which hand part touched is not reported by this plant (no `handle_touch_part` output): `{TOUCHES_CMD}` replays the evaluation through ArmPlant's model and tells"),
        },
        "Fig. 6",
    ));
    let inv = |v: Option<f64>| v.map(|x| format!("{x:.2} s")).unwrap_or_else(|| "none".into());
    let xc =
        |l: &Option<crate::analysis::Lead>| l.map(|l| format!("{:+.2}", l.seconds)).unwrap_or_else(|| "n/a".into());
    out.push(row(
        "EPs lead both joints (Fig. 8, inversion lead shoulder / elbow) and the reach passes below the cup (C3)",
        format!("about {PAPER_LEAD_SHOULDER_S:.2} / {PAPER_LEAD_ELBOW_S:.2} s; \"the EPs first move in the second cluster (the one below the cup)\""),
        format!(
            "{} / {} (velocity cross-correlation {} / {} s); {}",
            inv(n.inversion_lead_shoulder_s),
            inv(n.inversion_lead_elbow_s),
            xc(&n.lead_shoulder),
            xc(&n.lead_elbow),
            match n.fig8_south {
                Some(true) => "the ring-finger tip passes south of the cup",
                Some(false) => "it does not pass south of the cup",
                None => "no trial from 90/90 deg",
            }
        ),
        "C3",
    ));
    let cells = (SIDE * SIDE) as u32;
    let spread = claims::at_ability(&n.fig7_spread_m, claims::C4_ABILITIES.0)
        .map(|s| format!("RMS spread {:.1} cm around 90/90 deg", s * 100.0));
    let cover = n.fig7_cells_a01.map(|c| format!("{c} of {cells} arm-map cells visited in {FIG7_CYCLES} cycles"));
    let eval = match (n.untrained_cells, n.untrained_cells_per_trial) {
        (Some(c), Some(p)) => format!("; the untrained evaluation visits {c} of {cells} ({p:.0} per trial)"),
        _ => String::new(),
    };
    out.push(row(
        "exploration at A = 0.1 covers the working space (Fig. 7) and shrinks as A rises (C4)",
        "\"the whole space\" -> focused -> little".into(),
        format!(
            "{}{eval}; spread {}",
            match (spread, cover) {
                (Some(s), Some(c)) => format!("{s}; {c}"),
                _ => "not measured".into(),
            },
            if n.fig7_spread_m.is_empty() {
                "not measured".into()
            } else {
                n.fig7_spread_m.iter().map(|(_, s)| format!("{:.1}", s * 100.0)).collect::<Vec<_>>().join(" / ")
                    + " cm at A = 0.1 / 0.3 / 0.6 / 0.9"
            }
        ),
        "C4",
    ));
    out.push(row(
        "the trained EPs group in three clusters (Fig. 5, held out)",
        "three clusters".into(),
        find(j, "Fig. 5").seen.clone(),
        "Fig. 5",
    ));
    out.push(row(
        "the EPs vary within a movement (\"from fixed EPs to variable EPs\", held out)",
        "variable EPs".into(),
        find(j, "variable EPs").seen.clone(),
        "variable EPs",
    ));
    out
}

/// The table, then the verdict per claim of the paper.
pub fn table(d: &mut Doc, n: &ReportNumbers, j: &Judged) {
    d.h(3, "Do the paper's phenomena appear?");
    d.table(&["phenomenon", "paper", "this run", "verdict"], rows(n, j));
    d.p("Each verdict is objective v3's claim of docs/calibration.md (`claims` in the code: the same definitions a sweep uses over its seeds; here one run, so C3 and C5 ask 1 of 1 seeds and the times' targets, meant for means over 10 seeds, are checked on one). RUN is this folder.");
    d.h(3, "The paper's claims");
    d.table(
        &["claim of the paper", "verdict", "evidence"],
        claims::paper_verdicts(j).into_iter().map(|v| vec![v.claim.into(), v.verdict.label(), v.evidence]).collect(),
    );
    if !j.departures.is_empty() || !j.contradictions.is_empty() {
        d.p(&format!(
            "Departures from the printed protocol: {}. Settings that contradict the paper's text (an experiment, not a reproduction): {}.",
            if j.departures.is_empty() { "none".to_owned() } else { j.departures.join(", ") },
            if j.contradictions.is_empty() { "none".to_owned() } else { j.contradictions.join(", ") },
        ));
    }
}
