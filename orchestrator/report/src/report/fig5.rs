//! Fig. 5: the actor's EPs (EP_d) in the trained trials as ring-finger-tip positions:
//! (a) one dot per step (fig5.csv), (b) their density (fig5b_density.csv), (c) one
//! trial's trajectory with its EPs (fig5c.csv): the reached trial starting furthest
//! left, the longest way around the cup.

use std::fmt::Write as _;

use anyhow::Result;
use plotters::style::RGBColor;

use super::canvas::{f, Canvas};
use super::inputs::RunInputs;
use crate::analysis::Kinematics;
use crate::figures::{Figure, Line, Marker, Panel, Points, BLUE, DARK, ORANGE, PURPLE};
use crate::runfolder::trajectory::Sample;

/// A density cell: (x0, y0, x1, y1, intensity).
type Cell = (f64, f64, f64, f64, f64);

/// Density cells over the view (nb x nb): CSV text and the cells.
fn density(view: (f64, f64, f64, f64), pts: &[(f64, f64)], nb: usize) -> (String, Vec<Cell>) {
    let (vx0, vx1, vy0, vy1) = view;
    let mut counts = vec![0u32; nb * nb];
    for &(x, y) in pts {
        let i = ((x - vx0) / (vx1 - vx0) * nb as f64).floor();
        let j = ((y - vy0) / (vy1 - vy0) * nb as f64).floor();
        if i >= 0.0 && j >= 0.0 && (i as usize) < nb && (j as usize) < nb {
            counts[j as usize * nb + i as usize] += 1;
        }
    }
    let cmax = counts.iter().copied().max().unwrap_or(0).max(1) as f64;
    let mut csv = String::from("x0,y0,x1,y1,count\n");
    let mut cells = Vec::new();
    for j in 0..nb {
        for i in 0..nb {
            let c = counts[j * nb + i];
            let x0 = vx0 + (vx1 - vx0) * i as f64 / nb as f64;
            let x1 = vx0 + (vx1 - vx0) * (i + 1) as f64 / nb as f64;
            let y0 = vy0 + (vy1 - vy0) * j as f64 / nb as f64;
            let y1 = vy0 + (vy1 - vy0) * (j + 1) as f64 / nb as f64;
            let _ = writeln!(csv, "{x0},{y0},{x1},{y1},{c}");
            if c > 0 {
                cells.push((x0, y0, x1, y1, (c as f64 / cmax).sqrt()));
            }
        }
    }
    (csv, cells)
}

/// The trial of panel (c), its CSV and panel.
fn one_trial(ctx: &Canvas, kin: &Kinematics, k: usize, rows: &[Sample]) -> (String, Panel) {
    let mut csv = String::from(
        "trial,time,fingertip_x,fingertip_y,ep_desired_shoulder_deg,ep_desired_elbow_deg,ep_tip_x,ep_tip_y\n",
    );
    let traj: Vec<(f64, f64)> = rows.iter().map(|r| (r.x, r.y)).collect();
    let eps: Vec<(f64, f64)> = rows.iter().filter(|r| r.epd.0.is_finite()).map(|r| kin.tip(r.epd.0, r.epd.1)).collect();
    for r in rows {
        let (ex, ey) = if r.epd.0.is_finite() { kin.tip(r.epd.0, r.epd.1) } else { (f64::NAN, f64::NAN) };
        let _ = writeln!(
            csv,
            "{k},{},{},{},{},{},{},{}",
            f(r.time),
            f(r.x),
            f(r.y),
            f(r.epd.0.to_degrees()),
            f(r.epd.1.to_degrees()),
            f(ex),
            f(ey)
        );
    }
    let mut pts = vec![Points::new(eps.clone(), ORANGE, 2, Marker::Dot).label("EP (as tip position)")];
    if let (Some(a), Some(b)) = (eps.first(), eps.last()) {
        pts.push(Points::new(vec![*a], DARK, 7, Marker::Triangle).label("initial EP"));
        pts.push(Points::new(vec![*b], DARK, 6, Marker::Circle).label("final EP"));
    }
    let panel = ctx.scene_panel(
        &format!("(c) trial from ({:.0}, {:.0}) deg: trajectory and its EPs", rows[0].start.0, rows[0].start.1),
        vec![Line::new(eps, RGBColor(255, 190, 130)), Line::new(traj, BLUE).width(2).label("fingertip")],
        pts,
    );
    (csv, panel)
}

/// fig5.csv, fig5b_density.csv, fig5c.csv, fig5.png/svg.
pub fn draw(ctx: &Canvas, inp: &RunInputs, kin: &Kinematics) -> Result<()> {
    let by_trial = inp.trained_by_trial();
    let mut csv = String::from(
        "trial,time,ep_desired_shoulder_deg,ep_desired_elbow_deg,ep_tip_x,ep_tip_y,fingertip_x,fingertip_y\n",
    );
    let mut ep_pts = Vec::new();
    for r in &inp.trained_rows {
        if !(r.epd.0.is_finite() && r.epd.1.is_finite()) {
            continue;
        }
        let (x, y) = kin.tip(r.epd.0, r.epd.1);
        ep_pts.push((x, y));
        let _ = writeln!(
            csv,
            "{},{},{},{},{x},{y},{},{}",
            r.trial,
            f(r.time),
            r.epd.0.to_degrees(),
            r.epd.1.to_degrees(),
            f(r.x),
            f(r.y)
        );
    }
    ctx.write("fig5.csv", &csv)?;
    let (dcsv, cells) = density(ctx.scene.view, &ep_pts, 40);
    ctx.write("fig5b_density.csv", &dcsv)?;
    let pick = by_trial
        .iter()
        .filter(|(k, _)| inp.trained_outcome(**k).1)
        .min_by(|a, b| {
            let xa = a.1.first().map(|s| s.x).unwrap_or(f64::MAX);
            let xb = b.1.first().map(|s| s.x).unwrap_or(f64::MAX);
            xa.total_cmp(&xb)
        })
        .or_else(|| by_trial.iter().next());
    let Some((k, rows)) = pick else {
        ctx.write(
            "fig5c.csv",
            "trial,time,fingertip_x,fingertip_y,ep_desired_shoulder_deg,ep_desired_elbow_deg,ep_tip_x,ep_tip_y\n",
        )?;
        return Ok(());
    };
    let (ccsv, panel_c) = one_trial(ctx, kin, *k, rows);
    ctx.write("fig5c.csv", &ccsv)?;
    let mut panel_b = ctx.scene_panel("(b) density of the EPs", Vec::new(), Vec::new());
    if let Panel::Scene { cells: c, .. } = &mut panel_b {
        *c = cells;
    }
    ctx.save(
        Figure {
            title: format!(
                "Fig. 5: the actor's EPs (EP_d) in the {} trained trials, as ring-finger-tip positions",
                by_trial.len()
            ),
            panels: vec![
                ctx.scene_panel(
                    "(a) EPs issued (one dot per step)",
                    Vec::new(),
                    vec![Points::new(ep_pts, PURPLE, 1, Marker::Dot)],
                ),
                panel_b,
                panel_c,
            ],
            cols: 3,
            panel_size: (520, 500),
        },
        "fig5",
    )
}
