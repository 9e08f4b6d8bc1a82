//! Fig. 7: the fingertip positions in 3000 cycles with EP_d clamped at 90/90 deg, at
//! ability 0.1, 0.3, 0.6, 0.9 (fig7.csv), and their RMS spread (fig7_spread.csv).

use std::fmt::Write as _;

use anyhow::Result;

use super::canvas::Canvas;
use crate::analysis::{self, Kinematics};
use crate::figures::{Figure, Marker, Panel, Points, BLUE, RED};
use crate::runfolder::TrajRow;
use reach_protocol::paper::{FIG7_CYCLES, POSTURE_90_90_DEG};

/// fig7.csv, fig7_spread.csv, fig7.png/svg. Returns (ability, RMS spread, m).
pub fn draw(ctx: &Canvas, kin: &Kinematics, runs: &[(f64, Vec<TrajRow>)]) -> Result<Vec<(f64, f64)>> {
    let mut csv = String::from("ability,cycle,fingertip_x,fingertip_y,shoulder_deg,elbow_deg\n");
    let mut spread_csv = String::from("ability,points,rms_spread_m,rms_spread_joint_deg\n");
    let mut panels = Vec::new();
    let mut spreads = Vec::new();
    let ep_tip = kin.tip(POSTURE_90_90_DEG.0.to_radians(), POSTURE_90_90_DEG.1.to_radians());
    for (a, rows) in runs {
        // the positions after each of the cycles (the first row is the start)
        let pts: Vec<(f64, f64)> = rows.iter().skip(1).map(|r| (r.tip[0], r.tip[1])).collect();
        let joints: Vec<(f64, f64)> =
            rows.iter().skip(1).map(|r| (r.shoulder.to_degrees(), r.elbow.to_degrees())).collect();
        for (k, r) in rows.iter().enumerate().skip(1) {
            let _ =
                writeln!(csv, "{a},{k},{},{},{},{}", r.tip[0], r.tip[1], r.shoulder.to_degrees(), r.elbow.to_degrees());
        }
        let sp = analysis::rms_spread(&pts);
        let spj = analysis::rms_spread(&joints);
        spreads.push((*a, sp));
        let _ = writeln!(spread_csv, "{a},{},{sp},{spj}", pts.len());
        panels.push(Panel::Scene {
            title: format!("A = {a}: RMS spread {:.1} cm", sp * 100.0),
            scene: ctx.scene.clone(),
            cells: Vec::new(),
            lines: Vec::new(),
            points: vec![
                Points::new(pts, BLUE, 1, Marker::Dot),
                Points::new(vec![ep_tip], RED, 6, Marker::Cross).label("EP_d 90/90 deg"),
            ],
            note: None,
        });
    }
    ctx.write("fig7.csv", &csv)?;
    ctx.write("fig7_spread.csv", &spread_csv)?;
    ctx.save(
        Figure {
            title: format!("Fig. 7: ring-finger-tip positions in {FIG7_CYCLES} cycles with EP_d clamped at 90/90 deg"),
            panels,
            cols: 2,
            panel_size: (520, 480),
        },
        "fig7",
    )?;
    Ok(spreads)
}
