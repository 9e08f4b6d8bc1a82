//! The world check (docs/calibration.md, objective v3, C1): the measurement of
//! [`reach_protocol::world`] (re-exported here), the claims' verdict on it
//! ([`crate::claims::c1_fails`]), the lines `reach world` prints and its figure.

use std::path::Path;

use anyhow::{Context, Result};

use crate::figures::{self, Figure, Marker, Panel, Points, CUP, DARK, GREEN, RED};
use reach_protocol::protocol::Rig;
use reach_protocol::runfolder::write_json;
pub use reach_protocol::world::*;

use crate::claims::{MAX_FORCED, PREFERRED_VALID};

/// The world check of the rig's plant (with the rig's system parameters): its measurement and
/// the verdict on C1.
pub fn check(rig: &mut Rig, resolution_deg: f64) -> Result<WorldFile> {
    let mut w = measure(rig, resolution_deg)?;
    w.c1_fails = crate::claims::c1_fails(&w);
    w.c1 = w.c1_fails.is_empty();
    Ok(w)
}

/// The lines `reach world` prints.
pub fn summary(w: &WorldFile) -> Vec<String> {
    let yes = |b: bool| if b { "yes" } else { "no" };
    vec![
        format!(
            "joint space at {} deg: {} x {} postures, {} on the cup, {} on the handle without the cup",
            w.resolution_deg, w.cells[0], w.cells[1], w.cup_cells, w.handle_cells
        ),
        format!(
            "the hand at 90/90 deg at ({:.3}, {:.3}) m: left of the cup {}; the handle on the cup's right {}",
            w.tip_90_90[0],
            w.tip_90_90[1],
            yes(w.hand_left_of_cup),
            yes(w.handle_right_of_cup)
        ),
        format!(
            "evaluation starts: {} of 64 valid (preferred: at least {PREFERRED_VALID}), {} forced (at most {MAX_FORCED}), {} need a curve",
            w.valid_starts, w.forced_starts, w.need_curve_starts
        ),
        format!(
            "from 90/90 deg: valid {}, a cup-free path exists {}, needs a curve {}; the straight segment to the handle crosses the cup {}",
            yes(w.start_90_90.valid),
            yes(w.start_90_90.valid && !w.start_90_90.forced),
            yes(w.start_90_90.needs_curve),
            yes(w.segment_crosses_cup)
        ),
        match &w.aim_line {
            Some(l) => format!(
                "the straight joint-space line from 90/90 deg to the aim ({:.0}, {:.0}) deg: cup-free {}, passes south of the cup {}",
                l.aim_deg[0],
                l.aim_deg[1],
                yes(l.cup_free),
                yes(l.south)
            ),
            None => "no handle posture: no aim".to_owned(),
        },
        if w.c1 {
            "C1 (the paper's geometry) holds".to_owned()
        } else {
            format!("C1 (the paper's geometry) fails: {}", w.c1_fails.join("; "))
        },
    ]
}

/// world.json and world.png / world.svg into `dir`.
pub fn write(w: &WorldFile, dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    write_json(&dir.join(WORLD_FILE), w)?;
    let grey = plotters::style::RGBColor(200, 200, 200);
    let cells = w.map.iter().map(|&(a, b, c, d, k)| (a, b, c, d, [CUP, GREEN, grey][k as usize % 3])).collect();
    let (lo_s, hi_s) = (0.0f64, 180.0f64);
    let mark = |f: &dyn Fn(&Start) -> bool| -> Vec<(f64, f64)> {
        w.starts.iter().filter(|s| f(s)).map(|s| (s.shoulder_deg, s.elbow_deg)).collect()
    };
    let fig = Figure {
        title: "The world check: the joint space as the plant reports it right after initialization".into(),
        panels: vec![Panel::Field {
            title: summary(w)[2].clone(),
            x_label: "shoulder (deg)".into(),
            y_label: "elbow (deg)".into(),
            view: (lo_s, hi_s, 0.0, 160.0),
            cells,
            lines: Vec::new(),
            points: vec![
                Points::new(mark(&|s| s.valid && !s.needs_curve), DARK, 4, Marker::Circle)
                    .label("start, a straight line reaches the handle"),
                Points::new(mark(&|s| s.needs_curve && !s.forced), DARK, 5, Marker::Dot)
                    .label("start that needs a curve"),
                Points::new(mark(&|s| s.forced), RED, 6, Marker::Cross).label("forced start (no cup-free path)"),
            ],
            note: Some("blue: on the cup; green: on the handle; grey: cup-free but cut off from the handle".into()),
        }],
        cols: 1,
        panel_size: (760, 640),
    };
    figures::save(&fig, dir, "world")
}
