//! A sweep's evaluation over cup places (beyond the paper, docs/generalization.md): every
//! run's `places.json` read back, then `places.csv` (one row per run: the mean time to reach
//! at the places it trained on and at the held-out ones, before and after training),
//! `places_summary.csv` (mean and 95 % CI over the seeds per setting) and `places.md` /
//! `places.html` with the table and the map of each setting's mean time over the table.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::Result;

use super::plan::Plan;
use crate::analysis::{self, MeanCi};
use crate::figures::{self, heat_color, Figure, Line, Marker, Panel, Points, DARK, RED};
use crate::protocol::places::{PlaceResult, PlacesFile};
use crate::report::Doc;
use crate::runfolder::{csv_number, write_atomic};

/// A held-out place at most this far from a place trained on is "near", m (on the study's
/// 3 cm grid: the places between a square's corners, 3 and 4.2 cm, and the first ring
/// outside; the others are "far").
pub const NEAR_M: f64 = 0.045;

/// The measures of a run's evaluation over places, as places.csv columns.
pub const PLACE_MEASURES: [&str; 12] = [
    "before_trained_places_s",
    "before_held_out_s",
    "trained_places_s",
    "held_out_s",
    "held_out_near_s",
    "held_out_far_s",
    "held_out_between_s",
    "held_out_outside_s",
    "trained_places_reached",
    "held_out_reached",
    "held_out_cup_hits",
    "held_out_places",
];

/// The mean over places of a per-place number.
fn mean_over(places: &[&PlaceResult], f: impl Fn(&PlaceResult) -> Option<f64>) -> f64 {
    let v: Vec<f64> = places.iter().filter_map(|p| f(p)).collect();
    if v.is_empty() {
        f64::NAN
    } else {
        v.iter().sum::<f64>() / v.len() as f64
    }
}

/// [`PLACE_MEASURES`] of one run's places.json (reached and cup hits as fractions of the
/// valid trials). Held out *between*: inside the training region's bounding box (between a
/// list's places); *outside*: the other held-out places (all of them without a region).
pub fn measures(f: &PlacesFile) -> [f64; PLACE_MEASURES.len()] {
    let valid = |p: &&PlaceResult| p.after.valid_postures > 0;
    let trained: Vec<&PlaceResult> = f.places.iter().filter(|p| p.trained).filter(valid).collect();
    let held: Vec<&PlaceResult> = f.places.iter().filter(|p| !p.trained).filter(valid).collect();
    let near: Vec<&PlaceResult> = held.iter().copied().filter(|p| p.distance_m <= NEAR_M).collect();
    let far: Vec<&PlaceResult> = held.iter().copied().filter(|p| p.distance_m > NEAR_M).collect();
    let between = |p: &PlaceResult| f.region.as_ref().is_some_and(|r| r.between((p.x, p.y)));
    let inner: Vec<&PlaceResult> = held.iter().copied().filter(|p| between(p)).collect();
    let outer: Vec<&PlaceResult> = held.iter().copied().filter(|p| !between(p)).collect();
    let frac = |g: &[&PlaceResult], f: &dyn Fn(&PlaceResult) -> u32| {
        let n: u32 = g.iter().map(|p| p.after.valid_postures).sum();
        if n == 0 {
            f64::NAN
        } else {
            g.iter().map(|p| f(p)).sum::<u32>() as f64 / n as f64
        }
    };
    [
        mean_over(&trained, |p| p.before.mean_time_s),
        mean_over(&held, |p| p.before.mean_time_s),
        mean_over(&trained, |p| p.after.mean_time_s),
        mean_over(&held, |p| p.after.mean_time_s),
        mean_over(&near, |p| p.after.mean_time_s),
        mean_over(&far, |p| p.after.mean_time_s),
        mean_over(&inner, |p| p.after.mean_time_s),
        mean_over(&outer, |p| p.after.mean_time_s),
        frac(&trained, &|p| p.after.reached),
        frac(&held, &|p| p.after.reached),
        frac(&held, &|p| p.after.cup_hits),
        held.len() as f64,
    ]
}

fn fmt_ci(c: &MeanCi, digits: usize) -> String {
    if c.n == 0 || !c.mean.is_finite() {
        "-".into()
    } else if c.half_width.is_finite() {
        format!("{:.d$} [{:.d$}, {:.d$}]", c.mean, c.lo, c.hi, d = digits)
    } else {
        format!("{:.d$}", c.mean, d = digits)
    }
}

/// One place of a setting's map: where, trained on or not, and the mean over the seeds of
/// its mean times before and after training, s.
#[derive(Debug, Clone, Copy)]
pub struct MapPlace {
    pub x: f64,
    pub y: f64,
    pub trained: bool,
    pub before: f64,
    pub after: f64,
}

/// The per-place mean over a setting's seeds of each place's mean time (before, after),
/// with the place's trained flag of the first run.
fn mean_map(files: &[&PlacesFile]) -> Vec<MapPlace> {
    let Some(first) = files.first() else { return Vec::new() };
    first
        .places
        .iter()
        .enumerate()
        .map(|(k, p)| {
            let at = |f: &dyn Fn(&PlaceResult) -> Option<f64>| {
                mean_over(&files.iter().filter_map(|x| x.places.get(k)).collect::<Vec<_>>(), f)
            };
            MapPlace {
                x: p.x,
                y: p.y,
                trained: p.trained,
                before: at(&|q| q.before.mean_time_s),
                after: at(&|q| q.after.mean_time_s),
            }
        })
        .collect()
}

/// The map figure of one setting: its mean times over the table before and after training,
/// a coloured square per place (0 s blue to 6 s red), trained places ringed, the home cup
/// and the working-space edge (when `edge` is given).
pub fn map_panels(title: &str, map: &[MapPlace], home: (f64, f64), edge: &[(f64, f64)]) -> Vec<Panel> {
    if map.is_empty() {
        return Vec::new();
    }
    let step = spacing(map);
    let view = crate::report::places::map_view(map.iter().map(|p| (p.x, p.y)), step);
    let panel = |which: &str, pick: &dyn Fn(&MapPlace) -> f64| {
        let h = 0.45 * step;
        let cells = map
            .iter()
            .filter(|p| pick(p).is_finite())
            .map(|p| (p.x - h, p.y - h, p.x + h, p.y + h, heat_color(pick(p), 0.0, 6.0)))
            .collect();
        let trained: Vec<(f64, f64)> = map.iter().filter(|p| p.trained).map(|p| (p.x, p.y)).collect();
        let mut lines = Vec::new();
        if !edge.is_empty() {
            lines.push(Line::new(edge.to_vec(), DARK).width(2).label("working-space edge"));
        }
        Panel::Field {
            title: format!("{title}: {which}"),
            x_label: "cup x (m)".into(),
            y_label: "cup y (m)".into(),
            view,
            cells,
            lines,
            points: vec![
                Points::new(trained, DARK, 7, Marker::Circle).label("trained place"),
                Points::new(vec![home], RED, 5, Marker::Cross).label("the paper's place"),
            ],
            note: Some("mean time to reach per cup place: blue 0 s ... red 6 s (timeout)".into()),
        }
    };
    vec![panel("before training", &|p| p.before), panel("after training", &|p| p.after)]
}

/// The smallest distance between two places of the map (its grid spacing), m.
fn spacing(map: &[MapPlace]) -> f64 {
    let mut d = f64::INFINITY;
    for (i, a) in map.iter().enumerate() {
        for b in &map[i + 1..] {
            let x = (a.x - b.x).hypot(a.y - b.y);
            if x > 1e-9 {
                d = d.min(x);
            }
        }
    }
    if d.is_finite() {
        d
    } else {
        0.04
    }
}

/// Collect the places of the sweep in `dir`: `None` when no run has a places.json.
pub fn collect(plan: &Plan, dir: &Path) -> Result<Option<PathBuf>> {
    let files: Vec<Option<PlacesFile>> = plan.runs.iter().map(|r| PlacesFile::read(&plan.run_dir(r)).ok()).collect();
    if files.iter().all(Option::is_none) {
        return Ok(None);
    }
    let mut csv = String::from("setting,seed,");
    csv.push_str(&PLACE_MEASURES.join(","));
    csv.push('\n');
    let mut per_run = Vec::new();
    for (run, f) in plan.runs.iter().zip(&files) {
        let m = f.as_ref().map(measures).unwrap_or([f64::NAN; PLACE_MEASURES.len()]);
        let label = plan.settings[run.setting].label();
        let _ = writeln!(
            csv,
            "\"{}\",{},{}",
            label.replace('"', "\"\""),
            run.seed,
            m.iter().map(|x| csv_number(*x)).collect::<Vec<_>>().join(",")
        );
        per_run.push((run.setting, f.is_some(), m));
    }
    write_atomic(&dir.join("places.csv"), csv.as_bytes())?;
    let mut sum = String::from("setting,n,");
    sum.push_str(
        &PLACE_MEASURES.iter().map(|m| format!("{m}_mean,{m}_ci95_lo,{m}_ci95_hi")).collect::<Vec<_>>().join(","),
    );
    sum.push('\n');
    let mut d = Doc::default();
    d.h(1, "Sweep: the evaluation over cup places");
    d.p(&format!(
        "Each run's 64-start evaluation at every cup place of its `places.json` (learning off), with the learner before and after training: the mean over places of each place's mean time to reach (a timeout counts 6 s), for the places the run trained on and the held-out ones (near: at most {:.1} cm from a place trained on), mean and 95 % confidence interval over the seeds (Student's t). Reached and cup hits: fractions of the valid trials after training. One row per run: `places.csv`; per setting: `places_summary.csv`. docs/generalization.md explains the measures.",
        NEAR_M * 100.0
    ));
    let mut rows = Vec::new();
    let mut panels = Vec::new();
    for (k, s) in plan.settings.iter().enumerate() {
        let ms: Vec<&[f64; PLACE_MEASURES.len()]> =
            per_run.iter().filter(|(i, read, _)| *i == k && *read).map(|(_, _, m)| m).collect();
        let cis: Vec<MeanCi> = (0..PLACE_MEASURES.len())
            .map(|j| analysis::mean_ci(&ms.iter().map(|m| m[j]).collect::<Vec<_>>()))
            .collect();
        let _ = writeln!(
            sum,
            "\"{}\",{},{}",
            s.label().replace('"', "\"\""),
            ms.len(),
            cis.iter()
                .map(|c| format!("{},{},{}", csv_number(c.mean), csv_number(c.lo), csv_number(c.hi)))
                .collect::<Vec<_>>()
                .join(",")
        );
        rows.push(vec![
            format!("`{}`", s.label()),
            ms.len().to_string(),
            fmt_ci(&cis[0], 2),
            fmt_ci(&cis[2], 2),
            fmt_ci(&cis[1], 2),
            fmt_ci(&cis[3], 2),
            fmt_ci(&cis[6], 2),
            fmt_ci(&cis[7], 2),
            fmt_ci(&cis[4], 2),
            fmt_ci(&cis[5], 2),
            fmt_ci(&cis[9], 2),
            fmt_ci(&cis[10], 2),
        ]);
        let fs: Vec<&PlacesFile> =
            plan.runs.iter().zip(&files).filter(|(r, _)| r.setting == k).filter_map(|(_, f)| f.as_ref()).collect();
        if let Some(first) = fs.first() {
            panels.extend(map_panels(&format!("setting {}", k + 1), &mean_map(&fs), first.home, &[]));
        }
    }
    write_atomic(&dir.join("places_summary.csv"), sum.as_bytes())?;
    d.table(
        &[
            "setting",
            "seeds",
            "before: trained places (s)",
            "after: trained places (s)",
            "before: held out (s)",
            "after: held out (s)",
            "after: between (s)",
            "after: outside (s)",
            "after: held out near (s)",
            "after: held out far (s)",
            "after: held out reached",
            "after: held out cup hits",
        ],
        rows,
    );
    if !panels.is_empty() {
        figures::save(&Figure { title: String::new(), panels, cols: 2, panel_size: (560, 480) }, dir, "places")?;
        d.img("places.png", "each setting's mean time over its seeds at each cup place, before and after training (places.svg), settings in the table's order");
    }
    let md = dir.join("places.md");
    write_atomic(&md, d.markdown().as_bytes())?;
    write_atomic(&dir.join("places.html"), d.html("Sweep: cup places").as_bytes())?;
    Ok(Some(md))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::protocol::places::{PlaceCondition, PlaceGroup, PlaceSet, PlaceWorld};

    fn place(x: f64, trained: bool, distance_m: f64, after: f64, reached: u32) -> PlaceResult {
        let c =
            |t: f64, reached: u32| PlaceCondition { mean_time_s: Some(t), valid_postures: 50, reached, cup_hits: 10 };
        PlaceResult {
            x,
            y: 0.3,
            trained,
            distance_m,
            world: PlaceWorld { valid_starts: 50, forced_starts: 0, need_curve_starts: 40, handle_cells: 100 },
            before: c(5.0, 5),
            after: c(after, reached),
        }
    }

    #[test]
    fn measures_split_trained_held_out_near_and_far() {
        let g = PlaceGroup {
            places: 0,
            before_s: None,
            after_s: None,
            after_reached: 0,
            after_cup_hits: 0,
            valid_postures: 0,
        };
        let mut none = place(0.3, false, 0.2, 1.0, 50);
        none.after.valid_postures = 0;
        let f = PlacesFile {
            format: 1,
            region: None,
            eval_places: PlaceSet::Places(vec![]),
            home: (0.0, 0.3),
            ability_before: 0.1,
            ability_after: 0.9,
            places: vec![
                place(0.0, true, 0.0, 1.0, 50),
                place(0.03, false, 0.03, 2.0, 40),
                place(0.06, false, 0.06, 4.0, 20),
                none,
            ],
            trained_places: g,
            held_out_places: g,
        };
        let m = measures(&f);
        assert_eq!(m[0], 5.0);
        assert_eq!(m[2], 1.0);
        assert_eq!(m[3], 3.0, "the mean of the two held-out places with valid starts");
        assert_eq!((m[4], m[5]), (2.0, 4.0));
        assert!(m[6].is_nan() && m[7] == 3.0, "without a region every held-out place is outside");
        assert_eq!(m[8], 1.0);
        assert_eq!(m[9], 60.0 / 100.0);
        assert_eq!(m[10], 20.0 / 100.0);
        assert_eq!(m[11], 2.0);
        // with a region from 0 to 0.03 m in x: the place at 0.03 lies between, 0.06 outside
        let f = PlacesFile {
            region: Some(crate::protocol::places::CupRegion::Places(vec![(0.0, 0.3), (0.03, 0.33)])),
            ..f
        };
        let m = measures(&f);
        assert_eq!((m[6], m[7]), (2.0, 4.0));
    }
}
