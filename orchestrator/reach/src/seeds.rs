//! `reach train --seeds N`: the whole experiment for N seeds, one seed per core
//! (rayon; each seed loads its own FMU instances), then the mean and 95% confidence
//! interval of each evaluation condition over the seeds.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{anyhow, bail, Context, Result};
use rayon::prelude::*;

use crate::analysis::{self, MeanCi};
use crate::figures::{self, BarSeries, Figure, Panel, BLUE, GREY};
use crate::protocol::{RunConfig, Trainer};
use crate::report::{self, condition_label, Doc, ReportNumbers, PAPER_TIMES};
use crate::runfolder::write_atomic;

pub struct SweepOut {
    pub markdown: PathBuf,
    pub html: PathBuf,
    pub per_seed: Vec<ReportNumbers>,
    /// (condition, time CI, cup-hit CI)
    pub ci: Vec<(String, MeanCi, MeanCi)>,
}

fn one_seed(cfg: RunConfig, dir: PathBuf) -> Result<(ReportNumbers, f64)> {
    let t0 = Instant::now();
    let trainer = Trainer::start(cfg.clone(), &dir, true)?;
    trainer.run()?;
    let r = report::write_report(&dir)?;
    Ok((r.numbers, t0.elapsed().as_secs_f64()))
}

/// Run seeds `base.seed .. base.seed + n` into `out/seed-<s>/` and write the sweep's
/// tables, figure and report into `out`. `threads` = 0: one per core.
/// The finished seeds.
struct Seeds {
    base: RunConfig,
    seeds: Vec<u64>,
    threads: usize,
    elapsed: f64,
    per_seed: Vec<ReportNumbers>,
    /// (condition, time CI, cup-hit CI)
    ci: Vec<(String, MeanCi, MeanCi)>,
}

pub fn run(base: &RunConfig, n: u64, out: &Path, threads: usize, quiet: bool) -> Result<SweepOut> {
    if n == 0 {
        bail!("--seeds must be at least 1");
    }
    if out.exists() && std::fs::read_dir(out).map(|mut d| d.next().is_some()).unwrap_or(true) {
        bail!("output folder {} exists and is not empty", out.display());
    }
    std::fs::create_dir_all(out).with_context(|| format!("cannot create output folder {}", out.display()))?;
    let cores = std::thread::available_parallelism().map(|c| c.get()).unwrap_or(1);
    let threads = if threads == 0 { cores } else { threads }.min(n as usize).max(1);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| anyhow!("cannot start {threads} threads: {e}"))?;
    let seeds: Vec<u64> = (0..n).map(|k| base.seed + k).collect();
    if !quiet {
        eprintln!(
            "reach train --seeds {n}: seeds {}..{} ({} cycles each), {threads} at a time, into {}",
            seeds[0],
            seeds[seeds.len() - 1],
            base.cycles,
            out.display()
        );
    }
    let t0 = Instant::now();
    let results: Vec<Result<ReportNumbers>> = pool.install(|| {
        seeds
            .par_iter()
            .map(|&s| {
                let mut cfg = base.clone();
                cfg.seed = s;
                let dir = out.join(format!("seed-{s}"));
                let r = one_seed(cfg, dir).with_context(|| format!("seed {s}"));
                if !quiet {
                    match &r {
                        Ok((num, secs)) => {
                            let t = |c: &str| {
                                num.conditions
                                    .get(c)
                                    .map(|x| format!("{:.2}", x.mean_time_s))
                                    .unwrap_or_else(|| "-".into())
                            };
                            eprintln!(
                                "  seed {s}: before {} s, after 3 contacts {} s, trained {} s ({secs:.0} s)",
                                t("before"),
                                t("after_3_contacts"),
                                t("trained")
                            );
                        }
                        Err(e) => eprintln!("  seed {s}: failed: {e:#}"),
                    }
                }
                r.map(|x| x.0)
            })
            .collect()
    });
    let mut per_seed = Vec::new();
    for r in results {
        per_seed.push(r?);
    }
    let elapsed = t0.elapsed().as_secs_f64();
    let ci = report::ci_rows(&per_seed);
    let s = Seeds { base: base.clone(), seeds, threads, elapsed, per_seed, ci };
    let (lead_s, lead_e) = write_tables(out, &s)?;
    draw_figure(out, &s)?;
    let (markdown, html) = write_doc(out, &s, &lead_s, &lead_e)?;
    Ok(SweepOut { markdown, html, per_seed: s.per_seed, ci: s.ci })
}

/// sweep.csv (one row per seed and condition), sweep_ci.csv and sweep.json. Returns the
/// Fig. 8 inversion leads' mean and CI (shoulder, elbow).
fn write_tables(out: &Path, s: &Seeds) -> Result<(MeanCi, MeanCi)> {
    let (per_seed, ci, seeds, base, threads, elapsed) = (&s.per_seed, &s.ci, &s.seeds, &s.base, s.threads, s.elapsed);
    let mut csv = String::from("seed,condition,mean_time_s,cup_hits,valid_postures,timeouts,ability,at_cycle,touches_reported,fingertip_touches\n");
    for r in per_seed.iter() {
        for (name, c) in &r.conditions {
            let (told, tips) =
                c.touches.as_ref().map(|t| (t.reported.to_string(), t.fingertip.to_string())).unwrap_or_default();
            let _ = writeln!(
                csv,
                "{},{name},{},{},{},{},{},{},{told},{tips}",
                r.seed, c.mean_time_s, c.cup_hits, c.valid_postures, c.timeouts, c.ability, c.at_cycle
            );
        }
    }
    write_atomic(&out.join("sweep.csv"), csv.as_bytes())?;
    let mut csv = String::from("condition,paper_mean_time_s,seeds,mean_time_s,sd_s,ci95_lo_s,ci95_hi_s,cup_hits_mean,cup_hits_ci95_lo,cup_hits_ci95_hi\n");
    for ((name, t, h), (_, paper)) in ci.iter().zip(PAPER_TIMES) {
        let _ =
            writeln!(csv, "{name},{paper},{},{},{},{},{},{},{},{}", t.n, t.mean, t.sd, t.lo, t.hi, h.mean, h.lo, h.hi);
    }
    write_atomic(&out.join("sweep_ci.csv"), csv.as_bytes())?;
    let leads = |f: &dyn Fn(&ReportNumbers) -> Option<f64>| -> MeanCi {
        analysis::mean_ci(&per_seed.iter().map(|r| f(r).unwrap_or(f64::NAN)).collect::<Vec<_>>())
    };
    let lead_s = leads(&|r| r.inversion_lead_shoulder_s);
    let lead_e = leads(&|r| r.inversion_lead_elbow_s);
    write_atomic(
        &out.join("sweep.json"),
        serde_json::to_string_pretty(&serde_json::json!({
            "seeds": seeds,
            "cycles": base.cycles,
            "threads": threads,
            "elapsed_s": elapsed,
            "ci95": ci.iter().map(|(n, t, h)| serde_json::json!({"condition": n, "time_s": t, "cup_hits": h})).collect::<Vec<_>>(),
            "lead_shoulder_s": lead_s,
            "lead_elbow_s": lead_e,
            "per_seed": per_seed,
        }))?
        .as_bytes(),
    )?;

    Ok((lead_s, lead_e))
}

/// sweep_fig3a.png/svg: paper vs the mean over seeds with its 95 % CI.
fn draw_figure(out: &Path, s: &Seeds) -> Result<()> {
    let (n, ci, base) = (s.seeds.len(), &s.ci, &s.base);
    let groups: Vec<String> = PAPER_TIMES.iter().map(|(n, _)| condition_label(n).to_owned()).collect();
    figures::save(
        &Figure {
            title: format!("Mean time to reach over {n} seeds (error bars: 95% CI)"),
            panels: vec![Panel::Bars {
                title: format!("{} cycles per seed", base.cycles),
                y_label: "time (s)".into(),
                groups,
                series: vec![
                    BarSeries {
                        name: "paper (one run)".into(),
                        color: GREY,
                        values: PAPER_TIMES.iter().map(|p| p.1).collect(),
                        errors: vec![f64::NAN; 3],
                    },
                    BarSeries {
                        name: format!("this project, {n} seeds"),
                        color: BLUE,
                        values: ci.iter().map(|c| c.1.mean).collect(),
                        errors: ci.iter().map(|c| c.1.half_width).collect(),
                    },
                ],
            }],
            cols: 1,
            panel_size: (720, 460),
        },
        out,
        "sweep_fig3a",
    )?;
    Ok(())
}

/// report.md / report.html of the seeds.
fn write_doc(out: &Path, s: &Seeds, lead_s: &MeanCi, lead_e: &MeanCi) -> Result<(PathBuf, PathBuf)> {
    let (n, per_seed, ci, seeds, base, threads, elapsed) =
        (s.seeds.len(), &s.per_seed, &s.ci, &s.seeds, &s.base, s.threads, s.elapsed);
    let mut d = Doc::default();
    d.h(1, &format!("Seed sweep: {n} seeds"));
    d.p(&format!(
        "`reach train --seeds {n} --seed {} --cycles {}`: seeds {}..{}, {threads} in parallel, {elapsed:.0} s wall time. Each seed is a complete run (its own FMU instances) in `seed-<s>/` with its own report. Intervals are 95% confidence intervals of the mean over seeds (Student's t, n - 1 degrees of freedom).",
        base.seed,
        base.cycles,
        seeds[0],
        seeds[seeds.len() - 1]
    ));
    let fmt = |c: &MeanCi, unit: &str| -> String {
        if c.n == 0 {
            "-".into()
        } else if c.half_width.is_finite() {
            format!("{:.2}{unit} [{:.2}, {:.2}]", c.mean, c.lo, c.hi)
        } else {
            format!("{:.2}{unit} (one seed)", c.mean)
        }
    };
    let mut rows = Vec::new();
    for ((name, t, h), (_, paper)) in ci.iter().zip(PAPER_TIMES) {
        rows.push(vec![
            condition_label(name).to_owned(),
            format!("{paper:.2} s"),
            fmt(t, " s"),
            format!("{:.2}", t.sd),
            fmt(h, ""),
            format!("{}", t.n),
        ]);
    }
    d.table(&["condition", "paper", "mean time [95% CI]", "sd (s)", "cup hits [95% CI]", "seeds"], rows);
    d.table(
        &["Fig. 8 inversion lead", "paper", "mean [95% CI]"],
        vec![
            vec!["shoulder".into(), "about 0.10 s".into(), fmt(lead_s, " s")],
            vec!["elbow".into(), "about 0.06 s".into(), fmt(lead_e, " s")],
        ],
    );
    d.img("sweep_fig3a.png", "Mean time to reach: paper vs this project, 95% CI over seeds (sweep_ci.csv)");
    d.h(2, "Per seed");
    let mut rows = Vec::new();
    for r in per_seed.iter() {
        let t = |c: &str| r.conditions.get(c).map(|x| format!("{:.2} s", x.mean_time_s)).unwrap_or_else(|| "-".into());
        let hits =
            r.conditions.get("trained").map(|c| format!("{} / {}", c.cup_hits, c.valid_postures)).unwrap_or_default();
        let tips = match r.conditions.get("trained").and_then(|c| c.touches.as_ref()) {
            Some(t) => format!("{} / {}", t.fingertip, t.reported),
            None => "not reported".into(),
        };
        rows.push(vec![
            format!("[{}](seed-{}/report.md)", r.seed, r.seed),
            t("before"),
            t("after_3_contacts"),
            t("trained"),
            hits,
            r.inversion_lead_shoulder_s.map(|l| format!("{l:.2} s")).unwrap_or_default(),
            r.inversion_lead_elbow_s.map(|l| format!("{l:.2} s")).unwrap_or_default(),
            tips,
        ]);
    }
    d.table(
        &[
            "seed",
            "before",
            "after 3 contacts",
            "trained",
            "trained cup hits",
            "lead shoulder",
            "lead elbow",
            "trained fingertip touches (Fig. 6)",
        ],
        rows,
    );
    let md = out.join("report.md");
    let html = out.join("report.html");
    write_atomic(&md, d.markdown().as_bytes())?;
    write_atomic(&html, d.html("reach: seed sweep").as_bytes())?;
    Ok((md, html))
}
