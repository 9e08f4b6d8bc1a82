//! sweep.md / sweep.html and the sweep's figures: for a 1-D grid each headline measure
//! against the parameter with its 95 % CI band and the paper's value; for a 2-D grid a
//! heat map of each headline measure's mean.

use std::path::{Path, PathBuf};

use anyhow::Result;

use super::collect::{measure, RunRow, MEASURES};
use super::plan::Plan;
use super::spec::{BackendKind, SweepSpec};
use crate::analysis::MeanCi;
use crate::figures::{self, Figure, Line, Marker, Panel, Points, BLUE, GREY};
use crate::objective::v2;
use crate::objective::Headline;
use crate::report::paper::{PAPER_CUP_HITS, PAPER_TIMES};
use crate::report::Doc;
use crate::runfolder::write_atomic;
use crate::runfolder::RunFile;

/// The headline measures: (index in MEASURES, title, the paper's value).
fn headline() -> [(usize, &'static str, f64); 4] {
    [
        (0, "untrained time (s)", PAPER_TIMES[0].1),
        (1, "time after 3 contacts (s)", PAPER_TIMES[1].1),
        (2, "trained time (s)", PAPER_TIMES[2].1),
        (4, "trained cup hits", PAPER_CUP_HITS as f64),
    ]
}

/// The objective's numbers of one setting: its means over `n` finished seeds. A Fig. 8 lead
/// counts only if at least half of the seeds invert (a seed without inversion has none).
fn objective_input(n: usize, c: &[MeanCi]) -> Headline {
    let lead = |m: &MeanCi| if 2 * m.n >= n && m.n > 0 { m.mean } else { f64::NAN };
    Headline {
        before_s: c[0].mean,
        after_3_s: c[1].mean,
        trained_s: c[2].mean,
        trained_cup_hits: c[4].mean,
        valid_postures: c[5].mean,
        lead_shoulder_s: lead(&c[6]),
        lead_elbow_s: lead(&c[7]),
    }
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

fn one_d(spec: &SweepSpec, sums: &[(usize, Vec<MeanCi>)]) -> Figure {
    let axis = &spec.grid[0];
    let labels: Vec<String> = axis.values.iter().map(|v| v.spelling()).collect();
    let (x, numeric) = xs(&labels);
    let x_label = if numeric { axis.name.clone() } else { format!("{} ({})", axis.name, labels.join(", ")) };
    let panels = headline()
        .iter()
        .map(|&(m, title, paper)| {
            let band: Vec<(f64, f64, f64)> = x.iter().zip(sums).map(|(x, (_, c))| (*x, c[m].lo, c[m].hi)).collect();
            let mean: Vec<(f64, f64)> =
                x.iter().zip(sums).map(|(x, (_, c))| (*x, c[m].mean)).filter(|p| p.1.is_finite()).collect();
            let (x0, x1) = x.iter().fold((f64::MAX, f64::MIN), |a, v| (a.0.min(*v), a.1.max(*v)));
            Panel::Band {
                title: title.to_owned(),
                x_label: x_label.clone(),
                y_label: title.to_owned(),
                band,
                color: BLUE,
                lines: vec![
                    Line::new(mean.clone(), BLUE).width(2).label("mean over seeds (band: 95 % CI)"),
                    Line::new(vec![(x0, paper), (x1, paper)], GREY).dashed(true).label("paper"),
                ],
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

fn two_d(spec: &SweepSpec, sums: &[(usize, Vec<MeanCi>)]) -> Figure {
    let (a, b) = (&spec.grid[0], &spec.grid[1]);
    let x_ticks: Vec<String> = b.values.iter().map(|v| v.spelling()).collect();
    let y_ticks: Vec<String> = a.values.iter().map(|v| v.spelling()).collect();
    let panels = headline()
        .iter()
        .map(|&(m, title, paper)| {
            // setting k = i * |b| + j (the first axis slowest): row i, column j
            let values = (0..y_ticks.len())
                .map(|i| (0..x_ticks.len()).map(|j| sums[i * x_ticks.len() + j].1[m].mean).collect())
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

/// Objective v2 (docs/calibration.md, v2.1): the settings ranked, each constraint's verdict
/// with what was seen, the numbers met, J and the departures from the printed protocol.
fn v2_table(d: &mut Doc, plan: &Plan, dir: &Path, rows: &[RunRow]) {
    let mut judged: Vec<(usize, v2::Judged, usize)> = (0..plan.settings.len())
        .filter_map(|k| {
            let seeds: Vec<Vec<f64>> =
                rows.iter().filter(|r| r.run.setting == k && r.status == "ok").map(|r| r.values.to_vec()).collect();
            let first = rows.iter().find(|r| r.run.setting == k && r.status == "ok")?;
            let params = RunFile::read(&plan.run_dir(&first.run)).map(|r| r.parameters).unwrap_or_default();
            Some((k, v2::judge(&seeds, &measure, v2::departures(&params)), seeds.len()))
        })
        .collect();
    if judged.is_empty() {
        return;
    }
    judged.sort_by(|a, b| a.1.cmp_by_key(&b.1));
    d.h(2, "Objective v2: the paper's world first");
    let cell = |v: &v2::Verdict| format!("{} ({})", if v.holds { "yes" } else { "**no**" }, v.seen);
    let table: Vec<Vec<String>> = judged
        .iter()
        .enumerate()
        .map(|(rank, (k, j, n))| {
            let mut r = vec![(rank + 1).to_string(), format!("`{}`", plan.settings[*k].label())];
            r.extend(j.constraints.iter().map(cell));
            r.push(format!("{} of 3", j.numbers_met));
            r.push(if j.j.is_finite() { format!("{:.3}", j.j) } else { "-".into() });
            r.push(if j.departures.is_empty() {
                "none".into()
            } else {
                j.departures.iter().map(|x| format!("`{x}`")).collect::<Vec<_>>().join(", ")
            });
            r.push(n.to_string());
            r
        })
        .collect();
    d.table(
        &[
            "rank",
            "setting",
            "C1 geometry",
            "C2 avoidance",
            "C3 Fig. 8",
            "C4 Fig. 7",
            "C5 scaffolding",
            "numbers met",
            "J",
            "departures",
            "seeds",
        ],
        table,
    );
    d.p(&format!(
        "Ranked lexicographically: C1 to C5 in order, then the numbers met (untrained 1.25-2.33 s, after 3 contacts 0.98-1.82 s, trained 0.33-0.61 s), then J, then fewer departures from the printed protocol (`eval_noise_scale` 1, `noise_buffer` 0, no torque limit or joint friction, `cup_contact_parts` 0, the plant's link lengths, no `mirror`; read from each setting's run.json). C1 is the world check of each setting (`world.json` in its folder, `reach world`); C2 at most 20 of 64 trained cup hits, at most 2 at forced starts and 30 % of the starts that need a curve; C3 both inversion leads within 0.03-0.15 s and the 90/90 trial south of the cup in 80 % of the seeds; C4 at least 75 % of the 441 arm-map cells at A = 0.1 and the spread at 0.9 below half of 0.1's; C5 after 3 contacts below untrained in 80 % of the seeds. Folder: {}.",
        dir.display()
    ));
}

/// Write sweep.md, sweep.html and the figure; returns the Markdown's path.
pub fn write(
    spec: &SweepSpec,
    plan: &Plan,
    dir: &Path,
    rows: &[RunRow],
    sums: &[(usize, Vec<MeanCi>)],
) -> Result<PathBuf> {
    let mut d = Doc::default();
    d.h(1, &format!("Sweep: {} settings x {} seeds", plan.settings.len(), spec.seeds));
    let ok = rows.iter().filter(|r| r.status == "ok").count();
    d.p(&format!(
        "{ok} of {} runs finished; {} cycles per run, seeds {}..{}; fixed overrides: {}. The runs are in `{}`; `sweep.csv` has one row per run, `summary.csv` the mean and 95 % confidence interval over the seeds (Student's t) of every measure. Regenerate this page with `reach sweep --collect {}`.",
        rows.len(),
        spec.cycles,
        spec.seed,
        spec.seed + spec.seeds - 1,
        if spec.set.is_empty() { "none".to_owned() } else { spec.set.iter().map(|s| format!("`{s}`")).collect::<Vec<_>>().join(", ") },
        plan.layout(),
        dir.display()
    ));
    let mut rows_md = vec![{
        let mut r = vec!["paper".to_owned()];
        r.extend(PAPER_TIMES.iter().map(|p| format!("{:.2}", p.1)));
        r.push(PAPER_CUP_HITS.to_string());
        r.push("0".into());
        r.push("5 of 5".into());
        r.push("1".into());
        r
    }];
    for (k, (n, c)) in sums.iter().enumerate() {
        let mut r = vec![format!("`{}`", plan.settings[k].label())];
        r.extend(headline().iter().map(|&(m, _, _)| fmt_ci(&c[m])));
        let h = objective_input(*n, c);
        r.push(if h.j().is_finite() { format!("{:.3}", h.j()) } else { "-".into() });
        r.push(if *n > 0 { h.targets_met() } else { "-".into() });
        r.push(n.to_string());
        rows_md.push(r);
    }
    d.table(
        &[
            "setting",
            "untrained (s)",
            "after 3 contacts (s)",
            "trained (s)",
            "trained cup hits",
            "J",
            "targets met",
            "seeds",
        ],
        rows_md,
    );
    d.p("J and the targets are the calibration objective of docs/calibration.md, on the means over the seeds: J is the mean squared relative error of the untrained, after-3-contacts and trained times and the trained cup-hit fraction of the valid postures against the paper's (1.79 s, 1.40 s, 0.47 s, 13 of 64); the targets are untrained 1.25-2.33 s, after 3 contacts 0.98-1.82 s and below untrained, trained 0.33-0.61 s, at most 20 of 64 cup hits, and both Fig. 8 inversion leads positive (in at least half of the seeds).");
    v2_table(&mut d, plan, dir, rows);
    if dir.join("places.md").is_file() {
        d.p("The evaluation over cup places (beyond the paper): [places.md](places.md).");
    }
    let fig = match spec.grid.len() {
        1 => Some(one_d(spec, sums)),
        2 => Some(two_d(spec, sums)),
        _ => None,
    };
    if let Some(f) = fig {
        figures::save(&f, dir, "sweep")?;
        d.img("sweep.png", "the headline measures over the grid (sweep.svg; data: summary.csv)");
    } else if spec.grid.len() > 2 {
        d.p("No figure: the grid has more than two axes (see summary.csv).");
    }
    let probs = problems(spec, plan, rows, dir);
    if !probs.is_empty() {
        d.h(2, "Runs that did not finish");
        d.list(probs);
    }
    d.h(2, "Columns of sweep.csv");
    d.p(&format!(
        "one per grid parameter, `seed`, {}, `status` (`ok`, `failed`, `missing`) and `error`. Times are the mean time to reach of the 64-posture evaluations (a timeout counts 6 s); the leads are Fig. 8's inversion leads of the trained learner.",
        MEASURES.iter().map(|m| format!("`{m}`")).collect::<Vec<_>>().join(", ")
    ));
    let md = dir.join("sweep.md");
    write_atomic(&md, d.markdown().as_bytes())?;
    write_atomic(&dir.join("sweep.html"), d.html("reach: sweep").as_bytes())?;
    Ok(md)
}
