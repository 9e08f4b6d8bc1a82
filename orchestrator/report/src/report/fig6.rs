//! Fig. 6: (a) where the ring-finger tip touches the handle, 3 x 3 grid before and after
//! training, trials that hit the cup discarded, with the hand part that touched when the
//! plant reports it (fig6.csv); (b) the trained 3 x 3 trajectories (fig6b.csv).

use std::collections::BTreeMap;
use std::fmt::Write as _;

use anyhow::Result;

use super::canvas::{f, Canvas};
use super::fig3::{grid_csv, grid_lines};
use crate::figures::{Figure, Marker, Panel, Points, Scene, BLUE, RED};
use crate::protocol::evaluation::EvalRun;

/// The zoom of panel (a): around the cup and the handle (wherever `handle_angle` puts
/// it), or the whole scene without a cup.
fn zoom(ctx: &Canvas) -> Scene {
    match ctx.scene.geometry {
        Some(g) => {
            let h = g.handle_centre();
            let (x0, x1) = (
                (g.cup_x - g.cup_radius).min(h.0 - g.handle_radius),
                (g.cup_x + g.cup_radius).max(h.0 + g.handle_radius),
            );
            let (y0, y1) = (
                (g.cup_y - g.cup_radius).min(h.1 - g.handle_radius),
                (g.cup_y + g.cup_radius).max(h.1 + g.handle_radius),
            );
            Scene { view: (x0 - 0.05, x1 + 0.05, y0 - 0.04, y1 + 0.04), ..ctx.scene.clone() }
        }
        None => ctx.scene.clone(),
    }
}

/// fig6.csv, fig6b.csv, fig6.png/svg.
pub fn draw(ctx: &Canvas, grids: &BTreeMap<String, Vec<EvalRun>>) -> Result<()> {
    let mut csv = String::from("condition,trial,start_shoulder_deg,start_elbow_deg,valid,reached,cup_hit,final_x,final_y,touch_part,touch_fingertip\n");
    let mut finals: BTreeMap<&str, Vec<(f64, f64)>> = BTreeMap::new();
    // the trained touches by a fingertip, apart (when the plant reports the part)
    let mut tips: Vec<(f64, f64)> = Vec::new();
    for name in ["before", "trained"] {
        let Some(t) = grids.get(name) else { continue };
        for (k, g) in t.iter().enumerate() {
            let last = g.rows.last().map(|r| (r.tip[0], r.tip[1])).unwrap_or((f64::NAN, f64::NAN));
            let o = g.eval_trial();
            // a skipped posture is written as not hitting the cup
            let hit = o.valid && o.cup_hit;
            let _ = writeln!(
                csv,
                "{name},{k},{},{},{},{},{},{},{},{},{}",
                o.start_shoulder,
                o.start_elbow,
                o.valid as u8,
                o.reached as u8,
                hit as u8,
                f(last.0),
                f(last.1),
                o.touch_part.as_deref().unwrap_or(""),
                o.touch_fingertip.map(|b| (b as u8).to_string()).unwrap_or_default()
            );
            if o.valid && o.reached && !hit {
                if name == "trained" && o.touch_fingertip == Some(true) {
                    tips.push(last);
                } else {
                    finals.entry(name).or_default().push(last);
                }
            }
        }
    }
    ctx.write("fig6.csv", &csv)?;
    let trained = grids.get("trained").cloned().unwrap_or_default();
    ctx.write("fig6b.csv", &grid_csv(&trained))?;
    let (lines, _) = grid_lines(&trained);
    let before = finals.get("before").cloned().unwrap_or_default();
    let after = finals.get("trained").cloned().unwrap_or_default();
    let (nb, na) = (before.len(), after.len() + tips.len());
    let tip_note =
        if tips.is_empty() { String::new() } else { format!(", {} of them with a fingertip (filled)", tips.len()) };
    ctx.save(
        Figure {
            title:
                "Fig. 6: where the ring-finger tip touches the handle (3 x 3 grid, trials that hit the cup discarded)"
                    .into(),
            panels: vec![
                Panel::Scene {
                    title: format!("(a) final tip: {nb} before (dots), {na} after training (circles{tip_note})"),
                    scene: zoom(ctx),
                    cells: Vec::new(),
                    lines: Vec::new(),
                    points: vec![
                        Points::new(before, RED, 4, Marker::Dot).label("before training"),
                        Points::new(after, BLUE, 6, Marker::Circle).label("after training"),
                        Points::new(tips, BLUE, 6, Marker::Dot).label("after training, fingertip touch"),
                    ],
                    note: None,
                },
                ctx.scene_panel("(b) trained trajectories (dashed: hit the cup)", lines, Vec::new()),
            ],
            cols: 2,
            panel_size: (560, 520),
        },
        "fig6",
    )
}
