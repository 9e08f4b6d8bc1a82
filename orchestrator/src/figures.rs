//! Figures drawn with plotters, each as PNG and SVG from one description.
//!
//! A [`Figure`] is a grid of [`Panel`]s: top views of the workspace (cup, handle and
//! working-space edge always drawn, plus lines, dots and density cells), bar charts,
//! and time series. Text in PNGs uses the embedded DejaVu Sans (no system fonts).

use std::path::Path;
use std::sync::Once;

use anyhow::{anyhow, Result};
use plotters::coord::Shift;
use plotters::prelude::*;

/// Cup and handle as seen from above (m).
#[derive(Debug, Clone, Copy, serde::Serialize, serde::Deserialize)]
pub struct Geometry {
    pub cup_x: f64,
    pub cup_y: f64,
    pub cup_radius: f64,
    pub handle_radius: f64,
}

impl Geometry {
    pub fn handle_centre(&self) -> (f64, f64) {
        (self.cup_x + self.cup_radius, self.cup_y)
    }
}

/// The background of every top view.
#[derive(Debug, Clone)]
pub struct Scene {
    pub geometry: Geometry,
    /// Working-space edge (closed polyline), m.
    pub edge: Vec<(f64, f64)>,
    /// Visible region (x0, x1, y0, y1), m; widened to equal aspect.
    pub view: (f64, f64, f64, f64),
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Marker {
    Dot,
    Circle,
    Triangle,
    Cross,
}

#[derive(Debug, Clone)]
pub struct Line {
    pub pts: Vec<(f64, f64)>,
    pub color: RGBColor,
    pub width: u32,
    pub dashed: bool,
    pub label: Option<String>,
}

impl Line {
    pub fn new(pts: Vec<(f64, f64)>, color: RGBColor) -> Line {
        Line {
            pts,
            color,
            width: 1,
            dashed: false,
            label: None,
        }
    }
    pub fn width(mut self, w: u32) -> Line {
        self.width = w;
        self
    }
    pub fn dashed(mut self, d: bool) -> Line {
        self.dashed = d;
        self
    }
    pub fn label(mut self, l: &str) -> Line {
        self.label = Some(l.to_owned());
        self
    }
}

#[derive(Debug, Clone)]
pub struct Points {
    pub pts: Vec<(f64, f64)>,
    pub color: RGBColor,
    pub size: u32,
    pub marker: Marker,
    pub label: Option<String>,
}

impl Points {
    pub fn new(pts: Vec<(f64, f64)>, color: RGBColor, size: u32, marker: Marker) -> Points {
        Points {
            pts,
            color,
            size,
            marker,
            label: None,
        }
    }
    pub fn label(mut self, l: &str) -> Points {
        self.label = Some(l.to_owned());
        self
    }
}

#[derive(Debug, Clone)]
pub struct BarSeries {
    pub name: String,
    pub color: RGBColor,
    pub values: Vec<f64>,
    /// Half-widths of error bars (NaN: none).
    pub errors: Vec<f64>,
}

#[derive(Debug, Clone)]
pub enum Panel {
    Scene {
        title: String,
        scene: Scene,
        /// Density cells (x0, y0, x1, y1, intensity 0..1), drawn first.
        cells: Vec<(f64, f64, f64, f64, f64)>,
        lines: Vec<Line>,
        points: Vec<Points>,
        note: Option<String>,
    },
    Bars {
        title: String,
        y_label: String,
        groups: Vec<String>,
        series: Vec<BarSeries>,
    },
    Series {
        title: String,
        x_label: String,
        y_label: String,
        lines: Vec<Line>,
        points: Vec<Points>,
        note: Option<String>,
    },
}

#[derive(Debug, Clone)]
pub struct Figure {
    pub title: String,
    pub panels: Vec<Panel>,
    pub cols: usize,
    pub panel_size: (u32, u32),
}

pub const BLUE: RGBColor = RGBColor(31, 119, 180);
pub const ORANGE: RGBColor = RGBColor(255, 127, 14);
pub const GREEN: RGBColor = RGBColor(44, 160, 44);
pub const RED: RGBColor = RGBColor(214, 39, 40);
pub const PURPLE: RGBColor = RGBColor(148, 103, 189);
pub const GREY: RGBColor = RGBColor(127, 127, 127);
pub const DARK: RGBColor = RGBColor(30, 30, 30);
pub const CUP: RGBColor = RGBColor(60, 90, 200);

/// A colour cycle for many trajectories.
pub fn cycle_color(k: usize) -> RGBColor {
    const C: [RGBColor; 9] = [
        BLUE,
        ORANGE,
        GREEN,
        RED,
        PURPLE,
        RGBColor(140, 86, 75),
        RGBColor(227, 119, 194),
        RGBColor(188, 189, 34),
        RGBColor(23, 190, 207),
    ];
    C[k % C.len()]
}

static FONT: Once = Once::new();

fn register_font() {
    FONT.call_once(|| {
        let bytes = dejavu::sans::regular();
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, bytes);
        let _ = plotters::style::register_font("sans-serif", FontStyle::Bold, bytes);
    });
}

trait Plot<T> {
    fn p(self) -> Result<T>;
}
impl<T, E: std::fmt::Debug> Plot<T> for std::result::Result<T, E> {
    fn p(self) -> Result<T> {
        self.map_err(|e| anyhow!("drawing failed: {e:?}"))
    }
}

/// Write `<stem>.png` and `<stem>.svg` into `dir`.
pub fn save(fig: &Figure, dir: &Path, stem: &str) -> Result<()> {
    register_font();
    let rows = fig.panels.len().div_ceil(fig.cols.max(1));
    let cols = fig.cols.max(1).min(fig.panels.len().max(1));
    let title_h = if fig.title.is_empty() { 0 } else { 36 };
    let size = (
        fig.panel_size.0 * cols as u32,
        fig.panel_size.1 * rows as u32 + title_h,
    );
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
        top.draw(&Text::new(
            fig.title.clone(),
            (10, 8),
            ("sans-serif", 20).into_font().color(&BLACK),
        ))
        .p()?;
        body
    } else {
        root.clone()
    };
    let areas = body.split_evenly((rows, cols));
    for (panel, area) in fig.panels.iter().zip(areas) {
        match panel {
            Panel::Scene {
                title,
                scene,
                cells,
                lines,
                points,
                note,
            } => draw_scene(&area, fig.panel_size, title, scene, cells, lines, points, note)?,
            Panel::Bars {
                title,
                y_label,
                groups,
                series,
            } => draw_bars(&area, title, y_label, groups, series)?,
            Panel::Series {
                title,
                x_label,
                y_label,
                lines,
                points,
                note,
            } => draw_series(&area, title, x_label, y_label, lines, points, note)?,
        }
    }
    root.present().p()?;
    Ok(())
}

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

#[allow(clippy::too_many_arguments)]
fn draw_scene<DB: DrawingBackend>(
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
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [(a, b), (c, d)],
                RGBColor(g, g, g).filled(),
            )))
            .p()?;
    }
    let g = scene.geometry;
    chart
        .draw_series(std::iter::once(Polygon::new(
            circle_pts((g.cup_x, g.cup_y), g.cup_radius, 96),
            CUP.mix(0.25).filled(),
        )))
        .p()?;
    chart
        .draw_series(LineSeries::new(
            circle_pts((g.cup_x, g.cup_y), g.cup_radius, 96),
            CUP.stroke_width(2),
        ))
        .p()?
        .label("cup")
        .legend(|(x, y)| Circle::new((x + 8, y), 4, CUP.stroke_width(2)));
    // the handle: the half sphere outside the cup wall
    let h = g.handle_centre();
    let half: Vec<(f64, f64)> = (0..=48)
        .map(|k| {
            let a = -std::f64::consts::FRAC_PI_2 + std::f64::consts::PI * k as f64 / 48.0;
            (h.0 + g.handle_radius * a.cos(), h.1 + g.handle_radius * a.sin())
        })
        .collect();
    chart
        .draw_series(std::iter::once(Polygon::new(half.clone(), CUP.filled())))
        .p()?;
    chart
        .draw_series(LineSeries::new(scene.edge.iter().copied(), BLACK.stroke_width(2)))
        .p()?;
    let mut legend_done = false;
    draw_lines(&mut chart, lines, &mut legend_done)?;
    draw_points(&mut chart, points, &mut legend_done)?;
    if legend_done {
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(GREY)
            .label_font(("sans-serif", 11))
            .position(SeriesLabelPosition::LowerRight)
            .draw()
            .p()?;
    }
    if let Some(n) = note {
        area.draw(&Text::new(
            n.clone(),
            (60, 26),
            ("sans-serif", 12).into_font().color(&DARK),
        ))
        .p()?;
    }
    Ok(())
}

type Chart<'a, DB> = ChartContext<
    'a,
    DB,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

fn draw_lines<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    lines: &[Line],
    legend: &mut bool,
) -> Result<()> {
    for l in lines {
        let style = l.color.stroke_width(l.width);
        let anno = if l.dashed {
            chart
                .draw_series(DashedLineSeries::new(l.pts.iter().copied(), 6, 4, style))
                .p()?
        } else {
            chart
                .draw_series(LineSeries::new(l.pts.iter().copied(), style))
                .p()?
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

fn draw_points<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    points: &[Points],
    legend: &mut bool,
) -> Result<()> {
    for p in points {
        let c = p.color;
        let s = p.size;
        let anno = match p.marker {
            Marker::Dot => chart
                .draw_series(p.pts.iter().map(|&q| Circle::new(q, s, c.filled())))
                .p()?,
            Marker::Circle => chart
                .draw_series(p.pts.iter().map(|&q| Circle::new(q, s, c.stroke_width(2))))
                .p()?,
            Marker::Triangle => chart
                .draw_series(
                    p.pts
                        .iter()
                        .map(|&q| TriangleMarker::new(q, s as i32, c.filled())),
                )
                .p()?,
            Marker::Cross => chart
                .draw_series(p.pts.iter().map(|&q| Cross::new(q, s as i32, c.stroke_width(2))))
                .p()?,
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

fn bounds(lines: &[Line], points: &[Points]) -> (f64, f64, f64, f64) {
    let mut b = (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    let it = lines
        .iter()
        .flat_map(|l| l.pts.iter())
        .chain(points.iter().flat_map(|p| p.pts.iter()));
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

fn draw_series<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    x_label: &str,
    y_label: &str,
    lines: &[Line],
    points: &[Points],
    note: &Option<String>,
) -> Result<()> {
    let (x0, x1, y0, y1) = bounds(lines, points);
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 15))
        .margin(8)
        .x_label_area_size(32)
        .y_label_area_size(50)
        .build_cartesian_2d(x0..x1, y0..y1)
        .p()?;
    chart
        .configure_mesh()
        .light_line_style(WHITE.mix(0.0))
        .x_desc(x_label)
        .y_desc(y_label)
        .label_style(("sans-serif", 11))
        .draw()
        .p()?;
    let mut legend = false;
    draw_lines(&mut chart, lines, &mut legend)?;
    draw_points(&mut chart, points, &mut legend)?;
    if legend {
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(GREY)
            .label_font(("sans-serif", 11))
            .position(SeriesLabelPosition::UpperRight)
            .draw()
            .p()?;
    }
    if let Some(n) = note {
        area.draw(&Text::new(
            n.clone(),
            (64, 26),
            ("sans-serif", 12).into_font().color(&DARK),
        ))
        .p()?;
    }
    Ok(())
}

fn draw_bars<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    y_label: &str,
    groups: &[String],
    series: &[BarSeries],
) -> Result<()> {
    let ymax = series
        .iter()
        .flat_map(|s| {
            s.values
                .iter()
                .zip(&s.errors)
                .map(|(v, e)| v + if e.is_finite() { *e } else { 0.0 })
        })
        .filter(|v| v.is_finite())
        .fold(0.0f64, f64::max)
        .max(0.1)
        * 1.2;
    let ng = groups.len().max(1);
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 15))
        .margin(8)
        .x_label_area_size(32)
        .y_label_area_size(50)
        .build_cartesian_2d(0.0..ng as f64, 0.0..ymax)
        .p()?;
    let gl: Vec<String> = groups.to_vec();
    chart
        .configure_mesh()
        .disable_x_mesh()
        .light_line_style(WHITE.mix(0.0))
        .y_desc(y_label)
        .x_labels(ng * 2 + 1)
        .x_label_formatter(&move |x: &f64| {
            let k = (x - 0.5).round();
            if (x - 0.5 - k).abs() < 1e-6 && k >= 0.0 && (k as usize) < gl.len() {
                gl[k as usize].clone()
            } else {
                String::new()
            }
        })
        .label_style(("sans-serif", 12))
        .draw()
        .p()?;
    let ns = series.len().max(1) as f64;
    let bw = 0.8 / ns;
    for (si, s) in series.iter().enumerate() {
        let c = s.color;
        let rects: Vec<_> = s
            .values
            .iter()
            .enumerate()
            .filter(|(_, v)| v.is_finite())
            .map(|(g, &v)| {
                let xa = g as f64 + 0.1 + si as f64 * bw;
                Rectangle::new([(xa, 0.0), (xa + bw * 0.9, v)], c.filled())
            })
            .collect();
        chart
            .draw_series(rects)
            .p()?
            .label(s.name.clone())
            .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 12, y + 5)], c.filled()));
        // values above the bars, error bars
        for (g, (&v, &e)) in s.values.iter().zip(&s.errors).enumerate() {
            if !v.is_finite() {
                continue;
            }
            let xm = g as f64 + 0.1 + si as f64 * bw + bw * 0.45;
            if e.is_finite() {
                chart
                    .draw_series(std::iter::once(ErrorBar::new_vertical(
                        xm,
                        (v - e).max(0.0),
                        v,
                        v + e,
                        DARK.stroke_width(1),
                        8,
                    )))
                    .p()?;
            }
            let top = v + if e.is_finite() { e } else { 0.0 };
            chart
                .draw_series(std::iter::once(Text::new(
                    format!("{v:.2}"),
                    (xm - bw * 0.3, top + ymax * 0.05),
                    ("sans-serif", 11).into_font(),
                )))
                .p()?;
        }
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(GREY)
        .label_font(("sans-serif", 11))
        .position(SeriesLabelPosition::UpperRight)
        .draw()
        .p()?;
    Ok(())
}
