//! Charts: time series, bars, curves with a confidence band, heat maps.

use anyhow::Result;
use plotters::coord::Shift;
use plotters::prelude::*;

use super::model::{BarSeries, Line, Plot, Points, DARK};
use super::scene::{bounds, draw_legend, draw_lines, draw_points, overlay};

pub(super) fn draw_series<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    x_label: &str,
    y_label: &str,
    lines: &[Line],
    points: &[Points],
    note: &Option<String>,
) -> Result<()> {
    let (x0, x1, y0, y1) = bounds(lines, points);
    let mut chart = xy_chart(area, title, (x_label, y_label), (x0, x1, y0, y1))?;
    overlay(area, &mut chart, (lines, points), note, (SeriesLabelPosition::UpperRight, 64))
}

pub(super) fn draw_bars<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    y_label: &str,
    groups: &[String],
    series: &[BarSeries],
) -> Result<()> {
    let ymax = series
        .iter()
        .flat_map(|s| s.values.iter().zip(&s.errors).map(|(v, e)| v + if e.is_finite() { *e } else { 0.0 }))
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
    draw_legend(&mut chart, SeriesLabelPosition::UpperRight)
}

/// A shaded band between lo and hi over x, then lines and points over it.
pub(super) fn draw_band<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    labels: (&str, &str, &str),
    band: &[(f64, f64, f64)],
    color: RGBColor,
    lines: &[Line],
    points: &[Points],
) -> Result<()> {
    let (title, x_label, y_label) = labels;
    let finite: Vec<(f64, f64, f64)> =
        band.iter().copied().filter(|(x, lo, hi)| x.is_finite() && lo.is_finite() && hi.is_finite()).collect();
    let mut all = lines.to_vec();
    all.push(Line::new(finite.iter().flat_map(|&(x, lo, hi)| [(x, lo), (x, hi)]).collect(), color));
    let (x0, x1, y0, y1) = bounds(&all, points);
    let mut chart = xy_chart(area, title, (x_label, y_label), (x0, x1, y0, y1))?;
    if finite.len() >= 2 {
        let mut poly: Vec<(f64, f64)> = finite.iter().map(|&(x, lo, _)| (x, lo)).collect();
        poly.extend(finite.iter().rev().map(|&(x, _, hi)| (x, hi)));
        chart.draw_series(std::iter::once(Polygon::new(poly, color.mix(0.2).filled()))).p()?;
    } else {
        for &(x, lo, hi) in &finite {
            chart
                .draw_series(std::iter::once(PathElement::new(vec![(x, lo), (x, hi)], color.mix(0.5).stroke_width(6))))
                .p()?;
        }
    }
    let mut legend = false;
    draw_lines(&mut chart, lines, &mut legend)?;
    draw_points(&mut chart, points, &mut legend)?;
    if legend {
        draw_legend(&mut chart, SeriesLabelPosition::UpperRight)?;
    }
    Ok(())
}

/// A titled x-y chart over `x0..x1, y0..y1` with its axes drawn and labelled.
fn xy_chart<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    title: &str,
    (x_label, y_label): (&str, &str),
    (x0, x1, y0, y1): (f64, f64, f64, f64),
) -> Result<
    ChartContext<'a, DB, Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>>,
> {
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
    Ok(chart)
}

/// Blue (low) to red (high) over [lo, hi].
pub(super) fn heat(v: f64, lo: f64, hi: f64) -> RGBColor {
    let t = if hi > lo { ((v - lo) / (hi - lo)).clamp(0.0, 1.0) } else { 0.5 };
    let mix = |a: f64, b: f64| (a + (b - a) * t).round() as u8;
    RGBColor(mix(49.0, 215.0), mix(130.0, 48.0), mix(189.0, 39.0))
}

/// Coloured cells, then lines and points, over a fixed data range.
pub(super) fn draw_field<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    labels: (&str, &str, &str),
    (x0, x1, y0, y1): (f64, f64, f64, f64),
    cells: &[(f64, f64, f64, f64, RGBColor)],
    (lines, points): (&[Line], &[Points]),
    note: &Option<String>,
) -> Result<()> {
    let (title, x_label, y_label) = labels;
    let mut chart = xy_chart(area, title, (x_label, y_label), (x0, x1, y0, y1))?;
    chart.draw_series(cells.iter().map(|&(a, b, c, d, col)| Rectangle::new([(a, b), (c, d)], col.filled()))).p()?;
    overlay(area, &mut chart, (lines, points), note, (SeriesLabelPosition::UpperRight, 64))
}

/// Cells colored by value with the value printed in each.
pub(super) fn draw_heatmap<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    labels: (&str, &str, &str),
    x_ticks: &[String],
    y_ticks: &[String],
    values: &[Vec<f64>],
) -> Result<()> {
    let (title, x_label, y_label) = labels;
    let (nx, ny) = (x_ticks.len().max(1), y_ticks.len().max(1));
    let finite = values.iter().flatten().copied().filter(|v| v.is_finite());
    let (lo, hi) = finite.fold((f64::MAX, f64::MIN), |a, v| (a.0.min(v), a.1.max(v)));
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 15))
        .margin(8)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(0f64..nx as f64, 0f64..ny as f64)
        .p()?;
    let xt = x_ticks.to_vec();
    let yt = y_ticks.to_vec();
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .x_labels(nx * 2 + 1)
        .y_labels(ny * 2 + 1)
        .x_label_formatter(&move |x: &f64| tick(&xt, *x))
        .y_label_formatter(&move |y: &f64| tick(&yt, *y))
        .label_style(("sans-serif", 11))
        .draw()
        .p()?;
    for (r, row) in values.iter().enumerate() {
        for (c, &v) in row.iter().enumerate() {
            let (x, y) = (c as f64, r as f64);
            if v.is_finite() {
                chart
                    .draw_series(std::iter::once(Rectangle::new(
                        [(x, y), (x + 1.0, y + 1.0)],
                        heat(v, lo, hi).filled(),
                    )))
                    .p()?;
            }
            let text = if v.is_finite() { format!("{v:.3}") } else { "-".into() };
            chart
                .draw_series(std::iter::once(Text::new(
                    text,
                    (x + 0.35, y + 0.55),
                    ("sans-serif", 12).into_font().color(&DARK),
                )))
                .p()?;
        }
    }
    Ok(())
}

/// The label of the cell whose centre is at `v` (cells span [k, k + 1]).
fn tick(labels: &[String], v: f64) -> String {
    let k = v - 0.5;
    if (k - k.round()).abs() < 1e-6 && k >= -1e-6 {
        labels.get(k.round() as usize).cloned().unwrap_or_default()
    } else {
        String::new()
    }
}
