//! The co-simulations the report runs through FMI, beyond the run's own files: the
//! plant's geometry and kinematics, the 3 x 3 grid at each saved moment (Figs. 3b, 6),
//! what the learner knows at each moment ([`knowledge`]), the trained trial from 90/90 deg
//! (Fig. 8), the exploration test with EP_d clamped
//! (Fig. 7) and the world check ([`crate::world`]). All of them are evaluation trials of [`Rig::evaluate_postures`] or the same
//! trial loop with the reward ignored.

use std::collections::BTreeMap;

use anyhow::Result;

use ssp::Value;

use super::inputs::RunInputs;
use super::knowledge::{self, Knowledge};
use crate::analysis::Kinematics;
use crate::figures::Geometry;
use crate::protocol::contract;
use crate::protocol::evaluation::EvalRun;
use crate::protocol::probes::{fig7, fig8_trial, geometry, load_moment, CLAMP_VARS, CUP_VARS, MOMENTS};
use crate::protocol::{Ranges, Rig};
use crate::runfolder::TrajRow;

/// Everything the co-simulations produced.
pub struct Sims {
    pub ranges: Ranges,
    /// `None`: the plant has no cup parameters.
    pub geometry: Option<Geometry>,
    pub kinematics: Kinematics,
    /// Distance between the kinematics' fingertip and the plant's at a check posture, m.
    pub fk_residual: f64,
    /// `forearm_length` of the plant, if it has one (the wrist in the workspace figure).
    pub forearm_length: Option<f64>,
    /// The 3 x 3 grid at each moment whose learner was saved.
    pub grids: BTreeMap<String, Vec<EvalRun>>,
    /// What the learner knows at each saved moment (EP_d field, value map).
    pub knowledge: Knowledge,
    /// The trained trial from 90/90 deg (`None`: that posture touches the cup).
    pub fig8: Option<Vec<TrajRow>>,
    /// (ability, samples) of the exploration test (`None`: the learner cannot clamp EP_d).
    pub fig7: Option<Vec<(f64, Vec<TrajRow>)>>,
    /// The world check of the run's plant (`None`: the plant has no cup parameters).
    pub world: Option<crate::world::WorldFile>,
    /// What the report leaves out, and why.
    pub notes: Vec<String>,
}

/// The plant's declared parameters the kinematics follow, when it has them: `mirror` (a
/// left arm, x mirrored) and `upper_arm_length`.
fn declared(rig: &mut Rig) -> Result<(Option<bool>, Option<f64>)> {
    let mirror = match rig.plant().var("mirror") {
        Some(v) if v.ty == fmu_host::VarType::Boolean => match rig.plant_value("mirror")? {
            Value::Boolean(b) => Some(b),
            _ => None,
        },
        _ => None,
    };
    let l1 = match rig.plant().var("upper_arm_length") {
        Some(_) => Some(rig.plant_real("upper_arm_length")?),
        None => None,
    };
    Ok((mirror, l1))
}

/// The fingertip's planar kinematics: the arm's side as the plant declares it (`mirror`;
/// without it, from the sign of the tip's x at (0, 0)), the upper arm L1 and the tip
/// offset (a, b) in the forearm frame measured through the plant's outputs (the tip at
/// (0, 0) is (L1 + a, b), at (0, 90 deg) (L1 - b, a), x negated for a left arm); a third
/// posture checks the model. A declaration the measurement contradicts becomes a note.
fn kinematics(rig: &mut Rig, notes: &mut Vec<String>) -> Result<(Kinematics, f64)> {
    let tip = |rig: &mut Rig, s: f64, e: f64| -> Result<(f64, f64)> {
        rig.start_plant(s, e)?;
        let r = rig.sample(0);
        Ok((r.tip[0], r.tip[1]))
    };
    let (mirror, l1) = declared(rig)?;
    let t0 = tip(rig, 0.0, 0.0)?;
    let t1 = tip(rig, 0.0, std::f64::consts::FRAC_PI_2)?;
    let seen = Kinematics::side_of(t0);
    let k = Kinematics::from_tips_side(t0, t1, mirror.unwrap_or(seen));
    if mirror.is_some_and(|m| m != seen) {
        notes.push(format!(
            "The plant declares mirror = {} but its fingertip at posture (0, 0) is at x = {:.3} m: the figures follow the declaration (see the check residual).",
            mirror.unwrap_or(false),
            t0.0
        ));
    }
    if let Some(l) = l1.filter(|l| (l - k.upper_arm_length).abs() > 1e-3) {
        notes.push(format!(
            "The plant declares upper_arm_length = {l:.4} m but its fingertip outputs give {:.4} m: the figures use the measured one.",
            k.upper_arm_length
        ));
    }
    let (s, e) = (1.0f64, 1.2f64);
    let (x, y) = tip(rig, s, e)?;
    let (xm, ym) = k.tip(s, e);
    Ok((k, ((x - xm).powi(2) + (y - ym).powi(2)).sqrt()))
}

/// Run every co-simulation of the report.
pub fn run(inp: &RunInputs) -> Result<Sims> {
    let cfg = &inp.run.config;
    let timeout = cfg.timeout_cycles;
    let mut rig = Rig::new(cfg)?;
    let mut notes = Vec::new();
    rig.start_plant(0.0, 0.0)?;
    let geometry = geometry(&mut rig)?;
    if geometry.is_none() {
        notes.push(format!("The plant has no {} parameters: the figures draw no cup or handle.", CUP_VARS.join(" / ")));
    }
    let forearm_length = match rig.plant().var("forearm_length") {
        Some(_) => Some(rig.plant_real("forearm_length")?),
        None => None,
    };
    let (kinematics, fk_residual) = kinematics(&mut rig, &mut notes)?;
    let grid3 = rig.ranges.grid(3);
    let mut grids = BTreeMap::new();
    for (name, file) in MOMENTS {
        let p = inp.dir.join(file);
        let Some(&(ability, _)) = inp.moments.get(name) else { continue };
        if !p.is_file() {
            continue;
        }
        load_moment(&mut rig, &p)?;
        grids.insert(name.to_owned(), rig.evaluate_postures(&grid3, ability, timeout, true)?);
    }
    let knowledge = knowledge::probe(&mut rig, inp)?;
    let a = inp.moments.get("trained").map(|m| m.0).unwrap_or(cfg.ability_end);
    let fig8 = fig8_trial(&mut rig, &inp.dir, a, timeout)?;
    let world = match geometry {
        Some(_) => Some(crate::world::check(&mut rig, crate::world::RESOLUTION_DEG)?),
        None => None,
    };
    let ranges = rig.ranges;
    let can_clamp = contract::has_all(rig.learner(), &CLAMP_VARS);
    rig.terminate()?;
    let fig7 = if can_clamp {
        Some(fig7(cfg)?)
    } else {
        notes.push(format!(
            "The learner has no {} parameters: Fig. 7 (exploration with EP_d clamped) is left out.",
            CLAMP_VARS.join(" / ")
        ));
        None
    };
    Ok(Sims { ranges, geometry, kinematics, fk_residual, forearm_length, grids, knowledge, fig8, fig7, world, notes })
}
