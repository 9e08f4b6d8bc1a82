//! Fig. 8: EP_d and the joint angles over one trained trial from 90/90 deg, and how long
//! the joints lag behind EP_d (fig8.csv, fig8_lead.json). The paper: the shoulder follows
//! the EP's inversion about 0.1 s later, the elbow about 0.06 s.

use std::fmt::Write as _;

use anyhow::Result;

use super::canvas::{f, Canvas};
use crate::analysis::{self, Lead};
use crate::figures::{Figure, Geometry, Line, Panel, BLUE, ORANGE};
use crate::protocol::DT;
use crate::runfolder::TrajRow;
use reach_protocol::paper::{PAPER_LEAD_ELBOW_S, PAPER_LEAD_SHOULDER_S};

/// Largest shift searched for the leads, samples (0.3 s).
pub const LEAD_MAX_SHIFT: usize = 30;
/// Direction changes smaller than this are ignored by the inversion lead, deg.
pub const INVERSION_MIN_SWING_DEG: f64 = 2.0;

/// The measured leads of a trial (shoulder, elbow).
#[derive(Debug, Clone, Copy, Default)]
pub struct Leads {
    pub correlation: [Option<Lead>; 2],
    pub inversion_s: [Option<f64>; 2],
}

/// The leads of EP_d over the joint angles in `rows`.
pub fn leads(rows: &[TrajRow]) -> Leads {
    // EP_d issued at sample k acts during step k -> k+1; the last sample has none.
    let n = rows.iter().take_while(|r| r.ep_desired[0].is_finite()).count();
    let sw = INVERSION_MIN_SWING_DEG.to_radians();
    let mut out = Leads::default();
    for j in 0..2 {
        let ep: Vec<f64> = rows[..n].iter().map(|r| r.ep_desired[j]).collect();
        let q: Vec<f64> = rows[..n].iter().map(|r| if j == 0 { r.shoulder } else { r.elbow }).collect();
        out.correlation[j] = analysis::lead_time(&ep, &q, DT, LEAD_MAX_SHIFT);
        out.inversion_s[j] = analysis::inversion_lead(&ep, &q, DT, sw, LEAD_MAX_SHIFT);
    }
    out
}

fn series(rows: &[TrajRow], j: usize, lead: &Leads, paper: f64) -> Panel {
    let n = rows.iter().take_while(|r| r.ep_desired[0].is_finite()).count();
    let name = if j == 0 { "shoulder" } else { "elbow" };
    let pts = |g: &dyn Fn(&TrajRow) -> f64| -> Vec<(f64, f64)> {
        rows[..n].iter().enumerate().map(|(k, r)| (k as f64 * DT, g(r).to_degrees())).collect()
    };
    let ep = pts(&|r| r.ep_desired[j]);
    let q = pts(&|r| if j == 0 { r.shoulder } else { r.elbow });
    Panel::Series {
        title: format!("{name}: EP_d (solid) and joint angle (dashed)"),
        x_label: "time (s)".into(),
        y_label: "angle (deg)".into(),
        lines: vec![
            Line::new(ep, ORANGE).width(2).label("EP_d"),
            Line::new(q, BLUE).width(2).dashed(true).label("joint"),
        ],
        points: Vec::new(),
        note: Some(match lead.correlation[j] {
            Some(l) => format!(
                "inversion lead {}; velocity cross-correlation lead {:.2} s (r = {:.2}); paper ~{paper:.2} s",
                lead.inversion_s[j].map(|v| format!("{v:.2} s")).unwrap_or_else(|| "n/a".into()),
                l.seconds,
                l.correlation
            ),
            None => "lead: not measurable (constant signal)".into(),
        }),
    }
}

/// fig8.csv, fig8_lead.json, fig8.png/svg (no figure without a trial).
pub fn draw(ctx: &Canvas, rows: Option<&[TrajRow]>) -> Result<Leads> {
    let mut csv = String::from("time,ep_desired_shoulder_deg,shoulder_deg,ep_desired_elbow_deg,elbow_deg,ep_shoulder_deg,ep_elbow_deg,reward\n");
    let mut l = Leads::default();
    if let Some(rows) = rows {
        for r in rows {
            let _ = writeln!(
                csv,
                "{},{},{},{},{},{},{},{}",
                f(r.time),
                f(r.ep_desired[0].to_degrees()),
                r.shoulder.to_degrees(),
                f(r.ep_desired[1].to_degrees()),
                r.elbow.to_degrees(),
                f(r.ep[0].to_degrees()),
                f(r.ep[1].to_degrees()),
                r.reward
            );
        }
        l = leads(rows);
        ctx.save(
            Figure {
                title: format!(
                    "Fig. 8: one trained trial from 90/90 deg ({:.2} s, {})",
                    (rows.len() - 1) as f64 * DT,
                    if rows.iter().any(|r| r.reward > 0.5) { "reached" } else { "timeout" }
                ),
                panels: vec![series(rows, 0, &l, PAPER_LEAD_SHOULDER_S), series(rows, 1, &l, PAPER_LEAD_ELBOW_S)],
                cols: 1,
                panel_size: (760, 300),
            },
            "fig8",
        )?;
    }
    ctx.write("fig8.csv", &csv)?;
    ctx.write(
        "fig8_lead.json",
        &serde_json::to_string_pretty(&serde_json::json!({
            "method": "shift maximising the cross-correlation of EP_d and joint-angle velocities, |shift| <= 0.3 s",
            "shoulder": l.correlation[0],
            "elbow": l.correlation[1],
            "inversion_method": format!("delay of the joint's direction inversion after EP_d's (largest EP_d inversion with a joint inversion of the same kind within 0.3 s after it; wiggles under {INVERSION_MIN_SWING_DEG} deg ignored)"),
            "inversion_lead_shoulder_s": l.inversion_s[0],
            "inversion_lead_elbow_s": l.inversion_s[1],
            "paper_shoulder_s": PAPER_LEAD_SHOULDER_S,
            "paper_elbow_s": PAPER_LEAD_ELBOW_S,
        }))?,
    )?;
    Ok(l)
}

/// The trained trial from 90/90 deg passes south of the cup (the ring-finger tip below the
/// cup's lowest point while within its x-range) before its first handle contact.
pub fn passes_south(rows: &[TrajRow], g: &Geometry) -> bool {
    rows.iter()
        .take_while(|r| !r.handle_contact)
        .any(|r| r.tip[1] < g.cup_y - g.cup_radius && (r.tip[0] - g.cup_x).abs() <= g.cup_radius)
}
