//! `reach dynamics DIR`: what the learner knows and does over a training run, from the
//! learner states it saved (`reach train --snapshot-every N`: `snapshots/learner_<cycle>.bin`,
//! with `learner_before.bin` at the start and `learner_state.bin` at the end). For each state,
//! through FMI: the critic's value over the arm map's 441 unit postures (mean, max), the
//! actor's EP_d over them (mean and spread: near 0 when every posture aims at one EP), and
//! the 64-start evaluation at A = 0.9 with learning off (mean time, cup hits, timeouts, and
//! the learned detours: need-curve starts of the world check reached without a cup hit).
//! Writes `dynamics.csv` and `dynamics.png` / `.svg` into DIR (docs/calibration.md v3.4: why
//! long training collapses and seeds fail).

use std::path::{Path, PathBuf};

use anyhow::{bail, Result};

use super::knowledge::{converged_gaze, field, unit_postures};
use crate::figures::{self, Figure, Line, Marker, Panel, Points, BLUE, ORANGE, RED};
use crate::protocol::trainer::SNAPSHOTS;
use crate::protocol::{Rig, RunConfig};
use crate::runfolder::{write_atomic, LearnerMoment, RunFile};

/// The ability of the evaluation at each state (the schedule's end, as the trained one).
pub const EVAL_ABILITY: f64 = 0.9;

/// One state's row of dynamics.csv.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// Training cycles done at the state.
    pub cycle: u64,
    pub learner_steps: u64,
    pub eval_time_s: f64,
    pub eval_cup_hits: u32,
    pub eval_timeouts: u32,
    /// Need-curve starts reached without a cup hit (`None`: no world check, the plant has no
    /// cup parameters).
    pub eval_detours: Option<u32>,
    pub value_mean: f64,
    pub value_max: f64,
    pub ep_mean_deg: [f64; 2],
    pub ep_sd_deg: [f64; 2],
}

/// The states of a run in order: (cycle, file).
pub fn states(dir: &Path, cycles: u64) -> Result<Vec<(u64, PathBuf)>> {
    let mut out = Vec::new();
    if dir.join("learner_before.bin").is_file() {
        out.push((0, dir.join("learner_before.bin")));
    }
    let snaps = dir.join(SNAPSHOTS);
    if snaps.is_dir() {
        let mut s: Vec<(u64, PathBuf)> = std::fs::read_dir(&snaps)?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter_map(|p| {
                let c = p.file_stem()?.to_str()?.strip_prefix("learner_")?.parse().ok()?;
                (p.extension()? == "bin").then_some((c, p))
            })
            .collect();
        s.sort();
        out.extend(s);
    }
    if dir.join("learner_state.bin").is_file() {
        // a snapshot at the last cycle is the trained learner
        out.retain(|(c, _)| *c != cycles);
        out.push((cycles, dir.join("learner_state.bin")));
    }
    if out.len() < 2 {
        bail!(
            "{} has fewer than two saved learners: train it with `reach train --snapshot-every N` (learner_before.bin and learner_state.bin alone give only the ends)",
            dir.display()
        );
    }
    Ok(out)
}

fn mean_sd(v: &[f64]) -> (f64, f64) {
    let n = v.len().max(1) as f64;
    let m = v.iter().sum::<f64>() / n;
    (m, (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / n).sqrt())
}

/// Every state of the run in `dir`, measured.
pub fn measure(dir: &Path) -> Result<Vec<Row>> {
    let run = RunFile::read(dir)?;
    let cfg: RunConfig = run.config.clone();
    let states = states(dir, cfg.cycles)?;
    let mut rig = Rig::new(&cfg)?;
    // the plant's parameters are read once it is initialized: a first start does that
    rig.start_plant(std::f64::consts::FRAC_PI_2, std::f64::consts::FRAC_PI_2)?;
    let world = match crate::protocol::probes::geometry(&mut rig)? {
        Some(_) => Some(crate::world::check(&mut rig, crate::world::RESOLUTION_DEG)?),
        None => None,
    };
    let (gaze, _) = converged_gaze(&mut rig)?;
    let postures = unit_postures(rig.ranges.shoulder, rig.ranges.elbow);
    let mut rows = Vec::with_capacity(states.len());
    for (cycle, bin) in states {
        let (ep, value) = field(&mut rig, &bin, EVAL_ABILITY, gaze, &postures)?;
        let steps = LearnerMoment::read(&bin)?.learner_steps;
        crate::protocol::probes::load_moment(&mut rig, &bin)?;
        let c = rig.evaluate(EVAL_ABILITY, cfg.timeout_cycles, None)?;
        let detours = world.as_ref().map(|w| {
            let mut m = crate::claims::Measures::none();
            crate::claims::measures::world_measures(&mut m, w, Some(&c));
            m.learned_detours as u32
        });
        let (vm, _) = mean_sd(&value);
        let (ms, ss) = mean_sd(&ep.iter().map(|e| e[0].to_degrees()).collect::<Vec<_>>());
        let (me, se) = mean_sd(&ep.iter().map(|e| e[1].to_degrees()).collect::<Vec<_>>());
        rows.push(Row {
            cycle,
            learner_steps: steps,
            eval_time_s: c.mean_time_s,
            eval_cup_hits: c.cup_hits,
            eval_timeouts: c.timeouts(),
            eval_detours: detours,
            value_mean: vm,
            value_max: value.iter().copied().fold(f64::MIN, f64::max),
            ep_mean_deg: [ms, me],
            ep_sd_deg: [ss, se],
        });
    }
    rig.terminate()?;
    Ok(rows)
}

/// The CSV header of dynamics.csv.
pub const HEADER: &str = "cycle,learner_steps,eval_time_s,eval_cup_hits,eval_timeouts,eval_detours,value_mean,value_max,ep_mean_shoulder_deg,ep_mean_elbow_deg,ep_sd_shoulder_deg,ep_sd_elbow_deg";

/// dynamics.csv's text.
pub fn csv(rows: &[Row]) -> String {
    let mut s = format!("{HEADER}\n");
    for r in rows {
        s.push_str(&format!(
            "{},{},{},{},{},{},{},{},{},{},{},{}\n",
            r.cycle,
            r.learner_steps,
            r.eval_time_s,
            r.eval_cup_hits,
            r.eval_timeouts,
            r.eval_detours.map(|d| d.to_string()).unwrap_or_default(),
            r.value_mean,
            r.value_max,
            r.ep_mean_deg[0],
            r.ep_mean_deg[1],
            r.ep_sd_deg[0],
            r.ep_sd_deg[1]
        ));
    }
    s
}

/// dynamics.csv and the figure into `dir`.
pub fn write(dir: &Path, rows: &[Row]) -> Result<()> {
    write_atomic(&dir.join("dynamics.csv"), csv(rows).as_bytes())?;
    let x = |f: &dyn Fn(&Row) -> f64| rows.iter().map(|r| (r.cycle as f64, f(r))).collect::<Vec<_>>();
    let series = |title: &str, y: &str, lines: Vec<Line>, pts: Vec<(f64, f64)>| Panel::Series {
        title: title.into(),
        x_label: "training cycle".into(),
        y_label: y.into(),
        lines,
        points: vec![Points::new(pts, BLUE, 3, Marker::Circle)],
        note: None,
    };
    let fig = Figure {
        title: format!("What the learner knows and does over training, at A = {EVAL_ABILITY} ({})", dir.display()),
        panels: vec![
            series(
                "64-start evaluation: mean time to reach (s)",
                "s",
                vec![Line::new(x(&|r| r.eval_time_s), BLUE).width(2).label("mean time")],
                x(&|r| r.eval_time_s),
            ),
            series(
                "64-start evaluation: cup hits, timeouts, learned detours",
                "trials",
                vec![
                    Line::new(x(&|r| r.eval_cup_hits as f64), BLUE).width(2).label("cup hits"),
                    Line::new(x(&|r| r.eval_timeouts as f64), RED).width(2).label("timeouts"),
                    Line::new(x(&|r| r.eval_detours.map_or(f64::NAN, f64::from)), ORANGE)
                        .width(2)
                        .label("learned detours"),
                ],
                Vec::new(),
            ),
            series(
                "critic: value over the arm map",
                "value",
                vec![
                    Line::new(x(&|r| r.value_mean), BLUE).width(2).label("mean"),
                    Line::new(x(&|r| r.value_max), ORANGE).width(2).label("max"),
                ],
                Vec::new(),
            ),
            series(
                "actor: spread of EP_d over the arm map (deg)",
                "deg",
                vec![
                    Line::new(x(&|r| r.ep_sd_deg[0]), BLUE).width(2).label("shoulder"),
                    Line::new(x(&|r| r.ep_sd_deg[1]), ORANGE).width(2).label("elbow"),
                ],
                Vec::new(),
            ),
        ],
        cols: 2,
        panel_size: (560, 380),
    };
    figures::save(&fig, dir, "dynamics")
}
