//! Beyond the paper: the run's evaluation over cup places (`places.json`, written by `reach
//! train` with `--cup-region` or `--eval-places`; docs/generalization.md) as a figure and a
//! report section. `places.png`: the mean time to reach at each place as a map over the table
//! (a square per place, 0 s blue to 6 s red), before training, after training at the places
//! trained on, and after training at the held-out places, with the working-space edge, the
//! system's cup and the training region; `places_map.csv` is its data.

use std::fmt::Write as _;

use anyhow::Result;

use super::canvas::{f, Canvas};
use super::doc::Doc;
use crate::figures::{heat_color, Figure, Line, Marker, Panel, Points, CUP, DARK, GREY, RED};
use crate::protocol::places::{CupRegion, PlaceResult, PlacesFile, PLACES_FILE};

/// The smallest distance between two places, m (the map's square size).
fn spacing(places: &[PlaceResult]) -> f64 {
    let mut d = f64::INFINITY;
    for (i, a) in places.iter().enumerate() {
        for b in &places[i + 1..] {
            let x = (a.x - b.x).hypot(a.y - b.y);
            if x > 1e-9 {
                d = d.min(x);
            }
        }
    }
    if d.is_finite() {
        d.min(0.05)
    } else {
        0.03
    }
}

fn circle(c: (f64, f64), r: f64) -> Vec<(f64, f64)> {
    (0..=72)
        .map(|k| {
            let a = std::f64::consts::TAU * k as f64 / 72.0;
            (c.0 + r * a.cos(), c.1 + r * a.sin())
        })
        .collect()
}

/// The view of a map of places (x0, x1, y0, y1): square in metres around the places with a
/// margin of 1.5 squares, and room above them for the legend.
pub fn map_view(places: impl Iterator<Item = (f64, f64)>, step: f64) -> (f64, f64, f64, f64) {
    let (x0, x1, y0, y1) = places.fold((f64::MAX, f64::MIN, f64::MAX, f64::MIN), |a, p| {
        (a.0.min(p.0), a.1.max(p.0), a.2.min(p.1), a.3.max(p.1))
    });
    let side = (x1 - x0).max(y1 - y0) + 3.0 * step;
    let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
    let half = 0.5 * side * 1.5;
    (cx - half, cx + half, cy - 0.5 * side, cy - 0.5 * side + 2.0 * half)
}

/// The runs of consecutive points of a polyline inside a view (a line leaving the view is
/// cut there, not drawn along its border).
pub fn inside(poly: &[(f64, f64)], (x0, x1, y0, y1): (f64, f64, f64, f64)) -> Vec<Vec<(f64, f64)>> {
    let mut out: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut run = Vec::new();
    for &p in poly {
        if p.0 >= x0 && p.0 <= x1 && p.1 >= y0 && p.1 <= y1 {
            run.push(p);
        } else if !run.is_empty() {
            out.push(std::mem::take(&mut run));
        }
    }
    if !run.is_empty() {
        out.push(run);
    }
    out.retain(|r| r.len() > 1);
    out
}

/// The outline of a training region (a list has none: its places are ringed).
fn outline(r: &CupRegion) -> Option<Vec<(f64, f64)>> {
    match r {
        CupRegion::Disc { x, y, r } => Some(circle((*x, *y), *r)),
        CupRegion::Rect { x0, y0, x1, y1 } => Some(vec![(*x0, *y0), (*x1, *y0), (*x1, *y1), (*x0, *y1), (*x0, *y0)]),
        CupRegion::Places(_) => None,
    }
}

/// places.png / places.svg and places_map.csv when the run has places.json; `false` if not.
pub fn draw(ctx: &Canvas) -> Result<bool> {
    let path = ctx.dir.join(PLACES_FILE);
    if !path.is_file() {
        return Ok(false);
    }
    let pf = PlacesFile::read(&ctx.dir)?;
    let mut csv = String::from("cup_x,cup_y,trained,distance_m,valid_starts,forced_starts,need_curve_starts,before_s,after_s,after_reached,after_cup_hits\n");
    for p in &pf.places {
        let _ = writeln!(
            csv,
            "{},{},{},{},{},{},{},{},{},{},{}",
            p.x,
            p.y,
            p.trained as u8,
            p.distance_m,
            p.world.valid_starts,
            p.world.forced_starts,
            p.world.need_curve_starts,
            f(p.before.mean_time_s.unwrap_or(f64::NAN)),
            f(p.after.mean_time_s.unwrap_or(f64::NAN)),
            p.after.reached,
            p.after.cup_hits
        );
    }
    ctx.write("places_map.csv", &csv)?;
    let h = 0.45 * spacing(&pf.places);
    let (x0, x1, y0, y1) = map_view(pf.places.iter().map(|p| (p.x, p.y)), 2.0 * h / 0.9);
    let mut base_lines = Vec::new();
    for (k, run) in inside(&ctx.scene.edge, (x0, x1, y0, y1)).into_iter().enumerate() {
        let l = Line::new(run, DARK).width(2);
        base_lines.push(if k == 0 { l.label("working-space edge (fingertip)") } else { l });
    }
    if let Some(g) = &ctx.scene.geometry {
        base_lines.push(Line::new(circle((g.cup_x, g.cup_y), g.cup_radius), CUP).label("the system's cup"));
    }
    if let Some(o) = pf.region.as_ref().and_then(outline) {
        base_lines.push(Line::new(o, GREY).dashed(true).label("training region"));
    }
    let trained: Vec<(f64, f64)> = pf.places.iter().filter(|p| p.trained).map(|p| (p.x, p.y)).collect();
    let panel = |title: &str, pick: &dyn Fn(&PlaceResult) -> Option<f64>| Panel::Field {
        title: title.to_owned(),
        x_label: "x (m)".into(),
        y_label: "y (m)".into(),
        view: (x0, x1, y0, y1),
        cells: pf
            .places
            .iter()
            .filter_map(|p| pick(p).map(|t| (p.x - h, p.y - h, p.x + h, p.y + h, heat_color(t, 0.0, 6.0))))
            .collect(),
        lines: base_lines.clone(),
        points: vec![
            Points::new(trained.clone(), DARK, 5, Marker::Circle).label("trained place"),
            Points::new(vec![pf.home], RED, 4, Marker::Cross).label("the system's place"),
        ],
        note: Some("square: the cup's place, coloured by the mean time to reach there (blue 0 s, red 6 s)".into()),
    };
    let fig = Figure {
        title: "Cup places: mean time to reach at each place of the table (64 starts each, learning off)".into(),
        panels: vec![
            panel("before training (every place)", &|p| p.before.mean_time_s),
            panel("after training, at the places trained on", &|p| if p.trained { p.after.mean_time_s } else { None }),
            panel("after training, at the held-out places", &|p| if p.trained { None } else { p.after.mean_time_s }),
        ],
        cols: 3,
        panel_size: (560, 520),
    };
    ctx.save(fig, "places")?;
    Ok(true)
}

fn secs(x: Option<f64>) -> String {
    x.map_or("-".into(), |t| format!("{t:.2}"))
}

/// The report's section on the evaluation over places (nothing without places.json).
pub fn section(d: &mut Doc, dir: &std::path::Path) {
    let Ok(pf) = PlacesFile::read(dir) else { return };
    d.h(2, "Cup places (beyond the paper)");
    let region = match &pf.region {
        Some(r) => format!("the cup's place of every training trial drawn from `{r}`"),
        None => format!(
            "the cup at the system's place ({}, {}) m in every training trial (the paper's)",
            pf.home.0, pf.home.1
        ),
    };
    d.p(&format!(
        "Trained with {region}; evaluated at {} places (`{}`) with the 64 starts each, learning off, with the learner before training (A = {:.2}) and after it (A = {:.2}); the paper's evaluations above stay at the system's place ({}, {}) m. Each place's world check: valid starts, forced starts (no cup-free path), starts that need a curve. docs/generalization.md explains the study.",
        pf.places.len(),
        pf.eval_places,
        pf.ability_before,
        pf.ability_after,
        pf.home.0,
        pf.home.1
    ));
    let g = |x: &crate::protocol::places::PlaceGroup| {
        vec![
            x.places.to_string(),
            secs(x.before_s),
            secs(x.after_s),
            format!("{} of {}", x.after_reached, x.valid_postures),
            format!("{} of {}", x.after_cup_hits, x.valid_postures),
        ]
    };
    let mut rows = Vec::new();
    for (name, x) in [("places trained on", &pf.trained_places), ("held-out places", &pf.held_out_places)] {
        let mut r = vec![name.to_owned()];
        r.extend(g(x));
        rows.push(r);
    }
    d.table(&["", "places", "before (s)", "after (s)", "after: reached", "after: cup hits"], rows);
    d.p("Means over places of each place's mean time to reach (a timeout counts 6 s); reached and cup hits over the valid starts after training.");
    let rows = pf
        .places
        .iter()
        .map(|p| {
            vec![
                format!("({:.3}, {:.3})", p.x, p.y),
                if p.trained { "trained".into() } else { format!("held out, {:.1} cm", p.distance_m * 100.0) },
                format!("{} / {} / {}", p.world.valid_starts, p.world.forced_starts, p.world.need_curve_starts),
                secs(p.before.mean_time_s),
                secs(p.after.mean_time_s),
                format!("{} of {}", p.after.reached, p.after.valid_postures),
                format!("{} of {}", p.after.cup_hits, p.after.valid_postures),
            ]
        })
        .collect();
    d.table(
        &[
            "place (m)",
            "trained / held out (distance)",
            "valid / forced / need a curve",
            "before (s)",
            "after (s)",
            "after: reached",
            "after: cup hits",
        ],
        rows,
    );
    if dir.join("places.png").is_file() {
        d.img("places.png", "The mean time to reach at each cup place: before training, after training at the places trained on and at the held-out ones (places_map.csv, places.csv)");
    }
}
