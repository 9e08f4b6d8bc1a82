//! Fig. 4: the trained trajectories of the 8 x 8 grid, split by whether they hit the cup
//! before the handle (fig4.csv; the paper: 51 / 13).

use std::fmt::Write as _;

use anyhow::Result;

use super::canvas::{f, Canvas};
use super::inputs::RunInputs;
use crate::figures::{Figure, Line, Marker, Points, BLUE, DARK, RED};

/// fig4.csv, fig4.png/svg.
pub fn draw(ctx: &Canvas, inp: &RunInputs) -> Result<()> {
    let by_trial = inp.trained_by_trial();
    let mut csv =
        String::from("trial,start_shoulder_deg,start_elbow_deg,cup_hit,reached,time,fingertip_x,fingertip_y\n");
    let (mut clean, mut hits) = (Vec::new(), Vec::new());
    let mut clean_reached = 0;
    for (k, rows) in &by_trial {
        let (hit, reached) = inp.trained_outcome(*k);
        for r in rows {
            let _ = writeln!(
                csv,
                "{k},{},{},{},{},{},{},{}",
                r.start.0,
                r.start.1,
                hit as u8,
                reached as u8,
                f(r.time),
                f(r.x),
                f(r.y)
            );
        }
        let pts: Vec<(f64, f64)> = rows.iter().map(|r| (r.x, r.y)).collect();
        if hit {
            hits.push(Line::new(pts, RED));
        } else {
            clean_reached += reached as usize;
            clean.push(Line::new(pts, BLUE));
        }
    }
    ctx.write("fig4.csv", &csv)?;
    let (nc, nh) = (clean.len(), hits.len());
    let starts = |want_hit: bool| -> Vec<(f64, f64)> {
        by_trial
            .iter()
            .filter(|(k, _)| inp.trained_outcome(**k).0 == want_hit)
            .filter_map(|(_, r)| r.first().map(|s| (s.x, s.y)))
            .collect()
    };
    ctx.save(
        Figure {
            title: format!(
                "Fig. 4: {} trained trajectories ({nc} do not touch the cup, {clean_reached} of them reach the handle; {nh} hit it; paper 51 / 13)",
                nc + nh
            ),
            panels: vec![
                ctx.scene_panel(
                    &format!("(a) {nc} trials without touching the cup ({clean_reached} reach the handle)"),
                    clean,
                    vec![Points::new(starts(false), DARK, 2, Marker::Dot).label("start")],
                ),
                ctx.scene_panel(
                    &format!("(b) {nh} trials that hit the cup first"),
                    hits,
                    vec![Points::new(starts(true), DARK, 2, Marker::Dot).label("start")],
                ),
            ],
            cols: 2,
            panel_size: (560, 520),
        },
        "fig4",
    )
}
