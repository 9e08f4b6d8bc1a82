//! What the learner knows at each saved moment (docs/calibration.md, the diagnosis), read through FMI: the
//! saved learner state restored into the learner FMU, learning off, each posture of the
//! arm map's 21 x 21 units fed with the converged gaze for one step, and the learner's
//! outputs `ep_desired_*` (EP_d, before the noise) and `value` read back. The plant says,
//! through its outputs, which of those postures touch the cup or the handle, and where the
//! fingertip is at the mean EP_d. Figures: the actor's EP_d as an arrow field
//! (ep_field.csv) and the critic's value map (value_map.csv).

use std::collections::BTreeMap;
use std::fmt::Write as _;

use anyhow::Result;

use super::canvas::{f, Canvas};
use super::doc::Doc;
use super::inputs::RunInputs;
use super::numbers::{FieldNumbers, ReportNumbers};
use crate::protocol::probes::{load_moment, MOMENTS};
use plotters::style::RGBColor;
use reach_protocol::paper::{condition_label, POSTURE_90_90_DEG};

use crate::figures::{arrow, heat_color, Figure, Line, Marker, Panel, Points, DARK, GREY, RED};
use crate::protocol::Rig;

/// Units per side of the learner's maps (docs/design.md 2.2).
pub const SIDE: usize = 21;
/// Plant steps the gaze may take to settle before the report gives up waiting.
const GAZE_MAX_STEPS: u32 = 2000;
/// Points on the joint-space segment from the untrained to a later mean EP_d checked for
/// cup contact.
const PATH_POINTS: usize = 11;

/// What the learner knows at the saved moments, over one grid of postures.
pub struct Knowledge {
    /// The gaze fed with every posture (rad): where the plant's eye settles.
    pub gaze: [f64; 2],
    /// Plant steps until the gaze settled (to 1e-12 rad).
    pub gaze_steps: u32,
    /// The arm map's units' preferred postures (rad), shoulder-major.
    pub postures: Vec<(f64, f64)>,
    /// (cup, handle) contact of the plant started at each posture.
    pub contacts: Vec<(bool, bool)>,
    /// By moment (`before`, `after_3_contacts`, `trained`), those whose learner was saved.
    pub moments: Vec<(String, MomentField)>,
}

/// EP_d and value at each posture of one moment.
pub struct MomentField {
    pub ep_desired: Vec<[f64; 2]>,
    pub value: Vec<f64>,
    pub numbers: FieldNumbers,
}

/// The arm map's units' preferred postures: min + k (max - min) / 20, shoulder-major.
pub fn unit_postures(shoulder: (f64, f64), elbow: (f64, f64)) -> Vec<(f64, f64)> {
    let at = |r: (f64, f64), k: usize| r.0 + k as f64 * (r.1 - r.0) / (SIDE - 1) as f64;
    (0..SIDE * SIDE).map(|i| (at(shoulder, i / SIDE), at(elbow, i % SIDE))).collect()
}

/// The gaze the plant's eye settles on: the plant started at 90/90 deg and held there
/// (EP = the posture) until gaze_pan and gaze_tilt stop changing.
pub(crate) fn converged_gaze(rig: &mut Rig) -> Result<([f64; 2], u32)> {
    let (s, e) = (POSTURE_90_90_DEG.0.to_radians(), POSTURE_90_90_DEG.1.to_radians());
    rig.start_plant(s, e)?;
    let mut g = rig.sample(0).gaze;
    for k in 0..GAZE_MAX_STEPS {
        rig.step_plant_with(k, [s, e])?;
        let n = rig.sample(k + 1).gaze;
        let settled = (n[0] - g[0]).abs() < 1e-12 && (n[1] - g[1]).abs() < 1e-12;
        g = n;
        if settled {
            return Ok((g, k + 1));
        }
    }
    Ok((g, GAZE_MAX_STEPS))
}

/// The plant started at a posture: (fingertip, cup contact, handle contact).
fn plant_at(rig: &mut Rig, p: (f64, f64)) -> Result<([f64; 2], bool, bool)> {
    rig.start_plant(p.0, p.1)?;
    let r = rig.sample(0);
    let (cup, handle) = rig.plant_contacts();
    Ok(([r.tip[0], r.tip[1]], cup, handle))
}

fn mean_sd(v: impl Iterator<Item = f64> + Clone) -> (f64, f64) {
    let n = v.clone().count().max(1) as f64;
    let m = v.clone().sum::<f64>() / n;
    (m, (v.map(|x| (x - m).powi(2)).sum::<f64>() / n).sqrt())
}

/// One moment's field: the saved learner restored, one frozen step per posture.
pub(crate) fn field(
    rig: &mut Rig,
    bin: &std::path::Path,
    ability: f64,
    gaze: [f64; 2],
    postures: &[(f64, f64)],
) -> Result<(Vec<[f64; 2]>, Vec<f64>)> {
    load_moment(rig, bin)?;
    let mut ep = Vec::with_capacity(postures.len());
    let mut value = Vec::with_capacity(postures.len());
    for &p in postures {
        let (e, v) = rig.probe_learner(p, gaze, ability)?;
        ep.push(e);
        value.push(v);
    }
    Ok((ep, value))
}

/// The summary of a field; `from`: the untrained mean EP_d (rad), for the path check.
fn numbers(
    rig: &mut Rig,
    postures: &[(f64, f64)],
    ep: &[[f64; 2]],
    value: &[f64],
    from: Option<[f64; 2]>,
) -> Result<FieldNumbers> {
    let (ms, ss) = mean_sd(ep.iter().map(|e| e[0].to_degrees()));
    let (me, se) = mean_sd(ep.iter().map(|e| e[1].to_degrees()));
    let (imax, vmax) = value.iter().enumerate().fold((0, f64::MIN), |b, (i, &v)| if v > b.1 { (i, v) } else { b });
    let vmin = value.iter().copied().fold(f64::MAX, f64::min);
    let mean = [ms.to_radians(), me.to_radians()];
    let (tip, cup, handle) = plant_at(rig, (mean[0], mean[1]))?;
    let path_cup_points = match from {
        Some(a) => {
            let mut n = 0;
            for k in 0..PATH_POINTS {
                let t = k as f64 / (PATH_POINTS - 1) as f64;
                let p = (a[0] + t * (mean[0] - a[0]), a[1] + t * (mean[1] - a[1]));
                n += plant_at(rig, p)?.1 as u32;
            }
            Some(n)
        }
        None => None,
    };
    Ok(FieldNumbers {
        ep_desired_mean_deg: [ms, me],
        ep_desired_sd_deg: [ss, se],
        value_min: vmin,
        value_max: vmax,
        value_argmax_deg: [postures[imax].0.to_degrees(), postures[imax].1.to_degrees()],
        tip_at_mean_ep: tip,
        cup_at_mean_ep: cup,
        handle_at_mean_ep: handle,
        path_cup_points,
    })
}

/// Read what the learner knows at each saved moment of the run (through `rig`).
pub fn probe(rig: &mut Rig, inp: &RunInputs) -> Result<Knowledge> {
    let (gaze, gaze_steps) = converged_gaze(rig)?;
    let postures = unit_postures(rig.ranges.shoulder, rig.ranges.elbow);
    let mut contacts = Vec::with_capacity(postures.len());
    for &p in &postures {
        let (_, c, h) = plant_at(rig, p)?;
        contacts.push((c, h));
    }
    let mut moments = Vec::new();
    let mut untrained: Option<[f64; 2]> = None;
    for (name, file) in MOMENTS {
        let bin = inp.dir.join(file);
        let Some(&(ability, _)) = inp.moments.get(name) else { continue };
        if !bin.is_file() {
            continue;
        }
        let (ep, value) = field(rig, &bin, ability, gaze, &postures)?;
        let n = numbers(rig, &postures, &ep, &value, untrained)?;
        if name == "before" {
            untrained = Some([n.ep_desired_mean_deg[0].to_radians(), n.ep_desired_mean_deg[1].to_radians()]);
        }
        moments.push((name.to_owned(), MomentField { ep_desired: ep, value, numbers: n }));
    }
    Ok(Knowledge { gaze, gaze_steps, postures, contacts, moments })
}

impl Knowledge {
    /// The summaries by moment (report.json).
    pub fn numbers(&self) -> BTreeMap<String, FieldNumbers> {
        self.moments.iter().map(|(n, m)| (n.clone(), m.numbers.clone())).collect()
    }

    /// The CSV of one quantity: moment, posture, gaze, contacts, then `cols` per posture.
    fn csv(&self, head: &str, cols: impl Fn(&MomentField, usize) -> String) -> String {
        let mut csv =
            format!("moment,shoulder_deg,elbow_deg,gaze_pan_deg,gaze_tilt_deg,cup_contact,handle_contact,{head}\n");
        for (name, m) in &self.moments {
            for (i, p) in self.postures.iter().enumerate() {
                let (c, h) = self.contacts[i];
                let _ = writeln!(
                    csv,
                    "{name},{},{},{},{},{},{},{}",
                    f(p.0.to_degrees()),
                    f(p.1.to_degrees()),
                    f(self.gaze[0].to_degrees()),
                    f(self.gaze[1].to_degrees()),
                    c as u8,
                    h as u8,
                    cols(m, i)
                );
            }
        }
        csv
    }

    /// A cell of the joint-space grid around posture `i`, deg.
    fn cell(&self, i: usize) -> (f64, f64, f64, f64) {
        let (s, e) = (self.postures[i].0.to_degrees(), self.postures[i].1.to_degrees());
        let last = self.postures.len() - 1;
        let ds = (self.postures[last].0 - self.postures[0].0).to_degrees() / (SIDE - 1) as f64;
        let de = (self.postures[last].1 - self.postures[0].1).to_degrees() / (SIDE - 1) as f64;
        (s - ds / 2.0, e - de / 2.0, s + ds / 2.0, e + de / 2.0)
    }

    /// The plotted range, deg: the grid's cells.
    fn view(&self) -> (f64, f64, f64, f64) {
        let (a, b, _, _) = self.cell(0);
        let (_, _, c, d) = self.cell(self.postures.len() - 1);
        (a, c, b, d)
    }

    /// The postures touching the cup (light) or the handle (dark) as background cells.
    fn contact_cells(&self) -> Vec<(f64, f64, f64, f64, RGBColor)> {
        let mut v = Vec::new();
        for (i, &(c, h)) in self.contacts.iter().enumerate() {
            let (a, b, x, y) = self.cell(i);
            if h {
                v.push((a, b, x, y, RGBColor(120, 200, 120)));
            } else if c {
                v.push((a, b, x, y, RGBColor(200, 210, 240)));
            }
        }
        v
    }

    /// The handle postures as points (for the value map).
    fn handle_points(&self) -> Vec<(f64, f64)> {
        self.postures
            .iter()
            .zip(&self.contacts)
            .filter(|(_, c)| c.1)
            .map(|(p, _)| (p.0.to_degrees(), p.1.to_degrees()))
            .collect()
    }
}

fn title(name: &str, n: &FieldNumbers) -> String {
    format!(
        "{}: EP_d {:.1} +- {:.1} / {:.1} +- {:.1} deg",
        condition_label(name),
        n.ep_desired_mean_deg[0],
        n.ep_desired_sd_deg[0],
        n.ep_desired_mean_deg[1],
        n.ep_desired_sd_deg[1]
    )
}

/// ep_field.csv, ep_field.png/svg: an arrow from each posture to its EP_d, per moment.
pub fn draw_ep_field(ctx: &Canvas, k: &Knowledge) -> Result<()> {
    let csv = k.csv("ep_desired_shoulder_deg,ep_desired_elbow_deg", |m, i| {
        format!("{},{}", f(m.ep_desired[i][0].to_degrees()), f(m.ep_desired[i][1].to_degrees()))
    });
    ctx.write("ep_field.csv", &csv)?;
    let mut panels = Vec::new();
    for (name, m) in &k.moments {
        // every second unit's arrow (11 x 11, so that they stay apart); every EP_d a dot
        let lines: Vec<Line> = (0..k.postures.len())
            .filter(|i| (i / SIDE) % 2 == 0 && (i % SIDE) % 2 == 0)
            .map(|i| {
                let (p, e) = (k.postures[i], m.ep_desired[i]);
                Line::new(
                    arrow((p.0.to_degrees(), p.1.to_degrees()), (e[0].to_degrees(), e[1].to_degrees()), 4.0),
                    GREY,
                )
            })
            .collect();
        let ends: Vec<(f64, f64)> = m.ep_desired.iter().map(|e| (e[0].to_degrees(), e[1].to_degrees())).collect();
        let mean = (m.numbers.ep_desired_mean_deg[0], m.numbers.ep_desired_mean_deg[1]);
        panels.push(Panel::Field {
            title: title(name, &m.numbers),
            x_label: "shoulder (deg)".into(),
            y_label: "elbow (deg)".into(),
            view: k.view(),
            cells: k.contact_cells(),
            lines,
            points: vec![
                Points::new(ends, DARK, 1, Marker::Dot).label("EP_d of each of the 441 postures"),
                Points::new(vec![mean], RED, 6, Marker::Cross).label("mean EP_d"),
            ],
            note: Some("arrows: every second unit; green: postures touching the handle; blue: the cup".into()),
        });
    }
    ctx.save(
        Figure {
            title: format!(
                "What the actor wants: posture -> EP_d on the arm map's 21 x 21 units, gaze ({:.1}, {:.1}) deg",
                k.gaze[0].to_degrees(),
                k.gaze[1].to_degrees()
            ),
            panels,
            cols: 3,
            panel_size: (540, 500),
        },
        "ep_field",
    )
}

/// value_map.csv, value_map.png/svg: the critic's value at each posture, per moment.
pub fn draw_value_map(ctx: &Canvas, k: &Knowledge) -> Result<()> {
    let csv = k.csv("value", |m, i| f(m.value[i]));
    ctx.write("value_map.csv", &csv)?;
    let mut panels = Vec::new();
    for (name, m) in &k.moments {
        let (lo, hi) = (m.numbers.value_min, m.numbers.value_max);
        let cells = (0..k.postures.len())
            .map(|i| {
                let (a, b, x, y) = k.cell(i);
                (a, b, x, y, heat_color(m.value[i], lo, hi))
            })
            .collect();
        let best = (m.numbers.value_argmax_deg[0], m.numbers.value_argmax_deg[1]);
        panels.push(Panel::Field {
            title: format!("{}: value {:.3} (blue) .. {:.3} (red)", condition_label(name), lo, hi),
            x_label: "shoulder (deg)".into(),
            y_label: "elbow (deg)".into(),
            view: k.view(),
            cells,
            lines: Vec::new(),
            points: {
                let mut p = vec![Points::new(k.handle_points(), DARK, 3, Marker::Circle).label("touches the handle")];
                if hi > lo {
                    p.push(Points::new(vec![best], DARK, 7, Marker::Cross).label("largest value"));
                }
                p
            },
            note: None,
        });
    }
    ctx.save(
        Figure {
            title: "What the critic expects: value v over the arm map's 21 x 21 units".into(),
            panels,
            cols: 3,
            panel_size: (540, 500),
        },
        "value_map",
    )
}

/// The fingertip's distance to the handle's centre, m (NaN without a cup).
fn to_handle(n: &ReportNumbers, tip: [f64; 2]) -> f64 {
    n.geometry
        .map(|g| {
            let h = g.handle_centre();
            (tip[0] - h.0).hypot(tip[1] - h.1)
        })
        .unwrap_or(f64::NAN)
}

/// Why three contacts do or do not speed reaching up, from the fields' numbers.
fn scaffolding(n: &ReportNumbers) -> Option<String> {
    let b = n.knowledge.get("before")?;
    let a = n.knowledge.get("after_3_contacts")?;
    let (db, da) = (to_handle(n, b.tip_at_mean_ep), to_handle(n, a.tip_at_mean_ep));
    let spread = a.ep_desired_sd_deg[0].max(a.ep_desired_sd_deg[1]);
    let mut s = format!(
        "After three contacts the mean EP_d moved from ({:.1}, {:.1}) to ({:.1}, {:.1}) deg, with a spread over the postures of at most {spread:.1} deg: ",
        b.ep_desired_mean_deg[0], b.ep_desired_mean_deg[1], a.ep_desired_mean_deg[0], a.ep_desired_mean_deg[1]
    );
    s += if spread < 5.0 {
        "the same pull at every posture, carried by the gaze map (the input that is the same at every posture), as the paper says. "
    } else {
        "a pull that depends on the posture. "
    };
    let path = a.path_cup_points.unwrap_or(0);
    s += &format!(
        "At that posture the fingertip is {:.1} cm from the handle's centre (at the untrained EP_d {:.1} cm){}; the joint-space path from the untrained EP_d to it touches the cup at {path} of {PATH_POINTS} points. ",
        da * 100.0,
        db * 100.0,
        if a.cup_at_mean_ep { " and the arm touches the cup" } else { ", off the cup" }
    );
    let blocked = a.cup_at_mean_ep || path > 0;
    s += if blocked {
        "So the pull three rewards add draws the exploring hand (A = 0.1: EP_n - J = 0.1 (EP_d - J) + 0.9 N) into the cup rather than to the handle: it cannot speed reaching up much."
    } else if da < db {
        "So the pull three rewards add leads the exploring hand towards the handle without crossing the cup: it can speed reaching up."
    } else {
        "So the pull three rewards add does not bring the hand nearer the handle."
    };
    let (tb, t3) = (n.time("before"), n.time("after_3_contacts"));
    s += &format!(" Measured: {t3:.2} s after 3 contacts against {tb:.2} s untrained");
    s += match (blocked, t3 < tb) {
        (false, false) => ": slower all the same, so here the pull is not what limits reaching (at A = 0.1 the noise and the timeouts dominate).",
        (true, true) => ": a little faster all the same (more trials reach the handle although the pull leads into the cup).",
        _ => ".",
    };
    Some(s)
}

/// "What the learner knows": a table per moment and the reading of it.
pub fn section(d: &mut Doc, n: &ReportNumbers) {
    if n.knowledge.is_empty() {
        return;
    }
    d.h(3, "What the learner knows at each evaluation");
    d.p("Read through FMI: each saved learner state restored into the learner FMU, learning off, one step per posture of the arm map's 21 x 21 units with the converged gaze, EP_d (`ep_desired_*`, before the noise) and `value` read back; the plant started at the mean EP_d tells where the fingertip is and whether the arm touches the cup (figures ep_field and value_map).");
    let mut rows = Vec::new();
    for (name, _) in reach_protocol::paper::PAPER_TIMES {
        let Some(k) = n.knowledge.get(name) else { continue };
        rows.push(vec![
            condition_label(name).to_owned(),
            format!(
                "({:.1} +- {:.1}, {:.1} +- {:.1}) deg",
                k.ep_desired_mean_deg[0], k.ep_desired_sd_deg[0], k.ep_desired_mean_deg[1], k.ep_desired_sd_deg[1]
            ),
            format!(
                "({:.3}, {:.3}) m, {:.1} cm from the handle{}",
                k.tip_at_mean_ep[0],
                k.tip_at_mean_ep[1],
                to_handle(n, k.tip_at_mean_ep) * 100.0,
                if k.cup_at_mean_ep {
                    ", **on the cup**"
                } else if k.handle_at_mean_ep {
                    ", on the handle"
                } else {
                    ""
                }
            ),
            if k.value_max > k.value_min {
                format!(
                    "{:.4} .. {:.4}, largest at ({:.0}, {:.0}) deg",
                    k.value_min, k.value_max, k.value_argmax_deg[0], k.value_argmax_deg[1]
                )
            } else {
                format!("{:.4} everywhere", k.value_min)
            },
        ]);
    }
    d.table(
        &["moment", "EP_d over the postures (mean +- sd)", "fingertip at the mean EP_d", "value (min .. max)"],
        rows,
    );
    if let Some(s) = scaffolding(n) {
        d.p(&s);
    }
}
