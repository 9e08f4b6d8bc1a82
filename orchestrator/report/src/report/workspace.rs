//! The workspace from above: the arm at 90/90 deg, cup, handle, eye and the edge of the
//! working space (workspace.csv, geometry.json).

use std::fmt::Write as _;

use anyhow::Result;

use super::canvas::Canvas;
use super::cosims::Sims;
use crate::figures::{Figure, Line, Marker, Points, DARK, GREEN, RED};
use reach_protocol::paper::{PAPER_EYE_XY, POSTURE_90_90_DEG};

/// workspace.csv, geometry.json, workspace.png/svg.
pub fn draw(ctx: &Canvas, sims: &Sims) -> Result<()> {
    let kin = &sims.kinematics;
    let (s, e) = (POSTURE_90_90_DEG.0.to_radians(), POSTURE_90_90_DEG.1.to_radians());
    let mut arm = vec![(0.0, 0.0), kin.elbow(s)];
    if let Some(l2) = sims.forearm_length {
        arm.push(kin.along_forearm(s, e, l2));
    }
    arm.push(kin.tip(s, e));
    let mut csv = String::from("kind,x,y\n");
    for p in &ctx.scene.edge {
        let _ = writeln!(csv, "edge,{},{}", p.0, p.1);
    }
    for p in &arm {
        let _ = writeln!(csv, "arm,{},{}", p.0, p.1);
    }
    let _ = writeln!(csv, "eye,{},{}", PAPER_EYE_XY.0, PAPER_EYE_XY.1);
    let mut lines = vec![Line::new(arm.clone(), DARK).width(4).label("arm (90/90 deg)")];
    if let Some(g) = &sims.geometry {
        let _ = writeln!(csv, "cup,{},{}", g.cup_x, g.cup_y);
        let h = g.handle_centre();
        let _ = writeln!(csv, "handle,{},{}", h.0, h.1);
        lines.push(Line::new(vec![PAPER_EYE_XY, (g.cup_x, g.cup_y)], GREEN).dashed(true).label("gaze"));
    }
    ctx.write("workspace.csv", &csv)?;
    ctx.write(
        "geometry.json",
        &serde_json::to_string_pretty(&serde_json::json!({
            "geometry": sims.geometry,
            "kinematics": kin,
            "forearm_length": sims.forearm_length,
            "fk_check_residual_m": sims.fk_residual,
            "eye_xy_paper": PAPER_EYE_XY,
            "source": "cup: plant FMU parameters via fmi2GetReal; kinematics: fingertip_x/y at postures (0, 0) and (0, 90 deg), checked at (1.0, 1.2) rad",
        }))?,
    )?;
    ctx.save(
        Figure {
            title: "Workspace, top view: arm at 90/90 deg, cup, handle, eye, working-space edge".into(),
            panels: vec![ctx.scene_panel(
                "shoulder at the origin; bold line: working-space edge",
                lines,
                vec![
                    Points::new(vec![(0.0, 0.0)], DARK, 5, Marker::Dot).label("shoulder"),
                    Points::new(vec![PAPER_EYE_XY], GREEN, 6, Marker::Dot).label("eye (25 cm up)"),
                    Points::new(vec![*arm.last().expect("the arm has a tip")], RED, 4, Marker::Dot)
                        .label("ring-finger tip"),
                ],
            )],
            cols: 1,
            panel_size: (720, 640),
        },
        "workspace",
    )
}
