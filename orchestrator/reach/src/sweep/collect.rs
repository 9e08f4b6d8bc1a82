//! Collecting a sweep: every run folder read back (whatever backend ran it), then
//! `sweep.csv` (one row per run), `summary.csv` (mean and 95 % CI per setting),
//! `sweep.md` / `sweep.html` with a table and figures.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::Result;

use super::exec::{RunRecord, Status};
use super::plan::{Plan, Run};
use super::spec::SweepSpec;
use crate::analysis::{self, MeanCi};
use crate::runfolder::{write_atomic, EvalFile, Summary};
use crate::world::WorldFile;

/// A measure of a run, as a sweep.csv column.
pub const MEASURES: [&str; 24] = [
    "before_s",
    "after_3_contacts_s",
    "trained_s",
    "before_timeouts",
    "trained_cup_hits",
    "valid_postures",
    "inversion_lead_shoulder_s",
    "inversion_lead_elbow_s",
    "trials",
    "contacts",
    "invalid_draws",
    "trained_touches_reported",
    "trained_fingertip_touches",
    "c1",
    "forced_starts",
    "need_curve_starts",
    "trained_hits_forced",
    "trained_hits_need_curve",
    "fig8_leads_in_range",
    "fig8_south",
    "fig7_cells_a01",
    "fig7_spread_ratio",
    "after_3_below_before",
    "wall_s",
];

/// The measures summarised over seeds (wall time aside).
pub const SUMMARISED: usize = MEASURES.len() - 1;

/// The index of a measure in [`MEASURES`].
pub fn measure(name: &str) -> usize {
    MEASURES.iter().position(|m| *m == name).unwrap_or_else(|| panic!("no measure {name}"))
}

pub use crate::objective::v2::LEAD_RANGE_S;

/// One run read back.
#[derive(Debug, Clone)]
pub struct RunRow {
    pub run: Run,
    /// `ok`, `failed` or `missing`.
    pub status: &'static str,
    pub error: String,
    /// [`MEASURES`] in order (NaN when absent).
    pub values: [f64; MEASURES.len()],
}

fn nan_or<T: Into<f64>>(x: Option<T>) -> f64 {
    x.map(Into::into).unwrap_or(f64::NAN)
}

/// Read one run's folder.
pub fn read_run(plan: &Plan, run: &Run) -> RunRow {
    let dir = plan.run_dir(run);
    let record = RunRecord::read(&dir);
    let mut row =
        RunRow { run: run.clone(), status: "missing", error: String::new(), values: [f64::NAN; MEASURES.len()] };
    let Some(rec) = record else { return row };
    row.values[measure("wall_s")] = rec.wall_s;
    if rec.status == Status::Failed {
        row.status = "failed";
        row.error = rec.error.unwrap_or_default();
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
    let t = |c: &str| nan_or(eval.get(c).map(|c| c.mean_time_s));
    row.values[0] = t("before");
    row.values[1] = t("after_3_contacts");
    row.values[2] = t("trained");
    row.values[3] = nan_or(eval.get("before").map(|c| c.timeouts()));
    row.values[4] = nan_or(eval.get("trained").map(|c| c.cup_hits));
    row.values[5] = nan_or(eval.get("trained").map(|c| c.valid_postures));
    row.values[6] = nan_or(rec.inversion_lead_s[0]);
    row.values[7] = nan_or(rec.inversion_lead_s[1]);
    row.values[8] = summary.trials as f64;
    row.values[9] = summary.contacts as f64;
    row.values[10] = summary.invalid_draws as f64;
    let touches = eval.get("trained").and_then(|c| c.fingertip_touches());
    row.values[11] = nan_or(touches.map(|t| t.1));
    row.values[12] = nan_or(touches.map(|t| t.0));
    let flag = |b: bool| if b { 1.0 } else { 0.0 };
    if let Ok(w) = WorldFile::read(&plan.setting_dir(run.setting)) {
        row.values[measure("c1")] = flag(w.c1);
        row.values[measure("forced_starts")] = w.forced_starts as f64;
        row.values[measure("need_curve_starts")] = w.need_curve_starts as f64;
        if let Some(c) = eval.get("trained") {
            let hits = |f: &dyn Fn(&crate::world::Start) -> bool| {
                c.trials.iter().zip(&w.starts).filter(|(t, s)| t.valid && t.cup_hit && f(s)).count() as f64
            };
            row.values[measure("trained_hits_forced")] = hits(&|s| s.forced);
            row.values[measure("trained_hits_need_curve")] = hits(&|s| s.needs_curve);
        }
    }
    let in_range = |l: Option<f64>| l.is_some_and(|l| (LEAD_RANGE_S.0..=LEAD_RANGE_S.1).contains(&l));
    row.values[measure("fig8_leads_in_range")] =
        flag(in_range(rec.inversion_lead_s[0]) && in_range(rec.inversion_lead_s[1]));
    row.values[measure("fig8_south")] = nan_or(rec.fig8_south.map(flag));
    row.values[measure("fig7_cells_a01")] = nan_or(rec.fig7_cells_a01);
    if rec.fig7_spread_m.len() == 4 && rec.fig7_spread_m[0] > 0.0 {
        row.values[measure("fig7_spread_ratio")] = rec.fig7_spread_m[3] / rec.fig7_spread_m[0];
    }
    let (tb, t3) = (row.values[0], row.values[1]);
    if tb.is_finite() && t3.is_finite() {
        row.values[measure("after_3_below_before")] = flag(t3 < tb);
    }
    row
}

fn num(x: f64) -> String {
    if x.is_finite() {
        format!("{x}")
    } else {
        String::new()
    }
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
pub fn sweep_csv(spec: &SweepSpec, plan: &Plan, rows: &[RunRow]) -> String {
    let mut s = String::new();
    let mut head: Vec<String> = spec.grid.iter().map(|a| field(&a.name)).collect();
    head.push("seed".into());
    head.extend(MEASURES.iter().map(|m| m.to_string()));
    head.push("status".into());
    head.push("error".into());
    let _ = writeln!(s, "{}", head.join(","));
    for r in rows {
        let mut cells: Vec<String> = plan.settings[r.run.setting].values.iter().map(|(_, v)| field(v)).collect();
        cells.push(r.run.seed.to_string());
        cells.extend(r.values.iter().map(|v| num(*v)));
        cells.push(r.status.to_owned());
        cells.push(field(&r.error));
        let _ = writeln!(s, "{}", cells.join(","));
    }
    s
}

/// Per setting: n (ok runs) and each summarised measure's mean and CI.
pub fn summaries(plan: &Plan, rows: &[RunRow]) -> Vec<(usize, Vec<MeanCi>)> {
    (0..plan.settings.len())
        .map(|k| {
            let ok: Vec<&RunRow> = rows.iter().filter(|r| r.run.setting == k && r.status == "ok").collect();
            let cis = (0..SUMMARISED)
                .map(|m| analysis::mean_ci(&ok.iter().map(|r| r.values[m]).collect::<Vec<_>>()))
                .collect();
            (ok.len(), cis)
        })
        .collect()
}

/// summary.csv.
pub fn summary_csv(spec: &SweepSpec, plan: &Plan, sums: &[(usize, Vec<MeanCi>)]) -> String {
    let mut s = String::new();
    let mut head: Vec<String> = spec.grid.iter().map(|a| field(&a.name)).collect();
    head.push("n".into());
    for m in &MEASURES[..SUMMARISED] {
        head.extend([format!("{m}_mean"), format!("{m}_ci95_lo"), format!("{m}_ci95_hi")]);
    }
    let _ = writeln!(s, "{}", head.join(","));
    for (k, (n, cis)) in sums.iter().enumerate() {
        let mut cells: Vec<String> = plan.settings[k].values.iter().map(|(_, v)| field(v)).collect();
        cells.push(n.to_string());
        for c in cis {
            cells.extend([num(c.mean), num(c.lo), num(c.hi)]);
        }
        let _ = writeln!(s, "{}", cells.join(","));
    }
    s
}

/// What `collect` found.
pub struct Collected {
    pub rows: Vec<RunRow>,
    pub markdown: PathBuf,
}

impl Collected {
    pub fn count(&self, status: &str) -> usize {
        self.rows.iter().filter(|r| r.status == status).count()
    }
}

/// Read every run of the sweep in `dir` and write its tables, figures and report.
pub fn collect(spec: &SweepSpec, plan: &Plan, dir: &Path) -> Result<Collected> {
    let rows: Vec<RunRow> = plan.runs.iter().map(|r| read_run(plan, r)).collect();
    write_atomic(&dir.join("sweep.csv"), sweep_csv(spec, plan, &rows).as_bytes())?;
    let sums = summaries(plan, &rows);
    write_atomic(&dir.join("summary.csv"), summary_csv(spec, plan, &sums).as_bytes())?;
    super::places::collect(plan, dir)?;
    let markdown = super::doc::write(spec, plan, dir, &rows, &sums)?;
    Ok(Collected { rows, markdown })
}
