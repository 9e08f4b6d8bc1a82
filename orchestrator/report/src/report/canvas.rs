//! What every figure of a report shares (its canvas): the run folder to write into, the top
//! view of the workspace, CSV text helpers.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};

use crate::figures::{self, Figure, Line, Panel, Points, Scene};
use crate::runfolder::{write_atomic, TrajRow};

/// The figures' common canvas: where they go and the workspace they are drawn over.
pub struct Canvas {
    pub dir: PathBuf,
    pub scene: Scene,
}

impl Canvas {
    /// A top view with these lines and points.
    pub fn scene_panel(&self, title: &str, lines: Vec<Line>, points: Vec<Points>) -> Panel {
        Panel::Scene {
            title: title.to_owned(),
            scene: self.scene.clone(),
            cells: Vec::new(),
            lines,
            points,
            note: None,
        }
    }

    /// Draw `fig` as `stem`.png and `stem`.svg.
    pub fn save(&self, fig: Figure, stem: &str) -> Result<()> {
        figures::save(&fig, &self.dir, stem).with_context(|| format!("drawing {stem}"))
    }

    /// Write a data file of the run folder.
    pub fn write(&self, name: &str, text: &str) -> Result<()> {
        write_atomic(&self.dir.join(name), text.as_bytes())
    }

    pub fn path(&self, name: &str) -> PathBuf {
        self.dir.join(name)
    }
}

/// A number for a CSV cell (the run folder's one rule).
pub use crate::runfolder::csv_number as f;

/// The fingertip path of a trajectory.
pub fn traj_xy(rows: &[TrajRow]) -> Vec<(f64, f64)> {
    rows.iter().map(|r| (r.tip[0], r.tip[1])).collect()
}

/// The scene of a report: the working-space edge, the cup (if known) and a view around
/// the edge with 3 cm margins.
pub fn canvas(dir: &Path, geometry: Option<figures::Geometry>, edge: Vec<(f64, f64)>) -> Canvas {
    let (x0, x1) = edge.iter().fold((f64::MAX, f64::MIN), |a, p| (a.0.min(p.0), a.1.max(p.0)));
    let (y0, y1) = edge.iter().fold((f64::MAX, f64::MIN), |a, p| (a.0.min(p.1), a.1.max(p.1)));
    Canvas { dir: dir.to_owned(), scene: Scene { geometry, edge, view: (x0 - 0.03, x1 + 0.03, y0 - 0.03, y1 + 0.03) } }
}
