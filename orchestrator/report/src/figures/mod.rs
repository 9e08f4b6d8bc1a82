//! Figures drawn with plotters, each as PNG and SVG from one description.
//!
//! A [`Figure`] is a grid of [`Panel`]s: top views of the workspace (cup, handle and
//! working-space edge, plus lines, dots and density cells; `scene`), bar charts, time
//! series, curves with a confidence band and heat maps (`charts`), all drawn from the
//! description in `model`. Text in PNGs uses
//! the embedded DejaVu Sans (no system fonts).

mod charts;
mod model;
mod scene;

use std::path::Path;
use std::sync::Once;

use anyhow::Result;
use plotters::coord::Shift;
use plotters::prelude::*;

pub(crate) use model::Plot;
pub use model::{
    arrow, cycle_color, BarSeries, Figure, Line, Marker, Panel, Points, Scene, BLUE, CUP, DARK, GREEN, GREY, ORANGE,
    PURPLE, RED,
};
pub use reach_protocol::geometry::Geometry;

/// Blue (low) to red (high) over [lo, hi] (the heat maps' scale).
pub fn heat_color(v: f64, lo: f64, hi: f64) -> RGBColor {
    charts::heat(v, lo, hi)
}

static FONT: Once = Once::new();

fn register_font() {
    FONT.call_once(|| {
        let bytes = dejavu::sans::regular();
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, bytes);
        let _ = plotters::style::register_font("sans-serif", FontStyle::Bold, bytes);
    });
}

/// Write `<stem>.png` and `<stem>.svg` into `dir`.
pub fn save(fig: &Figure, dir: &Path, stem: &str) -> Result<()> {
    register_font();
    let rows = fig.panels.len().div_ceil(fig.cols.max(1));
    let cols = fig.cols.max(1).min(fig.panels.len().max(1));
    let title_h = if fig.title.is_empty() { 0 } else { 36 };
    let size = (fig.panel_size.0 * cols as u32, fig.panel_size.1 * rows as u32 + title_h);
    let png = dir.join(format!("{stem}.png"));
    {
        let root = BitMapBackend::new(&png, size).into_drawing_area();
        render(fig, root, rows, cols, title_h)?;
    }
    let svg = dir.join(format!("{stem}.svg"));
    {
        let root = SVGBackend::new(&svg, size).into_drawing_area();
        render(fig, root, rows, cols, title_h)?;
    }
    Ok(())
}

fn render<DB: DrawingBackend>(
    fig: &Figure,
    root: DrawingArea<DB, Shift>,
    rows: usize,
    cols: usize,
    title_h: u32,
) -> Result<()> {
    root.fill(&WHITE).p()?;
    let body = if title_h > 0 {
        let (top, body) = root.split_vertically(title_h);
        top.draw(&Text::new(fig.title.clone(), (10, 8), ("sans-serif", 20).into_font().color(&BLACK))).p()?;
        body
    } else {
        root.clone()
    };
    let areas = body.split_evenly((rows, cols));
    for (panel, area) in fig.panels.iter().zip(areas) {
        match panel {
            Panel::Scene { title, scene, cells, lines, points, note } => {
                scene::draw_scene(&area, fig.panel_size, title, scene, cells, lines, points, note)?
            }
            Panel::Bars { title, y_label, groups, series } => charts::draw_bars(&area, title, y_label, groups, series)?,
            Panel::Series { title, x_label, y_label, lines, points, note } => {
                charts::draw_series(&area, title, x_label, y_label, lines, points, note)?
            }
            Panel::Band { title, x_label, y_label, band, color, lines, points } => {
                charts::draw_band(&area, (title, x_label, y_label), band, *color, lines, points)?
            }
            Panel::Field { title, x_label, y_label, view, cells, lines, points, note } => {
                charts::draw_field(&area, (title, x_label, y_label), *view, cells, (lines, points), note)?
            }
            Panel::Heatmap { title, x_label, y_label, x_ticks, y_ticks, values } => {
                charts::draw_heatmap(&area, (title, x_label, y_label), x_ticks, y_ticks, values)?
            }
        }
    }
    root.present().p()?;
    Ok(())
}
