//! sweep.md / sweep.html and the sweep's figures: for a 1-D grid each headline measure
//! against the parameter with its 95 % CI band and the paper's value; for a 2-D grid a
//! heat map of each headline measure's mean.

use std::path::{Path, PathBuf};

use anyhow::Result;

use super::collect::{self, finished, protocol_changes, RunRow, SettingSummary};
use super::plan::Plan;
use super::spec::{BackendKind, Mode, SweepSpec};
use crate::analysis::MeanCi;
use crate::claims::{self, Measures, Verdict};
use crate::figures::{self, Figure, Line, Marker, Panel, Points, BLUE, GREY};
use crate::report::Doc;
use crate::runfolder::write_atomic;
use reach_protocol::paper::{PAPER_CUP_HITS, PAPER_TIMES};

/// The headline measures of the sweep's mode: (measure, title, the paper's value).
fn headline(spec: &SweepSpec) -> [(&'static str, &'static str, f64); 4] {
    match spec.mode {
        Mode::Train => [
            ("before_s", "untrained time (s)", PAPER_TIMES[0].1),
            ("after_3_contacts_s", "time after 3 contacts (s)", PAPER_TIMES[1].1),
            ("trained_s", "trained time (s)", PAPER_TIMES[2].1),
            ("trained_cup_hits", "trained cup hits", PAPER_CUP_HITS as f64),
        ],
        Mode::Screen => [
            ("before_s", "untrained time (s)", PAPER_TIMES[0].1),
            ("before_timeouts", "untrained timeouts", f64::NAN),
            ("need_curve_starts", "starts that need a curve", PAPER_CUP_HITS as f64),
            ("fig7_cells_a01", "Fig. 7 cells at A = 0.1", claims::COVERAGE * claims::CELLS),
        ],
    }
}

fn ci<'a>(s: &'a SettingSummary, m: &str) -> &'a MeanCi {
    s.ci(m).expect("a headline measure is a column")
}

fn fmt_ci(c: &MeanCi) -> String {
    if c.n == 0 || !c.mean.is_finite() {
        "-".into()
    } else if c.half_width.is_finite() {
        format!("{:.2} [{:.2}, {:.2}]", c.mean, c.lo, c.hi)
    } else {
        format!("{:.2}", c.mean)
    }
}

/// The x position of a grid value: the number if every value of the axis is one, else
/// its index.
fn xs(values: &[String]) -> (Vec<f64>, bool) {
    let nums: Vec<Option<f64>> = values.iter().map(|v| v.parse::<f64>().ok()).collect();
    if nums.iter().all(|x| x.is_some()) {
        (nums.into_iter().flatten().collect(), true)
    } else {
        ((0..values.len()).map(|i| i as f64).collect(), false)
    }
}

fn one_d(spec: &SweepSpec, sums: &[SettingSummary]) -> Figure {
    let axis = &spec.grid[0];
    let labels: Vec<String> = axis.values.iter().map(|v| v.spelling()).collect();
    let (x, numeric) = xs(&labels);
    let x_label = if numeric { axis.name.clone() } else { format!("{} ({})", axis.name, labels.join(", ")) };
    let panels = headline(spec)
        .iter()
        .map(|&(m, title, paper)| {
            let band: Vec<(f64, f64, f64)> = x.iter().zip(sums).map(|(x, s)| (*x, ci(s, m).lo, ci(s, m).hi)).collect();
            let mean: Vec<(f64, f64)> =
                x.iter().zip(sums).map(|(x, s)| (*x, ci(s, m).mean)).filter(|p| p.1.is_finite()).collect();
            let (x0, x1) = x.iter().fold((f64::MAX, f64::MIN), |a, v| (a.0.min(*v), a.1.max(*v)));
            let mut lines = vec![Line::new(mean.clone(), BLUE).width(2).label("mean over seeds (band: 95 % CI)")];
            if paper.is_finite() {
                lines.push(Line::new(vec![(x0, paper), (x1, paper)], GREY).dashed(true).label("paper"));
            }
            Panel::Band {
                title: title.to_owned(),
                x_label: x_label.clone(),
                y_label: title.to_owned(),
                band,
                color: BLUE,
                lines,
                points: vec![Points::new(mean, BLUE, 4, Marker::Circle)],
            }
        })
        .collect();
    Figure {
        title: format!("Sweep over {}: means over {} seeds", axis.name, spec.seeds),
        panels,
        cols: 2,
        panel_size: (560, 400),
    }
}

fn two_d(spec: &SweepSpec, sums: &[SettingSummary]) -> Figure {
    let (a, b) = (&spec.grid[0], &spec.grid[1]);
    let x_ticks: Vec<String> = b.values.iter().map(|v| v.spelling()).collect();
    let y_ticks: Vec<String> = a.values.iter().map(|v| v.spelling()).collect();
    let panels = headline(spec)
        .iter()
        .map(|&(m, title, paper)| {
            // setting k = i * |b| + j (the first axis slowest): row i, column j
            let values = (0..y_ticks.len())
                .map(|i| (0..x_ticks.len()).map(|j| ci(&sums[i * x_ticks.len() + j], m).mean).collect())
                .collect();
            Panel::Heatmap {
                title: format!("{title} (paper {paper})"),
                x_label: b.name.clone(),
                y_label: a.name.clone(),
                x_ticks: x_ticks.clone(),
                y_ticks: y_ticks.clone(),
                values,
            }
        })
        .collect();
    Figure {
        title: format!("Sweep over {} x {}: means over {} seeds", a.name, b.name, spec.seeds),
        panels,
        cols: 2,
        panel_size: (560, 440),
    }
}

/// The runs that failed or are missing, with where to look.
pub(crate) fn problems(spec: &SweepSpec, plan: &Plan, rows: &[RunRow], dir: &Path) -> Vec<String> {
    rows.iter()
        .filter(|r| r.status != "ok")
        .map(|r| {
            let mut s = format!("{} seed {}: {}", plan.settings[r.run.setting].label(), r.run.seed, r.status);
            if !r.error.is_empty() {
                s.push_str(&format!(" ({})", r.error.replace('\n', " ")));
            }
            if spec.backend.kind == BackendKind::Slurm {
                let k = plan.task_of(spec.backend.max_array, &r.run);
                s.push_str(&format!(
                    "; Slurm task {k}, log {}",
                    dir.join("slurm").join(format!("task-{k}.log")).display()
                ));
            }
            s
        })
        .collect()
}

fn cell(v: &Verdict) -> String {
    format!("{} ({})", if v.holds { "yes" } else { "**no**" }, v.seen)
}

fn listed(v: &[String]) -> String {
    if v.is_empty() {
        "none".into()
    } else {
        v.iter().map(|x| format!("`{x}`")).collect::<Vec<_>>().join(", ")
    }
}

/// Objective v3 (docs/calibration.md, v3.1): the settings ranked, each constraint's verdict
/// with what was seen, the numbers met, J, the departures and contradictions; then the
/// verdict per claim of the paper of the first.
fn v3_table(d: &mut Doc, plan: &Plan, rows: &[RunRow]) {
    let mut judged: Vec<(usize, claims::Judged)> = (0..plan.settings.len())
        .filter_map(|k| {
            let seeds = finished(rows, k);
            if seeds.is_empty() {
                return None;
            }
            let (dep, con) = protocol_changes(plan, rows, k);
            Some((k, claims::judge(&seeds, dep, con)))
        })
        .collect();
    if judged.is_empty() {
        return;
    }
    judged.sort_by(|a, b| a.1.cmp_by_key(&b.1));
    d.h(2, "Objective v3");
    let mut head = vec!["rank", "setting"];
    head.extend(judged[0].1.constraints.iter().map(|c| c.id));
    head.extend(["numbers met", "J", "departures", "contradictions", "seeds"]);
    let table = judged
        .iter()
        .enumerate()
        .map(|(rank, (k, j))| {
            let mut r = vec![(rank + 1).to_string(), format!("`{}`", plan.settings[*k].label())];
            r.extend(j.constraints.iter().map(cell));
            r.push(j.numbers_met());
            r.push(if j.j.is_finite() { format!("{:.3}", j.j) } else { "-".into() });
            r.push(listed(&j.departures));
            r.push(listed(&j.contradictions));
            r.push(j.seeds.to_string());
            r
        })
        .collect();
    d.table(&head, table);
    d.p("Ranked lexicographically (docs/calibration.md, objective v3): no contradiction of the paper's text first, then C1, C2, C2d, C3, C4, C5 in order, then the numbers met (untrained 1.25-2.33 s, after 3 contacts 0.98-1.82 s, trained 0.33-0.61 s, at least 60 valid starts), then J, then fewer departures from the printed protocol (read from each setting's run.json). C1 is each setting's world check (`world.json`); C2 at most 20 of 64 trained cup hits and 2 at forced starts; C2d learned detours at at least 70 % of at least 8 need-curve starts; C3 both Fig. 8 inversion leads within 0.03-0.15 s and the 90/90 trial south of the cup in 80 % of the seeds; C4 at least 75 % of the 441 arm-map cells at A = 0.1 and the spread at 0.9 below half of 0.1's; C5 after 3 contacts below untrained in 80 % of the seeds.");
    let (k, best) = &judged[0];
    d.h(3, &format!("The paper's claims: `{}`", plan.settings[*k].label()));
    let held: Vec<Vec<String>> = best.held_out.iter().map(|v| vec![v.id.into(), cell(v)]).collect();
    d.table(
        &["claim of the paper", "verdict", "evidence"],
        claims::paper_verdicts(best).into_iter().map(|v| vec![v.claim.into(), v.verdict.label(), v.evidence]).collect(),
    );
    d.p("Held out (checked, not ranked):");
    d.table(&["measure", "verdict"], held);
}

/// The screen (docs/calibration.md, v3.2): the worlds ranked by the training-free part of
/// objective v3 (ranking.csv has every row).
fn screen_table(d: &mut Doc, plan: &Plan, rows: &[RunRow]) {
    let (_, judged) = collect::screen_ranking_csv(plan, rows);
    if judged.is_empty() {
        return;
    }
    d.h(2, "Objective v3, training-free part");
    let mut head = vec!["rank", "setting", "score"];
    head.extend(judged[0].1.constraints.iter().chain(&judged[0].1.numbers).map(|c| c.id));
    head.extend(["J_screen", "departures", "contradictions", "seeds"]);
    let shown = judged.len().min(50);
    let table = judged[..shown]
        .iter()
        .enumerate()
        .map(|(rank, (k, j))| {
            let mut r =
                vec![(rank + 1).to_string(), format!("`{}`", plan.settings[*k].label()), format!("{:.3}", j.score())];
            r.extend(j.constraints.iter().chain(&j.numbers).map(cell));
            r.push(format!("{:.3}", j.j));
            r.push(listed(&j.departures));
            r.push(listed(&j.contradictions));
            r.push(j.seeds.to_string());
            r
        })
        .collect();
    d.table(&head, table);
    d.p(&format!(
        "The first {shown} of {} worlds (all of them in ranking.csv). Ranked lexicographically: no contradiction, then C1, C2 predicted (the need-curve and forced starts at most 20 of 64: the trained learner hits the cup at the need-curve starts, docs/calibration.md v3.0), the south pass predicted (the straight joint-space line from 90/90 deg to the aim cup-free and below the cup), C4, then the untrained time in range and at least 60 valid starts, then J_screen, then departures. The score folds this key into one number for an optimizer.",
        judged.len()
    ));
}

/// Write sweep.md, sweep.html and the figure; returns the Markdown's path.
pub fn write(spec: &SweepSpec, plan: &Plan, dir: &Path, rows: &[RunRow], sums: &[SettingSummary]) -> Result<PathBuf> {
    let mut d = Doc::default();
    let what = match spec.mode {
        Mode::Train => format!("{} cycles per run", spec.cycles),
        Mode::Screen => "a screen (no training: the world check, the untrained evaluation and Fig. 7)".to_owned(),
    };
    d.h(1, &format!("Sweep: {} settings x {} seeds", plan.settings.len(), spec.seeds));
    let ok = rows.iter().filter(|r| r.status == "ok").count();
    d.p(&format!(
        "{ok} of {} runs finished; {what}, seeds {}..{}; fixed overrides: {}. The runs are in `{}`; `sweep.csv` has one row per run, `summary.csv` the mean and 95 % confidence interval over the seeds (Student's t) of every measure. Regenerate this page with `reach sweep --collect {}`.",
        rows.len(),
        spec.seed,
        spec.seed + spec.seeds - 1,
        if spec.set.is_empty() { "none".to_owned() } else { spec.set.iter().map(|s| format!("`{s}`")).collect::<Vec<_>>().join(", ") },
        plan.layout(),
        dir.display()
    ));
    let heads = headline(spec);
    let mut rows_md = vec![{
        let mut r = vec!["paper".to_owned()];
        r.extend(heads.iter().map(|h| if h.2.is_finite() { format!("{}", h.2) } else { "-".into() }));
        r.push("-".into());
        r
    }];
    for (k, sum) in sums.iter().enumerate().take(200) {
        let mut r = vec![format!("`{}`", plan.settings[k].label())];
        r.extend(heads.iter().map(|h| fmt_ci(ci(sum, h.0))));
        r.push(sum.n.to_string());
        rows_md.push(r);
    }
    let mut head = vec!["setting"];
    head.extend(heads.iter().map(|h| h.1));
    head.push("seeds");
    d.table(&head, rows_md);
    if sums.len() > 200 {
        d.p(&format!("The first 200 of {} settings (all of them in summary.csv).", sums.len()));
    }
    match spec.mode {
        Mode::Train => v3_table(&mut d, plan, rows),
        Mode::Screen => screen_table(&mut d, plan, rows),
    }
    if dir.join("places.md").is_file() {
        d.p("The evaluation over cup places (beyond the paper): [places.md](places.md).");
    }
    let fig = match (spec.grid.len(), spec.points.is_empty()) {
        (1, true) => Some(one_d(spec, sums)),
        (2, true) => Some(two_d(spec, sums)),
        _ => None,
    };
    if let Some(f) = fig {
        figures::save(&f, dir, "sweep")?;
        d.img("sweep.png", "the headline measures over the grid (sweep.svg; data: summary.csv)");
    } else if spec.grid.len() > 2 || !spec.points.is_empty() {
        d.p("No figure: the settings are not a grid of one or two axes (see summary.csv).");
    }
    let probs = problems(spec, plan, rows, dir);
    if !probs.is_empty() {
        d.h(2, "Runs that did not finish");
        d.list(probs);
    }
    d.h(2, "Columns of sweep.csv");
    d.list(
        std::iter::once("`setting`: the setting's label; then one column per grid parameter and `seed`".to_owned())
            .chain(
                collect::columns(spec).iter().map(|c| format!("`{c}`: {}", Measures::describe(c).unwrap_or_default())),
            )
            .chain(std::iter::once("`status` (`ok`, `failed`, `missing`) and `error`".to_owned()))
            .collect(),
    );
    let md = dir.join("sweep.md");
    write_atomic(&md, d.markdown().as_bytes())?;
    write_atomic(&dir.join("sweep.html"), d.html("reach: sweep").as_bytes())?;
    Ok(md)
}
