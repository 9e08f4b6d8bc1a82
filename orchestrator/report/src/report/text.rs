//! report.md / report.html: what was run, the paper's numbers beside this run's, whether
//! the paper's phenomena appear, the figures, and how each number is measured.

use std::path::Path;

use super::doc::Doc;
use super::fig8::{INVERSION_MIN_SWING_DEG, LEAD_MAX_SHIFT};
use super::inputs::RunInputs;
use super::numbers::ReportNumbers;
use crate::analysis::Lead;
use crate::protocol::DT;
use crate::runfolder::FmuRecord;
use reach_protocol::paper::*;

fn fmt_lead(l: &Option<Lead>) -> String {
    match l {
        Some(l) => format!("{:+.2} s (r = {:.2})", l.seconds, l.correlation),
        None => "n/a".into(),
    }
}

fn fmu(r: &FmuRecord) -> String {
    let name = Path::new(&r.file).file_name().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    format!("{name} (`{}`, GUID `{}`)", r.model_identifier, r.guid)
}

fn what_was_run(d: &mut Doc, inp: &RunInputs, n: &ReportNumbers, fk_residual: f64) {
    let cfg = &inp.run.config;
    let s = &inp.summary;
    let sys = inp.run.system.file_name().map(|f| f.to_string_lossy().into_owned()).unwrap_or_default();
    let geometry = match &n.geometry {
        Some(g) => format!(
            "cup at ({:.3}, {:.3}) m, radius {:.3} m, handle radius {:.3} m at {:.1} deg about the cup axis (centre ({:.3}, {:.3}) m)",
            g.cup_x,
            g.cup_y,
            g.cup_radius,
            g.handle_radius,
            g.handle_angle.to_degrees(),
            g.handle_centre().0,
            g.handle_centre().1
        ),
        None => "no cup parameters".into(),
    };
    d.list(vec![
        format!(
            "command: `reach train --cycles {} --seed {}`{}{}",
            cfg.cycles,
            cfg.seed,
            cfg.set.iter().map(|s| format!(" --set {s}")).collect::<String>(),
            if cfg.system.is_some() || cfg.plant.is_some() || cfg.learner.is_some() {
                " (with a custom system or FMU)"
            } else {
                ""
            }
        ),
        format!("reach {}; system `{sys}`", inp.run.reach_version),
        format!("plant: {}", fmu(&inp.run.plant)),
        format!("learner: {}", fmu(&inp.run.learner)),
        format!(
            "protocol: {} training cycles of {DT} s, ability {} -> {} linearly, timeout {} cycles ({} s, counted as such); {} trials, {} contacts, {} invalid start postures redrawn; {:.1} s wall time",
            cfg.cycles,
            cfg.ability_start,
            cfg.ability_end,
            cfg.timeout_cycles,
            cfg.timeout_cycles as f64 * DT,
            s.trials,
            s.contacts,
            s.invalid_draws,
            s.elapsed_s
        ),
        format!(
            "geometry (plant parameters): {geometry}; upper arm {:.3} m; ring-finger tip {:.3} m along and {:+.3} m across the forearm from the elbow (measured through FMI, check residual {:.1e} m)",
            n.kinematics.upper_arm_length, n.kinematics.tip_offset.0, n.kinematics.tip_offset.1, fk_residual
        ),
        format!(
            "{} of the 64 evaluation postures touch the cup at the start and are skipped (the paper does not mention any)",
            n.invalid_postures
        ),
    ]);
}

fn paper_vs_run(d: &mut Doc, n: &ReportNumbers) {
    let mut rows = Vec::new();
    for (name, paper) in PAPER_TIMES {
        let ours = n
            .conditions
            .get(name)
            .map(|c| {
                format!(
                    "{:.2} s ({} valid, {} timeouts, A = {:.3} at cycle {})",
                    c.mean_time_s, c.valid_postures, c.timeouts, c.ability, c.at_cycle
                )
            })
            .unwrap_or_else(|| "not reached (no third contact)".into());
        rows.push(vec![format!("mean time to reach, {}", condition_label(name)), format!("{paper:.2} s"), ours]);
    }
    if let Some(c) = n.conditions.get("trained") {
        rows.push(vec![
            "trained trials hitting the cup before the handle".into(),
            format!("{PAPER_CUP_HITS} of {PAPER_TRIALS}"),
            format!("{} of {}", c.cup_hits, c.valid_postures),
        ]);
    }
    let inv = |v: Option<f64>| v.map(|x| format!("{x:.2} s")).unwrap_or_else(|| "no inversion".into());
    rows.push(vec![
        "Fig. 8: shoulder inverts after EP_d (inversion lead)".into(),
        format!("about {PAPER_LEAD_SHOULDER_S:.2} s"),
        inv(n.inversion_lead_shoulder_s),
    ]);
    rows.push(vec![
        "Fig. 8: elbow inverts after EP_d (inversion lead)".into(),
        format!("about {PAPER_LEAD_ELBOW_S:.2} s"),
        inv(n.inversion_lead_elbow_s),
    ]);
    rows.push(vec![
        "Fig. 8 lead, velocity cross-correlation, shoulder / elbow".into(),
        "-".into(),
        format!("{} / {}", fmt_lead(&n.lead_shoulder), fmt_lead(&n.lead_elbow)),
    ]);
    rows.push(vec![
        "Fig. 7 exploration spread at A = 0.1 / 0.3 / 0.6 / 0.9".into(),
        "whole space -> focused -> little".into(),
        if n.fig7_spread_m.is_empty() {
            "not measured".into()
        } else {
            n.fig7_spread_m.iter().map(|(_, s)| format!("{:.1}", s * 100.0)).collect::<Vec<_>>().join(" / ")
                + " cm (RMS)"
        },
    ]);
    d.table(&["measure", "paper", "this run"], rows);
}

const FIGURES: [(&str, &str); 10] = [
    ("fig3.png", "Fig. 3: (a) mean time to reach, paper and this run (fig3a.csv); (b) the 3 x 3 grid after the third contact (fig3b.csv)"),
    ("fig4.png", "Fig. 4: the trained trajectories of the 8 x 8 grid, split by whether they hit the cup first (fig4.csv)"),
    ("fig5.png", "Fig. 5: the actor's EPs as fingertip positions, their density and one trial's EPs (fig5.csv, fig5b_density.csv, fig5c.csv)"),
    ("fig6.png", "Fig. 6: final fingertip positions on the handle before and after training, and the trained 3 x 3 trajectories (fig6.csv, fig6b.csv)"),
    ("fig7.png", "Fig. 7: exploration with EP_d clamped at 90/90 deg for A = 0.1, 0.3, 0.6, 0.9 (fig7.csv, fig7_spread.csv)"),
    ("fig8.png", "Fig. 8: EP_d and joint angles over one trained trial from 90/90 deg, with the measured lead (fig8.csv, fig8_lead.json)"),
    ("learning_curve.png", "Learning curve: time to reach per training trial, smoothed (learning_curve.csv)"),
    ("workspace.png", "The workspace from above (workspace.csv, geometry.json)"),
    ("ep_field.png", "What the actor wants at each saved moment: an arrow from each posture of the arm map's 21 x 21 units to its EP_d, at the converged gaze (ep_field.csv)"),
    ("value_map.png", "What the critic expects at each saved moment: the value v at the same postures (value_map.csv)"),
];

fn methods(d: &mut Doc) {
    d.h(2, "How the numbers are measured");
    d.list(vec![
        "Mean time to reach: 64 trials from the 8 x 8 grid of cell centres of the joint ranges, learning off, ability at its scheduled value; time = cycles x 0.01 s, a timeout counts 6 s; postures touching the cup at the start are skipped and the means are over the valid ones.".into(),
        "Cup hit: `cup_contact` on any step before the rewarded one.".into(),
        format!("Fig. 8 inversion lead (the paper's measure): the joint's first direction inversion of the same kind (maximum or minimum) after EP_d's largest inversion, within 0.3 s; changes under {INVERSION_MIN_SWING_DEG} deg are ignored (`analysis::inversion_lead`, unit-tested)."),
        format!("Fig. 8 cross-correlation lead: the time shift (|shift| <= {:.2} s) that maximises the correlation between the velocity of EP_d and the velocity of the joint angle over the trial (`analysis::lead_time`, unit-tested on delayed signals). Positive: EP_d changes first.", LEAD_MAX_SHIFT as f64 * DT),
        "Fig. 7 spread: RMS distance of the 3000 fingertip positions from their mean; the learner's `clamp_desired` holds EP_d at 90/90 deg, learning is off, and the noise of eq. 3 acts at each ability.".into(),
        "Fig. 5 uses EP_d (the actor's desired EP), drawn where the fingertip would be at that posture (planar kinematics measured through FMI).".into(),
        "EP_d field and value map: the arm map's 21 x 21 units' preferred postures (min + k (max - min) / 20), each fed for one step with learning off to the learner restored from a saved state, with the gaze the plant's eye settles on (the plant started at 90/90 deg and held there); EP_d and the value are the learner's outputs `ep_desired_*` and `value`; the cup and handle cells are the postures at which the plant reports `cup_contact` / `handle_contact` right after initialization.".into(),
        "Fig. 3b and 6 use the 3 x 3 grid of cell centres with the learner states saved at the evaluation moments (learner_before.bin, learner_after_3_contacts.bin, learner_state.bin).".into(),
    ]);
}

/// (markdown, html) of a run's report.
pub fn render(
    inp: &RunInputs,
    n: &ReportNumbers,
    judged: &crate::claims::Judged,
    fk_residual: f64,
    notes: &[String],
) -> (String, String) {
    let mut d = Doc::default();
    d.h(1, "Reaching with equilibrium points: this run vs the paper");
    d.p("Caligiore, Guglielmelli, Borghi, Parisi and Baldassarre (ICDL 2010), rebuilt as an FMI co-simulation (FMI 2.0 and 3.0): the `ReachLearner` FMU drives the `ArmPlant` FMU through the `reach` master. Every number and figure below is regenerated from the files of this folder by `reach report <this folder>` (the figures' data are the CSV files beside them).");
    d.h(2, "What was run");
    what_was_run(&mut d, inp, n, fk_residual);
    for note in notes {
        d.p(&format!("Note: {note}"));
    }
    d.h(2, "Paper vs this run");
    paper_vs_run(&mut d, n);
    super::phenomena::table(&mut d, n, judged);
    super::knowledge::section(&mut d, n);
    d.p("Reasons for the differences are discussed in the project README (\"Results\") and docs/calibration.md. The untrained means count every timeout as 6 s and are dominated by the share of timeouts (column \"timeouts\"). The cup hits count any contact of the arm or hand with the cup body before the handle contact.");
    super::places::section(&mut d, &inp.dir);
    d.h(2, "Figures");
    d.p("Each figure is also an SVG with the same name; its data is the CSV named in the caption.");
    for (file, cap) in FIGURES {
        if inp.dir.join(file).is_file() {
            d.img(file, cap);
        }
    }
    methods(&mut d);
    (d.markdown(), d.html("reach: report"))
}
