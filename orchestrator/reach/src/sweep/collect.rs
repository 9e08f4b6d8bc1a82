//! Collecting a sweep: every run folder read back (whatever backend ran it), then
//! `sweep.csv` (one row per run), `summary.csv` (mean and 95 % CI per setting),
//! `sweep.md` / `sweep.html` with a table and figures.

use std::fmt::Write as _;

use super::exec::{RunRecord, Status};
use super::plan::{Plan, Run};
use super::spec::{Mode, SweepSpec};
use crate::analysis::{self, MeanCi};
use crate::claims::{self, measures, Measures, SCREEN_COLUMNS, TRAIN_COLUMNS};
use crate::runfolder::{csv_number, EvalFile, Summary};
use crate::screen::ScreenFile;
use crate::world::WorldFile;

/// The columns of this sweep's `sweep.csv` and `summary.csv` (names of [`Measures`]).
pub fn columns(spec: &SweepSpec) -> &'static [&'static str] {
    match spec.mode {
        Mode::Train => TRAIN_COLUMNS,
        Mode::Screen => SCREEN_COLUMNS,
    }
}

/// One run read back.
#[derive(Debug, Clone)]
pub struct RunRow {
    pub run: Run,
    /// `ok`, `failed` or `missing`.
    pub status: &'static str,
    pub error: String,
    /// What the run measured (NaN when absent).
    pub m: Measures,
}

fn nan_or<T: Into<f64>>(x: Option<T>) -> f64 {
    x.map(Into::into).unwrap_or(f64::NAN)
}

/// Read one run's folder.
pub fn read_run(spec: &SweepSpec, plan: &Plan, run: &Run) -> RunRow {
    let dir = plan.run_dir(run);
    let record = RunRecord::read(&dir);
    let mut row = RunRow { run: run.clone(), status: "missing", error: String::new(), m: Measures::none() };
    let Some(rec) = record else { return row };
    row.m.wall_s = rec.wall_s;
    if rec.status == Status::Failed {
        row.status = "failed";
        row.error = rec.error.unwrap_or_default();
        return row;
    }
    let world = WorldFile::read(&plan.setting_dir(run.setting)).ok();
    if spec.mode == Mode::Screen {
        match ScreenFile::read(&dir) {
            Ok(sc) => {
                row.status = "ok";
                let m = &mut row.m;
                m.before_s = sc.before.mean_time_s;
                m.before_timeouts = sc.before.timeouts() as f64;
                m.before_cup_hits = sc.before.cup_hits as f64;
                m.valid_postures = sc.before.valid_postures as f64;
                m.fig7_cells_a01 = nan_or(sc.cells_at(0.1));
                m.fig7_cells_a09 = nan_or(sc.cells_at(0.9));
                m.fig7_spread_ratio = nan_or(sc.spread_ratio());
                if let Some(w) = &world {
                    measures::world_measures(m, w, None);
                }
            }
            Err(e) => {
                row.status = "failed";
                row.error = format!("{e:#}");
            }
        }
        return row;
    }
    let (eval, summary) = match (EvalFile::read(&dir), Summary::read(&dir)) {
        (Ok(e), Ok(s)) => (e.present(), s),
        (Err(e), _) | (_, Err(e)) => {
            row.status = "failed";
            row.error = format!("{e:#}");
            return row;
        }
    };
    row.status = "ok";
    row.m = measures::of_run(&measures::RunFacts {
        conditions: &eval,
        summary: Some(&summary),
        world: world.as_ref(),
        leads: rec.inversion_lead_s,
        south: rec.fig8_south,
        fig7_cells_a01: rec.fig7_cells_a01,
        fig7_spread_m: &rec.fig7_spread_m,
        ep: rec.ep,
    });
    row.m.wall_s = rec.wall_s;
    row
}

/// A CSV field: quoted when it holds a comma, quote or line break.
fn field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\"").replace(['\n', '\r'], " "))
    } else {
        s.to_owned()
    }
}

/// sweep.csv.
/// The value of each grid axis in setting `k` (a setting's own values also hold its point's).
fn grid_values(spec: &SweepSpec, plan: &Plan, k: usize) -> Vec<String> {
    let values = &plan.settings[k].values;
    spec.grid
        .iter()
        .map(|a| values.iter().rev().find(|(n, _)| *n == a.name).map(|(_, v)| v.clone()).unwrap_or_default())
        .collect()
}

/// sweep.csv: the setting's label, its grid values, the seed, the mode's columns, status,
/// error.
pub fn sweep_csv(spec: &SweepSpec, plan: &Plan, rows: &[RunRow]) -> String {
    let mut s = String::new();
    let mut head: Vec<String> = vec!["setting".into()];
    head.extend(spec.grid.iter().map(|a| field(&a.name)));
    head.push("seed".into());
    let cols = columns(spec);
    head.extend(cols.iter().map(|m| m.to_string()));
    head.push("status".into());
    head.push("error".into());
    let _ = writeln!(s, "{}", head.join(","));
    for r in rows {
        let mut cells: Vec<String> = vec![field(&plan.settings[r.run.setting].label())];
        cells.extend(grid_values(spec, plan, r.run.setting).into_iter().map(|v| field(&v)));
        cells.push(r.run.seed.to_string());
        cells.extend(cols.iter().map(|c| csv_number(r.m.get(c).expect("a column is a measure"))));
        cells.push(r.status.to_owned());
        cells.push(field(&r.error));
        let _ = writeln!(s, "{}", cells.join(","));
    }
    s
}

/// One setting's summary: its finished runs, and the mean and CI of each column (wall time
/// aside) by name.
#[derive(Debug, Clone)]
pub struct SettingSummary {
    pub n: usize,
    pub cis: Vec<(&'static str, MeanCi)>,
}

impl SettingSummary {
    /// The mean and CI of the measure called `name`.
    pub fn ci(&self, name: &str) -> Option<&MeanCi> {
        self.cis.iter().find(|(n, _)| *n == name).map(|c| &c.1)
    }
}

/// The columns summarised over seeds (wall time aside).
fn summarised(spec: &SweepSpec) -> impl Iterator<Item = &'static str> {
    columns(spec).iter().copied().filter(|c| *c != "wall_s")
}

/// The finished runs of setting `k`.
pub fn finished(rows: &[RunRow], k: usize) -> Vec<Measures> {
    rows.iter().filter(|r| r.run.setting == k && r.status == "ok").map(|r| r.m).collect()
}

/// Per setting: n (ok runs) and each summarised measure's mean and CI.
pub fn summaries(spec: &SweepSpec, plan: &Plan, rows: &[RunRow]) -> Vec<SettingSummary> {
    (0..plan.settings.len())
        .map(|k| {
            let ok = finished(rows, k);
            let cis = summarised(spec)
                .map(|c| (c, analysis::mean_ci(&ok.iter().filter_map(|m| m.get(c)).collect::<Vec<_>>())))
                .collect();
            SettingSummary { n: ok.len(), cis }
        })
        .collect()
}

/// summary.csv.
pub fn summary_csv(spec: &SweepSpec, plan: &Plan, sums: &[SettingSummary]) -> String {
    let mut s = String::new();
    let mut head: Vec<String> = vec!["setting".into()];
    head.extend(spec.grid.iter().map(|a| field(&a.name)));
    head.push("n".into());
    for m in summarised(spec) {
        head.extend([format!("{m}_mean"), format!("{m}_ci95_lo"), format!("{m}_ci95_hi")]);
    }
    let _ = writeln!(s, "{}", head.join(","));
    for (k, sum) in sums.iter().enumerate() {
        let mut cells: Vec<String> = vec![field(&plan.settings[k].label())];
        cells.extend(grid_values(spec, plan, k).into_iter().map(|v| field(&v)));
        cells.push(sum.n.to_string());
        for (_, c) in &sum.cis {
            cells.extend([csv_number(c.mean), csv_number(c.lo), csv_number(c.hi)]);
        }
        let _ = writeln!(s, "{}", cells.join(","));
    }
    s
}

/// A setting's departures and contradictions, from the bound parameters of its first
/// finished run (run.json's, or screen.json's in a screen).
pub fn protocol_changes(plan: &Plan, rows: &[RunRow], k: usize) -> (Vec<String>, Vec<String>) {
    let Some(first) = rows.iter().find(|r| r.run.setting == k && r.status == "ok") else {
        return (Vec::new(), Vec::new());
    };
    let dir = plan.run_dir(&first.run);
    let params = crate::runfolder::RunFile::read(&dir)
        .map(|r| r.parameters)
        .or_else(|_| ScreenFile::read(&dir).map(|s| s.parameters))
        .unwrap_or_default();
    (claims::protocol::departures(&params), claims::protocol::contradictions(&params))
}

/// ranking.csv of a screen: one row per setting in the screen's order (objective v3's
/// training-free part), with its score for an optimizer and each constraint and number.
pub fn screen_ranking_csv(plan: &Plan, rows: &[RunRow]) -> (String, Vec<(usize, claims::ScreenJudged)>) {
    let mut judged: Vec<(usize, claims::ScreenJudged)> = (0..plan.settings.len())
        .filter_map(|k| {
            let seeds = finished(rows, k);
            if seeds.is_empty() {
                return None;
            }
            let (d, c) = protocol_changes(plan, rows, k);
            Some((k, claims::judge_screen(&seeds, d, c)))
        })
        .collect();
    judged.sort_by(|a, b| a.1.cmp_by_key(&b.1));
    let mut s = String::new();
    let mut head = vec!["rank".to_owned(), "setting".into(), "score".into(), "j_screen".into()];
    if let Some((_, j)) = judged.first() {
        head.extend(j.constraints.iter().chain(&j.numbers).map(|v| field(v.id)));
    }
    head.extend(["departures".into(), "contradictions".into(), "seeds".into()]);
    let _ = writeln!(s, "{}", head.join(","));
    for (rank, (k, j)) in judged.iter().enumerate() {
        let mut cells =
            vec![(rank + 1).to_string(), field(&plan.settings[*k].label()), csv_number(j.score()), csv_number(j.j)];
        cells.extend(j.constraints.iter().chain(&j.numbers).map(|v| measures::flag(v.holds).to_string()));
        cells.push(field(&j.departures.join(" ")));
        cells.push(field(&j.contradictions.join(" ")));
        cells.push(j.seeds.to_string());
        let _ = writeln!(s, "{}", cells.join(","));
    }
    (s, judged)
}
