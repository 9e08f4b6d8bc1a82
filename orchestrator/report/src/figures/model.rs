//! What a figure is: its panels, lines, points, scenes and colours (the description
//! every chart draws from; no drawing here).

use anyhow::{anyhow, Result};
use plotters::prelude::*;
use reach_protocol::geometry::Geometry;

/// The background of every top view.
#[derive(Debug, Clone)]
pub struct Scene {
    /// `None`: the plant has no cup parameters; no cup is drawn.
    pub geometry: Option<Geometry>,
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
        Line { pts, color, width: 1, dashed: false, label: None }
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
        Points { pts, color, size, marker, label: None }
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
    /// A curve with a shaded band (x, lo, hi), e.g. a mean and its confidence interval,
    /// plus lines and points.
    Band {
        title: String,
        x_label: String,
        y_label: String,
        band: Vec<(f64, f64, f64)>,
        color: RGBColor,
        lines: Vec<Line>,
        points: Vec<Points>,
    },
    /// A chart over a fixed data range `view` (x0, x1, y0, y1): coloured cells (x0, y0,
    /// x1, y1, colour) first, then lines (e.g. [`arrow`]s) and points; a note at the top.
    Field {
        title: String,
        x_label: String,
        y_label: String,
        view: (f64, f64, f64, f64),
        cells: Vec<(f64, f64, f64, f64, RGBColor)>,
        lines: Vec<Line>,
        points: Vec<Points>,
        note: Option<String>,
    },
    /// Colored cells with their values printed: `values[row][col]`, row 0 at the bottom
    /// (`y_ticks[0]`); NaN cells are left white.
    Heatmap {
        title: String,
        x_label: String,
        y_label: String,
        x_ticks: Vec<String>,
        y_ticks: Vec<String>,
        values: Vec<Vec<f64>>,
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

/// An arrow from `a` to `b` as one polyline (shaft, then both barbs of the head), the head
/// `head` long (in data units, at most half the shaft) and 25 deg wide.
pub fn arrow(a: (f64, f64), b: (f64, f64), head: f64) -> Vec<(f64, f64)> {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let len = dx.hypot(dy);
    if len == 0.0 || !len.is_finite() {
        return vec![a, b];
    }
    let h = head.min(0.5 * len);
    let back = dy.atan2(dx) + std::f64::consts::PI;
    let barb = |da: f64| (b.0 + h * (back + da).cos(), b.1 + h * (back + da).sin());
    let w = 25f64.to_radians();
    vec![a, b, barb(w), b, barb(-w)]
}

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

pub(crate) trait Plot<T> {
    fn p(self) -> Result<T>;
}
impl<T, E: std::fmt::Debug> Plot<T> for std::result::Result<T, E> {
    fn p(self) -> Result<T> {
        self.map_err(|e| anyhow!("drawing failed: {e:?}"))
    }
}
