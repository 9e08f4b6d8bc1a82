//! Fig. 3: (a) the mean time to reach in the three conditions, paper vs this run
//! (fig3a.csv); (b) the 3 x 3 grid's trajectories after the third contact (fig3b.csv).
//! Also the 3 x 3 grid's CSV and lines, which Fig. 6 shares.

use std::fmt::Write as _;

use anyhow::Result;

use super::canvas::{f, traj_xy, Canvas};
use super::numbers::ReportNumbers;
use crate::figures::{cycle_color, BarSeries, Figure, Line, Marker, Panel, Points, BLUE, DARK, GREY};
use crate::protocol::evaluation::EvalRun;
use reach_protocol::paper::{condition_label, PAPER_TIMES};

pub const GRID_CSV_HEADER: &str =
    "trial,start_shoulder_deg,start_elbow_deg,valid,reached,cup_hit,time,fingertip_x,fingertip_y\n";

/// The 3 x 3 grid's samples as CSV.
pub fn grid_csv(runs: &[EvalRun]) -> String {
    let mut s = String::from(GRID_CSV_HEADER);
    for (k, t) in runs.iter().enumerate() {
        let o = t.eval_trial();
        for r in &t.rows {
            let _ = writeln!(
                s,
                "{k},{},{},{},{},{},{},{},{}",
                o.start_shoulder,
                o.start_elbow,
                o.valid as u8,
                o.reached as u8,
                // a skipped posture has no rows, so this is a trial's own cup hit
                o.cup_hit as u8,
                f(r.time),
                f(r.tip[0]),
                f(r.tip[1])
            );
        }
    }
    s
}

/// One line per valid trial (dashed: hit the cup) and the final tip positions.
pub fn grid_lines(runs: &[EvalRun]) -> (Vec<Line>, Vec<(f64, f64)>) {
    let mut lines = Vec::new();
    let mut ends = Vec::new();
    for (k, t) in runs.iter().filter(|t| t.out.is_some()).enumerate() {
        let hit = t.out.is_some_and(|o| o.cup_hit);
        lines.push(Line::new(traj_xy(&t.rows), cycle_color(k)).width(2).dashed(hit));
        if let Some(r) = t.rows.last() {
            ends.push((r.tip[0], r.tip[1]));
        }
    }
    (lines, ends)
}

fn bars(n: &ReportNumbers) -> Panel {
    Panel::Bars {
        title: "(a) mean time to reach, 64 grid postures".into(),
        y_label: "time (s)".into(),
        groups: PAPER_TIMES.iter().map(|(c, _)| condition_label(c).to_owned()).collect(),
        series: vec![
            BarSeries {
                name: "paper".into(),
                color: GREY,
                values: PAPER_TIMES.iter().map(|p| p.1).collect(),
                errors: vec![f64::NAN; 3],
            },
            BarSeries {
                name: format!("this run (seed {})", n.seed),
                color: BLUE,
                values: PAPER_TIMES.iter().map(|(c, _)| n.time(c)).collect(),
                errors: vec![f64::NAN; 3],
            },
        ],
    }
}

/// fig3a.csv, fig3b.csv, fig3.png/svg.
pub fn draw(ctx: &Canvas, n: &ReportNumbers, after3: Option<&Vec<EvalRun>>) -> Result<()> {
    let mut csv =
        String::from("condition,paper_mean_time_s,mean_time_s,cup_hits,valid_postures,timeouts,ability,at_cycle\n");
    for (name, paper) in PAPER_TIMES {
        if let Some(c) = n.conditions.get(name) {
            let _ = writeln!(
                csv,
                "{name},{paper},{},{},{},{},{},{}",
                f(c.mean_time_s),
                c.cup_hits,
                c.valid_postures,
                c.timeouts,
                f(c.ability),
                c.at_cycle
            );
        }
    }
    ctx.write("fig3a.csv", &csv)?;
    let b = match after3 {
        Some(t) => {
            ctx.write("fig3b.csv", &grid_csv(t))?;
            let (lines, ends) = grid_lines(t);
            ctx.scene_panel(
                "(b) 3 x 3 grid after 3 contacts (dashed: hit the cup)",
                lines,
                vec![Points::new(ends, DARK, 4, Marker::Circle).label("final tip")],
            )
        }
        None => {
            ctx.write("fig3b.csv", GRID_CSV_HEADER)?;
            Panel::Series {
                title: "(b) no third contact in this run".into(),
                x_label: String::new(),
                y_label: String::new(),
                lines: Vec::new(),
                points: Vec::new(),
                note: Some("the learner never reached the handle three times".into()),
            }
        }
    };
    ctx.save(
        Figure {
            title: "Fig. 3: time to reach (paper vs this run) and trajectories after 3 contacts".into(),
            panels: vec![bars(n), b],
            cols: 2,
            panel_size: (560, 520),
        },
        "fig3",
    )
}
