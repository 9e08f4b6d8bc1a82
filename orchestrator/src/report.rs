//! The paper's figures and the report of a training run.
//!
//! [`write_report`] reads the run's files (run.json, summary.json, eval.json,
//! eval_<condition>.csv, trials.csv, the saved learner states), runs the few extra
//! co-simulations the figures need through FMI (the 3 x 3 grid at each moment, the
//! Fig. 7 exploration test with `clamp_desired`, the Fig. 8 trial from 90/90 deg),
//! writes one CSV per figure, draws each figure as PNG and SVG, and writes
//! report.md and report.html. Drawing geometry comes from the plant FMU: its
//! parameters (cup, handle, link lengths) and its fingertip output at a known posture.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{anyhow, Context, Result};
use serde::{Deserialize, Serialize};

use crate::analysis::{self, Kinematics, Lead, MeanCi};
use crate::figures::{
    self, cycle_color, BarSeries, Figure, Geometry, Line, Marker, Panel, Points, Scene, BLUE,
    DARK, GREEN, GREY, ORANGE, PURPLE, RED,
};
use crate::results::{self, Condition, TrajRow};
use crate::ssp::Value;
use crate::train::{RunConfig, Rig, DT};

/// The paper's numbers (Caligiore et al. 2010, Sect. III).
pub const PAPER_TIMES: [(&str, f64); 3] = [
    ("before", 1.79),
    ("after_3_contacts", 1.40),
    ("trained", 0.47),
];
pub const PAPER_CUP_HITS: u32 = 13;
pub const PAPER_TRIALS: u32 = 64;
/// Fig. 8: the actual angle follows the EP's inversion about 0.1 s (shoulder) and
/// 0.06 s (elbow) later.
pub const PAPER_LEAD_SHOULDER_S: f64 = 0.10;
pub const PAPER_LEAD_ELBOW_S: f64 = 0.06;
/// Fig. 7: ability levels and cycles.
pub const FIG7_ABILITIES: [f64; 4] = [0.1, 0.3, 0.6, 0.9];
pub const FIG7_CYCLES: u32 = 3000;
/// The paper's eye: 25 cm above the shoulder, leaning forward 10 cm (Sect. II-A1).
pub const PAPER_EYE_XY: (f64, f64) = (0.0, 0.10);
/// Largest shift searched for the Fig. 8 lead, samples (0.3 s).
pub const LEAD_MAX_SHIFT: usize = 30;
/// Direction changes smaller than this are ignored by the inversion lead, deg.
pub const INVERSION_MIN_SWING_DEG: f64 = 2.0;

pub fn condition_label(c: &str) -> &'static str {
    match c {
        "before" => "before learning",
        "after_3_contacts" => "after 3 contacts",
        "trained" => "after training",
        _ => "other",
    }
}

/// Key numbers of one run's report (report.json), also what a seed sweep aggregates.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ReportNumbers {
    pub seed: u64,
    pub cycles: u64,
    /// condition -> (mean time s, cup hits, valid postures, timeouts)
    pub conditions: BTreeMap<String, CondNumbers>,
    pub lead_shoulder: Option<Lead>,
    pub lead_elbow: Option<Lead>,
    /// Fig. 8 as the paper measures it: the delay of the joint's direction inversion
    /// after the EP's (s), see `analysis::inversion_lead`.
    pub inversion_lead_shoulder_s: Option<f64>,
    pub inversion_lead_elbow_s: Option<f64>,
    /// (ability, RMS spread of the fingertip around its mean, m)
    pub fig7_spread_m: Vec<(f64, f64)>,
    pub kinematics: Kinematics,
    pub geometry: Geometry,
    /// Evaluation postures (of 64) touching the cup at the start.
    pub invalid_postures: u32,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct CondNumbers {
    pub mean_time_s: f64,
    pub cup_hits: u32,
    pub valid_postures: u32,
    pub timeouts: u32,
    pub ability: f64,
    pub at_cycle: u64,
}

/// One sample of an evaluation trajectory CSV.
#[derive(Debug, Clone, Copy)]
struct Sample {
    trial: usize,
    start: (f64, f64),
    time: f64,
    x: f64,
    y: f64,
    epd: (f64, f64),
}

fn read_traj_csv(path: &Path) -> Result<Vec<Sample>> {
    let mut rdr = csv::Reader::from_path(path)
        .with_context(|| format!("cannot read {}", path.display()))?;
    let h = rdr.headers()?.clone();
    let col = |n: &str| {
        h.iter()
            .position(|c| c == n)
            .ok_or_else(|| anyhow!("{}: no column {n}", path.display()))
    };
    let c = [
        col("trial")?,
        col("start_shoulder_deg")?,
        col("start_elbow_deg")?,
        col("time")?,
        col("shoulder")?,
        col("elbow")?,
        col("fingertip_x")?,
        col("fingertip_y")?,
        col("ep_desired_shoulder")?,
        col("ep_desired_elbow")?,
    ];
    let mut out = Vec::new();
    for rec in rdr.records() {
        let rec = rec?;
        let f = |k: usize| -> f64 { rec.get(c[k]).and_then(|s| s.parse().ok()).unwrap_or(f64::NAN) };
        out.push(Sample {
            trial: f(0) as usize,
            start: (f(1), f(2)),
            time: f(3),
            x: f(6),
            y: f(7),
            epd: (f(8), f(9)),
        });
    }
    Ok(out)
}

fn group_by_trial(s: &[Sample]) -> BTreeMap<usize, Vec<Sample>> {
    let mut m: BTreeMap<usize, Vec<Sample>> = BTreeMap::new();
    for r in s {
        m.entry(r.trial).or_default().push(*r);
    }
    m
}

fn read_json(path: &Path) -> Result<serde_json::Value> {
    let t = std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    serde_json::from_str(&t).with_context(|| format!("{}: not JSON", path.display()))
}

fn write_text(path: &Path, text: &str) -> Result<()> {
    results::write_atomic(path, text.as_bytes())
}

fn f(x: f64) -> String {
    if x.is_finite() {
        format!("{x}")
    } else {
        String::new()
    }
}

/// A trial of the 3 x 3 grid run by the report.
#[derive(Debug, Clone)]
struct GridTrial {
    start_deg: (f64, f64),
    valid: bool,
    reached: bool,
    cup_hit: bool,
    rows: Vec<TrajRow>,
}

fn grid3(rig: &Rig) -> Vec<(f64, f64)> {
    let (s0, s1) = rig.ranges.shoulder;
    let (e0, e1) = rig.ranges.elbow;
    let mut g = Vec::new();
    for i in 0..3 {
        for j in 0..3 {
            g.push((
                s0 + (i as f64 + 0.5) * (s1 - s0) / 3.0,
                e0 + (j as f64 + 0.5) * (e1 - e0) / 3.0,
            ));
        }
    }
    g
}

fn run_grid3(rig: &mut Rig, ability: f64, timeout: u32) -> Result<Vec<GridTrial>> {
    let mut out = Vec::new();
    for (s, e) in grid3(rig) {
        let deg = (s.to_degrees(), e.to_degrees());
        if !rig.start_plant(s, e)? {
            out.push(GridTrial {
                start_deg: deg,
                valid: false,
                reached: false,
                cup_hit: false,
                rows: Vec::new(),
            });
            continue;
        }
        let rows = rig.run_open(ability, timeout, true)?;
        let reached = rows.iter().any(|r| r.reward > 0.5);
        let cup_hit = rows
            .iter()
            .skip(1)
            .take_while(|r| r.reward < 0.5)
            .any(|r| r.cup_contact);
        out.push(GridTrial {
            start_deg: deg,
            valid: true,
            reached,
            cup_hit,
            rows,
        });
    }
    Ok(out)
}

/// Load a saved learner state (learner_*.bin with its .json beside it) into the rig.
fn load_state(rig: &mut Rig, bin: &Path) -> Result<()> {
    let bytes = std::fs::read(bin).with_context(|| format!("cannot read {}", bin.display()))?;
    let side = read_json(&bin.with_extension("json"))?;
    let steps = side["learner_steps"]
        .as_u64()
        .ok_or_else(|| anyhow!("{}: no learner_steps", bin.with_extension("json").display()))?;
    rig.learner_steps = steps;
    rig.set_learner_state(&bytes)
        .with_context(|| format!("{} is not a state of {}", bin.display(), rig.learner().file))
}

fn plant_real(rig: &mut Rig, name: &str) -> Result<f64> {
    let p = rig.sys.index("plant").unwrap();
    match rig.sys.comps[p].get_value(name, 0.0)? {
        Value::Real(x) => Ok(x),
        v => Err(anyhow!("plant.{name} is not Real ({v})")),
    }
}

/// Geometry and kinematics through FMI: parameters, and the fingertip output with
/// the arm straight (0, 0).
fn measure_geometry(rig: &mut Rig) -> Result<(Geometry, Kinematics, f64)> {
    rig.start_plant(0.0, 0.0)?;
    let g = Geometry {
        cup_x: plant_real(rig, "cup_x")?,
        cup_y: plant_real(rig, "cup_y")?,
        cup_radius: plant_real(rig, "cup_radius")?,
        handle_radius: plant_real(rig, "handle_radius")?,
    };
    let l1 = plant_real(rig, "upper_arm_length")?;
    let l2 = plant_real(rig, "forearm_length")?;
    let s0 = rig.sample(0);
    let k = Kinematics::from_straight_tip(l1, l2, (s0.tip[0], s0.tip[1]));
    // check the model at another posture
    let (s, e) = (1.0f64, 1.2f64);
    rig.start_plant(s, e)?;
    let s1 = rig.sample(0);
    let (x, y) = k.tip(s, e);
    let resid = ((x - s1.tip[0]).powi(2) + (y - s1.tip[1]).powi(2)).sqrt();
    Ok((g, k, resid))
}

struct Ctx {
    dir: PathBuf,
    scene: Scene,
}

impl Ctx {
    fn scene_panel(&self, title: &str, lines: Vec<Line>, points: Vec<Points>) -> Panel {
        Panel::Scene {
            title: title.to_owned(),
            scene: self.scene.clone(),
            cells: Vec::new(),
            lines,
            points,
            note: None,
        }
    }
    fn save(&self, fig: Figure, stem: &str) -> Result<()> {
        figures::save(&fig, &self.dir, stem).with_context(|| format!("drawing {stem}"))
    }
}

/// Everything [`write_report`] produced.
pub struct ReportOut {
    pub markdown: PathBuf,
    pub html: PathBuf,
    pub numbers: ReportNumbers,
}

fn traj_xy(rows: &[TrajRow]) -> Vec<(f64, f64)> {
    rows.iter().map(|r| (r.tip[0], r.tip[1])).collect()
}

/// The settings of the run in `dir` (from its run.json).
pub fn run_config(dir: &Path) -> Result<RunConfig> {
    let run = read_json(&dir.join("run.json"))?;
    serde_json::from_value(run["config"].clone())
        .with_context(|| format!("{}: no readable config", dir.join("run.json").display()))
}

/// Regenerate every figure, its CSV and the report of the run in `dir`.
pub fn write_report(cfg: &RunConfig, dir: &Path) -> Result<ReportOut> {
    let run = read_json(&dir.join("run.json"))?;
    let summary = read_json(&dir.join("summary.json"))?;
    let eval = read_json(&dir.join("eval.json"))?;
    let conds: BTreeMap<String, Condition> = eval["conditions"]
        .as_object()
        .ok_or_else(|| anyhow!("{}: no conditions", dir.join("eval.json").display()))?
        .iter()
        .filter(|(_, v)| !v.is_null())
        .map(|(k, v)| Ok((k.clone(), serde_json::from_value(v.clone())?)))
        .collect::<Result<_>>()?;
    let moments: BTreeMap<String, (f64, u64)> = summary["evaluations"]
        .as_array()
        .map(|a| {
            a.iter()
                .filter_map(|e| {
                    Some((
                        e["condition"].as_str()?.to_owned(),
                        (e["ability"].as_f64()?, e["at_cycle"].as_u64()?),
                    ))
                })
                .collect()
        })
        .unwrap_or_default();

    // ---- geometry through FMI
    let mut rig = Rig::new(cfg)?;
    let (geom, kin, fk_resid) = measure_geometry(&mut rig)?;
    let (sr, er) = (rig.ranges.shoulder, rig.ranges.elbow);
    let edge = kin.workspace_edge(sr, er, 90);
    let view = {
        let xs = edge.iter().map(|p| p.0);
        let ys = edge.iter().map(|p| p.1);
        let (x0, x1) = xs.fold((f64::MAX, f64::MIN), |a, x| (a.0.min(x), a.1.max(x)));
        let (y0, y1) = ys.fold((f64::MAX, f64::MIN), |a, y| (a.0.min(y), a.1.max(y)));
        (x0 - 0.03, x1 + 0.03, y0 - 0.03, y1 + 0.03)
    };
    let ctx = Ctx {
        dir: dir.to_owned(),
        scene: Scene {
            geometry: geom,
            edge: edge.clone(),
            view,
        },
    };
    let timeout = cfg.timeout_cycles;

    // ---- extra co-simulations: the 3 x 3 grid at each saved moment, Fig. 8
    let mut grid: BTreeMap<String, Vec<GridTrial>> = BTreeMap::new();
    for (name, file) in [
        ("before", "learner_before.bin"),
        ("after_3_contacts", "learner_after_3_contacts.bin"),
        ("trained", "learner_state.bin"),
    ] {
        let p = dir.join(file);
        if !p.is_file() {
            continue;
        }
        let Some(&(ability, _)) = moments.get(name) else {
            continue;
        };
        load_state(&mut rig, &p)?;
        grid.insert(name.to_owned(), run_grid3(&mut rig, ability, timeout)?);
    }
    let fig8_start = (90f64.to_radians(), 90f64.to_radians());
    let mut fig8: Option<Vec<TrajRow>> = None;
    if dir.join("learner_state.bin").is_file() {
        load_state(&mut rig, &dir.join("learner_state.bin"))?;
        let a = moments.get("trained").map(|m| m.0).unwrap_or(cfg.ability_end);
        if rig.start_plant(fig8_start.0, fig8_start.1)? {
            fig8 = Some(rig.run_open(a, timeout, true)?);
        }
    }
    rig.terminate()?;

    // ---- Fig. 7: EP_d clamped at 90/90 deg, learning off, 3000 cycles per ability
    let clamp = [
        ("clamp_desired", Value::Boolean(true)),
        ("clamp_shoulder", Value::Real(fig8_start.0)),
        ("clamp_elbow", Value::Real(fig8_start.1)),
    ];
    let mut rig7 = Rig::new_with(cfg, &clamp)?;
    let mut fig7: Vec<(f64, Vec<TrajRow>)> = Vec::new();
    for a in FIG7_ABILITIES {
        if !rig7.start_plant(fig8_start.0, fig8_start.1)? {
            return Err(anyhow!(
                "the Fig. 7 start posture 90/90 deg touches the cup: check the plant geometry"
            ));
        }
        let rows = rig7.run_open(a, FIG7_CYCLES, false)?;
        fig7.push((a, rows));
    }
    rig7.terminate()?;

    // ---- numbers
    let mut numbers = ReportNumbers {
        seed: cfg.seed,
        cycles: cfg.cycles,
        conditions: BTreeMap::new(),
        lead_shoulder: None,
        lead_elbow: None,
        inversion_lead_shoulder_s: None,
        inversion_lead_elbow_s: None,
        fig7_spread_m: Vec::new(),
        kinematics: kin,
        geometry: geom,
        invalid_postures: 0,
    };
    for (name, c) in &conds {
        let (ability, at) = moments.get(name).copied().unwrap_or((f64::NAN, 0));
        numbers.conditions.insert(
            name.clone(),
            CondNumbers {
                mean_time_s: c.mean_time_s,
                cup_hits: c.cup_hits,
                valid_postures: c.valid_postures,
                timeouts: c
                    .trials
                    .iter()
                    .filter(|t| t.valid && !t.reached)
                    .count() as u32,
                ability,
                at_cycle: at,
            },
        );
        numbers.invalid_postures = c.trials.iter().filter(|t| !t.valid).count() as u32;
    }

    // ---- Fig. 3a
    let mut csv = String::from("condition,paper_mean_time_s,mean_time_s,cup_hits,valid_postures,timeouts,ability,at_cycle\n");
    for (name, paper) in PAPER_TIMES {
        if let Some(c) = numbers.conditions.get(name) {
            let _ = writeln!(
                csv,
                "{name},{paper},{},{},{},{},{},{}",
                f(c.mean_time_s),
                c.cup_hits,
                c.valid_postures,
                c.timeouts,
                f(c.ability),
                c.at_cycle
            );
        }
    }
    write_text(&dir.join("fig3a.csv"), &csv)?;
    let groups: Vec<String> = PAPER_TIMES
        .iter()
        .map(|(n, _)| condition_label(n).to_owned())
        .collect();
    let ours: Vec<f64> = PAPER_TIMES
        .iter()
        .map(|(n, _)| numbers.conditions.get(*n).map(|c| c.mean_time_s).unwrap_or(f64::NAN))
        .collect();
    let fig3a = Panel::Bars {
        title: "(a) mean time to reach, 64 grid postures".into(),
        y_label: "time (s)".into(),
        groups: groups.clone(),
        series: vec![
            BarSeries {
                name: "paper".into(),
                color: GREY,
                values: PAPER_TIMES.iter().map(|p| p.1).collect(),
                errors: vec![f64::NAN; 3],
            },
            BarSeries {
                name: format!("this run (seed {})", cfg.seed),
                color: BLUE,
                values: ours,
                errors: vec![f64::NAN; 3],
            },
        ],
    };

    // ---- Fig. 3b / 6 from the 3 x 3 grid
    let grid_csv = |trials: &[GridTrial]| -> String {
        let mut s = String::from(
            "trial,start_shoulder_deg,start_elbow_deg,valid,reached,cup_hit,time,fingertip_x,fingertip_y\n",
        );
        for (k, t) in trials.iter().enumerate() {
            for r in &t.rows {
                let _ = writeln!(
                    s,
                    "{k},{},{},{},{},{},{},{},{}",
                    t.start_deg.0,
                    t.start_deg.1,
                    t.valid as u8,
                    t.reached as u8,
                    t.cup_hit as u8,
                    f(r.time),
                    f(r.tip[0]),
                    f(r.tip[1])
                );
            }
        }
        s
    };
    let grid_lines = |trials: &[GridTrial]| -> (Vec<Line>, Vec<(f64, f64)>) {
        let mut lines = Vec::new();
        let mut ends = Vec::new();
        for (k, t) in trials.iter().filter(|t| t.valid).enumerate() {
            lines.push(Line::new(traj_xy(&t.rows), cycle_color(k)).width(2).dashed(t.cup_hit));
            if let Some(r) = t.rows.last() {
                ends.push((r.tip[0], r.tip[1]));
            }
        }
        (lines, ends)
    };
    let fig3b = if let Some(t) = grid.get("after_3_contacts") {
        write_text(&dir.join("fig3b.csv"), &grid_csv(t))?;
        let (lines, ends) = grid_lines(t);
        ctx.scene_panel(
            "(b) 3 x 3 grid after 3 contacts (dashed: hit the cup)",
            lines,
            vec![Points::new(ends, DARK, 4, Marker::Circle).label("final tip")],
        )
    } else {
        write_text(
            &dir.join("fig3b.csv"),
            "trial,start_shoulder_deg,start_elbow_deg,valid,reached,cup_hit,time,fingertip_x,fingertip_y\n",
        )?;
        Panel::Series {
            title: "(b) no third contact in this run".into(),
            x_label: String::new(),
            y_label: String::new(),
            lines: Vec::new(),
            points: Vec::new(),
            note: Some("the learner never reached the handle three times".into()),
        }
    };
    ctx.save(
        Figure {
            title: "Fig. 3: time to reach (paper vs this run) and trajectories after 3 contacts".into(),
            panels: vec![fig3a, fig3b],
            cols: 2,
            panel_size: (560, 520),
        },
        "fig3",
    )?;

    // ---- Fig. 4: the trained trajectories split by cup hit
    let trained_rows = if dir.join("eval_trained.csv").is_file() {
        read_traj_csv(&dir.join("eval_trained.csv"))?
    } else {
        Vec::new()
    };
    let by_trial = group_by_trial(&trained_rows);
    let trained = conds.get("trained");
    let hit_of = |k: usize| -> (bool, bool) {
        trained
            .and_then(|c| c.trials.get(k))
            .map(|t| (t.cup_hit, t.reached))
            .unwrap_or((false, false))
    };
    let mut csv = String::from("trial,start_shoulder_deg,start_elbow_deg,cup_hit,reached,time,fingertip_x,fingertip_y\n");
    let (mut clean, mut hits) = (Vec::new(), Vec::new());
    for (k, rows) in &by_trial {
        let (hit, reached) = hit_of(*k);
        for r in rows {
            let _ = writeln!(
                csv,
                "{k},{},{},{},{},{},{},{}",
                r.start.0, r.start.1, hit as u8, reached as u8, f(r.time), f(r.x), f(r.y)
            );
        }
        let pts: Vec<(f64, f64)> = rows.iter().map(|r| (r.x, r.y)).collect();
        if hit {
            hits.push(Line::new(pts, RED));
        } else {
            clean.push(Line::new(pts, BLUE));
        }
    }
    write_text(&dir.join("fig4.csv"), &csv)?;
    let (nc, nh) = (clean.len(), hits.len());
    let start_pts = |want_hit: bool| -> Vec<(f64, f64)> {
        by_trial
            .iter()
            .filter(|(k, _)| hit_of(**k).0 == want_hit)
            .filter_map(|(_, r)| r.first().map(|s| (s.x, s.y)))
            .collect()
    };
    ctx.save(
        Figure {
            title: format!(
                "Fig. 4: {} trained trajectories ({} reach the handle without touching the cup, {} hit it; paper 51 / 13)",
                nc + nh,
                nc,
                nh
            ),
            panels: vec![
                ctx.scene_panel(
                    &format!("(a) {nc} trials without touching the cup"),
                    clean,
                    vec![Points::new(start_pts(false), DARK, 2, Marker::Dot).label("start")],
                ),
                ctx.scene_panel(
                    &format!("(b) {nh} trials that hit the cup first"),
                    hits,
                    vec![Points::new(start_pts(true), DARK, 2, Marker::Dot).label("start")],
                ),
            ],
            cols: 2,
            panel_size: (560, 520),
        },
        "fig4",
    )?;

    // ---- Fig. 5: EPs (EP_d of the actor) as fingertip positions
    let mut csv = String::from("trial,time,ep_desired_shoulder_deg,ep_desired_elbow_deg,ep_tip_x,ep_tip_y,fingertip_x,fingertip_y\n");
    let mut ep_pts = Vec::new();
    for r in &trained_rows {
        if !(r.epd.0.is_finite() && r.epd.1.is_finite()) {
            continue;
        }
        let (x, y) = kin.tip(r.epd.0, r.epd.1);
        ep_pts.push((x, y));
        let _ = writeln!(
            csv,
            "{},{},{},{},{x},{y},{},{}",
            r.trial,
            f(r.time),
            r.epd.0.to_degrees(),
            r.epd.1.to_degrees(),
            f(r.x),
            f(r.y)
        );
    }
    write_text(&dir.join("fig5.csv"), &csv)?;
    // density over the view, 40 x 40 cells
    let (vx0, vx1, vy0, vy1) = view;
    let nb = 40usize;
    let mut counts = vec![0u32; nb * nb];
    for &(x, y) in &ep_pts {
        let i = ((x - vx0) / (vx1 - vx0) * nb as f64).floor();
        let j = ((y - vy0) / (vy1 - vy0) * nb as f64).floor();
        if i >= 0.0 && j >= 0.0 && (i as usize) < nb && (j as usize) < nb {
            counts[j as usize * nb + i as usize] += 1;
        }
    }
    let cmax = counts.iter().copied().max().unwrap_or(0).max(1) as f64;
    let mut csv = String::from("x0,y0,x1,y1,count\n");
    let mut cells = Vec::new();
    for j in 0..nb {
        for i in 0..nb {
            let c = counts[j * nb + i];
            let x0 = vx0 + (vx1 - vx0) * i as f64 / nb as f64;
            let x1 = vx0 + (vx1 - vx0) * (i + 1) as f64 / nb as f64;
            let y0 = vy0 + (vy1 - vy0) * j as f64 / nb as f64;
            let y1 = vy0 + (vy1 - vy0) * (j + 1) as f64 / nb as f64;
            let _ = writeln!(csv, "{x0},{y0},{x1},{y1},{c}");
            if c > 0 {
                cells.push((x0, y0, x1, y1, (c as f64 / cmax).sqrt()));
            }
        }
    }
    write_text(&dir.join("fig5b_density.csv"), &csv)?;
    // one trial: the reached trial starting furthest left (the longest way around the cup)
    let pick = by_trial
        .iter()
        .filter(|(k, _)| hit_of(**k).1)
        .min_by(|a, b| {
            let xa = a.1.first().map(|s| s.x).unwrap_or(f64::MAX);
            let xb = b.1.first().map(|s| s.x).unwrap_or(f64::MAX);
            xa.total_cmp(&xb)
        })
        .or_else(|| by_trial.iter().next());
    let mut csv = String::from("trial,time,fingertip_x,fingertip_y,ep_desired_shoulder_deg,ep_desired_elbow_deg,ep_tip_x,ep_tip_y\n");
    if let Some((k, rows)) = pick {
        let traj: Vec<(f64, f64)> = rows.iter().map(|r| (r.x, r.y)).collect();
        let eps: Vec<(f64, f64)> = rows
            .iter()
            .filter(|r| r.epd.0.is_finite())
            .map(|r| kin.tip(r.epd.0, r.epd.1))
            .collect();
        for r in rows {
            let (ex, ey) = if r.epd.0.is_finite() {
                kin.tip(r.epd.0, r.epd.1)
            } else {
                (f64::NAN, f64::NAN)
            };
            let _ = writeln!(
                csv,
                "{k},{},{},{},{},{},{},{}",
                f(r.time),
                f(r.x),
                f(r.y),
                f(r.epd.0.to_degrees()),
                f(r.epd.1.to_degrees()),
                f(ex),
                f(ey)
            );
        }
        let mut pts = vec![Points::new(eps.clone(), ORANGE, 2, Marker::Dot).label("EP (as tip position)")];
        if let (Some(a), Some(b)) = (eps.first(), eps.last()) {
            pts.push(Points::new(vec![*a], DARK, 7, Marker::Triangle).label("initial EP"));
            pts.push(Points::new(vec![*b], DARK, 6, Marker::Circle).label("final EP"));
        }
        let panel = ctx.scene_panel(
            &format!(
                "(c) trial from ({:.0}, {:.0}) deg: trajectory and its EPs",
                rows[0].start.0, rows[0].start.1
            ),
            vec![
                Line::new(eps, RGBColor(255, 190, 130)),
                Line::new(traj, BLUE).width(2).label("fingertip"),
            ],
            pts,
        );
        write_text(&dir.join("fig5c.csv"), &csv)?;
        let mut density = ctx.scene_panel("(b) density of the EPs", Vec::new(), Vec::new());
        if let Panel::Scene { cells: c, .. } = &mut density {
            *c = cells;
        }
        ctx.save(
            Figure {
                title: format!(
                    "Fig. 5: the actor's EPs (EP_d) in the {} trained trials, as ring-finger-tip positions",
                    by_trial.len()
                ),
                panels: vec![
                    ctx.scene_panel(
                        "(a) EPs issued (one dot per step)",
                        Vec::new(),
                        vec![Points::new(ep_pts.clone(), PURPLE, 1, Marker::Dot)],
                    ),
                    density,
                    panel,
                ],
                cols: 3,
                panel_size: (520, 500),
            },
            "fig5",
        )?;
    } else {
        write_text(&dir.join("fig5c.csv"), &csv)?;
    }

    // ---- Fig. 6: final positions before vs after, trained 3 x 3 trajectories
    let mut csv = String::from("condition,trial,start_shoulder_deg,start_elbow_deg,valid,reached,cup_hit,final_x,final_y\n");
    let mut finals: BTreeMap<&str, Vec<(f64, f64)>> = BTreeMap::new();
    for name in ["before", "trained"] {
        if let Some(t) = grid.get(name) {
            for (k, g) in t.iter().enumerate() {
                let last = g.rows.last().map(|r| (r.tip[0], r.tip[1])).unwrap_or((f64::NAN, f64::NAN));
                let _ = writeln!(
                    csv,
                    "{name},{k},{},{},{},{},{},{},{}",
                    g.start_deg.0,
                    g.start_deg.1,
                    g.valid as u8,
                    g.reached as u8,
                    g.cup_hit as u8,
                    f(last.0),
                    f(last.1)
                );
                if g.valid && g.reached && !g.cup_hit {
                    finals.entry(name).or_default().push(last);
                }
            }
        }
    }
    write_text(&dir.join("fig6.csv"), &csv)?;
    let g6 = grid.get("trained").cloned().unwrap_or_default();
    write_text(&dir.join("fig6b.csv"), &grid_csv(&g6))?;
    let (lines6, _) = grid_lines(&g6);
    let zoom = Scene {
        view: (
            geom.cup_x - 0.09,
            geom.cup_x + geom.cup_radius + 0.09,
            geom.cup_y - 0.08,
            geom.cup_y + 0.08,
        ),
        ..ctx.scene.clone()
    };
    let nb6 = finals.get("before").map(|v| v.len()).unwrap_or(0);
    let na6 = finals.get("trained").map(|v| v.len()).unwrap_or(0);
    ctx.save(
        Figure {
            title: "Fig. 6: where the ring-finger tip touches the handle (3 x 3 grid, trials that hit the cup discarded)".into(),
            panels: vec![
                Panel::Scene {
                    title: format!("(a) final tip: {nb6} before (dots), {na6} after training (circles)"),
                    scene: zoom,
                    cells: Vec::new(),
                    lines: Vec::new(),
                    points: vec![
                        Points::new(finals.get("before").cloned().unwrap_or_default(), RED, 4, Marker::Dot)
                            .label("before training"),
                        Points::new(finals.get("trained").cloned().unwrap_or_default(), BLUE, 6, Marker::Circle)
                            .label("after training"),
                    ],
                    note: None,
                },
                ctx.scene_panel("(b) trained trajectories (dashed: hit the cup)", lines6, Vec::new()),
            ],
            cols: 2,
            panel_size: (560, 520),
        },
        "fig6",
    )?;

    // ---- Fig. 7
    let mut csv = String::from("ability,cycle,fingertip_x,fingertip_y,shoulder_deg,elbow_deg\n");
    let mut spread_csv = String::from("ability,points,rms_spread_m,rms_spread_joint_deg\n");
    let mut panels7 = Vec::new();
    let ep_tip = kin.tip(fig8_start.0, fig8_start.1);
    for (a, rows) in &fig7 {
        // the 3000 positions after each of the 3000 cycles
        let pts: Vec<(f64, f64)> = rows.iter().skip(1).map(|r| (r.tip[0], r.tip[1])).collect();
        let joints: Vec<(f64, f64)> = rows
            .iter()
            .skip(1)
            .map(|r| (r.shoulder.to_degrees(), r.elbow.to_degrees()))
            .collect();
        for (k, r) in rows.iter().enumerate().skip(1) {
            let _ = writeln!(
                csv,
                "{a},{k},{},{},{},{}",
                r.tip[0],
                r.tip[1],
                r.shoulder.to_degrees(),
                r.elbow.to_degrees()
            );
        }
        let sp = analysis::rms_spread(&pts);
        let spj = analysis::rms_spread(&joints);
        numbers.fig7_spread_m.push((*a, sp));
        let _ = writeln!(spread_csv, "{a},{},{sp},{spj}", pts.len());
        panels7.push(Panel::Scene {
            title: format!("A = {a}: RMS spread {:.1} cm", sp * 100.0),
            scene: ctx.scene.clone(),
            cells: Vec::new(),
            lines: Vec::new(),
            points: vec![
                Points::new(pts, BLUE, 1, Marker::Dot),
                Points::new(vec![ep_tip], RED, 6, Marker::Cross).label("EP_d 90/90 deg"),
            ],
            note: None,
        });
    }
    write_text(&dir.join("fig7.csv"), &csv)?;
    write_text(&dir.join("fig7_spread.csv"), &spread_csv)?;
    ctx.save(
        Figure {
            title: format!(
                "Fig. 7: ring-finger-tip positions in {FIG7_CYCLES} cycles with EP_d clamped at 90/90 deg"
            ),
            panels: panels7,
            cols: 2,
            panel_size: (520, 480),
        },
        "fig7",
    )?;

    // ---- Fig. 8
    let mut csv = String::from("time,ep_desired_shoulder_deg,shoulder_deg,ep_desired_elbow_deg,elbow_deg,ep_shoulder_deg,ep_elbow_deg,reward\n");
    if let Some(rows) = &fig8 {
        // EP_d issued at sample k acts during step k -> k+1; the last sample has none.
        let n = rows.iter().take_while(|r| r.ep_desired[0].is_finite()).count();
        for r in rows {
            let _ = writeln!(
                csv,
                "{},{},{},{},{},{},{},{}",
                f(r.time),
                f(r.ep_desired[0].to_degrees()),
                r.shoulder.to_degrees(),
                f(r.ep_desired[1].to_degrees()),
                r.elbow.to_degrees(),
                f(r.ep[0].to_degrees()),
                f(r.ep[1].to_degrees()),
                r.reward
            );
        }
        let eps: Vec<f64> = rows[..n].iter().map(|r| r.ep_desired[0]).collect();
        let js: Vec<f64> = rows[..n].iter().map(|r| r.shoulder).collect();
        let epe: Vec<f64> = rows[..n].iter().map(|r| r.ep_desired[1]).collect();
        let je: Vec<f64> = rows[..n].iter().map(|r| r.elbow).collect();
        numbers.lead_shoulder = analysis::lead_time(&eps, &js, DT, LEAD_MAX_SHIFT);
        numbers.lead_elbow = analysis::lead_time(&epe, &je, DT, LEAD_MAX_SHIFT);
        let sw = INVERSION_MIN_SWING_DEG.to_radians();
        numbers.inversion_lead_shoulder_s = analysis::inversion_lead(&eps, &js, DT, sw, LEAD_MAX_SHIFT);
        numbers.inversion_lead_elbow_s = analysis::inversion_lead(&epe, &je, DT, sw, LEAD_MAX_SHIFT);
        let (inv_s, inv_e) = (numbers.inversion_lead_shoulder_s, numbers.inversion_lead_elbow_s);
        let series = |ep: &[f64], j: &[f64], name: &str, lead: &Option<Lead>, inv: Option<f64>, paper: f64| Panel::Series {
            title: format!("{name}: EP_d (solid) and joint angle (dashed)"),
            x_label: "time (s)".into(),
            y_label: "angle (deg)".into(),
            lines: vec![
                Line::new(
                    ep.iter().enumerate().map(|(k, v)| (k as f64 * DT, v.to_degrees())).collect(),
                    ORANGE,
                )
                .width(2)
                .label("EP_d"),
                Line::new(
                    j.iter().enumerate().map(|(k, v)| (k as f64 * DT, v.to_degrees())).collect(),
                    BLUE,
                )
                .width(2)
                .dashed(true)
                .label("joint"),
            ],
            points: Vec::new(),
            note: Some(match lead {
                Some(l) => format!(
                    "inversion lead {}; velocity cross-correlation lead {:.2} s (r = {:.2}); paper ~{paper:.2} s",
                    inv.map(|v| format!("{v:.2} s")).unwrap_or_else(|| "n/a".into()),
                    l.seconds,
                    l.correlation
                ),
                None => "lead: not measurable (constant signal)".into(),
            }),
        };
        let p1 = series(&eps, &js, "shoulder", &numbers.lead_shoulder, inv_s, PAPER_LEAD_SHOULDER_S);
        let p2 = series(&epe, &je, "elbow", &numbers.lead_elbow, inv_e, PAPER_LEAD_ELBOW_S);
        ctx.save(
            Figure {
                title: format!(
                    "Fig. 8: one trained trial from 90/90 deg ({:.2} s, {})",
                    (rows.len() - 1) as f64 * DT,
                    if rows.iter().any(|r| r.reward > 0.5) { "reached" } else { "timeout" }
                ),
                panels: vec![p1, p2],
                cols: 1,
                panel_size: (760, 300),
            },
            "fig8",
        )?;
    }
    write_text(&dir.join("fig8.csv"), &csv)?;
    write_text(
        &dir.join("fig8_lead.json"),
        &serde_json::to_string_pretty(&serde_json::json!({
            "method": "shift maximising the cross-correlation of EP_d and joint-angle velocities, |shift| <= 0.3 s",
            "shoulder": numbers.lead_shoulder,
            "elbow": numbers.lead_elbow,
            "inversion_method": format!("delay of the joint's direction inversion after EP_d's (largest EP_d inversion with a joint inversion of the same kind within 0.3 s after it; wiggles under {INVERSION_MIN_SWING_DEG} deg ignored)"),
            "inversion_lead_shoulder_s": numbers.inversion_lead_shoulder_s,
            "inversion_lead_elbow_s": numbers.inversion_lead_elbow_s,
            "paper_shoulder_s": PAPER_LEAD_SHOULDER_S,
            "paper_elbow_s": PAPER_LEAD_ELBOW_S,
        }))?,
    )?;

    // ---- learning curve
    let trials_csv = dir.join("trials.csv");
    let mut rdr = csv::Reader::from_path(&trials_csv)
        .with_context(|| format!("cannot read {}", trials_csv.display()))?;
    let mut times = Vec::new();
    let mut ends = Vec::new();
    let mut cum = 0u64;
    for rec in rdr.records() {
        let rec = rec?;
        let cycles: u64 = rec.get(3).and_then(|s| s.parse().ok()).unwrap_or(0);
        let reached = rec.get(4) == Some("1");
        cum += cycles;
        if !reached && cycles < timeout as u64 {
            continue; // the last trial, cut by the budget
        }
        times.push(if reached { cycles as f64 * DT } else { timeout as f64 * DT });
        ends.push(cum);
    }
    let window = (times.len() / 25).clamp(1, 200);
    let smooth = analysis::moving_average(&times, window);
    let mut csv = String::from("trial,cycle_end,time_to_reach_s,smoothed_s\n");
    for (k, (t, s)) in times.iter().zip(&smooth).enumerate() {
        let _ = writeln!(csv, "{},{},{t},{s}", k + 1, ends[k]);
    }
    write_text(&dir.join("learning_curve.csv"), &csv)?;
    ctx.save(
        Figure {
            title: format!("Learning curve: time to reach per training trial (timeout counts {:.0} s)", timeout as f64 * DT),
            panels: vec![Panel::Series {
                title: format!("{} trials, moving average over {window}", times.len()),
                x_label: "training cycle at the end of the trial".into(),
                y_label: "time to reach (s)".into(),
                lines: vec![Line::new(
                    ends.iter().zip(&smooth).map(|(c, s)| (*c as f64, *s)).collect(),
                    BLUE,
                )
                .width(2)
                .label("smoothed")],
                points: vec![Points::new(
                    ends.iter().zip(&times).map(|(c, t)| (*c as f64, *t)).collect(),
                    RGBColor(170, 170, 170),
                    1,
                    Marker::Dot,
                )
                .label("trial")],
                note: None,
            }],
            cols: 1,
            panel_size: (800, 420),
        },
        "learning_curve",
    )?;

    // ---- workspace top view
    let rest = fig8_start;
    let arm = vec![
        (0.0, 0.0),
        kin.elbow(rest.0),
        kin.wrist(rest.0, rest.1),
        kin.tip(rest.0, rest.1),
    ];
    let mut csv = String::from("kind,x,y\n");
    for p in &edge {
        let _ = writeln!(csv, "edge,{},{}", p.0, p.1);
    }
    for p in &arm {
        let _ = writeln!(csv, "arm,{},{}", p.0, p.1);
    }
    let _ = writeln!(csv, "eye,{},{}", PAPER_EYE_XY.0, PAPER_EYE_XY.1);
    let _ = writeln!(csv, "cup,{},{}", geom.cup_x, geom.cup_y);
    let h = geom.handle_centre();
    let _ = writeln!(csv, "handle,{},{}", h.0, h.1);
    write_text(&dir.join("workspace.csv"), &csv)?;
    write_text(
        &dir.join("geometry.json"),
        &serde_json::to_string_pretty(&serde_json::json!({
            "geometry": geom,
            "kinematics": kin,
            "fk_check_residual_m": fk_resid,
            "eye_xy_paper": PAPER_EYE_XY,
            "source": "plant FMU parameters via fmi2GetReal; tip offset from fingertip_x/y at posture (0, 0)",
        }))?,
    )?;
    ctx.save(
        Figure {
            title: "Workspace, top view: arm at 90/90 deg, cup, handle, eye, working-space edge".into(),
            panels: vec![ctx.scene_panel(
                "shoulder at the origin; bold line: working-space edge",
                vec![
                    Line::new(arm.clone(), DARK).width(4).label("arm (90/90 deg)"),
                    Line::new(vec![PAPER_EYE_XY, (geom.cup_x, geom.cup_y)], GREEN).dashed(true).label("gaze"),
                ],
                vec![
                    Points::new(vec![(0.0, 0.0)], DARK, 5, Marker::Dot).label("shoulder"),
                    Points::new(vec![PAPER_EYE_XY], GREEN, 6, Marker::Dot).label("eye (25 cm up)"),
                    Points::new(vec![*arm.last().unwrap()], RED, 4, Marker::Dot).label("ring-finger tip"),
                ],
            )],
            cols: 1,
            panel_size: (720, 640),
        },
        "workspace",
    )?;

    write_text(&dir.join("report.json"), &serde_json::to_string_pretty(&numbers)?)?;
    let (md, html) = render_report(cfg, &run, &summary, &numbers, fk_resid);
    let mdp = dir.join("report.md");
    let htp = dir.join("report.html");
    write_text(&mdp, &md)?;
    write_text(&htp, &html)?;
    Ok(ReportOut {
        markdown: mdp,
        html: htp,
        numbers,
    })
}

use plotters::style::RGBColor;

// ------------------------------------------------------------------ report text

/// A document rendered both as Markdown and as HTML.
#[derive(Default)]
pub struct Doc {
    blocks: Vec<Block>,
}

enum Block {
    H(usize, String),
    P(String),
    Table(Vec<String>, Vec<Vec<String>>),
    Img(String, String),
    List(Vec<String>),
}

impl Doc {
    pub fn h(&mut self, level: usize, t: &str) {
        self.blocks.push(Block::H(level, t.to_owned()));
    }
    pub fn p(&mut self, t: &str) {
        self.blocks.push(Block::P(t.to_owned()));
    }
    pub fn table(&mut self, head: &[&str], rows: Vec<Vec<String>>) {
        self.blocks.push(Block::Table(
            head.iter().map(|s| s.to_string()).collect(),
            rows,
        ));
    }
    pub fn img(&mut self, file: &str, alt: &str) {
        self.blocks.push(Block::Img(file.to_owned(), alt.to_owned()));
    }
    pub fn list(&mut self, items: Vec<String>) {
        self.blocks.push(Block::List(items));
    }
    pub fn markdown(&self) -> String {
        let mut s = String::new();
        for b in &self.blocks {
            match b {
                Block::H(l, t) => {
                    let _ = writeln!(s, "{} {t}\n", "#".repeat(*l));
                }
                Block::P(t) => {
                    let _ = writeln!(s, "{t}\n");
                }
                Block::Table(h, rows) => {
                    let _ = writeln!(s, "| {} |", h.join(" | "));
                    let _ = writeln!(s, "|{}", " --- |".repeat(h.len()));
                    for r in rows {
                        let _ = writeln!(s, "| {} |", r.join(" | "));
                    }
                    s.push('\n');
                }
                Block::Img(f, a) => {
                    let _ = writeln!(s, "![{a}]({f})\n");
                }
                Block::List(items) => {
                    for i in items {
                        let _ = writeln!(s, "- {i}");
                    }
                    s.push('\n');
                }
            }
        }
        s
    }
    pub fn html(&self, title: &str) -> String {
        let esc = |t: &str| {
            let e = t.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;");
            // [text](link)
            let mut e2 = String::new();
            let mut rest = e.as_str();
            while let Some(a) = rest.find('[') {
                let tail = &rest[a..];
                match (tail.find("]("), tail.find(')')) {
                    (Some(m), Some(z)) if m < z => {
                        e2.push_str(&rest[..a]);
                        let _ = write!(e2, "<a href=\"{}\">{}</a>", &tail[m + 2..z], &tail[1..m]);
                        rest = &tail[z + 1..];
                    }
                    _ => {
                        e2.push_str(&rest[..a + 1]);
                        rest = &rest[a + 1..];
                    }
                }
            }
            e2.push_str(rest);
            let e = e2;
            // `code` spans
            let mut out = String::new();
            for (i, part) in e.split('`').enumerate() {
                if i % 2 == 1 {
                    let _ = write!(out, "<code>{part}</code>");
                } else {
                    out.push_str(part);
                }
            }
            out
        };
        let mut s = String::new();
        let _ = write!(
            s,
            "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>{}</title>\n<style>body{{font-family:sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;line-height:1.4}}table{{border-collapse:collapse;margin:1em 0}}td,th{{border:1px solid #bbb;padding:3px 8px;text-align:left}}th{{background:#eee}}img{{max-width:100%;border:1px solid #ddd;margin:0.5em 0}}code{{background:#f4f4f4}}</style></head><body>\n",
            esc(title)
        );
        for b in &self.blocks {
            match b {
                Block::H(l, t) => {
                    let _ = writeln!(s, "<h{l}>{}</h{l}>", esc(t));
                }
                Block::P(t) => {
                    let _ = writeln!(s, "<p>{}</p>", esc(t));
                }
                Block::Table(h, rows) => {
                    s.push_str("<table><tr>");
                    for c in h {
                        let _ = write!(s, "<th>{}</th>", esc(c));
                    }
                    s.push_str("</tr>\n");
                    for r in rows {
                        s.push_str("<tr>");
                        for c in r {
                            let _ = write!(s, "<td>{}</td>", esc(c));
                        }
                        s.push_str("</tr>\n");
                    }
                    s.push_str("</table>\n");
                }
                Block::Img(f, a) => {
                    let _ = writeln!(
                        s,
                        "<figure><a href=\"{f}\"><img src=\"{f}\" alt=\"{}\"></a><figcaption>{}</figcaption></figure>",
                        esc(a),
                        esc(a)
                    );
                }
                Block::List(items) => {
                    s.push_str("<ul>\n");
                    for i in items {
                        let _ = writeln!(s, "<li>{}</li>", esc(i));
                    }
                    s.push_str("</ul>\n");
                }
            }
        }
        s.push_str("</body></html>\n");
        s
    }
}

fn yes(b: bool) -> &'static str {
    if b {
        "yes"
    } else {
        "**no**"
    }
}

fn fmt_lead(l: &Option<Lead>) -> String {
    match l {
        Some(l) => format!("{:+.2} s (r = {:.2})", l.seconds, l.correlation),
        None => "n/a".into(),
    }
}

fn render_report(
    cfg: &RunConfig,
    run: &serde_json::Value,
    summary: &serde_json::Value,
    n: &ReportNumbers,
    fk_resid: f64,
) -> (String, String) {
    let mut d = Doc::default();
    d.h(1, "Reaching with equilibrium points: this run vs the paper");
    d.p("Caligiore, Parisi and Baldassarre (2010), rebuilt as an FMI 2.0 co-simulation: the `ReachLearner` FMU drives the `ArmPlant` FMU through the `reach` master. Every number and figure below is regenerated from the files of this folder by `reach report <this folder>` (the figures' data are the CSV files beside them).");
    d.h(2, "What was run");
    let fmu = |k: &str| -> String {
        let file = run[k]["file"].as_str().unwrap_or("");
        let name = Path::new(file)
            .file_name()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        format!(
            "{} (`{}`, GUID `{}`)",
            name,
            run[k]["model_identifier"].as_str().unwrap_or(""),
            run[k]["guid"].as_str().unwrap_or("")
        )
    };
    let sys = run["system"]
        .as_str()
        .and_then(|s| Path::new(s).file_name().map(|f| f.to_string_lossy().into_owned()))
        .unwrap_or_default();
    d.list(vec![
        format!(
            "command: `reach train --cycles {} --seed {}`{}",
            cfg.cycles,
            cfg.seed,
            if cfg.system.is_some() || cfg.plant.is_some() || cfg.learner.is_some() {
                " (with a custom system or FMU)"
            } else {
                ""
            }
        ),
        format!("reach {}; system `{sys}`", env!("CARGO_PKG_VERSION")),
        format!("plant: {}", fmu("plant")),
        format!("learner: {}", fmu("learner")),
        format!(
            "protocol: {} training cycles of {DT} s, ability {} -> {} linearly, timeout {} cycles ({} s, counted as such); {} trials, {} contacts, {} invalid start postures redrawn; {:.1} s wall time",
            cfg.cycles,
            cfg.ability_start,
            cfg.ability_end,
            cfg.timeout_cycles,
            cfg.timeout_cycles as f64 * DT,
            summary["trials"],
            summary["contacts"],
            summary["invalid_draws"],
            summary["elapsed_s"].as_f64().unwrap_or(f64::NAN)
        ),
        format!(
            "geometry (plant parameters): cup at ({:.3}, {:.3}) m, radius {:.3} m, handle radius {:.3} m; links {:.3} / {:.3} m; ring-finger tip {:.3} m along and {:+.3} m across the forearm from the elbow (measured through FMI, check residual {:.1e} m)",
            n.geometry.cup_x,
            n.geometry.cup_y,
            n.geometry.cup_radius,
            n.geometry.handle_radius,
            n.kinematics.upper_arm_length,
            n.kinematics.forearm_length,
            n.kinematics.tip_offset.0,
            n.kinematics.tip_offset.1,
            fk_resid
        ),
        format!(
            "{} of the 64 evaluation postures touch the cup at the start and are skipped (the paper does not mention any)",
            n.invalid_postures
        ),
    ]);
    d.h(2, "Paper vs this run");
    let mut rows = Vec::new();
    for (name, paper) in PAPER_TIMES {
        let ours = n
            .conditions
            .get(name)
            .map(|c| {
                format!(
                    "{:.2} s ({} valid, {} timeouts, A = {:.3} at cycle {})",
                    c.mean_time_s, c.valid_postures, c.timeouts, c.ability, c.at_cycle
                )
            })
            .unwrap_or_else(|| "not reached (no third contact)".into());
        rows.push(vec![
            format!("mean time to reach, {}", condition_label(name)),
            format!("{paper:.2} s"),
            ours,
        ]);
    }
    if let Some(c) = n.conditions.get("trained") {
        rows.push(vec![
            "trained trials hitting the cup before the handle".into(),
            format!("{PAPER_CUP_HITS} of {PAPER_TRIALS}"),
            format!("{} of {}", c.cup_hits, c.valid_postures),
        ]);
    }
    let inv = |v: Option<f64>| v.map(|x| format!("{x:.2} s")).unwrap_or_else(|| "no inversion".into());
    rows.push(vec![
        "Fig. 8: shoulder inverts after EP_d (inversion lead)".into(),
        format!("about {PAPER_LEAD_SHOULDER_S:.2} s"),
        inv(n.inversion_lead_shoulder_s),
    ]);
    rows.push(vec![
        "Fig. 8: elbow inverts after EP_d (inversion lead)".into(),
        format!("about {PAPER_LEAD_ELBOW_S:.2} s"),
        inv(n.inversion_lead_elbow_s),
    ]);
    rows.push(vec![
        "Fig. 8 lead, velocity cross-correlation, shoulder / elbow".into(),
        "-".into(),
        format!("{} / {}", fmt_lead(&n.lead_shoulder), fmt_lead(&n.lead_elbow)),
    ]);
    rows.push(vec![
        "Fig. 7 exploration spread at A = 0.1 / 0.3 / 0.6 / 0.9".into(),
        "whole space -> focused -> little".into(),
        n.fig7_spread_m
            .iter()
            .map(|(_, s)| format!("{:.1}", s * 100.0))
            .collect::<Vec<_>>()
            .join(" / ")
            + " cm (RMS)",
    ]);
    d.table(&["measure", "paper", "this run"], rows);
    // the phenomena
    let t = |c: &str| n.conditions.get(c).map(|x| x.mean_time_s).unwrap_or(f64::NAN);
    let (tb, t3, tt) = (t("before"), t("after_3_contacts"), t("trained"));
    let hits_minority = n
        .conditions
        .get("trained")
        .map(|c| (c.cup_hits as f64) < 0.5 * c.valid_postures as f64)
        .unwrap_or(false);
    let spread_shrinks = n.fig7_spread_m.len() == 4 && n.fig7_spread_m[3].1 < 0.5 * n.fig7_spread_m[0].1;
    let leads = n.inversion_lead_shoulder_s.is_some_and(|l| l > 0.0)
        && n.inversion_lead_elbow_s.is_some_and(|l| l > 0.0)
        && n.lead_shoulder.is_some_and(|l| l.seconds > 0.0)
        && n.lead_elbow.is_some_and(|l| l.seconds > 0.0);
    d.h(3, "Do the paper's phenomena appear?");
    d.table(
        &["phenomenon", "appears"],
        vec![
            vec!["untrained slower than after 3 contacts".into(), yes(tb > t3).into()],
            vec!["after 3 contacts slower than trained".into(), yes(t3 > tt).into()],
            vec!["trained time in the paper's range 0.3-0.7 s".into(), yes((0.3..=0.7).contains(&tt)).into()],
            vec!["a minority of trained trials hit the cup".into(), yes(hits_minority).into()],
            vec!["EP_d leads both joint angles (Fig. 8: both measures positive)".into(), yes(leads).into()],
            vec!["exploration shrinks as A rises (Fig. 7, spread at 0.9 below half of 0.1)".into(), yes(spread_shrinks).into()],
        ],
    );
    d.p("Reasons for the differences are discussed in the project README (\"Results\"). In short: the untrained means count every timeout as 6 s and are dominated by the share of timeouts (column \"timeouts\"): with the cup straight ahead of the shoulder, the untrained exploration (A = 0.1) drifts around the central desired posture of the initial weights, where the hand is about 0.3 m left of the handle and the cup stands in between. The cup hits count any contact of the arm or hand with the cup body before the handle contact; the handle protrudes only 2 cm from the cup wall.");
    d.h(2, "Figures");
    d.p("Each figure is also an SVG with the same name; its data is the CSV named in the caption.");
    for (file, cap) in [
        ("fig3.png", "Fig. 3: (a) mean time to reach, paper and this run (fig3a.csv); (b) the 3 x 3 grid after the third contact (fig3b.csv)"),
        ("fig4.png", "Fig. 4: the trained trajectories of the 8 x 8 grid, split by whether they hit the cup first (fig4.csv)"),
        ("fig5.png", "Fig. 5: the actor's EPs as fingertip positions, their density and one trial's EPs (fig5.csv, fig5b_density.csv, fig5c.csv)"),
        ("fig6.png", "Fig. 6: final fingertip positions on the handle before and after training, and the trained 3 x 3 trajectories (fig6.csv, fig6b.csv)"),
        ("fig7.png", "Fig. 7: exploration with EP_d clamped at 90/90 deg for A = 0.1, 0.3, 0.6, 0.9 (fig7.csv, fig7_spread.csv)"),
        ("fig8.png", "Fig. 8: EP_d and joint angles over one trained trial from 90/90 deg, with the measured lead (fig8.csv, fig8_lead.json)"),
        ("learning_curve.png", "Learning curve: time to reach per training trial, smoothed (learning_curve.csv)"),
        ("workspace.png", "The workspace from above (workspace.csv, geometry.json)"),
    ] {
        d.img(file, cap);
    }
    d.h(2, "How the numbers are measured");
    d.list(vec![
        "Mean time to reach: 64 trials from the 8 x 8 grid of cell centres of the joint ranges, learning off, ability at its scheduled value; time = cycles x 0.01 s, a timeout counts 6 s; postures touching the cup at the start are skipped and the means are over the valid ones.".into(),
        "Cup hit: `cup_contact` on any step before the rewarded one.".into(),
        format!("Fig. 8 inversion lead (the paper's measure): the joint's first direction inversion of the same kind (maximum or minimum) after EP_d's largest inversion, within 0.3 s; changes under {INVERSION_MIN_SWING_DEG} deg are ignored (`analysis::inversion_lead`, unit-tested)."),
        format!("Fig. 8 cross-correlation lead: the time shift (|shift| <= {:.2} s) that maximises the correlation between the velocity of EP_d and the velocity of the joint angle over the trial (`analysis::lead_time`, unit-tested on delayed signals). Positive: EP_d changes first.", LEAD_MAX_SHIFT as f64 * DT),
        "Fig. 7 spread: RMS distance of the 3000 fingertip positions from their mean; the learner's `clamp_desired` holds EP_d at 90/90 deg, learning is off, and the noise of eq. 3 acts at each ability.".into(),
        "Fig. 5 uses EP_d (the actor's desired EP), drawn where the fingertip would be at that posture (planar kinematics calibrated through FMI).".into(),
        "Fig. 3b and 6 use the 3 x 3 grid of cell centres with the learner states saved at the evaluation moments (learner_before.bin, learner_after_3_contacts.bin, learner_state.bin).".into(),
    ]);
    let md = d.markdown();
    let html = d.html("reach: report");
    (md, html)
}

/// Append a seed-sweep section (mean and 95% CI per condition) to a document.
pub fn ci_rows(per_seed: &[ReportNumbers]) -> Vec<(String, MeanCi, MeanCi)> {
    let mut out = Vec::new();
    for (name, _) in PAPER_TIMES {
        let times: Vec<f64> = per_seed
            .iter()
            .map(|r| r.conditions.get(name).map(|c| c.mean_time_s).unwrap_or(f64::NAN))
            .collect();
        let hits: Vec<f64> = per_seed
            .iter()
            .map(|r| r.conditions.get(name).map(|c| c.cup_hits as f64).unwrap_or(f64::NAN))
            .collect();
        out.push((name.to_owned(), analysis::mean_ci(&times), analysis::mean_ci(&hits)));
    }
    out
}
