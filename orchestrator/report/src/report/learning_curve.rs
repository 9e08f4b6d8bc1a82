//! The learning curve: time to reach per training trial, smoothed (learning_curve.csv).

use std::fmt::Write as _;

use anyhow::Result;
use plotters::style::RGBColor;

use super::canvas::Canvas;
use crate::analysis;
use crate::figures::{Figure, Line, Marker, Panel, Points, BLUE};
use crate::protocol::DT;
use crate::runfolder::TrialRow;

/// learning_curve.csv, learning_curve.png/svg. A timeout counts `timeout` cycles; the
/// last trial, cut by the training budget, is left out.
pub fn draw(ctx: &Canvas, trials: &[TrialRow], timeout: u32) -> Result<()> {
    let mut times = Vec::new();
    let mut ends = Vec::new();
    let mut cum = 0u64;
    for t in trials {
        let reached = t.reached == 1;
        cum += t.cycles;
        if !reached && t.cycles < timeout as u64 {
            continue;
        }
        times.push(if reached { t.cycles as f64 * DT } else { timeout as f64 * DT });
        ends.push(cum);
    }
    let window = (times.len() / 25).clamp(1, 200);
    let smooth = analysis::moving_average(&times, window);
    let mut csv = String::from("trial,cycle_end,time_to_reach_s,smoothed_s\n");
    for (k, (t, s)) in times.iter().zip(&smooth).enumerate() {
        let _ = writeln!(csv, "{},{},{t},{s}", k + 1, ends[k]);
    }
    ctx.write("learning_curve.csv", &csv)?;
    ctx.save(
        Figure {
            title: format!(
                "Learning curve: time to reach per training trial (timeout counts {:.0} s)",
                timeout as f64 * DT
            ),
            panels: vec![Panel::Series {
                title: format!("{} trials, moving average over {window}", times.len()),
                x_label: "training cycle at the end of the trial".into(),
                y_label: "time to reach (s)".into(),
                lines: vec![Line::new(ends.iter().zip(&smooth).map(|(c, s)| (*c as f64, *s)).collect(), BLUE)
                    .width(2)
                    .label("smoothed")],
                points: vec![Points::new(
                    ends.iter().zip(&times).map(|(c, t)| (*c as f64, *t)).collect(),
                    RGBColor(170, 170, 170),
                    1,
                    Marker::Dot,
                )
                .label("trial")],
                note: None,
            }],
            cols: 1,
            panel_size: (800, 420),
        },
        "learning_curve",
    )
}
