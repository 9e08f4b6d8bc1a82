//! Top views of the workspace, and the lines and points every chart draws.

use anyhow::Result;
use plotters::coord::Shift;
use plotters::prelude::*;

use reach_protocol::geometry::Geometry;

use super::model::{Line, Marker, Plot, Points, Scene, CUP, DARK, GREY};

fn circle_pts(c: (f64, f64), r: f64, n: usize) -> Vec<(f64, f64)> {
    (0..=n)
        .map(|k| {
            let a = std::f64::consts::TAU * k as f64 / n as f64;
            (c.0 + r * a.cos(), c.1 + r * a.sin())
        })
        .collect()
}

fn equal_aspect(view: (f64, f64, f64, f64), px: (u32, u32)) -> (f64, f64, f64, f64) {
    let (x0, x1, y0, y1) = view;
    // plotting area is roughly the panel minus label margins
    let w = (px.0 as f64 - 70.0).max(10.0);
    let h = (px.1 as f64 - 70.0).max(10.0);
    let (dx, dy) = (x1 - x0, y1 - y0);
    if dx / w > dy / h {
        let ny = dx / w * h;
        let c = (y0 + y1) / 2.0;
        (x0, x1, c - ny / 2.0, c + ny / 2.0)
    } else {
        let nx = dy / h * w;
        let c = (x0 + x1) / 2.0;
        (c - nx / 2.0, c + nx / 2.0, y0, y1)
    }
}

#[allow(clippy::too_many_arguments)] // the parts of one figure panel, from its one caller
pub(super) fn draw_scene<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    px: (u32, u32),
    title: &str,
    scene: &Scene,
    cells: &[(f64, f64, f64, f64, f64)],
    lines: &[Line],
    points: &[Points],
    note: &Option<String>,
) -> Result<()> {
    let (x0, x1, y0, y1) = equal_aspect(scene.view, px);
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 15))
        .margin(8)
        .x_label_area_size(32)
        .y_label_area_size(44)
        .build_cartesian_2d(x0..x1, y0..y1)
        .p()?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc("x (m)")
        .y_desc("y (m)")
        .x_labels(6)
        .y_labels(6)
        .label_style(("sans-serif", 11))
        .draw()
        .p()?;
    for &(a, b, c, d, v) in cells {
        let g = (255.0 * (1.0 - v.clamp(0.0, 1.0))) as u8;
        chart.draw_series(std::iter::once(Rectangle::new([(a, b), (c, d)], RGBColor(g, g, g).filled()))).p()?;
    }
    if let Some(g) = scene.geometry {
        draw_cup(&mut chart, &g)?;
    }
    chart.draw_series(LineSeries::new(scene.edge.iter().copied(), BLACK.stroke_width(2))).p()?;
    overlay(area, &mut chart, (lines, points), note, (SeriesLabelPosition::LowerRight, 60))
}

pub(super) type Chart<'a, DB> =
    ChartContext<'a, DB, Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>>;

/// The cup (a filled circle) and the handle (the half disc outside the cup wall).
fn draw_cup<'a, DB: DrawingBackend + 'a>(chart: &mut Chart<'a, DB>, g: &Geometry) -> Result<()> {
    chart
        .draw_series(std::iter::once(Polygon::new(
            circle_pts((g.cup_x, g.cup_y), g.cup_radius, 96),
            CUP.mix(0.25).filled(),
        )))
        .p()?;
    chart
        .draw_series(LineSeries::new(circle_pts((g.cup_x, g.cup_y), g.cup_radius, 96), CUP.stroke_width(2)))
        .p()?
        .label("cup")
        .legend(|(x, y)| Circle::new((x + 8, y), 4, CUP.stroke_width(2)));
    // the handle: the half sphere outside the cup wall
    let h = g.handle_centre();
    let half: Vec<(f64, f64)> = (0..=48)
        .map(|k| {
            let a = g.handle_angle - std::f64::consts::FRAC_PI_2 + std::f64::consts::PI * k as f64 / 48.0;
            (h.0 + g.handle_radius * a.cos(), h.1 + g.handle_radius * a.sin())
        })
        .collect();
    chart.draw_series(std::iter::once(Polygon::new(half.clone(), CUP.filled()))).p()?;
    Ok(())
}

pub(super) fn draw_lines<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    lines: &[Line],
    legend: &mut bool,
) -> Result<()> {
    for l in lines {
        let style = l.color.stroke_width(l.width);
        let anno = if l.dashed {
            chart.draw_series(DashedLineSeries::new(l.pts.iter().copied(), 6, 4, style)).p()?
        } else {
            chart.draw_series(LineSeries::new(l.pts.iter().copied(), style)).p()?
        };
        if let Some(lab) = &l.label {
            *legend = true;
            let c = l.color;
            anno.label(lab.clone())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], c.stroke_width(2)));
        }
    }
    Ok(())
}

pub(super) fn draw_points<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    points: &[Points],
    legend: &mut bool,
) -> Result<()> {
    for p in points {
        let c = p.color;
        let s = p.size;
        let anno = match p.marker {
            Marker::Dot => chart.draw_series(p.pts.iter().map(|&q| Circle::new(q, s, c.filled()))).p()?,
            Marker::Circle => chart.draw_series(p.pts.iter().map(|&q| Circle::new(q, s, c.stroke_width(2)))).p()?,
            Marker::Triangle => {
                chart.draw_series(p.pts.iter().map(|&q| TriangleMarker::new(q, s as i32, c.filled()))).p()?
            }
            Marker::Cross => {
                chart.draw_series(p.pts.iter().map(|&q| Cross::new(q, s as i32, c.stroke_width(2)))).p()?
            }
        };
        if let Some(lab) = &p.label {
            *legend = true;
            let m = p.marker;
            anno.label(lab.clone()).legend(move |(x, y)| {
                let q = (x + 8, y);
                match m {
                    Marker::Dot => Circle::new(q, 3, c.filled()).into_dyn(),
                    Marker::Circle => Circle::new(q, 4, c.stroke_width(2)).into_dyn(),
                    Marker::Triangle => TriangleMarker::new(q, 5, c.filled()).into_dyn(),
                    Marker::Cross => Cross::new(q, 4, c.stroke_width(2)).into_dyn(),
                }
            });
        }
    }
    Ok(())
}

pub(super) fn bounds(lines: &[Line], points: &[Points]) -> (f64, f64, f64, f64) {
    let mut b = (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    let it = lines.iter().flat_map(|l| l.pts.iter()).chain(points.iter().flat_map(|p| p.pts.iter()));
    for &(x, y) in it {
        if x.is_finite() && y.is_finite() {
            b.0 = b.0.min(x);
            b.1 = b.1.max(x);
            b.2 = b.2.min(y);
            b.3 = b.3.max(y);
        }
    }
    if !b.0.is_finite() {
        return (0.0, 1.0, 0.0, 1.0);
    }
    let pad = |lo: f64, hi: f64| {
        let d = ((hi - lo) * 0.05).max(1e-6);
        (lo - d, hi + d)
    };
    let (x0, x1) = pad(b.0, b.1);
    let (y0, y1) = pad(b.2, b.3);
    (x0, x1, y0, y1)
}

/// The legend of a chart's labelled series at `at`, in the one style of every figure.
pub(super) fn draw_legend<'a, DB: DrawingBackend + 'a, CT: CoordTranslate>(
    chart: &mut ChartContext<'a, DB, CT>,
    at: SeriesLabelPosition,
) -> Result<()> {
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(GREY)
        .label_font(("sans-serif", 11))
        .position(at)
        .draw()
        .p()?;
    Ok(())
}

/// Lines and points over a chart, their legend (if any is labelled) at `legend_at`, and
/// the note at `(note_x, 26)` pixels.
pub(super) fn overlay<'a, DB: DrawingBackend + 'a>(
    area: &DrawingArea<DB, Shift>,
    chart: &mut Chart<'a, DB>,
    (lines, points): (&[Line], &[Points]),
    note: &Option<String>,
    (legend_at, note_x): (SeriesLabelPosition, i32),
) -> Result<()> {
    let mut legend = false;
    draw_lines(chart, lines, &mut legend)?;
    draw_points(chart, points, &mut legend)?;
    if legend {
        draw_legend(chart, legend_at)?;
    }
    if let Some(n) = note {
        area.draw(&Text::new(n.clone(), (note_x, 26), ("sans-serif", 12).into_font().color(&DARK))).p()?;
    }
    Ok(())
}
